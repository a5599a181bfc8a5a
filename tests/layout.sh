#!/bin/sh
# layout.sh -- the source tree keeps the shape HACKING.md describes:
# - no file of src/ is over 1000 lines, and each opens with one comment
#   "/* NAME -- what it owns */";
# - the project's headers include each other without a cycle;
# - a folder includes headers only of the folders below it (base <- element
#   <- model <- lang, solve <- output <- cli), and the CLI only the public mrb.h;
# - the installed header mrb.h includes only the C library's headers;
# - the Python module (src/python/) opens each file with a docstring that
#   says what it owns, and calls only the flat API (mrb_handle_*);
# - every source file is built (listed in Makefile.am);
# - no file of the repository refers to a document outside it, and no
#   document or model to any path above the repository.
set -eu
: "${top_srcdir:?}"
cd "$top_srcdir"
bad=0
fail() { echo "FAIL: $*"; bad=1; }

files=$(find src grammar -name '*.[chly]' ! -name 'parser.[ch]' ! -name 'lexer.c' | sort)
for f in $files; do
    n=$(wc -l < "$f")
    [ "$n" -le 1000 ] || fail "$f has $n lines (at most 1000: split it by what it owns)"
    first=$(head -1 "$f")
    case "$first" in
        "/* $(basename "$f") -- "*) ;;
        *) fail "$f does not open with '/* $(basename "$f") -- what it owns */'" ;;
    esac
done

# folder ranks: a file may include a project header of its own folder or of
# a folder of lower rank (grammar/ is part of the language, lang/)
rank() {
    case $1 in
        base) echo 0 ;; element) echo 1 ;; model) echo 2 ;; lang) echo 3 ;; solve) echo 3 ;;
        output) echo 4 ;; cli) echo 5 ;; *) echo 9 ;;
    esac
}
folder() {
    case $1 in
        grammar/*|ast.h) echo lang ;; src/*/*) f=${1#src/}; echo "${f%%/*}" ;;
        */*) echo "${1%%/*}" ;; *) echo top ;;
    esac
}
edges=$(mktemp)
trap 'rm -f "$edges"' EXIT
for f in $files; do
    from=$(folder "$f")
    for inc in $(sed -n 's/^#include "\([^"]*\)".*/\1/p' "$f"); do
        case $inc in config.h|parser.h|mrb.h) continue ;; esac
        to=$(folder "$inc")
        [ "$to" = top ] && continue
        echo "$f $inc" >> "$edges"
        [ "$from" = "$to" ] && continue
        if [ "$from" = cli ]; then
            fail "$f includes $inc: the CLI uses only the public mrb.h"
        elif [ "$(rank "$to")" -ge "$(rank "$from")" ]; then
            fail "$f ($from) includes $inc ($to): dependencies point down (HACKING.md)"
        fi
    done
done

# include cycles among the project's headers: repeatedly remove headers that
# include no remaining project header; whatever is left is on a cycle
python3 - "$edges" <<'PY' || bad=1
import sys, os
g = {}
for line in open(sys.argv[1]):
    f, inc = line.split()
    name = f[4:] if f.startswith('src/') else f.replace('grammar/', '')
    if name.endswith('.h'):
        g.setdefault(name, set()).add(inc)
left = {h: {i for i in incs if i in g} for h, incs in g.items()}
changed = True
while changed:
    changed = False
    for h in list(left):
        if not (left[h] & set(left)):
            del left[h]; changed = True
if left:
    print('FAIL: include cycle among', ' '.join(sorted(left)))
    sys.exit(1)
PY

incs=$(sed -n 's/^#include \(.*\)/\1/p' src/mrb.h | tr '\n' ' ')
[ "$incs" = "<stddef.h> <stdio.h> " ] || fail "src/mrb.h includes $incs: the installed header needs only <stddef.h> and <stdio.h>"
incs=$(sed -n 's/^#include \(.*\)/\1/p' src/mrb_handle.h | tr '\n' ' ')
[ "$incs" = '"mrb.h" ' ] || fail "src/mrb_handle.h includes $incs: the installed flat API needs only mrb.h"
incs=$(sed -n 's/^#include \(.*\)/\1/p' src/mrb_design.h | tr '\n' ' ')
[ "$incs" = '"mrb.h" ' ] || fail "src/mrb_design.h includes $incs: the installed design API needs only mrb.h"
incs=$(sed -n 's/^#include \(.*\)/\1/p' src/mrb_transient.h | tr '\n' ' ')
[ "$incs" = '"mrb.h" ' ] || fail "src/mrb_transient.h includes $incs: the installed time-response API needs only mrb.h"

for f in $(find src/python -name '*.py' ! -name '_paths.py' | sort); do
    head -1 "$f" | grep -q '^"""' || fail "$f does not open with a docstring that says what it owns"
    other=$(grep -o '"mrb_[a-z_0-9]*"' "$f" | grep -v '"mrb_handle_' | sort -u | tr '\n' ' ')
    [ -z "$other" ] || fail "$f calls $other: the Python module uses only the flat API (mrb_handle_*)"
done
grep -q 'src/python/mrb/__init__.py' Makefile.am || fail "src/python/mrb/__init__.py is not installed (not in Makefile.am)"

for f in $(find src -name '*.c' | sort); do
    grep -q "$f" Makefile.am || fail "$f is not built (not in Makefile.am)"
done

if [ -d .git ] && command -v git >/dev/null; then
    list=$(git ls-files)
else
    list=$(find . -type f ! -path './.git/*' | sed 's|^\./||')
fi
for f in $list; do
    [ -f "$f" ] || continue
    case $f in tests/layout.sh) continue ;; esac
    # the planning notes' formulation page, which doc/theory.md replaces
    if grep -q -e 'formulation\.md' "$f" 2>/dev/null; then
        fail "$f refers to a document outside the repository (its content is in doc/theory.md)"
    fi
    # and the documents and models point at nothing above the repository
    case $f in
        doc/*|*.md|models/*)
            if grep -q '\.\./' "$f" 2>/dev/null; then
                fail "$f names a path above the repository ('../'): the documents stand on their own"
            fi ;;
    esac
done

[ "$bad" -eq 0 ] && echo "layout: $(echo "$files" | wc -w) files, folders and includes as HACKING.md says"
exit "$bad"
