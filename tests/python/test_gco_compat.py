"""gcut.compat.gco against gco-wrapper itself, on the same arrays: same
argument handling (dtypes, errors, return shape/dtype) and energies."""
import numpy as np
import pytest

from gcut.compat import gco as gg

gco = pytest.importorskip("gco")


def problem(seed, float_costs=False):
    rng = np.random.default_rng(seed)
    h, w, L = (int(v) for v in (rng.integers(2, 9), rng.integers(2, 9), rng.integers(2, 6)))
    U = rng.integers(0, 20, (h, w, L)).astype(np.int32)
    a, b = np.meshgrid(np.arange(L), np.arange(L))
    kind = seed % 3
    if kind == 0:
        P = (1 - np.eye(L, dtype=np.int32)) * int(rng.integers(1, 8))
    elif kind == 1:
        P = np.minimum(np.abs(a - b), 2).astype(np.int32) * int(rng.integers(1, 5))
    else:
        P = np.abs(a - b).astype(np.int32)
    cv = rng.integers(0, 5, (h - 1, w)).astype(np.int32)
    ch = rng.integers(0, 5, (h, w - 1)).astype(np.int32)
    dr = dl = None
    if seed % 2:
        dr = rng.integers(0, 3, (h - 1, w - 1)).astype(np.int32)
        dl = rng.integers(0, 3, (h - 1, w - 1)).astype(np.int32)
    if float_costs:
        U = U / 7.0
        cv = cv * 0.37
        ch = ch * 0.37
    return U, P, cv, ch, dr, dl


def test_return_shape_dtype_and_semantics_of_weights():
    # a 1x3 row: a strong horizontal edge between sites 1 and 2 only
    U = np.array([[[0, 9], [5, 5], [9, 0]]], dtype=np.int32)        # (1, 3, 2)
    P = (1 - np.eye(2)).astype(np.int32)
    cv = np.zeros((0, 3), np.int32)
    ch = np.array([[0, 100]], np.int32)
    for mod in (gco, gg):
        lab = mod.cut_grid_graph(U, P, cv, ch)
        assert lab.dtype == np.intc and lab.shape == (3,)
        assert list(lab) == [0, 1, 1]
    # a column: cost_v couples (i, j) with (i+1, j)
    U = np.array([[[0, 9]], [[5, 5]], [[9, 0]]], dtype=np.int32)    # (3, 1, 2)
    cv = np.array([[100], [0]], np.int32)
    ch = np.zeros((3, 0), np.int32)
    for mod in (gco, gg):
        assert list(mod.cut_grid_graph(U, P, cv, ch)) == [0, 0, 1]


@pytest.mark.parametrize("mod", ["gco", "gcut"])
def test_same_errors_as_gco(mod):
    m = gco if mod == "gco" else gg
    U, P, cv, ch, _, _ = problem(3)
    with pytest.raises(Exception) as ei:
        m.cut_grid_graph(U.astype(np.uint8), P, cv, ch)              # unsupported dtype
    assert type(ei.value).__name__ == "DataTypeNotSupportedError"
    with pytest.raises(Exception) as ei:
        bad = P.copy()
        bad[0, 1] += 1
        m.cut_grid_graph(U, bad, cv, ch)                             # not symmetric
    assert type(ei.value).__name__ == "DataTypeNotSupportedError"
    with pytest.raises(Exception) as ei:
        m.cut_grid_graph(U, P[:-1, :-1], cv, ch)                     # wrong label count
    assert type(ei.value).__name__ == "ShapeMismatchError"
    with pytest.raises(AssertionError):
        m.cut_grid_graph(U, P, cv[:, :-1], ch)                       # wrong weight count
    edges = np.array([[0, 1], [1, 5]])
    with pytest.raises(Exception) as ei:
        m.cut_general_graph(edges, np.ones(2), np.zeros((4, 2)), 1 - np.eye(2))
    assert type(ei.value).__name__ == "IndexOutOfBoundError"


def test_non_metric_raises_instead_of_aborting():
    import gcut
    U, _, cv, ch, _, _ = problem(4)
    L = U.shape[2]
    a, b = np.meshgrid(np.arange(L), np.arange(L))
    P = ((a - b) ** 2).astype(np.int32)      # squared: not a metric for L >= 3
    if L >= 3:
        with pytest.raises(gcut.NotRegularError):
            gg.cut_grid_graph(U, P, cv, ch)
        gg.cut_grid_graph(U, P, cv, ch, algorithm="swap")   # semimetric: fine


