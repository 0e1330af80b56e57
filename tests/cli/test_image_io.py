"""Image and volume I/O of the CLI (`gcut convert`, `gcut info`), checked against
PIL and against NIfTI/PFM files written and parsed by hand here."""
import gzip
import os
import struct

import numpy as np
import pytest
from PIL import Image

from conftest import DATA, REPO, run, values

BUNDLED = os.path.join(REPO, "data", "tsukuba")


def read_pfm(path):
    """Independent PFM reader: rows stored bottom to top, scale < 0 = little endian."""
    with open(path, "rb") as f:
        kind = f.readline().strip()
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        c = 3 if kind == b"PF" else 1
        a = np.frombuffer(f.read(), dtype="<f4" if scale < 0 else ">f4")
    return a.reshape(h, w, c)[::-1].squeeze()


def write_pfm(path, a):
    a = np.asarray(a, dtype="<f4")
    h, w = a.shape[:2]
    with open(path, "wb") as f:
        f.write(b"PF\n" if a.ndim == 3 else b"Pf\n")
        f.write(b"%d %d\n-1.0\n" % (w, h))
        f.write(a[::-1].tobytes())


def test_palette_png_matches_pil(gcut):
    for name in ("groundtruth.png", "nonocc.png"):
        path = os.path.join(BUNDLED, name)
        assert Image.open(path).mode == "P"
        want = np.asarray(Image.open(path).convert("L"), dtype=np.float64)
        got, info = values(path)
        assert info["c"] == "1" and info["bits"] == "8"
        assert got.reshape(want.shape).tolist() == want.tolist()
    # the Tsukuba truth expands to disparities x 16, not palette indices
    got, _ = values(os.path.join(BUNDLED, "groundtruth.png"))
    assert set(np.unique(got)) == {0, 80, 96, 112, 128, 160, 176, 224}


def test_colour_palette_png(gcut, tmp_path):
    rng = np.random.default_rng(1)
    idx = rng.integers(0, 4, size=(9, 13)).astype(np.uint8)
    im = Image.fromarray(idx, mode="P")
    im.putpalette([255, 0, 0, 0, 255, 0, 0, 0, 255, 10, 20, 30] + [0] * (256 * 3 - 12))
    p = tmp_path / "pal.png"
    im.save(p)
    want = np.asarray(Image.open(p).convert("RGB"), dtype=np.float64)
    got, info = values(p)
    assert info["c"] == "3"
    assert got.reshape(want.shape).tolist() == want.tolist()


@pytest.mark.parametrize("mode", ["L", "RGB"])
def test_png8_round_trip(gcut, tmp_path, mode):
    rng = np.random.default_rng(2)
    shape = (17, 23) if mode == "L" else (17, 23, 3)
    a = rng.integers(0, 256, size=shape).astype(np.uint8)
    Image.fromarray(a, mode=mode).save(tmp_path / "a.png")
    for ext in ("png", "ppm" if mode == "RGB" else "pgm", "bmp", "pfm"):
        out = tmp_path / ("b." + ext)
        assert gcut("convert", tmp_path / "a.png", out).rc == 0
        if ext == "pfm":
            back = read_pfm(out)
        else:
            back = np.asarray(Image.open(out))
        assert back.shape == a.shape and (back == a).all(), ext
        got, info = values(out)
        assert (got.reshape(shape) == a).all()


def test_png16_round_trip(gcut, tmp_path):
    rng = np.random.default_rng(3)
    a = rng.integers(0, 65536, size=(11, 19)).astype(np.uint16)
    Image.fromarray(a).save(tmp_path / "a.png")  # 16-bit gray PNG
    got, info = values(tmp_path / "a.png")
    assert info["bits"] == "16" and (got.reshape(a.shape) == a).all()
    assert gcut("convert", tmp_path / "a.png", tmp_path / "b.png").rc == 0
    b = np.asarray(Image.open(tmp_path / "b.png"))
    assert (b.astype(np.int64) == a).all()
    # forced 8 bit saturates, --scale rounds
    assert gcut("convert", tmp_path / "a.png", tmp_path / "c.png", "--scale", "0.001").rc == 0
    c = np.asarray(Image.open(tmp_path / "c.png"))
    assert c.dtype == np.uint8 and (c == np.round(a * 0.001)).all()


