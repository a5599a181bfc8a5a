#!/bin/sh
# doc.sh -- every example of doc/language.md and doc/regress.md still does
# what the page says: a model is accepted, or gives exactly the error text
# shown after it, and each console session prints what is written under it.
MRB=${MRB:-./mrb}
top_srcdir=${top_srcdir:-.}
command -v python3 >/dev/null 2>&1 || { echo "doc.sh: python3 is not installed: skipped"; exit 77; }
rc=0
for page in language regress; do
    MRB=$MRB python3 "$top_srcdir/tests/doc_examples.py" "$top_srcdir/doc/$page.md" || rc=1
done
exit $rc
