#!/usr/bin/env python3
"""reference.py -- the independent reference values of the model library.

Every number in models/*.ref that this script writes comes from here:
closed forms evaluated in double precision, or a second method built with
numpy alone from the physics (doc/theory.md), never
from mrb's output and without calling mrb or reading its matrices:

  * M: per body diag(m, m, m) and the inertia tensor J about the centre of
    mass in global axes (J = T J_body T^T for a turned body; the box and
    cylinder formulas written out here);
  * K: for each mount, D^T k D with k = T diag(P, Q, R) T^T and
    D = [-G(r_i) | G(r_j)], G(r) = [I | -[r]x], r the mount's elastic centre
    (halfway between its two points unless given) minus the body's centre
    of mass (a mount to ground has only the G(r_j) part); for a link the
    same with k e e^T along its line e and each r at its own end point;
    rotational stiffness adds Dr^T kr Dr with Dr = [-I_rot | I_rot]; C the same
    with the dampings;
  * modes: K phi = w^2 M phi through the Cholesky factor of M (numpy eigh);
  * statics: K q = f;
  * transients: the exact solution of x' = A x + b(t) for loads that are
    constant between their edges, with A = [0 I; -M^-1 K -M^-1 C] diagonalised
    by numpy's eig, sampled at the same output times as the model's
    'analysis transient'.

The model geometry is typed in again here from each model's stated
parameters (the numbers in its header comment and its 'let's): this script
does not parse .mrb files.

Run from the top of the source tree:

    python3 tests/models/reference.py            # rewrite models/NAME.ref
    python3 tests/models/reference.py --print    # only print them

It is not run by 'make check' (the suite needs no Python); run it after
changing a model and commit the .ref files it writes.
"""
import math
import os
import sys

import numpy as np

G0 = 9.81
# IDA at its default rtol 1e-8 reproduces exact solutions to about 1e-7 of
# the peak (doc/theory.md); the transient checks allow 100 times that
TRANSIENT_TOL = 1e-5
DOF = ("x", "y", "z", "alpha", "beta", "gamma")

# ---- geometry ---------------------------------------------------------------


def skew(r):
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def rot(axis, a):
    c, s = math.cos(a), math.sin(a)
    if axis == "x":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def euler(seq, a1, a2, a3):
    """Intrinsic sequence: T = R_seq[0](a1) R_seq[1](a2) R_seq[2](a3)."""
    return rot(seq[0], a1) @ rot(seq[1], a2) @ rot(seq[2], a3)


def deg(x):
    return x * math.pi / 180


def box_inertia(m, a, b, c):
    return m / 12 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])


def cylinder_inertia(m, r, L):
    j = m * (3 * r * r + L * L) / 12
    return np.diag([j, j, m * r * r / 2])


def combined(parts):
    """One body of parts (mass, centre, inertia about that centre, global
    axes): its mass, centre of mass and inertia tensor about it, by the
    parallel-axis rule J = sum J_i + m_i (|d_i|^2 I - d_i d_i^T)."""
    m = sum(p[0] for p in parts)
    c = sum(p[0] * np.asarray(p[1], float) for p in parts) / m
    J = np.zeros((3, 3))
    for mi, ci, Ji in parts:
        d = np.asarray(ci, float) - c
        J += Ji + mi * (d @ d * np.eye(3) - np.outer(d, d))
    return m, c, J


def tensor(jxx, jyy, jzz, jxy, jyz, jzx):
    return np.array([[jxx, jxy, jzx], [jxy, jyy, jyz], [jzx, jyz, jzz]])


# ---- model ------------------------------------------------------------------


class Model:
    def __init__(self):
        self.bodies = []   # (name, m, c, J)
        self.mounts = []   # (i, j, pi, pj, T, k, c, kr)
        self.loads = []    # (body, point, F, f(t), edges)
        self.gravity = np.zeros(3)

    def body(self, name, m, c, J):
        self.bodies.append((name, float(m), np.array(c, float), np.array(J, float)))
        return len(self.bodies) - 1

    def mount(self, i, j, p, k, T=None, c=(0, 0, 0), kr=(0, 0, 0), pj=None, centre=None):
        """Body i (None: ground) to body j at p (or p on i and pj on j).
        The spring acts at its elastic centre (default: halfway between the
        two points), joined to each body by a rigid arm."""
        T = np.eye(3) if T is None else np.array(T, float)
        p = np.array(p, float)
        pj = p if pj is None else np.array(pj, float)
        centre = (p + pj) / 2 if centre is None else np.array(centre, float)
        k = (k, k, k) if np.isscalar(k) else k
        kr = (kr, kr, kr) if np.isscalar(kr) else kr
        self.mounts.append((i, j, centre, centre, T, np.array(k, float), np.array(c, float), np.array(kr, float)))

    def link(self, i, j, pi, pj, k, c=0.0):
        """A spring k and damper c along the line from pi (on body i, None:
        ground) to pj (on body j): the mount above with stiffness only along
        that line, each end at its own point."""
        pi, pj = np.array(pi, float), np.array(pj, float)
        e = (pj - pi) / np.linalg.norm(pj - pi)
        # an orthonormal frame whose first axis is e
        a = np.array([1.0, 0, 0]) if abs(e[0]) < 0.9 else np.array([0, 1.0, 0])
        q = np.cross(e, a)
        q /= np.linalg.norm(q)
        T = np.column_stack([e, q, np.cross(e, q)])
        self.mounts.append((i, j, pi, pj, T, np.array([k, 0, 0], float), np.array([c, 0, 0], float), np.zeros(3)))

    def index(self, name):
        return [b[0] for b in self.bodies].index(name)

    @property
    def n(self):
        return 6 * len(self.bodies)

    def matrices(self):
        n = self.n
        M = np.zeros((n, n))
        K = np.zeros((n, n))
        C = np.zeros((n, n))
        for b, (_, m, _, J) in enumerate(self.bodies):
            M[6 * b:6 * b + 3, 6 * b:6 * b + 3] = m * np.eye(3)
            M[6 * b + 3:6 * b + 6, 6 * b + 3:6 * b + 6] = J
        for i, j, pi, pj, T, k, c, kr in self.mounts:
            D = np.zeros((3, n))
            Dr = np.zeros((3, n))
            D[:, 6 * j:6 * j + 6] = np.hstack([np.eye(3), -skew(pj - self.bodies[j][2])])
            Dr[:, 6 * j + 3:6 * j + 6] = np.eye(3)
            if i is not None:
                D[:, 6 * i:6 * i + 6] -= np.hstack([np.eye(3), -skew(pi - self.bodies[i][2])])
                Dr[:, 6 * i + 3:6 * i + 6] -= np.eye(3)
            K += D.T @ (T @ np.diag(k) @ T.T) @ D + Dr.T @ (T @ np.diag(kr) @ T.T) @ Dr
            C += D.T @ (T @ np.diag(c) @ T.T) @ D
        return M, K, C

    def load(self, body, point, F, f=lambda t: 1.0, edges=()):
        self.loads.append((body, np.array(point, float), np.array(F, float), f, tuple(edges)))

    def force(self, t, gravity=True):
        """Generalised force at t: G(r)^T F for every load, plus m g."""
        f = np.zeros(self.n)
        for b, p, F, fn, _ in self.loads:
            r = p - self.bodies[b][2]
            f[6 * b:6 * b + 3] += F * fn(t)
            f[6 * b + 3:6 * b + 6] += np.cross(r, F) * fn(t)
        if gravity:
            for b, (_, m, _, _) in enumerate(self.bodies):
                f[6 * b:6 * b + 3] += m * self.gravity
        return f

    def modes(self):
        """Frequencies (Hz, ascending), mass-normalised shapes, energy %."""
        M, K, _ = self.matrices()
        L = np.linalg.cholesky(M)
        Li = np.linalg.inv(L)
        w2, Y = np.linalg.eigh(Li @ K @ Li.T)
        phi = Li.T @ Y
        energy = 100 * phi * (M @ phi)
        w2 = np.where(w2 < 1e-10 * w2.max(), 0.0, w2)
        return np.sqrt(w2) / (2 * math.pi), phi, energy

    def static(self, t=0.0):
        _, K, _ = self.matrices()
        return np.linalg.solve(K, self.force(t))

    def transient(self, t_end, dt, initial_static):
        """The exact response at t = 0, dt, ..., t_end for loads constant
        between their edges (rect and step)."""
        M, K, C = self.matrices()
        edges = {e for ld in self.loads for e in ld[4]}
        return exact_response(M, K, C, self.force, edges, t_end, dt, initial_static)