def test_pfm_read_write(gcut, tmp_path):
    rng = np.random.default_rng(4)
    a = rng.standard_normal((7, 5)).astype(np.float32)
    a[0, 0] = np.inf  # Middlebury marks unknown disparities with inf
    write_pfm(tmp_path / "a.pfm", a)
    got, info = values(tmp_path / "a.pfm")
    assert info["nonfinite"] == "1"
    g = got.reshape(a.shape)
    assert np.isinf(g[0, 0]) and (g.ravel()[1:] == a.ravel()[1:]).all()
    assert gcut("convert", tmp_path / "a.pfm", tmp_path / "b.pfm").rc == 0
    b = read_pfm(tmp_path / "b.pfm")
    assert (b.ravel()[1:] == a.ravel()[1:]).all()
    c3 = rng.standard_normal((4, 6, 3)).astype(np.float32)
    write_pfm(tmp_path / "c.pfm", c3)
    got, info = values(tmp_path / "c.pfm")
    assert info["c"] == "3" and (got.reshape(c3.shape) == c3).all()


def test_gray_and_rgb_conversion(gcut, tmp_path):
    a = np.zeros((3, 4, 3), np.uint8)
    a[..., 0] = 200; a[..., 1] = 100; a[..., 2] = 50
    Image.fromarray(a).save(tmp_path / "a.png")
    got, info = values(tmp_path / "a.png", "--gray")
    assert info["c"] == "1"
    assert (got == np.round(0.299 * 200 + 0.587 * 100 + 0.114 * 50)).all()
    # white stays exactly 255 (seed codes survive a colour seeds file)
    Image.fromarray(np.full((2, 2, 3), 255, np.uint8)).save(tmp_path / "w.png")
    got, _ = values(tmp_path / "w.png", "--gray")
    assert (got == 255).all()
    Image.fromarray(a[..., 0]).save(tmp_path / "g.png")
    got, info = values(tmp_path / "g.png", "--rgb")
    assert info["c"] == "3" and (got == 200).all()


def test_colormap_visualisation(gcut, tmp_path):
    gt = os.path.join(BUNDLED, "groundtruth.png")
    r = gcut("convert", gt, tmp_path / "v.png", "--colormap")
    assert r.rc == 0, r.err
    v = np.asarray(Image.open(tmp_path / "v.png"))
    assert v.shape == (288, 384, 3) and len(np.unique(v.reshape(-1, 3), axis=0)) == 8


def nifti_bytes(a, datatype, slope=1.0, inter=0.0, big_endian=False, pix=(1.0, 1.0, 1.0)):
    """A hand-made single-file NIfTI-1 (a: x,y,z order)."""
    e = ">" if big_endian else "<"
    codes = {2: "u1", 4: "i2", 512: "u2", 16: "f4", 8: "i4", 64: "f8", 256: "i1"}
    hdr = bytearray(352)
    struct.pack_into(e + "i", hdr, 0, 348)
    dims = [3, a.shape[0], a.shape[1], a.shape[2], 1, 1, 1, 1]
    struct.pack_into(e + "8h", hdr, 40, *dims)
    itemsize = np.dtype(codes[datatype]).itemsize
    struct.pack_into(e + "hh", hdr, 70, datatype, itemsize * 8)
    struct.pack_into(e + "8f", hdr, 76, 1.0, *pix, 1, 1, 1, 1)
    struct.pack_into(e + "fff", hdr, 108, 352.0, slope, inter)
    hdr[344:348] = b"n+1\0"
    data = np.asarray(a).astype(e + codes[datatype]).transpose(2, 1, 0).tobytes()
    return bytes(hdr) + data


def parse_nifti(raw):
    dims = struct.unpack_from("<8h", raw, 40)
    dt = struct.unpack_from("<h", raw, 70)[0]
    off = int(struct.unpack_from("<f", raw, 108)[0])
    slope, inter = struct.unpack_from("<ff", raw, 112)
    codes = {2: "<u1", 4: "<i2", 512: "<u2", 16: "<f4"}
    n = dims[1] * dims[2] * dims[3]
    v = np.frombuffer(raw[off:off + n * np.dtype(codes[dt]).itemsize], dtype=codes[dt])
    v = v.astype(np.float64) * (slope if slope else 1) + (inter if slope else 0)
    return v.reshape(dims[3], dims[2], dims[1]).transpose(2, 1, 0), dt


