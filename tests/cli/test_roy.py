"""`gcut roy`: Roy-Cox stereo over a camera set.  Synthetic scenes rendered here
with known geometry: general (rotated, translated) cameras looking at two planes,
and a rectified random-dot stereogram with planes at disparities 0, 4, 8 (Roy fig. 9)."""
import numpy as np
import pytest
from PIL import Image

from conftest import run


def read_pfm(path):
    with open(path, "rb") as f:
        f.readline()
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        a = np.frombuffer(f.read(), dtype="<f4" if scale < 0 else ">f4")
    return a.reshape(h, w)[::-1].astype(np.float64)


def rot_y(deg):
    a = np.radians(deg)
    return np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])


def rot_x(deg):
    a = np.radians(deg)
    return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])


class Texture:
    """Random dots on the world (X, Y) plane, bilinearly interpolated."""

    def __init__(self, rng, n=100, extent=8.0):  # ~1.5 px per dot, no aliasing
        self.t = rng.integers(0, 256, size=(n, n)).astype(np.float64)
        self.n, self.ext = n, extent

    def __call__(self, X, Y):
        u = (X + self.ext / 2) / self.ext * (self.n - 1)
        v = (Y + self.ext / 2) / self.ext * (self.n - 1)
        u = np.clip(u, 0, self.n - 1.001)
        v = np.clip(v, 0, self.n - 1.001)
        x0, y0 = u.astype(int), v.astype(int)
        fx, fy = u - x0, v - y0
        t = self.t
        return ((1 - fy) * ((1 - fx) * t[y0, x0] + fx * t[y0, x0 + 1]) +
                fy * ((1 - fx) * t[y0 + 1, x0] + fx * t[y0 + 1, x0 + 1]))


def render(K, R, t, W, H, tex_fg, tex_bg, z_fg, z_bg, x_edge):
    """Image of a foreground plane z = z_fg (world X > x_edge) over a background
    plane z = z_bg; returns the image and the depth (along the camera axis)."""
    C = -R.T @ t
    u, v = np.meshgrid(np.arange(W), np.arange(H))
    rays = np.linalg.inv(K) @ np.stack([u.ravel(), v.ravel(), np.ones(u.size)])
    d = R.T @ rays  # world directions
    lam_fg = (z_fg - C[2]) / d[2]
    P_fg = C[:, None] + lam_fg * d
    hit_fg = (P_fg[0] > x_edge) & (lam_fg > 0)
    lam_bg = (z_bg - C[2]) / d[2]
    P_bg = C[:, None] + lam_bg * d
    img = np.where(hit_fg, tex_fg(P_fg[0], P_fg[1]), tex_bg(P_bg[0], P_bg[1]))
    X = np.where(hit_fg, P_fg, P_bg)
    depth = (R @ X + t[:, None])[2]
    return img.reshape(H, W), depth.reshape(H, W), hit_fg.reshape(H, W)


def fmt(a):
    return " ".join(repr(float(x)) for x in np.ravel(a))


def test_general_cameras_two_planes(gcut, tmp_path):
    rng = np.random.default_rng(3)
    W, H = 96, 72
    K = np.array([[90.0, 0, W / 2], [0, 90.0, H / 2], [0, 0, 1]])
    tex_fg, tex_bg = Texture(rng), Texture(rng)
    z_fg, z_bg, x_edge = 4.0, 5.0, 0.0
    views = [(np.eye(3), np.zeros(3))]
    for C, R in (([1.0, 0, 0], rot_y(-6)), ([-1.0, 0, 0], rot_y(6)),
                 ([0, 0.8, 0.2], rot_x(5)), ([0.6, -0.8, -0.2], rot_x(-5) @ rot_y(3))):
        C = np.array(C)
        views.append((R, -R @ C))
    lines = ["gcut-cameras 1", "reference 0"]
    for i, (R, t) in enumerate(views):
        img, depth, fg = render(K, R, t, W, H, tex_fg, tex_bg, z_fg, z_bg, x_edge)
        if i == 0:
            truth, truth_fg = depth, fg
        Image.fromarray(np.clip(np.round(img), 0, 255).astype(np.uint8)).save(tmp_path / ("v%d.png" % i))
        lines.append("view v%d.png K %s R %s t %s" % (i, fmt(K), fmt(R), fmt(t)))
    (tmp_path / "cams.txt").write_text("\n".join(lines) + "\n")
    r = gcut("roy", tmp_path / "cams.txt", "--depths", 11, "--near", 4, "--far", 5, "--steps", "depth",
             "--neighbours", 4, "-o", tmp_path / "d.pfm", "--ply", tmp_path / "c.ply", "--ply-min", 0)
    assert r.rc == 0, r.err
    f = r.last
    assert f["labels"] == "11" and f["views"] == "5" and float(f["near"]) == 4 and float(f["far"]) == 5
    got = read_pfm(tmp_path / "d.pfm")
    assert set(np.round(np.unique(got), 6)) <= set(np.round(np.linspace(4, 5, 11), 6))
    # interior pixels away from the depth edge (3 px) and the borders (6 px)
    edge = np.zeros_like(truth_fg)
    for dx in range(-3, 4):
        edge |= np.roll(truth_fg, dx, axis=1) != truth_fg
    inner = np.zeros_like(edge)
    inner[6:-6, 6:-6] = True
    ok = np.abs(got - truth) < 0.05
    frac = ok[inner & ~edge].mean()
    print("exact fraction", frac)
    assert frac >= 0.97, frac
    # the point cloud lies on the planes
    pts = np.loadtxt(tmp_path / "c.ply", skiprows=11)
    assert pts.shape[0] == W * H
    zs = pts[:, 2]
    assert (np.minimum(np.abs(zs - 4), np.abs(zs - 5)) < 0.06).mean() > 0.9


