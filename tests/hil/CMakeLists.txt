# HIL tests: each boots a qemu VM with Debian's kernel and vcan0 (tests/hil/vm/README.md).
#   ctest -L hil
# hil.vm_prepare (a fixture of the others) runs tests/hil/vm/prepare.sh: it installs the Debian
# packages the VM needs and fetches Debian's kernel into the cache the first time, and then only
# checks. Configure with -DRTHS_HIL=OFF to leave the HIL tests out.
option(RTHS_HIL "Register the HIL tests (ctest -L hil): qemu VM with Debian's kernel and vcan" ON)
if(NOT RTHS_HIL)
  return()
endif()

set(_vm "${CMAKE_CURRENT_SOURCE_DIR}/vm")

add_test(NAME hil.vm_prepare COMMAND bash "${_vm}/prepare.sh")
set_tests_properties(hil.vm_prepare PROPERTIES
  LABELS hil TIMEOUT 1200 FIXTURES_SETUP hil_vm)

# CAN frames over vcan0 (can-utils and raw sockets), a C++ program, the lateness probe.
add_test(NAME hil.vm_smoke
  COMMAND bash "${_vm}/smoke.sh" --work "${CMAKE_CURRENT_BINARY_DIR}/vm_smoke")
set_tests_properties(hil.vm_smoke PROPERTIES
  LABELS hil TIMEOUT 600 FIXTURES_REQUIRED hil_vm)

# The harness's exit codes: script exit code, timeout, module failure, boot failure, usage.
add_test(NAME hil.vm_failure_modes
  COMMAND bash "${_vm}/smoke.sh" --failure-modes --work "${CMAKE_CURRENT_BINARY_DIR}/vm_failure_modes")
set_tests_properties(hil.vm_failure_modes PROPERTIES
  LABELS hil TIMEOUT 900 FIXTURES_REQUIRED hil_vm)

