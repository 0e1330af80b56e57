"""gco-wrapper (pyGCO) compatible entry points on libgcut.

Change ``import gco`` to ``from gcut.compat import gco``: `cut_grid_graph`,
`cut_grid_graph_simple` and `cut_general_graph` take exactly gco-wrapper 3.0's
arguments and return what it returns (a 1-D ``int32`` array of labels, one per
site, sites in row-major order), and apply the same conversions to the costs, so
both minimise the same integer energy:

* dtypes: the energy is "float" when any of the unary, pairwise, cost_v, cost_h
  arrays (for cut_general_graph: unary, edge_weights, pairwise) has a float dtype
  (float32/64/128); otherwise every one must be int32/int64, else
  DataTypeNotSupportedError;
* float energies are quantised as gco-wrapper does: unary x 100000, edge weights
  x 1000, pairwise x 100, each truncated to int32 (so the data and smoothness
  terms keep gco's common scale); integer inputs are converted to int32;
* cost_v[i, j] weighs the edge (i, j)-(i+1, j), cost_h[i, j] the edge
  (i, j)-(i, j+1), cost_dr[i, j] (i, j)-(i+1, j+1), cost_dl[i, j]
  (i, j+1)-(i+1, j); the diagonals are used only when both are given; only the
  sizes of the weight arrays are checked (as gco: flattened row-major);
* pairwise_cost must be square, symmetric and n_labels wide (same errors as gco);
* algorithm == 'expansion' runs alpha-expansion, anything else alpha-beta swap;
  n_iter = -1 runs to convergence, n_iter > 0 at most n_iter cycles, and 0 or any
  other negative value none (the labels are returned as they start, as gco does);
  labels start at 0
  and are visited in order 0..L-1 (gco's default).

Differences, on purpose:
* a pairwise_cost that is not a metric (expansion) / semimetric (swap) raises
  gcut.NotRegularError instead of terminating the process;
* cut_general_graph with integer inputs: gco-wrapper divides the costs by
  `down_weight_factor` and then truncates them to int32, which sets every cost to
  0 (its result is then just the initial labeling); gcut minimises the integer
  energy as given.  Float inputs are scaled and quantised exactly as in gco;
* cut_general_graph sums repeated pairs (gco-wrapper 3.0.9 crashes on them) and
  keeps edges given as (s1 > s2) (gco silently drops them;
  V is symmetric, so the order does not matter); s1 == s2 pairs are dropped as
  in gco; pairwise_cost=None means Potts (1 - eye), where gco fails.
"""

import numpy as np

from ..mrf import MRF, grid_offsets
from ..errors import UnsupportedError, GcutOverflowError

__all__ = ["GCO", "cut_grid_graph", "cut_grid_graph_simple", "cut_general_graph",
           "get_images_edges_vh", "get_images_edges_diag", "grid_energy", "general_energy",
           "PyGcoError", "ShapeMismatchError", "DataTypeNotSupportedError",
           "IndexOutOfBoundError"]

_UNARY_FLOAT_PRECISION = 100000
_PAIRWISE_FLOAT_PRECISION = 1000
_SMOOTH_COST_PRECISION = 100
_SMALL_CONSTANT = 1e-10

_int_types = [np.dtype(np.intc), np.dtype(np.int32), np.dtype(np.int64), np.dtype(np.longlong),
              np.dtype(int)]
_float_types = [np.dtype(np.float32), np.dtype(np.float64), np.dtype(float)]
if hasattr(np, "float128"):
    _float_types.append(np.dtype(np.float128))


class PyGcoError(Exception):
    def __init__(self, msg=""):
        Exception.__init__(self, msg)
        self.msg = msg

    def __str__(self):
        return repr(self.msg)


class ShapeMismatchError(PyGcoError):
    pass


class DataTypeNotSupportedError(PyGcoError):
    pass


class IndexOutOfBoundError(PyGcoError):
    pass


def _is_float(a):
    return np.asarray(a).dtype in _float_types


def _is_int(a):
    return np.asarray(a).dtype in _int_types


