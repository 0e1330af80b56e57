"""Multi-label energies E(f) = sum_p D_p(f_p) + sum_pq w_pq V(f_p, f_q)
(libgcut's gcut_mrf): alpha-expansion, alpha-beta swap and the exact convex
optimizer.

    >>> import numpy as np, gcut
    >>> D = np.array([[0, 5, 5], [5, 0, 5], [5, 5, 0], [0, 5, 5]], float)
    >>> m = gcut.MRF(4, 3)
    >>> m.set_data_costs(D)
    >>> m.set_smooth("potts", 1.0)
    >>> m.add_neighbors([0, 1, 2], [1, 2, 3])
    >>> m.optimize("expansion")
    3.0
    >>> m.get_labels()
    array([0, 1, 2, 0], dtype=int32)
"""

import ctypes

import numpy as np

from . import _ffi
from ._handle import Handle
from ._ffi import fn, ptr, as_index, index_arg, count_arg, int_arg, real_arg, as_real, broadcast
from .errors import InvalidArgument, Cancelled, lookup

__all__ = ["MRF", "grid_offsets"]

V_KINDS = {"potts": 1, "linear": 2, "quadratic": 3, "table": 4, "convex": 5}
OPTIMIZERS = {"expansion": 1, "swap": 2, "exact": 3}
FALLBACKS = {None: 0, "none": 0, "truncate": 1}
MAX_CYCLES, SEED, FALLBACK, REUSE_FLOW = 1, 2, 3, 4
STATS = {"cycles": 1, "moves": 2, "truncated": 3, "maxflow_seconds": 4, "energy": 5}


def grid_offsets(connectivity):
    """Forward offsets (dx, dy, dz) of a connectivity, in the library's order
    (the order of the per-offset weight planes of MRF.set_grid)."""
    f = fn("gcut_grid_offsets")
    c = int_arg(connectivity, "grid_offsets", "connectivity")
    n = f(c, None)
    if n < 0:
        raise InvalidArgument("grid_offsets: unknown connectivity %r" % (connectivity,))
    buf = np.zeros(3 * n, dtype=np.intc)
    f(c, ptr(buf))
    return [tuple(int(v) for v in buf[3 * k:3 * k + 3]) for k in range(n)]


