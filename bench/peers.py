#!/usr/bin/python3
"""peers.py -- mrb's transient against Octave's ode15s and SciPy's BDF, all
three against the exact answer (bench/README.md, "Transient: mrb against its
peers").

The model is bench/prism_chain.mrb -D N=...: a rectangular pulse on the first
of N prisms, 0.5 s at 1 ms output, rtol 1e-6, atol 1e-9.  mrb integrates it
with `mrb transient`; the peers integrate x' = A x + B u of `mrb statespace`
(doc/statespace.md) piecewise between the edges of the pulse, with mrb's
tolerances (atol on the coordinates, 100 atol on the velocities) and the
constant sparse Jacobian A; the exact answer is the matrix exponential of
each piece (expm_multiply of [[A, B u], [0, 0]], Al-Mohy and Higham), at
every output time.  The error of each solver is the largest difference of
the first two bodies' 12 coordinates over all output times, relative to
their peak |value|.

    bench/peers.py [table]          the whole benchmark (what bench/peers.sh runs)
    bench/peers.py selftest         the exact reference against dense expm and a 1-DOF closed form
    bench/peers.py bdf MAT OUT IDX  SciPy's BDF on statespace MAT, states IDX -> OUT.npz (a peer process)

Environment: MRB (the mrb binary, default BUILD_DIR/mrb), BUILD_DIR (default
the parent of bench/), OUT_DIR (default BUILD_DIR/bench/out/peers),
PEERS_SIZES ("100 1000 10000": mrb, ode15s and SciPy), PEERS_ALONE ("100000
1000000": mrb alone), PEERS_REPEATS (3: runs of each program per size, the
fastest kept; a program whose run took over PEERS_CHEAP seconds, 60, is not
run again), PEERS_TRUNC (2000: the bodies of the truncated chain whose exact
answer stands for the longer chains), PEERS_FULL_EXACT (10000: the largest
chain whose exact answer is computed on the whole chain), PEERS_SKIP (names
among "ode15s scipy" not to run).
"""
import hashlib
import os
import re
import resource
import subprocess
import sys
import time

import numpy as np
import scipy.io as sio
import scipy.linalg as sla
import scipy.sparse as sp
from scipy.integrate import solve_ivp
from scipy.sparse.linalg import expm_multiply

HERE = os.path.dirname(os.path.abspath(__file__))
BUILD = os.path.abspath(os.environ.get("BUILD_DIR", os.path.dirname(HERE)))
MRB = os.path.abspath(os.environ.get("MRB", os.path.join(BUILD, "mrb")))
OUT = os.path.abspath(os.environ.get("OUT_DIR", os.path.join(BUILD, "bench", "out", "peers")))
MODEL = os.path.join(HERE, "prism_chain.mrb")

# The problem, as bench/prism_chain.mrb states it; check_model() makes sure it still does.
T_END, DT = 0.5, 1e-3
EDGES = (0.010, 0.015)                 # rect(start = 10 ms, width = 5 ms): u = 1 in between
RTOL, ATOL = 1e-6, 1e-9                # atol on q, 100 atol on q' (src/solve/transient.c)
BODIES = ("p[1]", "p[2]")
COORDS = ("x", "y", "z", "alpha", "beta", "gamma")
LABELS = ["%s.%s" % (b, c) for b in BODIES for c in COORDS]
MODEL_LINES = ("rect(start = 10 ms, width = 5 ms)",
               'end 0.5 s; step 1 ms; rtol 1e-6; atol 1e-9; bodies "p[1] p[2]"')


def env_list(name, default):
    return [int(float(v)) for v in os.environ.get(name, default).split()]


def grid():
    """the output times k * DT, the same doubles as mrb's, and the indices of the edges"""
    t = np.arange(int(round(T_END / DT)) + 1) * DT
    ie = [int(round(e / DT)) for e in EDGES]
    assert all(abs(t[i] - e) < 1e-12 for i, e in zip(ie, EDGES))
    return t, ie


