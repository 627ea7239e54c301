#pragma once
// What the fuzz targets share: a property check that aborts (libFuzzer then saves the input as a
// crash) with a message, in every build type; assert() would vanish under NDEBUG.

#include <cstdio>
#include <cstdlib>

#define RTHS_FUZZ_CHECK(cond)                                                         \
  do {                                                                                \
    if (!(cond)) {                                                                    \
      std::fprintf(stderr, "%s:%d: property violated: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                   \
    }                                                                                 \
  } while (0)