def exact_response(M, K, C, force, edges, t_end, dt, initial_static):
    """q at t = 0, dt, ..., t_end of M q'' + C q' + K q = force(t), force
    constant between the edges: x = (q, q') follows x' = A x + b exactly,
    x(t + tau) = exp(A tau) (x + A^-1 b) - A^-1 b, with exp(A tau) from the
    eigenvectors of A.  From rest at q = 0, or at K q = force(0)."""
    n = len(M)
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ C]])
    lam, V = np.linalg.eig(A)
    Vi = np.linalg.inv(V)
    Ai = np.linalg.inv(A)
    x = np.zeros(2 * n)
    if initial_static:
        x[:n] = np.linalg.solve(K, force(0.0))
    steps = int(round(t_end / dt))
    times = [k * dt for k in range(steps + 1)]
    edges = sorted(e for e in edges if 0 < e < t_end)
    out = [x[:n].copy()]
    t = 0.0
    for tk in times[1:]:
        for s in [e for e in edges if t < e < tk] + [tk]:
            p = Ai @ np.concatenate([np.zeros(n), Mi @ force(0.5 * (t + s))])
            x = (V @ (np.exp(lam * (s - t)) * (Vi @ (x + p)))).real - p
            t = s
        out.append(x[:n].copy())
    return np.array(times), np.array(out)


def rect(start, width):
    return (lambda t: 1.0 if start <= t < start + width else 0.0), (start, start + width)


def chain_roots(m1, m2, k1, k2):
    """w^2 of ground -k1- m1 -k2- m2: m1 m2 w^4 - (m1 k2 + m2 (k1 + k2)) w^2 + k1 k2 = 0."""
    a, b, c = m1 * m2, -(m1 * k2 + m2 * (k1 + k2)), k1 * k2
    d = math.sqrt(b * b - 4 * a * c)
    return (-b - d) / (2 * a), (-b + d) / (2 * a)


def hz(w2):
    return math.sqrt(w2) / (2 * math.pi)


def two_mass_chain(r, lower, upper, m1, m2, k1, k2, equation):
    """ground -k1- lower (m1) -k2- upper (m2), vertical: the two modes (all
    their energy in the two z), no zero mode, and the static sag m g / k."""
    w1, w2 = chain_roots(m1, m2, k1, k2)
    r.comment("closed form: " + equation)
    vertical_modes(r, (hz(w1), hz(w2)), (lower + ".z", upper + ".z"))
    r.add("zero", 0)
    r.comment("closed form: %s sinks (m1 + m2) g / k1, %s that plus m2 g / k2" % (lower, upper))
    r.add("static", lower, "z", -(m1 + m2) * G0 / k1, 1e-9)
    r.add("static", upper, "z", -(m1 + m2) * G0 / k1 - m2 * G0 / k2, 1e-9)


def vertical_modes(r, freqs, dofs):
    """Frequencies (Hz) that must be among the modes, each with all its
    kinetic energy in the DOFs named."""
    for f in freqs:
        r.add("mode", f, 1e-9)
    for f in freqs:
        r.add("energy", f, 99.999, *dofs)


# ---- the .ref files -----------------------------------------------------------


class Ref:
    def __init__(self, name, about):
        self.name = name
        self.lines = ["# %s.ref -- written by tests/models/reference.py; edit that, not this." % name,
                      "# " + about, "model %s.mrb" % name]

    def comment(self, text):
        self.lines.append("# " + text)

    def add(self, *words):
        self.lines.append(" ".join(w if isinstance(w, str) else "%.12g" % w for w in words))

    def text(self):
        return "\n".join(self.lines) + "\n"


# ---- the models ---------------------------------------------------------------