def pieces(nt, ie):
    """(first, last) output index of each piece of constant u, and its u"""
    return [(0, ie[0], 0.0), (ie[0], ie[1], 1.0), (ie[1], nt - 1, 0.0)]


def atol_vector(n2):
    n = n2 // 2
    return np.concatenate([np.full(n, ATOL), np.full(n, 100 * ATOL)])


def check_model():
    text = open(MODEL).read()
    for line in MODEL_LINES:
        if line not in text:
            sys.exit("peers.py: %s no longer says '%s'; update the problem at the top of peers.py"
                     % (MODEL, line))


# ---- the exact answer --------------------------------------------------------

def exact(A, b, idx, chunk=None):
    """x' = A x + b u(t), x(0) = 0, u the pulse: the states idx at every output
    time, by the exponential of the augmented matrix on each piece, in chunks
    of at most `chunk` output steps, so that at most about 240 MB of states
    are held at once (a chunk costs its own norm estimates: fewer are faster)."""
    A = sp.csc_matrix(A)
    N = A.shape[0]
    chunk = chunk or max(20, int(3e7 / (N + 1)))
    t, ie = grid()
    y = np.zeros((len(t), len(idx)))
    v = np.zeros(N + 1)
    v[N] = 1.0
    zero = sp.csc_matrix((1, 1))
    for first, last, u in pieces(len(t), ie):
        G = sp.bmat([[A, sp.csc_matrix(u * b.reshape(-1, 1))], [None, zero]], format="csc")
        k = first
        while k < last:
            m = min(chunk, last - k)
            X = expm_multiply(G, v, start=0.0, stop=t[k + m] - t[k], num=m + 1, endpoint=True)
            y[k:k + m + 1] = X[:, idx]
            v = X[-1].copy()
            k += m
    return y


def exact_dense(A, b):
    """the same by dense expm of each output step: the self-check of exact()"""
    A = np.asarray(sp.csc_matrix(A).todense())
    N = A.shape[0]
    t, ie = grid()
    x = np.zeros((len(t), N))
    for first, last, u in pieces(len(t), ie):
        G = np.zeros((N + 1, N + 1))
        G[:N, :N] = A
        G[:N, N] = u * b
        E = sla.expm(G * DT)
        for k in range(first, last):
            x[k + 1] = E[:N, :N] @ x[k] + E[:N, N]
    return x


def selftest():
    """exact() against dense expm (a chain of 3 prisms, all 36 states) and the
    closed form of a damped 1-DOF oscillator; returns the two differences"""
    # 1 DOF: m x'' + c x' + k x = F u(t)
    m, k, zeta, F = 2.0, 2.0 * (2 * np.pi * 8.0) ** 2, 0.05, 100.0
    wn = np.sqrt(k / m)
    wd = wn * np.sqrt(1 - zeta * zeta)
    A = np.array([[0.0, 1.0], [-k / m, -2 * zeta * wn]])
    b = np.array([0.0, F / m])
    t, _ = grid()

    def step(tau):      # response to a unit step of the force F from tau = 0
        tau = np.maximum(tau, 0.0)
        e = np.exp(-zeta * wn * tau)
        x = F / k * (1 - e * (np.cos(wd * tau) + zeta * wn / wd * np.sin(wd * tau)))
        v = F / k * e * wn * wn / wd * np.sin(wd * tau)
        return np.stack([x, v], axis=1)
    closed = step(t - EDGES[0]) - step(t - EDGES[1])
    got = exact(A, b, [0, 1])
    d1 = max(np.abs(got[:, j] - closed[:, j]).max() / np.abs(closed[:, j]).max() for j in range(2))
    # a chain of 3 prisms from mrb, every state
    ss = statespace(3, os.path.join(OUT, "selftest"))
    A, b = ss["A"], ss["b"]
    dense = exact_dense(A, b)
    got = exact(A, b, list(range(A.shape[0])))
    n = A.shape[0] // 2
    d2 = max(np.abs(got[:, h] - dense[:, h]).max() / np.abs(dense[:, h]).max()
             for h in (slice(0, n), slice(n, 2 * n)))
    return d1, d2


