#!/usr/bin/env python3
"""gcut alpha-expansion vs GCO v3 (gco-wrapper) on Middlebury stereo, same arrays.

Energy (issue 3, item 4): Birchfield-Tomasi data costs averaged over RGB and
truncated at 20; contrast-sensitive Potts on the 4-connected grid, weight 3*lambda
where the max RGB difference of the two pixels is below 5, else lambda; run to
convergence.  All costs are multiplied by 6 so that every term is an integer (BT
values are multiples of 1/2, their RGB mean a multiple of 1/6): both solvers get
the same int32 arrays and the energies are reported divided by 6.  Times are CPU
seconds (time.process_time) of each solver call including its graph set-up, so a
loaded machine does not distort the ratio much.  Left pixels
whose match x-d falls outside the right image get the truncation cost 20.

    python3 tests/mrf/bench_stereo.py [--lib build/lib/libgcut.so] [--data ../shared/data/stereo]
            [--sets tsukuba,venus,teddy] [--lambdas 10,20] [--no-gco]
"""
import argparse
import ctypes as C
import os
import sys
import time

import numpy as np
from PIL import Image

SETS = {"tsukuba": (16, 16), "venus": (20, 8), "teddy": (60, 4)}  # labels, truth scale
SCALE = 6


def load(path):
    return np.asarray(Image.open(path).convert("RGB"), dtype=np.float64)


def bt_costs(IL, IR, L):
    """BT dissimilarity (Birchfield & Tomasi 1998), mean over RGB, truncated at 20, x6."""
    H, W, _ = IL.shape

    def minmax(I):
        left = np.concatenate([I[:, :1], I[:, :-1]], axis=1)
        right = np.concatenate([I[:, 1:], I[:, -1:]], axis=1)
        im = 0.5 * (I + left)
        ip = 0.5 * (I + right)
        return np.minimum(np.minimum(im, ip), I), np.maximum(np.maximum(im, ip), I)

    lmin, lmax = minmax(IL)
    rmin, rmax = minmax(IR)
    out = np.full((H, W, L), 20 * SCALE, dtype=np.int32)
    for d in range(L):
        if d >= W:
            break
        il, ilmin, ilmax = IL[:, d:], lmin[:, d:], lmax[:, d:]
        ir, irmin, irmax = IR[:, : W - d], rmin[:, : W - d], rmax[:, : W - d]
        dlr = np.maximum(0, np.maximum(il - irmax, irmin - il))
        drl = np.maximum(0, np.maximum(ir - ilmax, ilmin - ir))
        s2 = 2 * np.minimum(dlr, drl).sum(axis=2)  # = 6 * mean over RGB, an integer
        out[:, d:, d] = np.minimum(np.rint(s2), 20 * SCALE).astype(np.int32)
    return out


def weights(IL, lam):
    dh = np.abs(IL[:, 1:] - IL[:, :-1]).max(axis=2)
    dv = np.abs(IL[1:, :] - IL[:-1, :]).max(axis=2)
    wh = np.where(dh < 5, 3 * lam, lam) * SCALE
    wv = np.where(dv < 5, 3 * lam, lam) * SCALE
    return wh.astype(np.int32), wv.astype(np.int32)


def energy(unary, wh, wv, lab):
    H, W, L = unary.shape
    e = np.take_along_axis(unary, lab[:, :, None], axis=2).sum(dtype=np.int64)
    e += (wh * (lab[:, 1:] != lab[:, :-1])).sum(dtype=np.int64)
    e += (wv * (lab[1:, :] != lab[:-1, :])).sum(dtype=np.int64)
    return e / SCALE


def bad_pixels(lab, folder, scale):
    gt = np.asarray(Image.open(os.path.join(folder, "groundtruth.png")).convert("L"), dtype=np.float64) / scale
    mask = np.asarray(Image.open(os.path.join(folder, "nonocc.png")).convert("L")) == 255
    return 100.0 * (np.abs(lab - gt)[mask] > 1).mean()


