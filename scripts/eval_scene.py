#!/usr/bin/env python3
"""Evaluate the scene models of libgcut (thesis ch. 4) on Middlebury data.

  scripts/eval_scene.py kz2 [--data ../shared/data] [--lib build/lib/libgcut.so] [--sets tsukuba,venus,teddy]
  scripts/eval_scene.py multicam [--pairs adjacent|all] [--algorithm 1,12]
  scripts/eval_scene.py kz2 --via-spec     the same through energies/stereo-kz.gce (gcut run)
  scripts/eval_scene.py bench [--sets tsukuba] [--repeat 5]
      kz2 speed, pinned to CPU 0: the moves as graphs built directly (default) and through
      the energy API (GCUT_SCENE_MOVE_API=1, the earlier path), interleaved; median seconds
      of the library call and CPU seconds, the load average before and after

kz2: algorithm II on stereo/<set>/imL.png, imR.png; prints a Markdown table with
the Middlebury v2 bad-pixel rates (|d - d_true| > 1) on the nonocc and all masks
(occlusions filled, sec. 4.5.3), the occlusion false negatives / positives (fill
off; thesis sec. 4.5.3 definitions: FN = truly occluded pixels reported visible,
over the truly occluded; FP = visible pixels reported occluded, over the
visible), K, lambda and the seconds of the library call.
multicam: algorithm I (--algorithm 12: I+II) on multiview/tsukuba (row 3, five views, reference col3):
'errors' (d != d_true) and 'gross errors' (|d - d_true| > 1) over all pixels
with known truth (sec. 4.5.5).
Outputs (disparity PNGs) go to build/scene/ (or --out).
"""
import argparse, ctypes, os, subprocess, sys, tempfile, time
import numpy as np
from PIL import Image

SETS = {"tsukuba": (16, 16), "venus": (20, 8), "teddy": (60, 4)}  # ndisp, truth scale
OPT = dict(K=1, LAMBDA=2, CYCLES=3, SEED=4, TRUNC=5, DATA_POWER=6, EDGE_THRESH=7, PAIRS=8,
           FILL=9, K_FACTOR=10, INIT=11, LAMBDA_FACTOR=12, MOVE_API=13, K_VIEWS=14,
           LABEL_STEP=15, BAND_MEAN=16, K_PAIR=17, ALGORITHM=18)
STAT = dict(K=1, LAMBDA=2, MOVES=3, SECONDS=4, MAXFLOW=5, ENERGY=6, CYCLES=7, OCCLUDED=8)


def load_lib(path):
    lib = ctypes.CDLL(path)
    lib.gcut_scene_create.argtypes = [ctypes.POINTER(ctypes.c_void_p), ctypes.c_int, ctypes.c_int,
                                      ctypes.c_int, ctypes.c_int, ctypes.POINTER(ctypes.c_void_p),
                                      ctypes.POINTER(ctypes.c_double), ctypes.c_int, ctypes.c_void_p]
    lib.gcut_scene_free.argtypes = [ctypes.c_void_p]
    lib.gcut_scene_errmsg.argtypes = [ctypes.c_void_p]
    lib.gcut_scene_errmsg.restype = ctypes.c_char_p
    lib.gcut_scene_set_option.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_double]
    lib.gcut_scene_stat.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(ctypes.c_double)]
    lib.gcut_scene_kz2.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p,
                                   ctypes.POINTER(ctypes.c_double)]
    if hasattr(lib, "gcut_scene_multicam"):
        lib.gcut_scene_multicam.argtypes = [ctypes.c_void_p, ctypes.c_void_p,
                                            ctypes.POINTER(ctypes.c_double)]
    return lib


