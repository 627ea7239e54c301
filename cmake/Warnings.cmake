# One warning set for every target of the project.
add_library(rths_warnings INTERFACE)
target_compile_options(rths_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align -Wunused
  -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
if(RTHS_WERROR)
  target_compile_options(rths_warnings INTERFACE -Werror)
endif()
