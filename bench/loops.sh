#!/bin/sh
# loops.sh -- parse + evaluate + assemble models written with loops: the
# chain of models/chain.mrb for N = 10^3 .. 10^6, the chain of box prisms of
# bench/prism_chain.mrb (eight mounts a body) for N = 10^3 .. 10^6 and the
# grid of models/grid.mrb for 100 x 100 .. 1000 x 1000 (see bench/README.md).
#
#   bench/loops.sh                 chains 10^3..10^5, grid 100^2 and 300^2
#   BENCH_BIG=1 bench/loops.sh     ... and both chains of 10^6 (the prisms
#                                  about 6 GiB), the grid 1000^2
#
# BUILD_DIR is the build tree holding bench/bench_assemble (default: the
# parent of this script's folder).  Each size runs in a process of its own
# so that the peak memory is that size's.  Prints a Markdown table: the
# best of 3 parses and assemblies in one process, and the first run's total
# in a fresh process (as mrb runs: every page of it new to the process).
# BENCH_PAUSE=S waits S seconds before each first run: on a virtual machine
# that gives its free pages back to the host (virtio-balloon free page
# reporting), the first run then pays the host's first touch of every page,
# as a run started after a while does (30 is enough on the 2-core VM).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
build=${BUILD_DIR:-$(cd "$here/.." && pwd)}
bin=$build/bench/bench_assemble
[ -x "$bin" ] || { echo "loops.sh: build $bin first (make bench/bench_assemble)" >&2; exit 2; }
models=$here/../models
chains="1000 10000 100000"
prisms="1000 10000 100000"
grids="100 300"
if [ "${BENCH_BIG:-0}" = 1 ]; then chains="$chains 1000000"; prisms="$prisms 1000000"; grids="$grids 1000"; fi
pause=${BENCH_PAUSE:-0}
after=""
[ "$pause" -gt 0 ] && after=" after $pause s idle"
echo "mrb loop-generated models, $(date -u '+%Y-%m-%d %H:%M UTC'), $(uname -m), $(nproc 2>/dev/null || echo '?') CPUs, best of 3 in one process; first run: one run in a fresh process$after"
echo
echo "| model | bodies | mounts | DOFs | nnz(K) | parse + evaluate s | assemble s | total s | first run s | peak MiB | us/body | CPU s |"
echo "|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|"
row() {  # row LABEL MOUNTS ARGS...
    label=$1; mounts=$2; shift 2
    [ "$pause" -gt 0 ] && sleep "$pause"
    first=$("$bin" -r 1 "$@" | awk '{ printf "%.3f", $4 + $5 }')
    set -- $("$bin" -r 3 "$@")
    awk -v l="$label" -v mt="$mounts" -v b="$1" -v n="$2" -v z="$3" -v p="$4" -v a="$5" -v m="$6" -v c="$7" -v d="$8" -v f="$first" \
        'BEGIN { printf "| %s | %d | %d | %d | %d | %.3f | %.3f | %.3f | %s | %.0f | %.2f | %.3f |\n", l, b, mt, n, z, p, a, p + a, f, m, 1e6 * (p + a) / b, c + d }'
}
for n in $chains; do
    row "chain N = $n" $((2 * n + 1)) -D N="$n" "$models/chain.mrb"
done
for n in $prisms; do
    row "prism chain N = $n" $((8 * n - 4)) -D N="$n" "$here/prism_chain.mrb"
done
for g in $grids; do
    row "grid $g x $g" $((2 * g * (g + 1))) -D NX="$g" -D NY="$g" "$models/grid.mrb"
done
