// Replaces every global operator new / delete of the test executable that includes it with a
// counting one, for the real-time tests ("the frame path does not allocate"). Include it in one
// translation unit per executable. Every form is replaced, each new beside its delete: sanitizer
// runtimes provide all forms themselves, so a form left out would pair their allocator with ours.
#pragma once
#if defined(__GNUC__) && !defined(__clang__)
// The replacements take their memory from malloc, so free is the matching release; GCC cannot
// see that across the replacement and warns.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace counting_new {
inline std::atomic<long> allocations{0}; // every operator new since the program started

inline void* allocate(std::size_t n, std::size_t align, bool throws) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  const std::size_t size = n ? (n + align - 1) / align * align : align;
  void* p = align > alignof(std::max_align_t) ? std::aligned_alloc(align, size) : std::malloc(size);
  if (!p && throws) throw std::bad_alloc();
  return p;
}
constexpr std::size_t kPlain = 1;
} // namespace counting_new

void* operator new(std::size_t n) { return counting_new::allocate(n, counting_new::kPlain, true); }
void* operator new[](std::size_t n) {
  return counting_new::allocate(n, counting_new::kPlain, true);
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  return counting_new::allocate(n, counting_new::kPlain, false);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return counting_new::allocate(n, counting_new::kPlain, false);
}
void* operator new(std::size_t n, std::align_val_t a) {
  return counting_new::allocate(n, static_cast<std::size_t>(a), true);
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return counting_new::allocate(n, static_cast<std::size_t>(a), true);
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counting_new::allocate(n, static_cast<std::size_t>(a), false);
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counting_new::allocate(n, static_cast<std::size_t>(a), false);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
