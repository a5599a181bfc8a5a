#!/bin/sh
# study.sh -- 'mrb study' checked against closed forms and against itself:
#   - a Monte Carlo study of the reference prism with its mounts' stiffness
#     (normal, 15 %) and their tilt (uniform, 20 %) varied: in every case the
#     vertical mode is decoupled, f_z = sqrt(4 (P sin^2 t + R cos^2 t) / m) / 2 pi
#     with P = 0.4 kz, R = kz (doc/theory.md), and the static sag under
#     gravity is m g / (4 (P sin^2 t + R cos^2 t)): both computed here from
#     each case's factors, to 1e-8;
#   - study_stats.csv against numpy's statistics of the same column;
#   - the same table serially, with -j 2 and with mpirun -n 2 (byte for
#     byte), the same again from the same seed, another from another seed;
#   - a table of cases, with a case that fails: reported with its
#     parameters, the others run, exit status 64 + 1;
#   - usage and model errors.
set -u
MRB=${MRB:-./mrb}
top_srcdir=${top_srcdir:-.}
PY=/usr/bin/python3
. "$top_srcdir/tests/lib.sh"
prism=$top_srcdir/models/prism.mrb
mc="--monte-carlo 300 --vary kz=normal(15%) --vary tilt=uniform(20%)"

expect 0 "a Monte Carlo study" -- "$MRB" -q study $mc "$prism" -o "$tmp/s1"
expect 0 "the same with -j 2" -- "$MRB" -q --no-plot study -j 2 $mc "$prism" -o "$tmp/s2"
cmp -s "$tmp/s1/study.csv" "$tmp/s2/study.csv" && ok || bad "-j 2 gives another table"
expect 0 "the same seed again" -- "$MRB" -q --no-plot study --seed 1 $mc "$prism" -o "$tmp/s3"
cmp -s "$tmp/s1/study.csv" "$tmp/s3/study.csv" && ok || bad "the same seed gives another table"
expect 0 "another seed" -- "$MRB" -q --no-plot study --seed 7 $mc "$prism" -o "$tmp/s4"
cmp -s "$tmp/s1/study.csv" "$tmp/s4/study.csv" && bad "another seed gives the same table" || ok
for f in study.csv study_stats.csv study.gp; do
    [ -s "$tmp/s1/$f" ] && ok || bad "no $f"
done
if command -v gnuplot >/dev/null 2>&1; then
    [ -s "$tmp/s1/study.png" ] && [ -s "$tmp/s1/study.svg" ] && ok || bad "no study.png"
fi

# across machines: two ranks share the cases, rank 0 writes the same table
if "$MRB" --version | grep -q "with MPI" && command -v mpirun >/dev/null 2>&1; then
    # Open MPI's own allocations at exit are not mrb's leaks
    ASAN_OPTIONS="${ASAN_OPTIONS:-}:detect_leaks=0" OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 \
        OMPI_MCA_rmaps_base_oversubscribe=1 mpirun -n 2 "$MRB" -q --no-plot study $mc "$prism" -o "$tmp/smpi" \
        >"$tmp/mpi.out" 2>&1 && ok || { bad "mpirun -n 2 mrb study"; sed 's/^/  /' "$tmp/mpi.out"; }
    cmp -s "$tmp/s1/study.csv" "$tmp/smpi/study.csv" && ok || bad "mpirun -n 2 gives another table"
else
    echo "study.sh: mrb is built without MPI or mpirun is missing: the run across ranks is not checked"
fi

# the engine-mount design model with rubber tolerances on its three axial
# rates: the same table serially, with -j 2 and across two MPI ranks
eng=$top_srcdir/models/engine_design.mrb
emc="--monte-carlo 200 --seed 11 --vary ke=normal(15%) --vary kg=normal(15%) --vary kfr=normal(15%)"
expect 0 "the engine's Monte Carlo study" -- "$MRB" -q --no-plot study $emc "$eng" -o "$tmp/e1"
expect 0 "the same with -j 2" -- "$MRB" -q --no-plot study -j 2 $emc "$eng" -o "$tmp/e2"
cmp -s "$tmp/e1/study.csv" "$tmp/e2/study.csv" && ok || bad "the engine study: -j 2 gives another table"
has "$tmp/e1/study.csv" "f engine.z [Hz]" "the engine study follows the bounce family"
if "$MRB" --version | grep -q "with MPI" && command -v mpirun >/dev/null 2>&1; then
    ASAN_OPTIONS="${ASAN_OPTIONS:-}:detect_leaks=0" OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 \
        OMPI_MCA_rmaps_base_oversubscribe=1 mpirun -n 2 "$MRB" -q --no-plot study $emc "$eng" -o "$tmp/empi" \
        >"$tmp/mpi.out" 2>&1 && ok || { bad "mpirun -n 2 on the engine"; sed 's/^/  /' "$tmp/mpi.out"; }
    cmp -s "$tmp/e1/study.csv" "$tmp/empi/study.csv" && ok || bad "the engine study: mpirun -n 2 gives another table"
fi

# a table of cases; the second cannot be read
cat >"$tmp/cases.csv" <<'EOF'
# kz and tilt of each case
kz,tilt
400 kN/m,15 deg
600 kN/,10 deg
"700 kN/m",0
EOF
expect 65 "a table with a case that fails" -- "$MRB" -q --no-plot study --table "$tmp/cases.csv" "$prism" -o "$tmp/t"
has "$tmp/err" "mrb: study: case 2 failed with kz = 600 kN/, tilt = 10 deg:" "the failed case and its parameters"
has "$tmp/t/study.csv" "2,failed,600 kN/,10 deg" "the failed case in study.csv"

