"""`gcut run`, `check`, `describe`, `compare`: outputs, the last-line contract,
and one clear message naming the culprit for each kind of bad invocation."""
import os
import re

import numpy as np
import pytest
from PIL import Image

from conftest import REPO, run

SPEC = os.path.join(REPO, "energies", "stereo-potts.gce")
TSU = os.path.join(REPO, "data", "tsukuba")
L = os.path.join(TSU, "imL.png")
R = os.path.join(TSU, "imR.png")

pytestmark = pytest.mark.skipif(not os.path.exists(SPEC), reason="energies/stereo-potts.gce not present")


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """A 96x72 crop of Tsukuba (fast runs)."""
    d = tmp_path_factory.mktemp("small")
    for name in ("imL", "imR"):
        a = np.asarray(Image.open(os.path.join(TSU, name + ".png")).convert("RGB"))[100:172, 150:246]
        Image.fromarray(a).save(d / (name + ".png"))
    return d


def one_error_line(r):
    assert r.rc != 0
    assert r.out == ""
    lines = r.err.strip().splitlines()
    assert len(lines) == 1, r.err
    return lines[0]


def test_run_writes_outputs(gcut, small, tmp_path):
    out, vis, lab = tmp_path / "d.png", tmp_path / "v.png", tmp_path / "l.pfm"
    r = gcut("run", SPEC, "left=%s" % (small / "imL.png"), "right=%s" % (small / "imR.png"),
             "--set", "disparities=8", "--set", "scale=16", "--set", "cycles=1",
             "-o", out, "--vis", vis, "--labels", lab)
    assert r.rc == 0, r.err
    last = r.out.strip().splitlines()[-1]
    assert re.match(r"^energy=\S+ seconds=\S+", last), last
    f = r.last
    assert float(f["seconds"]) >= float(f["optimize_seconds"]) >= 0
    assert f["labels"] == "8" and f["sites"] == str(96 * 72)
    d = np.asarray(Image.open(out))
    assert d.shape == (72, 96) and d.dtype == np.uint8
    assert set(np.unique(d)) <= {16 * k for k in range(8)}
    labels = read_pfm(lab)
    assert (labels * 16 == d).all()
    v = np.asarray(Image.open(vis))
    assert v.shape == (72, 96, 3)


def test_run_16bit_and_pfm_outputs(gcut, small, tmp_path):
    args = ["run", SPEC, "left=%s" % (small / "imL.png"), "right=%s" % (small / "imR.png"),
            "--set", "disparities=8", "--set", "cycles=1"]
    r = gcut(*args, "--set", "scale=1000", "-o", tmp_path / "d16.png")
    assert r.rc == 0, r.err
    d16 = np.asarray(Image.open(tmp_path / "d16.png"))
    assert d16.dtype in (np.uint16, np.int32) and d16.max() > 255
    r = gcut(*args, "--set", "scale=1", "-o", tmp_path / "d.pfm")
    assert r.rc == 0, r.err
    assert (read_pfm(tmp_path / "d.pfm") * 1000 == d16).all()


def read_pfm(path):
    with open(path, "rb") as f:
        f.readline()
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        a = np.frombuffer(f.read(), dtype="<f4" if scale < 0 else ">f4")
    return a.reshape(h, w)[::-1]


def test_missing_input(gcut, tmp_path):
    msg = one_error_line(gcut("run", SPEC, "left=%s" % L, "-o", tmp_path / "o.png"))
    assert "missing input 'right'" in msg


def test_unknown_input(gcut, tmp_path):
    msg = one_error_line(gcut("run", SPEC, "left=%s" % L, "right=%s" % R, "middle=%s" % R,
                              "-o", tmp_path / "o.png"))
    assert "unknown input 'middle'" in msg and "left" in msg


def test_unreadable_input(gcut, tmp_path):
    msg = one_error_line(gcut("run", SPEC, "left=%s" % L, "right=%s" % (tmp_path / "nope.png"),
                              "-o", tmp_path / "o.png"))
    assert "nope.png" in msg and "No such file" in msg
    (tmp_path / "junk.png").write_bytes(b"junk")
    msg = one_error_line(gcut("run", SPEC, "left=%s" % L, "right=%s" % (tmp_path / "junk.png"),
                              "-o", tmp_path / "o.png"))
    assert "junk.png" in msg


def test_mismatched_sizes(gcut, small, tmp_path):
    msg = one_error_line(gcut("run", SPEC, "left=%s" % L, "right=%s" % (small / "imR.png"),
                              "-o", tmp_path / "o.png"))
    assert "right" in msg and "96x72" in msg and "384x288" in msg