# ---- mrb ---------------------------------------------------------------------

class RunFailed(Exception):
    pass


def mem_available_gib():
    with open("/proc/meminfo") as f:
        kib = dict(re.findall(r"^(\w+):\s+(\d+) kB", f.read(), re.M))
    return int(kib["MemAvailable"]) / 2 ** 20


def limit_memory():
    """in the child: an address-space limit, so that a run too large for the
    machine fails in its own malloc instead of waking the OOM killer among the
    other users' processes"""
    gib = float(os.environ.get("PEERS_MEM_GIB", "0")) or 0.9 * mem_available_gib()
    resource.setrlimit(resource.RLIMIT_AS, (int(gib * 2 ** 30), resource.RLIM_INFINITY))


def run_timed(cmd, log):
    """cmd under /usr/bin/time: wall seconds of the process, peak RSS MiB, stdout"""
    t0 = time.perf_counter()
    p = subprocess.run(["/usr/bin/time", "-f", "peak-rss-kib %M"] + cmd, capture_output=True, text=True,
                       preexec_fn=limit_memory)
    wall = time.perf_counter() - t0
    with open(log, "w") as f:
        f.write(" ".join(cmd) + "\n" + p.stdout + p.stderr)
    m = re.findall(r"^peak-rss-kib (\d+)$", p.stderr, re.M)
    if p.returncode or not m:
        raise RunFailed("peers.py: failed (status %d): %s\n  see %s\n%s" %
                        (p.returncode, " ".join(cmd), log, p.stderr[-2000:]))
    return wall, int(m[-1]) / 1024.0, p.stdout


def statespace(n, d):
    """mrb statespace of the chain of n prisms into d: A, B's column, the state labels"""
    os.makedirs(d, exist_ok=True)
    subprocess.run([MRB, "-q", "statespace", MODEL, "-D", "N=%d" % n, "-o", d], check=True)
    mat = os.path.join(d, "statespace.mat")
    ss = sio.loadmat(mat)
    if ss["B"].shape[1] != 1:
        sys.exit("peers.py: the model has %d inputs; the peers integrate one pulse" % ss["B"].shape[1])
    states = [str(s[0][0]) for s in ss["states"]]
    return dict(mat=mat, A=ss["A"].tocsc(), b=ss["B"].toarray()[:, 0], states=states,
                idx=[states.index(lab) for lab in LABELS])


def run_mrb(n, d, repeats, cheap):
    """mrb transient of the chain of n, best of `repeats`: wall s, MiB, steps, the 12 columns"""
    os.makedirs(os.path.dirname(d), exist_ok=True)
    best = None
    for r in range(repeats):
        wall, mib, out = run_timed([MRB, "--no-plot", "transient", MODEL, "-D", "N=%d" % n, "-o", d],
                                   os.path.join(d + ".log"))
        if best is None or wall < best[0]:
            best = (wall, mib, out)
        if wall > cheap:
            break
    wall, mib, out = best
    # the method mrb ran (its report's first line after the header) and its work
    m = re.search(r"IDA: (\d+) steps", out)
    e = re.search(r"exponential \(.*?(\d+) products with A", out)
    w = re.search(r"moving window: (\d+) of (\d+) DOFs", out)
    work = ("IDA, %s steps" % m.group(1)) if m else ("exponential, %s products" % e.group(1)) if e else None
    if work and w:
        work += ", window %s of %s DOFs" % (w.group(1), w.group(2))
    csv = os.path.join(d, "transient.csv")
    head = open(csv).readline().strip().split(",")
    names = [re.sub(r" \[.*\]$", "", h) for h in head]
    data = np.loadtxt(csv, delimiter=",", skiprows=1, ndmin=2)
    t, _ = grid()
    if data.shape[0] != len(t) or np.abs(data[:, 0] - t).max() > 1e-12:
        sys.exit("peers.py: the times of %s are not k * %g s, k = 0 ... %d" % (csv, DT, len(t) - 1))
    missing = [lab for lab in LABELS if lab not in names]
    if missing:
        sys.exit("peers.py: %s has no column %s" % (csv, ", ".join(missing)))
    y = data[:, [names.index(lab) for lab in LABELS]]
    return dict(wall=wall, mib=mib, steps=work, y=y)


