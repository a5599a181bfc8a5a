"""mrb -- rigid bodies on resilient mounts, from Python.

A thin layer over the shared library libmrb (its flat API, mrb_handle_* in
mrb.h) through ctypes: read a model with parameter overrides, and get its
mass, damping and stiffness matrices as SciPy sparse matrices with their DOF
labels, its modes, and the rows of its transient and frequency responses as
NumPy arrays, the same numbers the command line writes.  doc/python.md
explains it with examples.

    import mrb
    m = mrb.Model("models/prism.mrb", params={"kz": "600 kN/m"})
    K = m.matrices()["K"]                    # scipy.sparse.csc_matrix, labels m.dofs
    modes = m.modes()                        # modes.freq [Hz], modes.shapes
    r = m.transient()                        # r.x time [s], r.data, r.columns
    r["prism.z"]                             # one column, by its label

The library is found through the environment variable MRB_LIBRARY (a path
to libmrb.so), then where make install put it, then by its SONAME in the
system's library path.
"""
import ctypes
import os
import sys
import warnings

import numpy as np
import scipy.sparse

__all__ = ["Model", "Modes", "Response", "MrbError", "MrbWarning", "ANALYSES"]

# the kinds of analysis, in the order of mrb.h's MRB_AN_*
ANALYSES = ("static", "modal", "transient", "frequency", "random", "spectrum", "sensitivity")
_TRANSIENT, _FREQUENCY = 2, 3


class MrbError(Exception):
    """A model that does not read or assemble, or an analysis that fails:
    the message is mrb's own, each error "file:line:col: error: ..." with
    its source line and a caret."""


class MrbWarning(UserWarning):
    """A warning of mrb's (the text of its messages)."""


def _library_paths():
    env = os.environ.get("MRB_LIBRARY")
    if env:
        return [env]
    paths = []
    try:
        from . import _paths
        paths.append(_paths.LIBRARY)
    except ImportError:                      # the source tree: no make install
        pass
    paths.append("libmrb.so.11")
    return paths


def _load():
    errors = []
    for path in _library_paths():
        try:
            lib = ctypes.CDLL(path)
            break
        except OSError as e:
            errors.append(str(e))
    else:
        raise ImportError("mrb: cannot load libmrb (%s); set MRB_LIBRARY to the path of libmrb.so"
                          % "; ".join(errors))
    c_long_p, c_double_p = ctypes.POINTER(ctypes.c_long), ctypes.POINTER(ctypes.c_double)
    vp, cp, i, l = ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_long
    P = ctypes.POINTER
    sig = {
        "mrb_handle_open": (vp, [cp, cp, P(cp), P(cp), i, cp]),
        "mrb_handle_ok": (i, [vp]),
        "mrb_handle_messages": (cp, [vp]),
        "mrb_handle_close": (None, [P(vp)]),
        "mrb_handle_ndof": (l, [vp, i]),
        "mrb_handle_dof": (cp, [vp, i, l]),
        "mrb_handle_matrix": (i, [vp, ctypes.c_char, P(l), P(l), P(c_long_p), P(c_long_p), P(c_double_p)]),
        "mrb_handle_nanalysis": (i, [vp]),
        "mrb_handle_analysis": (i, [vp, i, P(i)]),
        "mrb_handle_modes": (i, [vp, i, i, P(i), P(i), P(l), P(c_double_p), P(c_double_p), P(c_double_p)]),
        "mrb_handle_run": (i, [vp, i, i, P(l), P(i), P(c_double_p)]),
        "mrb_handle_column": (cp, [vp, i]),
        "mrb_handle_report": (cp, [vp]),
    }
    for name, (res, args) in sig.items():
        f = getattr(lib, name)
        f.restype, f.argtypes = res, args
    return lib


_lib = _load()


def _text(b):
    return b.decode("utf-8", "replace") if b else ""


def _array(ptr, n, dtype=np.float64):
    """A copy of n numbers at ptr (none when n is 0)."""
    if n == 0:
        return np.zeros(0, dtype=dtype)
    return np.ctypeslib.as_array(ptr, shape=(n,)).astype(dtype, copy=True)


def _value(v):
    """An override's value as the language reads it: a string as it is
    ("600 kN/m"), a number in full precision (SI units)."""
    if isinstance(v, str):
        return v
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise TypeError("mrb: an override is a number or an expression string, not %r" % (v,))
    return repr(int(v)) if isinstance(v, (int, np.integer)) else "%.17g" % float(v)


