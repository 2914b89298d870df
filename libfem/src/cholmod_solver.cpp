#include "softgrasp/fem/cholmod_solver.hpp"

#include <cholmod.h>
#include <dlfcn.h>
#include <fmt/format.h>
#include <sys/mman.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <vector>

#include "dense_blas.hpp"
#include "softgrasp/core/error.hpp"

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
    SOFTGRASP_INVARIANT(arena_.live == 0);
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

// Asks for transparent huge pages on the 2 MiB-aligned interior of a large
// buffer (THP "madvise" mode, Debian's default): the factor and the solve
// buffers are tens of MB on the larger meshes and walked once per step, so
// 4 KiB pages cost TLB misses. Best effort, errors ignored; its effect was
// within the run-to-run noise of docs/bench/libfem.md and is not claimed.
void advise_huge_pages(void* p, std::size_t bytes) {
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  const auto begin = (reinterpret_cast<std::uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (end > begin) (void)madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

using detail::blas;
using detail::Blas;

struct RhsSlot {
  int nrhs = 0;
  int ld = 0;              // padded width
  std::vector<double> yt;  // ld × n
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

constexpr int kEmpty = -1;
constexpr int kInverseMaxCols = 48;
constexpr std::size_t kNoInverse = static_cast<std::size_t>(-1);

}  // namespace

struct CholmodSolver::Impl {
  cholmod_common common{};
  cholmod_factor* L = nullptr;
  cholmod_sparse A{};
  int n = 0;
  NumericFactorization numeric = NumericFactorization::kSoftgrasp;
  int cholmod_calls = 0;
  bool factorized = false;
  double flops = 0.0;
  double lnz = 0.0;
  int failed_column = 0;
  // Supernodal structure (views into L).
  int nsuper = 0;
  const int* super = nullptr;
  const int* pi = nullptr;
  const int* px = nullptr;
  const int* ls = nullptr;
  double* lx = nullptr;
  int max_below = 0;
  // Numeric factorisation workspace.
  std::vector<int> super_map;  // column -> supernode
  std::vector<int> map;        // row -> local row in the current supernode
  std::vector<int> relmap;     // rows of a descendant update -> rows of the supernode
  std::vector<int> head;       // supernode -> first descendant waiting to update it
  std::vector<int> next;       // descendant linked list
  std::vector<int> lpos;       // descendant -> offset of its next row to apply
  std::vector<double> c;       // dense update buffer
  // Explicit inverses of the small diagonal blocks (nscol ≤ kInverseMaxCols):
  // multiplying by them with dgemm is much faster than dtrsm at these sizes.
  std::vector<std::size_t> inv_offset;  // per supernode, or kNoInverse
  std::vector<double> inv;              // column-major nscol × nscol, upper part zero
  std::vector<double> tmp;              // copy buffer for the inverse products
  // Solve workspace.
  std::vector<double> e;  // ld × max_below
  std::array<RhsSlot, 4> slots{};
  int next_evict = 0;
  // kCholmod arena.
  Arena arena;
  std::vector<std::byte> arena_storage;

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() {
    cholmod_free_factor(&L, &common);
    cholmod_finish(&common);
  }

  RhsSlot* find_slot(int nrhs) {
    for (RhsSlot& r : slots) {
      if (r.nrhs == nrhs) return &r;
    }
    return nullptr;
  }

  FactorStatus numeric_softgrasp(const double* ax) noexcept;
  FactorStatus numeric_cholmod(double* ax) noexcept;
  bool solve_in_place(double* yt, int ld, const int* fwd, int nfwd, const int* bwd, int nbwd) noexcept;
  std::vector<int> all_forward;   // 0..nsuper−1
  std::vector<int> all_backward;  // nsuper−1..0
  [[nodiscard]] int parent(int k) const {
    const int nscol = super[k + 1] - super[k];
    return pi[k + 1] - pi[k] > nscol ? super_map[static_cast<std::size_t>(ls[pi[k] + nscol])] : kEmpty;
  }
};

// Left-looking supernodal Cholesky on CHOLMOD's symbolic factor. For each
// supernode s (columns k1..k2−1, rows ls[pi[s]..pi[s+1]), values lx + px[s]
// as a column-major nsrow × nscol block): assemble A's columns, subtract the
// updates L_d L_dᵀ of every descendant d with rows in k1..k2−1 (linked in
// head[s] as they become ready), then L11 = chol(block), L21 = A21 L11⁻ᵀ.
FactorStatus CholmodSolver::Impl::numeric_softgrasp(const double* ax) noexcept {
  const Blas& f = blas();
  const int* ap = static_cast<const int*>(A.p);
  const int* ai = static_cast<const int*>(A.i);
  std::fill(head.begin(), head.end(), kEmpty);
  const double one = 1.0;
  const double zero = 0.0;
  for (int s = 0; s < nsuper; ++s) {
    const int k1 = super[s];
    const int k2 = super[s + 1];
    const int nscol = k2 - k1;
    const int psi = pi[s];
    const int nsrow = pi[s + 1] - psi;
    double* block = lx + px[s];
    for (int k = 0; k < nsrow; ++k) map[static_cast<std::size_t>(ls[psi + k])] = k;
    std::fill(block, block + static_cast<std::size_t>(nsrow) * static_cast<std::size_t>(nscol), 0.0);
    for (int j = k1; j < k2; ++j) {
      double* col = block + static_cast<std::size_t>(j - k1) * static_cast<std::size_t>(nsrow);
      for (int p = ap[j]; p < ap[j + 1]; ++p) col[map[static_cast<std::size_t>(ai[p])]] += ax[p];
    }
    // Updates from descendants.
    int d = head[static_cast<std::size_t>(s)];
    head[static_cast<std::size_t>(s)] = kEmpty;
    while (d != kEmpty) {
      const int dnext = next[static_cast<std::size_t>(d)];
      const int pdi = pi[d];
      const int pdend = pi[d + 1];
      const int ndrow = pdend - pdi;
      const int ndcol = super[d + 1] - super[d];
      const int pdi1 = pdi + lpos[static_cast<std::size_t>(d)];
      int pdi2 = pdi1;
      while (pdi2 < pdend && ls[pdi2] < k2) ++pdi2;
      const int ndrow1 = pdi2 - pdi1;                 // rows of d inside k1..k2−1
      const int ndrow2 = pdend - pdi1;                // rows of d from there on
      const double* ld1 = lx + px[d] + (pdi1 - pdi);  // L_d(rows pdi1.., :)
      double* cbuf = c.data();
      // C (ndrow2 × ndrow1) = L_d(pdi1:pdend, :) L_d(pdi1:pdi2, :)ᵀ. Small
      // updates: one dgemm for all of it (its upper triangle is not used;
      // OpenBLAS's small-matrix dgemm beats dsyrk by far there). Large ones:
      // dsyrk for the diagonal block, dgemm below it (half the flops there).
      if (ndrow1 < 64) {
        f.dgemm("N", "T", &ndrow2, &ndrow1, &ndcol, &one, ld1, &ndrow, ld1, &ndrow, &zero, cbuf, &ndrow2, 1,
                1);
      } else {
        const int ndrow3 = ndrow2 - ndrow1;
        f.dsyrk("L", "N", &ndrow1, &ndcol, &one, ld1, &ndrow, &zero, cbuf, &ndrow2, 1, 1);
        if (ndrow3 > 0) {
          f.dgemm("N", "T", &ndrow3, &ndrow1, &ndcol, &one, ld1 + ndrow1, &ndrow, ld1, &ndrow, &zero,
                  cbuf + ndrow1, &ndrow2, 1, 1);
        }
      }
      // Scatter-subtract through the relative map (row of d -> row of s).
      int* rel = relmap.data();
      for (int i = 0; i < ndrow2; ++i) rel[i] = map[static_cast<std::size_t>(ls[pdi1 + i])];
      for (int j = 0; j < ndrow1; ++j) {
        double* col = block + static_cast<std::size_t>(ls[pdi1 + j] - k1) * static_cast<std::size_t>(nsrow);
        const double* cj = cbuf + static_cast<std::size_t>(j) * static_cast<std::size_t>(ndrow2);
        if (rel[ndrow2 - 1] - rel[j] == ndrow2 - 1 - j) {  // contiguous rows: a plain vector update
          double* dst = col + rel[j];
          for (int i = j; i < ndrow2; ++i) dst[i - j] -= cj[i];
        } else {
          for (int i = j; i < ndrow2; ++i) col[rel[i]] -= cj[i];
        }
      }
      // d next updates the supernode of its first row past k2.
      lpos[static_cast<std::size_t>(d)] = pdi2 - pdi;
      if (pdi2 < pdend) {
        const int s2 = super_map[static_cast<std::size_t>(ls[pdi2])];
        next[static_cast<std::size_t>(d)] = head[static_cast<std::size_t>(s2)];
        head[static_cast<std::size_t>(s2)] = d;
      }
      d = dnext;
    }
    int info = 0;
    f.dpotrf("L", &nscol, block, &nsrow, &info, 1);
    if (info != 0) {
      failed_column = info > 0 ? k1 + info - 1 : k1;
      return info > 0 ? FactorStatus::kNotPositiveDefinite : FactorStatus::kFailed;
    }
    const int nbelow = nsrow - nscol;
    const std::size_t io = inv_offset[static_cast<std::size_t>(s)];
    if (io != kNoInverse) {
      // L11⁻¹ (lower, upper part kept zero), then L21 = A21 L11⁻ᵀ by dgemm.
      double* li = inv.data() + io;
      for (int j = 0; j < nscol; ++j) {
        for (int i = j; i < nscol; ++i) li[i + j * nscol] = block[i + static_cast<std::size_t>(j) * nsrow];
      }
      f.dtrtri("L", "N", &nscol, li, &nscol, &info, 1, 1);
      if (info != 0) {
        failed_column = k1;
        return FactorStatus::kFailed;
      }
      if (nbelow > 0) {
        double* t = tmp.data();
        for (int j = 0; j < nscol; ++j) {
          std::memcpy(t + static_cast<std::size_t>(j) * nbelow,
                      block + static_cast<std::size_t>(j) * nsrow + nscol,
                      sizeof(double) * static_cast<std::size_t>(nbelow));
        }
        f.dgemm("N", "T", &nbelow, &nscol, &nscol, &one, t, &nbelow, li, &nscol, &zero, block + nscol, &nsrow,
                1, 1);
      }
    } else if (nbelow > 0) {
      f.dtrsm("R", "L", "T", "N", &nbelow, &nscol, &one, block, &nsrow, block + nscol, &nsrow, 1, 1, 1, 1);
    }
    if (nbelow > 0) {
      lpos[static_cast<std::size_t>(s)] = nscol;
      const int s2 = super_map[static_cast<std::size_t>(ls[psi + nscol])];
      next[static_cast<std::size_t>(s)] = head[static_cast<std::size_t>(s2)];
      head[static_cast<std::size_t>(s2)] = s;
    }
  }
  return FactorStatus::kOk;
}

FactorStatus CholmodSolver::Impl::numeric_cholmod(double* ax) noexcept {
  A.x = ax;
  double beta[2] = {0.0, 0.0};
  int ok = 0;
  if (cholmod_calls == 0) {
    // Measures what a steady-state call allocates, then reserves it.
    t_recording = true;
    t_recorded_bytes = 0;
    ok = cholmod_super_numeric(&A, nullptr, beta, L, &common);
    t_recording = false;
    try {
      arena_storage.resize(2 * t_recorded_bytes + 4096 + kAlign);
    } catch (...) {
      return FactorStatus::kFailed;
    }
    const auto addr = reinterpret_cast<std::uintptr_t>(arena_storage.data());
    const std::size_t shift = (kAlign - addr % kAlign) % kAlign;
    arena.begin = arena_storage.data() + shift;
    arena.capacity = arena_storage.size() - shift;
    ++cholmod_calls;
  } else {
    ArenaScope scope(arena);
    ok = cholmod_super_numeric(&A, nullptr, beta, L, &common);
  }
  if (!ok) return FactorStatus::kFailed;
  if (common.status == CHOLMOD_NOT_POSDEF) {
    failed_column = static_cast<int>(L->minor);
    return FactorStatus::kNotPositiveDefinite;
  }
  if (common.status < CHOLMOD_OK) return FactorStatus::kFailed;
  // The solves use explicit inverses of the small diagonal blocks.
  for (int k = 0; k < nsuper; ++k) {
    const std::size_t io = inv_offset[static_cast<std::size_t>(k)];
    if (io == kNoInverse) continue;
    const int nscol = super[k + 1] - super[k];
    const int nsrow = pi[k + 1] - pi[k];
    const double* block = lx + px[k];
    double* li = inv.data() + io;
    for (int j = 0; j < nscol; ++j) {
      for (int i = j; i < nscol; ++i) li[i + j * nscol] = block[i + static_cast<std::size_t>(j) * nsrow];
    }
    int info = 0;
    blas().dtrtri("L", "N", &nscol, li, &nscol, &info, 1, 1);
    if (info != 0) return FactorStatus::kFailed;
  }
  return FactorStatus::kOk;
}

// Yᵀ (ld × n, in place) ← (L Lᵀ)⁻¹ applied to each of its ld rows.
bool CholmodSolver::Impl::solve_in_place(double* yt, int ld, const int* fwd, int nfwd, const int* bwd,
                                         int nbwd) noexcept {
  if (!factorized || ld <= 0 || ld % 8 != 0 ||
      static_cast<std::size_t>(ld) * static_cast<std::size_t>(std::max(1, max_below)) > e.size() ||
      static_cast<std::size_t>(ld) * kInverseMaxCols > tmp.size()) {
    return false;
  }
  const Blas& f = blas();
  const double one = 1.0;
  const double zero = 0.0;
  const double minus_one = -1.0;
  double* ebuf = e.data();
  const auto stride = static_cast<std::size_t>(ld);
  // Forward: L Y = B, i.e. Yᵀ Lᵀ = Bᵀ.
  for (int q = 0; q < nfwd; ++q) {
    const int k = fwd[q];
    const int k1 = super[k];
    const int nscol = super[k + 1] - k1;
    const int nsrow = pi[k + 1] - pi[k];
    const int nbelow = nsrow - nscol;
    const double* lk = lx + px[k];
    double* y1 = yt + static_cast<std::size_t>(k1) * stride;
    const std::size_t io = inv_offset[static_cast<std::size_t>(k)];
    if (io != kNoInverse) {  // Y1ᵀ ← Y1ᵀ L11⁻ᵀ
      std::memcpy(tmp.data(), y1, sizeof(double) * stride * static_cast<std::size_t>(nscol));
      f.dgemm("N", "T", &ld, &nscol, &nscol, &one, tmp.data(), &ld, inv.data() + io, &nscol, &zero, y1, &ld,
              1, 1);
    } else {
      f.dtrsm("R", "L", "T", "N", &ld, &nscol, &one, lk, &nsrow, y1, &ld, 1, 1, 1, 1);
    }
    if (nbelow > 0) {
      f.dgemm("N", "T", &ld, &nbelow, &nscol, &one, y1, &ld, lk + nscol, &nsrow, &zero, ebuf, &ld, 1, 1);
      const int* rows = ls + pi[k] + nscol;
      for (int i = 0; i < nbelow; ++i) {
        double* dst = yt + static_cast<std::size_t>(rows[i]) * stride;
        const double* src = ebuf + static_cast<std::size_t>(i) * stride;
        for (int r = 0; r < ld; ++r) dst[r] -= src[r];
      }
    }
  }
  // Backward: Lᵀ X = Y, i.e. Xᵀ L = Yᵀ.
  for (int q = 0; q < nbwd; ++q) {
    const int k = bwd[q];
    const int k1 = super[k];
    const int nscol = super[k + 1] - k1;
    const int nsrow = pi[k + 1] - pi[k];
    const int nbelow = nsrow - nscol;
    const double* lk = lx + px[k];
    double* x1 = yt + static_cast<std::size_t>(k1) * stride;
    if (nbelow > 0) {
      const int* rows = ls + pi[k] + nscol;
      for (int i = 0; i < nbelow; ++i) {
        std::memcpy(ebuf + static_cast<std::size_t>(i) * stride,
                    yt + static_cast<std::size_t>(rows[i]) * stride, sizeof(double) * stride);
      }
      // X1ᵀ −= X2ᵀ L21 ("N","N" with M = ld, a multiple of 8: no small-kernel malloc).
      f.dgemm("N", "N", &ld, &nscol, &nbelow, &minus_one, ebuf, &ld, lk + nscol, &nsrow, &one, x1, &ld, 1, 1);
    }
    const std::size_t io = inv_offset[static_cast<std::size_t>(k)];
    if (io != kNoInverse) {  // X1ᵀ ← X1ᵀ L11⁻¹ ("N","N" with M = ld, a multiple of 8)
      std::memcpy(tmp.data(), x1, sizeof(double) * stride * static_cast<std::size_t>(nscol));
      f.dgemm("N", "N", &ld, &nscol, &nscol, &one, tmp.data(), &ld, inv.data() + io, &nscol, &zero, x1, &ld,
              1, 1);
    } else {
      f.dtrsm("R", "L", "N", "N", &ld, &nscol, &one, lk, &nsrow, x1, &ld, 1, 1, 1, 1);
    }
  }
  return true;
}

CholmodSolver::CholmodSolver(int n, std::span<const int> col_ptr, std::span<const int> row_idx,
                             const CholmodOptions& options)
    : impl_(std::make_unique<Impl>()) {
  install_hooks();
  if (options.single_threaded) make_single_threaded();
  const Blas& f = blas();
  if (!f.complete()) {
    throw core::InputError(
        "CholmodSolver: BLAS/LAPACK (dgemm_, dtrsm_, dsyrk_, dpotrf_, dpotrs_) not found in the process");
  }
  if (n <= 0 || col_ptr.size() != static_cast<std::size_t>(n) + 1 ||
      static_cast<std::size_t>(col_ptr.back()) != row_idx.size()) {
    throw core::InputError(
        fmt::format("CholmodSolver: inconsistent CSC pattern (n = {}, {} column pointers, {} rows)", n,
                    col_ptr.size(), row_idx.size()));
  }
  Impl& s = *impl_;
  s.n = n;
  s.numeric = options.numeric;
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
    throw core::InputError(
        fmt::format("CholmodSolver: symbolic analysis failed (CHOLMOD status {})", c->status));
  }
  s.flops = c->fl;
  s.lnz = c->lnz;
  A.xtype = CHOLMOD_REAL;
  s.failed_column = n;
  const int* perm = static_cast<const int*>(s.L->Perm);
  for (int k = 0; k < n; ++k) SOFTGRASP_INVARIANT(perm[k] == k);  // natural ordering was requested
  // Numeric storage for L (supernodal LLᵀ).
  if (!cholmod_change_factor(CHOLMOD_REAL, 1, 1, 1, 1, s.L, c) || s.L->x == nullptr) {
    throw core::InputError(
        fmt::format("CholmodSolver: cannot allocate the factor (CHOLMOD status {})", c->status));
  }
  s.nsuper = static_cast<int>(s.L->nsuper);
  s.super = static_cast<const int*>(s.L->super);
  s.pi = static_cast<const int*>(s.L->pi);
  s.px = static_cast<const int*>(s.L->px);
  s.ls = static_cast<const int*>(s.L->s);
  s.lx = static_cast<double*>(s.L->x);
  advise_huge_pages(s.lx, sizeof(double) * s.L->xsize);
  s.super_map.assign(static_cast<std::size_t>(n), 0);
  for (int k = 0; k < s.nsuper; ++k) {
    for (int j = s.super[k]; j < s.super[k + 1]; ++j) s.super_map[static_cast<std::size_t>(j)] = k;
    s.max_below = std::max(s.max_below, (s.pi[k + 1] - s.pi[k]) - (s.super[k + 1] - s.super[k]));
  }
  s.all_forward.resize(static_cast<std::size_t>(s.nsuper));
  s.all_backward.resize(static_cast<std::size_t>(s.nsuper));
  for (int k = 0; k < s.nsuper; ++k) {
    s.all_forward[static_cast<std::size_t>(k)] = k;
    s.all_backward[static_cast<std::size_t>(k)] = s.nsuper - 1 - k;
  }
  s.map.assign(static_cast<std::size_t>(n), 0);
  s.relmap.assign(static_cast<std::size_t>(n), 0);
  s.head.assign(static_cast<std::size_t>(s.nsuper), kEmpty);
  s.next.assign(static_cast<std::size_t>(s.nsuper), kEmpty);
  s.lpos.assign(static_cast<std::size_t>(s.nsuper), 0);
  // The single-dgemm update also fills the upper triangle of its top block:
  // size the buffer for the full ndrow2 × ndrow1 (CHOLMOD's maxcsize counts it).
  s.c.assign(std::max<std::size_t>(s.L->maxcsize, 1), 0.0);
  advise_huge_pages(s.c.data(), sizeof(double) * s.c.size());
  s.inv_offset.assign(static_cast<std::size_t>(s.nsuper), kNoInverse);
  std::size_t inv_size = 0;
  std::size_t tmp_size = static_cast<std::size_t>(8) * kInverseMaxCols;
  for (int k = 0; k < s.nsuper; ++k) {
    const int nscol = s.super[k + 1] - s.super[k];
    if (nscol <= kInverseMaxCols) {
      s.inv_offset[static_cast<std::size_t>(k)] = inv_size;
      inv_size += static_cast<std::size_t>(nscol) * static_cast<std::size_t>(nscol);
      const int nbelow = (s.pi[k + 1] - s.pi[k]) - nscol;
      tmp_size = std::max(tmp_size, static_cast<std::size_t>(nbelow) * static_cast<std::size_t>(nscol));
    }
  }
  s.inv.assign(std::max<std::size_t>(inv_size, 1), 0.0);
  s.tmp.assign(tmp_size, 0.0);
  s.e.assign(static_cast<std::size_t>(8) * static_cast<std::size_t>(std::max(1, s.max_below)), 0.0);
}

CholmodSolver::~CholmodSolver() = default;
CholmodSolver::CholmodSolver(CholmodSolver&&) noexcept = default;
CholmodSolver& CholmodSolver::operator=(CholmodSolver&&) noexcept = default;

FactorStatus CholmodSolver::factorize(std::span<const double> values) noexcept {
  Impl& s = *impl_;
  s.factorized = false;
  if (values.size() != s.A.nzmax) return FactorStatus::kFailed;
  const FactorStatus status = s.numeric == NumericFactorization::kSoftgrasp
                                  ? s.numeric_softgrasp(values.data())
                                  : s.numeric_cholmod(const_cast<double*>(values.data()));
  if (status == FactorStatus::kOk) {
    s.factorized = true;
    s.failed_column = s.n;
  }
  return status;
}

bool CholmodSolver::solve_transposed(double* bt, int ld) noexcept {
  Impl& s = *impl_;
  return s.solve_in_place(bt, ld, s.all_forward.data(), s.nsuper, s.all_backward.data(), s.nsuper);
}

bool CholmodSolver::solve_transposed(double* bt, int ld, const Plan& plan) noexcept {
  return impl_->solve_in_place(bt, ld, plan.forward.data(), static_cast<int>(plan.forward.size()),
                               plan.backward.data(), static_cast<int>(plan.backward.size()));
}

CholmodSolver::Plan CholmodSolver::plan(std::span<const int> rhs_dofs,
                                        std::span<const int> result_dofs) const {
  const Impl& s = *impl_;
  auto closure = [&](std::span<const int> dofs) {
    std::vector<char> mark(static_cast<std::size_t>(s.nsuper), 0);
    for (int dof : dofs) {
      if (dof < 0 || dof >= s.n)
        throw core::InputError(fmt::format("CholmodSolver::plan: DOF {} out of range", dof));
      for (int k = s.super_map[static_cast<std::size_t>(dof)];
           k != kEmpty && mark[static_cast<std::size_t>(k)] == 0; k = s.parent(k)) {
        mark[static_cast<std::size_t>(k)] = 1;
      }
    }
    return mark;
  };
  auto entries = [&](int k) {
    return static_cast<double>(s.pi[k + 1] - s.pi[k]) * static_cast<double>(s.super[k + 1] - s.super[k]);
  };
  double total = 0.0;
  for (int k = 0; k < s.nsuper; ++k) total += entries(k);
  Plan p;
  const std::vector<char> f = closure(rhs_dofs);
  double fe = 0.0;
  for (int k = 0; k < s.nsuper; ++k) {
    if (f[static_cast<std::size_t>(k)] != 0) {
      p.forward.push_back(k);
      fe += entries(k);
    }
  }
  double be = 0.0;
  if (result_dofs.empty()) {
    p.backward = s.all_backward;
    be = total;
  } else {
    const std::vector<char> b = closure(result_dofs);
    for (int k = s.nsuper - 1; k >= 0; --k) {
      if (b[static_cast<std::size_t>(k)] != 0) {
        p.backward.push_back(k);
        be += entries(k);
      }
    }
  }
  p.forward_fraction = fe / total;
  p.backward_fraction = be / total;
  return p;
}

bool CholmodSolver::solve(const double* b, double* x, int nrhs) noexcept {
  Impl& s = *impl_;
  if (!s.factorized || nrhs <= 0 || b == nullptr || x == nullptr) return false;
  RhsSlot* slot = s.find_slot(nrhs);
  if (slot == nullptr) {
    try {
      prepare_solve(nrhs);
    } catch (...) {
      return false;
    }
    slot = s.find_slot(nrhs);
    if (slot == nullptr) return false;
  }
  const int n = s.n;
  const auto ld = static_cast<std::size_t>(slot->ld);
  double* yt = slot->yt.data();
  for (int j = 0; j < n; ++j) {
    double* row = yt + static_cast<std::size_t>(j) * ld;
    for (int r = 0; r < nrhs; ++r) {
      row[r] = b[static_cast<std::size_t>(r) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j)];
    }
  }
  if (!s.solve_in_place(yt, slot->ld, s.all_forward.data(), s.nsuper, s.all_backward.data(), s.nsuper))
    return false;
  for (int r = 0; r < nrhs; ++r) {
    double* col = x + static_cast<std::size_t>(r) * static_cast<std::size_t>(n);
    for (int j = 0; j < n; ++j) col[j] = yt[static_cast<std::size_t>(j) * ld + static_cast<std::size_t>(r)];
  }
  return true;
}

