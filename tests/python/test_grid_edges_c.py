"""Graph.add_grid_edges through gcut_graph_add_grid_edges (the C grid builder)
against the general path (edge arrays + gcut_graph_add_edges): the same edge
count, flow, segments and flow on every edge id, on random 1-3-D grids and
structures (incl. 3x3x3 Moore = N26), symmetric or not, with zero weights,
nodes before and after the grid, and the int graph of gcut.compat.maxflow."""
import numpy as np
import pytest

import gcut
from gcut import _ffi
from gcut.compat import maxflow as gmf

pytestmark = pytest.mark.skipif(not _ffi.has("gcut_graph_add_grid_edges"),
                                reason="libgcut without gcut_graph_add_grid_edges")


def _build(use_c, shape, weights, structure, symmetric, ts, tt, pre, post, cls=gcut.Graph):
    g = cls()
    g._grid_c = use_c
    calls = []
    orig = g._add_grid_edges_c

    def spy(*a):
        r = orig(*a)
        calls.append(r)
        return r
    g._add_grid_edges_c = spy
    if pre:
        g.add_nodes(pre)
    ids = g.add_grid_nodes(shape)
    if post:
        g.add_nodes(post)
    g.add_grid_edges(ids, weights, structure, symmetric)
    g.add_grid_tedges(ids, ts, tt)
    return g, ids, calls


def _random_case(rng):
    nd = int(rng.integers(1, 4))
    shape = tuple(int(rng.integers(1, 7 if nd == 3 else 10)) for _ in range(nd))
    kind = int(rng.integers(0, 4))
    if kind == 0:
        structure = None
    elif kind == 1:
        structure = gcut.moore_structure(nd, directed=bool(rng.integers(0, 2)))
    else:
        k = 3 if kind == 2 else 5
        structure = (rng.random((k,) * nd) < 0.4) * rng.integers(1, 4, (k,) * nd).astype(float)
    weights = rng.integers(0, 5, shape).astype(float)
    if rng.integers(0, 3) == 0:
        weights = float(rng.integers(0, 4))
    ts = rng.integers(0, 20, shape).astype(float)
    tt = rng.integers(0, 20, shape).astype(float)
    return shape, weights, structure, bool(rng.integers(0, 2)), ts, tt


@pytest.mark.parametrize("seed", range(60))
def test_grid_c_equals_general_path(seed):
    rng = np.random.default_rng(7000 + seed)
    shape, weights, structure, symmetric, ts, tt = _random_case(rng)
    pre, post = int(rng.integers(0, 3)), int(rng.integers(0, 3))
    a, ids, calls_a = _build(True, shape, weights, structure, symmetric, ts, tt, pre, post)
    b, _, calls_b = _build(False, shape, weights, structure, symmetric, ts, tt, pre, post)
    assert calls_a in ([True], [])         # the C path ran (or there was nothing to add)
    assert calls_b == []
    assert a.get_edge_count() == b.get_edge_count()
    assert a.maxflow() == b.maxflow()
    assert np.array_equal(a.get_grid_segments(ids), b.get_grid_segments(ids))
    fa = a.get_edge_flows()
    assert fa.shape == (a.get_edge_count(),)
    for e in range(a.get_edge_count()):
        assert a.edge_flow(e) == b.edge_flow(e)
        assert fa[e] == a.edge_flow(e)[0]


def test_grid_c_int_graph_and_fallbacks():
    rng = np.random.default_rng(5)
    shape = (6, 7)
    w = rng.random(shape) * 9
    ts, tt = rng.random(shape) * 30, rng.random(shape) * 30
    res = []
    for use_c in (True, False):
        g, ids, calls = _build(use_c, shape, w, None, True, ts, tt, 0, 0, cls=gmf.Graph[int])
        res.append((g.get_edge_count(), g.maxflow(), g.get_grid_segments(ids).tolist()))
        assert calls == ([True] if use_c else [])
    assert res[0] == res[1]
    # periodic axes and non-run ids take the general path
    g = gcut.Graph()
    ids = g.add_grid_nodes((3, 4))
    calls = []
    orig = g._add_grid_edges_c
    g._add_grid_edges_c = lambda *a: calls.append(orig(*a)) or calls[-1]
    g.add_grid_edges(ids, 1.0, symmetric=True, periodic=True)
    g.add_grid_edges(ids.T, 1.0, symmetric=True)
    g.add_grid_edges(ids, 1.0, symmetric=True, periodic=[True, False],
                     structure=np.array([[0, 0, 0], [0, 0, 1], [0, 0, 0]]))
    assert calls == [False, False, True]
    assert g.get_edge_count() == 3 * 4 * 2 + (4 * 2 + 3 * 3) + 3 * 3


def test_grid_c_bad_weights_all_or_nothing():
    g = gcut.Graph()
    ids = g.add_grid_nodes((3, 3))
    w = np.ones((3, 3))
    w[1, 1] = np.nan
    with pytest.raises(gcut.InvalidArgument, match="add_grid_edges"):
        g.add_grid_edges(ids, w, symmetric=True)
    w[1, 1] = -1
    with pytest.raises(gcut.InvalidArgument):
        g.add_grid_edges(ids, w, symmetric=False)
    assert g.get_edge_count() == 0
    w[1, 1] = 1
    w[2, 2] = np.nan            # bottom-right node: no forward neighbour, never read
    g.add_grid_edges(ids, w, symmetric=True)
    assert g.get_edge_count() == 12