@pytest.mark.parametrize("seed", range(40))
def test_two_labels_equal_gco(seed):
    """L = 2 with Potts: expansion is exact, so both reach the global minimum."""
    rng = np.random.default_rng(1000 + seed)
    h, w = (int(v) for v in rng.integers(2, 10, 2))
    U = rng.integers(0, 30, (h, w, 2)).astype(np.int32)
    P = (1 - np.eye(2, dtype=np.int32)) * int(rng.integers(1, 10))
    cv = rng.integers(0, 6, (h - 1, w)).astype(np.int32)
    ch = rng.integers(0, 6, (h, w - 1)).astype(np.int32)
    e_gco = gg.grid_energy(U, P, cv, ch, gco.cut_grid_graph(U, P, cv, ch))
    e_us = gg.grid_energy(U, P, cv, ch, gg.cut_grid_graph(U, P, cv, ch))
    assert e_us == e_gco


@pytest.mark.parametrize("alg", ["expansion", "swap"])
@pytest.mark.parametrize("float_costs", [False, True])
def test_random_grids_energy_vs_gco(alg, float_costs):
    """Same integer energy (after gco's conversions) on 120 random grids: in
    total no more than 1% above gco's, each within 1.5x (both are local
    minima of the same moves; ties are broken differently)."""
    tot_gco = tot_us = 0
    for seed in range(120):
        U, P, cv, ch, dr, dl = problem(seed, float_costs)
        l1 = gco.cut_grid_graph(U, P, cv, ch, dr, dl, algorithm=alg)
        l2 = gg.cut_grid_graph(U, P, cv, ch, dr, dl, algorithm=alg)
        assert l2.dtype == l1.dtype and l2.shape == l1.shape
        e1 = gg.grid_energy(U, P, cv, ch, l1, dr, dl)
        e2 = gg.grid_energy(U, P, cv, ch, l2, dr, dl)
        assert e2 <= 1.5 * e1 + 1e-9, seed
        tot_gco += e1
        tot_us += e2
    assert tot_us <= 1.01 * tot_gco, (tot_us, tot_gco)


@pytest.mark.parametrize("seed", range(30))
def test_general_graph_vs_gco(seed):
    rng = np.random.default_rng(500 + seed)
    n, L = int(rng.integers(3, 30)), int(rng.integers(2, 5))
    m = int(rng.integers(n, 3 * n))
    e = rng.integers(0, n, (m, 2))
    e.sort(axis=1)
    e = e[e[:, 0] < e[:, 1]]
    e = np.unique(e, axis=0)         # gco-wrapper 3.0.9 segfaults on repeated pairs
    U = rng.random((n, L)) * 10                      # float: gco's scaling path
    Wt = rng.random(len(e)) * 3
    P = (1 - np.eye(L)) * 2.0
    l1 = gco.cut_general_graph(e, Wt, U, P)
    l2 = gg.cut_general_graph(e, Wt, U, P)
    assert l1.dtype == l2.dtype and l1.shape == l2.shape == (n,)
    e1 = gg.general_energy(e, Wt, U, P, l1)
    e2 = gg.general_energy(e, Wt, U, P, l2)
    assert e2 <= 1.5 * e1 + 1e-9
    if L == 2:
        assert e2 == e1


def test_general_graph_integer_inputs_are_solved():
    """gco-wrapper's integer path truncates every cost to 0 (documented
    difference): gcut solves the energy as given."""
    e = np.array([(i, i + 1) for i in range(4)] + [(i, i + 5) for i in range(5)]
                 + [(i, i + 1) for i in range(5, 9)])
    U = np.zeros((10, 2), dtype=np.int64)
    U[5:, 0] = 10
    U[:5, 1] = 10
    P = (1 - np.eye(2, dtype=np.int64))
    lab = gg.cut_general_graph(e, np.ones(len(e), dtype=np.int64), U, P)
    assert list(lab) == [0] * 5 + [1] * 5
    # gco's own docstring example (float) agrees
    U = np.zeros((10, 2))
    U[5:, 0] = 1.
    U[:5, 1] = 1.
    P = (1 - np.eye(2)) * 0.5
    assert list(gg.cut_general_graph(e, np.array([1] * len(e)), U, P)) == [0] * 5 + [1] * 5
    assert list(gco.cut_general_graph(e, np.array([1] * len(e)), U, P)) == [0] * 5 + [1] * 5


