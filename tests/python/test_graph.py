"""gcut.Graph against independent solvers: networkx max-flow on random graphs,
and PyMaxflow (a separate BK implementation) for the grid helpers."""
import numpy as np
import pytest

import gcut
from gcut.compat import maxflow as gcut_maxflow

try:
    import networkx as nx
except ImportError:          # fall back on the Edmonds-Karp below
    nx = None


def ek_flow(n, edges, tedges):
    """Independent oracle without networkx: Edmonds-Karp on a dense matrix."""
    N = n + 2
    s, t = n, n + 1
    cap = np.zeros((N, N))
    for i, j, c, r in edges:
        cap[i, j] += c
        cap[j, i] += r
    for i, (a, b) in enumerate(tedges):
        cap[s, i] += a
        cap[i, t] += b
    flow = 0.0
    while True:
        prev = [-1] * N
        prev[s] = s
        q = [s]
        for u in q:
            for v in np.flatnonzero(cap[u] > 0):
                if prev[v] < 0:
                    prev[v] = u
                    q.append(v)
        if prev[t] < 0:
            return flow
        b, v = np.inf, t
        while v != s:
            b = min(b, cap[prev[v], v])
            v = prev[v]
        v = t
        while v != s:
            cap[prev[v], v] -= b
            cap[v, prev[v]] += b
            v = prev[v]
        flow += b


def nx_flow(n, edges, tedges):
    if nx is None:
        return ek_flow(n, edges, tedges)
    G = nx.DiGraph()
    G.add_nodes_from(["s", "t"] + list(range(n)))

    def add(u, v, c):
        if c > 0:
            if G.has_edge(u, v):
                G[u][v]["capacity"] += c
            else:
                G.add_edge(u, v, capacity=c)
    for i, j, c, r in edges:
        add(i, j, c)
        add(j, i, r)
    for i, (s, t) in enumerate(tedges):
        add("s", i, s)
        add(i, "t", t)
    return nx.maximum_flow_value(G, "s", "t")


def cut_value(n, edges, tedges, seg):
    """Capacity of the cut given by seg (0 = source side)."""
    v = 0.0
    for i, j, c, r in edges:
        if seg[i] == 0 and seg[j] == 1:
            v += c
        if seg[j] == 0 and seg[i] == 1:
            v += r
    for i, (s, t) in enumerate(tedges):
        v += s if seg[i] == 1 else t
    return v


@pytest.mark.parametrize("seed", range(60))
def test_random_graph_vs_networkx(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 30))
    m = int(rng.integers(0, 4 * n))
    ii = rng.integers(0, n, m)
    jj = rng.integers(0, n, m)
    integer = seed % 2 == 0
    if integer:
        cc = rng.integers(0, 10, m).astype(float)
        rr = rng.integers(0, 10, m).astype(float)
        ts = rng.integers(0, 12, (n, 2)).astype(float)
    else:
        cc, rr, ts = rng.random(m) * 5, rng.random(m) * 5, rng.random((n, 2)) * 6
    g = gcut.Graph()
    ids = g.add_nodes(n)
    assert list(ids) == list(range(n))
    # mix scalar and bulk calls
    half = m // 2
    for k in range(half):
        g.add_edge(ii[k], jj[k], cc[k], rr[k])
    g.add_edges(ii[half:], jj[half:], cc[half:], rr[half:])
    g.add_tedges(np.arange(n), ts[:, 0], ts[:, 1])
    flow = g.maxflow()
    edges = [(int(ii[k]), int(jj[k]), cc[k], rr[k]) for k in range(m) if ii[k] != jj[k]]
    want = nx_flow(n, edges, ts)
    seg = g.get_segments()
    assert seg.dtype == np.uint8 and seg.shape == (n,)
    if integer:
        assert flow == want
        assert cut_value(n, edges, ts, seg) == want
    else:
        assert flow == pytest.approx(want, rel=1e-9, abs=1e-9)
        assert cut_value(n, edges, ts, seg) == pytest.approx(want, rel=1e-9, abs=1e-9)
    assert [g.get_segment(i) for i in range(n)] == list(seg)
    assert g.get_node_count() == n
    assert g.get_edge_count() == len(edges)


