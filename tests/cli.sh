#!/bin/sh
# cli.sh -- the mrb command as a user meets it: exit statuses, the check
# summary, Matrix Market files written by CHOLMOD and read back, the CSV
# results of run, the modal files of a model above the dense limit, and
# outputs that a failed run leaves untouched.
set -u
MRB=${MRB:-./mrb}
top_srcdir=${top_srcdir:-.}
. "$top_srcdir/tests/lib.sh"

# close A B RTOL DESCRIPTION: |A - B| <= RTOL |B|
close() {
    if awk -v a="$1" -v b="$2" -v r="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; m = b < 0 ? -b : b; exit !(d <= r * m + 1e-300) }'
    then ok; else bad "$4: $1 vs $2"; fi
}

prism=$top_srcdir/models/prism.mrb

# ---- usage and exit statuses -------------------------------------------------
expect 0 "help" -- "$MRB" --help
expect 2 "no arguments" -- "$MRB"
expect 2 "unknown command" -- "$MRB" frobnicate "$prism"
expect 2 "unknown option" -- "$MRB" --bogus check "$prism"
has "$tmp/err" "unknown option '--bogus'" "the unknown option is named"
expect 2 "an unknown short option" -- "$MRB" -x check "$prism"
has "$tmp/err" "unknown option '-x'" "the unknown short option is named"
expect 2 "-o without its folder" -- "$MRB" check "$prism" -o
has "$tmp/err" "option '-o' expects a folder" "the missing argument is named"
expect 0 "long options after the file" -- "$MRB" check "$prism" --quiet --output "$tmp/lo" --define kz=700kN/m
expect 0 "--define=NAME=VALUE" -- "$MRB" --quiet --define=kz=700kN/m check "$prism"
expect 0 "help COMMAND" -- "$MRB" help transient
has "$tmp/out" "transient FILE" "help names the command"
expect 2 "help of an unknown command" -- "$MRB" help bogus
(cd "$tmp" && "$MRB" --no-plot --quiet run - < "$prism") >"$tmp/out" 2>"$tmp/err"
[ $? -eq 0 ] && ok || bad "a model on standard input runs"
[ -s "$tmp/stdin/modal_frequencies.csv" ] && ok || bad "a model on standard input writes to stdin/"
printf 'body b { mass 1; inertia (1, 1, 1) }\nbody b { mass 2; inertia (1, 1, 1) }\n' | "$MRB" check - >"$tmp/out" 2>"$tmp/err"
[ $? -eq 3 ] && ok || bad "a bad model on standard input: exit 3"
has "$tmp/err" "stdin:2:" "stdin names the model in its messages"
cp "$prism" "$tmp/-q.mrb"
(cd "$tmp" && "$MRB" --no-plot check -- -q.mrb) >"$tmp/out" 2>"$tmp/err"
[ $? -eq 0 ] && ok || bad "-- ends the options: a file named -q.mrb"
expect 2 "missing file argument" -- "$MRB" check
expect 2 "-D without =" -- "$MRB" -D kz check "$prism"
expect 2 "-D with a blank name" -- "$MRB" -D " =5" check "$prism"
expect 3 "missing model file" -- "$MRB" check "$tmp/nope.mrb"
has "$tmp/err" "cannot open '$tmp/nope.mrb'" "missing file message"

# ---- check ---------------------------------------------------------------------
expect 0 "check the prism" -- "$MRB" check "$prism"
has "$tmp/out" "mass         454.951 kg" "prism mass in check"
has "$tmp/out" "rigid-body modes: 0" "prism is restrained"
has "$tmp/out" "6 DOFs" "DOF count"

# ---- a model error: located, status 3, several errors in one run ---------------
printf 'body b {\n  mass 3 m\n  inertia (1, 1, 1)\n}\nlet x = 3 mm + 2 kg\n' >"$tmp/bad.mrb"
expect 3 "model error" -- "$MRB" check "$tmp/bad.mrb"
has "$tmp/err" "$tmp/bad.mrb:2:8: error: mass expects kg, got m" "first error located"
has "$tmp/err" "$tmp/bad.mrb:5:14: error: cannot add m and kg" "second error in the same run"
has "$tmp/err" "^" "caret under the culprit"

