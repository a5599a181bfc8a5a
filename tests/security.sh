#!/bin/sh
# security.sh -- a model file is untrusted input: running mrb on one reads
# its includes and writes inside its output folder, nothing more; a
# half-written result is never reported as success; limits stop a runaway
# model with a message.  One case per fault of issue 17, each of which
# failed before its fix.
set -u
MRB=${MRB:-./mrb}
# AddressSanitizer maps terabytes of shadow memory: no ulimit -v test can
# pass under it ('configure --enable-asan' exports MRB_ASAN=yes to the tests)
asan=no
if [ "${MRB_ASAN:-no}" = yes ] || [ -n "${ASAN_OPTIONS:-}" ]; then asan=yes; fi
top_srcdir=${top_srcdir:-.}
. "$top_srcdir/tests/lib.sh"
cd "$tmp" || exit 1
none() {  # none DESCRIPTION PATH...: none of the paths exists
    what=$1; shift
    for p in "$@"; do
        if [ -e "$p" ] || [ -L "$p" ]; then bad "$what: $p exists"; else ok; fi
    done
}
no_tmp() {  # no_tmp DIR DESCRIPTION: no temporary file is left
    left=$(find "$1" -name '*.tmp.*' 2>/dev/null | head -3)
    if [ -z "$left" ]; then ok; else bad "$2: left $left"; fi
}

# a box on one mount, pushed: a transient with a figure, a sweep
body() {
    cat <<'EOM'
body b { shape box(0.4 m, 0.3 m, 0.2 m); density 7850 kg/m^3 }
mount m { connect ground to b at b.center; stiffness (2e5, 3e5, 4e5) N/m; damping (200, 200, 200) N*s/m }
load f { on b; force (0, 0, 1 kN) * rect(0, 10 ms) }
EOM
}
transient() { body; echo 'analysis transient { end 0.05 s; step 1 ms }'; }

have_gnuplot=0
command -v gnuplot >/dev/null 2>&1 && have_gnuplot=1
[ "$have_gnuplot" = 1 ] || echo "security.sh: gnuplot is not installed: the cases that need it are skipped"

# ---- 1. model text never runs as gnuplot commands -----------------------------
if [ "$have_gnuplot" = 1 ]; then
    n=0
    for t in "title \"x\\\" ; system(\\\"touch $tmp/p1\\\") ; \\\"\"" \
             "title \"a \`touch $tmp/p2\` b\"" \
             "title \"x\\nsystem 'touch $tmp/p4'\\n# \"" \
             "title \"q' . system('touch $tmp/p5') . '\""; do
        n=$((n + 1))
        { printf '%s\n' "$t"; transient; } > "t$n.mrb"
        expect 0 "title $n runs" -- "$MRB" -q run "t$n.mrb" -o "o$n"
        [ -s "o$n/transient_b.png" ] && ok || bad "title $n: no figure drawn"
    done
    transient > 'm`touch p3`.mrb'
    expect 0 "a file name with backquotes runs" -- "$MRB" -q run 'm`touch p3`.mrb' -o o6
    [ -s o6/transient_b.png ] && ok || bad "a file name with backquotes: no figure drawn"
    none "a command ran from model text" "$tmp/p1" "$tmp/p2" p3 o6/p3 "$tmp/p4" "$tmp/p5"
    has o3/transient.gp "noenhanced" "model text is drawn as it is written"
