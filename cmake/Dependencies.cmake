# Every dependency comes from a Debian 12 package (scripts/setup.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)           # libeigen3-dev

if(NOT RTHS_BARE_METAL)
  find_package(PkgConfig REQUIRED)
  find_package(nlohmann_json 3.10 REQUIRED)           # nlohmann-json3-dev
  find_package(CLI11 2.1 REQUIRED)                    # libcli11-dev
  pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)   # libtomlplusplus-dev
  add_library(rths_tomlplusplus INTERFACE)
  if(RTHS_FUZZ)
    # Fuzz builds compile toml++ into the target (its header-only mode), so the fuzzer's
    # instrumentation and the sanitizers cover the TOML parser too.
    target_include_directories(rths_tomlplusplus INTERFACE ${TOMLPP_INCLUDE_DIRS})
    target_compile_definitions(rths_tomlplusplus INTERFACE TOML_HEADER_ONLY=1)
  else()
    target_link_libraries(rths_tomlplusplus INTERFACE PkgConfig::TOMLPP)
  endif()
  if(RTHS_BUILD_TESTS)
    pkg_check_modules(CPPUTEST REQUIRED IMPORTED_TARGET cpputest)   # cpputest
  endif()
endif()
