#!/bin/sh
# statespace.sh -- a reader other than mrb loads the state-space export:
# SciPy (Debian's python3-scipy) reads A, B, C, D from Matrix Market and from
# statespace.mat with their labels, and integrates x' = A x + B u exactly
# (matrix exponential) for the reference prism's shock; the result must
# reproduce mrb's own IDA transient to 1e-6 of its peak.  Skipped (status
# 77) where SciPy is not installed.
set -u
MRB=${MRB:-./mrb}
top_srcdir=${top_srcdir:-.}
PY=/usr/bin/python3
if ! [ -x "$PY" ] || ! "$PY" -c 'import scipy.io, scipy.linalg' 2>/dev/null; then
    echo "statespace.sh: SKIP: SciPy is not installed (apt-get install python3-scipy)"
    exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$MRB" -q statespace "$top_srcdir/models/prism.mrb" -o "$tmp/ss" || { echo "FAIL: mrb statespace"; exit 1; }
"$MRB" -q transient "$top_srcdir/models/prism.mrb" -o "$tmp/tr" || { echo "FAIL: mrb transient"; exit 1; }
# matrices.mat beside M.mtx, C.mtx, K.mtx: of the jointed genset too (T and two label lists)
for mdl in prism genset; do
    "$MRB" -q matrices "$top_srcdir/models/$mdl.mrb" -o "$tmp/mx_$mdl" || { echo "FAIL: mrb matrices $mdl"; exit 1; }
done
"$PY" - "$tmp" <<'EOP' || exit 1
import sys, numpy as np, scipy.io as sio
d = sys.argv[1]
bad = 0
for mdl, ndof, nfull in (("prism", 6, 6), ("genset", 6, 12)):
    mat = sio.loadmat("%s/mx_%s/matrices.mat" % (d, mdl))
    for name in ("M", "C", "K"):
        A = sio.mmread("%s/mx_%s/%s.mtx" % (d, mdl, name)).toarray()
        B = mat[name].toarray()
        if B.shape != (ndof, ndof) or not np.allclose(B, A, rtol=1e-15, atol=0) or not np.allclose(B, B.T, rtol=0, atol=0):
            print("FAIL: %s: matrices.mat %s is not the symmetric %s.mtx" % (mdl, name, name)); bad += 1
    dofs = [str(s[0][0]) for s in mat["dofs"]]
    if dofs != [l.strip() for l in open("%s/mx_%s/dofs.txt" % (d, mdl))]:
        print("FAIL: %s: the labels of matrices.mat are not dofs.txt" % mdl); bad += 1
    if nfull != ndof and (mat["T"].shape != (nfull, ndof) or len(mat["body_dofs"]) != nfull):
        print("FAIL: %s: T and body_dofs in matrices.mat" % mdl); bad += 1
print("statespace.sh: matrices.mat read by SciPy: %s" % ("as M.mtx, C.mtx, K.mtx and dofs.txt" if not bad else "FAILED"))
sys.exit(1 if bad else 0)
EOP
"$PY" - "$tmp/ss" "$tmp/tr/transient.csv" <<'EOP'
import sys, numpy as np, scipy.io as sio, scipy.linalg as sla
d, csv = sys.argv[1], sys.argv[2]
passed = failed = 0
def check(what, ok):
    global passed, failed
    if ok: passed += 1
    else:
        failed += 1; print("FAIL:", what)
A = sio.mmread(d + "/A.mtx").toarray(); B = sio.mmread(d + "/B.mtx").toarray()
C = sio.mmread(d + "/C.mtx").toarray(); D = sio.mmread(d + "/D.mtx").toarray()
mat = sio.loadmat(d + "/statespace.mat")
check("A is 12 x 12", A.shape == (12, 12))
check(".mat A equals A.mtx", np.allclose(mat["A"].toarray(), A, rtol=1e-15, atol=0))
check(".mat B equals B.mtx", np.allclose(mat["B"].toarray(), B, rtol=1e-15, atol=0))
states = [str(s[0][0]) for s in mat["states"]]
inputs = [str(s[0][0]) for s in mat["inputs"]]
check("state labels", states[0] == "prism.x" and states[11] == "prism.gamma'")
check("input labels", inputs == ["shock.force1", "gravity"])
check("outputs are the six coordinates and a corner", C.shape[0] == 9 and D.shape == (9, 2))
# static start: A x0 + B u(0) = 0 with the pulse off and gravity on
u0 = np.array([0.0, 1.0])
x = np.linalg.solve(A, -B @ u0)
data = np.loadtxt(csv, delimiter=",", skiprows=1)
t, q = data[:, 0], data[:, 1:7]
N = A.shape[0]
err = peak = 0.0
for k in range(1, len(t)):
    t0 = t[k - 1]
    u = np.array([1.0 if 0.010 <= t0 < 0.015 else 0.0, 1.0])
    Aa = np.zeros((N + 1, N + 1)); Aa[:N, :N] = A; Aa[:N, N] = B @ u
    x = (sla.expm(Aa * (t[k] - t0)) @ np.append(x, 1.0))[:N]
    peak = max(peak, np.abs(x[:6]).max()); err = max(err, np.abs(q[k] - x[:6]).max())
print("statespace.sh: SciPy expm of A, B vs mrb's IDA transient: max error %.3g of peak %.3g" % (err, peak))
check("A, B reproduce the transient to 1e-6 of its peak", err <= 1e-6 * peak)
print("statespace.sh: %d passed, %d failed" % (passed, failed))
sys.exit(1 if failed else 0)
EOP
