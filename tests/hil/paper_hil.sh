#!/usr/bin/env bash
# HIL acceptance on vcan (issue 4, section 6), the paper's 2-DOF model at dt = 1/2048 s:
# rths-controller (numerical lower story) and rths-actuator (physical upper story, pure delay)
# over vcan0 inside the qemu VM (tests/hil/vm/run-in-vm.sh), against the offline rig-mode
# emulation (rths-sim) run here on the host.
#   paper_hil.sh --bin BUILD_DIR --work DIR --case agree|trip|faults
# agree:  El Centro 0.5 g, 2 ms delay, interlock on: COMPLETED, and x1 within 2 % RMS of rig mode.
# trip:   El Centro 0.5 g, 7 ms delay (above the discrete tau_cr 6.22 ms): TRIPPED before any |x1|
#         exceeds 1.5 x the no-delay peak.
# faults: 10 % feedback drops, 1 % corrupted, then 20 ms silence: the reactions of docs/safety.md, and the logs
#         account for every frame (lost + received = sent).
# agree_sweep, trip_sweep: the same as agree and trip under the paper's swept sine.
set -euo pipefail
. "$(dirname "$0")/lib.sh"
usage="--case agree|trip|faults|agree_sweep|trip_sweep"
hil_args paper_hil.sh "$usage" "$@"
case_name=""
[ ${#hil_rest[@]} -eq 2 ] && [ "${hil_rest[0]}" = --case ] && case_name="${hil_rest[1]}"
[ -n "$case_name" ] || { echo "usage: paper_hil.sh --bin BUILD_DIR --work DIR $usage" >&2; exit 2; }
duration=8

"$bin/analysis_tool/rths-analyze" limit "$model" --dt "$dt" --margin-s 0.001 --out "$work/limit.json" >/dev/null

# El Centro at 0.5 g, or the paper's swept sine (0.15 g, 1 -> 10 Hz at 0.45 Hz/s).
guest_exc="\$RTHS_HIL_FILES/elcentro.csv --scale-g 0.5"; host_exc=("$record" --scale-g 0.5)
case "$case_name" in
  agree)  delay=0.002; act_extra=""; ctl_extra="--interlock on --limit limit.json" ;;
  trip)   delay=0.007; act_extra=""; ctl_extra="--interlock on --limit limit.json" ;;
  faults) delay=0.002; act_extra="--drop-rate 0.10 --corrupt-rate 0.01 --silence 4,0.020"; ctl_extra="--interlock on --limit limit.json" ;;
  agree_sweep|trip_sweep)
    guest_exc="sine-sweep"; host_exc=(sine-sweep)
    if [ "$case_name" = agree_sweep ]; then delay=0.002; else delay=0.007; fi
    act_extra=""; ctl_extra="--interlock on --limit limit.json" ;;
  *) echo "paper_hil.sh: unknown case $case_name" >&2; exit 2 ;;
esac

cat > "$work/guest.sh" <<GUEST
set -e
cd "\$TMPDIR"
cp "\$RTHS_HIL_FILES/limit.json" .
rths-actuator \$RTHS_HIL_FILES/paper_2dof.toml --can vcan0 --excitation $guest_exc \
  --delay-s $delay --dt $dt ${scale[*]} $act_extra --log \$RTHS_HIL_OUT/actuator.log --json \$RTHS_HIL_OUT/actuator.json \
  --idle-exit-s 0.5 --max-run-s 60 > \$RTHS_HIL_OUT/actuator.out 2>&1 &
apid=\$!
set +e
rths-controller \$RTHS_HIL_FILES/paper_2dof.toml --can vcan0 --excitation $guest_exc --dt $dt \
  --duration-s $duration ${scale[*]} $ctl_extra --log \$RTHS_HIL_OUT/controller.log --json \$RTHS_HIL_OUT/controller.json \
  --history \$RTHS_HIL_OUT/controller.csv
echo "controller exit \$?" > \$RTHS_HIL_OUT/controller.rc
wait \$apid
echo "actuator exit \$?" > \$RTHS_HIL_OUT/actuator.rc
exit 0
GUEST

hil_vm --timeout 900 -- "$work/limit.json"
out="$work/vm/files"
cat "$out/controller.rc" "$out/actuator.rc"
cat "$work/vm/stdout" || true

# The offline reference: rig mode at the same delay, interlock off (same ground, same model).
"$bin/host_sim/rths-sim" emulate "$model" --mode rig --excitation "${host_exc[@]}" --delay-s "$delay" --dt "$dt" \
  --interlock off --out "$work/rig" --json > "$work/rig.stdout"
"$bin/host_sim/rths-sim" emulate "$model" --mode rig --excitation "${host_exc[@]}" --delay-s 0 --dt "$dt" \
  --interlock off --out "$work/rig0" --json > "$work/rig0.stdout"

/usr/bin/python3 "$here/check_paper_hil.py" --case "${case_name%_sweep}" --out "$out" --rig "$work/rig/history.csv" \
  --rig0 "$work/rig0/history.csv" --duration "$duration" | tee "$work/result.txt"