# ---- the peers ---------------------------------------------------------------

def bdf(mat, out, idx):
    """SciPy's solve_ivp(BDF) of statespace MAT (a peer process of its own):
    writes OUT.npz with the states idx at the output times and the seconds of
    the integration alone"""
    ss = sio.loadmat(mat)
    J = ss["A"].tocsc()
    A = J.tocsr()                       # the faster product for f
    b = ss["B"].toarray()[:, 0]
    t, ie = grid()
    x = np.zeros(A.shape[0])
    atol = atol_vector(A.shape[0])
    y = np.zeros((len(t), len(idx)))
    nfev = nlu = 0
    t0 = time.perf_counter()
    for first, last, u in pieces(len(t), ie):
        bu = u * b
        r = solve_ivp(lambda s, z, bu=bu: A @ z + bu, (t[first], t[last]), x, method="BDF", jac=J,
                      t_eval=t[first:last + 1], rtol=RTOL, atol=atol)
        if not r.success or r.y.shape[1] != last - first + 1:
            sys.exit("peers.py: SciPy's BDF failed: " + r.message)
        y[first:last + 1] = r.y[idx].T
        x = r.y[:, -1]
        nfev += r.nfev
        nlu += r.nlu
    secs = time.perf_counter() - t0
    np.savez(out, y=y, secs=secs, nfev=nfev, nlu=nlu)


def run_peer(name, cmd, d, repeats, cheap):
    """a peer process, best of `repeats` by its own integration time"""
    best = None
    for r in range(repeats):
        wall, mib, _ = run_timed(cmd, os.path.join(d, name + ".log"))
        if name == "ode15s":
            res = os.path.join(d, "ode15s.txt")
            secs = float(open(res).readline())
            y = np.loadtxt(res, skiprows=1, ndmin=2)[:, 1:]
            extra = ""
        else:
            z = np.load(os.path.join(d, "bdf.npz"))
            secs, y = float(z["secs"]), z["y"]
            extra = "%d f, %d LU" % (z["nfev"], z["nlu"])
        if best is None or secs < best["secs"]:
            best = dict(secs=secs, mib=mib, y=y, wall=wall, extra=extra)
        if wall > cheap:
            break
    return best


def ode15s_cmd(ss, d):
    t, _ = grid()
    return ["octave-cli", "-q", "--no-window-system", os.path.join(HERE, "ode15s.m"), ss["mat"],
            os.path.join(d, "ode15s.txt"), ",".join(str(i + 1) for i in ss["idx"]),
            repr(RTOL), repr(ATOL), repr(100 * ATOL), repr(DT), repr(T_END), repr(EDGES[0]), repr(EDGES[1])]


def bdf_cmd(ss, d):
    return ["/usr/bin/python3", os.path.abspath(__file__), "bdf", ss["mat"], os.path.join(d, "bdf.npz"),
            ",".join(str(i) for i in ss["idx"])]


# ---- the exact reference, cached ---------------------------------------------

