"""Binary energies of up to three variables per term (libgcut's gcut_energy).

    E(x) = const + sum E_i(x_i) + sum E_ij(x_i, x_j) + sum E_ijk(x_i, x_j, x_k)

Terms are full value tables of any sign; they need not be regular one by one,
only their sum (Kolmogorov-Zabih, thesis ch. 3).  A sum that is not regular makes
`minimize()` raise NotRegularError with the library's message (which variables,
by how much); the energy stays usable.

    >>> import gcut
    >>> e = gcut.Energy()
    >>> x, y = e.add_var(), e.add_var()
    >>> e.add_term1(x, 0, 3)
    >>> e.add_term2(x, y, 0, 2, 2, 0)
    >>> e.add_term1(y, 4, 0)
    >>> e.minimize()
    2.0
    >>> e.value(x), e.value(y)
    (0, 1)
"""

import ctypes

import numpy as np

from . import _ffi
from ._handle import Handle
from ._ffi import fn, ptr, as_index, index_arg, count_arg, int_arg, real_arg, as_real, broadcast
from .errors import RangeError, InvalidArgument, MisuseError

__all__ = ["Energy"]


def _broadcast_ids(what, *named):
    arrs = [np.asarray(a) for _, a in named]
    try:
        return np.broadcast_arrays(*arrs)
    except ValueError:
        raise ValueError("%s: %s do not broadcast together" % (
            what, ", ".join("%s (shape %r)" % (nm, a.shape) for (nm, _), a in zip(named, arrs))))


