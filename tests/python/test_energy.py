"""gcut.Energy against brute-force enumeration on small random energies with
1-, 2- and 3-variable terms (individually non-regular in many cases)."""
import itertools

import numpy as np
import pytest

import gcut


def random_energy(rng, n, regular_bias):
    """Random terms as full tables; returns (terms1, terms2, terms3, const)."""
    t1 = [(int(x), rng.integers(-9, 10, 2).astype(float)) for x in rng.integers(0, n, n)]
    t2, t3 = [], []
    for _ in range(int(rng.integers(0, 2 * n)) if n >= 2 else 0):
        x, y = rng.choice(n, 2, replace=False)
        t = rng.integers(-9, 10, 4).astype(float)
        if rng.random() < regular_bias:       # push toward regular sums
            t[1] += 6
            t[2] += 6
        t2.append((int(x), int(y), t))
    if n >= 3:
        for _ in range(int(rng.integers(0, n))):
            x, y, z = rng.choice(n, 3, replace=False)
            t = rng.integers(-9, 10, 8).astype(float)
            if rng.random() < regular_bias:
                t[[1, 2, 4]] += 5      # E(single 1s) up, makes projections regular
                t[[3, 5, 6]] += 10
                t[7] += 10
            t3.append((int(x), int(y), int(z), t))
    return t1, t2, t3, float(rng.integers(-5, 5))


def table(n, t1, t2, t3, const):
    """E over all 2^n assignments; index bit k (from the left) = variable k."""
    X = np.array(list(itertools.product((0, 1), repeat=n)), dtype=int)
    E = np.full(len(X), const)
    for x, t in t1:
        E += t[X[:, x]]
    for x, y, t in t2:
        E += t[2 * X[:, x] + X[:, y]]
    for x, y, z, t in t3:
        E += t[4 * X[:, x] + 2 * X[:, y] + X[:, z]]
    return X, E


def brute_regular(n, X, E):
    """Every projection onto two variables regular (Kolmogorov-Zabih def. 3.6):
    for all i<j and all fixings of the others, E00 + E11 <= E01 + E10."""
    idx = {tuple(r): k for k, r in enumerate(X)}
    for i, j in itertools.combinations(range(n), 2):
        for r in X:
            if r[i] or r[j]:
                continue
            def at(a, b):
                s = r.copy()
                s[i], s[j] = a, b
                return E[idx[tuple(s)]]
            if at(0, 0) + at(1, 1) > at(0, 1) + at(1, 0) + 1e-9:
                return False
    return True


def build(n, t1, t2, t3, const, bulk):
    e = gcut.Energy()
    v = e.add_vars(n)
    assert list(v) == list(range(n))
    e.add_constant(const)
    if bulk:
        if t1:
            e.add_terms1([x for x, _ in t1], [t[0] for _, t in t1], [t[1] for _, t in t1])
        if t2:
            e.add_terms2([a[0] for a in t2], [a[1] for a in t2], np.array([a[2] for a in t2]))
        if t3:
            e.add_terms3([a[0] for a in t3], [a[1] for a in t3], [a[2] for a in t3],
                         np.array([a[3] for a in t3]))
    else:
        for x, t in t1:
            e.add_term1(x, *t)
        for x, y, t in t2:
            e.add_term2(x, y, *t)
        for x, y, z, t in t3:
            e.add_term3(x, y, z, *t)
    return e


@pytest.mark.parametrize("seed", range(300))
def test_random_energy_vs_brute_force(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 9))
    terms = random_energy(rng, n, regular_bias=0.8)
    X, E = table(n, *terms)
    e = build(n, *terms, bulk=bool(seed % 2))
    regular = brute_regular(n, X, E)
    assert e.is_regular() == regular
    if not regular:
        with pytest.raises(gcut.NotRegularError) as ei:
            e.minimize()
        assert str(ei.value)
        return
    val = e.minimize()
    assert val == E.min()
    x = e.values()
    assert x.dtype == np.uint8 and x.shape == (n,)
    assert [e.value(k) for k in range(n)] == list(x)
    # the minimiser really has the minimum energy (in our table and per the library)
    k = int(np.flatnonzero((X == x).all(axis=1))[0])
    assert E[k] == E.min()
    assert e.evaluate(x) == E.min()
    # evaluate agrees with the table everywhere
    for r in range(0, len(X), max(1, len(X) // 8)):
        assert e.evaluate(X[r]) == E[r]


def test_bulk_equals_scalar_and_numpy_shapes():
    rng = np.random.default_rng(5)
    n = 200
    t1 = [(k, rng.random(2) * 10) for k in range(n)]
    t2 = [(k, k + 1, np.array([0, 1.5, 1.5, 0]) * rng.random()) for k in range(n - 1)]
    a = build(n, t1, t2, [], 0.0, bulk=True)
    b = build(n, t1, t2, [], 0.0, bulk=False)
    assert a.minimize() == pytest.approx(b.minimize(), abs=1e-9)
    assert (a.values() == b.values()).all()


def test_reuse_after_adding_terms():
    rng = np.random.default_rng(11)
    n = 10
    e = gcut.Energy()
    e.add_vars(n)
    t1 = [(k, rng.integers(-5, 6, 2).astype(float)) for k in range(n)]
    t2 = [(k, (k + 1) % n, np.array([0, 3, 3, 0.0])) for k in range(n)]
    for x, t in t1:
        e.add_term1(x, *t)
    for x, y, t in t2:
        e.add_term2(x, y, *t)
    e.minimize()
    extra = [(k, rng.integers(-5, 6, 2).astype(float)) for k in range(0, n, 3)]
    for x, t in extra:
        e.add_term1(x, *t)
    v = e.minimize(reuse=True)
    X, E = table(n, t1 + extra, t2, [], 0.0)
    assert v == E.min()


def test_graph_size_of_constructions():
    """Thesis sec. 3.7: no extra node for pairwise terms, one per cubic triple."""
    e = gcut.Energy()
    e.add_vars(3)
    e.add_term2(0, 1, 0, 1, 1, 0)
    e.minimize()
    nodes, edges = e.graph_size()
    assert nodes == 3 and edges == 1
    e.add_term3(0, 1, 2, 0, 0, 0, 0, 0, 0, 0, -3)
    e.minimize()
    nodes, edges = e.graph_size()
    assert nodes == 4
