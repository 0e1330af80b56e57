"""gcut.Spec with camera sets: Spec.bind_view and lists of views for inputs of
kind cameras (energies/multicam.gce, energies/roy.gce), checked against the C
path (`gcut run` on the same images written to PNG and a camera-set file,
docs/cameras.md) and against the true disparities of a synthetic scene.
energies/stereo-kz.gce takes two images (left, right), not a camera set: it is
run through bind and compared with `gcut run` the same way.

The scene: a random-dot texture on planes at disparities 0, 2, 4, seen by
rectified views with offsets (ox, 0): at disparity d the reference pixel (x, y)
is at (x + ox d, y) in view ox, so P = [I | (ox, 0, 0)^T]; the reference view
has offset 0.
"""
import os
import subprocess

import numpy as np
import pytest

import gcut

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SPECS = os.path.join(ROOT, "energies")
MULTICAM = os.path.join(SPECS, "multicam.gce")
ROY = os.path.join(SPECS, "roy.gce")
KZ = os.path.join(SPECS, "stereo-kz.gce")

pytestmark = pytest.mark.skipif(not gcut._ffi.has("gcut_spec_bind_view"),
                                reason="libgcut built without the spec API")

W, H, NDISP = 48, 32, 6


def _cli():
    """The gcut CLI next to the library under test ($GCUT first), or None."""
    cands = [os.environ.get("GCUT")]
    lib = os.environ.get("GCUT_LIBRARY")
    if lib:
        cands.append(os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(lib))),
                                  "bin", "gcut"))
    cands.append(os.path.join(ROOT, "build", "bin", "gcut"))
    for c in cands:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    return None


def P(ox, oy=0.0):
    return np.hstack([np.eye(3), [[ox], [oy], [0.0]]])


def scene(offsets, seed=3, gray=False):
    """Views (uint8, (H, W, 3) or (H, W)) for the given x offsets, and the true
    disparity map of the reference view (offset 0)."""
    rng = np.random.default_rng(seed)
    truth = np.zeros((H, W), int)
    truth[4:28, 10:40] = 2
    truth[9:22, 18:32] = 4
    tex = (rng.random((H, 2 * W, 3)) < 0.5) * 160 + 40
    views = []
    for off in offsets:
        im = (rng.random((H, W, 3)) * 255).astype(np.uint8)
        for disp in (0, 2, 4):                       # back to front: nearer planes win
            ys, xs = np.nonzero(truth == disp)
            X = xs + off * disp
            ok = (X >= 0) & (X < W)
            im[ys[ok], X[ok]] = tex[ys[ok], xs[ok] + W * (disp > 0)]
        views.append(im[:, :, 0].copy() if gray else im)
    return views, truth


def inner(a):
    """Away from the left/right borders (no match there for some views)."""
    return a[:, 6:-6]


def read_pfm(path):
    with open(path, "rb") as f:
        assert f.readline().strip() == b"Pf"
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        a = np.frombuffer(f.read(), dtype="<f4" if scale < 0 else ">f4")
    return a.reshape(h, w)[::-1].astype(np.float32)


def run_cli(tmp_path, spec, bindings, params):
    """`gcut run spec NAME=PATH ... --set k=v ... --labels L.pfm`: (labels, energy)."""
    gcut_bin = _cli()
    if gcut_bin is None:
        pytest.skip("the gcut CLI is not built (build/bin/gcut or $GCUT)")
    out = str(tmp_path / "labels.pfm")
    cmd = [gcut_bin, "run", spec] + ["%s=%s" % kv for kv in bindings.items()]
    for k, v in params.items():
        cmd += ["--set", "%s=%s" % (k, v)]
    cmd += ["--labels", out]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    last = dict(f.split("=", 1) for f in r.stdout.strip().splitlines()[-1].split())
    return read_pfm(out), float(last["energy"])


def write_set(tmp_path, views, offsets, name="set.txt"):
    """PNG files + a rectified camera-set file (docs/cameras.md, paths relative to it)."""
    Image = pytest.importorskip("PIL.Image")
    lines = ["gcut-cameras 1", "reference %d" % list(offsets).index(0)]
    for i, (im, off) in enumerate(zip(views, offsets)):
        fn = "v%d.png" % i
        Image.fromarray(im).save(str(tmp_path / fn))
        lines.append("view %s offset %g 0" % (fn, off))
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n")
    return str(path)


