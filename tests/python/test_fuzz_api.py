"""Random (mostly bad) calls through the binding: every call either works or
raises a Python exception (GcutError, ValueError, TypeError, IndexError,
RuntimeError) -- never a crash -- and the objects stay usable."""
import numpy as np
import pytest

import gcut

OK_EXC = (gcut.GcutError, ValueError, TypeError, IndexError, RuntimeError, OverflowError)
VALUES = [0.0, 1.0, -1.0, 2.5, np.nan, np.inf, -np.inf, 1e300, -1e300, 7]
IDS = [0, 1, 2, -1, -2 ** 31, 2 ** 31 - 1, 2 ** 40, 5, 3]


def pick(rng, seq):
    return seq[int(rng.integers(0, len(seq)))]


@pytest.mark.parametrize("seed", range(20))
def test_graph_random_calls(seed):
    rng = np.random.default_rng(seed)
    g = gcut.Graph()
    g.add_nodes(4)
    for _ in range(60):
        op = int(rng.integers(0, 9))
        try:
            if op == 0:
                g.add_edge(pick(rng, IDS), pick(rng, IDS), pick(rng, VALUES), pick(rng, VALUES))
            elif op == 1:
                n = int(rng.integers(0, 5))
                g.add_edges([pick(rng, IDS) for _ in range(n)], [pick(rng, IDS) for _ in range(n)],
                            [pick(rng, VALUES) for _ in range(n)], pick(rng, VALUES))
            elif op == 2:
                g.add_tedge(pick(rng, IDS), pick(rng, VALUES), pick(rng, VALUES))
            elif op == 3:
                g.add_tedges(np.array([pick(rng, IDS)]), pick(rng, VALUES), pick(rng, VALUES))
            elif op == 4:
                g.maxflow(reuse_trees=bool(rng.integers(0, 2)))
            elif op == 5:
                g.get_segment(pick(rng, IDS))
            elif op == 6:
                g.add_nodes(int(pick(rng, [0, 1, 3, -1])))
            elif op == 7:
                g.set_edge_capacity(pick(rng, IDS), pick(rng, VALUES), pick(rng, VALUES))
            else:
                g.add_grid_edges(np.arange(4).reshape(2, 2), pick(rng, VALUES),
                                 symmetric=bool(rng.integers(0, 2)))
        except OK_EXC:
            pass
    # still usable: a clean graph of the same object's kind solves correctly
    g.reset()
    g.add_nodes(2)
    g.add_tedge(0, 2, 0)
    g.add_tedge(1, 0, 2)
    g.add_edge(0, 1, 1, 0)
    assert g.maxflow() == 1.0


@pytest.mark.parametrize("seed", range(20))
def test_energy_random_calls(seed):
    rng = np.random.default_rng(100 + seed)
    e = gcut.Energy()
    e.add_vars(3)
    for _ in range(60):
        op = int(rng.integers(0, 7))
        try:
            if op == 0:
                e.add_term1(pick(rng, IDS), pick(rng, VALUES), pick(rng, VALUES))
            elif op == 1:
                e.add_term2(pick(rng, IDS), pick(rng, IDS), *[pick(rng, VALUES) for _ in range(4)])
            elif op == 2:
                e.add_term3(pick(rng, IDS), pick(rng, IDS), pick(rng, IDS),
                            *[pick(rng, VALUES) for _ in range(8)])
            elif op == 3:
                e.add_terms2([pick(rng, IDS)], [pick(rng, IDS)],
                             np.array([[pick(rng, VALUES) for _ in range(4)]]))
            elif op == 4:
                e.minimize(reuse=bool(rng.integers(0, 2)))
            elif op == 5:
                e.value(pick(rng, IDS))
            else:
                e.evaluate([int(v) for v in rng.integers(0, 3, int(rng.integers(0, 5)))])
        except OK_EXC:
            pass
    e.reset()
    x = e.add_var()
    e.add_term1(x, 3, 1)
    assert e.minimize() == 1.0 and e.value(x) == 1


@pytest.mark.parametrize("seed", range(10))
def test_mrf_random_calls(seed):
    rng = np.random.default_rng(200 + seed)
    m = gcut.MRF(6, 3)
    for _ in range(40):
        op = int(rng.integers(0, 7))
        try:
            if op == 0:
                m.set_data_costs(np.full(int(pick(rng, [18, 17, 0])), pick(rng, VALUES)))
            elif op == 1:
                m.set_smooth(pick(rng, ["potts", "linear", "quadratic"]), pick(rng, VALUES),
                             pick(rng, VALUES))
            elif op == 2:
                m.add_neighbors([pick(rng, IDS)], [pick(rng, IDS)], [pick(rng, VALUES)])
            elif op == 3:
                m.set_labels(rng.integers(-1, 4, int(pick(rng, [6, 5]))))
            elif op == 4:
                m.optimize(pick(rng, ["expansion", "swap", "exact"]),
                           max_cycles=int(rng.integers(0, 3)))
            elif op == 5:
                m.set_grid((pick(rng, [2, 3, -1]), pick(rng, [3, 2])), pick(rng, [4, 8, 5, 6]))
            else:
                m.set_smooth_table(rng.integers(0, 3, (3, 3)).astype(float))
        except OK_EXC:
            pass
    m2 = gcut.MRF(2, 2)
    m2.set_data_costs([[0, 5], [5, 0]])
    m2.set_smooth("potts", 1.0)
    m2.add_neighbors([0], [1])
    assert m2.optimize("expansion") == 1.0
