"""PyMaxflow-compatible names on libgcut: change ``import maxflow`` to
``from gcut.compat import maxflow``.

    g = maxflow.Graph[float]()
    nodeids = g.add_grid_nodes(img.shape)
    g.add_grid_edges(nodeids, 50)
    g.add_grid_tedges(nodeids, img, 255 - img)
    g.maxflow()
    seg = g.get_grid_segments(nodeids)

Graph[int] truncates capacities to integers (as PyMaxflow's GraphInt) and
returns an int flow; get_edge_count counts arcs (two per edge) as PyMaxflow does
(gcut.Graph counts edges).  Differences, on purpose:
* negative or NaN edge capacities raise gcut.InvalidArgument (PyMaxflow accepts
  them silently and solves something else); Graph[int] capacities from 2^53 on
  raise OverflowError (no longer exact in the library's doubles);
* unknown node ids raise gcut.RangeError, an IndexError and a RuntimeError (what
  PyMaxflow raises);
* get_segment / get_grid_segments before maxflow() raise gcut.MisuseError (a
  RuntimeError; PyMaxflow answers 0 there);
* node ids are the library's index type (int32 unless built with INDEX64);
* fastmin.aexpansion_grid rejects a binary term that is not a metric with
  gcut.NotRegularError (an expansion move would not be a graph cut), and grids of
  more than 3 dimensions;
* get_nx_graph and copy are not provided.
fastmin.aexpansion_grid / abswap_grid (also as `from gcut.compat.maxflow.fastmin
import ...`) run libgcut's multi-label optimizers; max_cycles None runs to
convergence, max_cycles <= 0 runs no cycle (the labels come back as they start).
"""

import sys as _sys
import types as _types

import numpy as np

from .. import _ffi
from ..graph import Graph as _Graph, vonNeumann_structure, moore_structure

__all__ = ["Graph", "GraphFloat", "GraphInt", "vonNeumann_structure", "moore_structure"]


class _Compat(_Graph):
    def get_edge_count(self):
        """Arcs, as PyMaxflow counts them: two per edge."""
        return 2 * _Graph.get_edge_count(self)

    get_edge_num = get_edge_count


class GraphFloat(_Compat):
    def __init__(self, est_node_num=0, est_edge_num=0):
        _Graph.__init__(self, est_node_num, est_edge_num)


class GraphInt(_Compat):
    """Integer capacities (truncated toward zero, as a C++ cast does)."""

    def __init__(self, est_node_num=0, est_edge_num=0):
        _Graph.__init__(self, est_node_num, est_edge_num)

    @staticmethod
    def _t(a, what="capacities"):
        return np.trunc(_ffi.as_real(a, what))

    @staticmethod
    def _t1(v, what):
        # trunc as the bulk calls do: GCUT_INF stays infinite (int(inf) would raise)
        return float(np.trunc(_ffi.real_arg(v, what)))

    def add_edge(self, i, j, capacity, rcapacity):
        return _Graph.add_edge(self, i, j, self._t1(capacity, "add_edge: capacity"),
                               self._t1(rcapacity, "add_edge: rcapacity"))

    def add_edges(self, i, j, capacity, rev_capacity=0):
        _Graph.add_edges(self, i, j, self._t(capacity), self._t(rev_capacity))

    def add_grid_edges(self, nodeids, weights=1, structure=None, symmetric=False, periodic=False):
        if structure is not None:
            structure = self._t(structure)
        w = np.asarray(weights, dtype=np.float64)
        if structure is None:
            w = self._t(w)
            _Graph.add_grid_edges(self, nodeids, w, None, symmetric, periodic)
            return
        # capacity = int(weight) * int(structure value), as PyMaxflow's int graph
        _Graph.add_grid_edges(self, nodeids, self._t(w), structure, symmetric, periodic)

    def add_tedge(self, i, cap_source, cap_sink):
        _Graph.add_tedge(self, i, self._t1(cap_source, "add_tedge: cap_source"),
                         self._t1(cap_sink, "add_tedge: cap_sink"))

    def add_tedges(self, i, cap_source, cap_sink):
        _Graph.add_tedges(self, i, self._t(cap_source), self._t(cap_sink))

    def add_grid_tedges(self, nodeids, sourcecaps, sinkcaps):
        _Graph.add_grid_tedges(self, nodeids, self._t(sourcecaps), self._t(sinkcaps))

    def maxflow(self, reuse_trees=False):
        return int(round(_Graph.maxflow(self, reuse_trees)))