# The SocketCAN port's unit tests on a real vcan0.
add_test(NAME hil.socketcan_unit
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/socketcan_unit.sh" --bin "${CMAKE_BINARY_DIR}" --work "${CMAKE_CURRENT_BINARY_DIR}/socketcan_unit")
set_tests_properties(hil.socketcan_unit PROPERTIES LABELS hil TIMEOUT 600 FIXTURES_REQUIRED hil_vm)

# Issue 4 acceptance, the paper's 2-DOF model: rths-controller and rths-actuator over vcan0 in the VM.
foreach(case agree trip faults agree_sweep trip_sweep)
  add_test(NAME hil.paper_${case}
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/paper_hil.sh" --bin "${CMAKE_BINARY_DIR}" --case ${case}
            --work "${CMAKE_CURRENT_BINARY_DIR}/paper_${case}")
  set_tests_properties(hil.paper_${case} PROPERTIES LABELS hil TIMEOUT 900 FIXTURES_REQUIRED hil_vm)
endforeach()

# The logs in can-utils (canplayer, log2asc), python-can and rths-log; replay onto vcan0.
add_test(NAME hil.log_tools
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/log_tools.sh" --bin "${CMAKE_BINARY_DIR}" --work "${CMAKE_CURRENT_BINARY_DIR}/log_tools")
set_tests_properties(hil.log_tools PROPERTIES LABELS hil TIMEOUT 600 FIXTURES_REQUIRED hil_vm)

# A virtual Table 5: the HIL instability delay of the experiment frame for three numerical masses,
# bisected (7 VM boots), beside rths-analyze's discrete tau_cr (docs/validation.md); and (issue 17)
# mN = 25 kg behind a first-order 5 ms servo, beside the rig-loop method's tau_cr.
add_test(NAME hil.table5
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/table5_hil.py" --bin "${CMAKE_BINARY_DIR}" --steps 7
          --servo-mass 25 --servo-time-constant-s 0.005 --work "${CMAKE_CURRENT_BINARY_DIR}/table5")
# COST (seconds in a clean-clone gate, rounded up): ctest -j2 starts the longest tests first, and
# a clean clone has no timing history of its own (Testing/Temporary/CTestCostData.txt).
set_tests_properties(hil.table5 PROPERTIES LABELS hil TIMEOUT 1800 FIXTURES_REQUIRED hil_vm COST 600)

# Issue 19 over vcan: J1 of HIL runs at three delays, each controller log replayed by rths-log
# evaluate (the same commands, the same J1-J5 as the controller's summary), and a virtual Table 6
# (C-1, C-4, C-6, C-10 at 22/2048 s) evaluated from the logs: one boot, 11 runs (docs/validation.md).
add_test(NAME hil.evaluation
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/evaluation_hil.py" --bin "${CMAKE_BINARY_DIR}" --work "${CMAKE_CURRENT_BINARY_DIR}/evaluation")
set_tests_properties(hil.evaluation PROPERTIES LABELS hil TIMEOUT 1800 FIXTURES_REQUIRED hil_vm COST 400)

# Issue 20: two actuators with their own delays over vcan0, a limit with a threshold per actuator:
# the point inside its box completes, the point outside the stable region trips (region_hil.py).
add_test(NAME hil.two_actuators
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/region_hil.py" --bin "${CMAKE_BINARY_DIR}" --work "${CMAKE_CURRENT_BINARY_DIR}/two_actuators")
set_tests_properties(hil.two_actuators PROPERTIES LABELS hil TIMEOUT 900 FIXTURES_REQUIRED hil_vm)

# run-in-vm.sh --mode native|auto, tested on a kernel that has vcan: inside the VM.
add_test(NAME hil.native_mode
  COMMAND bash "${_vm}/native_mode.sh" --work "${CMAKE_CURRENT_BINARY_DIR}/native_mode")
set_tests_properties(hil.native_mode PROPERTIES LABELS hil TIMEOUT 600 FIXTURES_REQUIRED hil_vm)

# Issue 6, point 4: rths-controller and rths-actuator over vcan0 in the VM, each under valgrind's
# memcheck (dt = 40/2048 s, no tick budget: see the script); no memcheck error, no definite leak, COMPLETED.
add_test(NAME hil.valgrind
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/valgrind_hil.sh" --bin "${CMAKE_BINARY_DIR}" --work "${CMAKE_CURRENT_BINARY_DIR}/valgrind")
set_tests_properties(hil.valgrind PROPERTIES LABELS hil TIMEOUT 1800 FIXTURES_REQUIRED hil_vm)

# rths-controller --stream (the record fed through the firmware's StreamedGroundMotion ring by a
# feeder thread) against the preloaded record: the same ground sample every tick, the same run.
add_test(NAME hil.stream
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/stream_hil.sh" --bin "${CMAKE_BINARY_DIR}" --work "${CMAKE_CURRENT_BINARY_DIR}/stream")
set_tests_properties(hil.stream PROPERTIES LABELS hil TIMEOUT 900 FIXTURES_REQUIRED hil_vm)

# Issue 6, point 5: a soak, 600 s of virtual time at 2048 Hz over vcan0 in the VM, both nodes logging
# every frame: COMPLETED, no deadline miss, no lost log record, every frame accounted for.
add_test(NAME hil.soak
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/soak_hil.sh" --bin "${CMAKE_BINARY_DIR}" --work "${CMAKE_CURRENT_BINARY_DIR}/soak")
set_tests_properties(hil.soak PROPERTIES LABELS "hil;soak" TIMEOUT 3600 FIXTURES_REQUIRED hil_vm)

# The fault matrix of docs/safety.md over vcan0: one run per fault in one boot, reactions and
# frame accounting checked by check_fault_matrix_hil.py.
add_test(NAME hil.fault_matrix
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/fault_matrix_hil.sh" --bin "${CMAKE_BINARY_DIR}" --work "${CMAKE_CURRENT_BINARY_DIR}/fault_matrix")
set_tests_properties(hil.fault_matrix PROPERTIES LABELS hil TIMEOUT 900 FIXTURES_REQUIRED hil_vm)

# Issue 7: the multi-rate loop (Delta t = 10/2048 s, commands at 1/2048 s) over vcan0: the interlock
# with a multi-rate limit, and the instability delay bisected against the multi-rate tau_cr.
add_test(NAME hil.multi_rate
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/multi_rate_hil.py" --bin "${CMAKE_BINARY_DIR}" --steps 7
          --work "${CMAKE_CURRENT_BINARY_DIR}/multi_rate")
set_tests_properties(hil.multi_rate PROPERTIES LABELS hil TIMEOUT 1800 FIXTURES_REQUIRED hil_vm COST 300)
