"""gcut.Spec: .gce specs run from Python with numpy inputs and outputs."""
import os

import numpy as np
import pytest

import gcut

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
STEREO = os.path.join(ROOT, "energies", "stereo-potts.gce")

pytestmark = pytest.mark.skipif(not gcut._ffi.has("gcut_spec_parse"),
                                reason="libgcut built without the spec API")


def stereogram(h=40, w=64, disp=3, seed=0):
    """A random-dot pair with left(x) = right(x - disp) (Middlebury's convention:
    left pixel x matches right pixel x - d), so every pixel has disparity disp."""
    rng = np.random.default_rng(seed)
    big = rng.integers(0, 256, (h, w + disp, 3)).astype(np.uint8)
    return big[:, :w], big[:, disp:disp + w]


@pytest.mark.skipif(not os.path.exists(STEREO), reason="energies/stereo-potts.gce missing")
def test_stereo_spec_recovers_constant_disparity():
    left, right = stereogram()
    s = gcut.Spec(STEREO)
    names = [i["name"] for i in s.inputs]
    assert names == ["left", "right"]
    assert "disparities" in s.params and s.outputs
    out = s.run(inputs={"left": left, "right": right}, params={"disparities": 8, "scale": 10})
    lab = out["label"]
    assert lab.shape == left.shape[:2] and lab.dtype == np.float32
    # away from the left border (no match there) the disparity is the true one
    assert (lab[:, 8:] == 3).mean() > 0.98
    # the costs the spec built: zero at the true disparity (exact match), BT elsewhere
    s.build()
    D = s.data_costs().reshape(lab.shape + (8,))
    assert D.dtype == np.float32 and (D[:, 8:, 3] == 0).all()
    assert (D[:, 8:].argmin(axis=-1) == 3).mean() > 0.5
    assert s.weights().shape == (len(gcut.grid_offsets(4)), lab.size)
    assert list(s.label_values()) == list(range(8))
    main = out[s.outputs[0]]
    assert np.allclose(main[:, 8:][lab[:, 8:] == 3], 30)    # disparity x scale
    assert s.energy is not None and s.stats.get("labels") == 8
    assert "disparities" in s.describe()


def test_parse_error_has_place():
    with pytest.raises(gcut.ParseError) as ei:
        gcut.Spec("input left : rgb 8\nlabels 0 .. 3\ndata = (\n", name="bad.gce")
    e = ei.value
    assert e.source == "bad.gce" and e.line >= 3 and e.col >= 1
    assert str(e).startswith("bad.gce:%d:%d: " % (e.line, e.col))


def test_missing_file_and_bad_params():
    with pytest.raises(gcut.GcutError):
        gcut.Spec(os.path.join(ROOT, "no-such-dir", "x.gce") + "\n")   # text, not a path
    if not os.path.exists(STEREO):
        return
    s = gcut.Spec(STEREO)
    with pytest.raises(gcut.InvalidArgument) as ei:
        s.set_param("no_such_param", 1)
    assert "no_such_param" in str(ei.value)
    with pytest.raises(gcut.RangeError):
        s.set_param("disparities", 10 ** 9)
    left, right = stereogram()
    with pytest.raises(gcut.GcutError) as ei:
        s.run(inputs={"left": left, "right": right[:, :-1]})      # sizes differ
    assert "right" in str(ei.value) or "left" in str(ei.value)
