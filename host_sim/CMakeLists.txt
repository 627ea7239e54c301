# rths_sim: host-side simulation library (ground excitation, offline emulation). Every
# src/*.cpp except the future rths-sim entry point src/main.cpp goes into the library.
file(GLOB RTHS_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)
  list(REMOVE_ITEM RTHS_SIM_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)
endif()

add_library(rths_sim STATIC ${RTHS_SIM_SOURCES})
target_include_directories(rths_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rths_sim PUBLIC rths_analysis rths_firmware rths_hal_candump PRIVATE rths_warnings)
rths_precompile_headers(rths_sim <Eigen/Dense> <nlohmann/json.hpp>)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)
  add_executable(rths-sim src/main.cpp)
  target_link_libraries(rths-sim PRIVATE rths_sim CLI11::CLI11 rths_warnings)
  install(TARGETS rths-sim RUNTIME DESTINATION bin)
endif()

# The two programs of a rig on Linux: the controller firmware over SocketCAN, and the actuator node
# that carries the physical substructure (the HIL tests run both over vcan).
if(TARGET rths_hal_linux)
  add_executable(rths-controller controller/main.cpp)
  target_link_libraries(rths-controller PRIVATE rths_sim rths_hal_linux CLI11::CLI11 rths_warnings)
  add_executable(rths-actuator actuator/main.cpp)
  target_link_libraries(rths-actuator PRIVATE rths_sim rths_hal_linux CLI11::CLI11 rths_warnings)
  add_executable(rths-log log/main.cpp)
  target_link_libraries(rths-log PRIVATE rths_sim rths_hal_linux CLI11::CLI11 rths_warnings)
  install(TARGETS rths-controller rths-actuator rths-log RUNTIME DESTINATION bin)
endif()
