# rths_rig: what the rig programs share with the emulation: the actuator node with its specimen and
# servo, the ground motion, candump logs with their sidecars, frame decoding, and the evaluation of
# a run (run_evaluation, from rths-sim's history.csv: history_file). It links the file formats
# (rths_formats), not the analysis.
set(RTHS_RIG_SOURCES actuator_node.cpp specimen.cpp servo_actuator.cpp excitation.cpp excitation_tick.cpp record_file.cpp candump_log.cpp
  candump_sidecar.cpp dbc_writer.cpp frame_decoder.cpp run_evaluation.cpp run_report.cpp history_file.cpp)
list(TRANSFORM RTHS_RIG_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/src/)
add_library(rths_rig STATIC ${RTHS_RIG_SOURCES})
# The shipped DBC, compiled in for `rths-log dbc` (dbc_writer.hpp); a change to it reconfigures.
file(READ ${PROJECT_SOURCE_DIR}/firmware/protocol/rths.dbc RTHS_PROTOCOL_DBC)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/firmware/protocol/rths.dbc)
configure_file(src/protocol_dbc_text.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/protocol_dbc_text.hpp @ONLY)
target_include_directories(rths_rig PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(rths_rig PUBLIC rths_formats rths_firmware rths_hal_candump rths_hal_linux Eigen3::Eigen PRIVATE rths_warnings)
rths_precompile_headers(rths_rig <Eigen/Dense> <nlohmann/json.hpp>)

# rths_sim: the offline emulation of whole tests (paper, rig and bus mode), every other src/*.cpp
# except the rths-sim entry point src/main.cpp.
file(GLOB RTHS_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM RTHS_SIM_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp ${RTHS_RIG_SOURCES})

add_library(rths_sim STATIC ${RTHS_SIM_SOURCES})
target_include_directories(rths_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rths_sim PUBLIC rths_rig rths_analysis rths_firmware rths_hal_candump PRIVATE rths_warnings)
rths_precompile_headers(rths_sim <Eigen/Dense> <nlohmann/json.hpp>)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)
  add_executable(rths-sim src/main.cpp)
  target_link_libraries(rths-sim PRIVATE rths_sim CLI11::CLI11 rths_warnings)
  install(TARGETS rths-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# The two programs of a rig on Linux: the controller firmware over SocketCAN, and the actuator node
# that carries the physical substructure (the HIL tests run both over vcan); and the log tool.
# They link rths_rig (the formats, the firmware, the rig's simulated parts), not the analysis.
if(TARGET rths_hal_linux)
  add_executable(rths-controller controller/main.cpp)
  target_link_libraries(rths-controller PRIVATE rths_sim rths_hal_linux CLI11::CLI11 rths_warnings)
  add_executable(rths-actuator actuator/main.cpp)
  target_link_libraries(rths-actuator PRIVATE rths_rig rths_hal_linux CLI11::CLI11 rths_warnings)
  add_executable(rths-log log/main.cpp)
  target_link_libraries(rths-log PRIVATE rths_sim rths_hal_linux CLI11::CLI11 rths_warnings)
  install(TARGETS rths-controller rths-actuator rths-log RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