fi
# a fuzz of titles through every figure: pieces of gnuplot and shell syntax
# around a command that would leave a canary; none may ever run
if [ "$have_gnuplot" = 1 ]; then
    body > fz.base
    echo 'analysis modal' >> fz.base
    echo 'analysis transient { end 0.01 s; step 1 ms }' >> fz.base
    sed -i 's/rect(0, 10 ms)/rect(0, 10 ms) + (0, 0, 1 N) * sine(5 Hz)/' fz.base
    echo 'analysis frequency { from 1 Hz to 50 Hz; points 5 }' >> fz.base
    awk -v seed=17 -v dir="$tmp" 'BEGIN {
        srand(seed)
        n = split("` ` '"'"' '"'"' \\\" \\n ; ) ( @ $ # { } system( print exit ! \\ \\t .", p, " ")
        for (k = 1; k <= 40; k++) {
            t = ""
            for (i = 0; i < 6; i++) t = t p[int(rand() * n) + 1]
            t = t "system(\"touch " dir "/canary" k "\")" p[int(rand() * n) + 1] "`touch " dir "/canary" k "`"
            for (i = 0; i < 4; i++) t = t p[int(rand() * n) + 1]
            gsub(/"/, "\\\"", t)
            printf "title \"%s\"\n", t > ("fz" k ".mrb")
        }
    }'
    k=1
    while [ $k -le 40 ]; do
        cat fz.base >> "fz$k.mrb"
        "$MRB" -q run "fz$k.mrb" -o "fzo$k" >/dev/null 2>&1
        k=$((k + 1))
    done
    left=$(ls "$tmp" | grep -c '^canary' || true)
    [ "$left" -eq 0 ] && ok || bad "a fuzzed title ran a command ($left canaries)"
    drawn=$(ls fzo*/modal.png fzo*/frequency_b.png fzo*/transient_b.png 2>/dev/null | wc -l)
    [ "$drawn" -ge 45 ] && ok || bad "the fuzzed models that parse draw their figures: $drawn of 3 x 40"
    hasnt_outside=$(find "$tmp" -newer fz.base -type f ! -path "$tmp/fzo*" ! -name 'fz*.mrb' ! -name out ! -name err | head -3)
    [ -z "$hasnt_outside" ] && ok || bad "the fuzzed runs wrote outside their folders: $hasnt_outside"
fi

# the terminal: a title's control bytes are not printed raw
printf 'title "bell\007 esc\033[31m red"\n' > ctl.mrb
body >> ctl.mrb
expect 0 "a title with control bytes" -- "$MRB" check ctl.mrb
if LC_ALL=C grep -q "$(printf '\033')" out || LC_ALL=C grep -q "$(printf '\007')" out; then
    bad "raw ESC or BEL bytes reach the terminal"
else ok; fi

# ---- 2. figures are atomic and do not follow links ------------------------------
if [ "$have_gnuplot" = 1 ]; then
    transient > link.mrb
    mkdir -p lo
    echo "precious" > precious.txt
    ln -s "$tmp/precious.txt" lo/transient_b.png
    expect 0 "a link planted at a figure" -- "$MRB" -q run link.mrb -o lo
    has precious.txt "precious" "the link's target is untouched"
    [ -f lo/transient_b.png ] && [ ! -L lo/transient_b.png ] && ok || bad "the figure replaces the link"
    no_tmp lo "figures drawn"
    # a full disk (here a file size limit) cuts a figure short: an error, and
    # no truncated figure; the CSV (small) is written
    body > big.mrb
    echo 'analysis transient { end 0.02 s; step 1 ms }' >> big.mrb
    if command -v prlimit >/dev/null 2>&1; then
        (trap '' XFSZ; exec prlimit --fsize=40000 "$MRB" -q run big.mrb -o full) >out 2>err
        got=$?
        [ "$got" -eq 4 ] && ok || { bad "a figure cut short: exit $got, want 4"; cat err; }
        has err "incomplete" "a figure cut short is reported"
        [ -f full/transient_b.svg ] && ! tail -c 20 full/transient_b.svg | grep -q '</svg>' &&
            bad "a truncated SVG is left" || ok
        no_tmp full "a figure cut short"
    fi
fi

# ---- 3, 4, 18. output folders ---------------------------------------------------
body > m.mrb
sed -i 's/stiffness (2e5, 3e5, 4e5) N\/m;/stiffness (2e5, 3e5, 4e5) N\/m; rotational stiffness (1e4, 1e4, 1e4) N*m\/rad;/' m.mrb
echo 'analysis static' >> m.mrb
expect 4 "-o ''" -- "$MRB" -q run m.mrb -o ""
has err "empty" "-o '' says the name is empty"
mkdir -p sub/deeper && cp m.mrb 'sub/deeper/...mrb' && cp m.mrb 'sub/deeper/..mrb'
(cd sub/deeper && "$MRB" -q run '...mrb' >/dev/null 2>&1 && "$MRB" -q run '..mrb' >/dev/null 2>&1) && ok ||
    bad "models named ...mrb and ..mrb run"