def prism():
    a, b, h, phi, rho = 0.6, 0.4, 0.25, deg(75), 7850
    kz, cz, tilt = 500e3, 500.0, deg(15)
    E = np.array([[a, b * math.cos(phi), 0], [0, b * math.sin(phi), 0], [0, 0, h]])
    m = rho * abs(np.linalg.det(E))
    S = m / 12 * E @ E.T
    J = np.trace(S) * np.eye(3) - S
    c = E @ np.array([0.5, 0.5, 0.5])
    mdl = Model()
    mdl.gravity = np.array([0, 0, -G0])
    p = mdl.body("prism", m, c, J)
    corners = [(0, 0), (1, 0), (1, 1), (0, 1)]
    for (i, j), t in zip(corners, (tilt, -tilt, -tilt, tilt)):
        pt = E @ np.array([i, j, 0])
        mdl.mount(None, p, pt, (0.4 * kz, 0.4 * kz, kz), euler("xyz", 0, t, 0), c=(0.4 * cz, 0.4 * cz, cz))
    f, rect_ = rect(0.010, 0.005)
    mdl.load(p, E @ np.array([1, 1, 1]), (0, 0, -5e3), f, rect_)

    r = Ref("prism", "the reference model: hand check of doc/theory.md, and the full 6 x 6 by numpy")
    P, R = 0.4 * kz, kz
    kzz = 4 * (P * math.sin(tilt) ** 2 + R * math.cos(tilt) ** 2)
    kxx = P * math.cos(tilt) ** 2 + R * math.sin(tilt) ** 2
    kgam = sum(P * (x - c[0]) ** 2 + kxx * (y - c[1]) ** 2
               for x, y, _ in (E @ np.array([i, j, 0]) for i, j in corners))
    r.comment("closed form: vertical mode sqrt(4 (P sin^2 15 + R cos^2 15) / m) / 2 pi")
    r.add("mode", hz(kzz / m), 1e-9)
    r.add("energy", hz(kzz / m), 99.999, "prism.z")
    r.comment("closed form: yaw mode sqrt(sum (kyy rx^2 + kxx ry^2) / Jzz) / 2 pi")
    r.add("mode", hz(kgam / J[2, 2]), 1e-9)
    r.add("energy", hz(kgam / J[2, 2]), 99.999, "prism.gamma")
    r.comment("closed form: static sag m g / sum kzz, no other motion")
    r.add("static", "prism", "z", -m * G0 / kzz, 1e-9)
    for d in ("x", "y", "alpha", "beta", "gamma"):
        r.add("static", "prism", d, 0.0, 1e-12)
    r.add("zero", 0)
    fr, _, _ = mdl.modes()
    r.comment("second method (numpy 6 x 6): the four coupled modes")
    for k in (0, 1, 4, 5):
        r.add("mode", fr[k], 1e-9)
    t, q = mdl.transient(0.5, 0.001, True)
    r.comment("second method: the damped transient, exact exponential of the first-order system at the output times")
    for d in ("z", "alpha", "beta"):
        i = DOF.index(d)
        r.add("peak", "prism", d, np.abs(q[:, i]).max(), TRANSIENT_TOL)
    k = int(np.argmax(np.abs(q[:, 2])))
    r.add("at", t[k], "prism", "z", q[k, 2], TRANSIENT_TOL)
    return r


def bar():
    m, rg, l1, l2, k1, k2 = 1000.0, 0.9, 1.0, 1.5, 18e3, 22e3
    kh, kroll = 200e3, 50e3
    Jyy = m * rg * rg
    r = Ref("bar", "bounce and pitch of a bar on two springs (compare S. S. Rao, Mechanical Vibrations)")
    a, b, c = m * Jyy, -(m * (k1 * l1 ** 2 + k2 * l2 ** 2) + Jyy * (k1 + k2)), \
        (k1 + k2) * (k1 * l1 ** 2 + k2 * l2 ** 2) - (k2 * l2 - k1 * l1) ** 2
    d = math.sqrt(b * b - 4 * a * c)
    w1, w2 = (-b - d) / (2 * a), (-b + d) / (2 * a)
    r.comment("closed form: det [k1+k2 - m w^2, k2 l2 - k1 l1; k2 l2 - k1 l1, k1 l1^2 + k2 l2^2 - m r^2 w^2] = 0")
    r.comment("omega = %.6f and %.6f rad/s" % (math.sqrt(w1), math.sqrt(w2)))
    vertical_modes(r, (hz(w1), hz(w2)), ("car.z", "car.beta"))
    r.add("zero", 0)
    Kzz, Kzb, Kbb = k1 + k2, k2 * l2 - k1 * l1, k1 * l1 ** 2 + k2 * l2 ** 2
    det = Kzz * Kbb - Kzb ** 2
    r.comment("closed form: static [z, beta] = K^-1 (-m g, 0) of the same 2 x 2 stiffness")
    r.add("static", "car", "z", -m * G0 * Kbb / det, 1e-9)
    r.add("static", "car", "beta", m * G0 * Kzb / det, 1e-9)
    r.add("static", "car", "x", 0.0, 1e-12)
    # transient: step of -736 N at x = -0.3 from the static equilibrium; modal
    # superposition of the 2 x 2 system: q(t) = sum phi phi^T f (1 - cos w (t - t0)) / w^2
    Mz = np.diag([m, Jyy])
    Kz = np.array([[Kzz, Kzb], [Kzb, Kbb]])
    F, xp, t0 = -736.0, -0.3, 0.1
    fz = np.array([F, -xp * F])        # the moment about Y of a vertical force at x: (r x F)_y = -x F
    L = np.linalg.cholesky(Mz)
    Li = np.linalg.inv(L)
    lam, Y = np.linalg.eigh(Li @ Kz @ Li.T)
    phi = Li.T @ Y
    q0 = np.linalg.solve(Kz, np.array([-m * G0, 0.0]))
    t = np.arange(2001) * 0.002
    q = np.array([q0 + sum(phi[:, j] * (phi[:, j] @ fz) * (1 - math.cos(math.sqrt(lam[j]) * (tt - t0))) / lam[j]
                           for j in range(2)) if tt >= t0 else q0 for tt in t])
    r.comment("modal superposition of the 2 x 2 system: a 736 N step 0.3 m behind the centre of mass at 0.1 s")
    r.add("peak", "car", "z", np.abs(q[:, 0]).max(), TRANSIENT_TOL)
    r.add("peak", "car", "beta", np.abs(q[:, 1]).max(), TRANSIENT_TOL)
    for tt in (0.5, 1.0, 2.0):
        k = int(round(tt / 0.002))
        r.add("at", t[k], "car", "z", q[k, 0], TRANSIENT_TOL)
    return r


