#!/usr/bin/env python3
"""Publishes stereo frames (crops of a left/right pair) as gcut_msgs.frame_t.

    publisher.py --url URL --frames N [--size WxH] [--encoding rgb8|gray8|bgr8|png|jpeg]
                 [--rate HZ] [--save DIR] [--wait-status CHANNEL] [--left P --right P]

--save DIR writes each frame's crops as DIR/left_<id>.png / right_<id>.png (the
oracle runs on them).  --wait-status waits for gcut-stream's first status message
before publishing (so no frame is sent before it subscribes).
"""
import argparse
import os
import sys
import time

import common as C


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--url", required=True)
    ap.add_argument("--channel", default="GCUT_FRAME")
    ap.add_argument("--left", default=os.path.join(C.REPO, "data", "tsukuba", "imL.png"))
    ap.add_argument("--right", default=os.path.join(C.REPO, "data", "tsukuba", "imR.png"))
    ap.add_argument("--frames", type=int, default=4)
    ap.add_argument("--first-id", type=int, default=0)
    ap.add_argument("--size", default="96x72")
    ap.add_argument("--encoding", default="rgb8")
    ap.add_argument("--step", type=int, default=7, help="crop shift between frames (px)")
    ap.add_argument("--rate", type=float, default=0.0, help="frames/s, 0 = as fast as possible")
    ap.add_argument("--save", default="")
    ap.add_argument("--wait-status", default="")
    ap.add_argument("--timeout", type=float, default=20.0)
    a = ap.parse_args()
    w, h = (int(v) for v in a.size.split("x"))
    L, R = C.load_rgb(a.left), C.load_rgb(a.right)
    pairs = C.crops(L, R, a.frames, w, h, a.step) if (w, h) != L.shape[1::-1] else [(L, R)] * a.frames
    lc = C.lcm.LCM(a.url)
    if a.wait_status:
        got = []
        lc.subscribe(a.wait_status, lambda ch, data: got.append(1))
        t0 = time.time()
        while not got and time.time() - t0 < a.timeout:
            lc.handle_timeout(100)
        if not got:
            print("publisher: no status from gcut-stream", file=sys.stderr)
            return 1
    if a.save:
        from PIL import Image
        os.makedirs(a.save, exist_ok=True)
    for k, (l, r) in enumerate(pairs):
        fid = a.first_id + k
        if a.save:
            Image.fromarray(l).save(os.path.join(a.save, "left_%05d.png" % fid))
            Image.fromarray(r).save(os.path.join(a.save, "right_%05d.png" % fid))
        f = C.make_frame(fid, [C.make_image(l, "left", fid, a.encoding, 0),
                               C.make_image(r, "right", fid, a.encoding, 1)])
        lc.publish(a.channel, f.encode())
        if a.rate > 0:
            time.sleep(1.0 / a.rate)
    return 0


if __name__ == "__main__":
    sys.exit(main())
