#!/bin/sh
# gen_chain.sh -- write an mrb model of a chain of N identical steel boxes.
#
#   bench/gen_chain.sh [-r KR] N [FILE]      (FILE defaults to standard output)
#
# Body bI is a 0.2 m cube placed 0.3 m after the previous one along X.  Every
# body stands on a ground mount gI at its bottom face centre, and every body
# after the first is linked to the previous one by a body-body mount lI
# between the centres of the facing sides, b(I-1).point(1, 0.5, 0.5) and
# bI.point(0, 0.5, 0.5).  So the model has N bodies, 2N - 1 mounts and 6N
# DOFs, and K is block tridiagonal.
#
# The mounts are points of translational stiffness only, and the three
# points of every body lie in one plane, so the chain is a mechanism with
# N + 1 zero-frequency modes (mrb check names them).  -r KR gives every
# mount the rotational stiffness (KR, KR, KR) N*m/rad as well, which
# restrains them: the modal benchmark (bench/modal.sh) uses that.
set -eu

usage() { echo "usage: $0 [-r KR] N [FILE]" >&2; exit 2; }
kr=""
if [ "${1:-}" = "-r" ]; then
    [ $# -ge 2 ] || usage
    kr=$2
    shift 2
    case $kr in ''|*[!0-9.e+-]*) usage ;; esac
fi
[ $# -ge 1 ] && [ $# -le 2 ] || usage
n=$1
case $n in ''|*[!0-9]*) usage ;; esac
[ "$n" -ge 1 ] || usage

gen() {
    awk -v n="$n" -v kr="$kr" 'BEGIN {
        printf "# chain of %d boxes on ground mounts, linked in series (bench/gen_chain.sh)\n", n
        printf "title \"Benchmark chain of %d boxes\"\n\n", n
        print "let k = 1e5 N/m"
        print "let c = 10 N*s/m"
        if (kr != "") printf "let kr = %s N*m/rad\n", kr
        print ""
        for (i = 1; i <= n; i++) {
            printf "body b%d {\n", i
            print  "  shape box(0.2, 0.2, 0.2)"
            print  "  density 7850 kg/m^3"
            printf "  place corner(0, 0, 0) at (%.10g, 0, 0)\n", 0.3 * (i - 1)
            print  "}"
            printf "mount g%d {\n", i
            printf "  connect ground to b%d at b%d.bottom\n", i, i
            print  "  stiffness (k, k, k)"
            if (kr != "") print "  rotational stiffness (kr, kr, kr)"
            print  "  damping (c, c, c)"
            print  "}"
            if (i > 1) {
                printf "mount l%d {\n", i
                printf "  connect b%d at b%d.point(1, 0.5, 0.5) to b%d at b%d.point(0, 0.5, 0.5)\n", i - 1, i - 1, i, i
                print  "  stiffness (k, k, k)"
                if (kr != "") print "  rotational stiffness (kr, kr, kr)"
                print  "  damping (c, c, c)"
                print  "}"
            }
        }
    }'
}

if [ $# -eq 2 ]; then
    tmp=$2.tmp.$$
    trap 'rm -f "$tmp"' EXIT INT TERM
    gen > "$tmp"
    mv "$tmp" "$2"
    trap - EXIT INT TERM
else
    gen
fi
