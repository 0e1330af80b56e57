#!/usr/bin/env python3
"""Sends gcut-stream every kind of bad input, each between two valid frames.

    bad_sender.py --url URL --save DIR [--size WxH]

Valid frames get ids 0..N-1 (N printed on stdout as "valid=N"); the expected
status codes, in order, are printed as "expect=code,code,...".  The caller checks
that every valid frame has a result and every bad input an error status.
"""
import argparse
import os
import struct
import sys
import time

import numpy as np

import common as C


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--url", required=True)
    ap.add_argument("--save", required=True)
    ap.add_argument("--size", default="96x72")
    ap.add_argument("--gap", type=float, default=0.05)
    ap.add_argument("--wait-status", default="GCUT_STATUS")
    ap.add_argument("--count-only", action="store_true",
                    help="print valid=/expect= without sending anything")
    a = ap.parse_args()
    w, h = (int(v) for v in a.size.split("x"))
    L = C.load_rgb(os.path.join(C.REPO, "data", "tsukuba", "imL.png"))
    R = C.load_rgb(os.path.join(C.REPO, "data", "tsukuba", "imR.png"))
    pairs = C.crops(L, R, 16, w, h, step=11)
    class Null:
        def publish(self, ch, data):
            pass
    lc = Null() if a.count_only else C.lcm.LCM(a.url)
    got = []
    if a.wait_status and not a.count_only:
        lc.subscribe(a.wait_status, lambda ch, data: got.append(1))
        t0 = time.time()
        while not got and time.time() - t0 < 20:
            lc.handle_timeout(100)
    from PIL import Image
    os.makedirs(a.save, exist_ok=True)
    state = {"id": 0}

    def good():
        fid = state["id"]
        state["id"] += 1
        if a.count_only:
            return
        l, r = pairs[fid % len(pairs)]
        Image.fromarray(l).save(os.path.join(a.save, "left_%05d.png" % fid))
        Image.fromarray(r).save(os.path.join(a.save, "right_%05d.png" % fid))
        enc = ["rgb8", "png", "bgr8", "gray8"][fid % 4] if fid % 4 != 3 else "rgb8"
        f = C.make_frame(fid, [C.make_image(l, "left", fid, enc), C.make_image(r, "right", fid, enc)])
        lc.publish("GCUT_FRAME", f.encode())
        time.sleep(a.gap)

    def frame(fid, images):
        return C.make_frame(fid, images)

    l, r = pairs[0]
    bad_id = 1000
    expect = []

    def send(channel, data, code):
        lc.publish(channel, data)
        expect.append(code)
        if not a.count_only:
            time.sleep(a.gap)
        good()

    good()
    # 1. truncated frame
    data = frame(bad_id, [C.make_image(l, "left", bad_id, "rgb8"),
                          C.make_image(r, "right", bad_id, "rgb8")]).encode()
    send("GCUT_FRAME", data[:len(data) // 2], "decode")
    # 2. wrong type hash: a status_t on the frame channel, and a frame with a flipped hash bit
    st = C.status_t()
    st.code, st.text, st.channel, st.policy = "x", "not a frame", "", ""
    send("GCUT_FRAME", st.encode(), "hash")
    send("GCUT_FRAME", bytes([data[0] ^ 0x40]) + data[1:], "hash")
    # 3. image size disagrees with its header (raw: too few bytes)
    im = C.make_image(r, "right", bad_id, "rgb8")
    im.data = im.data[: len(im.data) - 3 * w]
    im.size = len(im.data)
    send("GCUT_FRAME", frame(bad_id, [C.make_image(l, "left", bad_id, "rgb8"), im]).encode(), "size")
    # 3b. png whose pixels are not the header's size
    im = C.make_image(r, "right", bad_id, "png")
    im.width += 2
    send("GCUT_FRAME", frame(bad_id, [C.make_image(l, "left", bad_id, "png"), im]).encode(), "image")
    # 3c. garbage png data
    im = C.make_image(r, "right", bad_id, "png")
    im.data = bytes(200)
    im.size = 200
    send("GCUT_FRAME", frame(bad_id, [C.make_image(l, "left", bad_id, "png"), im]).encode(), "image")
    # 4. unknown encoding
    im = C.make_image(r, "right", bad_id, "rgb8")
    im.encoding = "yuv422"
    send("GCUT_FRAME", frame(bad_id, [C.make_image(l, "left", bad_id, "rgb8"), im]).encode(), "encoding")
    # 5. a frame missing a camera; an unknown camera
    send("GCUT_FRAME", frame(bad_id, [C.make_image(l, "left", bad_id, "rgb8")]).encode(), "camera")
    send("GCUT_FRAME", frame(bad_id, [C.make_image(l, "left", bad_id, "rgb8"),
                                      C.make_image(r, "middle", bad_id, "rgb8")]).encode(), "camera")
    # 6. parameter out of range, unknown parameter, truncated parameter message
    p = C.param_t()
    p.seq, p.names, p.values = 7, ["disparities"], [1e9]
    p.n = 1
    send("GCUT_PARAM", p.encode(), "param-range")
    p.seq, p.names, p.values = 8, ["no_such_parameter"], [1.0]
    send("GCUT_PARAM", p.encode(), "param-unknown")
    send("GCUT_PARAM", p.encode()[:-5], "decode")
    # 7. lengths that lie (huge image size, negative n_images)
    big = bytearray(data)
    off = 8 + 8 + 8 + 8 + 4 + 4 + len("left") + 1 + 4 + 8 + 8 + 4 + len("rgb8") + 1 + 4 + 4 + 4
    big[off:off + 4] = struct.pack(">i", 0x7FFFFFF0)
    send("GCUT_FRAME", bytes(big), "decode")
    neg = bytearray(data)
    neg[8 + 24:8 + 28] = struct.pack(">i", -5)
    send("GCUT_FRAME", bytes(neg), "decode")
    # 8. gray16 rows at an odd stride (OpenCV would throw; the process used to abort)
    im = C.make_image(r, "right", bad_id, "gray8")
    g16 = np.zeros((h, 2 * w + 1), np.uint8)
    im.encoding, im.stride = "gray16", 2 * w + 1
    im.data = g16.tobytes()
    im.size = len(im.data)
    lim = C.make_image(l, "left", bad_id, "gray8")
    lim.encoding, lim.stride = "gray16", 2 * w + 1
    lim.data, lim.size = im.data, im.size
    send("GCUT_FRAME", frame(bad_id, [lim, im]).encode(), "size")
    # 9. a jpeg whose own header disagrees with the frame's (refused before decoding)
    im = C.make_image(r, "right", bad_id, "jpeg")
    im.height -= 1
    send("GCUT_FRAME", frame(bad_id, [C.make_image(l, "left", bad_id, "jpeg"), im]).encode(), "image")
    # 10. a png claiming more pixels than --max-bytes allows
    im = C.make_image(r, "right", bad_id, "png")
    im.width = im.height = 30000
    send("GCUT_FRAME", frame(bad_id, [C.make_image(l, "left", bad_id, "png"), im]).encode(), "size")
    # 11. a valid frame of another size than the others (the previous frame's
    # inputs used to stay bound and fail it), then the usual size again
    other = C.crops(L, R, 16, w - 8, h - 6, step=11)[0]
    fid = state["id"]
    state["id"] += 1
    if not a.count_only:
        Image.fromarray(other[0]).save(os.path.join(a.save, "left_%05d.png" % fid))
        Image.fromarray(other[1]).save(os.path.join(a.save, "right_%05d.png" % fid))
        lc.publish("GCUT_FRAME", C.make_frame(fid, [C.make_image(other[0], "left", fid, "rgb8"),
                                                   C.make_image(other[1], "right", fid, "rgb8")]).encode())
        time.sleep(a.gap)
    good()
    print("valid=%d" % state["id"])
    print("expect=" + ",".join(expect))
    return 0


if __name__ == "__main__":
    sys.exit(main())
