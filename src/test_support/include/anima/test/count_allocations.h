#pragma once
// Counting heap allocations, for the tests that check a per-frame path allocates nothing.
// Include it in exactly one source file of a test binary of its own: it replaces the global
// operator new and delete (the plain and nothrow forms, so that sanitizers never see a block
// allocated by one and freed by the other).
//
//   anima::test::AllocationCount count;   // counting from here
//   ... the per-frame calls ...
//   EXPECT_EQ(count.stop(), 0);
#include <atomic>
#include <cstdlib>
#include <new>

namespace anima::test::detail {
inline std::atomic<bool> counting{false};
inline std::atomic<long> allocations{0};
inline void* allocate(std::size_t n) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
}  // namespace anima::test::detail

// GCC 12 flags free() in a replaced operator delete as mismatched with new: a false positive,
// since these operators allocate with malloc.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (void* p = anima::test::detail::allocate(n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return anima::test::detail::allocate(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace anima::test {

// Counts the allocations between its construction and stop().
class AllocationCount {
 public:
  AllocationCount() {
    detail::allocations = 0;
    detail::counting = true;
  }
  ~AllocationCount() { detail::counting = false; }
  long stop() {
    detail::counting = false;
    return detail::allocations.load();
  }
};

}  // namespace anima::test
