#!/bin/sh
# installed.sh -- libmrb as a user gets it: 'make install' into a DESTDIR,
# then a program built against the installed files with pkg-config alone
# (tests/installed_example.c: a block's modes against their closed form, and
# the installed prism model's static analysis), the installed CLI run on an
# installed model, the documents, models and man page where the man page
# says they are, and the Python module where configure's python3 reads it.
set -eu
: "${top_srcdir:?}" "${top_builddir:?}"
MAKE=${MAKE:-make}
CC=${CC:-cc}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
fail() { echo "FAIL: $*"; exit 1; }

$MAKE -s -C "$top_builddir" install DESTDIR="$tmp/root" >"$tmp/install.log" 2>&1 ||
    { cat "$tmp/install.log"; fail "make install DESTDIR"; }
pc=$(find "$tmp/root" -name mrb.pc | head -1)
[ -n "$pc" ] || fail "no mrb.pc installed"
export PKG_CONFIG_PATH="$(dirname "$pc")" PKG_CONFIG_SYSROOT_DIR="$tmp/root" PKG_CONFIG_LIBDIR="$(dirname "$pc")"
cflags=$(pkg-config --cflags mrb) || fail "pkg-config --cflags mrb"
libs=$(pkg-config --libs mrb) || fail "pkg-config --libs mrb"
case "$cflags $libs" in *"$top_srcdir"*|*"$top_builddir"*) fail "pkg-config points into the build tree: $cflags $libs" ;; esac
# the build's own CFLAGS and LDFLAGS only carry its sanitizers, if any, to the
# example (an ASan libmrb needs the ASan runtime in the program)
# shellcheck disable=SC2086
$CC -std=c11 -Wall -Wextra -Werror ${CFLAGS:-} "$top_srcdir/tests/installed_example.c" -o "$tmp/example" \
    $cflags $libs -lm ${LDFLAGS:-} ||
    fail "a program does not build against the installed libmrb with pkg-config"
libdir=${libs#-L}
libdir=${libdir%% *}
soname=$(objdump -p "$libdir/libmrb.so" 2>/dev/null | sed -n 's/^ *SONAME *//p')
[ "$soname" = libmrb.so.11 ] || fail "SONAME is '$soname', expected libmrb.so.11"
# only the stable API is exported
other=$(nm -D --defined-only "$libdir/libmrb.so" | awk '$2 ~ /[TDBR]/ && $3 !~ /^mrb_/ && $3 !~ /^_/ {print $3}')
[ -z "$other" ] || fail "libmrb.so exports names outside the API: $other"
for internal in mrb_modal_store mrb_out_open mrb_triplet_add mrbl_eval; do
    nm -D --defined-only "$libdir/libmrb.so" | grep -qw "$internal" && fail "internal $internal is exported"
done
models=$(find "$tmp/root" -type d -path '*/mrb/models' | head -1)
[ -f "$models/prism.mrb" ] || fail "the model library is not installed under datadir/mrb/models"
LD_LIBRARY_PATH="$libdir" "$tmp/example" "$models/prism.mrb" >"$tmp/example.out" 2>&1 ||
    { cat "$tmp/example.out"; fail "the installed example program"; }
grep -q '^mode 6:' "$tmp/example.out" || fail "the example printed no modes"
grep -q 'static deflection' "$tmp/example.out" || fail "the example ran no static analysis"
# the installed CLI on an installed model
bin=$(find "$tmp/root" -type f -name mrb -perm -u+x | head -1)
LD_LIBRARY_PATH="$libdir" "$bin" -q check "$models/prism.mrb" >/dev/null || fail "the installed mrb check"
# the installed models carry their reference values, relative to their folder
[ -f "$models/prism.ref" ] || fail "the reference files are not installed beside the models"
(cd "$tmp" && LD_LIBRARY_PATH="$libdir" "$bin" -q regress "$models/prism.ref" "$models/engine.ref") ||
    fail "mrb regress on installed models"
# documents, and a man page that names their installed place
man=$(find "$tmp/root" -name mrb.1 | head -1)
[ -n "$man" ] || fail "no man page installed"
docs=$(find "$tmp/root" -type f -name theory.md | head -1)
[ -n "$docs" ] || fail "doc/theory.md is not installed"
docdir=$(dirname "$docs")
for f in language.md theory.md statespace.md regress.md HACKING.md README.md; do
    [ -f "$docdir/$f" ] || fail "$f is not installed in the doc folder"
done
# the page names the folders relative to the prefix the DESTDIR stands for
grep -q "${docdir#"$tmp/root"}/theory.md" "$man" || fail "the man page does not name the installed theory.md"
grep -q "${models#"$tmp/root"}" "$man" || fail "the man page does not name the installed models"
grep -q '@docdir@\|@modelsdir@' "$man" && fail "the man page has unsubstituted placeholders"
[ -f "$docdir/python.md" ] || fail "doc/python.md is not installed in the doc folder"
# the Python module, where configure's python3 reads packages, naming the
# installed library; imported from there (with the DESTDIR's library)
py="no module"
if [ -n "${PYTHON:-}" ] && [ "$PYTHON" != ":" ]; then
    init=$(find "$tmp/root" -path '*/mrb/__init__.py' | head -1)
    [ -n "$init" ] || fail "the Python module is not installed"
    grep -q "^LIBRARY = '${libdir#"$tmp/root"}/$soname'\$" "$(dirname "$init")/_paths.py" ||
        fail "the installed mrb/_paths.py does not name the installed $soname"
    py="the Python module"
    if [ "${MRB_PYTHON_NUMPY:-no}" = yes ] && [ "${MRB_ASAN:-no}" != yes ]; then
        PYTHONPATH=$(dirname "$(dirname "$init")") MRB_LIBRARY="$libdir/$soname" PYTHONDONTWRITEBYTECODE=1 \
            "$PYTHON" -c 'import sys, mrb; f = mrb.Model(sys.argv[1]).modes().freq; sys.exit(len(f) != 6 or not f[0] > 1)' \
            "$models/prism.mrb" || fail "the installed Python module does not give the prism's modes"
        py="the Python module (imported)"
    fi
fi
echo "installed: libmrb ($soname), pkg-config, the example program, the CLI, docs, models, man page and $py"
