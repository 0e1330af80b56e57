"""Shared helpers of the gcut-stream tests and scripts (generated types, images)."""
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
BUILD = os.environ.get("BUILD", "build")
if not os.path.isabs(BUILD):
    BUILD = os.path.join(REPO, BUILD)
sys.path.insert(0, os.path.join(BUILD, "gen", "python"))

import numpy as np  # noqa: E402
import lcm  # noqa: E402
from gcut_msgs import frame_t, image_t, param_t, result_t, status_t  # noqa: E402,F401


def now_us():
    return int(time.time() * 1e6)


def load_rgb(path):
    from PIL import Image
    return np.asarray(Image.open(path).convert("RGB"))


def crops(left, right, n, w, h, step=7):
    """n different (left, right) crops of size w x h (frame k moves k*step px)."""
    H, W = left.shape[:2]
    out = []
    for k in range(n):
        x = (k * step) % max(1, W - w)
        y = (k * 5) % max(1, H - h)
        out.append((left[y:y + h, x:x + w].copy(), right[y:y + h, x:x + w].copy()))
    return out


def make_image(arr, camera, frame_id, encoding, camera_id=0):
    im = image_t()
    im.camera = camera
    im.camera_id = camera_id
    im.frame_id = frame_id
    im.timestamp_us = now_us()
    im.encoding = encoding
    im.height, im.width = arr.shape[:2]
    if encoding in ("png", "jpeg"):
        import io
        from PIL import Image
        b = io.BytesIO()
        Image.fromarray(arr).save(b, format="PNG" if encoding == "png" else "JPEG")
        data = b.getvalue()
        im.stride = 0
    elif encoding == "gray8":
        g = arr if arr.ndim == 2 else arr.mean(axis=2).astype(np.uint8)
        data = g.tobytes()
        im.stride = im.width
    elif encoding == "bgr8":
        data = arr[:, :, ::-1].copy().tobytes()
        im.stride = im.width * 3
    else:  # rgb8
        data = arr.tobytes()
        im.stride = im.width * 3
    im.data = data
    im.size = len(data)
    return im


def make_frame(frame_id, images):
    f = frame_t()
    f.frame_id = frame_id
    f.timestamp_us = now_us()
    f.images = images
    f.n_images = len(images)
    f.publish_us = now_us()
    return f


def save_map16(path, res):
    """The result as gcut run writes it: 16-bit PNG of round(map * scale)."""
    from PIL import Image
    m = np.array(res.map, dtype=np.float32).reshape(res.height, res.width)
    v = np.clip(np.rint(m * np.float32(res.scale)), 0, 65535).astype(np.uint16)
    Image.fromarray(v).save(path)


def load_png(path):
    from PIL import Image
    return np.asarray(Image.open(path)).astype(np.int64)
