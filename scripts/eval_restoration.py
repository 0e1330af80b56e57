#!/usr/bin/env python3
"""Image restoration with gcut's specs on seeded noise: PSNR, and a check that the
exact linear model is optimal against an independent max-flow solve.

    scripts/eval_restoration.py [DATA] [--out build/eval] [--sigma 25] [--seed 0]

DATA defaults to ../shared/data (read-only); it must hold restoration/{camera,moon,text}.png.
* restore-potts.gce and restore-linear.gce: the clean gray image plus Gaussian noise
  (sigma, numpy default_rng(seed)), rounded and clipped to 0..255.
* restore-binary.gce: the clean image thresholded at 128, each pixel flipped with
  probability eps = 0.1 (the spec's default noise model), seeded likewise.
PSNR = 10 log10(255^2 / MSE) of the output against the clean (or clean binary) image.
Optimality: on a 40x40 crop of each noisy image, restore-linear.gce's energy equals
the minimum of E(f) = sum |I_p - v(f_p)| + lambda sum |v(f_p) - v(f_q)| found by an
independent Ishikawa graph built here and solved with PyMaxflow, and gcut's labeling
evaluated here has that energy.  Writes build/eval/restoration.md (also printed) and
images under build/eval/restoration/.
"""
import argparse
import os
import shlex
import subprocess
import sys

try:
    import cv2
except ImportError:  # reported after argument parsing, so --help works without it
    cv2 = None
import numpy as np

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
IMAGES = ["camera", "moon", "text"]


def rel(p):
    return os.path.relpath(p, REPO)


def run_gcut(gcut, spec, image, out, sets=()):
    cmd = [rel(gcut), "run", rel(spec), "image=" + rel(image), "-o", rel(out)]
    for s in sets:
        cmd += ["--set", s]
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO)
    if p.returncode != 0:
        sys.exit("eval_restoration: %s failed:\n%s" % (" ".join(map(shlex.quote, cmd)), p.stderr))
    f = dict(x.split("=", 1) for x in p.stdout.strip().splitlines()[-1].split())
    return f, " ".join(map(shlex.quote, cmd))


def read_pfm(path):
    with open(path, "rb") as f:
        f.readline()
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        a = np.frombuffer(f.read(), dtype="<f4" if scale < 0 else ">f4")
    return a.reshape(h, w)[::-1].astype(np.float64)


def psnr(a, b):
    mse = np.mean((np.asarray(a, np.float64) - np.asarray(b, np.float64)) ** 2)
    return float("inf") if mse == 0 else 10 * np.log10(255.0 ** 2 / mse)


def spec_param(spec, name):
    import re
    for line in open(spec):
        m = re.match(r"\s*param\s+%s\s*:\s*\w+\s*=\s*([0-9.eE+-]+)" % name, line)
        if m:
            return float(m.group(1))
    raise SystemExit("eval_restoration: %s has no numeric default for '%s'" % (spec, name))


def linear_energy(I, f_val, lam):
    e = np.abs(I - f_val).sum()
    e += lam * (np.abs(np.diff(f_val, axis=0)).sum() + np.abs(np.diff(f_val, axis=1)).sum())
    return e