def _conv(a, is_float, precision, what="costs"):
    """gco's int32 conversion, checked: a NaN, an infinity or a value outside
    int32 (after the scaling) raises instead of wrapping into a valid cost."""
    a = np.asarray(a)
    if is_float:
        with np.errstate(over="ignore", invalid="ignore"):
            a = a * precision
    if a.size:
        lo, hi = a.min(), a.max()
        if not (np.iinfo(np.intc).min <= float(lo) and float(hi) <= np.iinfo(np.intc).max):
            bad = a.ravel()[int(np.argmax(~((a >= np.iinfo(np.intc).min)
                                            & (a <= np.iinfo(np.intc).max)).ravel()))]
            raise GcutOverflowError(
                "%s: value %r%s does not fit gco's int32 costs" % (
                    what, (bad / precision if is_float else bad).item(),
                    (" (x %d)" % precision) if is_float else ""))
    return a.astype(np.intc)


def _check_smooth(cost, n_labels):
    cost = np.asarray(cost)
    if cost.ndim != 2 or cost.shape[0] != cost.shape[1] or (cost != cost.T).any():
        raise DataTypeNotSupportedError("Cost matrix not square or not symmetric")
    if cost.shape[0] != n_labels:
        raise ShapeMismatchError("Cost matrix not of size nb_labels * nb_labels")


def get_images_edges_vh(height, width):
    """(v_from, h_from, v_to, h_to) site ids of the vertical and horizontal edges."""
    idxs = np.arange(height * width).reshape(height, width)
    return (idxs[:-1, :].flatten(), idxs[:, :-1].flatten(),
            idxs[1:, :].flatten(), idxs[:, 1:].flatten())


def get_images_edges_diag(height, width):
    """(dr_from, dl_from, dr_to, dl_to) site ids of the diagonal edges."""
    idxs = np.arange(height * width).reshape(height, width)
    return (idxs[:-1, :-1].flatten(), idxs[:-1, 1:].flatten(),
            idxs[1:, 1:].flatten(), idxs[1:, :-1].flatten())


def _sizecheck(n_edges, w):
    if n_edges != len(w):     # gco's AssertionError, also under python -O
        raise AssertionError("different sizes of edges %i and weights %i" % (n_edges, len(w)))


def _prepare_grid(unary_cost, pairwise_cost, cost_v, cost_h, cost_dr, cost_dl):
    """gco-wrapper's conversions: returns (D int32 (sites, L), V int32 (L, L),
    planes dict {offset name: int32 weights}, h, w, L)."""
    arrs = [unary_cost, pairwise_cost, cost_v, cost_h]
    energy_is_float = any(_is_float(a) for a in arrs)
    if not energy_is_float and not all(_is_int(a) for a in arrs):
        raise DataTypeNotSupportedError(
            "Unary and pairwise potentials should have consistent types. "
            "Either integers of floats. Mixed types or other types are not supported.")
    unary_cost = np.asarray(unary_cost)
    if unary_cost.ndim != 3:
        raise ShapeMismatchError("unary_cost must be (height, width, n_labels), got shape %r"
                                 % (unary_cost.shape,))
    height, width, n_labels = unary_cost.shape
    D = _conv(unary_cost.reshape([height * width, n_labels]), energy_is_float,
              _UNARY_FLOAT_PRECISION, "unary_cost")
    v_w = np.asarray(cost_v).flatten()
    _sizecheck((height - 1) * width, v_w)
    h_w = np.asarray(cost_h).flatten()
    _sizecheck(height * (width - 1), h_w)
    parts = [v_w, h_w]
    diag = cost_dr is not None and cost_dl is not None
    if diag:
        dr_w = np.asarray(cost_dr).flatten()
        _sizecheck((height - 1) * (width - 1), dr_w)
        dl_w = np.asarray(cost_dl).flatten()
        _sizecheck((height - 1) * (width - 1), dl_w)
        parts += [dr_w, dl_w]
    # gco concatenates all weights (np.r_) before converting: same common dtype here
    W = _conv(np.concatenate(parts), energy_is_float, _PAIRWISE_FLOAT_PRECISION, "edge costs")
    _check_smooth(pairwise_cost, n_labels)
    V = _conv(pairwise_cost, energy_is_float, _SMOOTH_COST_PRECISION, "pairwise_cost")
    nv, nh = v_w.size, h_w.size
    planes = {"v": W[:nv].reshape(height - 1, width), "h": W[nv:nv + nh].reshape(height, width - 1)}
    if diag:
        nd = (height - 1) * (width - 1)
        planes["dr"] = W[nv + nh:nv + nh + nd].reshape(height - 1, width - 1)
        planes["dl"] = W[nv + nh + nd:].reshape(height - 1, width - 1)
    return D, V, planes, height, width, n_labels


