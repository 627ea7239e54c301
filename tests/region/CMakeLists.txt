# rths-analyze region against rig emulation with one delay per actuator (check_region_rig.py):
# six delay pairs, three inside the traced region and three outside, give the predicted verdicts.
add_test(NAME region.rig_verdicts
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_region_rig.py $<TARGET_FILE:rths-analyze> $<TARGET_FILE:rths-sim>
          $<TARGET_FILE:rths-log> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(region.rig_verdicts PROPERTIES LABELS unit TIMEOUT 300)