none "results written above the output folder" sub/static.csv sub/deeper/static.csv
[ -f sub/deeper/out/static.csv ] && ok || bad "...mrb writes into a child folder 'out'"
ln -s "$tmp/nowhere" dangling
expect 4 "a dangling link as -o" -- "$MRB" -q run m.mrb -o dangling
has err "symbolic link" "a dangling -o is named as a link"

# ---- 5. an include quotes only model files ---------------------------------------
printf 'root:SECRETHASH:19000:0:99999:7:::\n' > shadow
printf 'include "shadow"\n' > inc.mrb
expect 3 "including a file that is not a model" -- "$MRB" check inc.mrb
hasnt err "SECRETHASH" "a non-model file's lines are quoted"
has err "not shown" "the message says the text is not shown"
printf 'topsecretpassword\n' > pw
printf 'include "pw"\n' > incpw.mrb
expect 3 "including a one-word secret" -- "$MRB" check incpw.mrb
hasnt err "topsecretpassword" "a non-model file's words are quoted in a message"
printf 'body b { mass 1 kg; inertia (1, 1, 1) kg*m^2 }\nbody b { mass 2 kg }\n' > part.mrb
printf 'include "part.mrb"\n' > inc2.mrb
expect 3 "an included model file with an error" -- "$MRB" check inc2.mrb
has err "body b { mass 2 kg }" "a .mrb file's lines are still quoted"

# ---- 6. a full disk while a result streams is exit 4 with the reason --------------
if command -v prlimit >/dev/null 2>&1; then
    body > long.mrb
    echo 'analysis transient { end 2 s; step 0.1 ms; output velocity; output acceleration }' >> long.mrb
    (trap '' XFSZ; exec prlimit --fsize=200000 "$MRB" --no-plot run long.mrb -o fl) >out 2>err
    got=$?
    [ "$got" -eq 4 ] && ok || { bad "transient.csv on a full disk: exit $got, want 4"; cat err; }
    has err "File too large" "the OS's reason is given"
    hasnt out "results in" "no 'results in' over a failed write"
    none "no transient.csv" fl/transient.csv
    no_tmp fl "a failed transient write"
    body > sweep.mrb
    sed -i 's/rect(0, 10 ms)/sine(10 Hz)/' sweep.mrb
    echo 'analysis frequency { from 1 Hz to 100 Hz; points 20000; output velocity; output acceleration }' >> sweep.mrb
    (trap '' XFSZ; exec prlimit --fsize=200000 "$MRB" --no-plot run sweep.mrb -o fs) >out 2>err
    got=$?
    [ "$got" -eq 4 ] && ok || { bad "frequency.csv on a full disk: exit $got, want 4"; cat err; }
    has err "File too large" "the OS's reason is given for the sweep"
    no_tmp fs "a failed sweep write"
fi

# ---- 7, 8. stiff modes: the modal transient stays exact; soft ones are not rigid -----
cat > stiff.mrb <<'EOM'
body a { mass 1 kg; inertia (1, 1, 1) kg*m^2 }
mount m { connect ground to a at a.center; stiffness (1e28, 1e4, 1e4) N/m; rotational stiffness (1, 1, 1) N*m/rad }
load f { on a; force (1 kN, 1 kN, 0) * rect(0, 10 ms) }
analysis transient { end 0.1 s; step 1 ms; method modal; modes 6 }
EOM
expect 0 "a 1e28 N/m mode in the modal transient" -- "$MRB" --no-plot run stiff.mrb -o stiff
y=$(awk -F, '$1 == "a" { print $4 }' stiff/transient_peaks.csv)
x=$(awk -F, '$1 == "a" { print $2 }' stiff/transient_peaks.csv)
awk -v x="$x" -v y="$y" 'BEGIN { exit !(x <= 2.0001e-25 && y > 0.0958 && y < 0.0960) }' && ok ||
    bad "the stiff modal transient: peaks x $x (want <= 2e-25), y $y (want 0.0959)"
has out "rigid-body modes: 0" "a 1e4 N/m mode beside a 1e28 N/m one is not rigid"

