#!/bin/sh
# window.sh -- the direct transient at scale (bench/README.md, "The direct
# transient at scale"): bench/prism_chain.mrb at N = 10^3, 10^4, 10^5 with and
# without the moving window, the pulse under gravity from the static state
# ('initial static', every prism sagging), its base-shock variant (the
# pulse replaced by a 5 gn half-sine base acceleration), and a stiff
# oscillator (1e9 N/m on 1 kg).  Best of REPS (default 3) wall times of the whole run (parse,
# assembly, integration, CSV), with IDA's report line.
#   sh bench/window.sh [MRB] [SIZES]
MRB=${1:-./mrb}
SIZES=${2:-"1000 10000 100000"}
REPS=${REPS:-3}
here=$(dirname "$0")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sed 's/atol 1e-9;/atol 1e-9; window off;/' "$here/prism_chain.mrb" > "$tmp/off.mrb"
sed '/^load shock/c\
base { acceleration (0, 0, 5 gn) * halfsine(start = 2 ms, width = 11 ms) }' "$here/prism_chain.mrb" > "$tmp/base.mrb"
sed 's/atol 1e-9;/atol 1e-9; window off;/' "$tmp/base.mrb" > "$tmp/baseoff.mrb"
sed 's/^analysis transient {/gravity 9.81 m\/s^2\
analysis transient { initial static;/' "$here/prism_chain.mrb" > "$tmp/grav.mrb"
sed 's/atol 1e-9;/atol 1e-9; window off;/' "$tmp/grav.mrb" > "$tmp/gravoff.mrb"
cat > "$tmp/stiff.mrb" <<'MRB'
let N = 1
body b { shape box(0.1, 0.1, 0.1); mass 1 kg; inertia (1e-3, 1e-3, 1e-3) }
mount m { connect ground to b at b.center; stiffness 1e9 N/m; rotational stiffness 1e6 }
load l { on b; force (0, 0, 1 kN) * step(start = 0.1 ms) }
analysis transient { end 20 ms; step 0.01 ms }
MRB
# best wall time of REPS runs of MODEL with -D N=$2, and the last report
run() {
    best=
    for r in $(seq "$REPS"); do
        s=$(date +%s.%N)
        "$MRB" --no-plot transient -D N="$2" "$1" -o "$tmp/out" > "$tmp/log" 2>&1 || { echo "failed: $1 N=$2"; cat "$tmp/log"; return; }
        e=$(date +%s.%N)
        w=$(echo "$e - $s" | bc)
        if [ -z "$best" ] || [ "$(echo "$w < $best" | bc)" = 1 ]; then best=$w; fi
    done
    rep=$(grep -E "IDA:|moving window" "$tmp/log" | sed 's/^ *//' | tr '\n' ' ')
    printf '| %s | %s | %.2f | %s |\n' "$3" "$2" "$best" "$rep"
}
echo "| model | N | best wall s | report |"
echo "|---|--:|--:|---|"
for n in $SIZES; do
    run "$here/prism_chain.mrb" "$n" "pulse, window"
    [ "$n" -le 10000 ] && run "$tmp/off.mrb" "$n" "pulse, window off"
done
for n in $SIZES; do
    run "$tmp/grav.mrb" "$n" "pulse under gravity, initial static, window"
    [ "$n" -le 10000 ] && run "$tmp/gravoff.mrb" "$n" "pulse under gravity, initial static, window off"
done
for n in $SIZES; do
    [ "$n" -le 10000 ] || continue
    run "$tmp/base.mrb" "$n" "base shock, window"
    run "$tmp/baseoff.mrb" "$n" "base shock, window off"
done
run "$tmp/stiff.mrb" 1 "stiff 1e9 N/m on 1 kg"
