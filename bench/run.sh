#!/bin/sh
# run.sh -- the parse + assemble benchmark of mrb (see bench/README.md).
#
#   bench/run.sh            N = 1000, 10000, 100000
#   BENCH_BIG=1 bench/run.sh    ... and 1000000 (about 10 GiB of RAM)
#
# Environment:
#   BUILD_DIR      build tree holding bench/bench_assemble (default: the
#                  parent of this script's directory, then the current
#                  directory, which is the build tree under 'make bench')
#   OUT_DIR        where the generated models go (default: BUILD_DIR/bench/out)
#   BENCH_SIZES    the list of N to run, overriding the above
#   BENCH_REPEATS  parses and assemblies per size, best kept (default 3)
#
# Prints a Markdown table, then checks that the assembly time per body at
# the largest size is within 3x of that at N = 10^4 (linear growth).
# Exit status: 0 PASS, 1 FAIL, 2 setup error (binary missing, run failed).
set -eu

here=$(cd "$(dirname "$0")" && pwd)
gen=$here/gen_chain.sh

if [ -n "${BUILD_DIR:-}" ]; then
    if ! build=$(cd "$BUILD_DIR" 2>/dev/null && pwd); then
        echo "run.sh: BUILD_DIR=$BUILD_DIR is not a directory" >&2
        exit 2
    fi
    bin=$build/bench/bench_assemble
else
    build=$(cd "$here/.." && pwd)
    bin=$build/bench/bench_assemble
    if [ ! -x "$bin" ] && [ -x "$PWD/bench/bench_assemble" ]; then
        build=$PWD                      # out-of-tree build: make bench runs here
        bin=$build/bench/bench_assemble
    fi
fi
if [ ! -x "$bin" ]; then
    echo "run.sh: no benchmark program at $bin; build it with 'make bench/bench_assemble'" \
         "(or set BUILD_DIR to the build tree)" >&2
    exit 2
fi

out=${OUT_DIR:-$build/bench/out}
mkdir -p "$out"
out=$(cd "$out" && pwd)

sizes=${BENCH_SIZES:-"1000 10000 100000"}
if [ -z "${BENCH_SIZES:-}" ] && [ "${BENCH_BIG:-0}" = 1 ]; then
    sizes="$sizes 1000000"
fi
repeats=${BENCH_REPEATS:-3}

results=$out/results.txt
: > "$results"
for n in $sizes; do
    model=$out/chain_$n.mrb
    # regenerate when missing or older than the generator
    if [ ! -s "$model" ] || [ "$gen" -nt "$model" ]; then
        echo "generating $model" >&2
        "$gen" "$n" "$model"
    fi
    echo "running N = $n" >&2
    if ! line=$("$bin" -r "$repeats" "$model"); then
        echo "run.sh: $bin failed on $model" >&2
        exit 2
    fi
    echo "$n $line" >> "$results"
done

echo "mrb parse + assemble benchmark, $(date -u '+%Y-%m-%d %H:%M UTC'), $(uname -m), $(nproc 2>/dev/null || echo '?') CPUs, best of $repeats"
echo
awk '
BEGIN {
    print "| N | DOFs | nnz(K) | parse s | assemble s | peak MiB | assemble us/body | parse us/body |"
    print "|--:|-----:|-------:|--------:|-----------:|---------:|-----------------:|--------------:|"
}
{
    # N bodies DOFs nnz parse_s assemble_s peak_MiB
    printf "| %d | %d | %d | %.4f | %.4f | %.1f | %.3f | %.2f |\n", \
        $1, $3, $4, $5, $6, $7, 1e6 * $6 / $2, 1e6 * $5 / $2
}' "$results"
echo

# linear growth: us/body at the largest N against us/body at N = 10^4
verdict=$(awk '
{ per = $6 / $2; if ($1 == 10000) ref = per; if (!seen || $1 > lastn) { seen = 1; last = per; lastn = $1 } }
END {
    if (ref == "" || lastn <= 10000) { print "SKIP no size above N = 10000 with N = 10000 to compare"; exit }
    r = last / ref
    printf "%s assembly per body at N = %d is %.2fx that at N = 10000 (limit 3x)\n", \
        (r <= 3 ? "PASS" : "FAIL"), lastn, r
}' "$results")
echo "$verdict"
case $verdict in
    FAIL*) exit 1 ;;
esac
exit 0