# empty file, binary garbage, a long line
: >"$tmp/empty.mrb"
expect 3 "empty file" -- "$MRB" check "$tmp/empty.mrb"
has "$tmp/err" "error: the model has no body" "empty file message"
head -c 2000 /dev/urandom >"$tmp/garbage.mrb" 2>/dev/null || printf '\001\002\003' >"$tmp/garbage.mrb"
expect 3 "binary garbage" -- "$MRB" check "$tmp/garbage.mrb"
awk 'BEGIN { printf "let x = "; for (i = 0; i < 20000; i++) printf "1 + "; print "1" }' >"$tmp/long.mrb"
expect 3 "very long line (no body)" -- "$MRB" check "$tmp/long.mrb"

# ---- -D overrides ------------------------------------------------------------------
expect 0 "-D override" -- "$MRB" -D 'kz=1000 kN/m' modal -o "$tmp/d" "$prism"
f3=$(awk -F, '$1 == 3 { print $2 }' "$tmp/d/modal_frequencies.csv")
# the vertical mode scales with sqrt(k): 10.3382 Hz * sqrt(2)
close "$f3" 14.6204 1e-4 "vertical mode with doubled kz"
expect 3 "-D naming no let" -- "$MRB" -D nothing=1 check "$prism"
expect 0 "-D with blanks around the name" -- "$MRB" -D ' kz = 500 kN/m' check "$prism"

# ---- matrices: written by CHOLMOD in Matrix Market, DOF labels beside ------------------
expect 0 "matrices" -- "$MRB" matrices "$prism" -o "$tmp/mat"
for f in M.mtx C.mtx K.mtx dofs.txt; do
    [ -s "$tmp/mat/$f" ] && ok || bad "matrices: $f missing"
done
has "$tmp/mat/K.mtx" "%%MatrixMarket matrix coordinate real symmetric" "Matrix Market header"
has "$tmp/mat/dofs.txt" "prism.gamma" "DOF labels"
# M(1,1) is the mass; read the entry back from the file
m11=$(awk '!/^%/ { if (n++ == 0) next; if ($1 == 1 && $2 == 1) print $3 }' "$tmp/mat/M.mtx")
close "$m11" 454.9510641821512 1e-12 "mass read back from M.mtx"
# K(3,3) = 4 (P sin^2 15 + R cos^2 15) with P = 200 kN/m, R = 500 kN/m
k33=$(awk '!/^%/ { if (n++ == 0) next; if ($1 == 3 && $2 == 3) print $3 }' "$tmp/mat/K.mtx")
close "$k33" 1919615.242270663 1e-12 "K(z, z) read back from K.mtx"

# ---- run: tables on stdout, CSV files in the folder -----------------------------------
expect 0 "run the prism" -- "$MRB" run "$prism" -o "$tmp/run"
has "$tmp/out" "kinetic energy distribution" "energy table printed"
has "$tmp/out" "natural frequencies (6 modes, 0 rigid-body)" "six frequencies"
for f in static.csv static_mounts.csv modal_frequencies.csv modal_shapes.csv modal_energy.csv; do
    [ -s "$tmp/run/$f" ] && ok || bad "run: $f missing"
done
has "$tmp/run/modal_energy.csv" "dof,unit,mode 1" "energy CSV header"
z=$(awk -F, '$1 == "prism" { print $4 }' "$tmp/run/static.csv")
# m g / (4 (P sin^2 15 + R cos^2 15))
close "$z" -0.0023249815074 1e-9 "static sag of the prism"
ls "$tmp/run" | grep -q '\.tmp\.' && bad "temporary files left behind" || ok

# default output folder named after the model, in the current directory
(cd "$tmp" && "$MRB" -q run "$prism" >/dev/null 2>&1 || true)
[ -s "$tmp/prism/modal_frequencies.csv" ] && ok || bad "default output folder ./prism"

# ---- a failed analysis: status 1, earlier results untouched -----------------------------------
cat >"$tmp/free.mrb" <<'EOM'
body p {
  shape box(0.6, 0.4, 0.2)
  density 1000
}
mount m1 {
  connect ground to p at p.corner(0, 0, 0)
  stiffness (0, 0, 1e5)
}
gravity 9.81
analysis static
EOM
mkdir -p "$tmp/keep"
echo "previous results" >"$tmp/keep/static.csv"
expect 1 "unrestrained static" -- "$MRB" run "$tmp/free.mrb" -o "$tmp/keep"
has "$tmp/err" "is free to translate along X" "unrestrained direction named"
has "$tmp/keep/static.csv" "previous results" "failed run left the old result"

