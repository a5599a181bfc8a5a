#!/usr/bin/python3
"""transient.py -- mrb's IDA transient against SciPy's solve_ivp(BDF).

For the reference prism and generated chains of 10^3 and 10^4 bodies,
0.5 s of response at 1 ms output: mrb's wall time, IDA steps,
factorisations and peak memory, and the same problem solved with SciPy's
solve_ivp(method="BDF") with the sparse Jacobian A (mrb's state-space
export, so both solve the same equations) at the same tolerances, restarted
at the same load discontinuities.  Prints a Markdown table with the ratio.

    bench/transient.py [N ...]        (default: 1000 10000)

Uses Debian's python3-scipy and the built ./mrb (BUILD_DIR overrides).
"""
import os
import re
import resource
import subprocess
import sys
import time

import numpy as np
import scipy.io as sio
from scipy.integrate import solve_ivp

HERE = os.path.dirname(os.path.abspath(__file__))
BUILD = os.environ.get("BUILD_DIR", os.path.dirname(HERE))
MRB = os.path.join(BUILD, "mrb")
OUT = os.path.join(BUILD, "bench", "out")
RTOL, ATOL = 1e-8, 1e-12          # mrb's defaults: atol on q, 100 atol on q'


def chain_model(n):
    path = os.path.join(OUT, "transient_chain_%d.mrb" % n)
    if not os.path.exists(path):
        with open(path, "w") as f:
            f.write(subprocess.run([os.path.join(HERE, "gen_chain.sh"), str(n)], check=True,
                                   capture_output=True, text=True).stdout)
            f.write("load shock {\n  on b%d at b%d.corner(1, 1, 1)\n"
                    "  force (0, 0, -5 kN) * rect(start = 10 ms, width = 5 ms)\n}\n" % (n, n))
            f.write('analysis transient {\n  end 0.5 s\n  step 1 ms\n  bodies "b%d"\n}\n' % n)
    return path


def run_mrb(model, outdir):
    """mrb transient in its own process: wall time, IDA numbers, peak RSS."""
    t0 = time.perf_counter()
    p = subprocess.run(["/usr/bin/time", "-f", "%M", MRB, "--no-plot", "transient", model, "-o", outdir],
                       capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode:
        sys.exit("mrb failed on %s:\n%s" % (model, p.stderr))
    m = re.search(r"IDA: (\d+) steps, (\d+) restarts.*?(\d+) factorisations, (\d+) solves, ([0-9.e+-]+) s",
                  p.stdout)
    rss = int(p.stderr.strip().splitlines()[-1]) / 1024
    return dict(wall=wall, steps=int(m.group(1)), fact=int(m.group(3)), ida=float(m.group(5)), rss=rss)


def run_scipy(model, outdir, body_cols, static_start=False):
    """solve_ivp(BDF) on x' = A x + B u(t), restarted at the pulse edges.

    Input 1 is the pulse (on from 10 to 15 ms); with static_start (the
    prism), input 2 is gravity (u = 1) and x starts from A x0 + B u0 = 0."""
    subprocess.run([MRB, "-q", "statespace", model, "-o", outdir], check=True)
    A = sio.mmread(os.path.join(outdir, "A.mtx")).tocsc()
    B = sio.mmread(os.path.join(outdir, "B.mtx")).toarray()
    N = A.shape[0]
    n = N // 2
    extra = [1.0] if static_start else []
    x = np.linalg.solve(A.toarray(), -B @ np.array([0.0] + extra)) if static_start else np.zeros(N)
    atol = np.concatenate([np.full(n, ATOL), np.full(n, 100 * ATOL)])
    edges = [0.0, 0.010, 0.015, 0.5]
    grid = np.round(np.arange(0, 501) * 1e-3, 12)
    t0 = time.perf_counter()
    nfev = nlu = 0
    rows = []
    for a, b in zip(edges[:-1], edges[1:]):
        bu = B @ np.array([1.0 if 0.010 <= a < 0.015 else 0.0] + extra)
        te = grid[(grid > a + 1e-12) & (grid <= b + 1e-12)]
        r = solve_ivp(lambda t, y, bu=bu: A @ y + bu, (a, b), x, method="BDF", jac=A, rtol=RTOL, atol=atol,
                      t_eval=te)
        if not r.success:
            sys.exit("SciPy failed: " + r.message)
        nfev += r.nfev
        nlu += r.nlu
        rows.append(r.y[body_cols, :])
        x = r.y[:, -1]
    return dict(wall=time.perf_counter() - t0, nfev=nfev, nlu=nlu, y=np.hstack(rows))


def main():
    sizes = [int(a) for a in sys.argv[1:]] or [1000, 10000]
    os.makedirs(OUT, exist_ok=True)
    cases = [("prism", os.path.join(os.path.dirname(HERE), "models", "prism.mrb"), "prism")]
    cases += [("chain %d" % n, chain_model(n), "b%d" % n) for n in sizes]
    print("mrb transient vs SciPy solve_ivp(BDF, sparse Jacobian), 0.5 s at 1 ms output, "
          "rtol %g, atol %g; %s\n" % (RTOL, ATOL, time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())))
    print("| model | states | mrb wall s | IDA steps | factorisations | mrb peak MiB | SciPy wall s "
          "| SciPy f-evals | SciPy LUs | SciPy / mrb | max difference |")
    print("|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|")
    slower = []
    for name, model, body in cases:
        od = os.path.join(OUT, "tr_" + name.replace(" ", "_"))
        r = run_mrb(model, od)
        labels = open(os.path.join(od, "transient.csv")).readline().strip().split(",")
        data = np.loadtxt(os.path.join(od, "transient.csv"), delimiter=",", skiprows=1)
        # the chosen body's six coordinates in the state vector
        sub = subprocess.run([MRB, "-q", "matrices", model, "-o", od + "_m"], check=True)
        dofs = open(os.path.join(od + "_m", "dofs.txt")).read().split()
        cols = [dofs.index(body + "." + c) for c in ("x", "y", "z", "alpha", "beta", "gamma")]
        # the prism starts from its static equilibrium under gravity
        s = run_scipy(model, od, cols, static_start=(name == "prism"))
        mine = data[1:, 1:7].T
        diff = np.abs(mine - s["y"]).max() / max(np.abs(mine).max(), 1e-300)
        ratio = s["wall"] / r["wall"]
        if ratio <= 1:
            slower.append(name)
        print("| %s | %d | %.3f | %d | %d | %.0f | %.3f | %d | %d | %.1f | %.1e |" %
              (name, 2 * len(dofs), r["wall"], r["steps"], r["fact"], r["rss"], s["wall"], s["nfev"],
               s["nlu"], ratio, diff))
        del sub, labels
    print()
    print("mrb is faster than SciPy on every size" if not slower else
          "mrb is NOT faster on: " + ", ".join(slower))
    return 1 if slower else 0


if __name__ == "__main__":
    sys.exit(main())