def ishikawa_min(I, levels, lam):
    """Exact min of the linear model on the layered graph, built independently
    (Ishikawa 2003 / Roy-Cox): node (p, k), k = 1..L-1, on the source side iff f_p >= k."""
    import maxflow
    H, W = I.shape
    L = levels
    step = 255.0 / (L - 1)
    vals = np.arange(L) * step
    D = np.abs(I[:, :, None] - vals[None, None, :])  # H x W x L
    g = maxflow.Graph[float]()
    ids = g.add_grid_nodes((L - 1, H, W))
    INF = 1e12
    for k in range(L - 1):
        lay = ids[k]
        if k == 0:
            g.add_grid_tedges(lay, D[:, :, 0], 0)
        if k == L - 2:
            g.add_grid_tedges(lay, 0, D[:, :, L - 1])
        # horizontal / vertical pairs within a layer: lambda * step per crossing
        w = lam * step
        for y in range(H):
            for x in range(W):
                if x + 1 < W:
                    g.add_edge(lay[y, x], lay[y, x + 1], w, w)
                if y + 1 < H:
                    g.add_edge(lay[y, x], lay[y + 1, x], w, w)
        if k + 1 < L - 1:
            nxt = ids[k + 1]
            for y in range(H):
                for x in range(W):
                    # cut when f_p = k + 1: (p,k+1) source side, (p,k+2) sink side ...
                    g.add_edge(lay[y, x], nxt[y, x], D[y, x, k + 1], INF)
    flow = g.maxflow()
    seg = g.get_grid_segments(ids)  # True = sink side
    f = (~seg).sum(axis=0)  # number of layers on the source side = label
    return flow, f * step


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("data", nargs="?", default=None)
    ap.add_argument("--gcut", default=os.path.join(REPO, "build", "bin", "gcut"))
    ap.add_argument("--out", default=os.path.join(REPO, "build", "eval"))
    ap.add_argument("--sigma", type=float, default=25.0)
    ap.add_argument("--flip", type=float, default=0.1)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-pin", action="store_true", help="do not pin to CPU 0")
    args = ap.parse_args()
    if cv2 is None:
        sys.exit("%s: needs OpenCV's Python module (cv2) to read and write the images: run "
                 "scripts/install-deps.sh --bench as root, or pip install opencv-python-headless"
                 % os.path.basename(sys.argv[0]))
    if not args.no_pin and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {0})   # single-core seconds, as the other eval scripts
    data = os.path.abspath(args.data) if args.data else os.path.join(REPO, "..", "shared", "data")
    gcut = os.path.abspath(args.gcut)
    od = os.path.join(os.path.abspath(args.out), "restoration")
    os.makedirs(od, exist_ok=True)
    specs = {k: os.path.join(REPO, "energies", "restore-%s.gce" % k) for k in ("potts", "linear", "binary")}
    lam = spec_param(specs["linear"], "lambda")
    levels = int(spec_param(specs["linear"], "levels"))
    rng = np.random.default_rng(args.seed)
    rows, checks, cmds = [], [], []
    for name in IMAGES:
        clean = cv2.imread(os.path.join(data, "restoration", name + ".png"), cv2.IMREAD_GRAYSCALE)
        if clean is None:
            sys.exit("eval_restoration: cannot read %s" % name)
        noisy = np.clip(np.round(clean + rng.normal(0, args.sigma, clean.shape)), 0, 255).astype(np.uint8)
        npath = os.path.join(od, name + "_noisy.png")
        cv2.imwrite(npath, noisy)
        panel = [clean, noisy]
        for kind in ("potts", "linear"):
            out = os.path.join(od, "%s_%s.pfm" % (name, kind))
            f, cmd = run_gcut(gcut, specs[kind], npath, out)
            cmds.append(cmd)
            res = read_pfm(out)
            rows.append((name, "restore-%s.gce" % kind, "Gaussian sigma %g" % args.sigma,
                         psnr(noisy, clean), psnr(res, clean), f["seconds"], f["energy"]))
            r8 = np.clip(np.round(res), 0, 255).astype(np.uint8)
            cv2.imwrite(os.path.join(od, "%s_%s.png" % (name, kind)), r8)
            panel.append(r8)
        # binary
        cb = np.where(clean >= 128, 255, 0).astype(np.uint8)
        flips = rng.random(clean.shape) < args.flip
        nb = np.where(flips, 255 - cb, cb).astype(np.uint8)
        bpath = os.path.join(od, name + "_binary_noisy.png")
        cv2.imwrite(bpath, nb)
        out = os.path.join(od, name + "_binary.png")
        f, cmd = run_gcut(gcut, specs["binary"], bpath, out)
        cmds.append(cmd)
        rb = cv2.imread(out, cv2.IMREAD_GRAYSCALE)
        rows.append((name, "restore-binary.gce", "flip p = %g (of clean >= 128)" % args.flip,
                     psnr(nb, cb), psnr(rb, cb), f["seconds"], f["energy"]))
        panel += [cb, nb, rb]
        cv2.imwrite(os.path.join(od, name + "_panel.png"), np.hstack(panel))

        # optimality of the exact linear model on a crop
        y0, x0 = clean.shape[0] // 2 - 20, clean.shape[1] // 2 - 20
        crop = noisy[y0:y0 + 40, x0:x0 + 40]
        cp = os.path.join(od, name + "_crop_noisy.png")
        cv2.imwrite(cp, crop)
        out = os.path.join(od, name + "_crop_linear.pfm")
        f, _ = run_gcut(gcut, specs["linear"], cp, out)
        mine = read_pfm(out)
        e_gcut_eval = linear_energy(crop.astype(np.float64), mine, lam)
        e_ref, f_ref = ishikawa_min(crop.astype(np.float64), levels, lam)
        e_ref_eval = linear_energy(crop.astype(np.float64), f_ref, lam)
        ok = abs(float(f["energy"]) - e_ref) <= 1e-6 * max(1.0, e_ref) and \
            abs(e_gcut_eval - e_ref) <= 1e-6 * max(1.0, e_ref)
        checks.append((name, float(f["energy"]), e_gcut_eval, e_ref, e_ref_eval, ok))

    lines = ["| image | spec | noise | PSNR noisy dB | PSNR restored dB | seconds | energy |",
             "|---|---|---|---:|---:|---:|---:|"]
    for r in rows:
        lines.append("| %s | %s | %s | %.2f | %.2f | %s | %s |" % r)
    lines2 = ["| crop (40x40) | gcut energy= | gcut labeling, energy evaluated here | independent Ishikawa min-cut (PyMaxflow) | its labeling evaluated | optimal |",
              "|---|---:|---:|---:|---:|---|"]
    for c in checks:
        lines2.append("| %s | %.6f | %.6f | %.6f | %.6f | %s |" % (c[:5] + ("yes" if c[5] else "**NO**",)))
    report = ("# Restoration on seeded noise\n\n%s\n\n## Exact linear model: optimality\n\n%s\n\n"
              "Default spec parameters (restore-linear: levels = %d, lambda = %g); noise seed %d.\n\n"
              "Command: `%s`\n\ngcut runs (first three):\n%s\n" % (
                  "\n".join(lines), "\n".join(lines2), levels, lam, args.seed,
                  " ".join(["scripts/eval_restoration.py"] + sys.argv[1:]),
                  "\n".join("    " + c for c in cmds[:3])))
    with open(os.path.join(os.path.abspath(args.out), "restoration.md"), "w") as fo:
        fo.write(report)
    print(report)
    if not all(c[5] for c in checks):
        sys.exit("eval_restoration: restore-linear.gce is NOT optimal on some crop (table above)")


if __name__ == "__main__":
    main()
