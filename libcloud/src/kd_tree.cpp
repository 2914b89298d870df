#include "softgrasp/cloud/kd_tree.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cstdint>
#include <nanoflann.hpp>

#include "softgrasp/core/error.hpp"

namespace softgrasp::cloud {

namespace {

// nanoflann's dataset interface over the columns of a 3 × n matrix.
struct MatrixAdaptor {
  const Eigen::Matrix3Xd* points;
  [[nodiscard]] std::size_t kdtree_get_point_count() const {
    return static_cast<std::size_t>(points->cols());
  }
  [[nodiscard]] double kdtree_get_pt(std::size_t idx, std::size_t dim) const {
    return (*points)(static_cast<Eigen::Index>(dim), static_cast<Eigen::Index>(idx));
  }
  template <class Box>
  bool kdtree_get_bbox(Box& /*bb*/) const {
    return false;  // let nanoflann compute it
  }
};

using Index = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, MatrixAdaptor>,
                                                  MatrixAdaptor, 3, std::uint32_t>;

// A k-nearest result set writing straight into the caller's Neighbor span,
// so nearest_k() allocates nothing (nanoflann's KNNResultSet needs two
// separate arrays of its own types).
class SpanResultSet {
 public:
  using DistanceType = double;
  using IndexType = std::uint32_t;

  explicit SpanResultSet(std::span<KdTree::Neighbor> out) : out_(out) {}

  [[nodiscard]] std::size_t size() const { return count_; }
  [[nodiscard]] bool full() const { return count_ == out_.size(); }
  [[nodiscard]] double worstDist() const {  // NOLINT(readability-identifier-naming): nanoflann's interface
    return full() ? out_[count_ - 1].squared_distance : std::numeric_limits<double>::max();
  }
  bool addPoint(double dist, std::uint32_t index) {  // NOLINT(readability-identifier-naming)
    std::size_t i = count_;
    for (; i > 0 && out_[i - 1].squared_distance > dist; --i) {
      if (i < out_.size()) out_[i] = out_[i - 1];
    }
    if (i < out_.size()) out_[i] = {static_cast<Eigen::Index>(index), dist};
    if (count_ < out_.size()) ++count_;
    return true;
  }

 private:
  std::span<KdTree::Neighbor> out_;
  std::size_t count_ = 0;
};

}  // namespace

struct KdTree::Impl {
  explicit Impl(Eigen::Matrix3Xd p)
      : points(std::move(p)),
        adaptor{&points},
        index(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {}
  Eigen::Matrix3Xd points;
  MatrixAdaptor adaptor;
  Index index;  // refers to adaptor, which refers to points: Impl never moves
};

KdTree::KdTree(Eigen::Matrix3Xd points) : impl_(std::make_unique<Impl>(std::move(points))) {}
KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;

Eigen::Index KdTree::size() const { return impl_->points.cols(); }
const Eigen::Matrix3Xd& KdTree::points() const { return impl_->points; }

KdTree::Neighbor KdTree::nearest(const Eigen::Vector3d& query) const {
  Neighbor n;
  nearest_k(query, std::span<Neighbor>(&n, 1));
  return n;
}

std::size_t KdTree::nearest_k(const Eigen::Vector3d& query, std::span<Neighbor> out) const {
  if (out.empty() || size() == 0) return 0;
  SpanResultSet result(out);
  impl_->index.findNeighbors(result, query.data(), nanoflann::SearchParams());
  return result.size();
}

void KdTree::within_radius(const Eigen::Vector3d& query, double radius, std::vector<Neighbor>& out) const {
  out.clear();
  if (size() == 0 || !(radius >= 0.0)) return;
  std::vector<std::pair<std::uint32_t, double>> hits;
  // nanoflann's L2_Simple works with squared distances; its radius is one too.
  impl_->index.radiusSearch(query.data(), radius * radius, hits, nanoflann::SearchParams(32, 0.0F, true));
  out.reserve(hits.size());
  for (const auto& [i, d2] : hits) out.push_back({static_cast<Eigen::Index>(i), d2});
}

LocalPlanes fit_local_planes(const KdTree& tree, int k) {
  SOFTGRASP_INVARIANT(k >= 3 && tree.size() >= 3);
  const auto& pts = tree.points();
  LocalPlanes out{Eigen::Matrix3Xd(3, pts.cols()), Eigen::Matrix3Xd(3, pts.cols())};
  std::vector<KdTree::Neighbor> nn(static_cast<std::size_t>(k));
  for (Eigen::Index i = 0; i < pts.cols(); ++i) {
    const std::size_t found = tree.nearest_k(pts.col(i), nn);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t j = 0; j < found; ++j) mean += pts.col(nn[j].index);
    mean /= static_cast<double>(found);
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (std::size_t j = 0; j < found; ++j) {
      const Eigen::Vector3d d = pts.col(nn[j].index) - mean;
      cov += d * d.transpose();
    }
    // Eigenvalues come sorted ascending: column 0 is the normal direction.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    out.centroids.col(i) = mean;
    out.normals.col(i) = eig.eigenvectors().col(0).normalized();
  }
  return out;
}

Eigen::Matrix3Xd estimate_normals(const KdTree& tree, int k) { return fit_local_planes(tree, k).normals; }

}  // namespace softgrasp::cloud
