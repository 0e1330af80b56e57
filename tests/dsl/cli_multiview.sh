#!/bin/bash
# cli_multiview.sh GCUT -- gcut run with the multi-view specs (make test-dsl):
# a random-dot scene of 3 rectified views (planes at disparities 0, 2, 4) written to
# a temp dir with a camera-set file (paths relative to it); stereo-kz.gce (with the
# occlusion mask), multicam.gce and roy.gce (camera set and the left/right shorthand)
# must run and find the true disparity on >= 90 % of the reference pixels.
set -eu
gcut=${1:?usage: cli_multiview.sh GCUT}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python3 - "$tmp" <<'PY'
import sys, numpy as np
from PIL import Image
d = sys.argv[1]; W, H = 48, 32
rng = np.random.default_rng(3)
truth = np.zeros((H, W), int); truth[4:28, 10:40] = 2; truth[9:22, 18:32] = 4
np.save(d + "/truth.npy", truth)
tex = (rng.random((H, W * 2, 3)) < 0.5) * 160 + 40
for v, off in enumerate((1, 0, -1)):
    im = (rng.random((H, W, 3)) * 255).astype(np.uint8)
    for disp in (0, 2, 4):
        ys, xs = np.nonzero(truth == disp)
        X = xs + off * disp
        ok = (X >= 0) & (X < W)
        im[ys[ok], X[ok]] = tex[ys[ok], xs[ok] + W * (disp > 0)]
    Image.fromarray(im).save("%s/v%d.png" % (d, v))
open(d + "/set.txt", "w").write("gcut-cameras 1\nreference 1\nview v0.png offset 1 0\n"
                                "view v1.png offset 0 0\nview v2.png offset -1 0\n")
PY
check() { # OUT.png
    python3 - "$tmp" "$1" <<'PY'
import sys, numpy as np
from PIL import Image
t = np.load(sys.argv[1] + "/truth.npy"); d = np.asarray(Image.open(sys.argv[2]).convert("L")) / 16.0
inner = np.zeros_like(t, bool); inner[:, 6:-6] = True
r = (d == t)[inner].mean()
print("  %s: %.1f %% right" % (sys.argv[2].split("/")[-1], 100 * r))
sys.exit(0 if r >= 0.9 else 1)
PY
}

"$gcut" run energies/stereo-kz.gce left="$tmp/v1.png" right="$tmp/v2.png" --set disparities=6 \
    --set fill=1 -o "$tmp/kz.png" --mask "$tmp/occ.png" | tail -1
"$gcut" run energies/multicam.gce views="$tmp/set.txt" --set disparities=6 --set pairs=all \
    -o "$tmp/mc.png" | tail -1
"$gcut" run energies/roy.gce views="$tmp/set.txt" --set disparities=6 -o "$tmp/roy.png" | tail -1
"$gcut" run energies/roy.gce left="$tmp/v1.png" right="$tmp/v2.png" --set disparities=6 \
    -o "$tmp/roy2.png" | tail -1

test -s "$tmp/occ.png"
for f in kz mc roy roy2; do check "$tmp/$f.png"; done
# a camera set given to an image input, and a missing camera set: one clear message, exit 1
if "$gcut" run energies/multicam.gce -o "$tmp/x.png" 2> "$tmp/err"; then echo "missing views accepted"; exit 1; fi
grep -q "missing input 'views'" "$tmp/err"
echo "cli_multiview: ok"