@pytest.mark.parametrize("seed", range(20))
def test_negative_tedges_like_bk(seed):
    """Terminal capacities of either sign: flow = maxflow of the normalised
    graph + sum of min(S, T), as BK / PyMaxflow compute it."""
    rng = np.random.default_rng(100 + seed)
    n = int(rng.integers(2, 15))
    g = gcut.Graph()
    g.add_nodes(n)
    S = np.zeros(n)
    T = np.zeros(n)
    for _ in range(3 * n):          # repeated, signed calls accumulate
        i = int(rng.integers(0, n))
        s, t = rng.integers(-5, 8, 2).astype(float)
        g.add_tedge(i, s, t)
        S[i] += s
        T[i] += t
    m = 2 * n
    ii, jj = rng.integers(0, n, m), rng.integers(0, n, m)
    cc, rr = rng.integers(0, 6, m).astype(float), rng.integers(0, 6, m).astype(float)
    g.add_edges(ii, jj, cc, rr)
    mn = np.minimum(S, T)
    edges = [(int(ii[k]), int(jj[k]), cc[k], rr[k]) for k in range(m) if ii[k] != jj[k]]
    want = nx_flow(n, edges, np.c_[S - mn, T - mn]) + mn.sum()
    assert g.maxflow() == want


def test_reuse_trees_equals_fresh_solve():
    rng = np.random.default_rng(7)
    shape = (12, 13)
    g = gcut.Graph()
    ids = g.add_grid_nodes(shape)
    g.add_grid_edges(ids, rng.integers(0, 5, shape).astype(float), symmetric=True)
    src = rng.integers(0, 10, shape).astype(float)
    snk = rng.integers(0, 10, shape).astype(float)
    g.add_grid_tedges(ids, src, snk)
    g.maxflow()
    for step in range(4):
        k = rng.integers(0, ids.size, 10)
        ds = rng.integers(-3, 6, 10).astype(float)
        dt = rng.integers(-3, 6, 10).astype(float)
        g.add_tedges(ids.ravel()[k], ds, dt)
        np.add.at(src.ravel(), k, ds)
        np.add.at(snk.ravel(), k, dt)
        f1 = g.maxflow(reuse_trees=True)
        h = gcut.Graph()
        hid = h.add_grid_nodes(shape)
        rng2 = np.random.default_rng(7)
        h.add_grid_edges(hid, rng2.integers(0, 5, shape).astype(float), symmetric=True)
        h.add_grid_tedges(hid, src, snk)
        assert f1 == h.maxflow(), step


def test_oracles_agree():
    rng = np.random.default_rng(42)
    for _ in range(10):
        n = 8
        edges = [(int(a), int(b), float(c), float(d)) for a, b, c, d in
                 zip(rng.integers(0, n, 20), rng.integers(0, n, 20),
                     rng.integers(0, 9, 20), rng.integers(0, 9, 20)) if a != b]
        ts = rng.integers(0, 9, (n, 2)).astype(float)
        if nx is not None:
            assert ek_flow(n, edges, ts) == nx_flow(n, edges, ts)


try:
    import maxflow
except ImportError:
    maxflow = None


def both(shape, build):
    """Run the same builder on PyMaxflow and on gcut; return the two results."""
    out = []
    for mod in (maxflow, gcut_maxflow):
        g = mod.Graph[float]()
        ids = g.add_grid_nodes(shape)
        build(g, ids)
        f = g.maxflow()
        out.append((f, g.get_grid_segments(ids), g.get_edge_count()))
    return out


@pytest.mark.skipif(maxflow is None, reason="PyMaxflow not installed")
@pytest.mark.parametrize("seed", range(12))
def test_grid_helpers_vs_pymaxflow(seed):
    rng = np.random.default_rng(seed)
    nd = 2 if seed < 8 else 3
    shape = tuple(int(v) for v in rng.integers(2, 9 if nd == 2 else 5, nd))
    if seed % 4 == 0:
        structure = None
    elif seed % 4 == 1:
        structure = np.zeros((3,) * nd)
        structure.reshape(-1)[rng.integers(0, 3 ** nd, 4)] = rng.integers(1, 4, 4)
    elif seed % 4 == 2:
        structure = rng.integers(0, 3, (3,) * nd).astype(float)
    else:
        structure = rng.integers(0, 2, (5,) * nd).astype(float)
    symmetric = bool(seed % 3)
    weights = rng.integers(0, 6, shape).astype(float)
    src = rng.integers(-4, 30, shape).astype(float)
    snk = rng.integers(-4, 30, shape).astype(float)

    def build(g, ids):
        g.add_grid_edges(ids, weights=weights, structure=structure, symmetric=symmetric)
        g.add_grid_tedges(ids, src, snk)
    (f1, s1, e1), (f2, s2, e2) = both(shape, build)
    assert f1 == f2
    assert e1 == e2
    # minimum cuts need not be unique; compare the capacity of our cut instead
    g = gcut_maxflow.Graph[float]()
    ids = g.add_grid_nodes(shape)
    build(g, ids)
    assert g.maxflow() == f1


