#pragma once
// The point-cloud harnesses (PLY, PCD, XYZ): each parses its input with both
// NaN policies; a cloud that comes back holds only finite points (kError:
// or it was refused; kDrop: the others were counted).

#include "../fuzz_support.hpp"
#include "softgrasp/cloud/point_cloud_io.hpp"

namespace softgrasp::fuzz {

inline void fuzz_cloud(const std::uint8_t* data, std::size_t size, cloud::CloudFormat format,
                       std::string_view source) {
  const std::string_view bytes = as_text(data, size);
  for (const cloud::NonFinitePolicy policy :
       {cloud::NonFinitePolicy::kError, cloud::NonFinitePolicy::kDrop}) {
    cloud::PointCloud c;
    if (!parses([&] { c = cloud::parse_point_cloud(bytes, format, source, {policy}); }, source)) continue;
    if (!c.points.allFinite()) finding("a cloud with a non-finite point passed", source);
    if (policy == cloud::NonFinitePolicy::kError && c.dropped_points != 0)
      finding("points dropped by kError", source);
    // Never more points than the data could hold (one byte per coordinate at least).
    if (static_cast<std::size_t>(c.size()) > size) finding("more points than bytes", source);
  }
}

}  // namespace softgrasp::fuzz
