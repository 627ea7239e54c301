# One warning set for every target of the project.
add_library(rths_warnings INTERFACE)
target_compile_options(rths_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align -Wunused
  # -Wnull-dereference is left out: GCC 12 reports false positives inside std::vector at -O3.
  -Woverloaded-virtual -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
if(RTHS_WERROR)
  target_compile_options(rths_warnings INTERFACE -Werror)
endif()
