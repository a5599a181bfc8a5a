#!/bin/sh
# regress.sh -- 'mrb regress' as a user meets it: the project's own library
# passes; a wrong reference value in a copy is one DIFF line with the model,
# the quantity, the reference, the value and the error, and exit 1; --update
# rewrites only the values, keeping comments and tolerances, after which the
# copy passes; a model that does not parse is reported and the others
# still run; a folder without references; usage errors.  Copies only, in a
# temporary folder.
set -u
MRB=${MRB:-./mrb}
top_srcdir=${top_srcdir:-.}
. "$top_srcdir/tests/lib.sh"
models=$top_srcdir/models

# ---- the project's library agrees with its independent references -----------
expect 0 "mrb regress models/" -- "$MRB" regress "$models/"
has "$tmp/out" " 0 differences, 0 failures" "the summary of models/"
hasnt "$tmp/out" "no reference:" "every model of models/ has its reference"
hasnt "$tmp/out" "$models//" "the folder's trailing slash is not doubled"

# ---- a wrong reference value: one line, exit 1 ----------------------------------
mkdir "$tmp/w"
cp "$models/prism.mrb" "$models/prism.ref" "$models/bar.mrb" "$models/bar.ref" "$tmp/w/"
sed -e 's/^mode 10.3381989101 1e-09$/mode 10.34 1e-09/' -e 's/^static prism x 0 1e-12$/static prism x 0.001 1e-12/' \
    "$models/prism.ref" > "$tmp/w/prism.ref"
cp "$tmp/w/prism.ref" "$tmp/prism.wrong"
expect 1 "a wrong reference value" -- "$MRB" regress "$tmp/w"
has "$tmp/out" "DIFF $tmp/w/prism.ref:5: $tmp/w/prism.mrb: mode 10.34: reference 10.34, value 10.3381989101, relative error 0.000174, tolerance 1e-09" \
    "the difference names the file, line, model, quantity, reference, value, error and tolerance"
has "$tmp/out" "DIFF $tmp/w/prism.ref:12: $tmp/w/prism.mrb: static prism x: reference 0.001, value 0, relative error 1, tolerance 1e-12" \
    "a static difference"
[ "$(grep -c '^DIFF' "$tmp/out")" -eq 2 ] && ok || bad "only the two wrong values differ"
has "$tmp/out" "regress: 2 models, " "the summary counts the models"
has "$tmp/out" ", 2 differences, 0 failures" "the summary counts the differences"
hasnt "$tmp/out" "bar.ref" "the agreeing model prints nothing"
expect 1 "one file" -- "$MRB" regress "$tmp/w/prism.ref"
has "$tmp/out" "regress: 1 model, " "a FILE.ref argument runs that file"
expect 1 "-q" -- "$MRB" -q regress "$tmp/w"
hasnt "$tmp/out" "regress:" "-q prints no summary"
has "$tmp/out" "DIFF $tmp/w/prism.ref:5:" "-q prints the differences"

# a zero reference holds absolutely; the error is then absolute
sed 's/^static prism y 0 1e-12$/static prism y 0 -1/' "$tmp/w/prism.ref" > "$tmp/w/prism.ref.new" && mv "$tmp/w/prism.ref.new" "$tmp/w/prism.ref"
expect 1 "a negative tolerance never holds" -- "$MRB" regress "$tmp/w/prism.ref"
has "$tmp/out" "static prism y: reference 0, value 0, absolute error 0, tolerance -1" "an absolute error for a zero reference"
cp "$tmp/prism.wrong" "$tmp/w/prism.ref"

# ---- --update: only the values change, the copy then passes -----------------------
(cd "$tmp/w" && "$MRB" regress --update .) >"$tmp/out" 2>"$tmp/err"
[ $? -eq 0 ] && ok || bad "--update exits 0"
has "$tmp/out" "updated prism.ref:" "--update names the file it rewrote"
has "$tmp/out" "DIFF prism.ref:5: prism.mrb: mode 10.34:" "--update prints what it changed (paths as given: '.')"
grep -qx 'mode 10.3381989101 1e-09' "$tmp/w/prism.ref" && ok || bad "--update writes the mode computed now"
grep -qx 'static prism x 0 1e-12' "$tmp/w/prism.ref" && ok || bad "--update writes the static value"
grep -qx 'static prism y 0 1e-12' "$tmp/w/prism.ref" && ok || bad "a zero that holds stays 0"
[ "$(grep '^#' "$tmp/w/prism.ref")" = "$(grep '^#' "$tmp/prism.wrong")" ] && ok || bad "--update keeps the comments"
[ "$(awk '{print $1, $NF}' "$tmp/w/prism.ref")" = "$(awk '{print $1, $NF}' "$tmp/prism.wrong")" ] && ok ||
    bad "--update keeps the keys, their order and the tolerances"
