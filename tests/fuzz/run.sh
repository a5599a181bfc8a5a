#!/bin/sh
# run.sh -- build the libFuzzer harness with clang (address and undefined
# sanitizers) and fuzz the scanner, parser and evaluator for FUZZ_TIME
# seconds on a corpus seeded from models/ and the snippets of tests/lang.
# Crashes, leaks and hangs are written to fuzz-crashes/; each one fixed
# becomes a case in tests/lang or tests/errors.  Run by 'make fuzz'.
set -eu
top_srcdir=${top_srcdir:-.}
top_builddir=${top_builddir:-.}
FUZZ_TIME=${FUZZ_TIME:-600}
CC=${FUZZ_CC:-clang}
out=$top_builddir/tests/fuzz/fuzz_model
set --                                   # the library's sources, without the CLI
for f in $(find "$top_srcdir/src" -name '*.c' ! -path '*/cli/*' | sort); do
    set -- "$@" "$f"
done
mkdir -p "$top_builddir/tests/fuzz"
# bison's and flex's output: in the build folder, or in the sources of a tarball
parser=$top_builddir/grammar/parser.c
[ -f "$parser" ] || parser=$top_srcdir/grammar/parser.c
lexer=$top_builddir/grammar/lexer.c
[ -f "$lexer" ] || lexer=$top_srcdir/grammar/lexer.c
$CC -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -D_GNU_SOURCE \
    -I"$top_builddir" -I"$top_srcdir/src" -I"$top_builddir/grammar" -I"$top_srcdir/grammar" ${CPPFLAGS:-} \
    "$@" "$parser" "$lexer" \
    "$top_srcdir/tests/fuzz/fuzz_model.c" -o "$out" ${LIBS:-}
mkdir -p fuzz-corpus fuzz-seeds fuzz-crashes
cp "$top_srcdir"/models/*.mrb fuzz-seeds/
awk '/^%%(TEST|FAIL)/ { f = sprintf("fuzz-seeds/lang%04d.mrb", ++n); on = 1; next }
     /^%%/ { on = 0; next }
     on { print > f }' "$top_srcdir"/tests/lang/*.test
echo "fuzzing for $FUZZ_TIME s (artifacts in fuzz-crashes/)"
exec "$out" -max_total_time="$FUZZ_TIME" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
    -dict="$top_srcdir/tests/fuzz/mrb.dict" -artifact_prefix=fuzz-crashes/ fuzz-corpus fuzz-seeds
