#!/usr/bin/env bash
# HIL soak (issue 6, point 5): 10 minutes of virtual time at dt = 1/2048 s with no deadline miss and
# no lost log record. rths-controller and rths-actuator over vcan0 in the qemu VM
# (tests/hil/vm/run-in-vm.sh), the paper's 2-DOF model, 2 ms actuator delay, interlock on with a
# limit artifact for this dt, both programs logging every frame (--log, candump -L) and writing --json.
#   soak_hil.sh --bin BUILD_DIR --work DIR [--duration-s S] [--preload]
# Excitation: the El Centro record at 0.5 g repeated end to end (times continuing, at its own
# 0.02 s step) to the run length, written here into the work dir; both programs read that file.
# The controller preloads it (GroundMotionBuffer<1 << 18> holds 262144 samples at the record's own
# step: 600 s at 0.02 s is 30001 samples), or, with --stream, has it fed through the firmware's
# StreamedGroundMotion ring by a feeder thread: the default here (the way a lab PC streams a long
# record to the rig, and the path a record sampled at the tick, longer than 128 s, needs);
# --preload runs the preloaded path instead.
# check_soak.py then checks the summaries and counts every frame in both logs (streamed, the logs
# are about 2.5 M lines each).
set -euo pipefail
. "$(dirname "$0")/lib.sh"
hil_args soak_hil.sh "[--duration-s S] [--preload]" "$@"
duration=600 ground_opt=--stream
set -- "${hil_rest[@]}"
while [ $# -gt 0 ]; do
  case "$1" in
    --duration-s) duration="$2"; shift 2 ;;
    --preload) ground_opt=""; shift ;;
    *) echo "soak_hil.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
t_start=$(date +%s.%N)
delay=0.002

"$bin/analysis_tool/rths-analyze" limit "$model" --dt "$dt" --margin-s 0.001 --out "$work/limit.json" >/dev/null
/usr/bin/python3 "$here/repeat_record.py" "$record" "$duration" "$work/ground.csv"

cat > "$work/guest.sh" <<GUEST
set -e
cd "\$TMPDIR"
vmstat_keys='^(thp_collapse_alloc|thp_fault_alloc|compact_stall|pgmigrate_success) '
grep -E "\$vmstat_keys" /proc/vmstat | sed 's/^/start /' > \$RTHS_HIL_OUT/vmstat.txt || true
cp "\$RTHS_HIL_FILES/limit.json" .
rths-actuator \$RTHS_HIL_FILES/paper_2dof.toml --can vcan0 --excitation \$RTHS_HIL_FILES/ground.csv --scale-g 0.5 \
  --delay-s $delay --dt $dt ${scale[*]} --log \$RTHS_HIL_OUT/actuator.log --json \$RTHS_HIL_OUT/actuator.json \
  --idle-exit-s 0.5 --max-run-s $((duration + 120)) > \$RTHS_HIL_OUT/actuator.out 2>&1 &
apid=\$!
set +e
rths-controller \$RTHS_HIL_FILES/paper_2dof.toml --can vcan0 --excitation \$RTHS_HIL_FILES/ground.csv --scale-g 0.5 \
  --dt $dt ${scale[*]} --interlock on --limit limit.json $ground_opt \
  --log \$RTHS_HIL_OUT/controller.log --json \$RTHS_HIL_OUT/controller.json > \$RTHS_HIL_OUT/controller.out 2>&1 &
cpid=\$!
# Memory every 60 s of virtual time: the guest's free memory (the logs fill its RAM) and both
# programs' peak resident sets.
while kill -0 \$cpid 2>/dev/null; do
  { cut -d' ' -f1 /proc/uptime; free -m | sed -n 2p; grep VmHWM /proc/\$cpid/status /proc/\$apid/status; } >> \$RTHS_HIL_OUT/memory.txt 2>/dev/null
  sleep 60
done &
mpid=\$!
wait \$cpid
echo "\$?" > \$RTHS_HIL_OUT/controller.rc
kill \$mpid 2>/dev/null
wait \$apid
echo "\$?" > \$RTHS_HIL_OUT/actuator.rc
# Memory: the guest's RAM (the initramfs root) holds both logs until the script ends (then /init
# copies them out).
grep -E "\$vmstat_keys" /proc/vmstat | sed 's/^/end /' >> \$RTHS_HIL_OUT/vmstat.txt || true
free -m > \$RTHS_HIL_OUT/free.txt 2>&1 || true
ls -l \$RTHS_HIL_OUT > \$RTHS_HIL_OUT/ls.txt
exit 0
GUEST

# 1536 MiB: the two logs (107 MB each) live in the guest's RAM until the script ends; measured at the
# end of a 600 s run: 216 MiB of files, 98 MiB used, the controller's peak RSS 73 MiB (its history).
hil_vm --timeout 3000 --mem 1536 -- "$work/limit.json" "$work/ground.csv=/hil/bin/ground.csv"
out="$work/vm/files"
echo "controller exit $(cat "$out/controller.rc"), actuator exit $(cat "$out/actuator.rc")"
cat "$out/controller.out" "$out/actuator.out" || true
cat "$out/free.txt" || true
tail -n 4 "$out/memory.txt" || true

/usr/bin/python3 "$here/check_soak.py" --out "$out" --duration "$duration" | tee "$work/result.txt"
rc=${PIPESTATUS[0]}
awk -v a="$t_start" -v b="$(date +%s.%N)" 'BEGIN { printf "soak wall time %.1f s\n", b - a }' | tee -a "$work/result.txt"
exit "$rc"