class Energy(Handle):
    """A binary energy.  Variables are ids 0..n-1 as returned by add_var(s)."""

    _FREE = "gcut_energy_free"
    _ERRMSG = "gcut_energy_errmsg"
    _KIND = "energy"

    def __init__(self, var_hint=0, term_hint=0):
        self._h = self._create("gcut_energy_create", "Energy", ("var_hint", "term_hint"), (var_hint, term_hint))
        self._minimized = False


    # ---- variables ---------------------------------------------------------------
    def add_vars(self, n):
        """Add n variables; returns their ids as an array."""
        first = _ffi.c_index(0)
        n = count_arg(n, "add_vars", "n")
        self._check(fn("gcut_energy_add_vars")(self._handle(), n, ctypes.byref(first)),
                    "add_vars(%d)" % n)
        return np.arange(first.value, first.value + n, dtype=_ffi.index_dtype)

    def add_var(self):
        """Add one variable; returns its id (int)."""
        return int(self.add_vars(1)[0])

    @property
    def var_count(self):
        return int(fn("gcut_energy_var_count")(self._handle()))

    def __len__(self):
        return self.var_count

    # ---- terms ----------------------------------------------------------------------
    def add_constant(self, c):
        self._check(fn("gcut_energy_add_constant")(self._handle(), real_arg(c, "add_constant", "c")),
                    "add_constant")

    def add_term1(self, x, e0, e1):
        """E(x=0) = e0, E(x=1) = e1."""
        x = index_arg(x, "add_term1", "variable x")
        self._check(fn("gcut_energy_add_term1")(self._handle(), x, real_arg(e0, "add_term1", "e0"),
                                                real_arg(e1, "add_term1", "e1")),
                    "add_term1(%d)" % x)

    def add_term2(self, x, y, e00, e01, e10, e11):
        """E(x=a, y=b) = e_ab."""
        x = index_arg(x, "add_term2", "variable x")
        y = index_arg(y, "add_term2", "variable y")
        t = (ctypes.c_double * 4)(*[real_arg(v, "add_term2", nm) for v, nm in
                                    zip((e00, e01, e10, e11), ("e00", "e01", "e10", "e11"))])
        self._check(fn("gcut_energy_add_term2")(self._handle(), x, y, t),
                    "add_term2(%d, %d)" % (x, y))

    def add_term3(self, x, y, z, e000, e001, e010, e011, e100, e101, e110, e111):
        """E(x=a, y=b, z=c) = e_abc (bits in the order x, y, z)."""
        x = index_arg(x, "add_term3", "variable x")
        y = index_arg(y, "add_term3", "variable y")
        z = index_arg(z, "add_term3", "variable z")
        vals = (e000, e001, e010, e011, e100, e101, e110, e111)
        t = (ctypes.c_double * 8)(*[real_arg(v, "add_term3", "e%d%d%d" % (k >> 2, k >> 1 & 1, k & 1))
                                    for k, v in enumerate(vals)])
        self._check(fn("gcut_energy_add_term3")(self._handle(), x, y, z, t),
                    "add_term3(%d, %d, %d)" % (x, y, z))

    # ---- bulk terms (numpy) ------------------------------------------------------------
    def add_terms1(self, x, e0, e1):
        """Vectorised add_term1: x, e0, e1 arrays (e0/e1 broadcast against x).
        All terms are checked before any is added."""
        xs = np.asarray(x)
        t = np.empty(xs.shape + (2,))
        t[..., 0] = broadcast(as_real(e0, "add_terms1: e0"), xs.shape, "add_terms1: e0",
                              "x's shape")
        t[..., 1] = broadcast(as_real(e1, "add_terms1: e1"), xs.shape, "add_terms1: e1",
                              "x's shape")
        xs = as_index(xs, "add_terms1: x")
        n = xs.size
        if n == 0:
            return
        self._check(fn("gcut_energy_add_terms1")(self._handle(), n, ptr(xs), ptr(t)),
                    "add_terms1(n=%d)" % n)

    def add_terms2(self, x, y, table):
        """Vectorised add_term2: x, y arrays of n ids, table of shape (n, 4)
        (e00, e01, e10, e11 per row; a single row of 4 is broadcast).
        All terms are checked before any is added."""
        xs, ys = _broadcast_ids("add_terms2", ("x", x), ("y", y))
        n = xs.size
        t = np.ascontiguousarray(broadcast(as_real(table, "add_terms2: table"), (n, 4),
                                           "add_terms2: table", "(number of terms, 4):"))
        xs = as_index(xs, "add_terms2: x")
        ys = as_index(ys, "add_terms2: y")
        if n == 0:
            return
        self._check(fn("gcut_energy_add_terms2")(self._handle(), n, ptr(xs), ptr(ys), ptr(t)),
                    "add_terms2(n=%d)" % n)

    def add_terms3(self, x, y, z, table):
        """Vectorised add_term3: x, y, z arrays of n ids, table of shape (n, 8)."""
        xs, ys, zs = _broadcast_ids("add_terms3", ("x", x), ("y", y), ("z", z))
        n = xs.size
        t = np.ascontiguousarray(broadcast(as_real(table, "add_terms3: table"), (n, 8),
                                           "add_terms3: table", "(number of terms, 8):"))
        xs = as_index(xs, "add_terms3: x")
        ys = as_index(ys, "add_terms3: y")
        zs = as_index(zs, "add_terms3: z")
        if n == 0:
            return
        self._check(fn("gcut_energy_add_terms3")(self._handle(), n, ptr(xs), ptr(ys), ptr(zs),
                                                 ptr(t)), "add_terms3(n=%d)" % n)

    def add_hard1(self, x, a):
        """Forbid x == a (a in {0, 1})."""
        x = index_arg(x, "add_hard1", "variable x")
        self._check(fn("gcut_energy_add_hard1")(self._handle(), x, int_arg(a, "add_hard1", "a")),
                    "add_hard1(%d)" % x)

    def add_hard2(self, x, y, a, b):
        """Forbid (x == a and y == b), a != b."""
        x = index_arg(x, "add_hard2", "variable x")
        y = index_arg(y, "add_hard2", "variable y")
        self._check(fn("gcut_energy_add_hard2")(self._handle(), x, y, int_arg(a, "add_hard2", "a"),
                                                int_arg(b, "add_hard2", "b")),
                    "add_hard2(%d, %d)" % (x, y))

    def set_tolerance(self, tol):
        """Relative regularity tolerance (default 1e-9; 0 = exact)."""
        self._check(fn("gcut_energy_set_option")(self._handle(), 1, real_arg(tol, "set_tolerance", "tol")),
                    "set_tolerance")

    def reset(self):
        """Remove all variables and terms (keeps memory)."""
        fn("gcut_energy_reset")(self._handle())
        self._minimized = False

    # ---- solving -----------------------------------------------------------------------
    def check(self):
        """Raise NotRegularError if the sum of the terms is not regular."""
        self._check(fn("gcut_energy_check")(self._handle()), "check")

    def check_excess(self):
        """(excess, x, y): the worst pair's E00+E11-E01-E10 (<= 0 when regular)."""
        v, a, b = ctypes.c_double(), _ffi.c_index(-1), _ffi.c_index(-1)
        st = fn("gcut_energy_check_excess")(self._handle(), ctypes.byref(v), ctypes.byref(a),
                                            ctypes.byref(b))
        if st not in (0, 4):
            self._check(st, "check_excess")
        return v.value, int(a.value), int(b.value)

    def is_regular(self):
        from .errors import NotRegularError
        try:
            self.check()
        except NotRegularError:
            return False
        return True

    def minimize(self, reuse=False):
        """Minimise; returns the minimum energy.  reuse=True re-solves after
        terms were added since the last minimize, reusing the previous flow."""
        v = ctypes.c_double()
        flags = 1 if (reuse and self._minimized) else 0
        self._check(fn("gcut_energy_minimize")(self._handle(), flags, ctypes.byref(v)), "minimize")
        self._minimized = True
        self._n_minimized = self.var_count
        return v.value

    def value(self, x):
        """0 or 1: x in the last minimiser."""
        x = index_arg(x, "value", "variable x")
        r = fn("gcut_energy_value")(self._handle(), x)
        if r < 0:
            if not self._minimized:
                raise MisuseError("value: minimize() has not run")
            if getattr(self, "_n_minimized", 0) <= x < self.var_count:
                raise MisuseError("value: variable %d was added after the last minimize()" % x)
            raise RangeError("value: variable %d not in [0,%d)" % (x, self.var_count))
        return int(r)

    def values(self):
        """uint8 array of the last minimiser."""
        n = self.var_count
        out = np.empty(n, dtype=np.uint8)
        self._check(fn("gcut_energy_get_values")(self._handle(), ptr(out), n), "get_values")
        return out

    def evaluate(self, x):
        """E at an assignment (array of 0/1, length var_count)."""
        n = self.var_count
        a = np.asarray(x)
        if a.dtype.kind not in "biuf":
            raise TypeError("evaluate: x must hold 0/1 values, not dtype %s" % a.dtype)
        if a.size != n:
            raise InvalidArgument("evaluate: x has %d values, the energy %d variables" % (a.size, n))
        if a.size and a.dtype.kind != "b":
            bad = np.flatnonzero((a != 0) & (a != 1))     # NaN, 2, -1, 256, 0.5 ... (no wrap)
            if bad.size:
                k = int(bad[0])
                raise InvalidArgument("evaluate: x[%d] = %r is not 0 or 1" % (k, a.ravel()[k].item()))
        a = np.ascontiguousarray(a, dtype=np.uint8).ravel()
        v = ctypes.c_double()
        self._check(fn("gcut_energy_evaluate")(self._handle(), ptr(a), a.size, ctypes.byref(v)),
                    "evaluate")
        return v.value

    def graph_size(self):
        """(nodes, edges) of the graph built by the last minimize."""
        a, b = _ffi.c_index(), _ffi.c_index()
        self._check(fn("gcut_energy_graph_size")(self._handle(), ctypes.byref(a), ctypes.byref(b)),
                    "graph_size")
        return int(a.value), int(b.value)
