# lib.sh -- what the shell tests share, sourced after MRB and top_srcdir
# are set: absolute paths, a temporary folder removed at exit, the pass and
# fail counts, and the assertions.  Each test ends with
#   echo "$pass passed, $fail failed"; [ "$fail" -eq 0 ]
case $MRB in /*) ;; *) MRB=$(pwd)/$MRB ;; esac
case $top_srcdir in /*) ;; *) top_srcdir=$(pwd)/$top_srcdir ;; esac
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

# expect STATUS DESCRIPTION -- command...: its output in $tmp/out and $tmp/err
expect() {
    want=$1; what=$2; shift 3
    "$@" >"$tmp/out" 2>"$tmp/err"
    got=$?
    if [ "$got" -eq "$want" ]; then ok; else bad "$what: exit $got, want $want"; sed 's/^/  /' "$tmp/err"; fi
}
has() {  # has FILE TEXT DESCRIPTION
    if grep -qF -- "$2" "$1"; then ok; else bad "$3: '$2' not in $1"; sed 's/^/  /' "$1"; fi
}
hasnt() {  # hasnt FILE TEXT DESCRIPTION
    if grep -qF -- "$2" "$1"; then bad "$3: '$2' in $1"; sed 's/^/  /' "$1"; else ok; fi
}
