#!/bin/sh
# large.sh -- the analyses of a 10^5-body model, end to end (parse, assemble,
# solve, write), each in a process of its own (see bench/README.md):
#
#   1. mrb modal on models/chain.mrb, the lowest 24 modes (sparse Lanczos);
#   2. a floor shock on a row of N machines on isolators, coupled by links,
#      by load-dependent Ritz vectors (method ritz);
#   3. the same row by modal superposition of the 40 lowest modes (method
#      modal), which are all rocking and miss the vertical shock: mrb warns;
#   4. the chain's buff at its first car by the direct method (IDA or the
#      exponential integrator, whichever the automatic choice takes), 0.3 s.
#
#   bench/large.sh            N = 100000
#   BENCH_N=10000 bench/large.sh
#
# MRB is the mrb program (default: ./mrb of the build tree above this
# script).  Prints a Markdown table of wall time and peak memory.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
MRB=${MRB:-$here/../mrb}
N=${BENCH_N:-100000}
[ -x "$MRB" ] || { echo "large.sh: no mrb at $MRB (build it, or set MRB)" >&2; exit 2; }
command -v /usr/bin/time >/dev/null 2>&1 || { echo "large.sh: needs /usr/bin/time (Debian package time)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat >"$tmp/row.mrb" <<EOM
let N = 1000
for i in 1..N {
    body mc[i] { shape box(0.8 m, 0.6 m, 0.5 m); mass 200 kg; at (1.0 m * i, 0, 0.25 m) }
    mount iso[i] { connect ground at (1.0 m * i, 0, 0) to mc[i] at mc[i].bottom
                   stiffness (150, 150, 300) kN/m; damping (600, 600, 1200) N*s/m
                   rotational stiffness (5, 5, 5) kN*m/rad; rotational damping (20, 20, 20) N*m*s/rad }
    if i > 1 {
        mount link[i] { connect mc[i-1] at mc[i-1].center to mc[i] at mc[i].center
                        stiffness (50, 20, 20) kN/m; rotational stiffness (1, 1, 1) kN*m/rad }
    }
}
base { acceleration (0, 0, 10 * 9.81 m/s^2) * halfsine(start = 5 ms, width = 11 ms) }
let how = 0
if how == 0 { analysis transient { end 0.5 s; step 1 ms; method ritz; modes 40; bodies "mc[1] mc[2]" } }
else { analysis transient { end 0.5 s; step 1 ms; method modal; modes 40; bodies "mc[1] mc[2]" } }
EOM
sed 's/^analysis modal.*$//; s/analysis transient { end 2 s;/analysis transient { end 0.3 s;/' "$here/../models/chain.mrb" >"$tmp/chain.mrb"
echo "mrb with $N bodies, $(date -u '+%Y-%m-%d %H:%M UTC'), $(uname -m), $(nproc 2>/dev/null || echo '?') CPUs"
echo
echo "| run | wall s | peak MiB | what mrb reports |"
echo "|---|--:|--:|---|"
run() {  # run LABEL GREP ARGS...
    label=$1; pat=$2; shift 2
    /usr/bin/time -f "%e %M" -o "$tmp/time" "$MRB" --no-plot "$@" -o "$tmp/out" >"$tmp/log" 2>&1 || true
    set -- $(cat "$tmp/time")
    info=$(grep -E "$pat" "$tmp/log" | head -1 | sed 's/^ *//; s/|/\\|/g' | cut -c1-110)
    echo "| $label | $1 | $(($2 / 1024)) | $info |"
}
run "modal, chain.mrb, 24 lowest modes" "Lanczos" modal -D N="$N" "$here/../models/chain.mrb"
run "floor shock on the row, method ritz" "superposition" transient -D N="$N" "$tmp/row.mrb"
run "floor shock on the row, method modal, 40 modes" "warning|superposition" transient -D N="$N" -D how=1 "$tmp/row.mrb"
run "buff on chain.mrb, direct method, 0.3 s" "^  (IDA|exponential)" transient -D N="$N" "$tmp/chain.mrb"