def reference(n):
    """the exact answer of the chain of n prisms at the 12 states, cached in
    OUT/exact_<n>_<hash>.npz, the hash of A, b and the problem"""
    d = os.path.join(OUT, "ss_%d" % n)
    ss = statespace(n, d)
    h = hashlib.sha1()
    for a in (ss["A"].indptr, ss["A"].indices, ss["A"].data, ss["b"]):
        h.update(np.ascontiguousarray(a).tobytes())
    h.update(repr((T_END, DT, EDGES, LABELS, ss["idx"])).encode())
    path = os.path.join(OUT, "exact_%d_%s.npz" % (n, h.hexdigest()[:12]))
    if os.path.exists(path):
        z = np.load(path)
        return ss, z["y"], float(z["secs"]), True
    t0 = time.perf_counter()
    y = exact(ss["A"], ss["b"], ss["idx"])
    secs = time.perf_counter() - t0
    for old in os.listdir(OUT):                 # a stale reference of the same n
        if old.startswith("exact_%d_" % n):
            os.remove(os.path.join(OUT, old))
    np.savez(path, y=y, secs=secs)
    return ss, y, secs, False


def rel_err(y, ref):
    return np.abs(y - ref).max() / np.abs(ref).max()


def fmt_s(x):
    return "%.3g" % x if x < 100 else "%.0f" % x


def machine():
    """the date, mrb's version and commit, the CPU, the memory and the load"""
    version = subprocess.run([MRB, "--version"], capture_output=True, text=True).stdout.strip()
    commit = subprocess.run(["git", "-C", os.path.dirname(MRB), "log", "-1", "--format=%h %cs"],
                            capture_output=True, text=True).stdout.strip()
    cpu = re.search(r"^model name\s*: (.*)$", open("/proc/cpuinfo").read(), re.M)
    mem = re.search(r"^MemTotal:\s+(\d+) kB", open("/proc/meminfo").read(), re.M)
    return "%s; %s%s; %d x %s, %.0f GiB; load average %s" % (
        time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), version,
        " (commit %s)" % commit if commit else "", os.cpu_count(), cpu.group(1) if cpu else "?",
        int(mem.group(1)) / 2 ** 20 if mem else 0, " ".join("%.2f" % v for v in os.getloadavg()))