def quartercar():
    ms, mu, ks, cs, kt = 250.0, 35.0, 16e3, 1e3, 160e3
    r = Ref("quartercar", "sprung and unsprung mass on suspension and tyre")
    two_mass_chain(r, "wheel", "sprung", mu, ms, kt, ks, "ms mu w^4 - (ms (ks + kt) + mu ks) w^2 + ks kt = 0")
    r.add("static", "sprung", "x", 0.0, 1e-12)
    # the transient of the 2-DOF (zu, zs) system with the damper, under gravity
    # and a 1 kN push on the body from 0.1 to 0.2 s
    M = np.diag([mu, ms])
    K = np.array([[ks + kt, -ks], [-ks, ks]])
    C = np.array([[cs, -cs], [-cs, cs]])
    f, edges = rect(0.1, 0.1)
    t, q = exact_response(M, K, C, lambda t: -G0 * np.array([mu, ms]) + np.array([0, -1e3]) * f(t), edges,
                          1.5, 0.001, True)
    r.comment("exact solution of the damped 2-DOF first-order system (numpy eig), 1 kN on the body from 0.1 to 0.2 s")
    r.add("peak", "sprung", "z", np.abs(q[:, 1]).max(), TRANSIENT_TOL)
    r.add("peak", "wheel", "z", np.abs(q[:, 0]).max(), TRANSIENT_TOL)
    for tt in (0.15, 0.3, 0.6):
        k = int(round(tt / 0.001))
        r.add("at", t[k], "sprung", "z", q[k, 1], TRANSIENT_TOL)
        r.add("at", t[k], "wheel", "z", q[k, 0], TRANSIENT_TOL)
    return r


def halfcar():
    mb, Jb, a, b = 600.0, 1000.0, 1.2, 1.5
    kf, kr, mf, mr, kt = 20e3, 22e3, 45.0, 40.0, 180e3
    r = Ref("halfcar", "bounce, pitch and wheel hop of a half car")
    # the 4 x 4 vertical-plane problem, q = (z, beta, zf, zr); a body point at x rises by z - beta x
    K = np.array([[kf + kr, kr * b - kf * a, -kf, -kr],
                  [kr * b - kf * a, kf * a * a + kr * b * b, kf * a, -kr * b],
                  [-kf, kf * a, kf + kt, 0],
                  [-kr, -kr * b, 0, kr + kt]])
    M = np.diag([mb, Jb, mf, mr])
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)
    r.comment("the 4 x 4 eigenproblem det(K - w^2 M) = 0 of (z, beta, zf, zr), numpy")
    vertical_modes(r, [hz(x) for x in w2], ("car.z", "car.beta", "front.z", "rear.z"))
    r.add("zero", 0)
    q = np.linalg.solve(K, -G0 * np.array([mb, 0, mf, mr]))
    r.comment("static: the same K, q = K^-1 (-g) (mb, 0, mf, mr)")
    for (body, d), v in zip((("car", "z"), ("car", "beta"), ("front", "z"), ("rear", "z")), q):
        r.add("static", body, d, v, 1e-9)
    return r


def twostage():
    k1, k2 = 300e3, 600e3
    M1 = 7850 * 1.6 * 1.0 * 0.1
    M2 = 300.0
    r = Ref("twostage", "machine on a raft on a foundation, two-stage isolation")
    K1, K2 = 4 * k2, 4 * k1
    two_mass_chain(r, "raft", "machine", M1, M2, K1, K2,
                   "M1 M2 w^4 - (M1 K2 + M2 (K1 + K2)) w^2 + K1 K2 = 0, M1 raft, M2 machine, K1 = 4 k2, K2 = 4 k1")
    r.add("static", "machine", "beta", 0.0, 1e-12)
    r.add("static", "raft", "alpha", 0.0, 1e-12)
    return r


def chain(n):
    """models/chain2.mrb and chain8.mrb: n blocks 0.5 m apart along X, the
    walls at the end blocks' centres, each inner coupling from centre to
    centre (its elastic centre halfway between them)."""
    m, k, kr, J = 20.0, (100e3, 40e3, 70e3), (30e3, 50e3, 70e3), (0.25, 0.35, 0.45)
    s = 0.5
    mdl = Model()
    mdl.gravity = np.array([0, 0, -G0])
    for i in range(1, n + 1):
        mdl.body("b%d" % i, m, (s * i, 0, 0), np.diag(J))
    mdl.mount(None, 0, (s, 0, 0), k, kr=kr)
    for i in range(1, n):
        mdl.mount(i - 1, i, (s * i, 0, 0), k, kr=kr, pj=(s * (i + 1), 0, 0))
    mdl.mount(None, n - 1, (s * n, 0, 0), k, kr=kr)
    r = Ref("chain%d" % n, "uniform chain of %d masses fixed at both ends" % n)
    r.comment("closed form: omega_j = 2 sqrt(k/m) sin(j pi / (2 (n + 1))) along X and in roll, which nothing couples")
    for d, kk, mm in (("x", k[0], m), ("alpha", kr[0], J[0])):
        r.comment("%s: k = %g, m = %g" % (d, kk, mm))
        for j in range(1, n + 1):
            r.add("mode", 2 * math.sqrt(kk / mm) * math.sin(j * math.pi / (2 * (n + 1))) / (2 * math.pi), 1e-9)
    f, _, _ = mdl.modes()
    r.comment("second method (numpy, the couplings' elastic centres halfway): all %d frequencies" % (6 * n))
    for x in f:
        r.add("mode", x, 1e-9)
    r.add("zero", 0)
    q = mdl.static()
    r.comment("second method: the static deflection under gravity, K q = m g")
    for i in range(n):
        r.add("static", "b%d" % (i + 1), "z", q[6 * i + 2], 1e-9)
        beta = q[6 * i + 4]
        # zero by symmetry in the middle of an even chain: then an absolute tolerance
        r.add("static", "b%d" % (i + 1), "beta", *((beta, 1e-9) if abs(beta) > 1e-12 else (0.0, 1e-12)))
    if n == 2:
        r.comment("the same model with k four times stiffer (a -D override): the X frequencies double")
        r.add("model", "chain2.mrb")
        r.add("define", "k", "(400, 160, 280) kN/m")
        for j in range(1, n + 1):
            r.add("mode", 2 * math.sqrt(4 * k[0] / m) * math.sin(j * math.pi / (2 * (n + 1))) / (2 * math.pi), 1e-9)
        mdl.mounts = [mt[:5] + (4 * mt[5],) + mt[6:] for mt in mdl.mounts]
        q = mdl.static()
        r.add("static", "b1", "z", q[2], 1e-9)
    return r