class Modes(tuple):
    """The modes of mrb modal: freq (Hz), shapes (ndof x nmodes,
    mass-normalised, the bodies' coordinates labels), labels, energy (percent
    kinetic energy, as shapes) and nrigid (the modes at zero frequency).
    Unpacks as (freq, shapes, labels)."""

    def __new__(cls, freq, shapes, labels, energy, nrigid):
        self = tuple.__new__(cls, (freq, shapes, labels))
        self.freq, self.shapes, self.labels, self.energy, self.nrigid = freq, shapes, labels, energy, nrigid
        return self


class Response:
    """The rows of a transient or frequency response, as its CSV holds them:
    x the first column (time in s, or frequency in Hz; also t or f), data
    the outputs (rows x columns), columns their labels ("prism.z [m]"),
    xlabel the first column's, report what mrb prints for the run.
    r["prism.z"] is one column, by its full label or the label without its
    unit."""

    def __init__(self, kind, x, data, columns, xlabel, report):
        self.kind, self.x, self.data, self.columns = kind, x, data, columns
        self.xlabel, self.report = xlabel, report

    @property
    def t(self):
        return self.x

    @property
    def f(self):
        return self.x

    def index(self, label):
        for j, c in enumerate(self.columns):
            if c == label or c.rsplit(" [", 1)[0] == label:
                return j
        raise KeyError("mrb: no column %r (the columns are %s)" % (label, ", ".join(self.columns)))

    def __getitem__(self, label):
        return self.data[:, self.index(label)]

    def __repr__(self):
        return "<mrb.Response %s: %d rows of %d outputs>" % (self.kind, len(self.x), len(self.columns))


