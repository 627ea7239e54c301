# Every dependency comes from a Debian 12 package (scripts/setup.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)           # libeigen3-dev

if(NOT RTHS_BARE_METAL)
  find_package(PkgConfig REQUIRED)
  find_package(nlohmann_json 3.10 REQUIRED)           # nlohmann-json3-dev
  find_package(CLI11 2.1 REQUIRED)                    # libcli11-dev
  pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)   # libtomlplusplus-dev
  if(RTHS_BUILD_TESTS)
    pkg_check_modules(CPPUTEST REQUIRED IMPORTED_TARGET cpputest)   # cpputest
  endif()
endif()
