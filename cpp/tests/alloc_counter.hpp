#pragma once
// Counts heap allocations of the test executable that includes this header (from exactly one translation
// unit): the global operator new family is replaced, and so is malloc (Eigen allocates through
// std::malloc, not operator new), forwarding to glibc's __libc_* entry points. Used to prove that the
// solve paths allocate nothing once sized.
#include <atomic>
#include <cstddef>
#include <new>

// AddressSanitizer replaces the allocators itself: counting is then unavailable (and the tests that need
// it say so instead of checking).
#if defined(__SANITIZE_ADDRESS__)
#define AEROQP_ALLOC_COUNTING 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define AEROQP_ALLOC_COUNTING 0
#endif
#endif
#ifndef AEROQP_ALLOC_COUNTING
#define AEROQP_ALLOC_COUNTING 1
#endif

#if AEROQP_ALLOC_COUNTING
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}

#endif

namespace aeroqp_test {
/// Calls of any operator new since the start of the program.
inline std::atomic<long>& new_calls() {
  static std::atomic<long> n{0};
  return n;
}
/// Calls of malloc, calloc, realloc and the aligned allocators since the start of the program.
inline std::atomic<long>& malloc_calls() {
  static std::atomic<long> n{0};
  return n;
}
/// Both counters together.
inline long allocations() { return new_calls().load() + malloc_calls().load(); }
}  // namespace aeroqp_test

#if AEROQP_ALLOC_COUNTING
extern "C" {
void* malloc(std::size_t size) {
  ++aeroqp_test::malloc_calls();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  ++aeroqp_test::malloc_calls();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  ++aeroqp_test::malloc_calls();
  return __libc_realloc(p, size);
}
void* aligned_alloc(std::size_t align, std::size_t size) {
  ++aeroqp_test::malloc_calls();
  return __libc_memalign(align, size);
}
void* memalign(std::size_t align, std::size_t size) {
  ++aeroqp_test::malloc_calls();
  return __libc_memalign(align, size);
}
int posix_memalign(void** out, std::size_t align, std::size_t size) {
  ++aeroqp_test::malloc_calls();
  *out = __libc_memalign(align, size);
  return *out ? 0 : 12;  // ENOMEM
}
void free(void* p) { __libc_free(p); }
}

void* operator new(std::size_t size) {
  ++aeroqp_test::new_calls();
  if (void* p = __libc_malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, std::align_val_t align) {
  ++aeroqp_test::new_calls();
  if (void* p = __libc_memalign(static_cast<std::size_t>(align), size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t align) { return operator new(size, align); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
#endif