class MRF(Handle):
    """A multi-label energy on n_sites sites and n_labels labels."""

    _FREE = "gcut_mrf_free"
    _ERRMSG = "gcut_mrf_errmsg"
    _KIND = "MRF"

    def __init__(self, n_sites, n_labels):
        h = ctypes.c_void_p()
        n_sites = count_arg(n_sites, "MRF", "n_sites")
        n_labels = int_arg(n_labels, "MRF", "n_labels")
        st = fn("gcut_mrf_create")(ctypes.byref(h), n_sites, n_labels, None)
        if st:
            _ffi.raise_for(st, prefix="gcut_mrf_create(%d, %d): " % (n_sites, n_labels))
        self._h = h
        self.n_sites = n_sites
        self.n_labels = n_labels
        self._progress_cb = None


    # ---- costs --------------------------------------------------------------------
    def set_data_costs(self, D):
        """D[p, l]: shape (n_sites, n_labels), (..., n_labels) over the sites in C
        order, or flat; any other shape is an error even when the size matches
        (a transposed (n_labels, n_sites) array).  float32 input stays float32."""
        D = np.asarray(D)
        n, L = self.n_sites, self.n_labels
        if D.ndim >= 2 and (D.shape[-1] != L or int(np.prod(D.shape[:-1])) != n):
            # a (labels, sites) or otherwise wrong array of the right size is not
            # silently read row-major as (sites, labels)
            raise InvalidArgument("set_data_costs: D has shape %r, expected (n_sites, n_labels) = "
                                  "(%d, %d) (or (..., %d) over the sites, or flat)"
                                  % (D.shape, n, L, L))
        if D.dtype == np.float32:
            a = np.ascontiguousarray(D).ravel()
            name = "gcut_mrf_set_data_costs_f"
        else:
            a = np.ascontiguousarray(as_real(D, "set_data_costs: D")).ravel()
            name = "gcut_mrf_set_data_costs"
        self._check(fn(name)(self._handle(), ptr(a), a.size), "set_data_costs")

    def set_smooth(self, kind, scale=1.0, trunc=-1.0):
        """kind 'potts' (V = scale*(a != b)), 'linear' (scale*min(|a-b|, trunc)),
        'quadratic' (scale*min((a-b)^2, trunc)); trunc < 0: none."""
        k = lookup(V_KINDS, kind, "set_smooth", "kind") if isinstance(kind, str) \
            else int_arg(kind, "set_smooth", "kind")
        self._check(fn("gcut_mrf_set_smooth")(self._handle(), k, real_arg(scale, "set_smooth", "scale"),
                                              real_arg(trunc, "set_smooth", "trunc")),
                    "set_smooth(%s)" % (kind,))

    def set_smooth_table(self, V):
        """V[a, b], an n_labels x n_labels table."""
        V = as_real(V, "set_smooth_table: V")
        L = self.n_labels
        if V.ndim != 1 and V.shape != (L, L):
            raise InvalidArgument("set_smooth_table: V has shape %r, expected (%d, %d)"
                                  % (V.shape, L, L))
        v = np.ascontiguousarray(V).ravel()
        self._check(fn("gcut_mrf_set_smooth_table")(self._handle(), V_KINDS["table"], ptr(v), v.size),
                    "set_smooth_table")

    def set_smooth_convex(self, v):
        """V(a, b) = v[|a - b|], v of length n_labels, convex."""
        v = np.ascontiguousarray(as_real(v, "set_smooth_convex: v")).ravel()
        self._check(fn("gcut_mrf_set_smooth_table")(self._handle(), V_KINDS["convex"], ptr(v), v.size),
                    "set_smooth_convex")

    # ---- neighbourhood ---------------------------------------------------------------
    def add_neighbors(self, s1, s2, w=None):
        """Pairs (s1[k], s2[k]) with weights w[k] >= 0 (None: all 1)."""
        a, b = np.asarray(s1), np.asarray(s2)
        try:
            a, b = np.broadcast_arrays(a, b)
        except ValueError:
            raise ValueError("add_neighbors: s1 (shape %r) and s2 (shape %r) do not broadcast "
                             "together" % (a.shape, b.shape))
        n = a.size
        a = as_index(a, "add_neighbors: s1")
        b = as_index(b, "add_neighbors: s2")
        ww = None
        if w is not None:
            ww = np.ascontiguousarray(broadcast(as_real(w, "add_neighbors: w"), (n,),
                                                "add_neighbors: w", "the pairs' shape"))
        if n == 0:
            return
        self._check(fn("gcut_mrf_add_neighbors")(self._handle(), n, ptr(a), ptr(b),
                                                 ptr(ww) if ww is not None else None),
                    "add_neighbors(n=%d)" % n)

    def set_grid(self, dims, connectivity=4, weights=None):
        """Sites form a grid; dims = (width, height[, depth]) with x fastest.
        weights: None (all 1) or an array of shape (n_offsets, n_sites) — plane k
        holds, per site p, the weight of the edge p -> p + grid_offsets(c)[k]."""
        dims = list(np.atleast_1d(np.asarray(dims, dtype=object)).tolist())
        if not 1 <= len(dims) <= 3:
            raise InvalidArgument("set_grid: dims must be (width,), (width, height) or (width, "
                                  "height, depth), got %d values" % len(dims))
        d = [count_arg(v, "set_grid", "dims entry") for v in dims] + [1] * (3 - len(dims))
        conn = int_arg(connectivity, "set_grid", "connectivity")
        dd = np.array(d, dtype=_ffi.index_dtype)
        wv = None
        if weights is not None:
            wv = as_real(weights, "set_grid: weights")
            n_off = _ffi.fn("gcut_grid_offsets")(conn, None)
            n_sites = d[0] * d[1] * d[2]
            if n_off > 0 and wv.shape not in ((n_off, n_sites), (n_off * n_sites,)):
                raise ValueError("set_grid: weights has shape %r, expected (n_offsets, n_sites) = "
                                 "(%d, %d) for connectivity %d" % (wv.shape, n_off, n_sites, conn))
            wv = np.ascontiguousarray(wv).ravel()
        self._check(fn("gcut_mrf_set_grid")(self._handle(), ptr(dd), conn,
                                            ptr(wv) if wv is not None else None,
                                            wv.size if wv is not None else 0),
                    "set_grid(%r, %d)" % (tuple(d), conn))

    # ---- labels ------------------------------------------------------------------------
    def set_labels(self, labels):
        """Warm start: labels[p] in 0..n_labels-1."""
        a = _ffi.as_labels(labels, "set_labels")
        self._check(fn("gcut_mrf_set_labels")(self._handle(), ptr(a), a.size), "set_labels")

    def get_labels(self):
        out = np.empty(self.n_sites, dtype=np.intc)
        self._check(fn("gcut_mrf_get_labels")(self._handle(), ptr(out), out.size), "get_labels")
        return out

    # ---- options / running ---------------------------------------------------------------
    def set_option(self, key, value):
        key = int_arg(key, "set_option", "key")
        self._check(fn("gcut_mrf_set_option")(self._handle(), key,
                                              real_arg(value, "set_option(%d)" % key)),
                    "set_option(%d)" % key)

    def set_progress(self, callback):
        """callback(cycle, label, energy) after every move; return True to cancel
        (optimize then raises gcut.Cancelled; the best labeling so far is kept)."""
        if callback is not None and not callable(callback):
            raise TypeError("set_progress: callback must be callable or None, not %s"
                            % type(callback).__name__)
        if callback is None:
            # the library keeps the old callback when it refuses (e.g. from inside a
            # running callback), so the reference is dropped only after it accepted
            self._check(fn("gcut_mrf_set_progress")(self._handle(), _ffi.PROGRESS_FN(), None),
                        "set_progress")
            self._progress_cb = self._progress_fn = None
            return

        def tramp(ud, cycle, label, energy):
            try:
                return 1 if callback(cycle, label, energy) else 0
            except BaseException as exc:   # never let a Python exception cross the C frame:
                self._progress_exc = exc   # cancel; optimize() re-raises KeyboardInterrupt /
                return 1                   # SystemExit and chains the others to Cancelled

        cb = _ffi.PROGRESS_FN(tramp)
        self._check(fn("gcut_mrf_set_progress")(self._handle(), cb, None), "set_progress")
        self._progress_cb, self._progress_fn = cb, callback   # keep alive while set

    def optimize(self, optimizer="expansion", max_cycles=None, seed=None, fallback=None,
                 progress=None):
        """Run 'expansion', 'swap' or 'exact'; returns the final energy.
        max_cycles None/<=0: until convergence.  seed: None/0 = labels in order,
        else shuffled with that seed.  fallback: None or 'truncate'."""
        opt = lookup(OPTIMIZERS, optimizer, "optimize", "optimizer") \
            if isinstance(optimizer, str) else int_arg(optimizer, "optimize", "optimizer")
        fb = lookup(FALLBACKS, fallback, "optimize", "fallback") \
            if (fallback is None or isinstance(fallback, str)) else int_arg(fallback, "optimize",
                                                                            "fallback")
        if progress is not None and not callable(progress):
            raise TypeError("optimize: progress must be callable or None, not %s"
                            % type(progress).__name__)
        self.set_option(MAX_CYCLES, 0 if max_cycles is None else
                        real_arg(max_cycles, "optimize", "max_cycles"))
        self.set_option(SEED, 0 if seed is None else real_arg(seed, "optimize", "seed"))
        self.set_option(FALLBACK, fb)
        previous = getattr(self, "_progress_fn", None)
        if progress is not None:
            self.set_progress(progress)
        e = ctypes.c_double()
        self._progress_exc = None
        try:
            try:
                st = self._call_running("gcut_mrf_optimize", opt, ctypes.byref(e))
                self._check(st, "optimize(%s)" % (optimizer,))
            except Cancelled as exc:
                cause, self._progress_exc = self._progress_exc, None
                raise self._cancelled_by(exc, cause)
        finally:
            if progress is not None:          # a one-off callback: the one set before returns
                self.set_progress(previous)
        return e.value

    def energy(self):
        """E of the current labeling."""
        e = ctypes.c_double()
        self._check(fn("gcut_mrf_energy")(self._handle(), ctypes.byref(e)), "energy")
        return e.value

    def stat(self, name):
        """'cycles', 'moves', 'truncated', 'maxflow_seconds', 'energy'."""
        v = ctypes.c_double()
        self._check(fn("gcut_mrf_stat")(self._handle(), lookup(STATS, name, "stat", "statistic"),
                                        ctypes.byref(v)),
                    "stat(%s)" % name)
        return v.value
