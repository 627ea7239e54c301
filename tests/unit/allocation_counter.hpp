#pragma once
// Counts heap allocations made while counting is on. The unit-test executable links with
// -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=aligned_alloc,--wrap=posix_memalign, so
// every allocation from statically linked code (ours, Eigen's inline code, CppUTest's operator
// new that all `new` goes through) passes through allocation_counter.cpp.

#include <cstddef>

namespace rths::test {

void start_counting_allocations();
// Stops counting and returns the number of allocations since start_counting_allocations().
std::size_t stop_counting_allocations();
// The largest single allocation (bytes) of the last counting period: what a reader that streams
// must keep small whatever the length of its file.
std::size_t largest_allocation();

}  // namespace rths::test