void CholmodSolver::prepare_solve(int nrhs) {
  Impl& s = *impl_;
  if (nrhs <= 0) throw core::InputError("CholmodSolver::prepare_solve: nrhs must be positive");
  const int ld = padded_rhs_count(nrhs);
  const std::size_t e_needed =
      static_cast<std::size_t>(ld) * static_cast<std::size_t>(std::max(1, s.max_below));
  if (s.e.size() < e_needed) s.e.assign(e_needed, 0.0);
  const std::size_t tmp_needed = static_cast<std::size_t>(ld) * kInverseMaxCols;
  if (s.tmp.size() < tmp_needed) s.tmp.assign(tmp_needed, 0.0);
  if (s.find_slot(nrhs) != nullptr) return;
  RhsSlot* slot = s.find_slot(0);
  if (slot == nullptr) {
    slot = &s.slots[static_cast<std::size_t>(s.next_evict)];
    s.next_evict = (s.next_evict + 1) % static_cast<int>(s.slots.size());
  }
  slot->ld = ld;
  slot->yt.assign(static_cast<std::size_t>(ld) * static_cast<std::size_t>(s.n), 0.0);
  advise_huge_pages(slot->yt.data(), sizeof(double) * slot->yt.size());
  slot->nrhs = nrhs;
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

int CholmodSolver::size() const { return impl_->n; }
bool CholmodSolver::is_factorized() const { return impl_->factorized; }
double CholmodSolver::factor_flops() const { return impl_->flops; }
double CholmodSolver::nnz_l() const { return impl_->lnz; }
int CholmodSolver::num_supernodes() const { return impl_->nsuper; }
int CholmodSolver::failed_column() const { return impl_->failed_column; }
std::size_t CholmodSolver::arena_fallbacks() const { return impl_->arena.fallbacks; }
std::span<const double> CholmodSolver::factor_values() const { return {impl_->lx, impl_->L->xsize}; }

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