def _grid_weight_planes(planes, height, width, connectivity):
    """Per-site weight planes in the order of gcut_grid_offsets(connectivity)."""
    offs = grid_offsets(connectivity)
    out = np.zeros((len(offs), height, width), dtype=np.float64)
    for k, (dx, dy, dz) in enumerate(offs):
        if dz != 0:
            raise UnsupportedError("unexpected 3-D offset for a 2-D grid")
        if (dx, dy) == (1, 0):
            out[k, :, :-1] = planes["h"]
        elif (dx, dy) == (-1, 0):
            out[k, :, 1:] = planes["h"]
        elif (dx, dy) == (0, 1):
            out[k, :-1, :] = planes["v"]
        elif (dx, dy) == (0, -1):
            out[k, 1:, :] = planes["v"]
        elif (dx, dy) == (1, 1):
            out[k, :-1, :-1] = planes["dr"]
        elif (dx, dy) == (-1, -1):
            out[k, 1:, 1:] = planes["dr"]
        elif (dx, dy) == (-1, 1):      # (y, x) -> (y+1, x-1): cost_dl[y, x-1]
            out[k, :-1, 1:] = planes["dl"]
        elif (dx, dy) == (1, -1):      # (y, x) -> (y-1, x+1): cost_dl[y-1, x]
            out[k, 1:, :-1] = planes["dl"]
        else:
            raise UnsupportedError("unexpected grid offset %r" % ((dx, dy, dz),))
    return out.reshape(len(offs), -1)


def _set_smooth(m, V):
    """V as a table, or as the library's Potts / truncated-linear kinds when it
    is exactly one of them (same energy; lets the library take its fast path)."""
    L = V.shape[0]
    Vd = V.astype(np.float64)
    if L >= 2:
        c = Vd[0, 1]
        if c >= 0 and np.array_equal(Vd, c * (1.0 - np.eye(L))):
            m.set_smooth("potts", c)
            return
        a, b = np.meshgrid(np.arange(L), np.arange(L))
        dist = np.abs(a - b).astype(np.float64)
        if c > 0 and np.array_equal(np.diag(Vd), np.zeros(L)):
            k = Vd / c
            T = k.max()
            if np.array_equal(k, np.minimum(dist, T)):
                m.set_smooth("linear", c, T if T < L - 1 else -1.0)
                return
    m.set_smooth_table(Vd)


def _cycles(n_iter):
    """gco's iteration count: -1 (or None) until convergence, k > 0 at most k
    cycles, 0 and other negative values no cycle at all (returns 0 then)."""
    if n_iter is None or n_iter == -1:
        return None
    return int(n_iter) if n_iter > 0 else 0


def _run(m, n_iter, algorithm):
    opt = "expansion" if algorithm == "expansion" else "swap"
    cycles = _cycles(n_iter)
    if cycles != 0:
        m.optimize(opt, max_cycles=cycles, seed=0)
    return m.get_labels()