@pytest.mark.parametrize("dt,big", [(2, False), (4, False), (512, True), (16, False), (64, True)])
def test_nifti_read(gcut, tmp_path, dt, big):
    rng = np.random.default_rng(dt)
    hi = {2: 255, 4: 3000, 512: 60000, 16: 100, 64: 100}[dt]
    a = rng.integers(0 if dt != 4 else -3000, hi, size=(5, 4, 3)).astype(np.float64)
    if dt in (16, 64):
        a = a / 7.0
    p = tmp_path / "v.nii"
    p.write_bytes(nifti_bytes(a, dt, big_endian=big))
    got, info = values(p)
    assert (info["w"], info["h"], info["d"]) == ("5", "4", "3")
    # x fastest, then y, then z
    want = a.transpose(2, 1, 0).ravel()
    assert np.allclose(got, want.astype(np.float32), rtol=1e-6, atol=0)


def test_nifti_slope_and_gz_round_trip(gcut, tmp_path):
    a = np.arange(4 * 3 * 2, dtype=np.float64).reshape(4, 3, 2)
    p = tmp_path / "s.nii.gz"
    p.write_bytes(gzip.compress(nifti_bytes(a, 4, slope=0.5, inter=10.0)))
    got, _ = values(p)
    assert np.allclose(got, a.transpose(2, 1, 0).ravel() * 0.5 + 10)
    for out in ("o.nii", "o.nii.gz"):
        assert gcut("convert", p, tmp_path / out).rc == 0
        raw = (tmp_path / out).read_bytes()
        if out.endswith(".gz"):
            raw = gzip.decompress(raw)
        back, dt = parse_nifti(raw)
        assert np.allclose(back, a * 0.5 + 10)
    # an integer volume is written as uint8
    q = tmp_path / "i.nii"
    q.write_bytes(nifti_bytes(a, 16))
    assert gcut("convert", q, tmp_path / "i2.nii").rc == 0
    back, dt = parse_nifti((tmp_path / "i2.nii").read_bytes())
    assert dt == 2 and (back == a).all()


def test_mni_volume(gcut):
    p = os.path.join(DATA, "volume", "mni152_2009a", "mni_icbm152_wm_tal_nlin_sym_09a_converted.nii.gz")
    if not os.path.exists(p):
        pytest.skip("shared data not present")
    r = gcut("info", p)
    assert r.rc == 0
    info = r.last
    assert (info["w"], info["h"], info["d"], info["bits"]) == ("197", "233", "189", "8")


@pytest.mark.parametrize("content,needle", [
    (b"", "header"),
    (b"\x00" * 400, "sizeof_hdr"),
])
def test_bad_nifti(gcut, tmp_path, content, needle):
    p = tmp_path / "bad.nii"
    p.write_bytes(content)
    r = gcut("info", p)
    assert r.rc == 1 and needle in r.err and "bad.nii" in r.err


def test_truncated_and_odd_nifti(gcut, tmp_path):
    a = np.ones((4, 4, 4))
    raw = nifti_bytes(a, 16)
    (tmp_path / "t.nii").write_bytes(raw[:-10])
    r = gcut("info", tmp_path / "t.nii")
    assert r.rc == 1 and "truncated" in r.err
    bad = bytearray(raw)
    struct.pack_into("<h", bad, 70, 1536)  # float128
    (tmp_path / "d.nii").write_bytes(bytes(bad))
    r = gcut("info", tmp_path / "d.nii")
    assert r.rc == 1 and "datatype 1536" in r.err
    (tmp_path / "g.nii.gz").write_bytes(gzip.compress(raw)[:40])
    r = gcut("info", tmp_path / "g.nii.gz")
    assert r.rc == 1 and "g.nii.gz" in r.err


