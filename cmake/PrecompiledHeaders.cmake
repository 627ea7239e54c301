# Precompiled headers for the heavy third-party headers: parsing Eigen and nlohmann-json is about
# 2-3 s of every translation unit that includes them, more than compiling many of our files. Each
# target makes its own (a precompiled header must be made with the target's flags), so only the
# targets of many files have one: the libraries and the test binaries. For a program of one file
# the header costs more (about 25 s at -O1) than it saves. The firmware library and the bare-metal
# builds have none, so the firmware's own includes stay complete.
# Under ccache (CMAKE_CXX_COMPILER_LAUNCHER, as scripts/test.sh sets it) they are off by default: a
# precompiled header holds its build tree's paths, so every translation unit that uses one would
# miss the cache in a fresh clone elsewhere, where without one they hit.
if(CMAKE_CXX_COMPILER_LAUNCHER MATCHES "ccache")
  set(_rths_pch_default OFF)
else()
  set(_rths_pch_default ON)
endif()
option(RTHS_PCH "Precompile Eigen and nlohmann-json for the host targets that include them" ${_rths_pch_default})

# rths_precompile_headers(TARGET HEADER...): HEADER as <Eigen/Dense>.
function(rths_precompile_headers target)
  if(RTHS_PCH AND NOT RTHS_BARE_METAL)
    target_precompile_headers(${target} PRIVATE ${ARGN})
    if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
      # clang writes the time into a precompiled header by default, so every file that uses one
      # would miss ccache on each rebuild of the header; without it the header is the same bytes.
      target_compile_options(${target} PRIVATE "SHELL:-Xclang -fno-pch-timestamp")
    endif()
  endif()
endfunction()
