#!/usr/bin/env bash
# run-in-vm.sh's native mode, tested where a kernel with vcan exists: inside the VM. The VM gets
# bash, the harness itself and can-utils' cansend/candump; there `run-in-vm.sh --mode native`
# runs a script that sends a frame over the guest kernel's vcan0 and receives it.
#   native_mode.sh --work DIR
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
work="$2"
rm -rf "$work"; mkdir -p "$work"
cat > "$work/inner.sh" <<'INNER'
candump -L -n 1 vcan0 > "$RTHS_HIL_OUT/rx.log" &
sleep 0.3
cansend vcan0 123#DEADBEEF
wait
echo "files in $RTHS_HIL_FILES: $(ls "$RTHS_HIL_FILES" | tr '\n' ' ')"
INNER
cat > "$work/outer.sh" <<'OUTER'
set +e
bash "$RTHS_HIL_FILES/run-in-vm.sh" --mode native --files "$RTHS_HIL_FILES/cansend" "$RTHS_HIL_FILES/candump" \
  --script "$RTHS_HIL_FILES/inner.sh" --out /tmp/native --timeout 60 2> "$RTHS_HIL_OUT/harness.err"
echo $? > "$RTHS_HIL_OUT/harness.rc"
cp -r /tmp/native "$RTHS_HIL_OUT/native"
# auto picks native here too
bash "$RTHS_HIL_FILES/run-in-vm.sh" --files "$RTHS_HIL_FILES/cansend" "$RTHS_HIL_FILES/candump" \
  --script "$RTHS_HIL_FILES/inner.sh" --out /tmp/auto --timeout 60 2> "$RTHS_HIL_OUT/auto.err"
echo $? > "$RTHS_HIL_OUT/auto.rc"
cp -r /tmp/auto "$RTHS_HIL_OUT/auto"
exit 0
OUTER
bash "$here/run-in-vm.sh" --mode vm --timeout 300 --out "$work/vm" --script "$work/outer.sh" --files \
  "$here/run-in-vm.sh" "$here/lib.sh" /bin/bash /usr/bin/cansend /usr/bin/candump "$work/inner.sh"
f="$work/vm/files"
fail=0
check() { if eval "$1"; then echo "ok   $2"; else echo "FAIL $2"; fail=1; fi; }
cat "$f/harness.err" "$f/auto.err" || true
check '[ "$(cat "$f/harness.rc")" = 0 ]' "--mode native ran the script on the guest kernel (exit 0)"
check 'grep -q "^ok native" "$f/native/status"' "status says native"
check 'grep -q "123#DEADBEEF" "$f/native/files/rx.log"' "the frame crossed vcan0 and came back in RTHS_HIL_OUT"
check 'grep -q "cansend" "$f/native/stdout"' "the listed files were staged in RTHS_HIL_FILES"
check '[ "$(cat "$f/auto.rc")" = 0 ] && grep -q "^ok native" "$f/auto/status"' "--mode auto chose native where vcan0 is up"
exit $fail
