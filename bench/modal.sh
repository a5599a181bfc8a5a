#!/bin/sh
# modal.sh -- time 'mrb modal' (the lowest 20 modes, the sparse solver above
# 3000 DOFs) on chains of bench/gen_chain.sh (see bench/README.md).
#
#   bench/modal.sh              N = 1000, 10000, 100000
#
# Environment:
#   MRB            the mrb program (default: the build tree's ./mrb)
#   OUT_DIR        where models and results go (default: bench/out beside mrb)
#   BENCH_SIZES    the list of N, overriding the above
#   BENCH_KR       rotational stiffness of the mounts, N*m/rad (default 1e3:
#                  a restrained chain); 0 runs the stock chain, a mechanism
#                  whose lowest modes are all rigid
#
# Each run is 'mrb -q --no-plot modal' under /usr/bin/time -v in a process
# of its own: wall time and peak RSS of the whole run (parse, assembly,
# solver, CSV files).  The solver's own time, ARPACK runs and solves come
# from the line mrb prints after the frequencies (a second run without -q;
# it is not timed).  Prints a Markdown table.
set -eu

here=$(cd "$(dirname "$0")" && pwd)
gen=$here/gen_chain.sh
mrb=${MRB:-$here/../mrb}
if [ ! -x "$mrb" ] && [ -x "$PWD/mrb" ]; then
    mrb=$PWD/mrb                    # out-of-tree build
fi
[ -x "$mrb" ] || { echo "modal.sh: no mrb at $mrb; build it or set MRB" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "modal.sh: /usr/bin/time missing (Debian package 'time')" >&2; exit 2; }
out=${OUT_DIR:-$(dirname "$mrb")/bench/out}
mkdir -p "$out"
sizes=${BENCH_SIZES:-"1000 10000 100000"}
kr=${BENCH_KR:-1e3}

echo "mrb modal benchmark (lowest 20 modes), $(date -u '+%Y-%m-%d %H:%M UTC'), $(uname -m), $(nproc 2>/dev/null || echo '?') CPUs, kr = $kr N*m/rad"
echo
echo "| N | DOFs | wall s | solver s | ARPACK runs | solves | peak MiB | modal_shapes.csv MiB | f1 Hz | f20 Hz |"
echo "|--:|-----:|-------:|---------:|------------:|-------:|---------:|---------------------:|------:|-------:|"
for n in $sizes; do
    model=$out/modal_chain_${n}_kr$kr.mrb
    if [ "$kr" = 0 ]; then opt=""; else opt="-r $kr"; fi
    # shellcheck disable=SC2086
    [ -s "$model" ] && [ "$model" -nt "$gen" ] || "$gen" $opt "$n" "$model"
    res=$out/modal_$n
    /usr/bin/time -v "$mrb" -q --no-plot modal "$model" -o "$res" 2>"$out/time_$n.txt" >/dev/null ||
        { echo "modal.sh: mrb failed on $model" >&2; cat "$out/time_$n.txt" >&2; exit 2; }
    "$mrb" --no-plot modal "$model" -o "$res" >"$out/stdout_$n.txt" 2>&1
    awk -v n="$n" -v tf="$out/time_$n.txt" -v freq="$res/modal_frequencies.csv" -v shapes="$res/modal_shapes.csv" '
    BEGIN {
        while ((getline l < tf) > 0) {
            if (l ~ /Elapsed \(wall clock\)/) { sub(/.*: /, "", l); k = split(l, p, ":"); wall = 0; for (i = 1; i <= k; i++) wall = wall * 60 + p[i] }
            if (l ~ /Maximum resident set size/) { sub(/.*: /, "", l); rss = l / 1024 }
        }
        FS = ","
        while ((getline l < freq) > 0) { split(l, p, ","); if (p[1] == 1) f1 = p[2]; if (p[1] == 20) f20 = p[2] }
        cmd = "wc -c < \"" shapes "\""; cmd | getline bytes; close(cmd)
    }
    /by shift-invert Lanczos/ {
        s = $0; sub(/.*: /, "", s); split(s, q, " ")         # "N ARPACK run(s), M solves, T s;"
        runs = q[1]; solves = q[4]; t = q[6]
    }
    /^ *\(the lowest/ { dofs = $0; sub(/.* of /, "", dofs); sub(/ modes.*/, "", dofs) }
    END {
        if (runs == "") { runs = "dense"; solves = "-"; t = "-"; dofs = 6 * n }
        printf "| %d | %s | %.2f | %s | %s | %s | %.0f | %.0f | %.6g | %.6g |\n", n, dofs, wall, t, runs, solves, rss, bytes / 1048576, f1, f20
    }' FS=" " "$out/stdout_$n.txt"
done