class Scene:
    def __init__(self, lib, images, offsets, ndisp, options):
        self.lib = lib
        self.imgs = [np.ascontiguousarray(i, dtype=np.uint8) for i in images]
        h, w = self.imgs[0].shape[:2]
        c = 1 if self.imgs[0].ndim == 2 else self.imgs[0].shape[2]
        ptrs = (ctypes.c_void_p * len(images))(*[i.ctypes.data for i in self.imgs])
        offs = (ctypes.c_double * len(images))(*offsets)
        self.h = ctypes.c_void_p()
        rc = lib.gcut_scene_create(ctypes.byref(self.h), len(images), w, h, c, ptrs, offs, ndisp, None)
        if rc != 0:
            raise RuntimeError("gcut_scene_create failed: %d" % rc)
        self.w, self.hh, self.n = w, h, len(images)
        for k, v in options.items():
            self.check(lib.gcut_scene_set_option(self.h, OPT[k], float(v)))

    def check(self, rc):
        if rc != 0:
            raise RuntimeError(self.lib.gcut_scene_errmsg(self.h).decode())

    def stat(self, k):
        v = ctypes.c_double()
        self.lib.gcut_scene_stat(self.h, STAT[k], ctypes.byref(v))
        return v.value

    def kz2(self):
        d = np.zeros((self.hh, self.w), np.int32)
        occ = np.zeros((self.hh, self.w), np.uint8)
        e = ctypes.c_double()
        self.check(self.lib.gcut_scene_kz2(self.h, d.ctypes.data, occ.ctypes.data, ctypes.byref(e)))
        return d, occ.astype(bool), e.value

    def multicam(self):
        lab = np.zeros((self.n, self.hh, self.w), np.int32)
        e = ctypes.c_double()
        self.check(self.lib.gcut_scene_multicam(self.h, lab.ctypes.data, ctypes.byref(e)))
        return lab, e.value

    def __del__(self):
        if getattr(self, "h", None):
            self.lib.gcut_scene_free(self.h)


def rgb(path):
    return np.asarray(Image.open(path).convert("RGB"))


def gray(path):
    return np.asarray(Image.open(path).convert("L")).astype(np.float64)


def spec_kz2(args, d, ndisp, fill):
    """--via-spec: energies/stereo-kz.gce through `gcut run` (defaults, scale 1)."""
    with tempfile.TemporaryDirectory() as tmp:
        out, mask = os.path.join(tmp, "d.png"), os.path.join(tmp, "o.png")
        cmd = [args.gcut, "run", "energies/stereo-kz.gce", "left=" + os.path.join(d, "imL.png"),
               "right=" + os.path.join(d, "imR.png"), "--set", "disparities=%d" % ndisp,
               "--set", "scale=1", "--set", "fill=%d" % fill, "-o", out, "--mask", mask]
        last = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.strip().split("\n")[-1]
        kv = dict(f.split("=", 1) for f in last.split())
        occ = gray(mask) > 0
        disp = gray(out).astype(np.int32)
        disp[occ & (fill == 0)] = -1
        nan = float("nan")
        return disp, occ, float(kv["energy"]), float(kv["seconds"]), nan, nan, nan, -1


