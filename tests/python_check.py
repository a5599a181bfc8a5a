"""python_check.py -- run by tests/python.sh: the mrb module's numbers
against the files the command line wrote into the folder argv[1] for the
models of argv[2].  Each check states its tolerance and prints the largest
difference it measured.

Tolerances: the matrices are written by CHOLMOD in full precision, so they
must agree to 1e-15 of the largest entry; modal_frequencies.csv and
modal_shapes.csv hold 12 significant digits (1e-11 relative; a shape up to
its sign, against the largest component); transient.csv and frequency.csv
hold 10 significant digits, 1e-9 relative to the value (phases 9 digits,
1e-8), plus 1e-12 of the column's largest for the values that pass through
zero.
"""
import csv
import os
import re
import sys
import warnings

import numpy as np
import scipy.io

import mrb

out, models = sys.argv[1], sys.argv[2]
passed = failed = 0


def check(what, ok, measured=None):
    global passed, failed
    if ok:
        passed += 1
        if measured is not None:
            print("ok: %s (%s)" % (what, measured))
    else:
        failed += 1
        print("FAIL: %s%s" % (what, " (%s)" % measured if measured is not None else ""))


def table(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def model(name, **kw):
    return mrb.Model(os.path.join(models, name + ".mrb"), **kw)


check("the module comes from the source tree", os.path.realpath(mrb.__file__).startswith(
    os.path.realpath(os.path.join(models, "..", "src", "python"))), mrb.__file__)

# ---- matrices, entry by entry, with their labels ------------------------------
def matrices(name, m, folder):
    got = m.matrices()
    for k in ("M", "C", "K") + (("T",) if os.path.exists(os.path.join(folder, "T.mtx")) else ()):
        ref = scipy.io.mmread(os.path.join(folder, k + ".mtx")).toarray()
        mine = got.get(k)
        if mine is None:
            check("%s: matrices() gives %s" % (name, k), False)
            continue
        a = mine.toarray()
        scale = max(np.abs(ref).max(), 1e-300)
        diff = np.abs(a - ref).max() / scale if a.shape == ref.shape else float("inf")
        check("%s: %s %s equals %s.mtx to 1e-15 of its largest entry" % (name, k, a.shape, k), diff <= 1e-15,
              "largest difference %.2g" % diff)
        check("%s: %s is a SciPy CSC matrix" % (name, k), mine.format == "csc")
    labels = [l.strip() for l in open(os.path.join(folder, "dofs.txt"))]
    check("%s: dofs are dofs.txt" % name, m.dofs == labels, "%d labels" % len(labels))
    body = os.path.join(folder, "body_dofs.txt")
    if os.path.exists(body):
        check("%s: body_dofs are body_dofs.txt" % name, m.body_dofs == [l.strip() for l in open(body)])
    return got


prism = model("prism")
matrices("prism", prism, os.path.join(out, "mx_prism"))
genset = model("genset")
g = matrices("genset", genset, os.path.join(out, "mx_genset"))
check("genset: its joint leaves 6 of the 12 body coordinates", g["K"].shape == (6, 6) and g["T"].shape == (12, 6))

# ---- -D against params= -----------------------------------------------------------
kref = scipy.io.mmread(os.path.join(out, "mx_prism_kz", "K.mtx")).toarray()
for params in ({"kz": "600 kN/m"}, {"kz": 6e5}):
    K = model("prism", params=params).matrix("K").toarray()
    diff = np.abs(K - kref).max() / np.abs(kref).max()
    check("params=%r gives the K of -D kz=600kN/m" % params, diff <= 1e-15, "largest difference %.2g" % diff)
check("the override changes K", np.abs(prism.matrix("K").toarray() - kref).max() > 1e-3 * np.abs(kref).max())


# ---- modes --------------------------------------------------------------------------
def modes(name, m, folder):
    r = m.modes()
    head, rows = table(os.path.join(folder, "modal_frequencies.csv"))
    f = np.array([float(x[head.index("f [Hz]")]) for x in rows])
    ok = len(f) == len(r.freq)
    diff = np.abs(r.freq - f).max() / f.max() if ok else float("inf")
    check("%s: %d frequencies are modal_frequencies.csv to 1e-11" % (name, len(f)), ok and diff <= 1e-11,
          "largest relative difference %.2g" % diff)
    head, rows = table(os.path.join(folder, "modal_shapes.csv"))
    check("%s: shape labels are modal_shapes.csv's" % name, [x[0] for x in rows] == r.labels)
    phi = np.array([[float(v) for v in x[2:]] for x in rows])
    worst = 0.0
    for k in range(phi.shape[1]):
        ref, mine = phi[:, k], r.shapes[:, k]
        s = 1.0 if np.dot(ref, mine) >= 0 else -1.0
        worst = max(worst, np.abs(s * mine - ref).max() / np.abs(ref).max())
    check("%s: %d mode shapes are modal_shapes.csv (up to sign) to 1e-11" % (name, phi.shape[1]),
          phi.shape == r.shapes.shape and worst <= 1e-11, "largest difference %.2g of the largest component" % worst)
    return r


fr, sh, lab = modes("prism", prism, os.path.join(out, "modal_prism"))
check("modes unpack as (freq, shapes, labels)", sh.shape == (6, 6) and lab[2] == "prism.z")
modes("genset", genset, os.path.join(out, "modal_genset"))
cabinet = model("cabinet")
modes("cabinet", cabinet, os.path.join(out, "run_cabinet"))
check("modes(3) gives three", len(prism.modes(3).freq) == 3)
check("cabinet's analyses", cabinet.analyses == ["modal", "static", "frequency", "transient", "random"],
      cabinet.analyses)


# ---- transient and frequency responses: the CSV's columns and rows --------------------
def response(name, r, path):
    head, rows = table(path)
    check("%s: columns are the header of %s" % (name, os.path.basename(path)), head == [r.xlabel] + r.columns,
          "%d columns" % len(head))
    ref = np.array([[float(v) for v in x] for x in rows])
    mine = np.column_stack([r.x, r.data])
    if ref.shape != mine.shape:
        check("%s: %s rows" % (name, os.path.basename(path)), False, "%s vs %s" % (ref.shape, mine.shape))
        return
    rtol = np.array([1e-8 if " phase [" in c else 1e-9 for c in [r.xlabel] + r.columns])
    tol = rtol * np.abs(ref) + 1e-12 * np.abs(ref).max(axis=0)
    err = np.abs(mine - ref)
    worst = (err / np.maximum(np.abs(ref), 1e-300)).max(where=np.abs(ref) > 0, initial=0)
    check("%s: %d x %d values are %s to 1e-9 (phases 1e-8)" % (name, ref.shape[0], ref.shape[1],
                                                               os.path.basename(path)),
          bool((err <= tol).all()), "largest relative difference %.2g" % worst)


t = prism.transient()
response("prism transient", t, os.path.join(out, "tr_prism", "transient.csv"))
check("a column by its label", np.array_equal(t["prism.z"], t["prism.z [m]"]) and t.t is t.x)
check("the transient's report has its peaks", "peak |value|" in t.report)
with warnings.catch_warnings(record=True) as seen:
    warnings.simplefilter("always")
    ct = cabinet.transient()
response("cabinet transient", ct, os.path.join(out, "run_cabinet", "transient.csv"))
check("its warning (the isolators' travel) is an MrbWarning",
      any(issubclass(w.category, mrb.MrbWarning) and "beyond its travel" in str(w.message) for w in seen))
response("genset frequency", genset.frequency(), os.path.join(out, "fr_genset", "frequency.csv"))
response("cabinet frequency", cabinet.frequency("frequency"), os.path.join(out, "run_cabinet", "frequency.csv"))

# ---- errors: raised with mrb's located messages -----------------------------------------
cli = open(os.path.join(out, "bad.err")).read().strip()
try:
    mrb.Model(os.path.join(out, "bad.mrb"))
    check("a bad model raises MrbError", False)
except mrb.MrbError as e:
    msg = str(e)
    check("a bad model raises MrbError with the CLI's messages", msg == cli, msg.splitlines()[0])
    check("... located file:line:col: error:", re.search(r"bad\.mrb:4:\d+: error: unknown name 'kz'", msg))
try:
    model("prism", params={"nosuch": 1})
    check("an override of no let raises MrbError", False)
except mrb.MrbError as e:
    check("an override of no let raises MrbError", "no 'let nosuch'" in str(e), str(e))
try:
    prism.frequency()
    check("a frequency response of a model without one raises MrbError", False)
except mrb.MrbError as e:
    check("a frequency response of a model without one raises MrbError", "no 'analysis frequency'" in str(e))
text = open(os.path.join(models, "prism.mrb")).read()
inline = mrb.Model("inline.mrb", text=text)
check("a model from a string", np.array_equal(inline.matrix("K").toarray(), prism.matrix("K").toarray()))
with mrb.Model("two.mrb", text=text) as closing:
    pass
check("a closed model refuses calls", closing._h is None)

# ---- the examples of doc/python.md run, from the top of the source tree ----------------
top = os.path.dirname(os.path.abspath(models))
page = open(os.path.join(top, "doc", "python.md")).read()
examples = re.findall(r"^```python\n(.*?)^```", page, re.S | re.M)
here = os.getcwd()
os.chdir(top)
for k, code in enumerate(examples):
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", mrb.MrbWarning)
            exec(compile(code, "doc/python.md example %d" % (k + 1), "exec"), {})
        check("doc/python.md example %d runs" % (k + 1), True)
    except Exception as e:
        check("doc/python.md example %d runs" % (k + 1), False, "%s: %s" % (type(e).__name__, e))
os.chdir(here)
check("doc/python.md has its examples", len(examples) >= 2, "%d examples" % len(examples))

print("python.sh: %d passed, %d failed" % (passed, failed))
sys.exit(1 if failed else 0)
