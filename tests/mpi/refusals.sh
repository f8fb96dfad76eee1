#!/usr/bin/env bash
# What an MPI launch refuses with exit code 2 (docs/mpi.md): processes whose P2P kernels differ,
# every command but `run` (even with -np 1), and bad input, which every process meets alike.
#
#   tests/mpi/refusals.sh FASTWAKE MPIEXEC CASE OUT_DIR
set -uo pipefail
exe=$1 mpiexec=$2 case=$3 out=$4
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
export OMP_NUM_THREADS=1
status=0
expect() {  # expect CODE TEXT COMMAND...
  local code=$1 text=$2
  shift 2
  local err
  err=$("$@" 2>&1 >/dev/null)
  local got=$?
  if [ "$got" != "$code" ] || ! grep -qF -- "$text" <<<"$err"; then
    echo "FAILED: $* gave exit code $got (expected $code) and:"; echo "$err" | head -5; status=1
  else
    echo "ok: exit code $code, '$text'"
  fi
}
expect 2 "the processes run different P2P kernels" \
  "$mpiexec" --oversubscribe -np 1 "$exe" run "$case" --out "$out" : -np 1 env FASTWAKE_P2P_ISA=portable "$exe" run "$case" --out "$out"
expect 2 "under mpirun only \`fastwake run\` is distributed" "$mpiexec" -np 1 "$exe" check "$case"
expect 2 "cannot open case file" "$mpiexec" --oversubscribe -np 2 "$exe" run "$out/no-such-case.toml" --out "$out"
[ ! -e "$out" ] || { echo "FAILED: a refused run wrote $out"; status=1; }
exit $status