[ "$(wc -l < "$tmp/w/prism.ref")" -eq "$(wc -l < "$tmp/prism.wrong")" ] && ok || bad "--update keeps every line"
ls "$tmp/w" | grep -q '\.tmp\.' && bad "--update leaves a temporary file" || ok
expect 0 "the updated copy passes" -- "$MRB" regress "$tmp/w"
has "$tmp/out" ", 0 differences, 0 failures" "no difference after --update"

# ---- a library moves as a whole: model paths are relative to the file ---------------
mv "$tmp/w" "$tmp/moved"
expect 0 "a moved library" -- "$MRB" regress "$tmp/moved"
mv "$tmp/moved" "$tmp/w"

# ---- a model that does not parse: reported, the others still run ----------------------
printf 'body b {\n' > "$tmp/w/broken.mrb"
printf '# no model line: broken.mrb beside it\nmode 1 1e-9\n' > "$tmp/w/broken.ref"
cp "$tmp/w/broken.ref" "$tmp/broken.before"
expect 1 "a model that does not parse" -- "$MRB" regress "$tmp/w"
has "$tmp/out" "FAIL $tmp/w/broken.ref: $tmp/w/broken.mrb: the model does not parse" "the failing model is named"
has "$tmp/err" "$tmp/w/broken.mrb:2:1: error:" "its own errors go to standard error, located"
has "$tmp/out" "regress: 3 models, " "the other models still run"
has "$tmp/out" ", 0 differences, 1 failure" "the summary counts the failure"
expect 1 "--update with a failing model" -- "$MRB" regress --update "$tmp/w"
has "$tmp/out" "FAIL $tmp/w/broken.ref: not updated: it has failures" "a file with a failure is not rewritten"
cmp -s "$tmp/w/broken.ref" "$tmp/broken.before" && ok || bad "the failing file is unchanged"
rm "$tmp/w/broken.mrb" "$tmp/w/broken.ref"

# ---- reference files that cannot be read ------------------------------------------------
mkdir "$tmp/r"
cp "$models/prism.mrb" "$tmp/r/"
printf 'model prism.mrb\nmode 10.3381989101\nmode 10.3381989101 1e-9\nstatic nobody z 0 1e-9\n' > "$tmp/r/a.ref"
printf 'model prism.mrb\ndefine nolet 3\nmode 10.3381989101 1e-9\n' > "$tmp/r/b.ref"
printf 'model prism.mrb\nmodel prism.mrb\nzero 0\n' > "$tmp/r/c.ref"
expect 1 "lines that cannot be read" -- "$MRB" regress "$tmp/r"
has "$tmp/out" "FAIL $tmp/r/a.ref:2: $tmp/r/prism.mrb: cannot read this line (a 'mode' with 2 words" "a line with a word missing"
has "$tmp/out" "FAIL $tmp/r/a.ref:4: $tmp/r/prism.mrb: no DOF nobody.z in the model" "a DOF the model does not have"
has "$tmp/out" "FAIL $tmp/r/b.ref:1: $tmp/r/prism.mrb -D nolet=3: the model does not parse" \
    "a define without its let, the model named with its -D"
has "$tmp/err" "-D nolet: the model has no 'let nolet' to override" "the define's error, as -D gives it"
has "$tmp/out" "FAIL $tmp/r/c.ref:1: $tmp/r/prism.mrb: this model has no check" "a model without checks"
has "$tmp/out" "no reference: $tmp/r/prism.mrb (no prism.ref beside it)" "a model without its reference file is named"
has "$tmp/out" ", 1 model without a reference" "and counted"

# ---- a folder without references, one that is not there ---------------------------------
mkdir "$tmp/none"
cp "$models/prism.mrb" "$tmp/none/"
expect 1 "a folder without reference files" -- "$MRB" regress "$tmp/none"
has "$tmp/out" "no reference: $tmp/none/prism.mrb" "its model is named"
has "$tmp/out" "FAIL $tmp/none: no reference file" "a folder with nothing to compare fails"
expect 1 "a file that is not there" -- "$MRB" regress "$tmp/nope.ref"
has "$tmp/out" "FAIL $tmp/nope.ref: cannot read the reference file" "the missing file is named"

# ---- usage ------------------------------------------------------------------------------
expect 2 "regress without a folder" -- "$MRB" regress
has "$tmp/err" "regress expects a folder" "the missing folder is said"
expect 2 "regress with -D" -- "$MRB" regress -D kz=1 "$models"
expect 2 "regress with -o" -- "$MRB" regress -o "$tmp/o" "$models"
[ -e "$tmp/o" ] && bad "regress -o creates no folder" || ok
expect 2 "--update with another command" -- "$MRB" --update check "$models/prism.mrb"
has "$tmp/err" "--update goes with the command regress" "the misplaced option is said"
expect 0 "help regress" -- "$MRB" help regress
has "$tmp/out" "regress DIR" "help names the command"
expect 0 "--help" -- "$MRB" --help
has "$tmp/out" "regress [--update] DIR|FILE.ref..." "the usage names regress and --update"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
