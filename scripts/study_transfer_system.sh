#!/usr/bin/env bash
# The transfer-system study of docs/validation.md ("A transfer system in the experiment frame"):
# the rig-loop tau_cr and crossing frequency of the experiment frame's cases C-4 and C-6 with a
# transfer system of dynamics plus delay.
#   bash scripts/study_transfer_system.sh [BUILD_DIR]   (default build-test; rths-analyze in it)
set -euo pipefail
cd "$(dirname "$0")/.."
analyze="${1:-build-test}/analysis_tool/rths-analyze"
[ -x "$analyze" ] || { echo "study_transfer_system.sh: no $analyze (build first, or give the build directory)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf '| case | actuator | rig-loop tau_cr [ms] | omega at the edge [rad/s] |\n|---|---|---|---|\n'
for c in "C-4 34.522" "C-6 24.826"; do
  set -- $c
  # The case's numerical mass (docs/validation.md section 3) in place of the frame's placeholder.
  sed "s/^mass_kg = 5.28 *# mN\$/mass_kg = $2/" examples/experiment_frame.toml > "$work/$1.toml"
  grep -q "^mass_kg = $2\$" "$work/$1.toml" || { echo "study_transfer_system.sh: could not set mN in the frame" >&2; exit 1; }
  for actuator in none first:0.002 first:0.005 third:0.001,40,0.7 third:0.001,20,0.7; do
    "$analyze" critical-delay "$work/$1.toml" --actuator "$actuator" --tau-max-s 0.05 --json |
      python3 -c '
import json, sys
rig = json.load(sys.stdin)["results"][4]
edges = rig["edges"]
if rig["tau_cr_s"] is None:
    print("| %s | %s | %s | - |" % (sys.argv[1], sys.argv[2], "unstable without delay" if rig["rho_at_zero"] >= 1 else "none found"))
else:
    print("| %s | %s | %.3f | %.2f |" % (sys.argv[1], sys.argv[2], rig["tau_cr_s"] * 1e3, edges[0]["omega_rad_s"]))
' "$1" "$actuator"
  done
done
