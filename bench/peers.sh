#!/bin/sh
# peers.sh -- mrb's transient against Octave's ode15s and SciPy's BDF on the
# chain of prisms, all three against the exact answer (bench/README.md,
# "Transient: mrb against its peers").  One command:
#
#   sh bench/peers.sh                      N = 100, 1000, 10000; mrb alone at 10^5, 10^6
#   PEERS_SIZES="100 1000" PEERS_ALONE="" sh bench/peers.sh    a quick run
#   MRB=/path/to/mrb sh bench/peers.sh     another mrb binary
#
# bench/setup.sh installs what it needs (Octave, SciPy, GNU time).  The rest
# of the environment is bench/peers.py's (its docstring).  The Markdown table
# goes to standard output and to OUT_DIR/table.md (default
# bench/out/peers/table.md in the build tree), progress to standard error.
set -eu

here=$(cd "$(dirname "$0")" && pwd)
build=${BUILD_DIR:-$(cd "$here/.." && pwd)}
mrb=${MRB:-$build/mrb}
out=${OUT_DIR:-$build/bench/out/peers}

missing=""
[ -x /usr/bin/python3 ] && /usr/bin/python3 -c 'import scipy' 2>/dev/null || missing="$missing python3-scipy"
command -v octave-cli >/dev/null 2>&1 || missing="$missing octave"
[ -x /usr/bin/time ] || missing="$missing time"
if [ -n "$missing" ]; then
    echo "peers.sh: missing$missing: run 'sh bench/setup.sh' first" >&2
    exit 2
fi
if [ ! -x "$mrb" ]; then
    echo "peers.sh: no mrb at $mrb: build it (make) or set MRB" >&2
    exit 2
fi

mkdir -p "$out"
export MRB="$mrb" BUILD_DIR="$build" OUT_DIR="$out"
status=0
/usr/bin/python3 "$here/peers.py" table > "$out/table.md.tmp" || status=$?
mv "$out/table.md.tmp" "$out/table.md"
cat "$out/table.md"
[ "$status" -eq 0 ] || echo "peers.sh: failed (status $status); the table above is what was done" >&2
exit "$status"