def gcut_run(lib, unary, wh, wv, seed=0):
    H, W, L = unary.shape
    n = H * W
    m = C.c_void_p()
    t0 = time.process_time()
    st = lib.gcut_mrf_create(C.byref(m), n, L, None)
    assert st == 0, st
    d = np.ascontiguousarray(unary.reshape(n * L), dtype=np.float64)
    st = lib.gcut_mrf_set_data_costs(m, d.ctypes.data_as(C.POINTER(C.c_double)), C.c_size_t(n * L))
    assert st == 0, lib.gcut_mrf_errmsg(m)
    lib.gcut_mrf_set_smooth(m, 1, C.c_double(1.0), C.c_double(0.0))
    w = np.zeros((2, H, W), dtype=np.float64)
    w[0, :, :-1] = wh  # (p, p+1)
    w[1, :-1, :] = wv  # (p, p+W)
    w = np.ascontiguousarray(w.reshape(-1))
    dims = (C.c_int * 3)(W, H, 1)
    st = lib.gcut_mrf_set_grid(m, dims, 4, w.ctypes.data_as(C.POINTER(C.c_double)), C.c_size_t(2 * n))
    assert st == 0, lib.gcut_mrf_errmsg(m)
    lib.gcut_mrf_set_option(m, 2, C.c_double(seed))  # GCUT_MRF_SEED
    e = C.c_double()
    st = lib.gcut_mrf_optimize(m, 1, C.byref(e))
    assert st == 0, lib.gcut_mrf_errmsg(m)
    lab = np.empty(n, dtype=np.intc)
    lib.gcut_mrf_get_labels(m, lab.ctypes.data_as(C.POINTER(C.c_int)), C.c_size_t(n))
    secs = time.process_time() - t0
    stats = {}
    for name, k in (("cycles", 1), ("moves", 2), ("maxflow_s", 4), ("skipped", 6)):
        v = C.c_double()
        lib.gcut_mrf_stat(m, k, C.byref(v))
        stats[name] = v.value
    lib.gcut_mrf_free(m)
    return lab.reshape(H, W), secs, e.value / SCALE, stats


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--lib", default="build/lib/libgcut.so")
    ap.add_argument("--data", default="../shared/data/stereo")
    ap.add_argument("--sets", default="tsukuba,venus,teddy")
    ap.add_argument("--lambdas", default="10,20")
    ap.add_argument("--no-gco", action="store_true")
    ap.add_argument("--seed", type=int, default=0, help="gcut label order: 0 fixed 0..L-1 (as GCO), else shuffled")
    a = ap.parse_args()
    lib = C.CDLL(os.path.abspath(a.lib))
    lib.gcut_mrf_errmsg.restype = C.c_char_p
    lib.gcut_mrf_create.argtypes = [C.POINTER(C.c_void_p), C.c_int, C.c_int, C.c_void_p]
    for f in ("gcut_mrf_set_data_costs", "gcut_mrf_set_smooth", "gcut_mrf_set_grid", "gcut_mrf_optimize",
              "gcut_mrf_set_option",
              "gcut_mrf_get_labels", "gcut_mrf_stat", "gcut_mrf_errmsg", "gcut_mrf_free"):
        getattr(lib, f).argtypes = None
    lib.gcut_mrf_free.argtypes = [C.c_void_p]
    if not a.no_gco:
        import gco
    print("CPU seconds (time.process_time) of each solver call, same arrays, one process.")
    print("| image | lambda | gco E | gco s | gco bad% | gcut E | gcut s | gcut bad% | E ratio | speed-up | gcut cycles/moves |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for name in a.sets.split(","):
        L, scale = SETS[name]
        folder = os.path.join(a.data, name)
        IL, IR = load(os.path.join(folder, "imL.png")), load(os.path.join(folder, "imR.png"))
        unary = bt_costs(IL, IR, L)
        for lam in [int(x) for x in a.lambdas.split(",")]:
            wh, wv = weights(IL, lam)
            lab, secs, e_rep, st = gcut_run(lib, unary, wh, wv, a.seed)
            e = energy(unary, wh, wv, lab)
            assert abs(e - e_rep) < 1e-6 * max(1, e), (e, e_rep)
            bad = bad_pixels(lab, folder, scale)
            if a.no_gco:
                ge = gs = gb = float("nan")
            else:
                pw = (1 - np.eye(L)).astype(np.int32)
                t0 = time.process_time()
                glab = gco.cut_grid_graph(unary, pw, wv, wh, n_iter=-1, algorithm="expansion")
                gs = time.process_time() - t0
                glab = np.asarray(glab).reshape(IL.shape[0], IL.shape[1])
                ge, gb = energy(unary, wh, wv, glab), bad_pixels(glab, folder, scale)
            print("| %s | %d | %.0f | %.2f | %.2f | %.0f | %.3f | %.2f | %.5f | %.1fx | %d/%d |" % (
                name, lam, ge, gs, gb, e, secs, bad, e / ge if ge == ge else float("nan"),
                gs / secs if gs == gs else float("nan"), st["cycles"], st["moves"]))
            sys.stdout.flush()
    print("\ncommand: python3 tests/mrf/bench_stereo.py --lib %s --sets %s --lambdas %s --seed %d" % (
        a.lib, a.sets, a.lambdas, a.seed))


if __name__ == "__main__":
    main()