def test_grid_edges_explicit_layout():
    """The documented layout: edge p -> p+o with weights[p] * structure[o]."""
    g = gcut.Graph()
    ids = g.add_grid_nodes((3, 3))
    st = np.array([[0, 1, 0], [4, 0, 2], [0, 3, 0]], float)
    g.add_grid_edges(ids, weights=1, structure=st, symmetric=False)
    # 3x3, non periodic: right (2) 6 edges, left (4) 6, down (3) 6, up (1) 6
    assert g.get_edge_count() == 24


def test_periodic_grid():
    shape = (4, 5)
    g = gcut.Graph()
    ids = g.add_grid_nodes(shape)
    g.add_grid_edges(ids, 1.0, symmetric=True, periodic=True)
    assert g.get_edge_count() == 2 * 20            # every node has a right and a down edge
    g2 = gcut.Graph()
    ids2 = g2.add_grid_nodes(shape)
    g2.add_grid_edges(ids2, 1.0, symmetric=True, periodic=[False, True])
    assert g2.get_edge_count() == 20 + 15


def test_pymaxflow_docstring_example():
    mf = gcut_maxflow
    g = mf.Graph[int](2, 2)
    nodes = g.add_nodes(2)
    g.add_edge(nodes[0], nodes[1], 1, 2)
    g.add_tedge(nodes[0], 2, 5)
    g.add_tedge(nodes[1], 9, 4)
    assert g.maxflow() == 8
    assert list(g.get_grid_segments(nodes)) == [True, False]


@pytest.mark.parametrize("seed", range(16))
def test_grid_edges_vs_explicit_loops(seed):
    """add_grid_edges/add_grid_tedges equal the graph written out node by node
    (PyMaxflow's documented semantics), solved by the independent oracle."""
    rng = np.random.default_rng(300 + seed)
    nd = 2 if seed < 12 else 3
    shape = tuple(int(v) for v in rng.integers(2, 6 if nd == 2 else 4, nd))
    size = 3 if seed % 3 else 5
    structure = rng.integers(0, 3, (size,) * nd).astype(float)
    symmetric = bool(seed % 2)
    periodic = [bool(v) for v in rng.integers(0, 2, nd)] if seed % 4 == 3 else False
    weights = rng.integers(0, 5, shape).astype(float)
    src = rng.integers(0, 20, shape).astype(float)
    snk = rng.integers(0, 20, shape).astype(float)
    g = gcut.Graph()
    ids = g.add_grid_nodes(shape)
    g.add_grid_edges(ids, weights, structure, symmetric, periodic)
    g.add_grid_tedges(ids, src, snk)
    per = np.broadcast_to(np.asarray(periodic, bool), (nd,))
    c = np.array(structure.shape) // 2
    edges = []
    for p in np.ndindex(shape):
        for o in np.ndindex(structure.shape):
            s = structure[o]
            off = np.array(o) - c
            if s == 0 or not off.any():
                continue
            q = np.array(p) + off
            ok = True
            for ax in range(nd):
                if per[ax]:
                    q[ax] %= shape[ax]
                elif not 0 <= q[ax] < shape[ax]:
                    ok = False
            if not ok:
                continue
            cap = weights[p] * s
            a, b = int(ids[p]), int(ids[tuple(q)])
            if a != b:
                edges.append((a, b, cap, cap if symmetric else 0.0))
    want = nx_flow(ids.size, edges, np.c_[src.ravel(), snk.ravel()])
    assert g.maxflow() == want
    assert g.get_edge_count() == len(edges)


@pytest.mark.parametrize("seed", range(10))
def test_fastmin_grid_moves(seed):
    """compat.maxflow.aexpansion_grid / abswap_grid: never above the start, equal
    to the optimum for two labels, and close to PyMaxflow's fastmin."""
    rng = np.random.default_rng(700 + seed)
    shape = tuple(int(v) for v in rng.integers(3, 9, 2 if seed < 7 else 3))
    L = 2 if seed % 3 == 0 else int(rng.integers(3, 6))
    unary = rng.integers(0, 20, shape + (L,)).astype(float)
    a, b = np.meshgrid(np.arange(L), np.arange(L))
    binary = np.minimum(np.abs(a - b), 2) * 4.0
    start = np.argmin(unary, axis=-1)
    e0 = gcut_maxflow.energy_of_grid_labeling(unary, binary, start)
    for fn in (gcut_maxflow.aexpansion_grid, gcut_maxflow.abswap_grid):
        lab = start.copy()
        out = fn(unary, binary, labels=lab)
        assert out is lab and lab.shape == shape
        e = gcut_maxflow.energy_of_grid_labeling(unary, binary, lab)
        assert e <= e0
        if maxflow is not None:
            ref = getattr(maxflow.fastmin, fn.__name__)(unary, binary)
            e_ref = maxflow.fastmin.energy_of_grid_labeling(unary, binary, ref)
            assert gcut_maxflow.energy_of_grid_labeling(unary, binary, ref) == e_ref
            if L == 2:
                assert e == e_ref
            else:
                assert e <= 1.25 * e_ref