# ---- two analyses of one kind write two sets of files ---------------------------------------
sed 's/^analysis static$/analysis static\nanalysis static { time 12 ms }/' "$prism" >"$tmp/two.mrb"
expect 0 "two static analyses" -- "$MRB" run "$tmp/two.mrb" -o "$tmp/two"
z1=$(awk -F, '$1 == "prism" { print $4 }' "$tmp/two/static.csv")
z2=$(awk -F, '$1 == "prism" { print $4 }' "$tmp/two/static_2.csv")
close "$z1" -0.0023249815074 1e-9 "first static: gravity only"
[ "$z1" != "$z2" ] && ok || bad "second static (inside the pulse) differs from the first"

# ---- transient: CSV, peaks, the figure script; Ctrl-C keeps what was computed ----------------
expect 0 "transient of the prism" -- "$MRB" --no-plot transient "$prism" -o "$tmp/tr"
has "$tmp/out" "prism.z [m]" "peak table"
has "$tmp/out" "products with A" "the exponential integrator's statistics (chosen for the prism)"
has "$tmp/out" "chosen because its estimated work is the smaller" "the reason for the choice"
[ -s "$tmp/tr/transient.csv" ] && [ -s "$tmp/tr/transient.gp" ] && ok || bad "transient.csv and transient.gp"
head -1 "$tmp/tr/transient.csv" | grep -q '^time \[s\],prism.x \[m\]' && ok || bad "transient CSV header"
rows=$(wc -l <"$tmp/tr/transient.csv")
[ "$rows" -eq 502 ] && ok || bad "transient: 501 rows and a header, got $rows lines"
# z peak: from the hand sag 2.325 mm plus the pulse response (the IDA test checks the values)
expect 3 "transient command without a transient analysis" -- "$MRB" transient "$tmp/free.mrb"
cat >"$tmp/long.mrb" <<'EOM'
body p { shape box(0.6, 0.4, 0.2); density 7850 }
mount m { connect ground to p at p.center; stiffness 1e5; rotational stiffness 1e3; damping 1 }
load f { on p; force (0, 0, 1 N) * sine(freq = 1 Hz) }
analysis transient { end 1e5 s; step 1 ms }
EOM
mkdir -p "$tmp/int"
echo "previous" >"$tmp/int/transient.csv"
"$MRB" -q --max-output 100000 transient "$tmp/long.mrb" -o "$tmp/int" 2>"$tmp/err" &
pid=$!
sleep 1
kill -INT "$pid"
wait "$pid"
st=$?
[ "$st" -eq 1 ] && ok || bad "interrupted transient: exit $st, want 1"
has "$tmp/err" "interrupted at t =" "interruption reported"
[ -s "$tmp/int/transient.partial.csv" ] && ok || bad "partial results kept"
has "$tmp/int/transient.csv" "previous" "earlier complete results left alone"

# an IDA failure says what to change, not only a return code
cat >"$tmp/ida.mrb" <<'EOM'
body p { mass 1 g; inertia (1e-6, 1e-6, 1e-6) }
mount m { connect ground to p at p.cg; stiffness 1e12; rotational stiffness 1e6 }
load f { on p; force (0, 0, 1) * step(start = 1 ms) }
analysis transient { end 1 s; step 0.5 s; method direct }
EOM
expect 1 "IDA failure" -- "$MRB" --no-plot transient "$tmp/ida.mrb" -o "$tmp/ida"
has "$tmp/err" "transient: IDA failed at t =" "IDA failure located in time"
has "$tmp/err" "loosen rtol" "IDA failure says what to change"
# without gnuplot the data and the script are written, and mrb says how to draw them
expect 0 "transient without gnuplot" -- env PATH=/nonexistent "$MRB" transient "$prism" -o "$tmp/nognu"
has "$tmp/err" "gnuplot is not installed" "missing gnuplot explained"
[ -s "$tmp/nognu/transient.gp" ] && [ -s "$tmp/nognu/transient.csv" ] && ok || bad "script and data without gnuplot"