# ---- multicam: a rectified triple ---------------------------------------------------
@pytest.mark.skipif(not os.path.exists(MULTICAM), reason="energies/multicam.gce missing")
@pytest.mark.parametrize("gray", [False, True])
def test_multicam_triple_bind_view_equals_cli(tmp_path, gray):
    offsets = (1, 0, -1)
    views, truth = scene(offsets, gray=gray)
    params = {"disparities": NDISP, "pairs": "all"}
    s = gcut.Spec(MULTICAM)
    for k, v in params.items():
        s.set_param(k, v)
    for i, (im, off) in enumerate(zip(views, offsets)):
        s.bind_view("views", i, im, P(off))
    out = s.run()
    lab = out["label"]
    assert lab.shape == (H, W)
    # (b) the true disparity almost everywhere
    assert (inner(lab) == inner(truth)).mean() >= 0.9
    # (a) the C path on the same images gives the same labeling and energy
    cli_lab, cli_e = run_cli(tmp_path, MULTICAM, {"views": write_set(tmp_path, views, offsets)},
                             params)
    assert np.array_equal(lab, cli_lab)
    assert s.energy == cli_e
    # a list of (image, P) pairs through run(inputs=...) binds the same set
    s2 = gcut.Spec(MULTICAM)
    out2 = s2.run(inputs={"views": [(im, P(off)) for im, off in zip(views, offsets)]},
                  params=params)
    assert np.array_equal(out2["label"], lab) and s2.energy == s.energy
    # P may be any array-like 3x4 (nested lists), and any nonzero scale c [I | o]
    s3 = gcut.Spec(MULTICAM)
    s3.bind("views", [(views[0], P(1).tolist()), (views[1], 2 * P(0)), (views[2], -P(-1))])
    assert np.array_equal(s3.run(params=params)["label"], lab)


def test_rebinding_a_set_replaces_it():
    """Binding view 0 again starts a new set: a 3-view set then a 2-view one runs
    as the 2-view one."""
    offsets = (1, 0, -1)
    views, _ = scene(offsets)
    params = {"disparities": NDISP}
    a = gcut.Spec(ROY)
    a.bind("views", [(im, P(o)) for im, o in zip(views, offsets)])
    a.bind("views", [(views[1], P(0)), (views[2], P(-1))])
    b = gcut.Spec(ROY)
    b.bind("views", [(views[1], P(0)), (views[2], P(-1))])
    ea, eb = a.run(params=params), b.run(params=params)
    assert np.array_equal(ea["label"], eb["label"]) and a.energy == b.energy


# ---- roy: a rectified pair as a camera set ------------------------------------------------
@pytest.mark.skipif(not os.path.exists(ROY), reason="energies/roy.gce missing")
def test_roy_pair_bind_view_equals_cli(tmp_path):
    offsets = (0, -1)
    views, truth = scene(offsets, seed=5)
    params = {"disparities": NDISP}
    s = gcut.Spec(ROY)
    out = s.run(inputs={"views": [(im, P(o)) for im, o in zip(views, offsets)]}, params=params)
    lab = out["label"]
    assert (inner(lab) == inner(truth)).mean() >= 0.9
    cli_lab, cli_e = run_cli(tmp_path, ROY, {"views": write_set(tmp_path, views, offsets)},
                             params)
    assert np.array_equal(lab, cli_lab) and s.energy == cli_e


# ---- stereo-kz: two images, not a camera set -------------------------------------------------
@pytest.mark.skipif(not os.path.exists(KZ), reason="energies/stereo-kz.gce missing")
def test_stereo_kz_pair_equals_cli(tmp_path):
    Image = pytest.importorskip("PIL.Image")
    views, truth = scene((0, -1), seed=7)
    params = {"disparities": NDISP, "fill": "true"}
    s = gcut.Spec(KZ)
    assert [i["kind"] for i in s.inputs] == ["rgb", "rgb"]
    with pytest.raises(gcut.InvalidArgument, match="not a camera set"):
        s.bind_view("left", 0, views[0], P(0))
    out = s.run(inputs={"left": views[0], "right": views[1]}, params=params)
    lab = out["label"]
    assert (inner(lab) == inner(truth)).mean() >= 0.9
    for i, im in enumerate(views):
        Image.fromarray(im).save(str(tmp_path / ("k%d.png" % i)))
    cli_lab, cli_e = run_cli(tmp_path, KZ, {"left": str(tmp_path / "k0.png"),
                                            "right": str(tmp_path / "k1.png")}, params)
    assert np.array_equal(lab, cli_lab) and s.energy == cli_e


# ---- progress and cancel of the scene models ---------------------------------------------------
@pytest.mark.skipif(not os.path.exists(MULTICAM), reason="energies/multicam.gce missing")
@pytest.mark.parametrize("spec", ["kz", "multicam", "multicam12"])
def test_scene_progress_and_cancel(spec):
    """Spec.run(progress=...) reaches the scene models: every expansion move is
    reported with a non-increasing energy, the final one is the run's; returning
    True cancels with gcut.Cancelled and the best result so far stays readable."""
    if spec == "kz":
        views, _ = scene((0, -1), seed=7)
        path, inputs = KZ, {"left": views[0], "right": views[1]}
    else:
        offsets = (1, 0, -1)
        views, _ = scene(offsets)
        path, inputs = MULTICAM, {"views": [(im, P(o)) for im, o in zip(views, offsets)]}
    params = {"disparities": NDISP}
    if spec == "multicam12":
        params["algorithm"] = 12
    seen = []
    s = gcut.Spec(path)
    s.run(inputs=inputs, params=params, progress=lambda c, l, e: seen.append((c, l, e)))
    assert len(seen) >= NDISP and seen[0][0] == 1
    energies = [e for _, _, e in seen]
    assert all(b <= a + 1e-9 * (1 + abs(a)) for a, b in zip(energies, energies[1:]))
    assert energies[-1] == s.energy
    calls = []
    with pytest.raises(gcut.Cancelled, match="cancelled"):
        s.run(progress=lambda c, l, e: calls.append(e) or len(calls) >= 2)
    assert len(calls) == 2
    lab = s.get_labels()             # the labeling the cancelled run had reached
    assert lab.shape == (H, W) and lab.min() >= (-1 if spec == "kz" else 0) and lab.max() < NDISP  # kz: -1 occluded


