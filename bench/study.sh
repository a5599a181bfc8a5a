#!/bin/sh
# bench/study.sh -- the speed-up of 'mrb study' with -j and with mpirun on
# this machine: a Monte Carlo study of the 20-wagon chain (models/chain.mrb
# with -D N=20: 120 DOFs, every mode by the dense solver in each case) with
# its coupler stiffness varied, serially, with -j 2 and with mpirun -n 2;
# wall-clock seconds of each and whether the three tables are the same.
# Usage: sh bench/study.sh [CASES]   (from the build folder; default 2000)
set -eu
MRB=${MRB:-./mrb}
top_srcdir=${top_srcdir:-$(dirname "$0")/..}
n=${1:-2000}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
args="-q --no-plot -D N=20 study --monte-carlo $n --vary k=normal(15%)"
t() { s=$(date +%s.%N); "$@"; e=$(date +%s.%N); echo "$e - $s" | bc; }
t1=$(t "$MRB" $args "$top_srcdir/models/chain.mrb" -o "$tmp/j1")
t2=$(t "$MRB" $args -j 2 "$top_srcdir/models/chain.mrb" -o "$tmp/j2")
echo "cases: $n of models/chain.mrb -D N=20 ($(nproc) cores)"
printf '%-22s %8s %9s\n' "run" "wall [s]" "speed-up"
printf '%-22s %8.2f %9.2f\n' "serial" "$t1" 1
printf '%-22s %8.2f %9.2f\n' "-j 2" "$t2" "$(echo "$t1 / $t2" | bc -l)"
cmp -s "$tmp/j1/study.csv" "$tmp/j2/study.csv" && echo "  -j 2: the same table" || echo "  -j 2: ANOTHER TABLE"
if command -v mpirun >/dev/null 2>&1; then
    tm=$(OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 \
         t mpirun -n 2 "$MRB" $args "$top_srcdir/models/chain.mrb" -o "$tmp/mpi")
    printf '%-22s %8.2f %9.2f\n' "mpirun -n 2" "$tm" "$(echo "$t1 / $tm" | bc -l)"
    cmp -s "$tmp/j1/study.csv" "$tmp/mpi/study.csv" && echo "  mpirun -n 2: the same table" ||
        echo "  mpirun -n 2: ANOTHER TABLE"
fi