class Model:
    """A model read and assembled by libmrb.

    Model(path, params=None, text=None, param_file=None): the model in the
    file path, or the model text named path; params a dict of overrides of
    its 'let NAME' as mrb -D NAME=VALUE gives them (a value an expression
    string such as "600 kN/m", or a number in SI units), after those of a
    parameter file as mrb -P gives it.  Raises MrbError with mrb's messages
    when the model has errors; its warnings go to warnings.warn.
    """

    def __init__(self, path, params=None, text=None, param_file=None):
        params = dict(params or {})
        names = [str(k).encode() for k in params]
        values = [_value(v).encode() for v in params.values()]
        arr = ctypes.c_char_p * max(1, len(names))
        self._h = None
        self._seen = 0
        self.path = str(path)
        h = _lib.mrb_handle_open(os.fsencode(self.path), text.encode() if text is not None else None,
                                 arr(*names), arr(*values), len(names),
                                 os.fsencode(param_file) if param_file is not None else None)
        if not h:
            raise MemoryError("mrb: out of memory opening the model")
        self._h = ctypes.c_void_p(h)
        if not _lib.mrb_handle_ok(self._h):
            msg = self._messages()
            self.close()
            raise MrbError(msg.strip() or "mrb: the model did not read")
        self._messages()
        full = [[_text(_lib.mrb_handle_dof(self._h, f, i)) for i in range(_lib.mrb_handle_ndof(self._h, f))]
                for f in (0, 1)]
        #: labels of the solver's coordinates: the rows and columns of M, C, K
        self.dofs = full[0]
        #: labels of the bodies' coordinates, six a body: the rows of mode shapes and of T
        self.body_dofs = full[1]
        kinds = []
        ordinal = ctypes.c_int()
        for k in range(_lib.mrb_handle_nanalysis(self._h)):
            kind = _lib.mrb_handle_analysis(self._h, k, ctypes.byref(ordinal))
            kinds.append(ANALYSES[kind] if ordinal.value <= 1 else "%s_%d" % (ANALYSES[kind], ordinal.value))
        #: the analyses the model declares, by the names of their results: "transient", "transient_2" ...
        self.analyses = kinds

    def close(self):
        if self._h:
            _lib.mrb_handle_close(ctypes.byref(self._h))
            self._h = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    def __repr__(self):
        return "<mrb.Model %s: %d DOFs, analyses %s>" % (self.path, len(self.dofs), ", ".join(self.analyses) or "none")

    @property
    def messages(self):
        """Every message of the model so far (warnings, and errors of failed calls)."""
        return _text(_lib.mrb_handle_messages(self._h)) if self._h else ""

    def _messages(self):
        """The messages since the last call; warnings go to warnings.warn."""
        raw = _lib.mrb_handle_messages(self._h) or b""
        new = raw[self._seen:].decode("utf-8", "replace")
        self._seen = len(raw)
        if "warning:" in new and "error:" not in new:
            # reported at the caller's line, outside this module
            level, f = 1, sys._getframe(0)
            while f is not None and f.f_code.co_filename == __file__:
                level, f = level + 1, f.f_back
            warnings.warn(new.strip(), MrbWarning, stacklevel=level)
        return new

    def _check(self, rc):
        msg = self._messages()
        if rc:
            raise MrbError(msg.strip() or "mrb: the call failed")

    def _open(self):
        if not self._h:
            raise ValueError("mrb: the model is closed")

    def _analysis(self, analysis, kind):
        """The index of the analysis to run: None the first of its kind, an
        index into analyses, or a name of analyses ("transient_2")."""
        if analysis is None:
            return -1
        if isinstance(analysis, str):
            if analysis == ANALYSES[kind] and analysis not in self.analyses:
                return -1
            if analysis not in self.analyses:
                raise KeyError("mrb: the model has no analysis %r (it has %s)"
                               % (analysis, ", ".join(self.analyses) or "none"))
            return self.analyses.index(analysis)
        return int(analysis)

    def matrix(self, which):
        """One matrix as scipy.sparse.csc_matrix: "M", "C", "K" (the solver's
        coordinates, labels dofs), "L" (the loss stiffness, sum of eta k), "T"
        (u = T q, rows body_dofs, columns dofs; the identity without joints)."""
        self._open()
        key = {"Kl": "L"}.get(which, which)
        if key not in ("M", "C", "K", "L", "T"):
            raise KeyError("mrb: no matrix %r (M, C, K, L or T)" % (which,))
        nrow, ncol = ctypes.c_long(), ctypes.c_long()
        p, i = ctypes.POINTER(ctypes.c_long)(), ctypes.POINTER(ctypes.c_long)()
        x = ctypes.POINTER(ctypes.c_double)()
        self._check(_lib.mrb_handle_matrix(self._h, key.encode(), ctypes.byref(nrow), ctypes.byref(ncol),
                                           ctypes.byref(p), ctypes.byref(i), ctypes.byref(x)))
        indptr = _array(p, ncol.value + 1, np.int64)
        nnz = int(indptr[-1])
        return scipy.sparse.csc_matrix((_array(x, nnz), _array(i, nnz, np.int64), indptr),
                                       shape=(nrow.value, ncol.value))

    def matrices(self):
        """M, C, K (and T when the model has joints or constraints) as
        scipy.sparse.csc_matrix, both triangles, as mrb matrices writes them."""
        out = {k: self.matrix(k) for k in ("M", "C", "K")}
        if len(self.dofs) != len(self.body_dofs) or self.dofs != self.body_dofs:
            out["T"] = self.matrix("T")
        return out

    def modes(self, n=None, analysis=None):
        """The modes as mrb modal gives them, with the settings of the
        model's analysis modal (or the one named): its count of modes, or n."""
        self._open()
        a = self._analysis(analysis, 1)
        nout, nrigid, ndof = ctypes.c_int(), ctypes.c_int(), ctypes.c_long()
        f, phi, en = (ctypes.POINTER(ctypes.c_double)() for _ in range(3))
        self._check(_lib.mrb_handle_modes(self._h, a, int(n or 0), ctypes.byref(nout), ctypes.byref(nrigid),
                                          ctypes.byref(ndof), ctypes.byref(f), ctypes.byref(phi),
                                          ctypes.byref(en)))
        k, nd = nout.value, ndof.value
        shapes = _array(phi, nd * k).reshape((k, nd)).T.copy()
        energy = _array(en, nd * k).reshape((k, nd)).T.copy()
        labels = self.body_dofs if nd == len(self.body_dofs) else self.dofs
        return Modes(_array(f, k), shapes, list(labels), energy, nrigid.value)

    def _run(self, analysis, kind):
        self._open()
        a = self._analysis(analysis, kind)
        nrow, ncol = ctypes.c_long(), ctypes.c_int()
        data = ctypes.POINTER(ctypes.c_double)()
        self._check(_lib.mrb_handle_run(self._h, a, kind, ctypes.byref(nrow), ctypes.byref(ncol),
                                        ctypes.byref(data)))
        nr, nc = nrow.value, ncol.value
        table = _array(data, nr * nc).reshape((nr, nc))
        labels = [_text(_lib.mrb_handle_column(self._h, j)) for j in range(nc)]
        report = _text(_lib.mrb_handle_report(self._h))
        return Response(ANALYSES[kind], table[:, 0].copy(), table[:, 1:].copy(), labels[1:], labels[0], report)

    def transient(self, analysis=None):
        """The model's analysis transient (the first, or the one named or
        indexed) with its own settings: a Response of the rows of
        transient.csv (x the time in s)."""
        return self._run(analysis, _TRANSIENT)

    def frequency(self, analysis=None):
        """The model's analysis frequency with its own settings: a Response
        of the rows of frequency.csv (x the frequency in Hz)."""
        return self._run(analysis, _FREQUENCY)
