#!/usr/bin/env bash
# The fault matrix of docs/safety.md over a real bus: rths-controller and rths-actuator over vcan0
# inside the qemu VM, one run per fault, all in one boot. The paper's 2-DOF model at 1/2048 s,
# El Centro 0.5 g, 2 ms delay, 2.5 s runs, interlock off (the faults, not tau_cr, are under test);
# the protections of the controller's own (command envelope, instability detector, frozen sensor)
# with the settings or the compensation that provoke them.
# tests/hil/check_fault_matrix_hil.py checks each run's reaction and that both candump logs and
# the counters account for every frame.
#   fault_matrix_hil.sh --bin BUILD_DIR --work DIR
# The bus-off case injects controller error frames onto vcan0 with cansend (CAN_ERR_BUSOFF, then
# CAN_ERR_RESTARTED 50 ms later), as a CAN driver reports them: vcan itself has no error states.
set -euo pipefail
. "$(dirname "$0")/lib.sh"
hil_args fault_matrix_hil.sh "" "$@"
[ ${#hil_rest[@]} -eq 0 ] || { echo "fault_matrix_hil.sh: unknown argument ${hil_rest[0]}" >&2; exit 2; }

# name|actuator delay [s]|rths-actuator fault options|rths-controller options (the reactions are
# in check_fault_matrix_hil.py; --interlock off unless the options say otherwise)
cases=(
  "drop1|0.002|--drop-rate 0.01|"
  "drop5|0.002|--drop-rate 0.05|"
  "drop20|0.002|--drop-rate 0.20|"
  "crc|0.002|--corrupt-rate 0.05|"
  "jump|0.002|--counter-jump-at 1.0,5|"
  "duplicate|0.002|--duplicate-rate 0.05|"
  "frozen|0.002|--counter-frozen-at 1.0|"
  "restart|0.002|--restart-at 1.0|"
  "nan_force|0.002|--force-nan-at 1.0|"
  "range_force|0.002|--force-offset 1.0,100|"
  "bus_off|0.002||"
  "stuck|0.002|--stuck-at 1.0|"
  "velocity|0.002||--velocity-limit-mps 0.3"
  "acceleration|0.002||--acceleration-limit-mps2 2"
  "chatter|0.008||--compensation poly:3 --compensated-delay-s 0.008"
  "arm_refused|0.008||--compensation poly:3 --compensated-delay-s 0.008 --interlock on --limit \$RTHS_HIL_FILES/limit.json"
  "chatter16|0.016||--compensation poly:2 --compensated-delay-s 0.016"
  "poly1_interlock|0.008||--compensation poly:1 --compensated-delay-s 0.008 --interlock on --limit \$RTHS_HIL_FILES/limit_poly1.json"
  "poly1_ramp|0.008|--ramp 0.020,0.5,2.0|--compensation poly:1 --compensated-delay-s 0.008 --interlock on --limit \$RTHS_HIL_FILES/limit_poly1.json"
)
# The paper's limit at this tick with a 1 ms margin, for the case with the interlock on: a limit of
# the uncompensated loop, which a poly:3 controller may not arm with (no limit certifies poly:3 at
# 8 ms: it is unstable there). That controller exits before it opens the bus, so no node runs.
"$bin/analysis_tool/rths-analyze" limit "$model" --dt "$dt" --margin-s 0.001 --out "$work/limit.json" >/dev/null
# The poly:1 loop at 8 ms, certified (stable actuator delays 1.70-13.58 ms): it arms and runs, and a
# delay ramp out of the interval trips on the actuator delay estimate.
"$bin/analysis_tool/rths-analyze" limit "$model" --dt "$dt" --margin-s 0.001 --compensation poly:1 \
  --compensated-delay-s 0.008 --out "$work/limit_poly1.json" >/dev/null

{
  echo 'set -e'
  echo 'cd "$TMPDIR"'
  for c in "${cases[@]}"; do
    IFS='|' read -r name delay faults controller_options <<<"$c"
    case "$controller_options" in *--interlock*) ;; *) controller_options="--interlock off $controller_options" ;; esac
    if [ "$name" = arm_refused ]; then
      cat <<GUEST
set +e
rths-controller \$RTHS_HIL_FILES/paper_2dof.toml --can vcan0 --excitation \$RTHS_HIL_FILES/elcentro.csv --scale-g 0.5 \
  --dt $dt --duration-s 2.5 ${scale[*]} $controller_options \
  --log \$RTHS_HIL_OUT/$name.controller.log --json \$RTHS_HIL_OUT/$name.controller.json > \$RTHS_HIL_OUT/$name.controller.out 2>&1
echo \$? > \$RTHS_HIL_OUT/$name.controller.rc
set -e
GUEST
      continue
    fi
    cat <<GUEST
rths-actuator \$RTHS_HIL_FILES/paper_2dof.toml --can vcan0 --excitation \$RTHS_HIL_FILES/elcentro.csv --scale-g 0.5 \
  --delay-s $delay --dt $dt ${scale[*]} $faults \
  --log \$RTHS_HIL_OUT/$name.actuator.log --json \$RTHS_HIL_OUT/$name.actuator.json --idle-exit-s 0.3 --max-run-s 30 \
  > \$RTHS_HIL_OUT/$name.actuator.out 2>&1 &
apid=\$!
GUEST
    if [ "$name" = bus_off ]; then
      # About 1 s into the run (the controller waits for the node first): bus-off, then restarted.
      echo '( sleep 1.2; cansend vcan0 20000040#0000000000000000; sleep 0.05; cansend vcan0 20000100#0000000000000000 ) &'
    fi
    cat <<GUEST
set +e
rths-controller \$RTHS_HIL_FILES/paper_2dof.toml --can vcan0 --excitation \$RTHS_HIL_FILES/elcentro.csv --scale-g 0.5 \
  --dt $dt --duration-s 2.5 ${scale[*]} $controller_options \
  --log \$RTHS_HIL_OUT/$name.controller.log --json \$RTHS_HIL_OUT/$name.controller.json \
  --history \$RTHS_HIL_OUT/$name.history.csv > \$RTHS_HIL_OUT/$name.controller.out 2>&1
echo \$? > \$RTHS_HIL_OUT/$name.controller.rc
wait \$apid
echo \$? > \$RTHS_HIL_OUT/$name.actuator.rc
wait
set -e
GUEST
  done
  echo 'exit 0'
} > "$work/guest.sh"

hil_vm --timeout 900 --mem 1024 -- "$(command -v cansend)" "$work/limit.json" "$work/limit_poly1.json"
names=()
for c in "${cases[@]}"; do names+=("${c%%|*}"); done
/usr/bin/python3 "$here/check_fault_matrix_hil.py" --out "$work/vm/files" "${names[@]}" | tee "$work/result.txt"
exit "${PIPESTATUS[0]}"
