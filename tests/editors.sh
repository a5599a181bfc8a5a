#!/bin/sh
# editors.sh -- the editor files of doc/editors cannot drift from mrb: every
# keyword of the lexer and every function of the language is in the Vim
# syntax and the TextMate grammar (which must be valid JSON), every command
# and long option of the command line is in the bash completion, and the
# completion completes.
set -u
MRB=${MRB:-./mrb}
top_srcdir=${top_srcdir:-.}
. "$top_srcdir/tests/lib.sh"
ed=$top_srcdir/doc/editors
keywords=$(sed -n '/static const keyword keywords\[\] = {/,/^};/p' "$top_srcdir/grammar/lexer.l" |
           grep -o '{"[a-z_]*"' | tr -d '{"' | sort -u)
functions=$(sed -n '/const char \*const mrbl_functions\[\] = {/,/^};/p' "$top_srcdir/src/lang/value.c" |
            grep -o '"[a-z_0-9]*"' | tr -d '"' | sort -u)
[ -n "$keywords" ] && ok || bad "the lexer's keywords are read"
[ -n "$functions" ] && ok || bad "the function table is read"
for w in $keywords $functions psd spectrum rayleigh; do
    grep -qw -- "$w" "$ed/mrb.vim" && ok || bad "mrb.vim lacks '$w'"
    grep -q -- "[(|]$w[|)]" "$ed/mrb.tmLanguage.json" && ok || bad "mrb.tmLanguage.json lacks '$w'"
done
if command -v python3 >/dev/null 2>&1; then
    python3 -c 'import json, sys; json.load(open(sys.argv[1]))' "$ed/mrb.tmLanguage.json" && ok || bad "the TextMate grammar is not JSON"
fi
main=$top_srcdir/src/cli/main.c
commands=$(sed -n '/static const char \*const cmds\[\] = {/,/};/p' "$main" | grep -o '"[a-z]*"' | tr -d '"')
options=$(sed -n '/static const struct option longopts\[\] = {/,/};/p' "$main" | grep -o '{"[a-z-]*"' | tr -d '{"')
[ -n "$commands" ] && [ -n "$options" ] && ok || bad "the commands and options are read"
for c in $commands help; do
    grep -qw -- "$c" "$ed/mrb.bash" && ok || bad "mrb.bash lacks the command '$c'"
done
for o in $options; do
    grep -q -- "--$o\b" "$ed/mrb.bash" && ok || bad "mrb.bash lacks the option '--$o'"
done
if command -v bash >/dev/null 2>&1; then
    bash -n "$ed/mrb.bash" && ok || bad "mrb.bash is not valid bash"
    got=$(bash -c '. "$1"; COMP_WORDS=(mrb ru); COMP_CWORD=1; _mrb; echo "${COMPREPLY[*]}"' x "$ed/mrb.bash")
    [ "$got" = run ] && ok || bad "mrb ru<TAB> completes to run, got '$got'"
    got=$(bash -c '. "$1"; COMP_WORDS=(mrb --out); COMP_CWORD=1; _mrb; echo "${COMPREPLY[*]}"' x "$ed/mrb.bash")
    [ "$got" = --output ] && ok || bad "mrb --out<TAB> completes to --output, got '$got'"
fi
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