# ---- 9, 10. overflow is an error, never a non-finite number in a result -----------
printf 'body b { mass 1 kg; inertia (1, 1, 1) kg*m^2 }\nmount m { connect ground to b at (1e308, 0, 0); stiffness 1e3 }\n' > ovf.mrb
expect 1 "a mount at 1e308 m" -- "$MRB" check ovf.mrb
has err "ovf.mrb:2:7: error: the stiffness of mount 'm' overflows" "the overflowing mount is named"
expect 1 "matrices of a mount at 1e308 m" -- "$MRB" matrices ovf.mrb -o ovfm
printf 'body b { mass 100 kg; inertia (100, 100, 100) kg*m^2 }\nmount m { connect ground to b at b.center; stiffness 1e3 }\ndamping rayleigh(1e307, 0)\n' > ray.mrb
expect 1 "Rayleigh alpha 1e307" -- "$MRB" check ray.mrb
has err "Rayleigh" "the Rayleigh overflow is named"
printf 'body b { mass 1e-300 kg; inertia (1e-300, 1e-300, 1e-300) kg*m^2 }\nmount m { connect ground to b at b.center; stiffness 1e300; rotational stiffness 1e300 }\n' > tiny.mrb
expect 1 "a state space that overflows" -- "$MRB" statespace tiny.mrb -o tinyss
none "no statespace.mat with non-finite entries" tinyss/statespace.mat
cat > facc.mrb <<'EOM'
body b { mass 1e-300 kg; inertia (1e-300, 1e-300, 1e-300) kg*m^2 }
mount m { connect ground to b at b.center; stiffness (1, 1, 1) N/m; rotational stiffness 1 }
load f { on b; force (1e300 N, 0, 0) * sine(1 Hz) }
analysis frequency { from 1 Hz to 10000 Hz; points 50; output acceleration }
EOM
expect 1 "accelerations that overflow in a sweep" -- "$MRB" --no-plot run facc.mrb -o facc
has err "not finite" "a non-finite acceleration is an error"
none "no frequency.csv with inf" facc/frequency.csv

# ---- 14, 16. output size is bounded; the modal method's memory follows the model -----
cat > huge_out.mrb <<'EOM'
for i in 1..100 { body b[i] { mass 1 kg; inertia (1, 1, 1) kg*m^2; at (i, 0, 0) }
    mount m[i] { connect ground to b[i] at b[i].center; stiffness 1e4; rotational stiffness 100 } }
load f { on b[1]; force (1 N, 0, 0) * step(0) }
analysis transient { end 1e5 s; step 1 ms; output velocity; output acceleration; output mounts }
EOM
expect 1 "a transient that would write 3.8 TB" -- timeout 20 "$MRB" -q run huge_out.mrb -o hugeo
has err "--max-output" "the projected size and its option are named"
cat > longmodal.mrb <<'EOM'
body a { mass 1 kg; inertia (1, 1, 1) kg*m^2 }
mount m { connect ground to a at a.center; stiffness (1e4, 2e4, 3e4) N/m; rotational stiffness (10, 20, 30) }
load f { on a; force (1 N, 0, 0) * step(0) }
analysis transient { end 300 s; step 1 ms; method modal; modes 6 }
EOM
if [ "$asan" = no ]; then
    (ulimit -v 2000000; exec "$MRB" -q --no-plot run longmodal.mrb -o longm) >out 2>err
    got=$?
    [ "$got" -eq 0 ] && ok || { bad "a 6-DOF modal transient of 3e5 rows in 2 GB: exit $got"; tail -3 err; }
fi

# ---- 11. the scanner is linear in blank and comment lines ---------------------------
awk 'BEGIN { print "body b { mass 1 kg; inertia (1, 1, 1) kg*m^2 }";
             for (i = 0; i < 200000; i++) print "# comment " i; for (i = 0; i < 200000; i++) print "" }' > blank.mrb
start=$(date +%s)
expect 0 "400 000 blank and comment lines" -- "$MRB" -q check blank.mrb
[ $(( $(date +%s) - start )) -le 10 ] && ok || bad "400 000 blank lines took more than 10 s"

# ---- 12. the total number of included files is bounded -------------------------------
i=0
while [ $i -lt 24 ]; do
    printf 'include "f%d.mrb"\ninclude "f%d.mrb"\n' $((i + 1)) $((i + 1)) > "f$i.mrb"
    i=$((i + 1))
