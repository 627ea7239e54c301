#!/usr/bin/env bash
# HIL under valgrind (issue 6, point 4): rths-controller AND rths-actuator over vcan0 in the qemu VM
# (tests/hil/vm/run-in-vm.sh), each under memcheck, the paper's 2-DOF model, El Centro at 0.5 g,
# 2 ms actuator delay, interlock on, both logging every frame (so the log writer threads run too).
#   valgrind_hil.sh --bin BUILD_DIR --work DIR
# Passes when memcheck reports no error in either program (invalid reads or writes, uninitialised
# values used, bad frees, ... and definite leaks: --errors-for-leak-kinds=definite makes those
# errors), both exit as they should, and the controller COMPLETED. The valgrind logs are kept in
# DIR/vm/files/valgrind-*.log.
#
# Why a coarser tick and no compute budget: memcheck runs the code about 30-50x slower, and under
# -icount that is virtual time too. At 2048 Hz a tick (both programs share the guest's one CPU) takes
# longer than its period: the controller trips deadline_overrun (its budget is one tick) or
# stale_feedback. Worse, the first RUNNING ticks run code memcheck has not translated yet: they
# took 50-190 ms here. Tried: dt = 10/2048 s with the budget off, TRIPPED stale_feedback at 0.26 s
# (8 ticks of 4.9 ms without an answer while both programs translated); dt = 40/2048 s with the
# budget of one tick, TRIPPED deadline_overrun at 0.04 s (a tick computed 119 ms). So: dt = 40/2048 s
# (19.5 ms; the limit artifact built for it: tau_cr 4.76 ms, trip at 3.76 ms) and --deadline-s 0;
# lateness is still measured and printed. The run then reaches COMPLETED, so the whole path
# (configure, arm, wait, run, ramp home, summary, shutdown, the log writer threads) runs under
# memcheck. 3 s of record keeps the emulated, instrumented run short; --wait-node-s 120 leaves room
# for the actuator's start under valgrind.
set -euo pipefail
. "$(dirname "$0")/lib.sh"
hil_args valgrind_hil.sh "" "$@"
[ ${#hil_rest[@]} -eq 0 ] || { echo "valgrind_hil.sh: unknown argument ${hil_rest[0]}" >&2; exit 2; }
t_start=$(date +%s.%N)
dt=0.01953125   # 40/2048 s
duration=3
delay=0.002
vgdir=/usr/libexec/valgrind
[ -x /usr/bin/valgrind.bin ] && [ -x "$vgdir/memcheck-amd64-linux" ] \
  || { echo "valgrind_hil.sh: valgrind is not installed (tests/hil/vm/prepare.sh installs it)" >&2; exit 2; }

"$bin/analysis_tool/rths-analyze" limit "$model" --dt "$dt" --margin-s 0.001 --out "$work/limit.json" >/dev/null

# Any memcheck error, or a definitely lost block, makes valgrind exit 99 (the programs' own exit
# codes are 0-5). Possible leaks are listed in the log but are not errors (a thread's stack or
# libstdc++'s emergency pool can look like one).
vg="/usr/bin/valgrind --tool=memcheck --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite \
--show-leak-kinds=definite,possible --track-origins=yes --num-callers=30"
cat > "$work/guest.sh" <<GUEST
set -e
cd "\$TMPDIR"
cp "\$RTHS_HIL_FILES/limit.json" .
$vg --log-file=\$RTHS_HIL_OUT/valgrind-actuator.log \
  \$RTHS_HIL_FILES/rths-actuator \$RTHS_HIL_FILES/paper_2dof.toml --can vcan0 --excitation \$RTHS_HIL_FILES/elcentro.csv \
  --scale-g 0.5 --delay-s $delay --dt $dt ${scale[*]} --log \$RTHS_HIL_OUT/actuator.log --json \$RTHS_HIL_OUT/actuator.json \
  --idle-exit-s 0.5 --max-run-s 600 > \$RTHS_HIL_OUT/actuator.out 2>&1 &
apid=\$!
set +e
$vg --log-file=\$RTHS_HIL_OUT/valgrind-controller.log \
  \$RTHS_HIL_FILES/rths-controller \$RTHS_HIL_FILES/paper_2dof.toml --can vcan0 --excitation \$RTHS_HIL_FILES/elcentro.csv \
  --scale-g 0.5 --dt $dt --duration-s $duration ${scale[*]} --interlock on --limit limit.json --wait-node-s 120 --deadline-s 0 \
  --log \$RTHS_HIL_OUT/controller.log --json \$RTHS_HIL_OUT/controller.json > \$RTHS_HIL_OUT/controller.out 2>&1
echo "\$?" > \$RTHS_HIL_OUT/controller.rc
wait \$apid
echo "\$?" > \$RTHS_HIL_OUT/actuator.rc
cat /proc/uptime > \$RTHS_HIL_OUT/uptime.txt
exit 0
GUEST

# valgrind: the wrapper script, its binary (ldd's libraries come with it), and the tool files it
# loads by path: the memcheck tool (static) and the preloaded libraries, which ldd cannot see.
vgfiles=()
for f in /usr/bin/valgrind /usr/bin/valgrind.bin "$vgdir/memcheck-amd64-linux" "$vgdir/vgpreload_core-amd64-linux.so" \
         "$vgdir/vgpreload_memcheck-amd64-linux.so" "$vgdir/default.supp"; do
  vgfiles+=("$f=$f")
done
# Debian's ld.so is stripped: memcheck finds the symbols it must redirect (strlen ...) in libc6-dbg's
# detached debug file, by build id; libc's gives the suppressions and stacks their function names.
for lib in /lib64/ld-linux-x86-64.so.2 /lib/x86_64-linux-gnu/libc.so.6; do
  id=$(readelf -n "$lib" | awk '/Build ID:/ { print $3 }')
  dbg="/usr/lib/debug/.build-id/${id:0:2}/${id:2}.debug"
  [ -n "$id" ] && [ -f "$dbg" ] || { echo "valgrind_hil.sh: no debug file $dbg for $lib (libc6-dbg, tests/hil/vm/prepare.sh)" >&2; exit 2; }
  vgfiles+=("$dbg=$dbg")
done
hil_vm --timeout 1800 --mem 1024 -- "$work/limit.json" "${vgfiles[@]}"
out="$work/vm/files"
failures=0
check() {   # check OK_COMMAND... -- MESSAGE
  local msg=$1; shift
  if "$@"; then echo "ok   $msg"; else echo "FAIL $msg"; failures=$((failures + 1)); fi
}
cat "$out/controller.out" "$out/actuator.out" || true
rc_c=$(cat "$out/controller.rc") rc_a=$(cat "$out/actuator.rc")
echo "controller exit $rc_c, actuator exit $rc_a; guest uptime at the end $(cut -d' ' -f1 "$out/uptime.txt") s"
for who in controller actuator; do
  log="$out/valgrind-$who.log"
  echo "--- valgrind-$who.log:"
  grep -E "ERROR SUMMARY|definitely lost|indirectly lost|possibly lost|still reachable|in use at exit|total heap usage" "$log" || true
  # The summary of the process itself: valgrind's line for the pid it ran (==PID==).
  summary=$(grep -E "^==[0-9]+== ERROR SUMMARY: " "$log" | tail -n 1)
  check "$who: memcheck ran to its end and printed its summary" test -n "$summary"
  check "$who: ERROR SUMMARY: 0 errors" grep -qE "^==[0-9]+== ERROR SUMMARY: 0 errors from 0 contexts" <<<"$summary"
  check "$who: no definitely lost block" bash -c '! grep -qE "definitely lost: [1-9]" "$0"' "$log"
done
check "the controller exited 0 (COMPLETED), not 99 (a memcheck error) or its own error code" test "$rc_c" = 0
check "the actuator exited 0" test "$rc_a" = 0
/usr/bin/python3 - "$out" "$duration" <<'PY' || failures=$((failures + 1))
import json, sys
out, duration = sys.argv[1], float(sys.argv[2])
c = json.load(open(f"{out}/controller.json"))
a = json.load(open(f"{out}/actuator.json"))
t = c["timing"]
print(f"controller: {c['state']} trip {c['trip_reason']}; {c['ticks']} run ticks at dt {c['dt_s']} s; lateness p99/max "
      f"{t['lateness']['p99_us']:.1f}/{t['lateness']['max_us']:.1f} us; deadline misses {t['deadline_misses']}; "
      f"feedback {c['feedback']['frames']} frames, lost {c['feedback']['lost_frames']}; log {c['log']}")
print(f"actuator: {a['commands']} commands, {a['feedback_sent']} feedback frames; log {a['log']}")
ok = (c["state"] == "COMPLETED" and c["ticks"] * c["dt_s"] >= duration and a["commands"] >= c["ticks"]
      and c["log"]["written"] > 0 and c["log"]["dropped"] == 0 and a["log"]["dropped"] == 0)
print(("ok   " if ok else "FAIL ") + "the run COMPLETED the record, both nodes logged without a drop")
sys.exit(0 if ok else 1)
PY
awk -v a="$t_start" -v b="$(date +%s.%N)" 'BEGIN { printf "valgrind HIL wall time %.1f s\n", b - a }'
[ "$failures" -eq 0 ] || { echo "valgrind_hil.sh: $failures check(s) failed" >&2; exit 1; }
