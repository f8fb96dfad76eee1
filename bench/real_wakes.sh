#!/usr/bin/env bash
# Real free wakes for the fast evaluators: runs cases/caradonna-tung/long-wake.toml (deterministic:
# the same wake on every run with the same binary and instruction set), keeps the wake files it
# writes every 180 steps, and runs evaluator_sweep on the wakes of the chosen steps, at the case's
# own settings for wake convection (tolerance 1e-2, θ = 0.8, segment_split = 1, leaf_size = 96) and
# at the default tolerance 1e-6 (default θ and order, segment_split = 1: nothing is cut there, the
# cut pieces' core reach being longer than the pieces), each against direct summation.
#
#   bench/real_wakes.sh [REVOLUTIONS] [STEPS] [BUILD_DIR]
#     REVOLUTIONS  length of the run (default 50: 1800 steps, 111,630 segments at the end)
#     STEPS        comma-separated output steps to sweep, multiples of 180 (default: the middle and
#                  the last step of the run)
#     BUILD_DIR    default build/release
# Writes BUILD_DIR/real-wakes/sweep-real-wake.json (all rows) and prints the tables
# (bench/sweep_table.py). `make bench` runs it with 25 revolutions (steps 540 and 900).
set -euo pipefail
cd "$(dirname "$0")/.."
revs=${1:-50}
build=${3:-build/release}
last=$((revs * 36 / 180 * 180))
mid=$((revs * 18 / 180 * 180))
steps=${2:-$mid,$last}
out="$build/real-wakes"
mkdir -p "$out"
if [ ! -f "$out/long-wake-$revs/summary.json" ]; then
  "$build/solvers/fastwake" run cases/caradonna-tung/long-wake.toml --quiet --out "$out/long-wake-$revs" \
    --set simulation.revolutions="$revs"
fi
jsons=()
for s in ${steps//,/ }; do
  tag=$(printf "%06d" "$s")
  files="$out/long-wake-$revs/vtk/rotor.blade0_wake_$tag.vtp,$out/long-wake-$revs/vtk/rotor.blade1_wake_$tag.vtp"
  for f in ${files//,/ }; do
    [ -f "$f" ] || { echo "real_wakes.sh: no wake file $f (steps must be multiples of 180 up to $last)" >&2; exit 2; }
  done
  "$build/bench/evaluator_sweep" --geometry vtp --files "$files" --core-radius 0.005715 \
    --tolerance 1e-2 --theta 0.8 --segment-split 1 --leaf-size 96 --repeats 3 --skip-treecode --json "$out/step$s-1e-2.json"
  "$build/bench/evaluator_sweep" --geometry vtp --files "$files" --core-radius 0.005715 \
    --tolerance 1e-6 --segment-split 1 --repeats 3 --skip-treecode --json "$out/step$s-1e-6.json"
  jsons+=("$out/step$s-1e-2.json" "$out/step$s-1e-6.json")
done
/usr/bin/python3 - "$out/sweep-real-wake.json" "${jsons[@]}" <<'PY'
import json, sys
rows = []
for f in sys.argv[2:]:
    rows += json.load(open(f))
json.dump(rows, open(sys.argv[1], "w"), indent=1)
PY
/usr/bin/python3 bench/sweep_table.py "$out/sweep-real-wake.json"