def table():
    if not os.access(MRB, os.X_OK):
        sys.exit("peers.py: no mrb at %s: build it (make) or set MRB" % MRB)
    check_model()
    os.makedirs(OUT, exist_ok=True)
    sizes = env_list("PEERS_SIZES", "100 1000 10000")
    alone = env_list("PEERS_ALONE", "100000 1000000")
    repeats = int(os.environ.get("PEERS_REPEATS", "3"))
    cheap = float(os.environ.get("PEERS_CHEAP", "60"))
    trunc = int(os.environ.get("PEERS_TRUNC", "2000"))
    full = int(os.environ.get("PEERS_FULL_EXACT", "10000"))
    skip = os.environ.get("PEERS_SKIP", "").split()
    say = lambda *a: print(*a, file=sys.stderr, flush=True)

    print("# mrb transient against Octave ode15s and SciPy BDF\n")
    print(machine() + "\n")

    d1, d2 = selftest()
    print("Self-check of the exact reference (expm_multiply): against the closed form of a damped "
          "1-DOF oscillator %.1e, against dense expm on a chain of 3 prisms (36 states) %.1e.\n" % (d1, d2))
    if d1 > 1e-10 or d2 > 1e-10:
        sys.exit("peers.py: the exact reference fails its self-check")

    refs = {}

    def ref_for(n):
        """the exact answer that stands for the chain of n: its own, or the truncated chain's"""
        m = n if n <= full else trunc
        if m not in refs:
            say("exact reference, %d prisms ..." % m)
            refs[m] = reference(m)
            say("  %s (%.1f s)" % ("cached" if refs[m][3] else "computed", refs[m][2]))
        return refs[m][1], m

    rows, failed = [], []
    for n in sizes:
        d = os.path.join(OUT, "n%d" % n)
        os.makedirs(d, exist_ok=True)
        ref, m = ref_for(n)
        ss = refs[m][0] if m == n else statespace(n, os.path.join(OUT, "ss_%d" % n))
        say("N = %d: mrb ..." % n)
        r = run_mrb(n, os.path.join(d, "mrb"), repeats, cheap)
        row = dict(n=n, states=ss["A"].shape[0], mrb=r, err_mrb=rel_err(r["y"], ref), refn=m)
        for name, cmd in (("ode15s", ode15s_cmd), ("scipy", bdf_cmd)):
            if name in skip:
                continue
            say("N = %d: %s ..." % (n, name))
            try:
                p = run_peer(name, cmd(ss, d), d, repeats, cheap)
            except RunFailed as e:          # the table goes on without it
                say(str(e))
                failed.append("%s at N = %d (%s)" % (name, n, os.path.join(d, name + ".log")))
                continue
            p["err"] = rel_err(p["y"], ref)
            row[name] = p
        rows.append(row)

    print("## mrb, ode15s and SciPy\n")
    print("mrb s: wall time of the whole mrb process (parse, assembly, integration, CSV), fastest of "
          "up to %d runs (a run over %g s is not repeated); ode15s s and SciPy s: their integration "
          "alone (not the interpreter's start, not loading the matrices), fastest of as many runs. "
          "MiB: peak RSS of the process (/usr/bin/time %%M; the peers' includes the interpreter, the "
          "matrices and the whole state at every output time). Error: the largest difference of p[1] "
          "and p[2]'s 12 coordinates over the 501 output times from the exact answer, relative to "
          "their peak |value|.\n" % (repeats, cheap))
    print("| N | states | mrb s | mrb MiB | ode15s s | ode15s MiB | SciPy s | SciPy MiB "
          "| ode15s / mrb | SciPy / mrb | mrb error | ode15s error | SciPy error |")
    print("|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|")
    cell = lambda p, f: f(p) if p else "-"
    for w in rows:
        o, s, r = w.get("ode15s"), w.get("scipy"), w["mrb"]
        print("| %d | %d | %s | %.0f | %s | %s | %s | %s | %s | %s | %.1e | %s | %s |" % (
            w["n"], w["states"], fmt_s(r["wall"]), r["mib"],
            cell(o, lambda p: fmt_s(p["secs"])), cell(o, lambda p: "%.0f" % p["mib"]),
            cell(s, lambda p: fmt_s(p["secs"])), cell(s, lambda p: "%.0f" % p["mib"]),
            cell(o, lambda p: "%.1f" % (p["secs"] / r["wall"])),
            cell(s, lambda p: "%.1f" % (p["secs"] / r["wall"])),
            w["err_mrb"], cell(o, lambda p: "%.1e" % p["err"]), cell(s, lambda p: "%.1e" % p["err"])))
    print("\nThe same runs: mrb's method and its work (from its report), the peers' whole processes (start-up, "
          "loading statespace.mat, integration, writing), SciPy's work, and the exact answer's time "
          "(expm_multiply, once per N, then cached).\n")
    print("| N | mrb method and work | ode15s process s | SciPy process s | SciPy f-evals, LUs | exact s |")
    print("|--:|--:|--:|--:|--:|--:|")
    for w in rows:
        o, s, r = w.get("ode15s"), w.get("scipy"), w["mrb"]
        print("| %d | %s | %s | %s | %s | %s |" % (
            w["n"], r["steps"] if r["steps"] else "-", cell(o, lambda p: fmt_s(p["wall"])),
            cell(s, lambda p: fmt_s(p["wall"])), cell(s, lambda p: p["extra"]),
            fmt_s(refs[w["refn"]][2]) + (" (cached)" if refs[w["refn"]][3] else "")))
    if failed:
        print("\nFailed (the cells '-'): " + "; ".join(failed) + ".")
    truncated = [w["n"] for w in rows if w["refn"] != w["n"]]
    if truncated:
        print("\nExact answer of N = %s from the truncated chain of %d prisms (see below)."
              % (", ".join(map(str, truncated)), trunc))

    if alone:
        print("\n## mrb alone\n")
        print("| N | states | mrb s | mrb MiB | mrb method and work | error |")
        print("|--:|--:|--:|--:|--:|--:|")
        last = max(rows, key=lambda w: w["n"]) if rows else None
        for n in alone:
            ref, m = ref_for(n)
            # a run that would not fit: its memory from the last size, scaled by N
            need = last["mrb"]["mib"] * n / last["n"] / 1024 if last else 0
            avail = float(os.environ.get("PEERS_MEM_GIB", "0")) or 0.9 * mem_available_gib()
            if need > avail:
                print("| %d | %d | not run: would need about %.0f GiB, %.0f GiB available | | | |"
                      % (n, 12 * n, need, avail))
                continue
            say("N = %d: mrb alone ..." % n)
            try:
                r = run_mrb(n, os.path.join(OUT, "n%d" % n, "mrb"), repeats, cheap)
            except RunFailed as e:
                say(str(e))
                print("| %d | %d | failed (see %s) | | | |" % (n, 12 * n, os.path.join(OUT, "n%d" % n)))
                continue
            print("| %d | %d | %s | %.0f | %s | %.1e |" % (n, 12 * n, fmt_s(r["wall"]), r["mib"],
                                                           r["steps"] if r["steps"] else "-",
                                                           rel_err(r["y"], ref)))
            sys.stdout.flush()
            last = dict(n=n, mrb=r)
        print("\nError against the exact answer of the %s." %
              ("whole chain" if all(n <= full for n in alone) else "truncated chain of %d prisms" % trunc))

    if any(n > full for n in sizes + alone):
        ref2, _ = ref_for(trunc)
        say("exact reference, %d prisms (the truncation check) ..." % (2 * trunc))
        ref4 = reference(2 * trunc)[1]
        print("\nThe truncation: the exact answers of the chains of %d and %d prisms differ by %.1e "
              "(relative, p[1] and p[2]);" % (trunc, 2 * trunc, rel_err(ref2, ref4)), end="")
        longer = [m for m in refs if m > trunc]
        for m in longer:
            print(" %d and %d by %.1e;" % (trunc, m, rel_err(ref2, refs[m][1])), end="")
        print(" the wave of the pulse reaches only the first hundred or so prisms in 0.5 s.")

    print("\nAt the end: load average %s." % " ".join("%.2f" % v for v in os.getloadavg()))
    w = next((w for w in rows if w["n"] == 10000 and "ode15s" in w), None)
    if w:
        ok = w["ode15s"]["secs"] / w["mrb"]["wall"] >= 20 and w["err_mrb"] <= w["ode15s"]["err"]
        print("\nIssue 16's goal at N = 10^4 (mrb at least 20 times faster than ode15s, error at most "
              "ode15s's): %s (%.1f times, error %.1e against %.1e)." %
              ("met" if ok else "NOT met", w["ode15s"]["secs"] / w["mrb"]["wall"], w["err_mrb"],
               w["ode15s"]["err"]))
    return 0


def main():
    a = sys.argv[1:]
    if not a or a == ["table"]:
        try:
            return table()
        except RunFailed as e:
            sys.exit(str(e))
    if a == ["selftest"]:
        os.makedirs(OUT, exist_ok=True)
        d1, d2 = selftest()
        print("1-DOF closed form: %.1e; dense expm, 3 prisms: %.1e" % (d1, d2))
        return 0 if max(d1, d2) <= 1e-10 else 1
    if len(a) == 4 and a[0] == "bdf":
        bdf(a[1], a[2], [int(i) for i in a[3].split(",")])
        return 0
    sys.exit(__doc__)


if __name__ == "__main__":
    sys.exit(main())