if [ -x "$PY" ] && "$PY" -c 'import numpy' 2>/dev/null; then
    "$PY" - "$tmp" <<'EOP' && ok || bad "the study's numbers"
import csv, math, sys
import numpy as np
tmp = sys.argv[1]
fails = []
rho, a, b, phi, h, g = 7850, 0.6, 0.4, math.radians(75), 0.25, 9.81
m = rho * a * b * math.sin(phi) * h
def closed(kz, tilt):
    k = 4 * (0.4 * kz * math.sin(tilt) ** 2 + kz * math.cos(tilt) ** 2)
    return math.sqrt(k / m) / (2 * math.pi), -m * g / k
rows = list(csv.DictReader(open(tmp + '/s1/study.csv')))
if len(rows) != 300:
    fails.append('%d cases, not 300' % len(rows))
worst = 0
for r in rows:
    f, sag = closed(500e3 * float(r['kz factor']), math.radians(15) * float(r['tilt factor']))
    worst = max(worst, abs(float(r['f prism.z [Hz]']) / f - 1), abs(float(r['static prism.z [m]']) / sag - 1))
    if abs(float(r['share prism.z [%]']) - 100) > 1e-6:
        fails.append('case %s: the vertical mode is not decoupled' % r['case'])
if worst > 1e-8:
    fails.append('the vertical mode or the sag is %g off the closed form' % worst)
stats = {r['quantity']: r for r in csv.DictReader(open(tmp + '/s1/study_stats.csv'))}
for q in ('f prism.z [Hz]', 'f prism.y [Hz]', 'kz factor'):
    x = np.array([float(r[q]) for r in rows])
    s = stats[q]
    for key, want in (('mean', x.mean()), ('sd', x.std(ddof=1)), ('min', x.min()), ('max', x.max()),
                      ('median', np.median(x)), ('p5', np.percentile(x, 5)), ('p95', np.percentile(x, 95))):
        if abs(float(s[key]) - want) > 1e-8 * max(1, abs(want)):
            fails.append('%s %s: %s, numpy %r' % (q, key, s[key], want))
# the factors are what was asked: a sample of 300 from normal(1, 0.15) and uniform(0.8, 1.2)
kz = np.array([float(r['kz factor']) for r in rows])
tl = np.array([float(r['tilt factor']) for r in rows])
if not (abs(kz.mean() - 1) < 0.03 and abs(kz.std() - 0.15) < 0.03 and tl.min() >= 0.8 and tl.max() <= 1.2
        and abs(tl.std() - 0.4 / math.sqrt(12)) < 0.02):
    fails.append('the factors are not the distributions asked for: %g %g %g %g' % (kz.mean(), kz.std(), tl.min(), tl.max()))
# the table: each case against the closed form
t = list(csv.DictReader(open(tmp + '/t/study.csv')))
for r, (kz_, tilt) in ((t[0], (400e3, 15)), (t[2], (700e3, 0))):
    f, sag = closed(kz_, math.radians(tilt))
    if r['status'] != 'ok' or abs(float(r['f prism.z [Hz]']) / f - 1) > 1e-8:
        fails.append('table case %s: %s Hz, closed form %g' % (r['case'], r['f prism.z [Hz]'], f))
if t[1]['status'] != 'failed' or t[1]['f prism.z [Hz]'] != '':
    fails.append('the failed case has values')
for f in fails:
    print('FAIL:', f)
sys.exit(1 if fails else 0)
EOP
else
    echo "study.sh: NumPy is not installed: the numbers are not checked"
fi

# errors
expect 2 "both --table and --monte-carlo" -- "$MRB" study --table "$tmp/cases.csv" $mc "$prism"
has "$tmp/err" "mrb study takes either --table PARAMS.csv or --monte-carlo N" "both"
expect 2 "a study without cases" -- "$MRB" study "$prism"
expect 2 "a bad --vary" -- "$MRB" study --monte-carlo 5 --vary 'kz=gauss(15%)' "$prism" -o "$tmp/x"
has "$tmp/err" "--vary 'kz=gauss(15%)': expected NAME=normal(R%) (a relative standard deviation) or NAME=uniform(R%)" "a bad --vary"
expect 3 "a let the model does not have" -- "$MRB" study --monte-carlo 5 --vary 'stiff=normal(5%)' "$prism" -o "$tmp/x"
has "$tmp/err" "'stiff': the model has no 'let stiff' of a number outside 'for' and 'if' to vary" "an unknown let"
expect 2 "-j without study" -- "$MRB" -j 2 run "$prism"
has "$tmp/err" "--table, --monte-carlo, --vary and -j go with the command study" "-j without study"
expect 2 "-j 0" -- "$MRB" study -j 0 $mc "$prism"
printf 'kz,9tilt\n400 kN/m,3\n' >"$tmp/badhead.csv"
expect 2 "a header that is no name" -- "$MRB" study --table "$tmp/badhead.csv" "$prism" -o "$tmp/x"
has "$tmp/err" "badhead.csv:1:4: error: column 2 of the header is '9tilt', expected the name of a 'let' of the model" "the header"
printf 'kz\n400 kN/m,3\n' >"$tmp/badrow.csv"
expect 2 "a row of too many values" -- "$MRB" study --table "$tmp/badrow.csv" "$prism" -o "$tmp/x"
has "$tmp/err" "badrow.csv:2:1: error: 2 values, expected 1 (one for each of the header's names)" "the row"

echo "study.sh: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
