#!/bin/sh
# errors.sh -- the error corpus (tests/errors/): every malformed model gets
# its exact located messages and its documented exit status from
# 'mrb check', and no case crashes.  The cases are listed in
# tests/errors/EXPECTED; every file of the folder must be listed there.
set -u
MRB=${MRB:-./mrb}
top_srcdir=${top_srcdir:-.}
case $MRB in /*) ;; *) MRB=$(pwd)/$MRB ;; esac
dir=$top_srcdir/tests/errors
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0
fail=0
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

files=$(cd "$dir" && ls | grep -v '^EXPECTED$' | grep -v '\.csv$')   # a .csv is the data of a case
for f in $files; do
    grep -q "^$f |" "$dir/EXPECTED" || bad "$f is not listed in EXPECTED"
done
count=$(printf '%s\n' $files | wc -l)
[ "$count" -ge 80 ] && pass=$((pass + 1)) || bad "the corpus has $count cases, fewer than 80"

last=""
while IFS= read -r line; do
    case $line in '#'*|'') continue ;; esac
    f=${line%% | *}
    rest=${line#* | }
    want=${rest%% | *}
    text=${rest#* | }
    if [ "$f" != "$last" ]; then
        (cd "$dir" && "$MRB" check "$f") >"$tmp/out" 2>"$tmp/err"
        got=$?
        last=$f
        if [ "$got" -eq "$want" ]; then pass=$((pass + 1)); else bad "$f: exit $got, want $want"; sed 's/^/  /' "$tmp/err" | head -5; fi
    fi
    case $text in
    '!'*)
        if grep -qF -- "${text#!}" "$tmp/err"; then bad "$f: did not expect '${text#!}'"; else pass=$((pass + 1)); fi ;;
    *)
        if grep -qxF -- "$text" "$tmp/err"; then pass=$((pass + 1)); else
            bad "$f: expected the line: $text"; sed 's/^/  /' "$tmp/err" | head -6; fi ;;
    esac
done <"$dir/EXPECTED"
echo "errors.sh: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
