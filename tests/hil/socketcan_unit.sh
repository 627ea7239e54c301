#!/usr/bin/env bash
# The SocketCan unit-test group (real sockets on vcan0) run inside the VM: this machine's kernel has no CAN.
#   socketcan_unit.sh --bin BUILD_DIR --work DIR
set -euo pipefail
. "$(dirname "$0")/lib.sh"
hil_args socketcan_unit.sh "" "$@"
printf 'RTHS_TEST_CAN_IFACE=vcan0 rths_hal_tests -sg SocketCan -v\n' > "$work/guest.sh"
set +e
bash "$here/vm/run-in-vm.sh" --timeout 600 --out "$work/vm" --script "$work/guest.sh" --files "$bin/tests/rths_hal_tests"
rc=$?
cat "$work/vm/stdout"
exit $rc
