"""Camera sets (`gcut cameras`): Middlebury _par.txt and gcut-cameras files,
P = K[R|t], projections, centres and RQ decomposition checked with numpy;
malformed files give file:line:col."""
import os
import re

import numpy as np
import pytest

from conftest import DATA, run


def rotation(rng):
    q, r = np.linalg.qr(rng.standard_normal((3, 3)))
    q = q @ np.diag(np.sign(np.diag(r)))
    if np.linalg.det(q) < 0:
        q[:, 0] *= -1
    return q


def random_camera(rng):
    K = np.array([[rng.uniform(300, 2000), rng.uniform(-5, 5), rng.uniform(100, 400)],
                  [0, rng.uniform(300, 2000), rng.uniform(100, 300)],
                  [0, 0, 1.0]])
    R = rotation(rng)
    t = rng.standard_normal(3)
    return K, R, t


def fields(line):
    return dict(f.split("=", 1) for f in line.split())


def nums(s):
    return np.array([float(x) for x in s.split(",")])


def fmt(a):
    return " ".join(repr(float(x)) for x in np.ravel(a))


def test_middlebury_par(gcut, tmp_path):
    rng = np.random.default_rng(5)
    cams = [random_camera(rng) for _ in range(4)]
    lines = ["%d" % len(cams)]
    for i, (K, R, t) in enumerate(cams):
        lines.append("im%02d.png %s %s %s" % (i, fmt(K), fmt(R), fmt(t)))
    f = tmp_path / "set_par.txt"
    f.write_text("\n".join(lines) + "\n")
    X = np.array([0.3, -0.2, 4.0])
    r = gcut("cameras", f, "--project", *X)
    assert r.rc == 0, r.err
    out = r.out.strip().splitlines()
    assert fields(out[-1]) == {"views": "4", "format": "middlebury", "rectified": "0", "reference": "0"}
    for i, (K, R, t) in enumerate(cams):
        v = fields(out[i])
        assert v["image"] == "im%02d.png" % i
        P = K @ np.hstack([R, t[:, None]])
        assert np.allclose(nums(v["P"]).reshape(3, 4), P, rtol=1e-12, atol=1e-9)
        assert np.allclose(nums(v["centre"]), -R.T @ t, atol=1e-9)
        p = P @ np.append(X, 1)
        assert np.allclose([float(v["x"]), float(v["y"])], p[:2] / p[2], rtol=1e-9)
        assert np.isclose(float(v["depth"]), (R @ X + t)[2], rtol=1e-9)


def test_projection_matrix_decomposed(gcut, tmp_path):
    """A bare P (any scale, either sign) decomposes back into K, R, t."""
    rng = np.random.default_rng(6)
    text = ["gcut-cameras 1", "reference 1"]
    cams = []
    for i in range(3):
        K, R, t = random_camera(rng)
        s = [1.0, -2.5, 1e-3][i]
        P = s * K @ np.hstack([R, t[:, None]])
        cams.append((K, R, t))
        text.append('view "dir with space/v%d.png" P %s' % (i, fmt(P[0])))
        text.append("   %s" % fmt(P[1]))  # numbers may continue on the next lines
        text.append("   %s  # a comment" % fmt(P[2]))
    f = tmp_path / "c.txt"
    f.write_text("\n".join(text) + "\n")
    r = gcut("cameras", f)
    assert r.rc == 0, r.err
    out = r.out.strip().splitlines()
    assert fields(out[-1])["reference"] == "1"
    for i, (K, R, t) in enumerate(cams):
        v = dict(re.findall(r"(\w+)=(\S+)", out[i].replace("image=dir with space/", "image=")))
        assert np.allclose(nums(v["K"]).reshape(3, 3), K, rtol=1e-7)
        assert np.allclose(nums(v["R"]).reshape(3, 3), R, atol=1e-9)
        assert np.allclose(nums(v["t"]), t, rtol=1e-7, atol=1e-9)


def test_krt_form(gcut, tmp_path):
    rng = np.random.default_rng(8)
    K, R, t = random_camera(rng)
    f = tmp_path / "k.txt"
    f.write_text("gcut-cameras 1\nview a.png K %s R %s t %s\n" % (fmt(K), fmt(R), fmt(t)))
    r = gcut("cameras", f)
    assert r.rc == 0, r.err
    v = fields(r.out.splitlines()[0])
    assert np.allclose(nums(v["P"]).reshape(3, 4), K @ np.hstack([R, t[:, None]]))


def test_rectified_offsets(gcut, tmp_path):
    f = tmp_path / "r.txt"
    f.write_text("gcut-cameras 1\nreference 1\nview l.png offset 1 0\nview c.png offset 0 0\n"
                 "view r.png offset -1 0\nview rr.png offset -2 0.5\n")
    x, y, s = 10.0, 7.0, 3.0
    r = gcut("cameras", f, "--project", x / s, y / s, 1 / s)
    assert r.rc == 0, r.err
    out = r.out.strip().splitlines()
    assert fields(out[-1])["rectified"] == "1"
    for i, (ox, oy) in enumerate([(1, 0), (0, 0), (-1, 0), (-2, 0.5)]):
        v = fields(out[i])
        assert nums(v["offset"]).tolist() == [ox, oy]
        assert np.isclose(float(v["x"]), x + ox * s) and np.isclose(float(v["y"]), y + oy * s)


