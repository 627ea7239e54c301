# Hardware abstraction: interfaces the firmware programs against (header-only), and backends.
add_library(rths_hal INTERFACE)
target_include_directories(rths_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
