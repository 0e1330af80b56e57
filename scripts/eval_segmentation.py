#!/usr/bin/env python3
"""Binary segmentation with hard seeds: gcut's segment.gce vs OpenCV grabCut on the
GrabCut images, and segment3d.gce on the MNI152 white matter.

    scripts/eval_segmentation.py [DATA] [--out build/eval] [--skip-3d] [--repeat N]

DATA defaults to ../shared/data (read-only).
2-D (segmentation/grabcut): seeds are made from the truth (255 object, 0 background,
128 mixed band): object seeds = the 255 region eroded by a 31x31 ellipse (15 px;
OpenCV's default border, so seeds reach the image border), background seeds = the 0 region eroded likewise, the rest unlabeled.  Error rate =
misclassified pixels / pixels outside the 128 band.  OpenCV grabCut gets the same seeds
(GC_FGD / GC_BGD, the rest GC_PR_FGD) and 5 iterations (GC_INIT_WITH_MASK), with OpenCV's
RNG seeded (cv2.setRNGSeed(run)) since its k-means initialisation is random.
3-D (volume/mni152_2009a): truth = white-matter probability > 127; object seeds = the
truth eroded by a ball of radius R (default 3 voxels), background seeds = its
complement eroded likewise; `gcut run energies/segment3d.gce volume=T1 seeds=...`;
Dice of the result against the truth, and the time.
--repeat N runs gcut and grabCut N times per image, interleaved, and reports the median
times (the results are deterministic).  The process is pinned to CPU 0 unless --no-pin.  Writes build/eval/segmentation.md
(also printed) and images under build/eval/segmentation/.
"""
import argparse
import glob
import gzip
import os
import shlex
import struct
import subprocess
import sys
import time

try:
    import cv2
except ImportError:  # reported after argument parsing, so --help works without it
    cv2 = None
import numpy as np

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))


def rel(p):
    return os.path.relpath(p, REPO)


def rel_arg(a):
    if "=" in a and not a.startswith("-"):
        k, v = a.split("=", 1)
        return k + "=" + (rel(v) if os.path.isabs(v) else v)
    return rel(a) if os.path.isabs(a) else a


def run_gcut(gcut, args):
    cmd = [rel(gcut), "run"] + [rel_arg(a) for a in args]
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO)
    if p.returncode != 0:
        sys.exit("eval_segmentation: %s failed:\n%s" % (" ".join(map(shlex.quote, cmd)), p.stderr))
    last = p.stdout.strip().splitlines()[-1]
    return dict(f.split("=", 1) for f in last.split()), " ".join(map(shlex.quote, cmd))


def seeds_from_truth(truth, size=31):
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size))
    # OpenCV's default border for erode: outside the image does not erode, so seeds
    # reach the image border (this reproduces the grabCut figure, 1.13 %).
    obj = cv2.erode((truth == 255).astype(np.uint8), k)
    bkg = cv2.erode((truth == 0).astype(np.uint8), k)
    return obj.astype(bool), bkg.astype(bool)


def error_rate(fg, truth):
    counted = truth != 128
    wrong = fg != (truth == 255)
    return 100.0 * (wrong & counted).sum() / counted.sum()


def grabcut(img, obj, bkg):
    mask = np.full(img.shape[:2], cv2.GC_PR_FGD, np.uint8)
    mask[obj] = cv2.GC_FGD
    mask[bkg] = cv2.GC_BGD
    bgd = np.zeros((1, 65), np.float64)
    fgd = np.zeros((1, 65), np.float64)
    t0 = time.perf_counter()
    cv2.grabCut(img, mask, None, bgd, fgd, 5, cv2.GC_INIT_WITH_MASK)
    dt = time.perf_counter() - t0
    return (mask == cv2.GC_FGD) | (mask == cv2.GC_PR_FGD), dt


def overlay(img, fg, obj, bkg):
    o = img.copy()
    o[~fg] = (o[~fg] * 0.3).astype(np.uint8)
    o[obj] = (0, 255, 0)
    o[bkg] = (255, 0, 0)
    return o


# ---- NIfTI-1 (uint8 volumes sharing one header) ---------------------------------
def read_nii(path):
    raw = gzip.open(path).read() if path.endswith(".gz") else open(path, "rb").read()
    dims = struct.unpack_from("<8h", raw, 40)
    dt = struct.unpack_from("<h", raw, 70)[0]
    off = int(struct.unpack_from("<f", raw, 108)[0])
    slope, inter = struct.unpack_from("<ff", raw, 112)
    types = {2: "u1", 4: "<i2", 512: "<u2", 16: "<f4", 64: "<f8"}
    n = dims[1] * dims[2] * dims[3]
    a = np.frombuffer(raw, dtype=types[dt], count=n, offset=off).astype(np.float32)
    if slope not in (0.0, 1.0) or (slope == 1.0 and inter != 0.0):
        a = a * slope + inter
    return a.reshape(dims[3], dims[2], dims[1]), raw[:off]  # z, y, x


