#!/usr/bin/env python3
"""Extract every ```mrb example of a document (doc/language.md,
doc/regress.md) and check it with mrb.
An mrb block followed directly by a ```text block must produce exactly that
text on stderr (and exit 3); otherwise `mrb check` must accept it (exit 0).
A ```console block runs its '$ ' command lines in the folder of the last mrb
example and compares the combined output with the remaining lines.  A
```csv NAME or ```ref NAME block is a data file (a table, a reference file)
the next mrb example reads: it is written as NAME into that example's
folder."""
import os, re, subprocess, sys, shutil, tempfile
MRB = os.path.abspath(os.environ.get('MRB', './mrb'))
ENV = dict(os.environ, PATH=os.path.dirname(MRB) + os.pathsep + os.environ.get('PATH', ''))
doc = open(sys.argv[1]).read().split('\n')
blocks = []  # (lang, lines, start_line)
i = 0
while i < len(doc):
    m = re.match(r'^```(\w*)\s*(\S*)\s*$', doc[i])
    if m:
        lang = m.group(1); start = i + 1; body = []
        if m.group(2):
            lang = (lang, m.group(2))
        i += 1
        while not doc[i].startswith('```'):
            body.append(doc[i]); i += 1
        blocks.append((lang, body, start, i))
    i += 1
root = tempfile.mkdtemp(prefix='mrb-doc-')
fails = 0; n = 0; last = None; pending = []
for k, (lang, body, start, end) in enumerate(blocks):
    if isinstance(lang, tuple) and lang[0] in ('csv', 'ref'):
        pending.append((os.path.basename(lang[1]), body))
        continue
    if lang == 'mrb':
        n += 1
        d = os.path.join(root, '%03d-L%d' % (n, start))
        os.makedirs(d)
        for name, data in pending:
            open(os.path.join(d, name), 'w').write('\n'.join(data) + '\n')
        pending = []
        open(os.path.join(d, 'model.mrb'), 'w').write('\n'.join(body) + '\n')
        last = d
        nxt = blocks[k + 1] if k + 1 < len(blocks) else None
        # expected output only if the text block follows with at most blank lines between
        expect = None
        if nxt and nxt[0] == 'text' and all(not doc[j].strip() for j in range(end + 1, nxt[2] - 1)):
            expect = nxt[1]
        r = subprocess.run([MRB, 'check', 'model.mrb'], cwd=d, capture_output=True, text=True)
        if expect is None:
            if r.returncode != 0:
                fails += 1
                print('FAIL (rejected) example at line %d:\n%s' % (start, r.stderr))
        else:
            got = r.stderr.rstrip('\n').split('\n')
            if r.returncode != 3 or got != expect:
                fails += 1
                print('FAIL (output) example at line %d, rc=%d:\n--- expected\n%s\n--- got\n%s' %
                      (start, r.returncode, '\n'.join(expect), r.stderr))
    elif lang == 'console':
        cmd = None; exp = []
        cmds = []
        for l in body:
            if l.startswith('$ '):
                if cmd is not None: cmds.append((cmd, exp))
                cmd = l[2:]; exp = []
            else:
                exp.append(l)
        if cmd is not None: cmds.append((cmd, exp))
        for cmd, exp in cmds:
            r = subprocess.run(['sh', '-c', cmd + ' 2>&1'], cwd=last, capture_output=True, text=True, env=ENV)
            got = r.stdout.rstrip('\n').split('\n') if r.stdout else []
            if got != exp:
                fails += 1
                print('FAIL (console) at line %d: %s\n--- expected\n%s\n--- got\n%s' % (start, cmd, '\n'.join(exp), r.stdout))
shutil.rmtree(root, ignore_errors=True)
print('%d mrb examples, %d failures' % (n, fails))
sys.exit(1 if fails else 0)