def test_unknown_and_bad_parameter(gcut, tmp_path):
    base = ["run", SPEC, "left=%s" % L, "right=%s" % R, "-o", tmp_path / "o.png"]
    msg = one_error_line(gcut(*base, "--set", "lambada=3"))
    assert "lambada" in msg and "unknown parameter" in msg
    msg = one_error_line(gcut(*base, "--set", "disparities=100000"))
    assert "disparities" in msg
    msg = one_error_line(gcut(*base, "--set", "disparities"))
    assert "--set" in msg
    for bad in ["0x10", "inf", "nan", " 8", "8e"]:    # decimal only (strtod took 0x10 as 16)
        msg = one_error_line(gcut(*base, "--set", "disparities=" + bad))
        assert "is not a number" in msg, (bad, msg)


def test_number_options_are_decimal(gcut, tmp_path):
    for bad in ["0x2", "inf", "nan", " 2", "2e"]:
        r = gcut("convert", L, tmp_path / "o.png", "--scale", bad)
        assert r.rc == 2 and "--scale" in r.err and "is not a number" in r.err, (bad, r.err)
    r = gcut("convert", L, tmp_path / "o.png", "--scale", "1.5e0")
    assert r.rc == 0, r.err


def test_missing_spec_and_bad_spec(gcut, tmp_path):
    msg = one_error_line(gcut("run", tmp_path / "none.gce", "-o", tmp_path / "o.png"))
    assert "none.gce" in msg and "No such file" in msg
    bad = tmp_path / "bad.gce"
    bad.write_text("input left : rgb 8\nlabels 0 .. 3\ndata = left[p] +\n")
    msg = one_error_line(gcut("check", bad))
    assert re.search(re.escape(str(bad)) + r":\d+:\d+: ", msg), msg
    msg = one_error_line(gcut("run", bad, "left=%s" % L, "-o", tmp_path / "o.png"))
    assert re.search(re.escape(str(bad)) + r":\d+:\d+: ", msg), msg


def test_no_output_is_usage_error(gcut):
    r = gcut("run", SPEC, "left=%s" % L, "right=%s" % R)
    assert r.rc == 2 and "-o" in r.err


def test_check_and_describe(gcut):
    r = gcut("check", SPEC)
    assert r.rc == 0 and "ok" in r.out
    r = gcut("check", SPEC, "--set", "nonsense=1")
    assert r.rc == 1 and "nonsense" in r.err
    r = gcut("describe", SPEC)
    assert r.rc == 0
    for word in ("left", "right", "disparities", "scale", "lambda"):
        assert word in r.out


def test_compare(gcut, tmp_path):
    rng = np.random.default_rng(0)
    truth = rng.integers(1, 16, size=(20, 30)).astype(np.uint8) * 16
    truth[0, :5] = 0  # unknown
    est = truth.astype(np.int32).copy()
    flip = rng.random(truth.shape) < 0.2
    est[flip] += 32  # 2 disparities off
    est[~flip & (rng.random(truth.shape) < 0.3)] += 16  # 1 off: not bad
    est = np.clip(est, 0, 255).astype(np.uint8)
    mask = np.full(truth.shape, 255, np.uint8)
    mask[10:] = 0
    for a, n in ((truth, "t.png"), (est, "e.png"), (mask, "m.png")):
        Image.fromarray(a).save(tmp_path / n)
    r = gcut("compare", tmp_path / "e.png", tmp_path / "t.png", "--mask", tmp_path / "m.png",
             "--est-scale", 16, "--truth-scale", 16)
    assert r.rc == 0, r.err
    counted = (mask == 255) & (truth != 0)
    bad = np.abs(est / 16.0 - truth / 16.0) > 1
    assert int(r.last["pixels"]) == counted.sum()
    assert abs(float(r.last["bad"]) - 100.0 * bad[counted].mean()) < 1e-3


@pytest.mark.parametrize("size", [(1, 1), (12, 9)])
def test_segment_constant_image(gcut, tmp_path, size):
    """A constant image (or one pixel) has no contrast to estimate sigma from:
    segment.gce falls back to sigma = 1e-3 instead of refusing its own default,
    and the seeds decide (the object seed's side is object)."""
    w, h = size
    Image.fromarray(np.full((h, w, 3), 90, np.uint8)).save(tmp_path / "im.png")
    seeds = np.full((h, w), 128, np.uint8)
    seeds[0, 0] = 255
    if w > 1:
        seeds[:, -1] = 0
    Image.fromarray(seeds).save(tmp_path / "seeds.png")
    r = gcut("run", os.path.join(REPO, "energies", "segment.gce"), "image=%s" % (tmp_path / "im.png"),
             "seeds=%s" % (tmp_path / "seeds.png"), "-o", tmp_path / "mask.png")
    assert r.rc == 0, r.err
    m = np.asarray(Image.open(tmp_path / "mask.png"))
    assert m.shape == (h, w) and m[0, 0] == 255
    if w > 1:
        assert (m[:, -1] == 0).all()
