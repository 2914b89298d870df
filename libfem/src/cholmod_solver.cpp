#include "libfem/cholmod_solver.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <vector>

#include <cholmod.h>
#include <fmt/format.h>

#include "libfem/errors.hpp"

namespace softgrasp::fem {
namespace {

// ---------------------------------------------------------------------------
// Arena behind the SuiteSparse_config memory hooks.

constexpr std::size_t kAlign = 64;

struct Arena {
  std::byte* begin = nullptr;
  std::size_t capacity = 0;
  std::size_t top = 0;
  std::size_t live = 0;
  std::size_t fallbacks = 0;
};

thread_local Arena* t_arena = nullptr;
thread_local bool t_recording = false;
thread_local std::size_t t_recorded_bytes = 0;

std::size_t round_up(std::size_t n) { return (n + kAlign - 1) / kAlign * kAlign; }

bool in_arena(const Arena* a, const void* p) {
  return a != nullptr && p != nullptr && static_cast<const std::byte*>(p) >= a->begin &&
         static_cast<const std::byte*>(p) < a->begin + a->capacity;
}

void* arena_take(Arena& a, std::size_t n) {
  const std::size_t need = kAlign + round_up(std::max<std::size_t>(n, 1));
  if (a.top + need > a.capacity) return nullptr;
  std::byte* block = a.begin + a.top;
  a.top += need;
  ++a.live;
  std::memcpy(block, &n, sizeof n);  // the header keeps the size for realloc
  return block + kAlign;
}

void* hook_malloc(std::size_t n) {
  if (Arena* a = t_arena) {
    if (void* p = arena_take(*a, n)) return p;
    ++a->fallbacks;
  }
  if (t_recording) t_recorded_bytes += kAlign + round_up(std::max<std::size_t>(n, 1));
  return std::malloc(n);
}

void* hook_calloc(std::size_t count, std::size_t size) {
  if (Arena* a = t_arena) {
    if (size != 0 && count > static_cast<std::size_t>(-1) / size) return nullptr;
    if (void* p = arena_take(*a, count * size)) {
      std::memset(p, 0, count * size);
      return p;
    }
    ++a->fallbacks;
  }
  if (t_recording) t_recorded_bytes += kAlign + round_up(std::max<std::size_t>(count * size, 1));
  return std::calloc(count, size);
}

void hook_free(void* p) {
  Arena* a = t_arena;
  if (in_arena(a, p)) {
    if (--a->live == 0) a->top = 0;
    return;
  }
  std::free(p);
}

void* hook_realloc(void* p, std::size_t n) {
  Arena* a = t_arena;
  if (in_arena(a, p)) {
    std::size_t old = 0;
    std::memcpy(&old, static_cast<std::byte*>(p) - kAlign, sizeof old);
    void* q = hook_malloc(n);
    if (q == nullptr) return nullptr;
    std::memcpy(q, p, std::min(old, n));
    hook_free(p);
    return q;
  }
  if (a != nullptr) ++a->fallbacks;
  if (t_recording) t_recorded_bytes += kAlign + round_up(std::max<std::size_t>(n, 1));
  return std::realloc(p, n);
}

void install_hooks() {
  static std::once_flag once;
  std::call_once(once, [] {
    SuiteSparse_config.malloc_func = hook_malloc;
    SuiteSparse_config.calloc_func = hook_calloc;
    SuiteSparse_config.realloc_func = hook_realloc;
    SuiteSparse_config.free_func = hook_free;
  });
}

class ArenaScope {
 public:
  explicit ArenaScope(Arena& a) : arena_(a), previous_(t_arena) { t_arena = &a; }
  ~ArenaScope() {
    t_arena = previous_;
    // Anything CHOLMOD kept from the arena would dangle once it is reused.
    SOFTGRASP_FEM_INVARIANT(arena_.live == 0);
  }
  ArenaScope(const ArenaScope&) = delete;
  ArenaScope& operator=(const ArenaScope&) = delete;