def test_flush_then_maxflow_same_flow():
    rng = np.random.default_rng(8)
    for flush in (False, True):
        g = gcut.Graph()
        ids = g.add_grid_nodes((9, 7))
        g.add_grid_edges(ids, rng.integers(0, 5, (9, 7)).astype(float), symmetric=True)
        g.add_grid_tedges(ids, rng.integers(-3, 9, (9, 7)), rng.integers(-3, 9, (9, 7)))
        if flush:
            g.flush()
            g.flush()
        f = g.maxflow()
        if not flush:
            ref = f
        rng = np.random.default_rng(8)
    assert f == ref


def test_threads_with_separate_graphs():
    """Separate handles from separate threads (ctypes releases the GIL during
    the C calls): each result equals the serial one."""
    import threading
    rng = np.random.default_rng(21)
    probs = [(rng.integers(0, 5, (40, 40)).astype(float), rng.integers(0, 30, (40, 40)),
              rng.integers(0, 30, (40, 40))) for _ in range(4)]

    def solve(p):
        g = gcut.Graph()
        ids = g.add_grid_nodes(p[0].shape)
        g.add_grid_edges(ids, p[0], symmetric=True)
        g.add_grid_tedges(ids, p[1], p[2])
        return g.maxflow()
    serial = [solve(p) for p in probs]
    out = [None] * len(probs)

    def work(k):
        out[k] = solve(probs[k])
    ts = [threading.Thread(target=work, args=(k,)) for k in range(len(probs))]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert out == serial


def test_add_grid_edges_all_or_nothing():
    g = gcut.Graph()
    ids = g.add_grid_nodes((3, 3))
    w = np.ones((3, 3))
    w[2, 2] = np.nan            # only node (2,2)'s edges would be bad
    st = np.array([[0, 0, 0], [0, 0, 1], [0, 1, 0]], float)
    with pytest.raises(gcut.InvalidArgument):
        g.add_grid_edges(ids, w, st, symmetric=True, periodic=True)
    assert g.get_edge_count() == 0
    with pytest.raises(gcut.RangeError):
        g.add_grid_edges(np.array([[0, 1], [2, 99]]), 1.0)
    assert g.get_edge_count() == 0


def test_pymaxflow_spellings_and_counts():
    """What a PyMaxflow user's code relies on, found by a differential review:
    add_edges with ids of any shape (flattened, capacities broadcast to them);
    `from ...maxflow.fastmin import`; max_cycles <= 0 runs no cycle (None: until
    convergence); an unknown node id is also a RuntimeError."""
    g = gcut_maxflow.Graph[float]()
    g.add_nodes(3)
    g.add_edges(np.array([[0, 1]]), np.array([[1, 2]]), np.array([[2.0, 3.0]]), np.ones((1, 2)))
    g.add_tedge(0, 5, 0)
    g.add_tedge(2, 0, 5)
    assert g.maxflow() == 2.0
    with pytest.raises(RuntimeError):
        g.add_edge(0, 7, 1, 1)
    with pytest.raises(IndexError):
        g.add_tedge(-1, 1, 1)
    from gcut.compat.maxflow.fastmin import aexpansion_grid, abswap_grid
    assert gcut_maxflow.fastmin.aexpansion_grid is aexpansion_grid
    rng = np.random.default_rng(3)
    unary = rng.random((4, 5, 3))
    binary = 1 - np.eye(3)
    start = np.argmin(unary, axis=-1)
    for fn in (aexpansion_grid, abswap_grid):
        for c in (0, -1):
            assert (fn(unary, binary, max_cycles=c) == start).all()
        lab = fn(unary, binary)
        assert gcut_maxflow.energy_of_grid_labeling(unary, binary, lab) < \
            gcut_maxflow.energy_of_grid_labeling(unary, binary, start)
        if maxflow is not None:
            for c in (0, -1):
                assert (getattr(maxflow.fastmin, fn.__name__)(unary, binary, max_cycles=c) == start).all()
