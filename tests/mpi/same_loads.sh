#!/usr/bin/env bash
# A run under `mpirun -np 2` against the same run in one process (docs/mpi.md): the per-step and
# spanwise tables must be the same bits, summary.json the same results (its timings aside), and a
# run killed after a checkpoint and continued under mpirun with --restart must write the
# uninterrupted run's loads.csv. One OpenMP thread per process; loopback only.
# FASTWAKE_EXPECT_CODE=3: both runs must stop with exit code 3 (a numerical fault) and keep the
# same loads.csv rows.
#
#   tests/mpi/same_loads.sh FASTWAKE MPIEXEC OUT_DIR CASE [fastwake run options, e.g. --set k=v]
set -euo pipefail
exe=$1 mpiexec=$2 out=$3 case=$4
shift 4
# OpenMPI refuses root unless told (CI runs as root); no single-copy shared memory (containers
# often forbid the ptrace it needs).
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
export OMP_NUM_THREADS=1
rm -rf "$out"
mkdir -p "$out"
mpi() { "$mpiexec" -np 2 --oversubscribe "$exe" "$@"; }

expect=${FASTWAKE_EXPECT_CODE:-0}
status=0
code=0; "$exe" run "$case" --quiet --out "$out/one" "$@" || code=$?
[ "$code" = "$expect" ] || { echo "one process: exit code $code, expected $expect"; exit 1; }
code=0; mpi run "$case" --quiet --out "$out/two" "$@" || code=$?
[ "$code" = "$expect" ] || { echo "mpirun -np 2: exit code $code, expected $expect"; exit 1; }
echo "exit code $expect in one process and under mpirun"
for f in loads.csv spanwise.csv azimuthal.csv; do
  [ -f "$out/one/$f" ] || continue
  if cmp -s "$out/one/$f" "$out/two/$f"; then echo "same bits: $f"; else echo "DIFFERENT: $f"; status=1; fi
done
[ "$expect" = 0 ] || exit $status  # a stopped run writes no summary.json
/usr/bin/python3 - "$out/one/summary.json" "$out/two/summary.json" <<'PY' || status=1
import json, sys
def results(path):
    j = json.load(open(path))
    for k in ("timing", "wall_time_s", "threads", "processes"):
        j.pop(k, None)
    return j
a, b = results(sys.argv[1]), results(sys.argv[2])
for k in sorted(set(a) | set(b)):
    if a.get(k) != b.get(k):
        print(f"DIFFERENT: summary.json '{k}': {a.get(k)} against {b.get(k)}")
        sys.exit(1)
print("same results: summary.json (" + ", ".join(sorted(a)) + ")")
PY

if [ -f "$out/two/checkpoint.h5" ]; then
  # What a run killed after its last checkpoint leaves: no summary.json; the restart rewrites the
  # rows after the checkpoint's step.
  cp -r "$out/two" "$out/restart"
  rm -f "$out/restart/summary.json"
  mpi run "$case" --quiet --restart "$out/restart" "$@"
  if cmp -s "$out/one/loads.csv" "$out/restart/loads.csv"; then echo "same bits after --restart under mpirun: loads.csv"
  else echo "DIFFERENT after --restart: loads.csv"; status=1; fi
  # The MPI run's checkpoint continued in one process.
  cp -r "$out/two" "$out/restart-one"
  rm -f "$out/restart-one/summary.json"
  "$exe" run "$case" --quiet --restart "$out/restart-one" "$@"
  if cmp -s "$out/one/loads.csv" "$out/restart-one/loads.csv"; then echo "same bits after --restart in one process: loads.csv"
  else echo "DIFFERENT after --restart in one process: loads.csv"; status=1; fi
fi
exit $status
