#!/usr/bin/env bash
# Runs one fuzz target of a RTHS_FUZZ=ON build on a copy of its seed corpus (the tree is never
# written), with its dictionary, and reports the executions.
#   run.sh BUILD_DIR NAME (--runs N | --seconds S) WORK_DIR
# Exit 0: no crash, no leak, no sanitizer report, no property violation; otherwise the target's
# own exit code, with the input that failed in WORK_DIR (crash-*, leak-*, timeout-*).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
[ $# -eq 5 ] || { echo "usage: run.sh BUILD_DIR NAME (--runs N | --seconds S) WORK_DIR" >&2; exit 2; }
build="$(cd "$1" && pwd)" name="$2" mode="$3" amount="$4" work="$5"
exe="$build/tests/fuzz/fuzz_$name"
[ -x "$exe" ] || { echo "run.sh: no $exe (configure with -DCMAKE_CXX_COMPILER=clang++ -DRTHS_FUZZ=ON)" >&2; exit 2; }
case "$mode" in
  --runs) limit=(-runs="$amount") ;;
  --seconds) limit=(-max_total_time="$amount") ;;
  *) echo "run.sh: $mode: expected --runs or --seconds" >&2; exit 2 ;;
esac
rm -rf "$work"; mkdir -p "$work/corpus"
cp "$here/corpus/$name/"* "$work/corpus/"
dict=()
[ -f "$here/dict/$name.dict" ] && dict=(-dict="$here/dict/$name.dict")
set +e
(cd "$work" && "$exe" "${limit[@]}" "${dict[@]}" -max_len=4096 -timeout=10 -rss_limit_mb=2048 \
   -print_final_stats=1 corpus > fuzz.log 2>&1)
rc=$?
set -e
runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/fuzz.log" | tail -1)
grep -E "runtime error|ERROR: |property violated|Test unit written" "$work/fuzz.log" | head -20 || true
if [ $rc -ne 0 ]; then
  echo "fuzz_$name: FAILED after ${runs:-?} executions (exit $rc); log $work/fuzz.log"
  exit $rc
fi
echo "fuzz_$name: ${runs:-?} executions, no crash, no sanitizer report (corpus $(ls "$work/corpus" | wc -l) inputs)"