def run_kz2(args, lib):
    rows = []
    os.makedirs(args.out, exist_ok=True)
    for name in args.sets.split(","):
        ndisp, scale = SETS[name]
        d = os.path.join(args.data, "stereo", name)
        L, R = rgb(os.path.join(d, "imL.png")), rgb(os.path.join(d, "imR.png"))
        gt = gray(os.path.join(d, "groundtruth.png")) / scale
        nonocc = gray(os.path.join(d, "nonocc.png")) == 255
        allm = gray(os.path.join(d, "all.png")) == 255
        opts = dict(args.opt)
        res = {}
        for fill in ((1,) if args.quick else (1, 0)):
            opts["FILL"] = fill
            if args.via_spec:
                res[fill] = spec_kz2(args, d, ndisp, fill)
                continue
            sc = Scene(lib, [L, R], [0.0, -1.0], ndisp, opts)
            t0 = time.time()
            disp, occ, energy = sc.kz2()
            wall = time.time() - t0
            res[fill] = (disp, occ, energy, sc.stat("SECONDS"), wall, sc.stat("K"), sc.stat("LAMBDA"),
                         sc.stat("MOVES"))
            del sc
        disp, occ, energy, secs, wall, K, lam, moves = res[1]
        bad = np.abs(disp - gt) > 1
        e_non = 100.0 * bad[nonocc].mean()
        e_all = 100.0 * bad[allm].mean()
        if args.quick:
            res[0] = res[1]
        _, occ0, _, _, _, _, _, _ = res[0]
        true_occ = allm & ~nonocc
        fn = 100.0 * (~occ0[true_occ]).mean() if true_occ.any() else 0.0
        fp = 100.0 * occ0[nonocc].mean()
        gross_occ = 100.0 * ((np.abs(res[0][0] - gt) > 1) | occ0)[nonocc].mean()
        Image.fromarray(np.clip(disp * scale, 0, 255).astype(np.uint8)).save(
            os.path.join(args.out, "kz2_%s.png" % name))
        o = np.clip(res[0][0] * scale, 0, 255).astype(np.uint8)
        o[occ0] = 0
        Image.fromarray(o).save(os.path.join(args.out, "kz2_%s_occ.png" % name))
        rows.append((name, e_non, e_all, gross_occ, fn, fp, K, lam, secs, moves))
    print("| set | nonocc % | all % | gross (occl. as error) % | occl. FN % | occl. FP % | K | lambda | seconds | moves |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print("| %s | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %d |" % r)


def run_multicam(args, lib):
    d = os.path.join(args.data, "multiview", "tsukuba")
    gt = gray(os.path.join(d, "truedisp.row3.col3.pgm")) / 16.0
    known = gt > 0
    os.makedirs(args.out, exist_ok=True)
    rows = []
    runs = [(m, a) for m in args.pairs.split(",") for a in args.algorithm.split(",")]
    for mode, alg in runs:
        # star: the reference col3 with each other view (4 pairs, like the thesis'
        # centre-left/right/top/bottom); all: the 10 pairs; adjacent: the chain
        # col1-col2-col3-col4-col5 (4 pairs).  View 0 of the scene is listed first.
        cols = [3, 1, 2, 4, 5] if mode == "star" else [1, 2, 3, 4, 5]
        imgs = [rgb(os.path.join(d, "scene1.row3.col%d.ppm" % c)) for c in cols]
        # a point at disparity d in col3 is at x - d in col4, x + d in col2 (data README)
        offs = [float(3 - c) for c in cols]
        ref = cols.index(3)
        opts = dict(args.opt)
        opts["PAIRS"] = {"adjacent": 0, "all": 1, "star": 2}[mode]
        # algorithm 1 (energy 4.2) or 12 (I+II, energy 4.1 with lambda1 = lambda2 = lambda/2)
        if alg != "1":
            opts["ALGORITHM"] = int(alg)
        # --step S: planes at reference disparity S*label (16/S labels); 'auto' = sec. 4.5.1
        # spacing (one label moves every interacting pair by at most one pixel)
        if args.step == "auto":
            pairs = [(i, j) for i in range(5) for j in range(i + 1, 5)] if mode == "all" else \
                [(0, j) for j in range(1, 5)] if mode == "star" else [(i, i + 1) for i in range(4)]
            step = 1.0 / max(abs(offs[i] - offs[j]) for i, j in pairs)
        else:
            step = float(args.step)
        if step != 1.0:
            opts["LABEL_STEP"] = step
        nlab = int(round(16 / step))
        sc = Scene(lib, imgs, offs, nlab, opts)
        t0 = time.process_time()
        lab, energy = sc.multicam()
        cpu = time.process_time() - t0
        disp = lab[ref] * step
        # 'errors': the nearest integer disparity is not the true one; 'gross': off by more than 1
        err = 100.0 * (np.floor(disp + 0.5) != gt)[known].mean()
        gross = 100.0 * (np.abs(disp - gt) > 1)[known].mean()
        npairs = 10 if mode == "all" else 4
        Image.fromarray(np.clip(disp * 16, 0, 255).astype(np.uint8)).save(
            os.path.join(args.out, "multicam_tsukuba_%s%s.png" % (mode, "" if alg == "1" else "_alg" + alg)))
        rows.append((mode, "I" if alg == "1" else "I+II", npairs, step, err, gross, sc.stat("K"), sc.stat("LAMBDA"), sc.stat("SECONDS"),
                     cpu, sc.stat("MOVES")))
    print("| pairs | algorithm | interacting pairs | label step | errors % | gross errors % | K | lambda | seconds | CPU s | moves |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print("| %s | %s | %d | %g | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %d |" % r)


def run_bench(args, lib):
    """kz2 timing: direct graphs vs energy API, interleaved, pinned to CPU 0 (unless --no-pin)."""
    if not args.no_pin and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {0})
    print("load average before: %.2f %.2f %.2f" % os.getloadavg())
    rows = []
    for name in args.sets.split(","):
        ndisp, _ = SETS[name]
        d = os.path.join(args.data, "stereo", name)
        L, R = rgb(os.path.join(d, "imL.png")), rgb(os.path.join(d, "imR.png"))
        t = {0: [], 1: []}
        energy = {}
        for _ in range(args.repeat):
            for api in (0, 1):
                opts = dict(args.opt)
                opts["FILL"] = 1
                opts["MOVE_API"] = api
                sc = Scene(lib, [L, R], [0.0, -1.0], ndisp, opts)
                c0 = time.process_time()
                _, _, energy[api] = sc.kz2()
                t[api].append((sc.stat("SECONDS"), time.process_time() - c0))
                del sc
        for api in (0, 1):
            secs = sorted(x[0] for x in t[api])[len(t[api]) // 2]
            cpu = sorted(x[1] for x in t[api])[len(t[api]) // 2]
            rows.append((name, "direct graph" if api == 0 else "energy API", secs, cpu, energy[api]))
    print("| set | moves built | median seconds | median CPU s | energy |")
    print("|---|---|---|---|---|")
    for r in rows:
        print("| %s | %s | %.2f | %.2f | %.1f |" % r)
    print("load average after: %.2f %.2f %.2f" % os.getloadavg())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("model", choices=["kz2", "multicam", "bench"])
    ap.add_argument("--data", default="../shared/data")
    ap.add_argument("--lib", default="build/lib/libgcut.so")
    ap.add_argument("--sets", default="tsukuba,venus,teddy")
    ap.add_argument("--pairs", default="star,all", help="comma list of star, all, adjacent")
    ap.add_argument("--out", default="build/scene")
    ap.add_argument("--step", default="1", help="multicam: label step in reference disparity, or 'auto'")
    ap.add_argument("--algorithm", default="1", help="multicam: comma list of 1 (algorithm I), 12 (I+II)")
    ap.add_argument("--quick", action="store_true", help="kz2: skip the occlusion (fill off) run")
    ap.add_argument("--repeat", type=int, default=5, help="bench: runs of each variant")
    ap.add_argument("--via-spec", action="store_true",
                    help="kz2: run energies/stereo-kz.gce with its defaults through gcut run (--gcut)")
    ap.add_argument("--gcut", default="build/bin/gcut")
    ap.add_argument("--set", action="append", default=[], help="OPTION=VALUE, e.g. K=20 DATA_POWER=1")
    ap.add_argument("--no-pin", action="store_true", help="do not pin to CPU 0")
    args = ap.parse_args()
    args.opt = {}
    for kv in args.set:
        k, v = kv.split("=")
        args.opt[k.upper()] = float(v)
    lib = load_lib(args.lib)
    print("command: %s" % " ".join(sys.argv))
    if args.model == "kz2":
        run_kz2(args, lib)
    elif args.model == "bench":
        if args.sets == ap.get_default("sets"):
            args.sets = "tsukuba"
        run_bench(args, lib)
    else:
        run_multicam(args, lib)


if __name__ == "__main__":
    main()