# ---- frequency response and damping ---------------------------------------------------------
cat >"$tmp/fr.mrb" <<'EOM'
body b { mass 10 kg; inertia (1, 1, 1) }
mount g { connect ground to b at b.cg; stiffness 6e4; rotational stiffness 100; loss 0.1 }
load f { on b; force (0, 0, 100 N) * sine(freq = 5 Hz) }
analysis frequency { from 1 Hz to 20 Hz, points 50, log }
analysis transient { end 0.1 s }
EOM
expect 0 "frequency command" -- "$MRB" --no-plot frequency "$tmp/fr.mrb" -o "$tmp/fr"
head -1 "$tmp/fr/frequency.csv" | grep -q '^f \[Hz\],b.x amplitude \[m\],b.x phase \[deg\]' && ok || bad "frequency CSV header"
# 50 points, the natural frequencies inside (translations sqrt(6e4 / 10) / 2 pi = 12.3 Hz,
# rotations sqrt(100 / 1) / 2 pi = 1.59 Hz, each repeated three times: counted once), a header
[ "$(wc -l <"$tmp/fr/frequency.csv")" -eq 53 ] && ok || bad "frequency: 52 rows and a header"
expect 1 "a loss factor in a transient without loss_frequency" -- "$MRB" --no-plot transient "$tmp/fr.mrb" -o "$tmp/fr"
has "$tmp/err" "give 'loss_frequency F'" "loss_frequency asked for"
printf 'body b { mass 1; inertia (1, 1, 1) }\nmount g { connect ground to b at b.cg; stiffness 1e4; rotational stiffness 1 }\nanalysis frequency { from 1 Hz to 2 Hz }\n' >"$tmp/nosine.mrb"
expect 1 "a frequency sweep without a harmonic load" -- "$MRB" --no-plot frequency "$tmp/nosine.mrb" -o "$tmp/ns"
has "$tmp/err" "no load or base motion has a sine() history" "missing harmonic load explained"
# a long title goes above what a figure shows, wrapped by words into lines
# of at most 78 characters, each a quoted string of the model's text (its
# quote written as U+2019)
printf 'title "A title long enough that it and the name of a figure'"'"'s content do not fit on one line"\nbody b { mass 1; inertia (1, 1, 1) }\nmount g { connect ground to b at b.cg; stiffness 1e4; damping 10; rotational stiffness 1 }\nload f { on b; force (0, 0, 1 N) * sine(freq = 1 Hz) }\nanalysis frequency { from 1 Hz to 10 Hz; points 5 }\n' >"$tmp/long.mrb"
expect 0 "a long title" -- "$MRB" --no-plot frequency "$tmp/long.mrb" -o "$tmp/long"
prime=$(printf '\342\200\231')
grep -q "title 'A title long enough that it and the name of a figure${prime}s content do not fit on' \. \"\\\\n\" \. 'one line:' \. \"\\\\n\" \. 'frequency response of body b'" "$tmp/long/frequency.gp" && ok || bad "a long title wraps above the figure's subject"
# units: the same sweep in SI and in mm, gn and kN with real and imaginary
# parts; the first row of each (5 Hz), column by column
for u in si mm; do
    extra=; [ $u = mm ] && extra='; units "mm gn kN deg"; output complex'
    printf 'body b { mass 10 kg; inertia (1, 1, 1) kg*m^2 }\nmount m { connect ground to b at (0.1, 0, 0); stiffness 1e5 N/m; damping 80 N*s/m; rotational stiffness 1e4 }\nload f { on b; force (0, 0, 100 N) * sine(freq = 5 Hz) }\nanalysis frequency { from 5 Hz to 50 Hz; points 4; output acceleration; output mounts%s }\n' "$extra" >"$tmp/units_$u.mrb"
    expect 0 "a sweep in $u" -- "$MRB" --no-plot frequency "$tmp/units_$u.mrb" -o "$tmp/units_$u"
