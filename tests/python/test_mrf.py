"""gcut.MRF through the binding: brute force on tiny problems, options,
progress callback and cancel, warm start."""
import itertools

import numpy as np
import pytest

import gcut


def brute(D, V, pairs, w):
    n, L = D.shape
    best, arg = np.inf, None
    for f in itertools.product(range(L), repeat=n):
        f = np.array(f)
        e = D[np.arange(n), f].sum() + sum(wk * V[f[a], f[b]] for (a, b), wk in zip(pairs, w))
        if e < best:
            best, arg = e, f
    return best, arg


def energy(D, V, pairs, w, f):
    return D[np.arange(len(f)), f].sum() + sum(wk * V[f[a], f[b]] for (a, b), wk in zip(pairs, w))


def tiny(seed, L=3):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 7))
    D = rng.integers(0, 10, (n, L)).astype(float)
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n) if rng.random() < 0.5]
    w = rng.integers(1, 4, len(pairs)).astype(float)
    return D, pairs, w


@pytest.mark.parametrize("seed", range(25))
def test_exact_convex_equals_brute_force(seed):
    L = 4
    D, pairs, w = tiny(seed, L)
    a, b = np.meshgrid(np.arange(L), np.arange(L))
    v = np.array([0, 1, 3, 6], float)               # convex in |a - b|
    V = v[np.abs(a - b)]
    m = gcut.MRF(len(D), L)
    m.set_data_costs(D)
    m.set_smooth_convex(v)
    if pairs:
        m.add_neighbors([p[0] for p in pairs], [p[1] for p in pairs], w)
    e = m.optimize("exact")
    best, _ = brute(D, V, pairs, w)
    assert e == best
    assert energy(D, V, pairs, w, m.get_labels()) == best == m.energy()


@pytest.mark.parametrize("seed", range(25))
def test_expansion_and_swap_bounds(seed):
    L = 3
    D, pairs, w = tiny(seed, L)
    V = (1 - np.eye(L)) * 2.0
    best, _ = brute(D, V, pairs, w)
    start = np.zeros(len(D), dtype=int)
    e0 = energy(D, V, pairs, w, start)
    for alg in ("expansion", "swap"):
        m = gcut.MRF(len(D), L)
        m.set_data_costs(D)
        m.set_smooth("potts", 2.0)
        if pairs:
            m.add_neighbors([p[0] for p in pairs], [p[1] for p in pairs], w)
        m.set_labels(start)
        e = m.optimize(alg, seed=seed + 1)
        lab = m.get_labels()
        assert lab.dtype == np.intc and lab.shape == (len(D),)
        assert e == energy(D, V, pairs, w, lab) <= e0
        assert e <= 2 * best + 1e-9                     # BVZ bound for Potts
        assert m.stat("cycles") >= 1


def test_progress_and_cancel():
    rng = np.random.default_rng(1)
    W, H, L = 20, 15, 5
    D = rng.random((W * H, L)) * 10
    seen = []

    def cb(cycle, label, e):
        seen.append(e)
        return False

    m = gcut.MRF(W * H, L)
    m.set_data_costs(D)
    m.set_smooth("potts", 1.0)
    m.set_grid((W, H), 4)
    e = m.optimize("expansion", progress=cb)
    assert seen and all(b <= a + 1e-9 for a, b in zip(seen, seen[1:]))
    assert seen[-1] == pytest.approx(e)

    m2 = gcut.MRF(W * H, L)
    m2.set_data_costs(D)
    m2.set_smooth("potts", 1.0)
    m2.set_grid((W, H), 4)
    start = m2.energy()
    with pytest.raises(gcut.Cancelled):
        m2.optimize("expansion", progress=lambda c, l, e: True)
    assert m2.energy() <= start                # best labeling so far is kept
    # an exception in the callback cancels instead of crossing the C frame
    m3 = gcut.MRF(W * H, L)
    m3.set_data_costs(D)
    m3.set_smooth("potts", 1.0)
    m3.set_grid((W, H), 4)
    with pytest.raises(gcut.Cancelled):
        m3.optimize("expansion", progress=lambda c, l, e: 1 / 0)
    # the exact optimizer too (it calls back once, after its max-flow; the exception
    # was lost and optimize returned normally), keeping its optimal labeling
    m4 = gcut.MRF(2, 2)
    m4.set_data_costs(np.array([[0.0, 5.0], [5.0, 0.0]]))
    m4.add_neighbors([0], [1])
    m4.set_smooth("linear", 1.0)
    with pytest.raises(gcut.Cancelled) as info:
        m4.optimize("exact", progress=lambda c, l, e: 1 / 0)
    assert isinstance(info.value.__cause__, ZeroDivisionError)
    assert list(m4.get_labels()) == [0, 1]


def test_float32_costs_and_grid_weights():
    rng = np.random.default_rng(2)
    W, H, L = 9, 7, 4
    D = rng.random((H * W, L)).astype(np.float32) * 5
    offs = gcut.grid_offsets(8)
    assert len(offs) == 4 and all(len(o) == 3 for o in offs)
    Wt = rng.random((len(offs), H * W)) * 2
    m = gcut.MRF(H * W, L)
    m.set_data_costs(D)
    m.set_smooth("linear", 1.0, 2.0)
    m.set_grid((W, H), 8, Wt)
    e = m.optimize("expansion")
    f = m.get_labels().reshape(H, W)
    # recompute with numpy: weight plane k couples p and p + offs[k]
    ref = D.reshape(H, W, L)[np.arange(H)[:, None], np.arange(W)[None, :], f].sum(dtype=np.float64)
    for k, (dx, dy, _) in enumerate(offs):
        for y in range(H):
            for x in range(W):
                X, Y = x + dx, y + dy
                if 0 <= X < W and 0 <= Y < H:
                    ref += Wt[k, y * W + x] * min(abs(int(f[y, x]) - int(f[Y, X])), 2)
    assert e == pytest.approx(ref, rel=1e-6)
