#!/usr/bin/env python3
"""Middlebury v2 evaluation of gcut's stereo specs against OpenCV StereoSGBM.

    scripts/eval_stereo.py [DATA] [--spec energies/stereo-potts.gce ...] [--out build/eval]

DATA defaults to ../shared/data (read-only); it must hold stereo/{tsukuba,venus,teddy}
with imL.png, imR.png, groundtruth.png, nonocc.png, all.png, disc.png.  For each image
the script runs `gcut run SPEC left=imL right=imR --set disparities=N --set scale=S`
with the spec's default parameters (the same for every image) and OpenCV's StereoSGBM
with fixed settings (mode HH, blockSize 5, P1 = 8*3*25, P2 = 32*3*25, uniquenessRatio 10,
speckle window 100 / range 2, numDisparities = N rounded up to 16), and reports the
Middlebury v2 error: % of pixels with |d - d_true| > 1 on the nonocc / all / disc masks
(255 = counted).  SGBM's invalid pixels count as errors.  The process is pinned to CPU 0
(like `taskset -c 0`) unless --no-pin, so `seconds` are single-core.

Writes build/eval/stereo.md (the Markdown table, also printed) and, per image,
build/eval/stereo/<name>_<method>.png (disparity x truth scale), *_vis.png (colour map)
and <name>_panel.png (left | truth | each method | its bad pixels in red).
"""
import argparse
import os
import re
import shlex
import subprocess
import sys
import time

try:
    import cv2
except ImportError:  # reported after argument parsing, so --help works without it
    cv2 = None
import numpy as np

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
# name, labels used in the literature, scale of the truth (gray = disparity x scale)
IMAGES = [("tsukuba", 16, 16), ("venus", 20, 8), ("teddy", 60, 4)]
# Published figures the issue asks to compare with (nonocc, % bad > 1).
REFERENCE = {
    ("tsukuba", "BVZ (thesis Fig. 1.2)"): 1.94,
    ("venus", "BVZ (thesis Fig. 1.2)"): 1.79,
}


def read_gray(path):
    a = cv2.imread(path, cv2.IMREAD_GRAYSCALE)  # palette PNGs are expanded, then gray
    if a is None:
        sys.exit("eval_stereo: cannot read %s" % path)
    return a


def errors(disp, truth, masks):
    bad = np.abs(disp - truth) > 1.0
    bad |= ~np.isfinite(disp)
    return {k: 100.0 * bad[m].mean() for k, m in masks.items()}, bad


def colour(d, hi):
    g = np.clip(np.nan_to_num(d, nan=0.0) / max(hi, 1e-9) * 255.0, 0, 255).astype(np.uint8)
    c = cv2.applyColorMap(g, cv2.COLORMAP_JET)
    c[~np.isfinite(d) | (d < 0)] = 0
    return c