def write_nii_u8(path, vol, header):
    h = bytearray(header[:348]) + b"\0\0\0\0"
    struct.pack_into("<8h", h, 40, 3, vol.shape[2], vol.shape[1], vol.shape[0], 1, 1, 1, 1)
    struct.pack_into("<hh", h, 70, 2, 8)
    struct.pack_into("<fff", h, 108, 352.0, 1.0, 0.0)
    data = bytes(h) + np.ascontiguousarray(vol, dtype=np.uint8).tobytes()
    with gzip.open(path, "wb", compresslevel=1) as f:
        f.write(data)


def erode_ball(mask, r):
    """Binary erosion by a ball of radius r (outside the volume counts as false)."""
    out = mask.copy()
    Z, Y, X = mask.shape
    pad = np.zeros((Z + 2 * r, Y + 2 * r, X + 2 * r), bool)
    pad[r:r + Z, r:r + Y, r:r + X] = mask
    for dz in range(-r, r + 1):
        for dy in range(-r, r + 1):
            for dx in range(-r, r + 1):
                if dx * dx + dy * dy + dz * dz <= r * r and (dx or dy or dz):
                    out &= pad[r + dz:r + dz + Z, r + dy:r + dy + Y, r + dx:r + dx + X]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("data", nargs="?", default=None)
    ap.add_argument("--gcut", default=os.path.join(REPO, "build", "bin", "gcut"))
    ap.add_argument("--out", default=os.path.join(REPO, "build", "eval"))
    ap.add_argument("--skip-3d", action="store_true")
    ap.add_argument("--ball", type=int, default=3, help="3-D seed erosion radius (voxels)")
    ap.add_argument("--no-pin", action="store_true")
    ap.add_argument("--repeat", type=int, default=1, help="runs per image (median time)")
    ap.add_argument("--erosion", type=int, default=31,
                    help="2-D seed erosion ellipse size in px (the issue's protocol: 31)")
    args = ap.parse_args()
    if cv2 is None:
        sys.exit("%s: needs OpenCV's Python module (cv2) for its peer: run scripts/install-deps.sh "
                 "--bench as root, or pip install opencv-python-headless" % os.path.basename(sys.argv[0]))
    data = os.path.abspath(args.data) if args.data else os.path.join(REPO, "..", "shared", "data")
    args.out = os.path.abspath(args.out)
    gcut = os.path.abspath(args.gcut)
    if not os.path.exists(gcut):
        sys.exit("eval_segmentation: %s not found (run make)" % gcut)
    if not args.no_pin and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {0})
    od = os.path.join(args.out, "segmentation")
    os.makedirs(od, exist_ok=True)
    spec2 = os.path.join(REPO, "energies", "segment.gce")
    spec3 = os.path.join(REPO, "energies", "segment3d.gce")

    rows, cmds, cv_runs = [], [], []
    gc_dir = os.path.join(data, "segmentation", "grabcut")
    for ip in sorted(glob.glob(os.path.join(gc_dir, "images", "*"))):
        base = os.path.splitext(os.path.basename(ip))[0]
        tp = os.path.join(gc_dir, "ground_truth", base + ".bmp")
        img = cv2.imread(ip, cv2.IMREAD_COLOR)
        truth = cv2.imread(tp, cv2.IMREAD_GRAYSCALE)
        obj, bkg = seeds_from_truth(truth, args.erosion)
        seeds = np.full(truth.shape, 128, np.uint8)
        seeds[obj] = 255
        seeds[bkg] = 0
        sp = os.path.join(od, base + "_seeds.png")
        cv2.imwrite(sp, seeds)
        mp = os.path.join(od, base + "_gcut.png")
        t_gs, t_cvs, e_cvs = [], [], []
        for r in range(max(1, args.repeat)):  # interleaved: gcut, grabCut, gcut, ...
            f, cmd = run_gcut(gcut, [spec2, "image=" + ip, "seeds=" + sp, "-o", mp])
            t_gs.append(float(f["seconds"]))
            # grabCut's GMM initialisation (k-means) draws from OpenCV's global RNG:
            # seed it per run so that the figures are reproducible; with --repeat its
            # error is the mean over the seeds 0..N-1
            cv2.setRNGSeed(r)
            fg_cv, t = grabcut(img, obj, bkg)
            t_cvs.append(t)
            e_cvs.append(error_rate(fg_cv, truth))
        cmds.append(cmd)
        fg = cv2.imread(mp, cv2.IMREAD_GRAYSCALE) > 127
        e_g, t_g, t_cv = error_rate(fg, truth), float(np.median(t_gs)), float(np.median(t_cvs))
        e_cv = float(np.mean(e_cvs))
        cv_runs.append(e_cvs)
        rows.append((base, e_g, t_g, e_cv, t_cv))
        panel = np.hstack([overlay(img, fg, obj, bkg), overlay(img, fg_cv, obj, bkg)])
        cv2.imwrite(os.path.join(od, base + "_panel.png"), panel)

    lines = ["| image | gcut segment.gce error % | seconds | OpenCV grabCut error % | seconds |",
             "|---|---:|---:|---:|---:|"]
    for r in rows:
        lines.append("| %s | %.2f | %.3f | %.2f | %.3f |" % r)
    if rows:
        m = np.mean([r[1] for r in rows]), np.mean([r[2] for r in rows]), \
            np.mean([r[3] for r in rows]), np.mean([r[4] for r in rows])
        lines.append("| **mean (%d images)** | **%.3f** | %.3f | **%.3f** | %.3f |" % ((len(rows),) + m))
        lines.append("")
        lines.append("gcut faster than grabCut on %d of %d images; mean time ratio grabCut/gcut = %.1fx."
                     % (sum(r[2] < r[4] for r in rows), len(rows), m[3] / m[1]))
        if args.repeat > 1:
            per_seed = np.mean(np.array(cv_runs), axis=0)
            lines.append("grabCut mean error per RNG seed 0..%d: %s %% (gcut is deterministic)."
                         % (args.repeat - 1, ", ".join("%.3f" % v for v in per_seed)))
    table2 = "\n".join(lines)

    table3 = ""
    if not args.skip_3d:
        vd = os.path.join(data, "volume", "mni152_2009a")
        t1 = os.path.join(vd, "mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz")
        wm, hdr = read_nii(os.path.join(vd, "mni_icbm152_wm_tal_nlin_sym_09a_converted.nii.gz"))
        truth = wm > 127
        obj = erode_ball(truth, args.ball)
        bkg = erode_ball(~truth, args.ball)
        seeds = np.full(truth.shape, 128, np.uint8)
        seeds[obj] = 255
        seeds[bkg] = 0
        sp = os.path.join(od, "mni_wm_seeds.nii.gz")
        write_nii_u8(sp, seeds, hdr)
        mp = os.path.join(od, "mni_wm_gcut.nii.gz")
        f, cmd = run_gcut(gcut, [spec3, "volume=" + t1, "seeds=" + sp, "-o", mp])
        cmds.append(cmd)
        res, _ = read_nii(mp)
        fg = res > 127
        dice = 2.0 * (fg & truth).sum() / (fg.sum() + truth.sum())
        free = seeds == 128
        dice_free = 2.0 * (fg & truth & free).sum() / ((fg & free).sum() + (truth & free).sum())
        z = truth.shape[0] // 2
        t1v, _ = read_nii(t1)
        sl = np.clip(t1v[z], 0, 255).astype(np.uint8)
        o = cv2.cvtColor(sl, cv2.COLOR_GRAY2BGR)
        o[fg[z] & ~truth[z]] = (0, 0, 255)
        o[~fg[z] & truth[z]] = (255, 0, 0)
        o[fg[z] & truth[z]] = (0, 200, 0)
        cv2.imwrite(os.path.join(od, "mni_wm_slice.png"), np.flipud(o))
        table3 = ("| volume | voxels | seeds (obj / bkg) | Dice | Dice on unseeded voxels | seconds | cost_seconds | optimize_seconds |\n"
                  "|---|---:|---:|---:|---:|---:|---:|---:|\n"
                  "| MNI152 2009a, WM = wm > 127 | %d | %d / %d | %.4f | %.4f | %s | %s | %s |\n"
                  % (truth.size, obj.sum(), bkg.sum(), dice, dice_free, f["seconds"],
                     f.get("cost_seconds", "-"), f.get("optimize_seconds", "-")))
    pin = "pinned to CPU 0" if not args.no_pin else "not pinned"
    if args.repeat > 1:
        pin += ", median of %d interleaved runs" % args.repeat
    report = ("# Segmentation with seeds from the truth\n\n## GrabCut images (2-D)\n\n%s\n\n"
              "Seeds: truth 255/0 regions eroded by a %dx%d ellipse; error = misclassified / pixels "
              "outside the 128 band; grabCut: same seeds, rest GC_PR_FGD, 5 iterations. "
              "seconds: gcut `seconds=` (reading to writing) / grabCut call, %s.\n\n"
              "## MNI152 white matter (3-D)\n\n%s\nSeeds: truth and complement eroded by a ball of radius %d.\n\n"
              "Command: `%s`\n\ngcut runs:\n%s\n" % (
                  table2, args.erosion, args.erosion, pin, table3 or "(skipped)\n", args.ball,
                  " ".join(["scripts/eval_segmentation.py"] + sys.argv[1:]),
                  "\n".join("    " + c for c in cmds[:2] + (["    ..."] if len(cmds) > 3 else []) + cmds[-1:])))
    with open(os.path.join(args.out, "segmentation.md"), "w") as fo:
        fo.write(report)
    print(report)


if __name__ == "__main__":
    main()
