#!/bin/sh
# optimize.sh -- 'analysis optimize' checked against closed forms and
# against itself:
#   1. a rigid body on two vertical mounts at x = -a1 and x = +a2 (mass
#      100 kg, no other coupling): bounce and pitch decouple exactly when
#      k1 a1 = k2 a2, the elastic centre under the centre of mass (doc/
#      theory.md, Optimisation).  Varying k1 (a1 = 0.3 m, a2 = 0.5 m, k2 =
#      100 kN/m) the optimiser must find k1 = k2 a2 / a1 = 166666.67 N/m,
#      and varying the front mount's position (k1 = 150 kN/m) a2 = k1 a1 /
#      k2 = 0.45 m, both to 1e-5 relative; the bounce, then a pure one,
#      sits in its window at sqrt((k1 + k2) / m) / 2 pi, to 1e-6;
#   2. the same run twice gives the same optimum, byte for byte;
#   3. models/engine_design.mrb goes from a coupled design that misses its
#      targets to one that meets them all (windows, shares, the roll axis
#      within 5 deg of the torque-roll axis);
#   4. its optimum.param, run with 'mrb -P optimum.param modal', gives the
#      optimum's frequencies of the families again (to 1e-7: the table's
#      eight digits), and the modal analysis's own angle of the roll mode
#      to the torque-roll axis (to 2e-3: it prints two decimals);
#   5. errors: a vary of no let, reversed bounds, a window of a coordinate
#      no mode has.
# No published engine-mount example with its numbers is used here.
set -u
MRB=${MRB:-./mrb}
top_srcdir=${top_srcdir:-.}
. "$top_srcdir/tests/lib.sh"

# near A B TOL: |A - B| <= TOL |B|
near() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; m = b < 0 ? -b : b; exit !(d <= t * m) }'; }
# the value of 'let NAME' in a parameter file
param() { awk -v n="$2" '$1 == "let" && $2 == n { print $4 }' "$1"; }

two() {  # two VARY-LINE K1 XF: the two-mount model with its optimize block
    cat <<MODEL
let k1 = $2
let k2 = 100 kN/m
let xf = $3
body b {
  mass 100 kg
  inertia (8, 10, 12) kg*m^2
  at (0, 0, 0)
}
mount rear {
  connect ground to b at (-0.3, 0, 0) m
  stiffness (20 kN/m, 20 kN/m, k1)
  rotational stiffness 2000
}
mount front {
  connect ground to b at (xf, 0, 0)
  stiffness (20 kN/m, 20 kN/m, k2)
  rotational stiffness 2000
}
analysis optimize {
  $1
  decouple b.z share 99
  window b.z from 7 Hz to 10 Hz
  tolerance 1e-9
}
MODEL
}

# 1. the decoupled stiffness and position in closed form
two "vary k1 from 50 kN/m to 400 kN/m" "60 kN/m" "0.5 m" >"$tmp/k1.mrb"
expect 0 "vary k1" -- "$MRB" run "$tmp/k1.mrb" -o "$tmp/k1"
k1=$(param "$tmp/k1/optimum.param" k1)
near "$k1" 166666.666666667 1e-5 && ok || bad "k1 = $k1, want k2 a2 / a1 = 166666.67 N/m"
has "$tmp/out" "every target met" "the k1 problem"
fz=$(awk '$1 == "f" && $2 == "b.z" { print $4 }' "$tmp/out")
near "$fz" "$(awk -v k="$k1" 'BEGIN { print sqrt((k + 100000) / 100) / (2 * 3.14159265358979) }')" 1e-6 && ok ||
    bad "the bounce at the optimum is $fz Hz, not sqrt((k1 + k2) / m) / 2 pi"
two "vary xf from 0.2 m to 0.8 m" "150 kN/m" "0.7 m" >"$tmp/xf.mrb"
expect 0 "vary xf" -- "$MRB" -q --no-plot run "$tmp/xf.mrb" -o "$tmp/xf"
xf=$(param "$tmp/xf/optimum.param" xf)
near "$xf" 0.45 1e-5 && ok || bad "xf = $xf, want k1 a1 / k2 = 0.45 m"

# 2. repeatability
expect 0 "vary k1 again" -- "$MRB" -q run "$tmp/k1.mrb" -o "$tmp/k1b"
for f in optimum.param optimize_history.csv; do
    cmp -s "$tmp/k1/$f" "$tmp/k1b/$f" && ok || bad "a second run gives another $f"
done
for f in optimize_history.csv optimize.gp optimum.param; do
    [ -s "$tmp/k1/$f" ] && ok || bad "no $f"
done
if command -v gnuplot >/dev/null 2>&1; then
    [ -s "$tmp/k1/optimize.png" ] && [ -s "$tmp/k1/optimize.svg" ] && ok || bad "no optimize.png"
fi

