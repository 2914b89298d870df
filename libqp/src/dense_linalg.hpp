#pragma once
// Allocation-free dense kernels. Eigen's blocked products take their
// packing buffers from the stack only below EIGEN_STACK_ALLOCATION_LIMIT
// (128 KiB) and from the heap above it, so large Cholesky factorisations and
// Gram products allocate. These kernels tile the work so that every Eigen
// product they issue stays below that limit, which keeps solve() free of
// heap allocation at every size.

#include <Eigen/Core>

namespace softgrasp::qp::detail {

/// In-place lower Cholesky factorisation of the lower triangle of a
/// (the strict upper triangle is left with garbage). Returns -1 on success,
/// else the column at which a non-positive pivot appeared.
Eigen::Index cholesky_lower_in_place(Eigen::Ref<Eigen::MatrixXd> a);

/// g = w^T w (full symmetric result), tiled; g must be w.cols() square.
void gram_in_place(const Eigen::Ref<const Eigen::MatrixXd>& w, Eigen::Ref<Eigen::MatrixXd> g);

/// out = a^T b, tiled (out is a.cols() x b.cols()).
void product_at_b(const Eigen::Ref<const Eigen::MatrixXd>& a, const Eigen::Ref<const Eigen::MatrixXd>& b,
                  Eigen::Ref<Eigen::MatrixXd> out);

/// g = w w^T (full symmetric result), tiled; g must be w.rows() square.
void outer_gram_in_place(const Eigen::Ref<const Eigen::MatrixXd>& w, Eigen::Ref<Eigen::MatrixXd> g);

}  // namespace softgrasp::qp::detail
