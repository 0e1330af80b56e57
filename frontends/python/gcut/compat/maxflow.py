"""PyMaxflow-compatible names on libgcut: change ``import maxflow`` to
``from gcut.compat import maxflow``.

    g = maxflow.Graph[float]()
    nodeids = g.add_grid_nodes(img.shape)
    g.add_grid_edges(nodeids, 50)
    g.add_grid_tedges(nodeids, img, 255 - img)
    g.maxflow()
    seg = g.get_grid_segments(nodeids)

Graph[int] truncates capacities to integers (as PyMaxflow's GraphInt) and
returns an int flow.  Differences: negative or NaN edge capacities and unknown
node ids raise gcut exceptions; get_edge_count counts
arcs (two per edge) as PyMaxflow does, gcut.Graph counts edges (PyMaxflow accepts negative capacities silently);
get_nx_graph and copy are not provided; periodic grids are supported.
"""

import numpy as np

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
    def _t(a):
        return np.trunc(np.asarray(a, dtype=np.float64))

    def add_edge(self, i, j, capacity, rcapacity):
        return _Graph.add_edge(self, i, j, int(capacity), int(rcapacity))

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
        _Graph.add_tedge(self, i, int(cap_source), int(cap_sink))

    def add_tedges(self, i, cap_source, cap_sink):
        _Graph.add_tedges(self, i, self._t(cap_source), self._t(cap_sink))

    def add_grid_tedges(self, nodeids, sourcecaps, sinkcaps):
        _Graph.add_grid_tedges(self, nodeids, self._t(sourcecaps), self._t(sinkcaps))

    def maxflow(self, reuse_trees=False):
        return int(round(_Graph.maxflow(self, reuse_trees)))


Graph = {int: GraphInt, float: GraphFloat}