def fixed_chain_hz(kk, mm, n, j):
    return 2 * math.sqrt(kk / mm) * math.sin(j * math.pi / (2 * (n + 1))) / (2 * math.pi)


def train():
    """models/chain.mrb: closed forms along the chain and in roll, and the
    buff by modal superposition of the N axial modes."""
    L, m, k, kr = 1.5, 250.0, 400e3, 20e3
    jx = box_inertia(m, 1.2, 0.8, 0.6)[0, 0]
    r = Ref("chain", "a chain of N wagons on supports, joined by couplers")
    for N in (200, 2000):
        if N != 200:
            r.lines.append("")
            r.comment("the same chain ten times longer: 12 000 DOFs, above the dense limit, the sparse eigensolver")
            r.add("model", "chain.mrb")
            r.add("define", "N", "%d" % N)
        r.comment("closed form: omega_j = 2 sqrt(k/m) sin(j pi / (2 (N + 1))), N = %d" % N)
        r.comment("x: k = 400 kN/m, m = 250 kg")
        for j in range(1, 9):
            r.add("mode", fixed_chain_hz(k, m, N, j), 1e-9)
        r.comment("alpha: kr = 20 kN*m/rad, Jalpha = %.12g kg*m^2 (box 1.2 x 0.8 x 0.6 m of 250 kg)" % jx)
        for j in range(1, 11):
            r.add("mode", fixed_chain_hz(kr, jx, N, j), 1e-9)
        r.add("zero", 0)
        if N != 200:
            break
        r.comment("closed form: the axial chain under the 20 kN, 50 ms buff at car[1], by modal superposition of")
        r.comment("all N axial modes, phi_j(i) = sqrt(2 / (m (N + 1))) sin(i j pi / (N + 1)), undamped")
        F, td = 20e3, 0.05
        j = np.arange(1, N + 1)
        w = 2 * math.sqrt(k / m) * np.sin(j * math.pi / (2 * (N + 1)))
        phi1 = math.sqrt(2 / (m * (N + 1))) * np.sin(j * math.pi / (N + 1))

        def x1(t):
            u = 1 - np.cos(w * t)
            if t > td:
                u -= 1 - np.cos(w * (t - td))
            return float(np.sum(phi1 * phi1 * F / (w * w) * u))
        ts = np.arange(0, 400 + 1) * 0.005
        r.add("peak", "car[1]", "x", max(abs(x1(t)) for t in ts), 1e-5)
        for t in (0.025, 0.05, 0.1, 0.5, 1.0):
            r.add("at", "%g" % t, "car[1]", "x", x1(t), 1e-5)
        r.comment("no force across the chain: the other coordinates stay at rest")
        r.add("peak", "car[1]", "y", 0.0, 1e-12)
        r.add("peak", "car[100]", "gamma", 0.0, 1e-12)
    return r


def grid():
    """models/grid.mrb: NX x NY blocks, each joined to its four neighbours
    (the edges to the ground) by mounts from centre to centre."""
    NX, NY, s, m, k, kr = 12, 9, 0.5, 40.0, 60e3, 2e3
    J = box_inertia(m, 0.4, 0.4, 0.3)
    mdl = Model()
    idx = {}
    for i in range(1, NX + 1):
        for j in range(1, NY + 1):
            idx[i, j] = mdl.body("c[%d,%d]" % (i, j), m, (s * i, s * j, 0), J)
    for i in range(1, NX + 1):
        for j in range(1, NY + 1):
            mdl.mount(None if i == 1 else idx[i - 1, j], idx[i, j], (s * (i - 1), s * j, 0), k, kr=kr, pj=(s * i, s * j, 0))
            mdl.mount(None if j == 1 else idx[i, j - 1], idx[i, j], (s * i, s * (j - 1), 0), k, kr=kr, pj=(s * i, s * j, 0))
    for j in range(1, NY + 1):
        mdl.mount(None, idx[NX, j], (s * (NX + 1), s * j, 0), k, kr=kr, pj=(s * NX, s * j, 0))
    for i in range(1, NX + 1):
        mdl.mount(None, idx[i, NY], (s * i, s * (NY + 1), 0), k, kr=kr, pj=(s * i, s * NY, 0))
    f, _, _ = mdl.modes()
    r = Ref("grid", "a 12 x 9 grid of blocks joined to their neighbours, the edges to the ground")
    r.comment("second method (numpy, %d DOFs, each mount's elastic centre halfway): the 30 lowest frequencies" % mdl.n)
    for x in f[:30]:
        r.add("mode", x, 1e-9)
    r.add("zero", 0)
    return r