def test_rectified_random_dot_stereogram(gcut, tmp_path):
    """Roy fig. 9: planes at disparities 0, 4 and 8 in a random-dot stereogram."""
    rng = np.random.default_rng(9)
    W, H = 120, 90
    disp = np.zeros((H, W), int)
    disp[20:70, 25:95] = 4
    disp[35:55, 45:75] = 8
    left = rng.integers(0, 256, size=(H, W + 16)).astype(np.uint8)
    # right(x - d) = left(x); fill right pixels from far to near so nearer planes win
    right = rng.integers(0, 256, size=(H, W)).astype(np.uint8)
    L = left[:, :W].copy()
    for dval in (0, 4, 8):
        ys, xs = np.nonzero(disp == dval)
        ok = xs - dval >= 0
        right[ys[ok], xs[ok] - dval] = L[ys[ok], xs[ok]]
    Image.fromarray(L).save(tmp_path / "l.png")
    Image.fromarray(right).save(tmp_path / "r.png")
    (tmp_path / "rds.txt").write_text("gcut-cameras 1\nview l.png offset 0 0\nview r.png offset -1 0\n")
    r = gcut("roy", tmp_path / "rds.txt", "--disparities", 10, "-o", tmp_path / "d.pfm")
    assert r.rc == 0, r.err
    got = read_pfm(tmp_path / "d.pfm")
    # visible in both views: the right pixel x - d is not covered by a nearer plane
    vis = np.zeros((H, W), bool)
    for y in range(H):
        for x in range(W):
            d = disp[y, x]
            xr = x - d
            vis[y, x] = xr >= 0 and all(not (x2 - disp[y, x2] == xr and disp[y, x2] > d)
                                        for x2 in range(max(0, xr), min(W, xr + 9)))
    far = np.ones((H, W), bool)
    for dy in range(-2, 3):
        for dx in range(-2, 3):
            far &= np.roll(np.roll(disp, dy, 0), dx, 1) == disp
    m = vis & far
    m[:2] = m[-2:] = False
    m[:, :2] = m[:, -2:] = False
    frac = (got == disp)[m].mean()
    assert frac >= 0.99, frac


def test_roy_errors(gcut, tmp_path):
    (tmp_path / "one.txt").write_text("gcut-cameras 1\nview a.png offset 0 0\n")
    r = gcut("roy", tmp_path / "one.txt", "-o", tmp_path / "d.pfm")
    assert r.rc == 1 and "two views" in r.err
    (tmp_path / "two.txt").write_text("gcut-cameras 1\nview a.png K 1 0 0 0 1 0 0 0 1 R 1 0 0 0 1 0 0 0 1 t 0 0 0\n"
                                      "view b.png K 1 0 0 0 1 0 0 0 1 R 1 0 0 0 1 0 0 0 1 t 1 0 0\n")
    r = gcut("roy", tmp_path / "two.txt", "-o", tmp_path / "d.pfm")
    assert r.rc == 2 and "--near" in r.err
    r = gcut("roy", tmp_path / "two.txt", "--near", 1, "--far", 2, "-o", tmp_path / "d.pfm")
    assert r.rc == 1 and "a.png" in r.err


def test_roy_argument_errors(gcut, tmp_path):
    """--smoothness < 0 is refused (it silently became the default), a --scale that
    empties the images names the option (it was OpenCV's assertion text), and a
    view listed twice in --views is refused (it was used twice)."""
    im = np.zeros((12, 16, 3), np.uint8)
    for name in ("a", "b", "c"):
        Image.fromarray(im).save(str(tmp_path / (name + ".png")))
    (tmp_path / "set.txt").write_text("gcut-cameras 1\nreference 0\nview a.png offset 0 0\n"
                                      "view b.png offset -1 0\nview c.png offset -2 0\n")
    base = ["roy", tmp_path / "set.txt", "-o", tmp_path / "d.pfm", "--disparities", 4]
    r = gcut(*base, "--smoothness", -5)
    assert r.rc == 2 and "--smoothness must be >= 0" in r.err, r.err
    r = gcut(*base, "--scale", 0.001)
    assert r.rc == 2 and "--scale" in r.err and "empty" in r.err, r.err
    r = gcut(*base, "--views", "1,1,2")
    assert r.rc == 2 and "listed twice" in r.err, r.err
    assert gcut(*base, "--views", "1,2").rc == 0
