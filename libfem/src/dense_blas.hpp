#pragma once
// Private: the BLAS/LAPACK routines softgrasp_fem calls directly, resolved at
// run time from the libraries CHOLMOD loaded (libblas.so.3, liblapack.so.3:
// OpenBLAS here), so that softgrasp_fem needs no BLAS link of its own.
// Fortran ABI; the hidden string-length arguments are passed explicitly.

#include <cstddef>

namespace softgrasp::fem::detail {

using DgemmFn = void (*)(const char*, const char*, const int*, const int*, const int*, const double*,
                         const double*, const int*, const double*, const int*, const double*, double*,
                         const int*, std::size_t, std::size_t);
using DtrsmFn = void (*)(const char*, const char*, const char*, const char*, const int*, const int*,
                         const double*, const double*, const int*, double*, const int*, std::size_t,
                         std::size_t, std::size_t, std::size_t);
using DsyrkFn = void (*)(const char*, const char*, const int*, const int*, const double*, const double*,
                         const int*, const double*, double*, const int*, std::size_t, std::size_t);
using DpotrfFn = void (*)(const char*, const int*, double*, const int*, int*, std::size_t);
using DtrtriFn = void (*)(const char*, const char*, const int*, double*, const int*, int*, std::size_t,
                          std::size_t);
using DpotrsFn = void (*)(const char*, const int*, const int*, const double*, const int*, double*, const int*,
                          int*, std::size_t);

struct Blas {
  DgemmFn dgemm = nullptr;
  DtrsmFn dtrsm = nullptr;
  DsyrkFn dsyrk = nullptr;
  DpotrfFn dpotrf = nullptr;
  DpotrsFn dpotrs = nullptr;
  DtrtriFn dtrtri = nullptr;
  [[nodiscard]] bool complete() const {
    return dgemm != nullptr && dtrsm != nullptr && dsyrk != nullptr && dpotrf != nullptr &&
           dpotrs != nullptr && dtrtri != nullptr;
  }
};

/// Resolved once; entries are null if the process has no BLAS/LAPACK.
const Blas& blas();

}  // namespace softgrasp::fem::detail