Graph = {int: GraphInt, float: GraphFloat}


# ---- maxflow.fastmin: alpha-expansion / alpha-beta swap on grids ----------------

def energy_of_grid_labeling(unary, binary, labels):
    """sum_p unary[p, l_p] + sum over von Neumann neighbours of binary[l_p, l_q]."""
    unary, binary, labels = np.asarray(unary), np.asarray(binary), np.asarray(labels)
    e = np.take_along_axis(unary, labels[..., None].astype(np.intp), axis=-1).sum()
    for ax in range(labels.ndim):
        a = np.take(labels, range(1, labels.shape[ax]), axis=ax)
        b = np.take(labels, range(0, labels.shape[ax] - 1), axis=ax)
        e += binary[a, b].sum()
    return e


def _grid_move(unary, binary, max_cycles, labels, optimizer):
    from ..mrf import MRF
    unary = np.asarray(unary)
    if unary.ndim == 0:
        raise ValueError("The unary term cannot be a scalar")
    shape, L = unary.shape[:-1], unary.shape[-1]
    if len(shape) > 3:
        raise ValueError("gcut grids have at most 3 dimensions, got %d" % len(shape))
    if labels is None:
        labels = np.asarray(np.argmin(unary, axis=-1))
    elif not isinstance(labels, np.ndarray):
        raise TypeError("labels must be a numpy array (it is updated in place), not %s"
                        % type(labels).__name__)
    elif labels.shape != shape:
        raise ValueError("labels has shape %r, the grid %r" % (labels.shape, shape))
    if max_cycles is not None and max_cycles <= 0:
        return labels          # PyMaxflow: no cycle for max_cycles <= 0 (None: until convergence)
    dims = tuple(reversed(shape)) if shape else (1,)
    m = MRF(int(np.prod(shape)), int(L))
    try:
        m.set_data_costs(unary.reshape(-1, L))
        m.set_smooth_table(np.asarray(binary, dtype=np.float64))
        m.set_grid(dims, 6 if len(shape) == 3 else 4)
        m.set_labels(labels.reshape(-1))
        m.optimize(optimizer, max_cycles=max_cycles, seed=0)
        labels[...] = m.get_labels().reshape(shape)
    finally:
        m.close()
    return labels


def aexpansion_grid(unary, binary, max_cycles=None, labels=None):
    """PyMaxflow's fastmin.aexpansion_grid: unary (S1, ..., SN, L), binary (L, L)
    (a metric), von Neumann neighbourhood; labels (if given) are updated in place."""
    return _grid_move(unary, binary, max_cycles, labels, "expansion")


def abswap_grid(unary, binary, max_cycles=None, labels=None):
    """PyMaxflow's fastmin.abswap_grid (binary a semimetric)."""
    return _grid_move(unary, binary, max_cycles, labels, "swap")


# PyMaxflow's submodule, under both spellings: `maxflow.fastmin.aexpansion_grid` and
# `from gcut.compat.maxflow.fastmin import aexpansion_grid` (a module registered
# under its dotted name imports like a package's submodule)
fastmin = _types.ModuleType(__name__ + ".fastmin", "PyMaxflow's fastmin on libgcut's optimizers.")
fastmin.aexpansion_grid = aexpansion_grid
fastmin.abswap_grid = abswap_grid
fastmin.energy_of_grid_labeling = energy_of_grid_labeling
_sys.modules[fastmin.__name__] = fastmin


__all__ += ["aexpansion_grid", "abswap_grid", "energy_of_grid_labeling", "fastmin"]