 private:
  Arena& arena_;
  Arena* previous_;
};

void make_single_threaded() {
  using SetInt = void (*)(int);
  if (auto* f = reinterpret_cast<SetInt>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) f(1);
  if (auto* f = reinterpret_cast<SetInt>(dlsym(RTLD_DEFAULT, "omp_set_max_active_levels"))) f(0);
}

// BLAS entry points, resolved from the process (CHOLMOD links libblas, so
// its dgemm_/dtrsm_ are loaded; softgrasp_fem does not link BLAS itself).
using DgemmFn = void (*)(const char*, const char*, const int*, const int*, const int*, const double*, const double*,
                         const int*, const double*, const int*, const double*, double*, const int*, std::size_t,
                         std::size_t);
using DtrsmFn = void (*)(const char*, const char*, const char*, const char*, const int*, const int*, const double*,
                         const double*, const int*, double*, const int*, std::size_t, std::size_t, std::size_t,
                         std::size_t);

struct Blas {
  DgemmFn dgemm = nullptr;
  DtrsmFn dtrsm = nullptr;
};

const Blas& blas() {
  static const Blas b = [] {
    Blas r;
    r.dgemm = reinterpret_cast<DgemmFn>(dlsym(RTLD_DEFAULT, "dgemm_"));
    r.dtrsm = reinterpret_cast<DtrsmFn>(dlsym(RTLD_DEFAULT, "dtrsm_"));
    return r;
  }();
  return b;
}

constexpr int kPad = 8;

int padded(int nrhs) { return (nrhs + kPad - 1) / kPad * kPad; }

struct RhsSlot {
  int nrhs = 0;
  int ld = 0;                 // padded width: leading dimension of the transposed RHS
  std::vector<double> yt;     // ld × n: row j of the RHS block is column j here
  std::vector<double> e;      // ld × max off-diagonal rows of a supernode
};

cholmod_dense dense_view(int n, int ncol, const double* data) {
  cholmod_dense d{};
  d.nrow = static_cast<std::size_t>(n);
  d.ncol = static_cast<std::size_t>(ncol);
  d.nzmax = d.nrow * d.ncol;
  d.d = d.nrow;
  d.x = const_cast<double*>(data);
  d.z = nullptr;
  d.xtype = CHOLMOD_REAL;
  d.dtype = CHOLMOD_DOUBLE;
  return d;
}

}  // namespace

struct CholmodSolver::Impl {
  cholmod_common common{};
  cholmod_factor* L = nullptr;
  cholmod_sparse A{};
  int n = 0;
  int warm_calls = 0;
  bool factorized = false;
  double flops = 0.0;
  double lnz = 0.0;
  int failed_column = 0;
  Arena arena;
  std::vector<std::byte> arena_storage;
  std::array<RhsSlot, 4> slots{};
  int next_evict = 0;

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  int max_below = 0;  // largest number of off-diagonal rows of a supernode
  ~Impl() {
    cholmod_free_factor(&L, &common);
    cholmod_finish(&common);
  }