def freefree():
    mdl = Model()
    frame_m = 7850 * 1.2 * 0.8 * 0.15
    fr = mdl.body("frame", frame_m, (0.6, 0.4, 0.075), box_inertia(frame_m, 1.2, 0.8, 0.15))
    Tm = euler("xyz", 0, deg(90), 0)
    mo = mdl.body("motor", 90, (0.35, 0.4, 0.35), Tm @ cylinder_inertia(90, 0.15, 0.45) @ Tm.T)
    Tg = euler("zyx", deg(20), deg(10), deg(-5))
    Jg = tensor(1.8, 2.4, 2.1, 0.15, -0.2, 0.1)
    gb = mdl.body("gearbox", 60, (0.85, 0.4, 0.35), Tg @ Jg @ Tg.T)
    kfoot, lean = 200e3, deg(30)
    for x, y, a in ((0.2, 0.28, -lean), (0.5, 0.28, -lean), (0.2, 0.52, lean), (0.5, 0.52, lean)):
        mdl.mount(fr, mo, (x, y, 0.175), (0.5 * kfoot, 0.5 * kfoot, kfoot), euler("xyz", a, 0, 0))
    mdl.mount(fr, gb, (0.8, 0.25, 0.175), (100e3, 150e3, 400e3), euler("xyz", deg(-20), 0, 0))
    mdl.mount(fr, gb, (0.9, 0.55, 0.175), (100e3, 150e3, 400e3), euler("xyz", deg(20), 0, 0))
    mdl.mount(mo, gb, (0.65, 0.4, 0.35), (400e3, 100e3, 100e3), kr=(1.5e3, 3e3, 3e3))
    f, _, _ = mdl.modes()
    r = Ref("freefree", "a free-free assembly of three bodies")
    r.add("zero", 6)
    r.comment("second method: M and K from D^T k D in numpy, eigh: the twelve elastic frequencies")
    for x in f[6:]:
        r.add("mode", x, 1e-9)
    return r


def engine_model():
    """engine.mrb's powertrain on its four mounts: the model and J."""
    J = tensor(11.5, 7.0, 10.0, -0.6, 0.8, -1.6)
    mdl = Model()
    mdl.gravity = np.array([0, 0, -G0])
    e = mdl.body("engine", 175.0, (0, 0, 0), J)
    mdl.mount(None, e, (-0.02, -0.42, 0.15), (90e3, 110e3, 300e3), euler("xyz", deg(-15), 0, 0))
    mdl.mount(None, e, (0.02, 0.40, 0.07), (80e3, 100e3, 260e3), euler("xyz", deg(15), 0, 0))
    mdl.mount(None, e, (0.32, 0, -0.10), (60e3, 60e3, 250e3), euler("yxz", deg(-45), 0, 0))
    mdl.mount(None, e, (-0.30, 0, -0.12), (60e3, 60e3, 250e3), euler("yxz", deg(45), 0, 0))
    return mdl, J


def engine():
    mdl, J = engine_model()
    f, phi, energy = mdl.modes()
    r = Ref("engine", "a transverse powertrain on four inclined mounts, and its torque-roll axis")
    r.comment("second method (numpy 6 x 6, K = sum of G^T k G): the six frequencies")
    for x in f:
        r.add("mode", x, 1e-9)
    r.add("zero", 0)
    crank = np.array([0.0, 1.0, 0.0])
    tra = np.linalg.solve(J, crank)
    tra /= np.linalg.norm(tra)
    r.comment("the torque-roll axis J^-1 e / |J^-1 e| for the crankshaft e = (0, 1, 0); tolerance: angle in rad")
    r.add("tra", "engine", tra[0], tra[1], tra[2], 1e-9)
    ang = [math.acos(min(1.0, abs(phi[3:, k] @ tra) / np.linalg.norm(phi[3:, k]))) for k in range(6)]
    k = int(np.argmin(ang))
    r.comment("the mode closest to the TRA: the angle (deg) of its rotation axis, from numpy's eigenvectors")
    r.add("roll", f[k], math.degrees(ang[k]), 1e-6)
    k2 = int(np.argmax(ang))
    r.add("roll", f[k2], math.degrees(ang[k2]), 1e-6)
    q = mdl.static()
    r.comment("second method: static deflection under gravity, K q = m g")
    for i, d in enumerate(DOF):
        r.add("static", "engine", d, q[i], 1e-8)
    return r


def engine_design():
    """engine_design.mrb's starting design is engine.mrb's: its six frequencies."""
    f, _, _ = engine_model()[0].modes()
    r = Ref("engine_design", "the starting design of the mount optimisation (engine.mrb's)")
    r.comment("second method (numpy 6 x 6, K = sum of G^T k G): the six frequencies")
    for x in f:
        r.add("mode", x, 1e-9)
    r.add("zero", 0)
    return r


def genset():
    # the two parts, each about its own centre in global axes
    me, ce = 620.0, np.array([0.5, 0.0, 0.45])
    Je = box_inertia(me, 1.0, 0.7, 0.8)
    ma, r, L = 380.0, 0.28, 0.65
    Ry = rot("y", deg(90))                      # the cylinder's axis (z) along X
    ca = np.array([1.0, 0.0, 0.4]) + Ry @ np.array([0.0, 0.0, L / 2])
    Ja = Ry @ cylinder_inertia(ma, r, L) @ Ry.T
    # ONE body: the combined mass, centre and inertia (parallel-axis rule)
    m, c, J = combined([(me, ce, Je), (ma, ca, Ja)])
    mdl = Model()
    mdl.gravity = np.array([0, 0, -G0])
    b = mdl.body("set", m, c, J)
    for s in (-1, 1):
        mdl.mount(None, b, (0.1, s * 0.35, 0.05), (250e3, 250e3, 600e3))
        mdl.mount(None, b, (1.45, s * 0.3, 0.12), (180e3, 180e3, 450e3))
    mdl.link(None, b, (0.5, 0.75, 0.85), (0.5, 0.35, 0.85), 400e3)
    f, phi, energy = mdl.modes()
    rf = Ref("genset", "engine and alternator joined by a rigid joint, against one body of their combined properties")
    rf.comment("second method: one rigid body (numpy 6 x 6, parallel-axis rule), no joint: the six frequencies")
    for x in f:
        rf.add("mode", x, 1e-9)
    rf.add("zero", 0)
    q = mdl.static()
    rf.comment("second method: static deflection under gravity of each part's centre, u + theta x (c_part - c)")
    for name, cp in (("engine", ce), ("alternator", ca)):
        u = q[:3] + np.cross(q[3:6], cp - c)
        for i, d in enumerate(DOF[:3]):
            rf.add("static", name, d, u[i], 1e-8)
        for i, d in enumerate(DOF[3:]):
            rf.add("static", name, d, q[3 + i], 1e-8)
    return rf