class GCO(object):
    """gco-wrapper's low-level GCO class (general graph), same methods and
    conversions (energy_is_float: unary x 100000, pairwise x 1000, smooth x 100,
    truncated to int32).  The set_* calls are collected and handed to libgcut's
    multi-label optimizer when expansion()/swap()/compute_energy() run.
    set_smooth_cost_function is not supported (a Python callback per pair and
    label is what gcut avoids): it raises NotImplementedError."""

    def __init__(self):
        pass

    def create_general_graph(self, num_sites, num_labels, energy_is_float=False):
        self.nb_sites = np.intc(num_sites)
        self.nb_labels = np.intc(num_labels)
        self.energy_is_float = energy_is_float
        self._unary = np.zeros((int(num_sites), int(num_labels)), dtype=np.intc)
        self._smooth = (1 - np.eye(int(num_labels))).astype(np.intc)
        self._s1, self._s2, self._w = [], [], []
        self._labels = np.zeros(int(num_sites), dtype=np.intc)

    def destroy_graph(self):
        self._unary = self._s1 = self._s2 = self._w = None

    def _c(self, e, precision):
        return _conv(e, self.energy_is_float, precision)

    def _convert_energy_back(self, e):
        return float(e) / _UNARY_FLOAT_PRECISION if self.energy_is_float else e

    def set_data_cost(self, unary):
        if (self.nb_sites, self.nb_labels) != np.shape(unary):
            raise ShapeMismatchError("Shape of unary potentials does not match the graph.")
        self._unary = self._c(unary, _UNARY_FLOAT_PRECISION)

    def set_site_data_cost(self, site, label, e):
        if site >= self.nb_sites or site < 0 or label < 0 or label >= self.nb_labels:
            raise IndexOutOfBoundError()
        self._unary[site, label] = self._c(e, _UNARY_FLOAT_PRECISION)

    def set_neighbor_pair(self, s1, s2, w):
        if not (0 <= s1 < s2 < self.nb_sites):
            raise IndexOutOfBoundError()
        self._s1.append(np.array([s1]))
        self._s2.append(np.array([s2]))
        self._w.append(np.atleast_1d(self._c(w, _PAIRWISE_FLOAT_PRECISION)))

    def set_all_neighbors(self, s1, s2, w):
        s1, s2 = np.asarray(s1), np.asarray(s2)
        if s1.min() < 0 or s1.max() >= self.nb_sites or s2.min() < 0 or s2.max() >= self.nb_sites:
            raise IndexOutOfBoundError()
        self._s1.append(s1.astype(np.intc))
        self._s2.append(s2.astype(np.intc))
        self._w.append(np.broadcast_to(self._c(w, _PAIRWISE_FLOAT_PRECISION), s1.shape))

    def set_smooth_cost(self, cost):
        cost = np.asarray(cost)
        if cost.shape[0] != cost.shape[1] or (cost != cost.T).any():
            raise DataTypeNotSupportedError("Cost matrix not square or not symmetric")
        if cost.shape[0] != self.nb_labels:
            raise ShapeMismatchError("Cost matrix not of size nb_labels * nb_labels")
        self._smooth = self._c(cost, _SMOOTH_COST_PRECISION)

    def set_pair_smooth_cost(self, l1, l2, cost):
        if not (0 <= l1 < self.nb_labels) or not (0 <= l2 < self.nb_labels):
            raise IndexOutOfBoundError()
        self._smooth[l1, l2] = self._c(cost, _SMOOTH_COST_PRECISION)

    def set_smooth_cost_function(self, fun):
        raise NotImplementedError("gcut.compat.gco: smooth cost callbacks are not supported; "
                                  "pass a table with set_smooth_cost")

    def _mrf(self):
        m = MRF(int(self.nb_sites), int(self.nb_labels))
        m.set_data_costs(self._unary.astype(np.float64))
        _set_smooth(m, self._smooth)
        if self._s1:
            s1 = np.concatenate(self._s1)
            s2 = np.concatenate(self._s2)
            w = np.concatenate([np.asarray(x).ravel() for x in self._w])
            keep = s1 < s2                          # what gcoSetAllNeighbors keeps
            m.add_neighbors(s1[keep], s2[keep], w[keep].astype(np.float64))
        m.set_labels(self._labels)
        return m

    def _optimize(self, alg, niters):
        m = self._mrf()
        try:
            cycles = _cycles(niters)
            if cycles == 0:       # gco: no iteration, the energy of the current labels
                e = m.energy()
            else:
                e = m.optimize(alg, max_cycles=cycles, seed=0)
                self._labels = m.get_labels()
        finally:
            m.close()
        return self._convert_energy_back(int(round(e)))

    def expansion(self, niters=-1):
        return self._optimize("expansion", niters)

    def swap(self, niters=-1):
        return self._optimize("swap", niters)

    def expansion_on_alpha(self, label):
        raise NotImplementedError("gcut.compat.gco: single expansion moves are not exposed")

    def alpha_beta_swap(self, l1, l2):
        raise NotImplementedError("gcut.compat.gco: single swap moves are not exposed")

    def _energy_parts(self):
        f = self._labels.astype(np.int64)
        data = int(self._unary.astype(np.int64)[np.arange(int(self.nb_sites)), f].sum())
        smooth = 0
        if self._s1:
            s1 = np.concatenate(self._s1)
            s2 = np.concatenate(self._s2)
            w = np.concatenate([np.asarray(x).ravel() for x in self._w]).astype(np.int64)
            keep = s1 < s2
            smooth = int((w[keep] * self._smooth.astype(np.int64)[f[s1[keep]], f[s2[keep]]]).sum())
        return data, smooth

    def compute_energy(self):
        d, s_ = self._energy_parts()
        return self._convert_energy_back(d + s_)

    def compute_data_energy(self):
        return self._convert_energy_back(self._energy_parts()[0])

    def compute_smooth_energy(self):
        return self._convert_energy_back(self._energy_parts()[1])

    def get_label_at_site(self, site):
        if not (0 <= site < self.nb_sites):
            raise IndexOutOfBoundError()
        return self._labels[site]

    def get_labels(self):
        return self._labels.copy()

    def init_label_at_site(self, site, label):
        if not (0 <= site < self.nb_sites) or not (0 <= label < self.nb_labels):
            raise IndexOutOfBoundError()
        self._labels[site] = label


