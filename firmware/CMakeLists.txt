# The controller firmware library: Eigen and hal/ interfaces only; nothing that allocates.
add_library(rths_firmware STATIC
  src/sha256.cpp
  src/model_hash.cpp
  src/limit_artifact.cpp
)
configure_file(include/rths/version.hpp.in ${CMAKE_BINARY_DIR}/generated/rths/version.hpp @ONLY)
target_include_directories(rths_firmware PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(rths_firmware PUBLIC Eigen3::Eigen PRIVATE rths_warnings)