# 3. the engine: from a coupled design to one that meets its targets
eng=$top_srcdir/models/engine_design.mrb
expect 0 "the engine's optimisation" -- "$MRB" --no-plot run "$eng" -o "$tmp/e"
cp "$tmp/out" "$tmp/e.txt"
has "$tmp/e.txt" "every target met" "the engine"
nmet=$(awk '/^  target/ { t = 1; next } t && /^  (f|share|roll) / { n++; if ($NF == "yes") y++ } END { print y "/" n }' "$tmp/e.txt")
[ "$nmet" = "6/6" ] && ok || bad "the engine meets $nmet targets"
# at the start the roll and the fore-aft shares miss their 85 %
awk '$1 == "share" && ($2 == "engine.beta" || $2 == "engine.x") && $3 >= 85 { exit 1 }' "$tmp/e.txt" && ok ||
    bad "the engine's starting design is already decoupled"

# 4. the parameter file reproduces the optimum
expect 0 "-P optimum.param modal" -- "$MRB" -q --no-plot -P "$tmp/e/optimum.param" modal "$eng" -o "$tmp/p"
nw=0
for c in engine.z engine.beta engine.x; do
    want=$(awk -v c="$c" '/^  target/ { t = 1 } t && $2 == c && $1 == "f" { print $4 }' "$tmp/e.txt")
    got=$(awk -F, -v c="$c" 'NR == FNR { if (FNR > 1) f[FNR - 1] = $2; next }
                             $1 == c { b = 3; for (i = 4; i <= NF; i++) if ($i + 0 > $b + 0) b = i; print f[b - 2] }' \
          "$tmp/p/modal_frequencies.csv" "$tmp/p/modal_energy.csv")
    if [ -n "$want" ]; then
        nw=$((nw + 1))
        near "$got" "$want" 1e-7 && ok || bad "-P gives the $c family at $got Hz, the optimum $want Hz"
    fi
done

[ "$nw" -eq 2 ] && ok || bad "$nw windows compared, want 2 (engine.z, engine.beta)"
want=$(awk '$1 == "roll" && $2 == "engine" { print $4 }' "$tmp/e.txt")
"$MRB" --no-plot -P "$tmp/e/optimum.param" modal "$eng" -o "$tmp/p2" >"$tmp/p2.txt" 2>&1
got=$(sed -n 's/.*most like a roll about the TRA: .*its axis \([0-9.]*\) deg from the TRA/\1/p' "$tmp/p2.txt")
[ -n "$want" ] && near "$got" "$want" 2e-3 && ok || bad "-P gives the roll axis $got deg from the TRA, the optimum $want deg"

# 5. errors, located
printf 'body b { mass 1 kg; inertia (1, 1, 1) kg*m^2 }\nmount m { connect ground to b at (0, 0, 0); stiffness (1, 1, 1) kN/m; rotational stiffness 1 }\nlet k = 1 kN/m\n' >"$tmp/base.mrb"
{ cat "$tmp/base.mrb"; printf 'analysis optimize {\n  vary kk from 1 kN/m to 2 kN/m\n  window b.z from 1 Hz to 2 Hz\n}\n'; } >"$tmp/e1.mrb"
expect 3 "a vary of no let" -- "$MRB" check "$tmp/e1.mrb"
has "$tmp/err" "e1.mrb:5:8: error: vary: 'kk' is no 'let' of a number defined before this analysis" "no let"
{ cat "$tmp/base.mrb"; printf 'analysis optimize {\n  vary k from 2 kN/m to 1 kN/m\n  window b.z from 1 Hz to 2 Hz\n}\n'; } >"$tmp/e2.mrb"
expect 3 "reversed bounds" -- "$MRB" check "$tmp/e2.mrb"
has "$tmp/err" "the bounds of 'k' are reversed or equal: 2000 to 1000 N/m" "reversed"
{ cat "$tmp/base.mrb"; printf 'analysis optimize {\n  vary k from 1 kN/m to 2 kN/m\n  window b.w from 1 Hz to 2 Hz\n}\n'; } >"$tmp/e3.mrb"
expect 3 "a coordinate no mode has" -- "$MRB" check "$tmp/e3.mrb"
has "$tmp/err" "e3.mrb:6:12: error: body b has no coordinate 'w', so no mode has it" "no coordinate"
{ cat "$tmp/base.mrb"; printf 'analysis optimize {\n  vary k from 1 kN/m to 2 kN/m\n  roll b within 5 deg\n}\n'; } >"$tmp/e4.mrb"
expect 3 "a roll without a crankshaft" -- "$MRB" check "$tmp/e4.mrb"
has "$tmp/err" "e4.mrb:6:8: error: roll b needs its crankshaft: give 'torque_roll b = (ex, ey, ez)' in an analysis modal before this one" "no torque_roll"

echo "optimize.sh: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
