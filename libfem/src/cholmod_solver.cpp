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

struct RhsSlot {
  int nrhs = 0;
  cholmod_dense* Y = nullptr;
  cholmod_dense* E = nullptr;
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
  ~Impl() {
    for (RhsSlot& s : slots) {
      cholmod_free_dense(&s.Y, &common);
      cholmod_free_dense(&s.E, &common);
    }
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
    slot = s.find_slot(0);
    if (slot == nullptr) {
      slot = &s.slots[static_cast<std::size_t>(s.next_evict)];
      s.next_evict = (s.next_evict + 1) % static_cast<int>(s.slots.size());
    }
    cholmod_free_dense(&slot->Y, &s.common);
    cholmod_free_dense(&slot->E, &s.common);
    slot->nrhs = nrhs;
  }
  cholmod_dense B = dense_view(s.n, nrhs, b);
  cholmod_dense X = dense_view(s.n, nrhs, x);
  cholmod_dense* Xp = &X;
  // X matches what cholmod_solve2 asks for (n × nrhs, d = n, real double),
  // so CHOLMOD writes into it instead of reallocating.
  const int ok = cholmod_solve2(CHOLMOD_A, s.L, &B, nullptr, &Xp, nullptr, &slot->Y, &slot->E, &s.common);
  SOFTGRASP_FEM_INVARIANT(Xp == &X);
  return ok != 0;
}

void CholmodSolver::prepare_solve(int nrhs) {
  if (!impl_->factorized) throw InputError("CholmodSolver::prepare_solve: no valid factorisation yet");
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
