#!/bin/sh
# expint.sh -- 'method exponential' against 'method direct' (IDA) on
# bench/prism_chain.mrb (bench/README.md, "Transient: the exponential
# integrator"): wall time of each run, its work, and its largest error at
# p[1] and p[2] (each column relative to its peak) against IDA at rtol
# 1e-11, atol 1e-16 (at 1e-10 IDA's own error, 1e-9, would hide the
# exponential's).  The reference for N above 1000 is the chain of 1000:
# in 0.5 s the wave reaches about a hundred prisms, so the far end does not
# move p[1] or p[2] (expint.sh checks that on the exponential's results).
#
#   sh bench/expint.sh [N ...]        # from the build tree; default 100 1000 10000
set -eu
here=$(cd "$(dirname "$0")" && pwd)
mrb=${MRB:-./mrb}
mrb=$(cd "$(dirname "$mrb")" && pwd)/$(basename "$mrb")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sizes=${*:-100 1000 10000}

variant() {     # variant NAME SETTINGS: the chain's analysis with SETTINGS added
    sed "s/bodies \"p\[1\] p\[2\]\" }/bodies \"p[1] p[2]\"; $2 }/" "$here/prism_chain.mrb" >"$work/$1.mrb"
}
variant direct "method direct"
variant exponential "method exponential"
sed 's/rtol 1e-6; atol 1e-9; bodies "p\[1\] p\[2\]" }/rtol 1e-11; atol 1e-16; bodies "p[1] p[2]"; method direct }/' \
    "$here/prism_chain.mrb" >"$work/ref.mrb"

run() {         # run NAME N: prints "wall statistics"
    (cd "$work" && /usr/bin/time -f "%e" -o "$1_$2.time" "$mrb" --no-plot transient -D "N=$2" "$1.mrb" \
        >"$1_$2.out" 2>&1 && mv "$1" "$1_$2") || { cat "$work/$1_$2.out" >&2; exit 1; }
    printf '%s s; %s' "$(cat "$work/$1_$2.time")" \
        "$(grep -E '^  (IDA:|exponential \()' "$work/$1_$2.out" | sed 's/^  //')"
}

error() {       # error DIR REFDIR: the largest error / peak over the columns
    /usr/bin/python3 - "$work/$1/transient.csv" "$work/$2/transient.csv" <<'EOF'
import sys, numpy as np
x, r = (np.loadtxt(f, delimiter=',', skiprows=1) for f in sys.argv[1:3])
print('%.2g' % (np.abs(x[:, 1:] - r[:, 1:]).max(axis=0) / np.abs(r[:, 1:]).max(axis=0)).max())
EOF
}

refs=""
for n in $sizes; do
    nr=$n
    [ "$n" -gt 1000 ] && nr=1000
    case " $refs " in *" $nr "*) ;; *) echo "reference: IDA at rtol 1e-11, N = $nr: $(run ref "$nr")"; refs="$refs $nr" ;; esac
    for m in direct exponential; do
        echo "N = $n, $m: $(run "$m" "$n"); error $(error "${m}_$n" "ref_$nr")"
    done
    if [ "$n" -gt 1000 ] && [ -d "$work/exponential_1000" ]; then
        echo "N = $n against N = 1000, both exponential: $(error "exponential_$n" exponential_1000)"
    fi
done