def test_unreadable_and_unwritable(gcut, tmp_path):
    r = gcut("info", tmp_path / "missing.png")
    assert r.rc == 1 and "missing.png" in r.err and "No such file" in r.err
    (tmp_path / "junk.png").write_bytes(b"not a png at all")
    r = gcut("info", tmp_path / "junk.png")
    assert r.rc == 1 and "junk.png" in r.err
    gt = os.path.join(BUNDLED, "groundtruth.png")
    r = gcut("convert", gt, tmp_path / "no" / "dir" / "x.png")
    assert r.rc == 1 and "x.png" in r.err
    r = gcut("convert", gt, tmp_path / "x.pfm", "--depth", "8")
    assert r.rc == 1 and "PFM" in r.err
    vol = tmp_path / "v.nii"
    vol.write_bytes(nifti_bytes(np.ones((3, 3, 3)), 2))
    r = gcut("convert", vol, tmp_path / "v.png")
    assert r.rc == 1 and ".nii" in r.err
    # a full device: the error is the write's (fclose's), not a stale errno
    if os.path.exists("/dev/full"):
        os.symlink("/dev/full", str(tmp_path / "full.png"))
        r = gcut("convert", gt, tmp_path / "full.png")
        assert r.rc == 1 and "No space left on device" in r.err, r.err
    # a complete write replaces the file and leaves no temporary behind
    (tmp_path / "old.png").write_bytes(b"old")
    assert gcut("convert", gt, tmp_path / "old.png").rc == 0
    assert (tmp_path / "old.png").read_bytes()[:4] == b"\x89PNG"
    assert not (tmp_path / "old.png.partial").exists()


def test_jpeg_read(gcut, tmp_path):
    """JPEG through OpenCV vs PIL's decoder (two libjpeg builds: equal within 2)."""
    rng = np.random.default_rng(11)
    base = np.kron(rng.integers(0, 256, size=(6, 8, 3)), np.ones((8, 8, 1))).astype(np.uint8)
    Image.fromarray(base).save(tmp_path / "a.jpg", quality=95)
    want = np.asarray(Image.open(tmp_path / "a.jpg").convert("RGB"), dtype=np.float64)
    got, info = values(tmp_path / "a.jpg")
    assert info["c"] == "3" and info["bits"] == "8"
    assert np.abs(got.reshape(want.shape) - want).max() <= 2


@pytest.mark.parametrize("channels", [2, 4, 5])
def test_nifti_channels_as_image_input(gcut, tmp_path, channels):
    """A NIfTI image with 2 (gray + alpha) or 4 (RGBA) components is read as an
    image input from its gray / RGB channels; 5 components are refused with a
    message.  (to_gray took any count other than 1 for RGB and read past the
    end of the array: ASan heap-buffer-overflow.)"""
    rng = np.random.default_rng(channels)
    w, h = 12, 8
    chans = rng.integers(0, 256, size=(channels, w, h)).astype(np.float64)
    raw = bytearray(nifti_bytes(np.stack(list(chans), axis=2), 2))  # x, y, then one plane per channel
    struct.pack_into("<8h", raw, 40, 5, w, h, 1, 1, channels, 1, 1)
    p = tmp_path / "c.nii"
    p.write_bytes(bytes(raw))
    spec = os.path.join(REPO, "energies", "restore-potts.gce")
    r = gcut("run", spec, "image=%s" % p, "-o", tmp_path / "o.png")
    if channels == 5:
        assert r.rc != 0 and "5-channel data" in r.err, r.err
        return
    assert r.rc == 0, r.err
    if channels == 2:
        ref = chans[0]
    else:   # BT.601 luma of R, G, B, rounded as OpenCV does
        ref = np.round(0.299 * chans[0] + 0.587 * chans[1] + 0.114 * chans[2])
    q = tmp_path / "g.nii"
    q.write_bytes(nifti_bytes(ref[:, :, None], 2))
    r2 = gcut("run", spec, "image=%s" % q, "-o", tmp_path / "o2.png")
    assert r2.rc == 0, r2.err
    assert (np.asarray(Image.open(tmp_path / "o.png")) == np.asarray(Image.open(tmp_path / "o2.png"))).all()


def test_corrupt_image_is_one_error_line(gcut, tmp_path):
    """A truncated PFM: OpenCV printed its own line on stderr before ours; the
    error is now one line (docs/cli.md), with OpenCV's reason in it."""
    p = tmp_path / "t.pfm"
    p.write_bytes(b"Pf\n4 4\n-1\n" + b"\0" * 20)
    r = gcut("info", p)
    assert r.rc == 1
    lines = r.err.strip().splitlines()
    assert len(lines) == 1 and "t.pfm" in lines[0] and "corrupt" in lines[0], r.err
