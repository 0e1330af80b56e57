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
from ._ffi import fn, ptr, as_index
from .errors import RangeError

__all__ = ["Energy"]


class Energy(Handle):
    """A binary energy.  Variables are ids 0..n-1 as returned by add_var(s)."""

    _FREE = "gcut_energy_free"
    _ERRMSG = "gcut_energy_errmsg"
    _KIND = "energy"

    def __init__(self, var_hint=0, term_hint=0):
        h = ctypes.c_void_p()
        st = fn("gcut_energy_create")(ctypes.byref(h), int(var_hint), int(term_hint), None)
        if st:
            _ffi.raise_for(st, prefix="gcut_energy_create: ")
        self._h = h
        self._minimized = False


    # ---- variables ---------------------------------------------------------------
    def add_vars(self, n):
        """Add n variables; returns their ids as an array."""
        first = _ffi.c_index(0)
        self._check(fn("gcut_energy_add_vars")(self._handle(), int(n), ctypes.byref(first)),
                    "add_vars(%d)" % int(n))
        return np.arange(first.value, first.value + int(n), dtype=_ffi.index_dtype)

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
        self._check(fn("gcut_energy_add_constant")(self._handle(), float(c)), "add_constant")

    def add_term1(self, x, e0, e1):
        """E(x=0) = e0, E(x=1) = e1."""
        self._check(fn("gcut_energy_add_term1")(self._handle(), int(x), float(e0), float(e1)),
                    "add_term1(%d)" % int(x))

    def add_term2(self, x, y, e00, e01, e10, e11):
        """E(x=a, y=b) = e_ab."""
        t = (ctypes.c_double * 4)(e00, e01, e10, e11)
        self._check(fn("gcut_energy_add_term2")(self._handle(), int(x), int(y), t),
                    "add_term2(%d, %d)" % (int(x), int(y)))

    def add_term3(self, x, y, z, e000, e001, e010, e011, e100, e101, e110, e111):
        """E(x=a, y=b, z=c) = e_abc (bits in the order x, y, z)."""
        t = (ctypes.c_double * 8)(e000, e001, e010, e011, e100, e101, e110, e111)
        self._check(fn("gcut_energy_add_term3")(self._handle(), int(x), int(y), int(z), t),
                    "add_term3(%d, %d, %d)" % (int(x), int(y), int(z)))

    # ---- bulk terms (numpy) ------------------------------------------------------------
    def add_terms1(self, x, e0, e1):
        """Vectorised add_term1: x, e0, e1 arrays (e0/e1 broadcast against x).
        All terms are checked before any is added."""
        xs = np.asarray(x)
        t = np.empty(xs.shape + (2,))
        t[..., 0] = np.asarray(e0, np.float64)
        t[..., 1] = np.asarray(e1, np.float64)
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
        xs, ys = np.broadcast_arrays(np.asarray(x), np.asarray(y))
        n = xs.size
        t = np.ascontiguousarray(np.broadcast_to(np.asarray(table, np.float64), (n, 4)))
        xs = as_index(xs, "add_terms2: x")
        ys = as_index(ys, "add_terms2: y")
        if n == 0:
            return
        self._check(fn("gcut_energy_add_terms2")(self._handle(), n, ptr(xs), ptr(ys), ptr(t)),
                    "add_terms2(n=%d)" % n)

    def add_terms3(self, x, y, z, table):
        """Vectorised add_term3: x, y, z arrays of n ids, table of shape (n, 8)."""
        xs, ys, zs = np.broadcast_arrays(np.asarray(x), np.asarray(y), np.asarray(z))
        n = xs.size
        t = np.ascontiguousarray(np.broadcast_to(np.asarray(table, np.float64), (n, 8)))
        xs = as_index(xs, "add_terms3: x")
        ys = as_index(ys, "add_terms3: y")
        zs = as_index(zs, "add_terms3: z")
        if n == 0:
            return
        self._check(fn("gcut_energy_add_terms3")(self._handle(), n, ptr(xs), ptr(ys), ptr(zs),
                                                 ptr(t)), "add_terms3(n=%d)" % n)

    def add_hard1(self, x, a):
        """Forbid x == a (a in {0, 1})."""
        self._check(fn("gcut_energy_add_hard1")(self._handle(), int(x), int(a)),
                    "add_hard1(%d)" % int(x))

    def add_hard2(self, x, y, a, b):
        """Forbid (x == a and y == b), a != b."""
        self._check(fn("gcut_energy_add_hard2")(self._handle(), int(x), int(y), int(a), int(b)),
                    "add_hard2(%d, %d)" % (int(x), int(y)))

    def set_tolerance(self, tol):
        """Relative regularity tolerance (default 1e-9; 0 = exact)."""
        self._check(fn("gcut_energy_set_option")(self._handle(), 1, float(tol)), "set_tolerance")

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
        return v.value

    def value(self, x):
        """0 or 1: x in the last minimiser."""
        r = fn("gcut_energy_value")(self._handle(), int(x))
        if r < 0:
            if not self._minimized:
                raise RuntimeError("value: minimize() has not run")
            raise RangeError("value: variable %d not in [0,%d)" % (int(x), self.var_count))
        return int(r)

    def values(self):
        """uint8 array of the last minimiser."""
        n = self.var_count
        out = np.empty(n, dtype=np.uint8)
        self._check(fn("gcut_energy_get_values")(self._handle(), ptr(out), n), "get_values")
        return out

    def evaluate(self, x):
        """E at an assignment (array of 0/1, length var_count)."""
        a = np.ascontiguousarray(np.asarray(x), dtype=np.uint8).ravel()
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
