#!/usr/bin/env python3
"""Seeded generator of the max-flow benchmark graphs (thesis ch. 5 vision families).

Every graph is written twice, from the same arrays:
  build/bench/NAME.max  DIMACS max-flow text (s = node 1, t = node 2, graph node k = k+3;
                        the two arcs of an undirected edge are written on consecutive lines,
                        u->v first; zero-capacity arcs are omitted)
  build/bench/NAME.npz  the same graph as arrays for the Python peers (n, ts, tt, eu, ev, ec, er)
Files are cached: a graph is only generated when NAME.max (with its NAME.ok marker) is missing.

  scripts/gen_graphs.py --list
  scripts/gen_graphs.py [--out build/bench] [--data ../shared/data] NAME [NAME ...]

How each family is made is described in docs/benchmarks.md.  Inputs come from the read-only
data folder (default ../shared/data relative to the repo root); nothing is written there.
"""
import argparse
import gzip
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


# --------------------------------------------------------------------------- graph container

class G:
    """n non-terminal nodes; t-links ts (source->i), tt (i->sink); edges eu-ev with caps ec (u->v)
    and er (v->u).  All capacities are non-negative integers (int64)."""

    def __init__(self, n, ts, tt, eu, ev, ec, er, meta=""):
        self.n = int(n)
        self.ts = np.asarray(ts, np.int64)
        self.tt = np.asarray(tt, np.int64)
        keep = (np.asarray(ec) > 0) | (np.asarray(er) > 0)
        self.eu = np.asarray(eu, np.int64)[keep]
        self.ev = np.asarray(ev, np.int64)[keep]
        self.ec = np.asarray(ec, np.int64)[keep]
        self.er = np.asarray(er, np.int64)[keep]
        self.meta = meta
        assert self.ts.shape == (self.n,) and self.tt.shape == (self.n,)
        assert (self.ts >= 0).all() and (self.tt >= 0).all()
        assert (self.ec >= 0).all() and (self.er >= 0).all()


def tlinks_from_costs(cost_src_side, cost_sink_side):
    """A node on the sink side cuts s->i, so ts = cost of the sink label.  Subtract the common
    part (a constant of the energy) so that each node keeps one t-link."""
    a = np.asarray(cost_sink_side, np.int64)
    b = np.asarray(cost_src_side, np.int64)
    m = np.minimum(a, b)
    return a - m, b - m


# --------------------------------------------------------------------------- DIMACS writer