done
: > f24.mrb
expect 3 "an include tree of 2^24 files" -- timeout 60 "$MRB" check f0.mrb
has err "more than 10000 files" "the include count is named"
has err "--max-includes" "the option that raises it is named"

# ---- 13. special files and out of memory ----------------------------------------------
expect 3 "/dev/zero as the model" -- timeout 10 "$MRB" check /dev/zero
has err "not a regular file" "/dev/zero is refused"
mkfifo fifo
expect 3 "a FIFO as the model" -- timeout 10 "$MRB" check fifo
expect 3 "a FIFO as -P" -- timeout 10 "$MRB" check -P fifo m.mrb
expect 3 "/dev/zero as -P" -- timeout 10 "$MRB" check -P /dev/zero m.mrb
cat > huge.mrb <<'EOM'
for i in 1..1000000 { body car[i] { mass 1 kg; inertia (1, 1, 1) kg*m^2; at (i, 0, 0) } }
EOM
if [ "$asan" = yes ]; then
    echo "security.sh: under AddressSanitizer, which maps terabytes of shadow memory, the memory limits are not tested"
else
    (ulimit -v 400000; exec "$MRB" check huge.mrb) >out 2>err
    got=$?
    [ "$got" -eq 5 ] && ok || { bad "out of memory: exit $got, want 5"; tail -3 err; }
    has err "out of memory" "out of memory is said"
fi

# a loop whose second pass adds a body and the others nothing: the room a
# loop's passes foresee for the arrays of elements (src/lang/control.c) is
# taken only when two passes agree and is given back at the loop's end, so
# that it does not hold the address space the rest of the run needs (this
# hung in the check's eigensolver under the limit before)
cat > onepass.mrb <<'EOM'
for i in 1..3300000 {
  if i == 2 {
    body b { mass 1; inertia (1, 1, 1) }
    mount g { connect ground to b at b.center; stiffness 1e3; rotational stiffness 10 }
  }
}
for i in 1..3300000 {
  if i >= 2 and i <= 3 {
    body c[i] { mass 1; inertia (1, 1, 1); at (i, 0, 0) }
    mount h[i] { connect ground to c[i] at c[i].center; stiffness 1e3; rotational stiffness 10 }
  }
}
EOM
if [ "$asan" = no ]; then
    (ulimit -v 2000000; exec timeout 60 "$MRB" -q check onepass.mrb) >out 2>err
    got=$?
    [ "$got" -eq 0 ] && ok || { bad "a loop that adds in two passes only: exit $got, want 0 within 2 GB"; tail -3 err; }
fi

# the items of one block checked in time linear in their number, whatever
# repeats: 40000 forces and 40001 'on' items of one load (1.3 MB)
awk 'BEGIN { print "body r { mass 1; inertia (1, 1, 1) }"; print "load l {"
             for (k = 0; k < 40000; k++) print "  force (0, 0, 1)"
             for (k = 0; k <= 40000; k++) print "  on r at r.center"
             print "}" }' > items.mrb
expect 3 "a block of 80001 items, 40000 of them given again" -- timeout 20 "$MRB" check items.mrb

# a vector nested 30 deep, 20000 numbers a level, in a loop: the evaluator keeps
# the values of pure expressions (src/lang/expr.c), but only small ones and a
# bounded total, so 1.2 MB of text does not become a copy of each level for the
# rest of the parse (about 850 MB before that bound; 150 MB now)
awk 'BEGIN { row = "1"; for (k = 1; k < 20000; k++) row = row ",1"; s = "(" row ")"
             for (d = 1; d < 30; d++) s = "(" s "," row ")"
             print "body b { mass 1; inertia (1, 1, 1) }"; print "for i in 1..3 { let x = " s " }" }' > nested.mrb
if [ "$asan" = no ]; then
    (ulimit -v 600000; exec "$MRB" check nested.mrb) >out 2>err
    got=$?
    [ "$got" -eq 0 ] && ok || { bad "a nested vector in a loop: exit $got, want 0 within 600 MB"; tail -3 err; }
fi

