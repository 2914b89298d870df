#pragma once
// RAII wrapper of a CHOLMOD supernodal Cholesky factorisation K = L Lᵀ with
// a sparsity pattern fixed at construction: symbolic analysis once, numeric
// refactorisation per step, solves into caller-owned buffers. The hot-path
// calls (factorize, solve) return status values, never throw, and allocate
// nothing after their first call (see docs/fem.md, "Allocation-free
// refactorisation").
//
// The matrix is given as the lower triangle (CSC, rows sorted) of a
// symmetric matrix that is already in fill-reducing order (Model does that);
// CHOLMOD is told to use the natural ordering, so no permutation or
// transposition is computed per step and cholmod_super_numeric is called
// directly.
//
// Threads: with `single_threaded` (the default) the constructor limits
// OpenBLAS to one thread (openblas_set_num_threads(1)) and makes CHOLMOD's
// OpenMP regions serial (omp_set_max_active_levels(0)). Both are
// process-wide settings of those libraries.
//
// Memory: cholmod_super_numeric allocates and frees a dense update buffer
// on every call. The wrapper installs SuiteSparse_config memory hooks once
// per process that behave exactly as malloc/calloc/realloc/free, except
// inside this wrapper's factorize(), where requests are served from an
// arena sized at the first call. Do not install other SuiteSparse_config
// memory hooks in a process that uses this class.

#include <cstddef>
#include <memory>
#include <span>

namespace softgrasp::fem {

enum class FactorStatus {
  kOk,
  /// The matrix is not positive definite (CHOLMOD stopped at failed_column()).
  kNotPositiveDefinite,
  /// CHOLMOD reported another error (invalid input, out of memory).
  kFailed,
};

struct CholmodOptions {
  /// Run CHOLMOD and its BLAS on the calling thread only.
  bool single_threaded = true;
};

class CholmodSolver {
 public:
  /// Symbolic analysis of the n × n pattern (lower triangle, CSC). The
  /// arrays are referenced, not copied: they must outlive the solver. Throws
  /// InputError if CHOLMOD rejects the pattern.
  CholmodSolver(int n, std::span<const int> col_ptr, std::span<const int> row_idx,
                const CholmodOptions& options = {});
  ~CholmodSolver();
  CholmodSolver(CholmodSolver&&) noexcept;
  CholmodSolver& operator=(CholmodSolver&&) noexcept;
  CholmodSolver(const CholmodSolver&) = delete;
  CholmodSolver& operator=(const CholmodSolver&) = delete;

  /// Numeric factorisation of the matrix with these values (aligned with
  /// row_idx). Allocation-free from the third call on (the first two, at
  /// setup, convert the symbolic factor and size the arena).
  [[nodiscard]] FactorStatus factorize(std::span<const double> values) noexcept;

  /// Solves K X = B for `nrhs` right-hand sides (column-major, leading
  /// dimension n; b and x must not overlap). Returns false if there is no
  /// valid factorisation. Allocation-free after the first call with the same
  /// nrhs (up to 4 widths are kept; call prepare_solve at setup).
  ///
  /// The triangular solves run here, on CHOLMOD's supernodal factor, with
  /// the right-hand sides stored transposed and padded to a multiple of 8
  /// columns, calling BLAS dtrsm/dgemm per supernode. Not cholmod_solve2:
  /// its forward solve calls dgemm("N","N") with shapes for which OpenBLAS
  /// 0.3.21's AVX-512 small-matrix kernel mallocs a buffer on every call.
  [[nodiscard]] bool solve(const double* b, double* x, int nrhs) noexcept;

  /// The same through cholmod_solve2 (allocates; for tests and comparison).
  [[nodiscard]] bool solve_with_cholmod(const double* b, double* x, int nrhs);

  /// Allocates the solve workspace for `nrhs` columns (setup only).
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
  /// Allocations that factorize() could not serve from its arena (0 unless
  /// CHOLMOD changes behaviour; a test checks it).
  [[nodiscard]] std::size_t arena_fallbacks() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Whether the OpenBLAS loaded in this process is its multi-threaded build
/// (openblas_get_parallel() != 0), or −1 if no OpenBLAS is loaded. For the
/// benchmark report.
[[nodiscard]] int openblas_parallel_build();
/// OpenBLAS's build description (openblas_get_config()), or "" if absent.
[[nodiscard]] const char* openblas_config();

}  // namespace softgrasp::fem
