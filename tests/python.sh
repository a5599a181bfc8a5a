#!/bin/sh
# python.sh -- the Python module (src/python/mrb) over the build tree's
# libmrb gives the numbers of the command line's own files: mrb matrices
# (M, C, K, T and the DOF labels of prism and the jointed genset), mrb modal
# (frequencies and mode shapes of prism, genset and cabinet), mrb transient
# (transient.csv of prism; of cabinet by mrb run), the frequency responses
# of genset and cabinet, -D against params=, and a bad model's located
# error.  tests/python_check.py does the comparing and states each
# tolerance.  Skipped (77) where numpy and SciPy are missing, and under
# AddressSanitizer when the instrumented library cannot be loaded into the
# interpreter.
set -u
MRB=${MRB:-./mrb}
top_srcdir=${top_srcdir:-.}
top_builddir=${top_builddir:-.}
PY=${PYTHON:-}
[ -n "$PY" ] && [ "$PY" != ":" ] || PY=/usr/bin/python3
if ! [ -x "$PY" ] && ! command -v "$PY" >/dev/null 2>&1; then
    echo "python.sh: SKIP: no python3 (install the Debian package python3)"
    exit 77
fi
if ! "$PY" -c 'import numpy, scipy.sparse, scipy.io' 2>/dev/null; then
    echo "python.sh: SKIP: $PY cannot import numpy and scipy (apt-get install python3-numpy python3-scipy)"
    exit 77
fi
lib=$top_builddir/.libs/libmrb.so
[ -f "$lib" ] || { echo "FAIL: $lib is not built"; exit 1; }
MRB_LIBRARY=$lib
PYTHONPATH=$top_srcdir/src/python
PYTHONDONTWRITEBYTECODE=1                # nothing written into the source tree
export MRB_LIBRARY PYTHONPATH PYTHONDONTWRITEBYTECODE
if [ "${MRB_ASAN:-no}" = yes ]; then
    # an ASan-built libmrb needs the ASan runtime loaded first; the
    # interpreter's own allocations at exit are not leaks of ours
    asan=$(${CC:-cc} -print-file-name=libasan.so 2>/dev/null)
    if [ -z "$asan" ] || [ ! -f "$asan" ]; then
        echo "python.sh: SKIP: built with --enable-asan and libasan.so not found for the interpreter"
        exit 77
    fi
    LD_PRELOAD=$asan
    ASAN_OPTIONS=detect_leaks=0:abort_on_error=1
    export LD_PRELOAD ASAN_OPTIONS
    if ! "$PY" -c 'import mrb' >/dev/null 2>&1; then
        echo "python.sh: SKIP: built with --enable-asan, and the instrumented libmrb does not load into $PY"
        exit 77
    fi
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
run() {   # run NAME ARGS...: the CLI, quiet, its output in $tmp/NAME
    name=$1
    shift
    "$MRB" -q --no-plot "$@" -o "$tmp/$name" > "$tmp/$name.out" 2>&1 || {
        echo "FAIL: mrb $* (status $?)"
        cat "$tmp/$name.out"
        exit 1
    }
}
models=$top_srcdir/models
run mx_prism matrices "$models/prism.mrb"
run mx_genset matrices "$models/genset.mrb"
run mx_prism_kz matrices -D kz=600kN/m "$models/prism.mrb"
run modal_prism modal "$models/prism.mrb"
run modal_genset modal "$models/genset.mrb"
run tr_prism transient "$models/prism.mrb"
run fr_genset frequency "$models/genset.mrb"
run run_cabinet run "$models/cabinet.mrb"
# a model with errors: the CLI's messages, for the exception to match
printf 'title "bad"\nlet k = 1 kN/m\nbody b { mass 2 kg; inertia (1, 1, 1) kg*m^2 }\nmount m { connect ground to b at (0, 0, 0); stiffness (k, k, kz) }\n' > "$tmp/bad.mrb"
"$MRB" check "$tmp/bad.mrb" > /dev/null 2> "$tmp/bad.err"
[ $? -eq 3 ] || { echo "FAIL: mrb check of the bad model does not exit 3"; exit 1; }
"$PY" "$top_srcdir/tests/python_check.py" "$tmp" "$models"
