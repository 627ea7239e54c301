# The bare-metal example: the controller firmware ticking over a CAN controller's registers on a
# recorded ground motion. On the cortex-m4 preset: an image for qemu-system-arm -M mps2-an386;
# on the host: the same program with Scalar = double, the reference the image is compared with.
set(RTHS_EXAMPLE_RECORD "${PROJECT_SOURCE_DIR}/data/ground_motions/elcentro_1940_ns_chopra.csv"
    CACHE FILEPATH "Ground-motion CSV (time_s,accel_g) embedded in the bare-metal example")
if(NOT EXISTS "${RTHS_EXAMPLE_RECORD}")
  message(FATAL_ERROR "RTHS_EXAMPLE_RECORD: no ground-motion record at ${RTHS_EXAMPLE_RECORD}")
endif()
set(_record_header "${CMAKE_CURRENT_BINARY_DIR}/generated/el_centro_record.hpp")
add_custom_command(OUTPUT "${_record_header}"
  COMMAND ${CMAKE_COMMAND} -DIN=${RTHS_EXAMPLE_RECORD} -DOUT=${_record_header} -P ${CMAKE_CURRENT_SOURCE_DIR}/make_record_header.cmake
  DEPENDS "${RTHS_EXAMPLE_RECORD}" ${CMAKE_CURRENT_SOURCE_DIR}/make_record_header.cmake
  COMMENT "Embedding the ground-motion record in the bare-metal example")
add_custom_target(rths_example_record DEPENDS "${_record_header}")

option(RTHS_EXAMPLE_FIXED_POINT "The bare-metal example's controller in Q31.32 fixed point (for a core without FPU)" OFF)
if(RTHS_BARE_METAL)
  add_executable(rths-m4-example m4_main.cpp startup.cpp)
  if(RTHS_EXAMPLE_FIXED_POINT)
    target_compile_definitions(rths-m4-example PRIVATE RTHS_EXAMPLE_FIXED_POINT)
  endif()
  target_link_options(rths-m4-example PRIVATE -T${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld -nostartfiles
                      -Wl,--gc-sections -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/rths-m4-example.map)
  set_target_properties(rths-m4-example PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld)
else()
  add_executable(rths-m4-example-host host_main.cpp)
endif()
foreach(t rths-m4-example rths-m4-example-host)
  if(TARGET ${t})
    add_dependencies(${t} rths_example_record)
    target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
    target_link_libraries(${t} PRIVATE rths_firmware rths_warnings)
  endif()
endforeach()