def cut_grid_graph(unary_cost, pairwise_cost, cost_v, cost_h, cost_dr=None, cost_dl=None,
                   n_iter=-1, algorithm="expansion"):
    """Multi-label graph cut on a 4- (or, with both diagonals, 8-) connected grid.

    unary_cost (height, width, n_labels); pairwise_cost (n_labels, n_labels);
    cost_v (height-1, width); cost_h (height, width-1); cost_dr, cost_dl
    (height-1, width-1).  Returns int32 labels of shape (height*width,).
    """
    D, V, planes, height, width, n_labels = _prepare_grid(unary_cost, pairwise_cost, cost_v,
                                                          cost_h, cost_dr, cost_dl)
    conn = 8 if "dr" in planes else 4
    m = MRF(height * width, n_labels)
    try:
        m.set_data_costs(D.astype(np.float64))
        _set_smooth(m, V)
        m.set_grid((width, height), conn, _grid_weight_planes(planes, height, width, conn))
        return _run(m, n_iter, algorithm)
    finally:
        m.close()


def cut_grid_graph_simple(unary_cost, pairwise_cost, n_iter=-1, connect=4, algorithm="expansion"):
    """cut_grid_graph with all edge weights 1 (diagonals sqrt(2), cast to the
    unary dtype as gco does, when connect == 8)."""
    unary_cost = np.asarray(unary_cost)
    if unary_cost.ndim != 3:
        raise ShapeMismatchError("unary_cost must be (height, width, n_labels), got shape %r"
                                 % (unary_cost.shape,))
    height, width, n_labels = unary_cost.shape
    cost_v = np.ones((height - 1, width), dtype=unary_cost.dtype)
    cost_h = np.ones((height, width - 1), dtype=unary_cost.dtype)
    if connect == 8:
        cost_dr = np.empty((height - 1, width - 1), dtype=unary_cost.dtype)
        cost_dr.fill(np.sqrt(2))
        cost_dl = cost_dr.copy()
    else:
        cost_dr, cost_dl = None, None
    return cut_grid_graph(unary_cost, pairwise_cost, cost_v, cost_h, cost_dr, cost_dl, n_iter,
                          algorithm)


