#!/usr/bin/env bash
# Our candump logs in the common tools (issue 4, section 4). In the VM: a 2 s run of rths-controller
# and rths-actuator logs both sides; can-utils' canplayer and `rths-log replay` then each put the
# controller's log back onto vcan0 while candump -L records it. Here on the host: can-utils'
# log2asc and python-can read the logs, and rths-log decodes and summarises them. Every tool must
# see every frame.
#   log_tools.sh --bin BUILD_DIR --work DIR
set -euo pipefail
. "$(dirname "$0")/lib.sh"
hil_args log_tools.sh "" "$@"
cat > "$work/guest.sh" <<GUEST
set -e
O=\$RTHS_HIL_OUT
rths-actuator \$RTHS_HIL_FILES/paper_2dof.toml --can vcan0 --excitation sine-sweep --delay-s 0.002 ${scale[*]} --idle-exit-s 0.3 \
  --log \$O/actuator.log --json \$O/actuator.json > \$O/actuator.out 2>&1 &
apid=\$!
# The controller from a run plan (TOML), as a lab would keep it with the test's files.
cat > \$TMPDIR/plan.toml <<PLAN
model = "\$RTHS_HIL_FILES/paper_2dof.toml"
can = "vcan0"
excitation = "sine-sweep"
dt = 0.00048828125
duration-s = 2.0
interlock = "off"
force-lsb-n = 0.002
displacement-lsb-m = 0.000002
PLAN
rths-controller --plan \$TMPDIR/plan.toml --log \$O/controller.log --json \$O/controller.json > \$O/controller.out 2>&1
wait \$apid
# canplayer: the controller's log back onto the bus (the T frames; canplayer sends every frame of
# the log, so keep only the T lines and strip the direction it does not know).
grep ' T\$' \$O/controller.log | sed 's/ T\$//' > \$TMPDIR/controller_tx.log
candump -L vcan0 > \$O/canplayer_rx.log &
cpid=\$!
sleep 0.2
canplayer -I \$TMPDIR/controller_tx.log vcan0=vcan0
sleep 0.2
kill \$cpid
candump -L vcan0 > \$O/rthslog_rx.log &
cpid=\$!
sleep 0.2
rths-log replay \$O/controller.log --can vcan0 --direction T > \$O/replay.out
sleep 0.2
kill \$cpid
GUEST
hil_vm --timeout 600 -- "$bin/host_sim/rths-log" /usr/bin/candump /usr/bin/canplayer
out="$work/vm/files"
fail=0
check() { if [ "$1" = "$2" ]; then echo "ok   $3: $1"; else echo "FAIL $3: $1 != $2"; fail=1; fi; }
tx=$(grep -c ' T$' "$out/controller.log")
check "$(grep -c '^(' "$out/canplayer_rx.log")" "$tx" "canplayer replayed every frame the controller sent"
check "$(grep -c '^(' "$out/rthslog_rx.log")" "$tx" "rths-log replay sent every frame the controller sent"
# Frame for frame: the same identifiers and payloads in the same order.
strip() { sed -E 's/^\([0-9.]+\) [a-z0-9]+ ([^ ]+).*/\1/' "$1"; }
check "$(diff <(grep ' T$' "$out/controller.log" | strip /dev/stdin) <(strip "$out/canplayer_rx.log") | wc -l)" 0 "canplayer frames identical"
check "$(diff <(grep ' T$' "$out/controller.log" | strip /dev/stdin) <(strip "$out/rthslog_rx.log") | wc -l)" 0 "rths-log replay frames identical"
for side in controller actuator; do
  n=$(grep -c '^(' "$out/$side.log")
  log2asc -I "$out/$side.log" -O "$work/$side.asc" vcan0
  check "$(grep -cE '^ +[0-9]+\.[0-9]+ +1 +' "$work/$side.asc")" "$n" "log2asc converted every frame of the $side log"
  check "$(/usr/bin/python3 -c "import can,sys; print(sum(1 for _ in can.CanutilsLogReader(sys.argv[1])))" "$out/$side.log")" "$n" \
    "python-can read every frame of the $side log"
  "$bin/host_sim/rths-log" summary "$out/$side.log" ${scale[*]} | tee "$work/$side.summary"
  check "$("$bin/host_sim/rths-log" decode "$out/$side.log" --format jsonl ${scale[*]} | grep -c '"result":"ok"')" "$n" \
    "rths-log decoded every frame of the $side log with a good CRC"
done
exit $fail