done
col() { awk -F, -v c="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == c) k = i; next } NR == 2 { print $k }' "$1"; }
zs=$(col "$tmp/units_si/frequency.csv" "b.z amplitude [m]"); zm=$(col "$tmp/units_mm/frequency.csv" "b.z amplitude [mm]")
close "$zm" "$(awk -v z="$zs" 'BEGIN { printf "%.17g", z * 1000 }')" 1e-9 "units: b.z in mm"
as=$(col "$tmp/units_si/frequency.csv" "b.z'' amplitude [m/s^2]"); ag=$(col "$tmp/units_mm/frequency.csv" "b.z'' amplitude [gn]")
close "$ag" "$(awk -v a="$as" 'BEGIN { printf "%.17g", a / 9.80665 }')" 1e-9 "units: b.z'' in gn"
bs=$(col "$tmp/units_si/frequency.csv" "b.beta amplitude [rad]"); bd=$(col "$tmp/units_mm/frequency.csv" "b.beta amplitude [deg]")
close "$bd" "$(awk -v b="$bs" 'BEGIN { printf "%.17g", b * 45 / atan2(1, 1) }')" 1e-9 "units: b.beta in deg"
fs=$(col "$tmp/units_si/frequency.csv" "m.FR amplitude [N]"); fk=$(col "$tmp/units_mm/frequency.csv" "m.FR amplitude [kN]")
close "$fk" "$(awk -v f="$fs" 'BEGIN { printf "%.17g", f / 1000 }')" 1e-9 "units: m.FR in kN"
re=$(col "$tmp/units_mm/frequency.csv" "b.z'' real [gn]"); im=$(col "$tmp/units_mm/frequency.csv" "b.z'' imaginary [gn]")
ph=$(col "$tmp/units_mm/frequency.csv" "b.z'' phase [deg]")
close "$(awk -v r="$re" -v i="$im" 'BEGIN { printf "%.17g", sqrt(r * r + i * i) }')" "$ag" 1e-9 "complex: |real + i imaginary| is the amplitude"
close "$(awk -v r="$re" -v i="$im" 'BEGIN { printf "%.17g", atan2(i, r) * 45 / atan2(1, 1) }')" "$ph" 1e-7 "complex: its angle is the phase"
grep -q "b.z \[mm\]" "$tmp/out" && ok || bad "units: the peak table says mm"
# the same in a transient: a row of the SI file and of the mm, gn, kN one
for u in si mm; do
    extra=; [ $u = mm ] && extra='; units "mm gn kN deg"'
    printf 'body b { mass 10 kg; inertia (1, 1, 1) kg*m^2 }\nmount m { connect ground to b at (0.1, 0, 0); stiffness 1e5 N/m; damping 80 N*s/m; rotational stiffness 1e4 }\nload f { on b; force (0, 0, 100 N) * rect(width = 5 ms) }\nanalysis transient { end 20 ms; step 1 ms; output acceleration; output mounts%s }\n' "$extra" >"$tmp/tunits_$u.mrb"
    expect 0 "a transient in $u" -- "$MRB" --no-plot transient "$tmp/tunits_$u.mrb" -o "$tmp/tunits_$u"
done
trow() { awk -F, -v c="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == c) k = i; next } NR == 12 { print $k }' "$1"; }
zs=$(trow "$tmp/tunits_si/transient.csv" "b.z [m]"); zm=$(trow "$tmp/tunits_mm/transient.csv" "b.z [mm]")
close "$zm" "$(awk -v z="$zs" 'BEGIN { printf "%.17g", z * 1000 }')" 1e-9 "transient units: b.z in mm"
as=$(trow "$tmp/tunits_si/transient.csv" "b.z'' [m/s^2]"); ag=$(trow "$tmp/tunits_mm/transient.csv" "b.z'' [gn]")
close "$ag" "$(awk -v a="$as" 'BEGIN { printf "%.17g", a / 9.80665 }')" 1e-9 "transient units: b.z'' in gn"
fs=$(trow "$tmp/tunits_si/transient.csv" "m.FR [N]"); fk=$(trow "$tmp/tunits_mm/transient.csv" "m.FR [kN]")
close "$fk" "$(awk -v f="$fs" 'BEGIN { printf "%.17g", f / 1000 }')" 1e-9 "transient units: m.FR in kN"
printf 'body b { mass 1; inertia (1, 1, 1) }\nmount m { connect ground to b at b.cg; stiffness 1e4; damping 1; rotational stiffness 1 }\nload f { on b; force (0, 0, 1) * sine(freq = 1 Hz) }\nanalysis frequency { from 1 Hz to 2 Hz; units "mm Hz" }\n' >"$tmp/badunit.mrb"
expect 3 "a unit of frequency in units" -- "$MRB" check "$tmp/badunit.mrb"
has "$tmp/err" "'Hz' is not a unit of displacement, velocity, acceleration, angle, force or moment" "units: a wrong kind named"
printf 'body b { mass 10 kg; inertia (1, 1, 1) kg*m^2 }\nmount m { connect ground to b at (0, 0, 0); stiffness 1e5 N/m; rotational stiffness 1e4 }\nanalysis random { from 5 Hz to 2000 Hz; input z = psd((5 Hz, 0.01 gn^2/Hz), (2000 Hz, 0.01 gn^2/Hz)) }\n' >"$tmp/rnd.mrb"
expect 1 "a random input on an undamped model" -- "$MRB" --no-plot run "$tmp/rnd.mrb" -o "$tmp/rnd"
has "$tmp/err" "has no damping, so its response to a random input is unbounded" "undamped random refused"
printf 'body b { mass 1; inertia (1, 1, 1) }\nmount g { connect ground to b at b.cg; stiffness 1e4; damping 10; rotational stiffness 1 }\n' >"$tmp/dm.mrb"
expect 0 "damped modes" -- "$MRB" --no-plot modal "$tmp/dm.mrb" -o "$tmp/dm"
has "$tmp/out" "damped modes (eigenvalues s of the first-order system)" "damped mode table"
[ -s "$tmp/dm/modal_damped.csv" ] && ok || bad "modal_damped.csv written"

printf 'body b { mass 1; inertia (1, 1, 1) }\nmount g { connect ground to b at b.cg; stiffness 1e4; rotational stiffness 1 }\nbase { displacement (0, 0, 1 mm) * sine(freq = 1 Hz) }\nanalysis frequency { from 1 Hz to 20 Hz }\nanalysis transient { end 1 s }\n' >"$tmp/base.mrb"
expect 0 "transmissibility" -- "$MRB" --no-plot frequency "$tmp/base.mrb" -o "$tmp/base"
head -1 "$tmp/base/frequency.csv" | grep -q 'b.z/base.z transmissibility \[1\]' && ok || bad "transmissibility columns"
expect 1 "a displacement base in a transient" -- "$MRB" --no-plot transient "$tmp/base.mrb" -o "$tmp/base"
has "$tmp/err" "give the base motion as an acceleration" "transient base input explained"
sed 's/analysis transient { end 1 s }/analysis transient { end 1 s; method modal }/' "$tmp/base.mrb" >"$tmp/basem.mrb"
expect 1 "a displacement base in a modal transient" -- "$MRB" --no-plot transient "$tmp/basem.mrb" -o "$tmp/basem"
has "$tmp/err" "impulses at the corners" "the modal transient refuses it too, and says why"

# summary.json: valid JSON to an independent parser, and the same numbers as
# the CSV files (the cabinet: modes, random RMS, warnings; the shock mount:
# spectrum peaks and shock response spectra)
if command -v python3 >/dev/null 2>&1; then
    for mdl in cabinet shockmount; do
        expect 0 "mrb run $mdl" -- "$MRB" -q --no-plot run "$top_srcdir/models/$mdl.mrb" -o "$tmp/sj_$mdl"
    done
    python3 - "$tmp" <<'EOP' && ok || bad "summary.json does not match the CSV files"
import csv, json, sys
d = sys.argv[1]
c = json.load(open(d + "/sj_cabinet/summary.json"))
assert c["model"]["bodies"] == 1 and abs(c["model"]["mass"] - 291) < 1e-9 and c["model"]["dofs"] == 6
kinds = [a["kind"] for a in c["analyses"]]
assert kinds == ["modal", "static", "frequency", "transient", "random"], kinds
rows = list(csv.reader(open(d + "/sj_cabinet/modal_frequencies.csv")))[1:]
modes = c["analyses"][0]["modes"]
assert len(modes) == len(rows) == 6
for m, r in zip(modes, rows):
    assert abs(m["f"] - float(r[1])) <= 1e-9 * float(r[1]), (m, r)
assert modes[2]["output"] == "cab.z" and modes[2]["share"] > 99
rms = {r[0]: float(r[2]) for r in list(csv.reader(open(d + "/sj_cabinet/random_rms.csv")))[1:]}
for r in c["analyses"][4]["rms"]:
    assert abs(r["rms"] - rms[r["output"]]) <= 1e-9 * max(rms[r["output"]], 1e-300), r
assert c["analyses"][3]["loads"] == "shock"
assert any("beyond its travel" in w for w in c["warnings"])
s = json.load(open(d + "/sj_shockmount/summary.json"))
sp = [a for a in s["analyses"] if a["kind"] == "spectrum"][0]
peaks = {r[0]: float(r[2]) for r in list(csv.reader(open(d + "/sj_shockmount/spectrum.csv")))[1:]}
for p in sp["peaks"]:
    assert abs(p["peak"] - peaks[p["output"]]) <= 1e-9 * max(peaks[p["output"]], 1e-300), p
assert abs(sum(m["m_eff z"] for m in sp["modes"]) - 45) < 1e-9
tr = [a for a in s["analyses"] if a["kind"] == "transient"]
assert len(tr) == 2 and all(any(x["output"] == "base.z''" for x in t["srs"]) for t in tr)
assert any("fragility" in w for w in s["warnings"])
EOP
fi

# ---- resource limits a user can raise --------------------------------------------------------
awk 'BEGIN { for (i = 1; i <= 12; i++) printf "body b%d { mass 1; inertia (1, 1, 1) }\n", i }' >"$tmp/twelve.mrb"
expect 3 "more bodies than --max-bodies" -- "$MRB" --max-bodies 10 check "$tmp/twelve.mrb"
has "$tmp/err" "more than 10 bodies: the limit stops a runaway model" "body limit explained"
expect 0 "the limit raised" -- "$MRB" --max-bodies 12 check "$tmp/twelve.mrb"
expect 2 "a bad --max-bodies" -- "$MRB" --max-bodies 0 check "$tmp/twelve.mrb"


# ---- include, parameter files and output selection for large models -------------------------------
mkdir -p "$tmp/inc/parts"
printf 'mount type iso(k = 1e5 N/m) { stiffness (k, k, 2 * k); rotational stiffness (1, 1, 1) }\n' >"$tmp/inc/parts/iso.mrb"
printf 'include "iso.mrb"\nlet m = 10 kg\n' >"$tmp/inc/parts/lib.mrb"
printf 'include "parts/lib.mrb"\nlet N = 3\nbody type blk { mass m; inertia (1, 1, 1) }\nfor i in 1..N {\n  body b[i] : blk { at (i, 0, 0) }\n  mount s[i] : iso { connect if i == 1 then ground else b[i-1] to b[i] at (i - 0.5, 0, 0) }\n}\nanalysis modal\n' >"$tmp/inc/main.mrb"
expect 0 "an include relative to the including file, inside an include" -- "$MRB" check "$tmp/inc/main.mrb"
has "$tmp/out" "3 bodies" "the included types build the chain"
printf 'let q = 3 * nothing\n' >"$tmp/inc/parts/bad.mrb"
printf 'include "parts/bad.mrb"\n' >"$tmp/inc/usebad.mrb"
expect 3 "an error in an included file" -- "$MRB" check "$tmp/inc/usebad.mrb"
has "$tmp/err" "parts/bad.mrb:1:13: error: unknown name 'nothing'" "located in the included file"
grep -q "is included from .*usebad.mrb:1:9" "$tmp/err" && ok || bad "the include chain names the including line"
printf 'include "b.mrb"\n' >"$tmp/inc/a.mrb"; printf 'include "a.mrb"\n' >"$tmp/inc/b.mrb"
expect 3 "an include cycle" -- "$MRB" check "$tmp/inc/a.mrb"
has "$tmp/err" '"a.mrb" is already being read: it would include itself' "cycle detected"
printf 'include "missing.mrb"\n' >"$tmp/inc/miss.mrb"
expect 3 "a missing include" -- "$MRB" check "$tmp/inc/miss.mrb"
has "$tmp/err" 'cannot include "missing.mrb"' "missing include named"

printf '# study\nlet N = 5\nlet m = 20 kg\n' >"$tmp/inc/study.param"
expect 0 "a parameter file" -- "$MRB" -P "$tmp/inc/study.param" check "$tmp/inc/main.mrb"
has "$tmp/out" "5 bodies" "the parameter file sets N"
has "$tmp/out" "mass         20 kg" "the parameter file sets m, a let of an included file"
expect 0 "-D wins over a parameter file" -- "$MRB" -D N=2 --param "$tmp/inc/study.param" check "$tmp/inc/main.mrb"
has "$tmp/out" "2 bodies" "-D wins"
printf 'let N = 2\nlet nope = 1\n' >"$tmp/inc/extra.param"
expect 3 "a parameter the model does not have" -- "$MRB" -P "$tmp/inc/extra.param" check "$tmp/inc/main.mrb"
has "$tmp/err" "extra.param:2:5: error: the model has no 'let nope' for this parameter to override" "located in the parameter file"
expect 2 "-P without a file" -- "$MRB" check "$tmp/inc/main.mrb" -P

# a chain above MRB_OUTPUT_BODIES: no histories unless chosen, peaks of every body
cat >"$tmp/big.mrb" <<'EOM'
let N = 150
for i in 1..N {
  body b[i] { mass 1; inertia (1, 1, 1); at (i, 0, 0) }
  mount s[i] { connect if i == 1 then ground else b[i-1] to b[i] at (i - 0.5, 0, 0); stiffness 1e4; rotational stiffness 10 }
}
load kick { on b[150]; force (0, 0, 10 N) * rect(start = 0, width = 10 ms) }
analysis transient { end 0.1 s; step 10 ms }
analysis transient { end 0.1 s; step 10 ms; bodies "b[1] b[14?]"; mounts "s[150]" }
EOM
expect 0 "a transient of 150 bodies" -- "$MRB" --no-plot transient "$tmp/big.mrb" -o "$tmp/big"
has "$tmp/out" "no body columns are written unless chosen" "large default explained"
[ "$(head -1 "$tmp/big/transient.csv")" = "time [s]" ] && ok || bad "no body columns by default"
[ "$(wc -l <"$tmp/big/transient_peaks.csv")" -eq 151 ] && ok || bad "peaks of all 150 bodies"
has "$tmp/big/transient_peaks.csv" "b[150]," "peaks name the bodies"
expect 0 "a chosen selection" -- "$MRB" --no-plot run "$tmp/big.mrb" -o "$tmp/big"
cols=$(head -1 "$tmp/big/transient_2.csv" | tr ',' '\n' | wc -l)
[ "$cols" -eq $((1 + 11 * 6 + 3)) ] && ok || bad "b[1] and b[140..149] and one mount: $cols columns"
head -1 "$tmp/big/transient_2.csv" | grep -q 's\[150\].FR \[N\]' && ok || bad "mount forces of the chosen mount"
printf 'for i in 1..2 { for j in 1..2 { body c[i, j] { mass 1; inertia (1, 1, 1); at (i, j, 0) }
  mount g[i, j] { connect ground to c[i, j] at c[i, j].cg; stiffness 1e4; rotational stiffness 10 } } }