def _prepare_general(edges, edge_weights, unary_cost, pairwise_cost, down_weight_factor):
    unary_cost = np.asarray(unary_cost)
    edge_weights = np.asarray(edge_weights)
    edges = np.asarray(edges)
    if unary_cost.ndim != 2:
        raise ShapeMismatchError("unary_cost must be (n_sites, n_labels), got shape %r"
                                 % (unary_cost.shape,))
    if edges.size and (edges.ndim != 2 or edges.shape[1] < 2):
        raise ShapeMismatchError("edges must be (n_edges, 2), got shape %r" % (edges.shape,))
    n_sites, n_labels = unary_cost.shape
    if pairwise_cost is None:
        pairwise_cost = (1 - np.eye(n_labels, dtype=unary_cost.dtype))
    pairwise_cost = np.asarray(pairwise_cost)
    arrs = [unary_cost, edge_weights, pairwise_cost]
    energy_is_float = any(_is_float(a) for a in arrs)
    if not energy_is_float and not all(_is_int(a) for a in arrs):
        raise DataTypeNotSupportedError(
            "Unary and pairwise potentials should have consistent types. "
            "Either integers of floats. Mixed types or other types are not supported.")
    if energy_is_float:
        if down_weight_factor is None:
            max_arr = max(np.abs(unary_cost).max(initial=0),
                          np.abs(edge_weights).max(initial=0) * pairwise_cost.max(initial=0))
            down_weight_factor = max_arr + _SMALL_CONSTANT
        if not down_weight_factor > 0 or not np.isfinite(down_weight_factor):
            raise ValueError("down_weight_factor must be finite and > 0, got %r"
                             % (down_weight_factor,))
        D = _conv(unary_cost / down_weight_factor, True, _UNARY_FLOAT_PRECISION, "unary_cost")
    else:
        D = _conv(unary_cost, False, 1, "unary_cost")
    if edges.size:
        s1, s2 = edges[:, 0], edges[:, 1]
        if s1.min() < 0 or s1.max() >= n_sites or s2.min() < 0 or s2.max() >= n_sites:
            raise IndexOutOfBoundError()
    else:
        s1 = s2 = np.zeros(0, dtype=np.intc)
    if energy_is_float:
        W = _conv(edge_weights / down_weight_factor, True, _PAIRWISE_FLOAT_PRECISION, "edge_weights")
    else:
        W = _conv(edge_weights, False, 1, "edge_weights")
    _check_smooth(pairwise_cost, n_labels)
    V = _conv(pairwise_cost, energy_is_float, _SMOOTH_COST_PRECISION, "pairwise_cost")
    keep = s1 != s2
    return D, V, s1[keep], s2[keep], np.broadcast_to(W, s1.shape)[keep], n_sites, n_labels


def cut_general_graph(edges, edge_weights, unary_cost, pairwise_cost=None, n_iter=-1,
                      algorithm="expansion", init_labels=None, down_weight_factor=None):
    """Multi-label graph cut on any graph.  edges (n_edges, 2) site ids,
    edge_weights (n_edges,), unary_cost (n_sites, n_labels), pairwise_cost
    (n_labels, n_labels).  Returns int32 labels of shape (n_sites,)."""
    D, V, s1, s2, W, n_sites, n_labels = _prepare_general(edges, edge_weights, unary_cost,
                                                          pairwise_cost, down_weight_factor)
    m = MRF(n_sites, n_labels)
    try:
        m.set_data_costs(D.astype(np.float64))
        _set_smooth(m, V)
        m.add_neighbors(s1, s2, W.astype(np.float64))
        if init_labels is not None:
            init = np.asarray(init_labels)
            if init.size and (init.min() < 0 or init.max() >= n_labels):
                raise IndexOutOfBoundError()
            m.set_labels(init[:n_sites])
        return _run(m, n_iter, algorithm)
    finally:
        m.close()


def grid_energy(unary_cost, pairwise_cost, cost_v, cost_h, labels, cost_dr=None, cost_dl=None):
    """The integer energy both gco and gcut minimise for cut_grid_graph's arguments
    (after gco's conversions), at `labels` (flat or (height, width))."""
    D, V, planes, h, w, L = _prepare_grid(unary_cost, pairwise_cost, cost_v, cost_h, cost_dr,
                                          cost_dl)
    f = np.asarray(labels).reshape(h, w).astype(np.int64)
    D = D.astype(np.int64)
    V = V.astype(np.int64)
    e = D[np.arange(h * w), f.ravel()].sum()
    e += (planes["v"].astype(np.int64) * V[f[:-1, :], f[1:, :]]).sum()
    e += (planes["h"].astype(np.int64) * V[f[:, :-1], f[:, 1:]]).sum()
    if "dr" in planes:
        e += (planes["dr"].astype(np.int64) * V[f[:-1, :-1], f[1:, 1:]]).sum()
        e += (planes["dl"].astype(np.int64) * V[f[:-1, 1:], f[1:, :-1]]).sum()
    return int(e)


def general_energy(edges, edge_weights, unary_cost, pairwise_cost, labels, down_weight_factor=None):
    """The integer energy cut_general_graph minimises (gcut's reading), at `labels`."""
    D, V, s1, s2, W, n, L = _prepare_general(edges, edge_weights, unary_cost, pairwise_cost,
                                             down_weight_factor)
    f = np.asarray(labels).astype(np.int64)
    e = D.astype(np.int64)[np.arange(n), f].sum()
    e += (W.astype(np.int64) * V.astype(np.int64)[f[s1], f[s2]]).sum()
    return int(e)