def _digits(col):
    """(rows, width) uint8 ASCII digits of a non-negative int column; leading zeros -> 0."""
    col = np.asarray(col, np.int64)
    mx = int(col.max()) if col.size else 0
    w = max(1, len(str(mx)))
    pw = 10 ** np.arange(w - 1, -1, -1, dtype=np.int64)
    d = (col[:, None] // pw[None, :]) % 10
    out = (d + 48).astype(np.uint8)
    lead = (col[:, None] < pw[None, :]) & (np.arange(w)[None, :] < w - 1)
    out[lead] = 0
    return out


def _lines(prefix, cols):
    rows = cols[0].shape[0]
    parts = [np.full((rows, len(prefix)), 0, np.uint8)]
    parts[0][:] = np.frombuffer(prefix.encode(), np.uint8)[None, :]
    for k, c in enumerate(cols):
        parts.append(_digits(c))
        sep = np.full((rows, 1), 10 if k == len(cols) - 1 else 32, np.uint8)
        parts.append(sep)
    buf = np.concatenate(parts, axis=1).ravel()
    return buf[buf != 0].tobytes()


def write_dimacs(g, path):
    n_arcs = int((g.ts > 0).sum() + (g.tt > 0).sum() + (g.ec > 0).sum() + (g.er > 0).sum())
    tmp = path + ".tmp"
    chunk = 1 << 21
    with open(tmp, "wb") as f:
        f.write(("c gcut benchmark graph: %s\n" % g.meta).encode())
        f.write(("c s = node 1, t = node 2, graph node k = DIMACS node k+3\n").encode())
        f.write(("p max %d %d\nn 1 s\nn 2 t\n" % (g.n + 2, n_arcs)).encode())
        ids = np.arange(g.n, dtype=np.int64) + 3
        for cap, src in ((g.ts, True), (g.tt, False)):
            sel = np.nonzero(cap > 0)[0]
            for a in range(0, sel.size, chunk):
                s = sel[a:a + chunk]
                if src:
                    f.write(_lines("a ", [np.ones(s.size, np.int64), ids[s], cap[s]]))
                else:
                    f.write(_lines("a ", [ids[s], np.full(s.size, 2, np.int64), cap[s]]))
        m = g.eu.size
        for a in range(0, m, chunk):
            u = g.eu[a:a + chunk] + 3
            v = g.ev[a:a + chunk] + 3
            c = g.ec[a:a + chunk]
            r = g.er[a:a + chunk]
            # interleave u->v (cap c) and v->u (cap r), dropping zero arcs
            fu = np.stack([u, v], 1).ravel()
            fv = np.stack([v, u], 1).ravel()
            fc = np.stack([c, r], 1).ravel()
            k = fc > 0
            f.write(_lines("a ", [fu[k], fv[k], fc[k]]))
    os.replace(tmp, path)
    return n_arcs


# --------------------------------------------------------------------------- helpers

def load_gray(path):
    from PIL import Image
    return np.asarray(Image.open(path).convert("L"), np.float64) / 255.0


def load_rgb(path):
    from PIL import Image
    return np.asarray(Image.open(path).convert("RGB"), np.float64)


def resize2d(a, h, w):
    """Bilinear resize of a 2-D (or 2-D x channels) array."""
    a = resize_axis(a, 0, h)
    return resize_axis(a, 1, w)


def resize_axis(a, axis, n):
    m = a.shape[axis]
    if m == n:
        return a
    x = (np.arange(n) + 0.5) * m / n - 0.5
    x = np.clip(x, 0, m - 1)
    i0 = np.floor(x).astype(np.int64)
    i1 = np.minimum(i0 + 1, m - 1)
    t = x - i0
    shape = [1] * a.ndim
    shape[axis] = n
    t = t.reshape(shape)
    return np.take(a, i0, axis=axis) * (1 - t) + np.take(a, i1, axis=axis) * t


def grid_pairs(shape, offsets):
    """(u, v, dist) for every pair p, p+off of a C-order grid, off in offsets (one per pair)."""
    idx = np.arange(int(np.prod(shape)), dtype=np.int64).reshape(shape)
    us, vs, ds = [], [], []
    for off in offsets:
        sl_u, sl_v = [], []
        for o, s in zip(off, shape):
            if o >= 0:
                sl_u.append(slice(0, s - o))
                sl_v.append(slice(o, s))
            else:
                sl_u.append(slice(-o, s))
                sl_v.append(slice(0, s + o))
        u = idx[tuple(sl_u)].ravel()
        v = idx[tuple(sl_v)].ravel()
        us.append(u)
        vs.append(v)
        ds.append(np.full(u.size, float(np.sqrt(np.dot(off, off)))))
    return np.concatenate(us), np.concatenate(vs), np.concatenate(ds)


def half_neighbourhood(ndim, full):
    """Offsets of N4/N6 (full=False) or N8/N26 (full=True), one per unordered pair."""
    import itertools
    offs = []
    for off in itertools.product((-1, 0, 1), repeat=ndim):
        if not any(off):
            continue
        if not full and sum(abs(o) for o in off) != 1:
            continue
        # keep the lexicographically positive half
        first = next(o for o in off if o != 0)
        if first > 0:
            offs.append(off)
    return offs


def contrast_weights(img_flat, u, v, dist, lam, sigma2=None):
    d2 = (img_flat[u] - img_flat[v]) ** 2
    if d2.ndim > 1:
        d2 = d2.sum(axis=1)
    if sigma2 is None:
        sigma2 = max(float(d2.mean()), 1e-12)
    w = lam * np.exp(-d2 / (2.0 * sigma2)) / dist
    return np.maximum(1, np.rint(w)).astype(np.int64)


def two_class_nll(x, lo_mask, scale, floor_sigma=0.02):
    """Negative log-likelihoods (integer, scaled) of x under Gaussians fitted to the two classes."""
    out = []
    for m in (lo_mask, ~lo_mask):
        mu = float(x[m].mean())
        sd = max(float(x[m].std()), floor_sigma)
        nll = 0.5 * ((x - mu) / sd) ** 2 + np.log(sd)
        out.append(nll)
    base = np.minimum(out[0], out[1])
    return [np.rint(np.minimum(o - base, 30.0) * scale).astype(np.int64) for o in out]


def otsu(x):
    h, edges = np.histogram(x, 256)
    p = h / h.sum()
    w = np.cumsum(p)
    mu = np.cumsum(p * edges[:-1])
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (mu[-1] * w - mu) ** 2 / (w * (1 - w))
    return edges[int(np.nanargmax(s))]


# --------------------------------------------------------------------------- families

def seg2d(data, size, full, seed):
    """2-D segmentation: scikit-image's camera.png resized to size^2 with Gaussian noise;
    t-links from a two-Gaussian intensity model (Otsu split), contrast-sensitive n-links."""
    rng = np.random.default_rng(seed)
    img = load_gray(os.path.join(data, "restoration", "camera.png"))
    img = resize2d(img, size, size)
    img = np.clip(img + rng.normal(0, 0.08, img.shape), 0, 1)
    thr = otsu(img)
    fg = img < thr  # the (dark) photographer and camera
    d_fg, d_bg = two_class_nll(img.ravel(), fg.ravel(), scale=2.0)
    ts, tt = tlinks_from_costs(d_fg, d_bg)
    u, v, dist = grid_pairs((size, size), half_neighbourhood(2, full))
    w = contrast_weights(img.ravel(), u, v, dist, lam=40.0)
    return G(size * size, ts, tt, u, v, w, w,
             "2-D segmentation %s %dx%d (camera.png + noise)" % ("N8" if full else "N4", size, size))


def read_nifti_gz(path):
    raw = gzip.open(path, "rb").read()
    dims = np.frombuffer(raw, np.int16, 8, 40)
    nx, ny, nz = int(dims[1]), int(dims[2]), int(dims[3])
    off = int(np.frombuffer(raw, np.float32, 1, 108)[0])
    vol = np.frombuffer(raw, np.uint8, nx * ny * nz, off).reshape(nz, ny, nx)
    return vol.astype(np.float64)


def seg3d(data, size, full, seed):
    """3-D segmentation of white matter in the MNI152 T1 volume (cropped to the brain and resampled
    to size^3, Gaussian noise added): t-links from two intensity Gaussians fitted on the WM
    probability map > 0.5 vs the rest, contrast-sensitive N6/N26 n-links."""
    rng = np.random.default_rng(seed)
    d = os.path.join(data, "volume", "mni152_2009a")
    t1 = read_nifti_gz(os.path.join(d, "mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz"))
    wm = read_nifti_gz(os.path.join(d, "mni_icbm152_wm_tal_nlin_sym_09a_converted.nii.gz"))
    nz = np.nonzero(t1 > 0)
    box = tuple(slice(max(0, int(a.min()) - 2), int(a.max()) + 3) for a in nz)
    t1, wm = t1[box], wm[box]
    for ax in range(3):
        t1 = resize_axis(t1, ax, size)
        wm = resize_axis(wm, ax, size)
    x = np.clip(t1 / 255.0 + rng.normal(0, 0.05, t1.shape), 0, 1)
    lab = (wm > 127).ravel()
    d_bg, d_fg = two_class_nll(x.ravel(), ~lab, scale=10.0)
    ts, tt = tlinks_from_costs(d_fg, d_bg)
    u, v, dist = grid_pairs((size,) * 3, half_neighbourhood(3, full))
    w = contrast_weights(x.ravel(), u, v, dist, lam=25.0 if full else 50.0)
    return G(size ** 3, ts, tt, u, v, w, w,
             "3-D segmentation %s %d^3 (MNI152 T1 white matter + noise)" % ("N26" if full else "N6", size))


def bt_costs(left, right, labels):
    """Birchfield-Tomasi-style sampling-insensitive absolute differences (grey), per label.
    Returns float array (labels, h, w) for disparities 0..labels-1 (left image reference)."""
    h, w = left.shape
    rm = 0.5 * (right + np.roll(right, 1, axis=1))
    rp = 0.5 * (right + np.roll(right, -1, axis=1))
    rmin = np.minimum(np.minimum(right, rm), rp)
    rmax = np.maximum(np.maximum(right, rm), rp)
    out = np.empty((labels, h, w))
    xs = np.arange(w)
    for dsp in range(labels):
        xr = np.clip(xs - dsp, 0, w - 1)
        lo, hi = rmin[:, xr], rmax[:, xr]
        out[dsp] = np.maximum(0, np.maximum(left - hi, lo - left))
    return out


def stereo_costs(data, name, labels, trunc=20.0):
    dd = os.path.join(data, "stereo", name)
    L = load_rgb(os.path.join(dd, "imL.png")).mean(axis=2)
    R = load_rgb(os.path.join(dd, "imR.png")).mean(axis=2)
    return np.minimum(bt_costs(L, R, labels), trunc), L


def layered(data, kind, seed):
    """Ishikawa / Roy-Cox layered graph for a convex (linear) prior: W x H x L nodes, L+1 labels.
    Column p: s->(p,1) = D_p(0), (p,k)->(p,k+1) = D_p(k), (p,L)->t = D_p(L), reverse column arcs
    'infinite' (a capacity larger than any column cut); (p,k)-(q,k) = lambda both ways (N4)."""
    rng = np.random.default_rng(seed)
    if kind == "tsukuba":
        L = 16
        cost, _ = stereo_costs(data, "tsukuba", L + 1)
        D = np.rint(cost * 3).astype(np.int64)          # (L+1, h, w)
        lam = 8
        meta = "layered stereo Tsukuba 384x288x16 (BT costs, 17 disparities, linear prior)"
    elif kind == "teddy":
        L = 60
        cost, _ = stereo_costs(data, "teddy", L + 1)
        D = np.rint(cost * 3).astype(np.int64)
        lam = 6
        meta = "layered stereo Teddy 450x375x60 (BT costs, 61 disparities, linear prior)"
    else:
        L = 128
        img = resize2d(load_gray(os.path.join(data, "restoration", "camera.png")), 256, 256)
        obs = np.clip(img * L + rng.normal(0, 12.0, img.shape), 0, L)
        levels = np.arange(L + 1, dtype=np.float64)[:, None, None]
        D = np.rint(np.minimum(np.abs(levels - obs[None]), 40.0) * 2).astype(np.int64)
        lam = 3
        meta = "layered restoration 256x256x128 (camera.png + noise, 129 levels, linear prior)"
    nl, h, w = D.shape
    assert nl == L + 1
    npx = h * w
    n = npx * L
    node = lambda k: np.arange(npx, dtype=np.int64) + k * npx   # layer k = 0..L-1 (node (p,k+1))
    ts = np.zeros(n, np.int64)
    tt = np.zeros(n, np.int64)
    ts[node(0)] = D[0].ravel()
    tt[node(L - 1)] = D[L].ravel()
    big = int(D.max()) * (L + 1) + 4 * lam * L + 1
    us, vs, cs, rs = [], [], [], []
    for k in range(L - 1):
        us.append(node(k)); vs.append(node(k + 1))
        cs.append(D[k + 1].ravel()); rs.append(np.full(npx, big, np.int64))
    pu, pv, _ = grid_pairs((h, w), half_neighbourhood(2, False))
    for k in range(L):
        us.append(pu + k * npx); vs.append(pv + k * npx)
        c = np.full(pu.size, lam, np.int64)
        cs.append(c); rs.append(c)
    return G(n, ts, tt, np.concatenate(us), np.concatenate(vs), np.concatenate(cs),
             np.concatenate(rs), meta)


def potts_move_graph(D, f, alpha, wgt, pu, pv):
    """Graph of the alpha-expansion move (thesis sec. 3.3, regular F2 construction).
    x_p = 1 (sink side) means p takes alpha.  D: (labels, npx) int costs, f: current labels,
    wgt: Potts weight per pair.  Returns (ts, tt, eu, ev, ec, er, const)."""
    npx = f.size
    ar = np.arange(npx)
    u0 = D[f, ar]            # cost of keeping
    u1 = D[alpha, ar]        # cost of alpha
    fp, fq = f[pu], f[pv]
    A = wgt * (fp != fq)
    B = wgt * (fp != alpha)
    C = wgt * (alpha != fq)
    # E = A + (C-A) x_p + (D-C) x_q + (B+C-A-D)(1-x_p) x_q, D = V(alpha, alpha) = 0
    c1 = np.zeros(npx, np.int64)  # cost added when x = 1
    c0 = np.zeros(npx, np.int64)  # cost added when x = 0
    c1 += u1
    c0 += u0
    cp = C - A
    np.add.at(c1, pu, np.maximum(cp, 0))
    np.add.at(c0, pu, np.maximum(-cp, 0))
    cq = -C
    np.add.at(c0, pv, -cq)          # (D - C) x_q = -C x_q  ==  C (1 - x_q) - C
    e = B + C - A                   # >= 0 for a metric
    assert (e >= 0).all()
    ts, tt = tlinks_from_costs(c0, c1)   # ts = cost when x = 1 (sink side), tt = cost when x = 0
    return ts, tt, pu, pv, e, np.zeros_like(e)


def expansion(data, kind, seed):
    """One alpha-expansion move graph of a Potts stereo energy, taken from a real run: expansion
    with PyMaxflow from f = 0 through labels 0..L/2-1 of the first cycle; the graph dumped is the
    move for alpha = L/2.  Tsukuba 384x288 (16 labels, BT costs).  1024x768: Teddy's BT cost
    volume (60 labels) and image bilinearly resized to 1024x768 (a faithful larger analogue)."""
    import maxflow
    rng = np.random.default_rng(seed)
    if kind == "tsukuba":
        labels = 16
        cost, img = stereo_costs(data, "tsukuba", labels)
        lam = 20
        meta = "alpha-expansion move, Potts stereo, Tsukuba 384x288, 16 labels, alpha=8 of cycle 1"
    else:
        labels = 60
        cost, img = stereo_costs(data, "teddy", labels)
        cost = np.stack([resize2d(c, 768, 1024) for c in cost])
        img = resize2d(img, 768, 1024)
        lam = 20
        meta = ("alpha-expansion move, Potts stereo, Teddy costs resized to 1024x768, 60 labels, "
                "alpha=30 of cycle 1")
    _, h, w = cost.shape
    npx = h * w
    D = np.rint(cost * 3).reshape(labels, npx).astype(np.int64)
    pu, pv, _ = grid_pairs((h, w), half_neighbourhood(2, False))
    gi = img.ravel()
    wgt = np.where(np.abs(gi[pu] - gi[pv]) < 8.0, 2 * lam, lam).astype(np.int64)  # KZ-style contrast
    f = np.zeros(npx, np.int64)
    alpha_dump = labels // 2
    for alpha in range(0, alpha_dump):
        ts, tt, eu, ev, ec, er = potts_move_graph(D, f, alpha, wgt, pu, pv)
        g = maxflow.Graph[int](npx, eu.size)
        ids = g.add_nodes(npx)
        g.add_edges(eu, ev, ec, er)
        g.add_grid_tedges(np.asarray(ids), ts, tt)
        g.maxflow()
        x = g.get_grid_segments(np.asarray(ids))  # True = sink side = take alpha
        f = np.where(x, alpha, f)
    ts, tt, eu, ev, ec, er = potts_move_graph(D, f, alpha_dump, wgt, pu, pv)
    return G(npx, ts, tt, eu, ev, ec, er, meta)


def shuffled(base_graph, seed):
    """The same graph with a random permutation of node ids (and of the edge order)."""
    rng = np.random.default_rng(seed)
    perm = rng.permutation(base_graph.n)            # old id -> new id
    inv = np.empty_like(perm)
    inv[perm] = np.arange(base_graph.n)
    eorder = rng.permutation(base_graph.eu.size)
    g = base_graph
    return G(g.n, g.ts[inv], g.tt[inv], perm[g.eu[eorder]], perm[g.ev[eorder]], g.ec[eorder],
             g.er[eorder], g.meta + ", node ids shuffled")


def knn_cloud(npts, k, seed):
    """Segmentation of a synthetic point cloud: points on a noisy sphere resting on a plane, plus
    clutter; kNN graph (k nearest within the 27 neighbouring cells of a uniform grid), weights
    exp(-d^2/2s^2); t-links from a noisy per-point 'colour' (object vs floor).  Node ids are in
    random order, as a scanner or another program would deliver them."""
    rng = np.random.default_rng(seed)
    n_s = npts // 3
    n_p = npts - n_s
    dirs = rng.normal(size=(n_s, 3))
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    sphere = dirs * 1.0 + np.array([0, 0, 1.0]) + rng.normal(0, 0.01, (n_s, 3))
    plane = np.c_[rng.uniform(-3, 3, n_p), rng.uniform(-3, 3, n_p), rng.normal(0, 0.01, n_p)]
    P = np.concatenate([sphere, plane])
    lab = np.r_[np.ones(n_s, bool), np.zeros(n_p, bool)]
    perm = rng.permutation(npts)
    P, lab = P[perm], lab[perm]
    colour = np.where(lab, 0.7, 0.3) + rng.normal(0, 0.25, npts)
    # grid bucketing
    area = 4 * np.pi + 36.0
    h = np.sqrt(area / npts * 2.0)  # about 2 points per cell on the surfaces
    cell = np.floor((P - P.min(0)) / h).astype(np.int64)
    dims = cell.max(0) + 1
    key = (cell[:, 0] * dims[1] + cell[:, 1]) * dims[2] + cell[:, 2]
    order = np.argsort(key, kind="stable")
    sk = key[order]
    cand = []
    import itertools
    for off in itertools.product((-1, 0, 1), repeat=3):
        c2 = cell + np.array(off)
        ok = ((c2 >= 0) & (c2 < dims)).all(1)
        k2 = (c2[:, 0] * dims[1] + c2[:, 1]) * dims[2] + c2[:, 2]
        lo = np.searchsorted(sk, k2, "left")
        hi = np.searchsorted(sk, k2, "right")
        cnt = np.where(ok, hi - lo, 0)
        mcap = 6
        for j in range(mcap):
            has = cnt > j
            cj = np.where(has, order[np.minimum(lo + j, npts - 1)], -1)
            cand.append(cj)
    C = np.stack(cand, 1)                       # (npts, 27*mcap)
    me = np.arange(npts)[:, None]
    valid = (C >= 0) & (C != me)
    d2 = np.where(valid, ((P[np.maximum(C, 0)] - P[:, None, :]) ** 2).sum(2), np.inf)
    kk = min(k, C.shape[1] - 1)
    nn = np.argpartition(d2, kk, axis=1)[:, :kk]
    nd = np.take_along_axis(d2, nn, 1)
    nj = np.take_along_axis(C, nn, 1)
    ui = np.repeat(np.arange(npts), kk)
    vj = nj.ravel()
    dd = nd.ravel()
    ok = np.isfinite(dd)
    ui, vj, dd = ui[ok], vj[ok], dd[ok]
    a, b = np.minimum(ui, vj), np.maximum(ui, vj)
    pair = a * npts + b
    pair, first = np.unique(pair, return_index=True)
    a, b, dd = a[first], b[first], dd[first]
    s2 = float(np.median(dd))
    w = np.maximum(1, np.rint(30.0 * np.exp(-dd / (2 * s2)))).astype(np.int64)
    d_bg, d_fg = two_class_nll(colour, ~lab, scale=10.0)
    ts, tt = tlinks_from_costs(d_fg, d_bg)
    return G(npts, ts, tt, a, b, w, w, "kNN point cloud %d points, k=%d, random order" % (npts, k))


# --------------------------------------------------------------------------- registry

def _registry():
    r = {}
    for s in (512, 1024, 2048):
        r["seg2d_n4_%d" % s] = (lambda d, s=s: seg2d(d, s, False, 1000 + s), "2-D N4 %d^2" % s)
        r["seg2d_n8_%d" % s] = (lambda d, s=s: seg2d(d, s, True, 2000 + s), "2-D N8 %d^2" % s)
    r["layer_384x288x16"] = (lambda d: layered(d, "tsukuba", 3), "layered 384x288x16")
    r["layer_450x375x60"] = (lambda d: layered(d, "teddy", 4), "layered 450x375x60")
    r["layer_256x256x128"] = (lambda d: layered(d, "restore", 5), "layered 256^2x128")
    r["expand_384x288"] = (lambda d: expansion(d, "tsukuba", 6), "expansion 384x288")
    r["expand_1024x768"] = (lambda d: expansion(d, "teddy", 7), "expansion 1024x768")
    r["seg3d_n6_128"] = (lambda d: seg3d(d, 128, False, 8), "3-D N6 128^3")
    r["seg3d_n26_128"] = (lambda d: seg3d(d, 128, True, 9), "3-D N26 128^3")
    r["seg3d_n6_256"] = (lambda d: seg3d(d, 256, False, 10), "3-D N6 256^3")
    # issue 7: arbitrary node order
    for base in ("seg2d_n4_1024", "seg2d_n8_1024", "seg2d_n4_2048", "seg3d_n6_128", "seg3d_n26_128"):
        r[base + "_shuf"] = (lambda d, b=base: shuffled(r[b][0](d), 77), r[base][1] + " shuffled")
    r["knn_500k"] = (lambda d: knn_cloud(500000, 10, 11), "kNN point cloud 500k, k=10")
    return r


REGISTRY = _registry()


def generate(name, out, data, quiet=False):
    """Path of NAME.max, generating it (and NAME.npz) if it is not cached."""
    if name not in REGISTRY:
        raise SystemExit("gen_graphs: unknown graph %r (see --list)" % name)
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, name + ".max")
    ok = os.path.join(out, name + ".ok")
    if os.path.exists(path) and os.path.exists(ok):
        return path
    t0 = time.time()
    g = REGISTRY[name][0](data)
    t1 = time.time()
    np.savez(os.path.join(out, name + ".npz"), n=np.int64(g.n), ts=g.ts, tt=g.tt,
             eu=g.eu.astype(np.int32 if g.n < 2**31 else np.int64),
             ev=g.ev.astype(np.int32 if g.n < 2**31 else np.int64), ec=g.ec, er=g.er)
    arcs = write_dimacs(g, path)
    with open(ok, "w") as f:
        f.write("nodes=%d edges=%d arcs=%d\n%s\n" % (g.n, g.eu.size, arcs, g.meta))
    if not quiet:
        print("gen_graphs: %s: %d nodes, %d edges, %d arcs (build %.1fs, write %.1fs)"
              % (name, g.n, g.eu.size, arcs, t1 - t0, time.time() - t1), file=sys.stderr)
    return path


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("names", nargs="*")
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "bench"))
    ap.add_argument("--data", default=os.path.join(ROOT, "..", "shared", "data"))
    ap.add_argument("--list", action="store_true")
    a = ap.parse_args()
    if a.list or not a.names:
        for k, (_, desc) in REGISTRY.items():
            print("%-22s %s" % (k, desc))
        return
    for nm in a.names:
        print(generate(nm, a.out, a.data))


if __name__ == "__main__":
    main()