def test_general_graph_repeated_pairs_are_summed():
    """(gco-wrapper crashes on these.)  Two copies of a pair act as one with the
    summed weight."""
    rng = np.random.default_rng(3)
    U = rng.integers(0, 10, (6, 3)).astype(np.int64)
    P = (1 - np.eye(3, dtype=np.int64)) * 3
    e1 = np.array([[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [0, 1], [2, 3]])
    w1 = np.array([1, 2, 1, 2, 1, 2, 3], dtype=np.int64)
    e2 = np.array([[0, 1], [1, 2], [2, 3], [3, 4], [4, 5]])
    w2 = np.array([3, 2, 4, 2, 1], dtype=np.int64)
    l1 = gg.cut_general_graph(e1, w1, U, P)
    l2 = gg.cut_general_graph(e2, w2, U, P)
    assert gg.general_energy(e1, w1, U, P, l1) == gg.general_energy(e2, w2, U, P, l2)


def test_gco_class_like_gco():
    rng = np.random.default_rng(9)
    n, L = 30, 3
    e = np.array([(i, i + 1) for i in range(n - 1)] + [(i, i + 5) for i in range(n - 5)])
    U = rng.integers(0, 20, (n, L)).astype(np.int32)
    W = rng.integers(1, 4, len(e)).astype(np.int32)
    P = ((1 - np.eye(L)) * 4).astype(np.int32)
    res = []
    for mod in (gco, gg):
        g = mod.GCO()
        g.create_general_graph(n, L)
        g.set_data_cost(U)
        g.set_all_neighbors(e[:, 0], e[:, 1], W)
        g.set_smooth_cost(P)
        g.init_label_at_site(0, 2)
        en = g.expansion()
        lab = g.get_labels()
        assert en == g.compute_energy() == g.compute_data_energy() + g.compute_smooth_energy()
        assert g.get_label_at_site(3) == lab[3]
        res.append((en, lab))
        with pytest.raises(Exception) as ei:
            g.set_site_data_cost(n, 0, 1)
        assert type(ei.value).__name__ == "IndexOutOfBoundError"
        g.destroy_graph()
    (e1, l1), (e2, l2) = res
    assert l1.dtype == l2.dtype and l1.shape == l2.shape
    assert e2 <= 1.2 * e1


@pytest.mark.parametrize("n_iter", [0, -2, -5, 1, 2, -1])
@pytest.mark.parametrize("alg", ["expansion", "swap"])
def test_iteration_counts_as_gco(n_iter, alg):
    """gco's n_iter: -1 until convergence, k > 0 at most k cycles, 0 and any other
    negative value no cycle (the starting labels, all 0, come back).  gcut took 0
    as 'until convergence'.  With fixed cycle counts the expansion labels are
    gco's own (same moves, same order, same ties)."""
    U, P, cv, ch, dr, dl = problem(4)
    got = gg.cut_grid_graph(U, P, cv, ch, dr, dl, n_iter=n_iter, algorithm=alg)
    ref = gco.cut_grid_graph(U, P, cv, ch, dr, dl, n_iter=n_iter, algorithm=alg)
    if n_iter == 0 or n_iter < -1:
        assert (got == 0).all() and (ref == 0).all()
    else:
        assert not (got == 0).all()        # the problem is not solved by label 0
    if alg == "expansion" and n_iter != -1:
        assert (got == ref).all()
    g = gg.GCO()
    g.create_general_graph(6, 2)
    g.set_data_cost(np.array([[5, 0]] * 6, np.int32))
    g.set_all_neighbors(np.arange(5), np.arange(1, 6), np.ones(5, np.int32))
    g.set_smooth_cost((1 - np.eye(2)).astype(np.int32))
    e = g.expansion(n_iter) if alg == "expansion" else g.swap(n_iter)
    moved = not (n_iter == 0 or n_iter < -1)
    assert e == (0 if moved else 30) and (g.get_labels() == (1 if moved else 0)).all()
