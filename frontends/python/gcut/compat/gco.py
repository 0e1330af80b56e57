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
  n_iter = -1 runs to convergence, else at most n_iter cycles; labels start at 0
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
from ..errors import UnsupportedError

__all__ = ["cut_grid_graph", "cut_grid_graph_simple", "cut_general_graph",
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


def _conv(a, is_float, precision):
    a = np.asarray(a)
    if is_float:
        return (a * precision).astype(np.intc)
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
    assert n_edges == len(w), "different sizes of edges %i and weights %i" % (n_edges, len(w))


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
    height, width, n_labels = unary_cost.shape
    D = _conv(unary_cost.reshape([height * width, n_labels]), energy_is_float,
              _UNARY_FLOAT_PRECISION)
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
    W = _conv(np.concatenate(parts), energy_is_float, _PAIRWISE_FLOAT_PRECISION)
    _check_smooth(pairwise_cost, n_labels)
    V = _conv(pairwise_cost, energy_is_float, _SMOOTH_COST_PRECISION)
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


def _run(m, n_iter, algorithm):
    opt = "expansion" if algorithm == "expansion" else "swap"
    m.optimize(opt, max_cycles=(None if n_iter is None or n_iter < 0 else int(n_iter)), seed=0)
    return m.get_labels()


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
            max_arr = max(np.abs(unary_cost).max(),
                          np.abs(edge_weights).max() * pairwise_cost.max())
            down_weight_factor = max_arr + _SMALL_CONSTANT
        D = _conv(unary_cost / down_weight_factor, True, _UNARY_FLOAT_PRECISION)
    else:
        D = unary_cost.astype(np.intc)
    if edges.size:
        s1, s2 = edges[:, 0], edges[:, 1]
        if s1.min() < 0 or s1.max() >= n_sites or s2.min() < 0 or s2.max() >= n_sites:
            raise IndexOutOfBoundError()
    else:
        s1 = s2 = np.zeros(0, dtype=np.intc)
    if energy_is_float:
        W = _conv(edge_weights / down_weight_factor, True, _PAIRWISE_FLOAT_PRECISION)
    else:
        W = edge_weights.astype(np.intc)
    _check_smooth(pairwise_cost, n_labels)
    V = _conv(pairwise_cost, energy_is_float, _SMOOTH_COST_PRECISION)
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