# ---- 15. evaluation is bounded by the nodes it evaluates ----------------------------
awk 'BEGIN { s = "1"; for (i = 0; i < 2000; i++) s = s " + 1"; print "for i in 1..50000000 { let x = " s " }" }' > cpu.mrb
expect 3 "a 2000-term let in a long loop" -- timeout 60 "$MRB" check --max-iterations 100000000 --max-evaluations 20000000 cpu.mrb
has err "--max-evaluations" "the evaluation limit is named"

# ---- 17. signals clean up, stale files are removed -----------------------------------
body > slow.mrb
sed -i 's/rect(0, 10 ms)/sine(10 Hz)/' slow.mrb
echo 'analysis frequency { from 1 Hz to 100 Hz; points 1000000 }' >> slow.mrb
for sig in INT TERM; do
    "$MRB" --no-plot run slow.mrb -o "sig$sig" >out 2>err &
    pid=$!
    sleep 1
    kill -s "$sig" "$pid"
    wait "$pid"
    got=$?
    [ "$got" -eq 1 ] && ok || bad "SIG$sig during a sweep: exit $got, want 1"
    has err "interrupted" "SIG$sig during a sweep is said"
    no_tmp "sig$sig" "SIG$sig during a sweep"
done
mkdir -p stale
pid=99999
while kill -0 "$pid" 2>/dev/null; do pid=$((pid + 1)); done
touch "stale/static.csv.tmp.$pid.AbCdEf" "stale/transient_b.png.tmp.$pid.0123abcd" "stale/keep.tmp.txt" \
      "stale/thesis.tmp.$pid.docx" "stale/a.tmp.$pid.x"
expect 0 "a run in a folder with a stale temporary file" -- "$MRB" -q run m.mrb -o stale
none "a dead run's temporary files are removed" "stale/static.csv.tmp.$pid.AbCdEf" \
    "stale/transient_b.png.tmp.$pid.0123abcd"
for f in keep.tmp.txt "thesis.tmp.$pid.docx" "a.tmp.$pid.x"; do
    [ -f "stale/$f" ] && ok || bad "a file that is not mrb's temporary file is removed: $f"
done

# a model archive cannot point the default output folder elsewhere
mkdir -p arch victim && cp m.mrb arch/prism.mrb && ln -s ../victim arch/prism
(cd arch && "$MRB" -q run prism.mrb) >out 2>err
got=$?
[ "$got" -eq 4 ] && ok || bad "a default output folder that is a link: exit $got, want 4"
has err "symbolic link" "the link is named"
[ -z "$(ls victim)" ] && ok || bad "results written through a planted link: $(ls victim)"

# an include reached through a link is judged by the file it is
ln -s shadow lib.mrb
printf 'include "lib.mrb"\n' > inclink.mrb
expect 3 "including a link to a file that is not a model" -- "$MRB" check inclink.mrb
hasnt err "SECRETHASH" "a linked non-model file's lines are quoted"
# control characters in names that reach a message
printf 'include "x\033]0;pwned\007.mrb"\n' > escinc.mrb
expect 3 "an include name with control characters" -- "$MRB" check escinc.mrb
if LC_ALL=C grep -q "$(printf '\033')" err; then bad "ESC reaches the terminal in a message"; else ok; fi

# a table reads only a .csv file, by the file it is: a link named x.csv to a
# secret is refused, and nothing of the secret is quoted
printf 'secret-line-1\nsecret-line-2\n' > secret.txt
ln -s secret.txt stolen.csv
printf 'body b { mass 1; inertia (1, 1, 1) }\nbase s { acceleration (0, 0, 1) * table("stolen.csv") }\n' > steal.mrb
expect 3 "a table through a link to a non-CSV file" -- "$MRB" check steal.mrb
has err "is not a .csv file" "the table's file is refused"
hasnt err "secret-line" "nothing of the file is quoted"

# statespace.mat on a full disk: libmatio does not say so; mrb reads it back
if command -v prlimit >/dev/null 2>&1; then
    (trap '' XFSZ; exec prlimit --fsize=2048 "$MRB" -q statespace "$top_srcdir/models/prism.mrb" -o ssfull) >out 2>err
    got=$?
    [ "$got" -eq 4 ] && ok || bad "statespace.mat on a full disk: exit $got, want 4"
    none "no truncated statespace.mat" ssfull/statespace.mat
    no_tmp ssfull "statespace.mat on a full disk"
fi

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
