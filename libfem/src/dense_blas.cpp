#include "dense_blas.hpp"

#include <dlfcn.h>

namespace softgrasp::fem::detail {

const Blas& blas() {
  static const Blas b = [] {
    Blas r;
    r.dgemm = reinterpret_cast<DgemmFn>(dlsym(RTLD_DEFAULT, "dgemm_"));
    r.dtrsm = reinterpret_cast<DtrsmFn>(dlsym(RTLD_DEFAULT, "dtrsm_"));
    r.dsyrk = reinterpret_cast<DsyrkFn>(dlsym(RTLD_DEFAULT, "dsyrk_"));
    r.dpotrf = reinterpret_cast<DpotrfFn>(dlsym(RTLD_DEFAULT, "dpotrf_"));
    r.dpotrs = reinterpret_cast<DpotrsFn>(dlsym(RTLD_DEFAULT, "dpotrs_"));
    r.dtrtri = reinterpret_cast<DtrtriFn>(dlsym(RTLD_DEFAULT, "dtrtri_"));
    return r;
  }();
  return b;
}

}  // namespace softgrasp::fem::detail