  RhsSlot* find_slot(int nrhs) {
    for (RhsSlot& s : slots) {
      if (s.nrhs == nrhs) return &s;
    }
    return nullptr;
  }
};

CholmodSolver::CholmodSolver(int n, std::span<const int> col_ptr, std::span<const int> row_idx,
                             const CholmodOptions& options)
    : impl_(std::make_unique<Impl>()) {
  install_hooks();
  if (options.single_threaded) make_single_threaded();
  if (n <= 0 || col_ptr.size() != static_cast<std::size_t>(n) + 1 ||
      static_cast<std::size_t>(col_ptr.back()) != row_idx.size()) {
    throw InputError(fmt::format("CholmodSolver: inconsistent CSC pattern (n = {}, {} column pointers, {} rows)", n,
                                 col_ptr.size(), row_idx.size()));
  }
  Impl& s = *impl_;
  s.n = n;
  cholmod_common* c = &s.common;
  cholmod_start(c);
  c->print = 0;
  c->error_handler = nullptr;
  c->nmethods = 1;
  c->method[0].ordering = CHOLMOD_NATURAL;
  c->postorder = 0;
  c->supernodal = CHOLMOD_SUPERNODAL;
  c->final_ll = 1;

  cholmod_sparse& A = s.A;
  A.nrow = A.ncol = static_cast<std::size_t>(n);
  A.nzmax = row_idx.size();
  A.p = const_cast<int*>(col_ptr.data());
  A.i = const_cast<int*>(row_idx.data());
  A.nz = nullptr;
  A.x = nullptr;
  A.z = nullptr;
  A.stype = -1;  // lower triangle
  A.itype = CHOLMOD_INT;
  A.xtype = CHOLMOD_PATTERN;
  A.dtype = CHOLMOD_DOUBLE;
  A.sorted = 1;
  A.packed = 1;
  s.L = cholmod_analyze(&A, c);
  if (s.L == nullptr || !s.L->is_super) {
    throw InputError(fmt::format("CholmodSolver: symbolic analysis failed (CHOLMOD status {})", c->status));
  }
  s.flops = c->fl;
  s.lnz = c->lnz;
  A.xtype = CHOLMOD_REAL;
  s.failed_column = n;
  const int* perm = static_cast<const int*>(s.L->Perm);
  for (int k = 0; k < n; ++k) SOFTGRASP_FEM_INVARIANT(perm[k] == k);  // natural ordering was requested
  const int* pi = static_cast<const int*>(s.L->pi);
  const int* super = static_cast<const int*>(s.L->super);
  for (std::size_t k = 0; k < s.L->nsuper; ++k) {
    const int below = (pi[k + 1] - pi[k]) - (super[k + 1] - super[k]);
    s.max_below = std::max(s.max_below, below);
  }
  if (blas().dgemm == nullptr || blas().dtrsm == nullptr) {
    throw InputError("CholmodSolver: BLAS dgemm_/dtrsm_ not found in the process (CHOLMOD's BLAS)");
  }
}

CholmodSolver::~CholmodSolver() = default;
CholmodSolver::CholmodSolver(CholmodSolver&&) noexcept = default;
CholmodSolver& CholmodSolver::operator=(CholmodSolver&&) noexcept = default;

FactorStatus CholmodSolver::factorize(std::span<const double> values) noexcept {
  Impl& s = *impl_;
  if (values.size() != s.A.nzmax) return FactorStatus::kFailed;
  s.A.x = const_cast<double*>(values.data());
  double beta[2] = {0.0, 0.0};
  int ok = 0;
  if (s.warm_calls == 0) {
    // Converts L to numeric (allocates L->x) and sizes CHOLMOD's workspace.
    ok = cholmod_super_numeric(&s.A, nullptr, beta, s.L, &s.common);
    ++s.warm_calls;
  } else if (s.warm_calls == 1) {
    // Measures what a steady-state call allocates, then reserves it.
    t_recording = true;
    t_recorded_bytes = 0;
    ok = cholmod_super_numeric(&s.A, nullptr, beta, s.L, &s.common);
    t_recording = false;
    try {
      s.arena_storage.resize(2 * t_recorded_bytes + 4096 + kAlign);
    } catch (...) {
      return FactorStatus::kFailed;
    }
    auto addr = reinterpret_cast<std::uintptr_t>(s.arena_storage.data());
    const std::size_t shift = (kAlign - addr % kAlign) % kAlign;
    s.arena.begin = s.arena_storage.data() + shift;
    s.arena.capacity = s.arena_storage.size() - shift;
    ++s.warm_calls;
  } else {
    ArenaScope scope(s.arena);
    ok = cholmod_super_numeric(&s.A, nullptr, beta, s.L, &s.common);
  }
  if (!ok) {
    s.factorized = false;
    return FactorStatus::kFailed;
  }
  if (s.common.status == CHOLMOD_NOT_POSDEF) {
    s.factorized = false;
    s.failed_column = static_cast<int>(s.L->minor);
    return FactorStatus::kNotPositiveDefinite;
  }
  if (s.common.status < CHOLMOD_OK) {
    s.factorized = false;
    return FactorStatus::kFailed;
  }
  s.factorized = true;
  s.failed_column = s.n;
  return FactorStatus::kOk;
}

bool CholmodSolver::solve(const double* b, double* x, int nrhs) noexcept {
  Impl& s = *impl_;
  if (!s.factorized || nrhs <= 0 || b == nullptr || x == nullptr) return false;
  RhsSlot* slot = s.find_slot(nrhs);
  if (slot == nullptr) {
    // First use of this width: allocate (setup; prepare_solve does this).
    slot = s.find_slot(0);
    if (slot == nullptr) {
      slot = &s.slots[static_cast<std::size_t>(s.next_evict)];
      s.next_evict = (s.next_evict + 1) % static_cast<int>(s.slots.size());
    }
    try {
      slot->ld = padded(nrhs);
      slot->yt.assign(static_cast<std::size_t>(slot->ld) * static_cast<std::size_t>(s.n), 0.0);
      slot->e.assign(static_cast<std::size_t>(slot->ld) * static_cast<std::size_t>(std::max(1, s.max_below)), 0.0);
      slot->nrhs = nrhs;
    } catch (...) {
      slot->nrhs = 0;
      return false;
    }
  }
  const int n = s.n;
  const int ld = slot->ld;
  double* yt = slot->yt.data();
  double* e = slot->e.data();
  // Yᵀ ← Bᵀ (padding columns stay zero).
  for (int j = 0; j < n; ++j) {
    double* row = yt + static_cast<std::size_t>(j) * static_cast<std::size_t>(ld);
    for (int r = 0; r < nrhs; ++r) row[r] = b[static_cast<std::size_t>(r) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j)];
  }
  const cholmod_factor* L = s.L;
  const int* super = static_cast<const int*>(L->super);
  const int* pi = static_cast<const int*>(L->pi);
  const int* px = static_cast<const int*>(L->px);
  const int* Ls = static_cast<const int*>(L->s);
  const double* Lx = static_cast<const double*>(L->x);
  const int nsuper = static_cast<int>(L->nsuper);
  const Blas& f = blas();
  const double one = 1.0;
  const double zero = 0.0;
  const double minus_one = -1.0;
  // Forward: L Y = B, i.e. Yᵀ Lᵀ = Bᵀ, supernode by supernode.
  for (int k = 0; k < nsuper; ++k) {
    const int k1 = super[k];
    const int nscol = super[k + 1] - k1;
    const int nsrow = pi[k + 1] - pi[k];
    const int nbelow = nsrow - nscol;
    const double* Lk = Lx + px[k];
    double* y1 = yt + static_cast<std::size_t>(k1) * static_cast<std::size_t>(ld);
    // Y1ᵀ ← Y1ᵀ L11⁻ᵀ
    f.dtrsm("R", "L", "T", "N", &ld, &nscol, &one, Lk, &nsrow, y1, &ld, 1, 1, 1, 1);
    if (nbelow > 0) {
      // E ← Y1ᵀ L21ᵀ (ld × nbelow), then Y2ᵀ −= E scattered to the rows of L21.
      f.dgemm("N", "T", &ld, &nbelow, &nscol, &one, y1, &ld, Lk + nscol, &nsrow, &zero, e, &ld, 1, 1);
      const int* rows = Ls + pi[k] + nscol;
      for (int i = 0; i < nbelow; ++i) {
        double* dst = yt + static_cast<std::size_t>(rows[i]) * static_cast<std::size_t>(ld);
        const double* src = e + static_cast<std::size_t>(i) * static_cast<std::size_t>(ld);
        for (int r = 0; r < ld; ++r) dst[r] -= src[r];
      }
    }
  }
  // Backward: Lᵀ X = Y, i.e. Xᵀ L = Yᵀ, in reverse supernode order.
  for (int k = nsuper - 1; k >= 0; --k) {
    const int k1 = super[k];
    const int nscol = super[k + 1] - k1;
    const int nsrow = pi[k + 1] - pi[k];
    const int nbelow = nsrow - nscol;
    const double* Lk = Lx + px[k];
    double* x1 = yt + static_cast<std::size_t>(k1) * static_cast<std::size_t>(ld);
    if (nbelow > 0) {
      const int* rows = Ls + pi[k] + nscol;
      for (int i = 0; i < nbelow; ++i) {
        const double* src = yt + static_cast<std::size_t>(rows[i]) * static_cast<std::size_t>(ld);
        std::memcpy(e + static_cast<std::size_t>(i) * static_cast<std::size_t>(ld), src,
                    sizeof(double) * static_cast<std::size_t>(ld));
      }
      // X1ᵀ −= X2ᵀ L21 (dgemm "N","N" with M = ld, a multiple of 8).
      f.dgemm("N", "N", &ld, &nscol, &nbelow, &minus_one, e, &ld, Lk + nscol, &nsrow, &one, x1, &ld, 1, 1);
    }
    // X1ᵀ ← X1ᵀ L11⁻¹
    f.dtrsm("R", "L", "N", "N", &ld, &nscol, &one, Lk, &nsrow, x1, &ld, 1, 1, 1, 1);
  }
  for (int r = 0; r < nrhs; ++r) {
    double* col = x + static_cast<std::size_t>(r) * static_cast<std::size_t>(n);
    for (int j = 0; j < n; ++j) col[j] = yt[static_cast<std::size_t>(j) * static_cast<std::size_t>(ld) + static_cast<std::size_t>(r)];
  }
  return true;
}

