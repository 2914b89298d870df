#include "dense_linalg.hpp"

#include <Eigen/Cholesky>
#include <algorithm>

namespace softgrasp::qp::detail {
namespace {

// Tile sizes: a packed block of kTile x kDepth doubles is 64 KiB, half of
// Eigen's stack-allocation limit, so no product below spills to the heap.
constexpr Eigen::Index kTile = 64;
constexpr Eigen::Index kDepth = 128;
constexpr Eigen::Index kCholBlock = 96;  // unblocked (gemv-based) below this size: small gemms cost more than they save

// c -= a * b^T over the tiles of c (a: rows x k, b: cols x k); when lower_only,
// only tiles intersecting the lower triangle of c (c square) are touched.
void subtract_abt(const Eigen::Ref<const Eigen::MatrixXd>& a, const Eigen::Ref<const Eigen::MatrixXd>& b,
                  Eigen::Ref<Eigen::MatrixXd> c, bool lower_only) {
  const Eigen::Index rows = c.rows(), cols = c.cols(), depth = a.cols();
  for (Eigen::Index j0 = 0; j0 < cols; j0 += kTile) {
    const Eigen::Index jb = std::min(kTile, cols - j0);
    for (Eigen::Index i0 = lower_only ? j0 : 0; i0 < rows; i0 += kTile) {
      const Eigen::Index ib = std::min(kTile, rows - i0);
      for (Eigen::Index k0 = 0; k0 < depth; k0 += kDepth) {
        const Eigen::Index kb = std::min(kDepth, depth - k0);
        c.block(i0, j0, ib, jb).noalias() -= a.block(i0, k0, ib, kb) * b.block(j0, k0, jb, kb).transpose();
      }
    }
  }
}

}  // namespace

Eigen::Index cholesky_lower_in_place(Eigen::Ref<Eigen::MatrixXd> a) {
  const Eigen::Index n = a.rows();
  for (Eigen::Index k = 0; k < n; k += kCholBlock) {
    const Eigen::Index kb = std::min(kCholBlock, n - k);
    auto a11 = a.block(k, k, kb, kb);
    const Eigen::Index ret = Eigen::internal::llt_inplace<double, Eigen::Lower>::unblocked(a11);
    if (ret >= 0) return k + ret;
    const Eigen::Index rest = n - k - kb;
    if (rest == 0) break;
    // A21 <- A21 L11^{-T}, in row tiles.
    for (Eigen::Index r0 = k + kb; r0 < n; r0 += kTile) {
      const Eigen::Index rb = std::min(kTile, n - r0);
      auto a21 = a.block(r0, k, rb, kb);
      a11.triangularView<Eigen::Lower>().transpose().solveInPlace<Eigen::OnTheRight>(a21);
    }
    // A22 <- A22 - A21 A21^T (lower tiles).
    auto a21 = a.block(k + kb, k, rest, kb);
    subtract_abt(a21, a21, a.block(k + kb, k + kb, rest, rest), true);
  }
  return -1;
}

void product_at_b(const Eigen::Ref<const Eigen::MatrixXd>& a, const Eigen::Ref<const Eigen::MatrixXd>& b,
                  Eigen::Ref<Eigen::MatrixXd> out) {
  const Eigen::Index rows = a.cols(), cols = b.cols(), depth = a.rows();
  out.setZero();
  for (Eigen::Index j0 = 0; j0 < cols; j0 += kTile) {
    const Eigen::Index jb = std::min(kTile, cols - j0);
    for (Eigen::Index i0 = 0; i0 < rows; i0 += kTile) {
      const Eigen::Index ib = std::min(kTile, rows - i0);
      for (Eigen::Index k0 = 0; k0 < depth; k0 += kDepth) {
        const Eigen::Index kb = std::min(kDepth, depth - k0);
        out.block(i0, j0, ib, jb).noalias() +=
            a.block(k0, i0, kb, ib).transpose() * b.block(k0, j0, kb, jb);
      }
    }
  }
}

void gram_in_place(const Eigen::Ref<const Eigen::MatrixXd>& w, Eigen::Ref<Eigen::MatrixXd> g) {
  const Eigen::Index n = w.cols(), depth = w.rows();
  for (Eigen::Index j0 = 0; j0 < n; j0 += kTile) {
    const Eigen::Index jb = std::min(kTile, n - j0);
    for (Eigen::Index i0 = j0; i0 < n; i0 += kTile) {
      const Eigen::Index ib = std::min(kTile, n - i0);
      auto blk = g.block(i0, j0, ib, jb);
      blk.setZero();
      for (Eigen::Index k0 = 0; k0 < depth; k0 += kDepth) {
        const Eigen::Index kb = std::min(kDepth, depth - k0);
        blk.noalias() += w.block(k0, i0, kb, ib).transpose() * w.block(k0, j0, kb, jb);
      }
    }
  }
  // Mirror the lower triangle.
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = j + 1; i < n; ++i) g(j, i) = g(i, j);
}

void outer_gram_in_place(const Eigen::Ref<const Eigen::MatrixXd>& w, Eigen::Ref<Eigen::MatrixXd> g) {
  const Eigen::Index m = w.rows(), depth = w.cols();
  for (Eigen::Index j0 = 0; j0 < m; j0 += kTile) {
    const Eigen::Index jb = std::min(kTile, m - j0);
    for (Eigen::Index i0 = j0; i0 < m; i0 += kTile) {
      const Eigen::Index ib = std::min(kTile, m - i0);
      auto blk = g.block(i0, j0, ib, jb);
      blk.setZero();
      for (Eigen::Index k0 = 0; k0 < depth; k0 += kDepth) {
        const Eigen::Index kb = std::min(kDepth, depth - k0);
        blk.noalias() += w.block(i0, k0, ib, kb) * w.block(j0, k0, jb, kb).transpose();
      }
    }
  }
  for (Eigen::Index j = 0; j < m; ++j)
    for (Eigen::Index i = j + 1; i < m; ++i) g(j, i) = g(i, j);
}

}  // namespace softgrasp::qp::detail
