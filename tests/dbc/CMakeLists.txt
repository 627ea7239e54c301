# The DBC checked by a real DBC tool: canmatrix (Debian's python3-canmatrix) decodes frames made by
# our encoders and must read the values our decoders read.
add_executable(rths-protocol-vectors protocol_vectors.cpp)
target_link_libraries(rths-protocol-vectors PRIVATE rths_firmware rths_warnings)

add_test(NAME dbc.canmatrix
  COMMAND sh -c "${_rths_test_emulator} \"$<TARGET_FILE:rths-protocol-vectors>\" > protocol_vectors.jsonl && /usr/bin/python3 \"${CMAKE_CURRENT_SOURCE_DIR}/check_dbc_with_canmatrix.py\" \"${PROJECT_SOURCE_DIR}/firmware/protocol/rths.dbc\" protocol_vectors.jsonl")
set_tests_properties(dbc.canmatrix PROPERTIES LABELS unit TIMEOUT 120 WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
