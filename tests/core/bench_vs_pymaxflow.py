#!/usr/bin/env python3
"""Core max-flow timing vs PyMaxflow (Kolmogorov's maxflow 3.0x), same graphs.

Not a unit test (timings): run by hand, e.g.
    make build/tests/bench_core && python3 tests/core/bench_vs_pymaxflow.py [--size 1024] [--reps 3]
    python3 tests/core/bench_vs_pymaxflow.py --only-dimacs --dimacs build/bench/seg2d_n4_1024.max ...
(the second form times graphs made by scripts/gen_graphs.py; PyMaxflow reads their .npz twin).
The full peer comparison (Boost, OR-tools, pseudoflow, the CLI) is scripts/bench_maxflow.py.
Generates seeded segmentation-like 2-D grids (N4, N8) and layered (Ishikawa-like)
graphs, times max-flow only for both (process CPU time, best of --reps), checks
equal flows, prints a Markdown table.
Files go to a temporary directory.
"""
import argparse, os, struct, subprocess, sys, tempfile, time
import numpy as np
import maxflow

def seg_image(H, W, rng):
    # smooth blobs + noise, values in [0,1]
    yy, xx = np.mgrid[0:H, 0:W]
    img = np.zeros((H, W))
    for _ in range(12):
        cy, cx, r = rng.uniform(0, H), rng.uniform(0, W), rng.uniform(0.05, 0.25) * min(H, W)
        img += np.exp(-((yy - cy) ** 2 + (xx - cx) ** 2) / (2 * r * r)) * rng.uniform(-1, 1)
    img = (img - img.min()) / (np.ptp(img) + 1e-12)
    img = np.clip(img + rng.normal(0, 0.08, img.shape), 0, 1)
    return img

def grid_problem(H, W, conn, seed, lam=2.0, sigma=0.1):
    rng = np.random.default_rng(seed)
    img = seg_image(H, W, rng)
    # data terms: fg mean 0.7, bg mean 0.3 (Gaussian log-likelihoods)
    dfg = (img - 0.7) ** 2 / 0.02
    dbg = (img - 0.3) ** 2 / 0.02
    src = np.maximum(dbg - dfg, 0.0)  # cost of labelling bg
    snk = np.maximum(dfg - dbg, 0.0)
    dirs = [(0, 1), (1, 0)] if conn == 4 else [(0, 1), (1, 0), (1, 1), (1, -1)]
    ws = []
    for dy, dx in dirs:
        sh = np.full((H, W), img.mean())
        ys, yd = (slice(0, H - dy), slice(dy, H)) if dy >= 0 else (slice(-dy, H), slice(0, H + dy))
        xs, xd = (slice(0, W - dx), slice(dx, W)) if dx >= 0 else (slice(-dx, W), slice(0, W + dx))
        sh[ys, xs] = img[yd, xd]
        w = lam * np.exp(-(img - sh) ** 2 / (2 * sigma * sigma)) / np.hypot(dy, dx)
        ws.append(w)
    return src, snk, dirs, ws

def write_grid(path, H, W, src, snk, dirs, ws):
    with open(path, "wb") as f:
        f.write(struct.pack("<4i", 1, H, W, len(dirs)))
        f.write(struct.pack("<%di" % len(dirs), *[d[0] for d in dirs]))
        f.write(struct.pack("<%di" % len(dirs), *[d[1] for d in dirs]))
        f.write(src.astype("<f8").tobytes()); f.write(snk.astype("<f8").tobytes())
        for w in ws: f.write(w.astype("<f8").tobytes())

def pymaxflow_grid(H, W, src, snk, dirs, ws):
    g = maxflow.Graph[float]()
    ids = g.add_grid_nodes((H, W))
    for (dy, dx), w in zip(dirs, ws):
        st = np.zeros((3, 3)); st[1 + dy, 1 + dx] = 1
        g.add_grid_edges(ids, weights=w, structure=st, symmetric=True)
    g.add_grid_tedges(ids, src, snk)
    t0 = time.process_time(); f = g.maxflow(); t1 = time.process_time()
    return f, t1 - t0

def layered_problem(H, W, L, seed):
    """Ishikawa/Roy-Cox-like: L layers of an H x W grid, node (l,y,x); data edges
    between consecutive layers, smoothness edges within layers, inf-ish back edges."""
    rng = np.random.default_rng(seed)
    img = seg_image(H, W, rng) * (L - 1)
    n = H * W * L
    idx = np.arange(n).reshape(L, H, W)
    src = np.zeros(n); snk = np.zeros(n)
    big = 1e6
    I, J, C, R = [], [], [], []
    labels = np.arange(L).reshape(L, 1, 1)
    data = np.abs(labels - img[None]) + rng.uniform(0, 0.5, (L, H, W))
    src[idx[0].ravel()] = data[0].ravel()
    for l in range(L - 1):
        I.append(idx[l].ravel()); J.append(idx[l + 1].ravel())
        C.append(data[l + 1].ravel()); R.append(np.full(H * W, big))
    snk[idx[L - 1].ravel()] = big
    lam = 1.5
    for l in range(L):
        I.append(idx[l, :, :-1].ravel()); J.append(idx[l, :, 1:].ravel())
        c = np.full(H * (W - 1), lam); C.append(c); R.append(c)
        I.append(idx[l, :-1, :].ravel()); J.append(idx[l, 1:, :].ravel())
        c = np.full((H - 1) * W, lam); C.append(c); R.append(c)
    I = np.concatenate(I); J = np.concatenate(J); C = np.concatenate(C); R = np.concatenate(R)
    # node-major edge order (as a builder looping over nodes would produce)
    order = np.argsort(I, kind="stable")
    return n, src, snk, I[order], J[order], C[order], R[order]