# ---- errors ---------------------------------------------------------------------------------
@pytest.fixture
def mc():
    if not os.path.exists(MULTICAM):
        pytest.skip("energies/multicam.gce missing")
    return gcut.Spec(MULTICAM)


@pytest.mark.parametrize("bad", [np.eye(3), np.zeros(12), np.zeros((4, 3)), [[1, 0, 0], [0, 1]],
                                 "P"])
def test_wrong_P_shape(mc, bad):
    views, _ = scene((0,))
    with pytest.raises(gcut.InvalidArgument, match=r"bind_view\(views, 0\): P must be a 3x4"):
        mc.bind_view("views", 0, views[0], bad)
    with pytest.raises(gcut.InvalidArgument, match="P must be a 3x4"):
        mc.bind("views", [(views[0], bad)])


def test_non_finite_P_and_image(mc):
    views, _ = scene((0,))
    bad = P(0)
    bad[0, 3] = np.nan
    with pytest.raises(gcut.InvalidArgument, match="view 0: P has a non-finite entry"):
        mc.bind_view("views", 0, views[0], bad)
    im = views[0].astype(np.float32)
    im[3, 4, 1] = np.inf
    with pytest.raises(gcut.InvalidArgument, match="view 0 has a non-finite sample"):
        mc.bind_view("views", 0, im)


def test_view_out_of_order(mc):
    views, _ = scene((1, 0, -1))
    with pytest.raises(gcut.InvalidArgument, match=r"view 1 bound before view 0 \(bind views in order"):
        mc.bind_view("views", 1, views[1], P(0))
    mc.bind_view("views", 0, views[0], P(1))
    with pytest.raises(gcut.InvalidArgument, match="view 2 bound before view 1"):
        mc.bind_view("views", 2, views[2], P(-1))
    with pytest.raises(gcut.InvalidArgument, match="view numbers are 0, 1, 2"):
        mc.bind_view("views", -1, views[0], P(1))


def test_size_mismatch_between_views(mc):
    views, _ = scene((1, 0))
    mc.bind_view("views", 0, views[0], P(1))
    with pytest.raises(gcut.InvalidArgument,
                       match=r"input 'views' view 1 is 40x32 with 3 channel\(s\) but view 0 is 48x32 with 3"):
        mc.bind_view("views", 1, views[1][:, :40], P(0))
    with pytest.raises(gcut.InvalidArgument, match="view 1 is 48x32 with 1 channel"):
        mc.bind_view("views", 1, views[1][:, :, 0], P(0))
    with pytest.raises(gcut.InvalidArgument, match="view 1 is 48x20"):
        mc.bind("views", [(views[0], P(1)), (views[1][:20], P(0))])


def test_bad_images_and_inputs(mc):
    views, _ = scene((0,))
    with pytest.raises(gcut.InvalidArgument, match=r"shape \(\d+,\)"):
        mc.bind_view("views", 0, views[0].ravel())
    with pytest.raises(gcut.InvalidArgument, match="has 2 channels"):
        mc.bind_view("views", 0, views[0][:, :, :2])
    with pytest.raises(gcut.InvalidArgument, match="is a camera set: give a list"):
        mc.bind("views", views[0])
    with pytest.raises(gcut.InvalidArgument, match="empty camera set"):
        mc.bind("views", [])
    with pytest.raises(gcut.InvalidArgument, match="unknown input 'nope'"):
        mc.bind_view("nope", 0, views[0])


def test_plain_images_are_identity_cameras(mc):
    """A list of images without P binds [I | 0] cameras, the same as (image, None)
    pairs and as explicit P = [I | 0]."""
    views, _ = scene((1, 0, -1))
    res = []
    for spec_views in (list(views), [(im, None) for im in views], [(im, P(0)) for im in views]):
        s = gcut.Spec(MULTICAM)
        out = s.run(inputs={"views": spec_views}, params={"disparities": NDISP})
        res.append((out["label"], s.energy))
    for lab, e in res[1:]:
        assert np.array_equal(lab, res[0][0]) and e == res[0][1]