load p { on c[1,2]; force (0, 0, 1 N) * step(start = 0) }
analysis transient { end 10 ms; step 5 ms }
' >"$tmp/comma.mrb"
expect 0 "names with commas" -- "$MRB" --no-plot transient "$tmp/comma.mrb" -o "$tmp/comma"
head -1 "$tmp/comma/transient.csv" | grep -qF '"c[1,1].x [m]","c[1,1].y [m]"' && ok || bad "a label with a comma is quoted"
grep -qF '"c[1,2]",' "$tmp/comma/transient_peaks.csv" && ok || bad "a body name with a comma is quoted"

# the transient by modal superposition: the report says so; the direct method's initial conditions are refused
printf 'body b { mass 1; inertia (1, 1, 1) }\nmount g { connect ground to b at b.cg; stiffness 1e4; rotational stiffness 10 }\nload p { on b; force (0, 0, 1 N) * rect(start = 0, width = 10 ms) }\nanalysis transient { end 0.5 s; method modal; modes 3 }\nanalysis transient { end 0.5 s; method modal; displacement b = (0, 0, 1 mm, 0, 0, 0) }\n' >"$tmp/mt.mrb"
expect 1 "modal transient with initial displacements" -- "$MRB" --no-plot run "$tmp/mt.mrb" -o "$tmp/mt"
has "$tmp/out" "modal superposition: 3 modes" "the modal method reported"
has "$tmp/out" "static correction of the 1 load shapes" "the static correction reported"
has "$tmp/err" "initial displacements and velocities to the direct method" "initial conditions refused"
# ---- modal above the dense limit: the sparse solver, and no file of n x n or n x k beyond the shapes ----
sh "$top_srcdir/bench/gen_chain.sh" -r 1e3 600 "$tmp/big.mrb"
expect 0 "modal of 3600 DOFs" -- "$MRB" modal "$tmp/big.mrb" -o "$tmp/big"
has "$tmp/out" "the lowest 20 of 3600 modes, by shift-invert Lanczos" "sparse solver reported"
has "$tmp/out" "none missed" "Sturm check reported"
has "$tmp/out" "no modal_energy.csv for more than 3000 DOFs" "energy file skipped, said"
[ "$(wc -l <"$tmp/big/modal_frequencies.csv")" -eq 21 ] && ok || bad "20 frequencies written"
[ "$(wc -l <"$tmp/big/modal_shapes.csv")" -eq 3601 ] && ok || bad "3600 x 20 shapes written"
[ ! -e "$tmp/big/modal_energy.csv" ] && [ ! -e "$tmp/big/modal.gp" ] && ok || bad "no energy file or heat map"

# ---- output that cannot be written: status 4 -----------------------------------------------------
echo x >"$tmp/file"
expect 4 "output folder is a file" -- "$MRB" run "$prism" -o "$tmp/file"

# setup.sh takes --tests (the test tools too) and nothing else; the check
# stops before it installs or builds anything
expect 2 "setup.sh with an unknown option" -- sh "$top_srcdir/setup.sh" --bogus
has "$tmp/err" "usage: sh setup.sh [--tests]" "setup.sh's usage"
grep -q 'test_packages=.*valgrind' "$top_srcdir/setup.sh" && ! grep -q '^  libarpack2-dev.*valgrind' "$top_srcdir/setup.sh" \
    && ok || bad "setup.sh installs the test tools only with --tests"

echo "cli.sh: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