def pivot():
    # the hinged base: one rotation theta about the hinge line (the Y axis)
    mp = 0.6 * 0.4 * 0.02 * 7850
    parts = [  # (mass, centre, J_yy about its own centre)
        (mp, np.array([0.3, 0.0, 0.01]), mp * (0.6 ** 2 + 0.02 ** 2) / 12),
        (45.0, np.array([0.35, 0.0, 0.18]), 0.5),
    ]
    J = sum(jyy + m * (c[0] ** 2 + c[2] ** 2) for m, c, jyy in parts)
    k = 80e3 * 0.6 ** 2 + 20e3 * 0.35 ** 2       # spring and belt, by their lever arms about the hinge
    r = Ref("pivot", "a hinged motor base: the one-DOF closed form about the hinge line")
    r.comment("closed form: w^2 = (k_s 0.6^2 + k_b 0.35^2) / (sum J_yy,i + m_i (x_i^2 + z_i^2))")
    r.add("mode", hz(k / J), 1e-10)
    r.add("zero", 0)
    theta = G0 * sum(m * c[0] for m, c, jyy in parts) / k
    m = sum(p[0] for p in parts)
    c = sum(p[0] * p[1] for p in parts) / m
    r.comment("closed form: theta = g sum m_i x_i / k; the centre moves by theta Y x c")
    r.add("static", "base", "beta", theta, 1e-10)
    r.add("static", "base", "x", theta * c[2], 1e-10)
    r.add("static", "base", "z", -theta * c[0], 1e-10)
    r.add("static", "base", "y", 0.0, 1e-12)
    return r


def cabinet():
    # the parts, each about its own centre in global axes
    mf = 0.6 * 0.5 * 1.2 * 600
    parts = [
        (mf, np.array([0.3, 0.25, 0.6]), box_inertia(mf, 0.6, 0.5, 1.2)),
        (60.0, np.array([0.3, 0.25, 0.5]), np.diag([4.0, 4.0, 1.5])),
        (15.0, np.array([0.3, 0.1, 0.15]), np.zeros((3, 3))),
    ]
    m, c, J = combined(parts)
    mdl = Model()
    mdl.gravity = np.array([0, 0, -G0])
    b = mdl.body("cab", m, c, J)
    for i in (0, 1):
        for j in (0, 1):
            mdl.mount(None, b, (0.6 * i, 0.5 * j, 0.0), (120e3, 120e3, 200e3))
    f, phi, energy = mdl.modes()
    r = Ref("cabinet", "an electronics cabinet of three parts on four isolators, as one combined body")
    r.comment("second method: one body of the parts' sums (parallel-axis rule), numpy 6 x 6: the six frequencies")
    for x in f:
        r.add("mode", x, 1e-9)
    r.add("zero", 0)
    q = mdl.static()
    r.comment("second method: the static sag under gravity, K q = m g")
    for i, d in enumerate(DOF):
        r.add("static", "cab", d, q[i], 1e-8)
    # the random profile along z: the 6 x 6 complex response to a unit base
    # acceleration, (K (1 + 0.15 i) - w^2 M) X = M R (relative, per m/s^2
    # of base acceleration: X = -(T - R) / w^2), and the RMS of each output
    # by Simpson's rule in ln f with 400000 intervals
    M, K, _ = mdl.matrices()
    A = K * (1 + 0.15j)
    R = np.zeros(6)
    R[2] = 1
    top = np.array([0.6, 0.5, 1.2]) - c
    iso = np.array([0.0, 0.0, 0.0]) - c
    bf = np.array([20.0, 80.0, 350.0, 2000.0])
    bs = np.array([0.01, 0.04, 0.04, 0.007]) * 9.80665 ** 2
    u = np.linspace(math.log(20.0), math.log(2000.0), 400001)
    f = np.exp(u)
    S = np.exp(np.interp(u, np.log(bf), np.log(bs)))
    outs = {"cab.z''": [], "top.z''": [], "top.z relative": [], "iso[0,0].FR": [], "ground.Fz": []}
    for fk in f:
        w = 2 * math.pi * fk
        X = np.linalg.solve(A - w * w * M, -M @ R)        # relative motion per unit base acceleration
        a_abs = -w * w * X + R                            # absolute acceleration
        def point(v, r):
            return v[0:3] + np.cross(v[3:6], r)
        d_iso = point(X, iso)
        outs["cab.z''"].append(a_abs[2])
        outs["top.z''"].append(point(a_abs, top)[2])
        outs["top.z relative"].append(point(X, top)[2])
        outs["iso[0,0].FR"].append(200e3 * (1 + 0.15j) * d_iso[2])
        outs["ground.Fz"].append(-(K * (1 + 0.15j) @ X)[2])
    h = u[1] - u[0]
    wgt = np.ones_like(u)
    wgt[1:-1:2] = 4
    wgt[2:-1:2] = 2
    r.comment("second method: the random profile along z by a 6 x 6 complex solve at 400001 frequencies "
              "(Simpson in ln f): RMS of each output")
    for lab, H in outs.items():
        H = np.array(H)
        rms = math.sqrt(h / 3 * np.sum(wgt * np.abs(H) ** 2 * S * f))
        r.add("random", lab, rms, 1e-5)
    return r