def test_images_missing_or_mismatched(gcut, tmp_path):
    """--images: a view whose image cannot be read names the view, the image as written
    and the path it was read from; stdout holds whole lines only (none half printed)."""
    from PIL import Image
    sub = tmp_path / "set"
    sub.mkdir()
    Image.fromarray(np.zeros((6, 8), np.uint8)).save(sub / "a.png")
    f = sub / "c.txt"
    f.write_text("gcut-cameras 1\nview a.png offset 0 0\nview b.png offset 1 0\n")
    r = gcut("cameras", f, "--images")
    assert r.rc == 1
    assert "view 1: image 'b.png' (read as '%s')" % (sub / "b.png") in r.err, r.err
    assert r.out.endswith("\n") and all(l.startswith("view=0 ") for l in r.out.splitlines()), r.out
    assert "w=8 h=6" in r.out
    Image.fromarray(np.zeros((6, 9), np.uint8)).save(sub / "b.png")
    r = gcut("cameras", f, "--images")
    assert r.rc == 1 and "9x6" in r.err and "8x6" in r.err, r.err
    assert all(l.startswith("view=0 ") for l in r.out.splitlines()), r.out


def test_temple_ring(gcut):
    f = os.path.join(DATA, "multiview", "templeSparseRing", "templeSR_par.txt")
    if not os.path.exists(f):
        pytest.skip("shared data not present")
    r = gcut("cameras", f, "--images", "--project", -0.02, 0.1, 0.02)
    assert r.rc == 0, r.err
    out = r.out.strip().splitlines()
    assert fields(out[-1])["views"] == "16"
    for line in out[:-1]:
        v = fields(line)
        # the bounding-box centre is seen inside every 640x480 image, in front
        assert 0 < float(v["x"]) < 640 and 0 < float(v["y"]) < 480 and float(v["depth"]) > 0
        assert v["w"] == "640" and v["h"] == "480"


BAD = [
    ("", 1, 1, "empty"),
    ("hello\n", 1, 1, "not a camera set"),
    ("gcut-cameras 2\n", 1, 14, "version"),
    ("gcut-cameras 1\n", 1, 1, "no views"),
    ("gcut-cameras 1\nview a.png P 1 0 0 0 0 1 0 0 0 0 1\n", 2, 35, "end of the file"),
    ("gcut-cameras 1\nview a.png P 1 0 0 0 0 1 0 0 0 0 1 x\n", 2, 36, "P entry 34"),
    ("gcut-cameras 1\nview a.png P 1 0 0 0 0 1 0 0 0 0 0 1\n", 2, 12, "singular"),
    ("gcut-cameras 1\nview a.png Q 1\n", 2, 12, "expected 'P', 'K' or 'offset'"),
    ("gcut-cameras 1\nview a.png offset 1 0\nview b.png P 1 0 0 0 0 1 0 0 0 0 1 0\n", 3, 12, "not both"),
    ("gcut-cameras 1\nview a.png offset 1 nan\n", 2, 21, "y offset"),
    ("gcut-cameras 1\nview a.png offset 1 1e999\n", 2, 21, "y offset"),
    ("gcut-cameras 1\nview \"a.png offset 1 0\n", 2, 6, "unterminated"),
    ("gcut-cameras 1\nreference 3\nview a.png offset 0 0\n", 2, 1, "only 1 views"),
    ("gcut-cameras 1\nview a.png K 1 0 0 0 1 0 0 0 1 R 2 0 0 0 1 0 0 0 1 t 0 0 0\n", 2, 12, "not a rotation"),
    ("gcut-cameras 1\nview a.png K 1 0 0 0 1 0 0 0 1 t 0 0 0\n", 2, 32, "expected 'R'"),
    ("gcut-cameras 1\nfoo\n", 2, 1, "expected 'view' or 'reference'"),
    ("gcut-cameras 1\nview a\x01.png offset 0 0\n", 2, 7, "control character"),
    ("2\na.png 1 0 0 0 1 0 0 0 1 1 0 0 0 1 0 0 0 1 0 0 0\n", 2, 48, "expected 2 views, found 1"),
    ("1\na.png 1 0 0 0 1 0 0 0 1 1 0 0 0 1 0 0 0 1 0 0 0 9\n", 2, 49, "extra token"),
    ("1\na.png 1 0 0 0 1 0 0 0 1 1 0 0 0 1 0 0 0 1 0 0\n", 2, 46, "t entry 3"),
    ("1\na.png 1 0 0 0 1 0 0 0 1 1 0 0 0 1 0 0 0 1 0 0\n0\n", 3, 1, "a view's 22 fields"),
    ("1 2\n", 1, 3, "only the view count"),
    ("0\n", 1, 1, "positive integer"),
    ("1\na.png 1 0 0 0 1 0 0 0 1 1 0 0 0 1 0 0 0 1 0 0 0\nb.png\n", 3, 1, "more lines"),
]


@pytest.mark.parametrize("text,line,col,msg", BAD)
def test_bad_camera_files(gcut, tmp_path, text, line, col, msg):
    f = tmp_path / "bad.txt"
    f.write_bytes(text.encode())
    r = gcut("cameras", f)
    assert r.rc == 1, r.out
    err = r.err.strip()
    assert len(err.splitlines()) == 1, err
    assert "%s:%d:%d: " % (f, line, col) in err, err
    assert msg in err, err
