#!/bin/sh
# modal.sh -- time 'mrb modal' (the lowest 20 modes, the sparse solver above
# 3000 DOFs) on chains of bench/gen_chain.sh, or on models/chain.mrb (see
# bench/README.md).
#
#   bench/modal.sh              N = 1000, 10000, 100000
#   BENCH_MODEL=chain BENCH_MODES=12 bench/modal.sh     models/chain.mrb, 12 modes
#
# Environment:
#   MRB            the mrb program (default: the build tree's ./mrb)
#   OUT_DIR        where models and results go (default: bench/out beside mrb)
#   BENCH_SIZES    the list of N, overriding the above
#   BENCH_KR       rotational stiffness of the mounts, N*m/rad (default 1e3:
#                  a restrained chain); 0 runs the stock chain, a mechanism
#                  whose lowest modes are all rigid
#   BENCH_MODEL    gen_chain (default) or chain: models/chain.mrb -D N=...
#   BENCH_MODES    the number of modes (default 20)
#   BENCH_REPS     timed runs of each size, the fastest kept (default 1)
#   BENCH_BLAS     a label for the header: which BLAS the runs use (set
#                  LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/openblas-pthread
#                  to run a build on the reference BLAS with Debian's OpenBLAS)
#
# Each run is 'mrb --no-plot modal' under /usr/bin/time -v in a process of
# its own: wall time, CPU time (user + system) and peak RSS of the whole run
# (parse, assembly, solver, CSV files), of the run with the least wall time
# when BENCH_REPS > 1.  The solver's own time, ARPACK runs and solves come
# from the line that run prints after the frequencies.  Prints a Markdown
# table.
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
kind=${BENCH_MODEL:-gen_chain}
modes=${BENCH_MODES:-20}
reps=${BENCH_REPS:-1}
case $kind in
    gen_chain) what="gen_chain.sh, kr = $kr N*m/rad" ;;
    chain) what="models/chain.mrb" ;;
    *) echo "modal.sh: BENCH_MODEL is gen_chain or chain, not '$kind'" >&2; exit 2 ;;
esac

echo "mrb modal benchmark (lowest $modes modes, $what), $(date -u '+%Y-%m-%d %H:%M UTC'), $(uname -m), $(nproc 2>/dev/null || echo '?') CPUs, BLAS: ${BENCH_BLAS:-as linked}, best of $reps"
echo
echo "| N | DOFs | wall s | CPU s | solver s | ARPACK runs | solves | peak MiB | modal_shapes.csv MiB | f1 Hz | f$modes Hz |"
echo "|--:|-----:|-------:|------:|---------:|------------:|-------:|---------:|---------------------:|------:|-------:|"
for n in $sizes; do
    defs=""
    if [ "$kind" = chain ]; then
        model=$out/modal_chainmrb_m$modes.mrb
        sed "s/^analysis modal.*\$/analysis modal { modes $modes }/; s/^analysis transient.*\$//" \
            "$here/../models/chain.mrb" >"$model"
        defs="-D N=$n"
    else
        model=$out/modal_chain_${n}_kr${kr}_m$modes.mrb
        if [ "$kr" = 0 ]; then opt=""; else opt="-r $kr"; fi
        # shellcheck disable=SC2086
        [ -s "$model" ] && [ "$model" -nt "$gen" ] || { "$gen" $opt "$n" "$model" &&
            echo "analysis modal { modes $modes }" >>"$model"; }
    fi
    res=$out/modal_$n
    best=""
    r=0
    while [ "$r" -lt "$reps" ]; do
        # shellcheck disable=SC2086
        /usr/bin/time -v -o "$out/time_try.txt" "$mrb" --no-plot modal $defs "$model" -o "$res" >"$out/stdout_try.txt" 2>&1 ||
            { echo "modal.sh: mrb failed on $model" >&2; cat "$out/stdout_try.txt" >&2; exit 2; }
        w=$(awk '/Elapsed \(wall clock\)/ { sub(/.*: /, ""); k = split($0, p, ":"); t = 0; for (i = 1; i <= k; i++) t = t * 60 + p[i]; print t }' "$out/time_try.txt")
        if [ -z "$best" ] || awk -v a="$w" -v b="$best" 'BEGIN { exit !(a < b) }'; then
            best=$w
            cp "$out/time_try.txt" "$out/time_$n.txt"
            cp "$out/stdout_try.txt" "$out/stdout_$n.txt"
        fi
        r=$((r + 1))
    done
    awk -v n="$n" -v m="$modes" -v tf="$out/time_$n.txt" -v freq="$res/modal_frequencies.csv" -v shapes="$res/modal_shapes.csv" '
    BEGIN {
        while ((getline l < tf) > 0) {
            if (l ~ /Elapsed \(wall clock\)/) { sub(/.*: /, "", l); k = split(l, p, ":"); wall = 0; for (i = 1; i <= k; i++) wall = wall * 60 + p[i] }
            if (l ~ /Maximum resident set size/) { sub(/.*: /, "", l); rss = l / 1024 }
            if (l ~ /(User|System) time \(seconds\)/) { sub(/.*: /, "", l); cpu += l }
        }
        FS = ","
        while ((getline l < freq) > 0) { split(l, p, ","); if (p[1] == 1) f1 = p[2]; if (p[1] == m) fm = p[2] }
        cmd = "wc -c < \"" shapes "\""; cmd | getline bytes; close(cmd)
    }
    /by shift-invert Lanczos/ {
        s = $0; sub(/.*: /, "", s); split(s, q, " ")         # "N ARPACK run(s), M solves, T s;"
        runs = q[1]; solves = q[4]; t = q[6]
    }
    /^ *\(the lowest/ { dofs = $0; sub(/.* of /, "", dofs); sub(/ modes.*/, "", dofs) }
    END {
        if (runs == "") { runs = "dense"; solves = "-"; t = "-"; dofs = 6 * n }
        printf "| %d | %s | %.2f | %.2f | %s | %s | %s | %.0f | %.0f | %.6g | %.6g |\n", n, dofs, wall, cpu, t, runs, solves, rss, bytes / 1048576, f1, fm
    }' FS=" " "$out/stdout_$n.txt"
done