def shockmount():
    m = 45.0
    c = np.array([0.25, 0.2, 0.15])
    mdl = Model()
    b = mdl.body("box", m, c, box_inertia(m, 0.5, 0.4, 0.3))
    for i in (0, 1):
        for j in (0, 1):
            mdl.mount(None, b, (0.5 * i, 0.4 * j, 0.0), (60e3, 60e3, 150e3))
    f, phi, energy = mdl.modes()
    r = Ref("shockmount", "an equipment box on four shock isolators")
    r.comment("second method: numpy 6 x 6, the six frequencies")
    for x in f:
        r.add("mode", x, 1e-9)
    r.add("zero", 0)
    # the response spectrum analysis, CQC, every mode damped by half the
    # isolators' loss factor 0.2, the inputs along z and y combined by SRSS
    M, K, _ = mdl.matrices()
    gn = 9.80665
    def spec(fr, pts):
        fs = np.array([p[0] for p in pts])
        a = np.array([p[1] for p in pts]) * gn
        if fr <= fs[0]:
            return a[0]
        if fr >= fs[-1]:
            return a[-1]
        return math.exp(np.interp(math.log(fr), np.log(fs), np.log(a)))
    inputs = {2: [(2, 4), (40, 60), (1000, 60)], 1: [(2, 2), (40, 30), (1000, 30)]}
    w = 2 * math.pi * f
    zeta = np.full(6, 0.1)
    def rho(i, j):
        rr = w[j] / w[i]
        zi, zj = zeta[i], zeta[j]
        return 8 * math.sqrt(zi * zj) * (zi + rr * zj) * rr ** 1.5 / (
            (1 - rr * rr) ** 2 + 4 * zi * zj * rr * (1 + rr * rr) + 4 * (zi * zi + zj * zj) * rr * rr)
    corner = np.array([0.5, 0.4, 0.3]) - c
    iso = np.array([0.0, 0.0, 0.0]) - c
    def point(u, rr):
        return u[0:3] + np.cross(u[3:6], rr)
    outs = {"corner.z": lambda u, w2: point(u, corner)[2], "corner.y": lambda u, w2: point(u, corner)[1],
            "corner.z''": lambda u, w2: w2 * point(u, corner)[2], "box.alpha": lambda u, w2: u[3],
            "iso[0,0].dR": lambda u, w2: point(u, iso)[2], "iso[0,0].FR": lambda u, w2: 150e3 * point(u, iso)[2]}
    peaks = {k: 0.0 for k in outs}
    for d, pts in inputs.items():
        R = np.zeros(6)
        R[d] = 1
        gam = phi.T @ M @ R
        for k, fn in outs.items():
            rj = np.array([fn(gam[j] * spec(f[j], pts) / w[j] ** 2 * phi[:, j], w[j] ** 2) for j in range(6)])
            v = sum(rj[i] * rj[j] * (1 if i == j else rho(i, j)) for i in range(6) for j in range(6))
            peaks[k] += v
    r.comment("second method: the spectrum analysis by CQC (Der Kiureghian's rho, zeta 0.1), SRSS over y and z")
    for k in outs:
        r.add("spectrum", k, math.sqrt(peaks[k]), 1e-9)
    # the input spectrum of the sawtooth: 20 gn from 2 ms rising for 11 ms,
    # falling in 1 ms; a base-driven SDOF (Q = 10) integrated exactly for the
    # piecewise-linear pulse (expm of the augmented 4 x 4), its peak on a
    # 0.002 ms grid (a tenth of mrb's output step)
    from scipy.linalg import expm
    A0 = 20 * gn
    def pulse(t):
        if t < 0.002 or t >= 0.014:
            return 0.0
        return A0 * (t - 0.002) / 0.011 if t < 0.013 else A0 * (1 - (t - 0.013) / 0.001)
    r.comment("second method: the sawtooth's input spectrum (maximax, Q = 10) by an exact SDOF integration")
    for k in (12, 36, 60, 84, 100):
        fr = 2 * 500 ** (k / 108)
        wn = 2 * math.pi * fr
        z = 0.05
        dt = 2e-6
        Mx = np.zeros((4, 4))
        Mx[0, 1] = 1
        Mx[1, 0] = -wn * wn
        Mx[1, 1] = -2 * z * wn
        Mx[1, 2] = -1
        Mx[2, 3] = 1
        P = expm(Mx * dt)
        st = np.zeros(4)
        best = 0.0
        nsteps = int(round(max(0.014 + 3.0 / fr, 0.05) / dt))
        prev = pulse(0.0)
        for i in range(1, nsteps + 1):
            cur = pulse(i * dt)
            st[2] = prev
            st[3] = (cur - prev) / dt
            st = P @ st
            prev = cur
            best = max(best, abs(2 * z * wn * st[1] + wn * wn * st[0]))
        # mrb's peak is over its 0.02 ms samples: at most (pi f dt)^2 / 2,
        # 8e-4 at 631 Hz, below the continuous one
        r.add("srs", "base.z''", "%.12g" % fr, best, 1e-3)
    return r


MODELS = [prism, engine, engine_design, bar, quartercar, halfcar, twostage, lambda: chain(2), lambda: chain(8), freefree, train, grid,
          genset, pivot, cabinet, shockmount]


def selftest():
    """The second methods against closed forms before they are trusted: an
    SDOF rectangular pulse (doc/theory.md), and a box on four corner mounts
    (vertical mode sqrt(4 kz / m) / 2 pi, static sag m g / (4 kz))."""
    m, k, F, td = 2.0, 800.0, 5.0, 0.3
    w = math.sqrt(k / m)
    f, edges = rect(0.0, td)
    t, q = exact_response(np.eye(1) * m, np.eye(1) * k, np.zeros((1, 1)), lambda t: np.array([F * f(t)]), edges,
                          2.0, 0.01, False)
    exact = [F / k * (1 - math.cos(w * tt)) if tt < td else F / k * (math.cos(w * (tt - td)) - math.cos(w * tt))
             for tt in t]
    assert np.abs(q[:, 0] - exact).max() < 1e-12 * F / k, "exact_response"
    mdl = Model()
    mdl.gravity = np.array([0, 0, -G0])
    mb, kz = 7850 * 0.6 * 0.4 * 0.3, 4e5
    b = mdl.body("box", mb, (0.3, 0.2, 0.15), box_inertia(mb, 0.6, 0.4, 0.3))
    for x, y in ((0, 0), (0.6, 0), (0.6, 0.4), (0, 0.4)):
        mdl.mount(None, b, (x, y, 0), (5e4, 7e4, kz))
    fr, _, energy = mdl.modes()
    kv = int(np.argmax(energy[2]))
    assert abs(fr[kv] - hz(4 * kz / mb)) < 1e-12 * fr[kv], "modes"
    assert abs(mdl.static()[2] + mb * G0 / (4 * kz)) < 1e-12, "static"


def main():
    selftest()
    here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "models")
    only_print = "--print" in sys.argv[1:]
    for make in MODELS:
        ref = make()
        if only_print:
            sys.stdout.write(ref.text() + "\n")
        else:
            with open(os.path.join(here, ref.name + ".ref"), "w") as f:
                f.write(ref.text())
            print("wrote models/%s.ref" % ref.name)


if __name__ == "__main__":
    main()
