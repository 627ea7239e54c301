# rths-analyze: critical time delay of a partitioned shear frame, loci, sweeps, limit artifact.
file(GLOB RTHS_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM RTHS_ANALYSIS_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)

add_library(rths_analysis STATIC ${RTHS_ANALYSIS_SOURCES})
target_include_directories(rths_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rths_analysis
  PUBLIC rths_firmware Eigen3::Eigen nlohmann_json::nlohmann_json rths_tomlplusplus
  PRIVATE rths_warnings)
rths_precompile_headers(rths_analysis <Eigen/Dense> <nlohmann/json.hpp>)

add_executable(rths-analyze src/main.cpp)
target_link_libraries(rths-analyze PRIVATE rths_analysis CLI11::CLI11 rths_warnings)
rths_precompile_headers(rths-analyze <Eigen/Dense> <nlohmann/json.hpp>)
install(TARGETS rths-analyze RUNTIME DESTINATION bin)

if(RTHS_BUILD_BENCHMARKS)
  add_executable(rths-bench-analysis bench/bench_analysis.cpp)
  target_link_libraries(rths-bench-analysis PRIVATE rths_analysis rths_warnings)
endif()
