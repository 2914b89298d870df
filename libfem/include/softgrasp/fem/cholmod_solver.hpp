#pragma once
// Sparse Cholesky K = L Lᵀ with a sparsity pattern fixed at construction:
// CHOLMOD's supernodal symbolic analysis once, a numeric refactorisation per
// step, solves into caller-owned buffers. The hot-path calls (factorize,
// solve, solve_transposed) return status values, never throw, and allocate
// nothing after setup (docs/fem.md, "Allocation-free refactorisation").
// Non-copyable (owns CHOLMOD handles), movable.
//
// The matrix is given as the lower triangle (CSC, rows sorted) of a
// symmetric matrix already in fill-reducing order (Model does that); CHOLMOD
// is told to use the natural ordering, so nothing is permuted per step.
//
// Numeric back-ends (CholmodOptions::numeric):
//  - kSoftgrasp (default): a left-looking supernodal factorisation written
//    here on CHOLMOD's symbolic factor (same supernodes, same storage), with
//    BLAS dsyrk / dgemm("N","T") / dpotrf / dtrsm per supernode pair.
//    Allocation-free.
//  - kCholmod: cholmod_super_numeric. Debian's CHOLMOD 3.0.14 is built with
//    OpenMP, and every one of its parallel regions allocates (libgomp builds
//    a team, even of one thread): ~800 memalign/free pairs per factorisation
//    of a 1,330-tet liver. Kept for comparison and tests; its own dense
//    update buffer is served from an arena (see below) but the OpenMP
//    allocations remain.
// Solves always run here (supernodal forward/backward substitution with
// BLAS): cholmod_solve2's forward solve calls dgemm("N","N") with shapes
// for which OpenBLAS 0.3.21's AVX-512 small-matrix kernel mallocs on every
// call. Here the right-hand sides are stored transposed and padded to a
// multiple of 8, so every dgemm is "N","T" or has M % 8 == 0.
//
// Threads: with `single_threaded` (the default) the constructor limits
// OpenBLAS to one thread (openblas_set_num_threads(1)) and makes OpenMP
// regions serial (omp_set_max_active_levels(0)); both are process-wide.
// BLAS/LAPACK entry points are those CHOLMOD loaded (resolved with dlsym).
//
// Memory hooks: for kCholmod, SuiteSparse_config's malloc/calloc/realloc/
// free are replaced once per process by hooks that behave exactly as the
// C library's except inside factorize(), where they serve an arena sized at
// setup. Do not install other SuiteSparse_config memory hooks in a process
// that uses this class.

#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include "softgrasp/core/error.hpp"

namespace softgrasp::fem {

enum class FactorStatus {
  kOk,
  /// The matrix is not positive definite (stopped at failed_column()).
  kNotPositiveDefinite,
  /// Invalid input (wrong number of values) or CHOLMOD failure.
  kFailed,
};

enum class NumericFactorization {
  kSoftgrasp,
  kCholmod,
};

struct CholmodOptions {
  /// Run CHOLMOD and its BLAS on the calling thread only.
  bool single_threaded = true;
  NumericFactorization numeric = NumericFactorization::kSoftgrasp;
};

class CholmodSolver {
 public:
  /// Symbolic analysis of the n × n pattern (lower triangle, CSC). The
  /// arrays are referenced, not copied: they must outlive the solver. Throws
  /// core::InputError if CHOLMOD rejects the pattern or BLAS is not found.
  CholmodSolver(int n, std::span<const int> col_ptr, std::span<const int> row_idx,
                const CholmodOptions& options = {});
  ~CholmodSolver();
  CholmodSolver(CholmodSolver&&) noexcept;
  CholmodSolver& operator=(CholmodSolver&&) noexcept;
  CholmodSolver(const CholmodSolver&) = delete;
  CholmodSolver& operator=(const CholmodSolver&) = delete;

  /// Numeric factorisation of the matrix with these values (aligned with
  /// row_idx). The first call (at setup) allocates the numeric factor.
  [[nodiscard]] FactorStatus factorize(std::span<const double> values) noexcept;

  /// Solves K X = B for `nrhs` right-hand sides (column-major, leading
  /// dimension n; b and x must not overlap). False without a valid
  /// factorisation. Allocation-free after the first call with this nrhs (up
  /// to 4 widths are kept; prepare_solve allocates at setup).
  [[nodiscard]] bool solve(const double* b, double* x, int nrhs) noexcept;

  /// In-place solve on right-hand sides stored transposed: `bt` is ld × n,
  /// column-major (the nrhs values of DOF j contiguous at bt + j·ld), ld a
  /// multiple of 8; rows nrhs..ld−1 must be zero (or anything, if the caller
  /// ignores them). The fastest layout; allocation-free.
  [[nodiscard]] bool solve_transposed(double* bt, int ld) noexcept;

  /// The supernodes a transposed solve has to visit when the right-hand
  /// sides are non-zero only at `rhs_dofs` (forward substitution: their
  /// supernodes and all their elimination-tree ancestors) and the solution is
  /// needed only at `result_dofs` (backward substitution: their supernodes
  /// and ancestors). An empty `result_dofs` means every DOF. Setup only.
  struct Plan {
    std::vector<int> forward;   // ascending
    std::vector<int> backward;  // descending
    /// Fraction of L's entries the plan visits, forward and backward.
    double forward_fraction = 1.0;
    double backward_fraction = 1.0;
  };
  [[nodiscard]] Plan plan(std::span<const int> rhs_dofs, std::span<const int> result_dofs) const;

  /// solve_transposed() restricted to a plan: exact at the plan's result
  /// DOFs provided the right-hand sides vanish outside its rhs DOFs; other
  /// entries of bt are left meaningless. Allocation-free.
  [[nodiscard]] bool solve_transposed(double* bt, int ld, const Plan& plan) noexcept;

  /// The same as solve() through cholmod_solve2 (allocates; for tests).
  [[nodiscard]] bool solve_with_cholmod(const double* b, double* x, int nrhs);

  /// Allocates the workspace of solve() for `nrhs` columns (setup only).
  void prepare_solve(int nrhs);

  [[nodiscard]] int size() const;
  [[nodiscard]] bool is_factorized() const;
  /// Flops of one numeric factorisation, as CHOLMOD's analysis counts them.
  [[nodiscard]] double factor_flops() const;
  /// Non-zeros of L (including the supernodal padding).
  [[nodiscard]] double nnz_l() const;
  [[nodiscard]] int num_supernodes() const;
  /// Column at which the last factorisation failed (n if it did not).
  [[nodiscard]] int failed_column() const;
  /// kCholmod only: allocations factorize() could not serve from its arena.
  [[nodiscard]] std::size_t arena_fallbacks() const;
  /// Read-only view of the numeric factor's values (CHOLMOD supernodal layout).
  [[nodiscard]] std::span<const double> factor_values() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Padding of solve_transposed's leading dimension: the next multiple of 8.
[[nodiscard]] constexpr int padded_rhs_count(int nrhs) { return (nrhs + 7) / 8 * 8; }

/// Whether the OpenBLAS loaded in this process is its multi-threaded build
/// (openblas_get_parallel() != 0), or −1 if no OpenBLAS is loaded.
[[nodiscard]] int openblas_parallel_build();
/// OpenBLAS's build description (openblas_get_config()), or "" if absent.
[[nodiscard]] const char* openblas_config();

}  // namespace softgrasp::fem
