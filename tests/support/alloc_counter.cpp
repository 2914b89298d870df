#include "softgrasp/test_support/alloc_counter.hpp"

#include <cerrno>
#include <cstdlib>
#include <new>

// Every allocation of the process goes through these definitions. malloc,
// calloc and realloc are interposed too (the executable's definitions take
// precedence over libc's), so C libraries such as CHOLMOD are counted; the
// real functions are reached through glibc's __libc_* entry points, which
// need no dlsym bootstrap.
namespace {
thread_local std::size_t g_thread_allocations = 0;
}  // namespace

// AddressSanitizer and ThreadSanitizer interpose malloc themselves; under
// them only operator new is counted (the zero-allocation tests still catch
// C++ allocations there).
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t size) {
  ++g_thread_allocations;
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  ++g_thread_allocations;
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  ++g_thread_allocations;
  return __libc_realloc(p, size);
}
void free(void* p) { __libc_free(p); }
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  ++g_thread_allocations;
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  ++g_thread_allocations;
  return __libc_memalign(alignment, size);
}
}
#define SOFTGRASP_COUNT_NEW_ONLY 0
#else
#define SOFTGRASP_COUNT_NEW_ONLY 1
#endif

namespace {
void* counted_malloc(std::size_t size) {
#if SOFTGRASP_COUNT_NEW_ONLY
  ++g_thread_allocations;
#endif
  return std::malloc(size == 0 ? 1 : size);
}
}  // namespace

void* operator new(std::size_t size) {
  void* p = counted_malloc(size);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t size) { return ::operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return counted_malloc(size); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept { return counted_malloc(size); }
void* operator new(std::size_t size, std::align_val_t align) {
#if SOFTGRASP_COUNT_NEW_ONLY
  ++g_thread_allocations;
#endif
  void* p = std::aligned_alloc(static_cast<std::size_t>(align), (size + static_cast<std::size_t>(align) - 1) &
                                                                    ~(static_cast<std::size_t>(align) - 1));
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t size, std::align_val_t align) { return ::operator new(size, align); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace softgrasp::test_support {

AllocationCounter::AllocationCounter() : start_(g_thread_allocations) {}
AllocationCounter::~AllocationCounter() = default;
std::size_t AllocationCounter::allocations() const { return g_thread_allocations - start_; }

}  // namespace softgrasp::test_support