bool CholmodSolver::solve_with_cholmod(const double* b, double* x, int nrhs) {
  Impl& s = *impl_;
  if (!s.factorized || nrhs <= 0 || b == nullptr || x == nullptr) return false;
  cholmod_dense B = dense_view(s.n, nrhs, b);
  cholmod_dense* X = nullptr;
  cholmod_dense* Y = nullptr;
  cholmod_dense* E = nullptr;
  const int ok = cholmod_solve2(CHOLMOD_A, s.L, &B, nullptr, &X, nullptr, &Y, &E, &s.common);
  if (ok && X != nullptr) {
    std::memcpy(x, X->x, sizeof(double) * static_cast<std::size_t>(s.n) * static_cast<std::size_t>(nrhs));
  }
  cholmod_free_dense(&X, &s.common);
  cholmod_free_dense(&Y, &s.common);
  cholmod_free_dense(&E, &s.common);
  return ok != 0;
}

void CholmodSolver::prepare_solve(int nrhs) {
  if (!impl_->factorized) throw InputError("CholmodSolver::prepare_solve: no valid factorisation yet");
  // A first solve also lets OpenBLAS set up its buffers.
  std::vector<double> b(static_cast<std::size_t>(impl_->n) * static_cast<std::size_t>(nrhs), 0.0);
  std::vector<double> x(b.size(), 0.0);
  if (!solve(b.data(), x.data(), nrhs)) throw InputError("CholmodSolver::prepare_solve: solve failed");
}

int CholmodSolver::size() const { return impl_->n; }
bool CholmodSolver::is_factorized() const { return impl_->factorized; }
double CholmodSolver::factor_flops() const { return impl_->flops; }
double CholmodSolver::nnz_l() const { return impl_->lnz; }
int CholmodSolver::num_supernodes() const { return static_cast<int>(impl_->L->nsuper); }
int CholmodSolver::failed_column() const { return impl_->failed_column; }
std::size_t CholmodSolver::arena_fallbacks() const { return impl_->arena.fallbacks; }

int openblas_parallel_build() {
  using GetInt = int (*)();
  if (auto* f = reinterpret_cast<GetInt>(dlsym(RTLD_DEFAULT, "openblas_get_parallel"))) return f();
  return -1;
}

const char* openblas_config() {
  using GetStr = char* (*)();
  if (auto* f = reinterpret_cast<GetStr>(dlsym(RTLD_DEFAULT, "openblas_get_config"))) return f();
  return "";
}

}  // namespace softgrasp::fem