def write_edges(path, n, src, snk, I, J, C, R):
    with open(path, "wb") as f:
        f.write(struct.pack("<3i", 2, n, len(I)))
        f.write(src.astype("<f8").tobytes()); f.write(snk.astype("<f8").tobytes())
        f.write(I.astype("<i4").tobytes()); f.write(J.astype("<i4").tobytes())
        f.write(C.astype("<f8").tobytes()); f.write(R.astype("<f8").tobytes())

def pymaxflow_edges(n, src, snk, I, J, C, R):
    g = maxflow.Graph[float](n, len(I))
    g.add_nodes(n)
    for i, j, c, r in zip(I.tolist(), J.tolist(), C.tolist(), R.tolist()):
        g.add_edge(i, j, c, r)
    ids = np.arange(n)
    g.add_grid_tedges(ids, src, snk)
    t0 = time.process_time(); f = g.maxflow(); t1 = time.process_time()
    return f, t1 - t0

def pymaxflow_npz(path):
    """A graph written by scripts/gen_graphs.py (GRAPH.npz next to GRAPH.max)."""
    z = np.load(path)
    n = int(z["n"])
    g = maxflow.Graph[float](n, int(z["eu"].size))
    ids = g.add_nodes(n)
    g.add_edges(z["eu"].astype(np.int64), z["ev"].astype(np.int64), z["ec"].astype(float), z["er"].astype(float))
    g.add_grid_tedges(np.asarray(ids), z["ts"].astype(float), z["tt"].astype(float))
    t0 = time.process_time(); f = g.maxflow(); t1 = time.process_time()
    return f, t1 - t0

def run_ours(exe, path, reps):
    out = subprocess.run([exe, path, str(reps)], capture_output=True, text=True, check=True).stdout
    kv = dict(x.split("=") for x in out.split())
    if os.environ.get("VERBOSE"): print(out.strip(), file=sys.stderr)
    return float(kv["flow"]), float(kv["seconds"])

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--layered", default="192x144x16,128x128x48")
    ap.add_argument("--exe", default="build/tests/bench_core")
    ap.add_argument("--dimacs", nargs="*", default=[],
                    help="also time these GRAPH.max files of scripts/gen_graphs.py (PyMaxflow reads GRAPH.npz)")
    ap.add_argument("--only-dimacs", action="store_true")
    a = ap.parse_args()
    rows = []
    for path in a.dimacs:
        fo, to = run_ours(a.exe, path, a.reps)
        tp = 1e30
        for _ in range(a.reps):
            fp, t = pymaxflow_npz(path[:-4] + ".npz"); tp = min(tp, t)
        rows.append((os.path.basename(path)[:-4], fo, fp, to, tp))
    if a.only_dimacs:
        a.size = 0
    with tempfile.TemporaryDirectory() as td:
        for conn in ((4, 8) if a.size else ()):
            H = W = a.size
            src, snk, dirs, ws = grid_problem(H, W, conn, seed=conn)
            p = os.path.join(td, "g.bin") if not os.environ.get("KEEP") else "build/grid%d.bin" % conn
            write_grid(p, H, W, src, snk, dirs, ws)
            fo, to = run_ours(a.exe, p, a.reps)
            tp = 1e30
            for _ in range(a.reps):
                fp, t = pymaxflow_grid(H, W, src, snk, dirs, ws); tp = min(tp, t)
            rows.append(("grid N%d %dx%d" % (conn, H, W), fo, fp, to, tp))
        for spec in (a.layered.split(",") if a.size else ()):
            W, H, L = map(int, spec.split("x"))
            n, src, snk, I, J, C, R = layered_problem(H, W, L, seed=L)
            p = os.path.join(td, "l.bin") if not os.environ.get("KEEP") else "build/layered_%s.bin" % spec
            write_edges(p, n, src, snk, I, J, C, R)
            fo, to = run_ours(a.exe, p, a.reps)
            tp = 1e30
            for _ in range(max(1, a.reps - 1)):
                fp, t = pymaxflow_edges(n, src, snk, I, J, C, R); tp = min(tp, t)
            rows.append(("layered %s" % spec, fo, fp, to, tp))
    print("| graph | flow gcut | flow PyMaxflow | gcut s | PyMaxflow s | speed-up |")
    print("|---|---|---|---|---|---|")
    for name, fo, fp, to, tp in rows:
        ok = abs(fo - fp) <= 1e-6 * max(1.0, abs(fp))
        print("| %s | %.6f%s | %.6f | %.4f | %.4f | %.2fx |" % (name, fo, "" if ok else " (MISMATCH)", fp, to, tp, tp / to))
    print("\ncommand: python3 " + " ".join(sys.argv))
    print("times: process CPU seconds of max-flow only (gcut: gcut_graph_maxflow incl. any layout"
          " work; PyMaxflow: g.maxflow()), best of %d" % a.reps)

if __name__ == "__main__":
    main()