def label(img, text):
    img = img.copy()
    cv2.putText(img, text, (4, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 2, cv2.LINE_AA)
    cv2.putText(img, text, (4, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
    return img


def rel(p):
    """A path as shown in reports and commands: relative to the repository."""
    return os.path.relpath(p, REPO)


def run_gcut(gcut, spec, left, right, n, scale, out, extra):
    cmd = [rel(gcut), "run", rel(spec), "left=" + rel(left), "right=" + rel(right),
           "--set", "disparities=%d" % n, "--set", "scale=%g" % scale, "-o", rel(out)] + extra
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO)
    if p.returncode != 0:
        sys.exit("eval_stereo: %s failed:\n%s" % (" ".join(map(shlex.quote, cmd)), p.stderr))
    last = p.stdout.strip().splitlines()[-1]
    fields = dict(f.split("=", 1) for f in last.split())
    return fields, cmd


def sgbm(left, right, n):
    L = cv2.imread(left, cv2.IMREAD_COLOR)
    R = cv2.imread(right, cv2.IMREAD_COLOR)
    nd = (n + 15) // 16 * 16
    s = cv2.StereoSGBM_create(minDisparity=0, numDisparities=nd, blockSize=5, P1=8 * 3 * 25,
                              P2=32 * 3 * 25, uniquenessRatio=10, speckleWindowSize=100,
                              speckleRange=2, mode=cv2.STEREO_SGBM_MODE_HH)
    t0 = time.perf_counter()
    raw = s.compute(L, R)
    dt = time.perf_counter() - t0
    d = raw.astype(np.float32) / 16.0
    d[raw < 0] = np.nan  # invalid: counted as an error
    return d, dt


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("data", nargs="?", default=None,
                    help="data folder (default: ../shared/data from the repository root)")
    ap.add_argument("--spec", action="append", help="spec(s) to evaluate (default stereo-potts)")
    ap.add_argument("--set", action="append", default=[], help="extra --set P=V for every gcut run")
    ap.add_argument("--gcut", default=os.path.join(REPO, "build", "bin", "gcut"))
    ap.add_argument("--out", default=os.path.join(REPO, "build", "eval"))
    ap.add_argument("--images", default=",".join(n for n, _, _ in IMAGES))
    ap.add_argument("--no-pin", action="store_true", help="do not pin to CPU 0")
    args = ap.parse_args()
    if cv2 is None:
        sys.exit("%s: needs OpenCV's Python module (cv2) for its peer: run scripts/install-deps.sh "
                 "--bench as root, or pip install opencv-python-headless" % os.path.basename(sys.argv[0]))
    args.data = os.path.abspath(args.data) if args.data else os.path.join(REPO, "..", "shared", "data")
    args.out = os.path.abspath(args.out)
    args.gcut = os.path.abspath(args.gcut)
    specs = args.spec or [os.path.join(REPO, "energies", "stereo-potts.gce")]
    extra = []
    for s in args.set:
        extra += ["--set", s]
    if not os.path.exists(args.gcut):
        sys.exit("eval_stereo: %s not found (run make)" % args.gcut)
    if not args.no_pin and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {0})
    outdir = os.path.join(args.out, "stereo")
    os.makedirs(outdir, exist_ok=True)
    want = args.images.split(",")
    rows = []
    commands = []
    for name, n, tscale in IMAGES:
        if name not in want:
            continue
        d = os.path.join(args.data, "stereo", name)
        left, right = os.path.join(d, "imL.png"), os.path.join(d, "imR.png")
        truth = read_gray(os.path.join(d, "groundtruth.png")).astype(np.float32) / tscale
        masks = {k: read_gray(os.path.join(d, k + ".png")) == 255 for k in ("nonocc", "all", "disc")}
        hi = n - 1
        panel = [label(cv2.imread(left), name), label(colour(truth, hi), "truth")]
        bads = []
        for spec in specs:
            method = os.path.splitext(os.path.basename(spec))[0]
            out = os.path.join(outdir, "%s_%s.png" % (name, method))
            f, cmd = run_gcut(args.gcut, spec, left, right, n, tscale, out, extra)
            commands.append(" ".join(map(shlex.quote, cmd)))
            disp = read_gray(out).astype(np.float32) / tscale
            e, bad = errors(disp, truth, masks)
            rows.append((name, "gcut " + method, e, float(f["seconds"]), f.get("energy", "")))
            cv2.imwrite(os.path.join(outdir, "%s_%s_vis.png" % (name, method)), colour(disp, hi))
            panel.append(label(colour(disp, hi), method))
            bads.append((method, bad))
        disp, dt = sgbm(left, right, n)
        e, bad = errors(disp, truth, masks)
        rows.append((name, "OpenCV StereoSGBM", e, dt, ""))
        cv2.imwrite(os.path.join(outdir, "%s_sgbm.png" % name),
                    np.clip(np.nan_to_num(disp, nan=0) * tscale, 0, 255).astype(np.uint8))
        cv2.imwrite(os.path.join(outdir, "%s_sgbm_vis.png" % name), colour(disp, hi))
        panel.append(label(colour(disp, hi), "SGBM"))
        bads.append(("SGBM", bad))
        gray = cv2.cvtColor(cv2.imread(left, cv2.IMREAD_GRAYSCALE), cv2.COLOR_GRAY2BGR) // 2
        for method, bad in bads:
            m = gray.copy()
            m[bad & masks["all"]] = (0, 0, 255)
            panel.append(label(m, method + " bad>1"))
        cv2.imwrite(os.path.join(outdir, "%s_panel.png" % name), np.hstack(panel))
        for (ref_name, ref_method), v in REFERENCE.items():
            if ref_name == name:
                rows.append((name, ref_method, {"nonocc": v}, None, ""))

    lines = ["| image | method | nonocc % | all % | disc % | seconds |",
             "|---|---|---:|---:|---:|---:|"]
    for name, method, e, secs, _ in rows:
        def c(k):
            return "%.2f" % e[k] if k in e else "-"
        lines.append("| %s | %s | %s | %s | %s | %s |" % (
            name, method, c("nonocc"), c("all"), c("disc"), "%.3f" % secs if secs is not None else "-"))
    pin = "pinned to CPU 0" if not args.no_pin else "not pinned"
    table = "\n".join(lines)
    report = ("# Stereo: Middlebury v2, %% of pixels with |d - d_true| > 1\n\n%s\n\n"
              "Default spec parameters, the same for every image; SGBM invalid pixels count as errors; "
              "seconds = gcut's `seconds=` (inputs read to output written) / SGBM compute(), %s.\n\n"
              "Command: `%s`\n\ngcut runs:\n%s\n" % (
                  table, pin, " ".join(map(shlex.quote, ["scripts/eval_stereo.py"] + sys.argv[1:])),
                  "\n".join("    " + c for c in commands)))
    with open(os.path.join(args.out, "stereo.md"), "w") as f:
        f.write(report)
    print(report)


if __name__ == "__main__":
    main()
