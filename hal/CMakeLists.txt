# Hardware abstraction: interfaces the firmware programs against (header-only), and backends.
add_library(rths_hal INTERFACE)
target_include_directories(rths_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

# The candump log format (formatter and strict parser): portable, no heap, no OS calls. Used by
# the Linux log writer, the rths-log tool and the parser's fuzz target; firmware does not link it.
if(NOT RTHS_BARE_METAL)
  add_library(rths_hal_candump STATIC src/candump_format.cpp)
  target_link_libraries(rths_hal_candump PUBLIC rths_hal PRIVATE rths_warnings)
endif()

# The Linux side: SocketCAN port, monotonic clock and absolute-time tick, real-time setup, candump
# log writer. Firmware never includes or links this.
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  find_package(Threads REQUIRED)
  add_library(rths_hal_linux STATIC
    linux/src/absolute_time_tick.cpp
    linux/src/can_error_state.cpp
    linux/src/candump_log_writer.cpp
    linux/src/linux_monotonic_clock.cpp
    linux/src/realtime_setup.cpp
    linux/src/socketcan_port.cpp)
  target_include_directories(rths_hal_linux PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/linux/include)
  target_link_libraries(rths_hal_linux PUBLIC rths_hal rths_hal_candump Threads::Threads PRIVATE rths_warnings)
endif()
