#include "allocation_counter.hpp"

#include <atomic>
#include <cstdlib>

extern "C" {
void* __real_malloc(std::size_t);
void* __real_calloc(std::size_t, std::size_t);
void* __real_realloc(void*, std::size_t);
void* __real_aligned_alloc(std::size_t, std::size_t);
int __real_posix_memalign(void**, std::size_t, std::size_t);
}

namespace {
std::atomic<bool> counting{false};
std::atomic<std::size_t> count{0};
std::atomic<std::size_t> largest{0};
void note(std::size_t bytes) {
  if (!counting.load(std::memory_order_relaxed)) return;
  count.fetch_add(1, std::memory_order_relaxed);
  std::size_t seen = largest.load(std::memory_order_relaxed);
  while (bytes > seen && !largest.compare_exchange_weak(seen, bytes, std::memory_order_relaxed)) {
  }
}
}  // namespace

extern "C" {
void* __wrap_malloc(std::size_t n) {
  note(n);
  return __real_malloc(n);
}
void* __wrap_calloc(std::size_t n, std::size_t s) {
  note(n * s);
  return __real_calloc(n, s);
}
void* __wrap_realloc(void* p, std::size_t n) {
  note(n);
  return __real_realloc(p, n);
}
void* __wrap_aligned_alloc(std::size_t a, std::size_t n) {
  note(n);
  return __real_aligned_alloc(a, n);
}
int __wrap_posix_memalign(void** p, std::size_t a, std::size_t n) {
  note(n);
  return __real_posix_memalign(p, a, n);
}
}

namespace rths::test {

void start_counting_allocations() {
  count.store(0);
  largest.store(0);
  counting.store(true);
}

std::size_t stop_counting_allocations() {
  counting.store(false);
  return count.load();
}

std::size_t largest_allocation() { return largest.load(); }

}  // namespace rths::test
