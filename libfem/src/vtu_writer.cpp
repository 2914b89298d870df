// VTK XML UnstructuredGrid (.vtu), ASCII, for ParaView.

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <system_error>

#include "softgrasp/core/error.hpp"
#include "softgrasp/fem/mesh_io.hpp"

namespace softgrasp::fem {

namespace {

constexpr int kVtkTetra = 10;

void append_doubles(std::string& out, const Eigen::Matrix3Xd& m) {
  for (Eigen::Index i = 0; i < m.cols(); ++i) {
    fmt::format_to(std::back_inserter(out), "{} {} {}\n", m(0, i), m(1, i), m(2, i));
  }
}

std::string render(const TetMesh& mesh, const Eigen::Matrix3Xd* displacement,
                   std::span<const double> von_mises) {
  std::string out;
  out.reserve(static_cast<std::size_t>(mesh.num_nodes()) * 80 + mesh.tets.size() * 40 + 1024);
  auto it = std::back_inserter(out);
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n";
  out += "<UnstructuredGrid>\n";
  fmt::format_to(it, "<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", mesh.num_nodes(),
                 mesh.num_tets());

  out += "<PointData>\n";
  out += "<DataArray type=\"Int64\" Name=\"node_tag\" format=\"ascii\">\n";
  for (Tag tag : mesh.node_tags) fmt::format_to(it, "{}\n", tag);
  out += "</DataArray>\n";
  if (displacement != nullptr) {
    out += "<DataArray type=\"Float64\" Name=\"displacement\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    append_doubles(out, *displacement);
    out += "</DataArray>\n";
  }
  out += "</PointData>\n";

  out += "<CellData>\n";
  out += "<DataArray type=\"Int64\" Name=\"element_tag\" format=\"ascii\">\n";
  for (Tag tag : mesh.tet_tags) fmt::format_to(it, "{}\n", tag);
  out += "</DataArray>\n";
  if (!von_mises.empty()) {
    out += "<DataArray type=\"Float64\" Name=\"von_mises\" format=\"ascii\">\n";
    for (double v : von_mises) fmt::format_to(it, "{}\n", v);
    out += "</DataArray>\n";
  }
  out += "</CellData>\n";

  out += "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  append_doubles(out, mesh.nodes);
  out += "</DataArray>\n</Points>\n";

  out += "<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const auto& t : mesh.tets) fmt::format_to(it, "{} {} {} {}\n", t[0], t[1], t[2], t[3]);
  out += "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 1; i <= mesh.tets.size(); ++i) fmt::format_to(it, "{}\n", 4 * i);
  out += "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < mesh.tets.size(); ++i) fmt::format_to(it, "{}\n", kVtkTetra);
  out += "</DataArray>\n</Cells>\n";

  out += "</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  return out;
}

std::filesystem::path temporary_sibling(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  std::filesystem::path tmp = path;
  tmp.replace_filename(fmt::format(".{}.{}.{}.tmp", path.filename().string(), ::getpid(), counter++));
  return tmp;
}

}  // namespace

void write_vtu(const std::filesystem::path& path, const TetMesh& mesh, const Eigen::Matrix3Xd* displacement,
               std::span<const double> von_mises) {
  SOFTGRASP_INVARIANT(mesh.node_tags.size() == static_cast<std::size_t>(mesh.num_nodes()));
  SOFTGRASP_INVARIANT(mesh.tet_tags.size() == mesh.tets.size());
  SOFTGRASP_INVARIANT(displacement == nullptr || displacement->cols() == mesh.num_nodes());
  SOFTGRASP_INVARIANT(von_mises.empty() || von_mises.size() == mesh.tets.size());

  const std::string text = render(mesh, displacement, von_mises);
  const std::filesystem::path tmp = temporary_sibling(path);
  const auto fail = [&](const std::string& why) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw core::InputError(fmt::format("{}: cannot write VTU file: {}", path.string(), why));
  };

  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) fail(std::strerror(errno));
  const std::size_t written = std::fwrite(text.data(), 1, text.size(), f);
  const int write_errno = errno;
  const bool flushed = std::fflush(f) == 0;
  const int flush_errno = errno;
  const bool closed = std::fclose(f) == 0;
  if (written != text.size()) fail(std::strerror(write_errno));
  if (!flushed) fail(std::strerror(flush_errno));
  if (!closed) fail(std::strerror(errno));

  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) fail(ec.message());
}

}  // namespace softgrasp::fem
