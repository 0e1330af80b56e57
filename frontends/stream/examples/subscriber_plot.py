#!/usr/bin/env python3
"""Example: receive gcut-stream results over LCM and save/plot each depth map.

    PYTHONPATH=build/gen/python python3 frontends/stream/examples/subscriber_plot.py \
        [--url URL] [--channel GCUT_RESULT] [--out build/stream_plots] [--show] [--count N]

For every gcut_msgs.result_t: writes OUT/frame_<id>.png, a matplotlib figure of
the disparity map (colour bar in the message's units) beside its validity mask,
titled with the frame id, energy and compute time, and prints one line.  --show
opens a window that is redrawn per frame instead (needs a display).  Status
messages at warning level or above are printed too.  The types come from
`make` (lcm-gen --python into build/gen/python).
"""
import argparse
import os
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "..", "..", "build", "gen", "python"))

import lcm  # noqa: E402
import numpy as np  # noqa: E402
from gcut_msgs import result_t, status_t  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--url", default=None, help="LCM URL (default: LCM_DEFAULT_URL or udpm default)")
    ap.add_argument("--channel", default="GCUT_RESULT")
    ap.add_argument("--status", default="GCUT_STATUS")
    ap.add_argument("--out", default="build/stream_plots")
    ap.add_argument("--show", action="store_true")
    ap.add_argument("--count", type=int, default=0, help="stop after N results (0: never)")
    a = ap.parse_args()
    import matplotlib
    if not a.show:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(a.out, exist_ok=True)
    lc = lcm.LCM(a.url) if a.url else lcm.LCM()
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(10, 4))
    state = {"n": 0, "cbar": None}

    def on_result(channel, data):
        r = result_t.decode(data)
        depth = np.array(r.map, dtype=np.float32).reshape(r.height, r.width)
        valid = np.frombuffer(bytes(r.valid), dtype=np.uint8).reshape(r.height, r.width) \
            if isinstance(r.valid, (bytes, bytearray)) else np.array(r.valid, np.uint8).reshape(r.height, r.width)
        ax0.clear()
        ax1.clear()
        im = ax0.imshow(np.where(valid > 0, depth, np.nan), cmap="viridis")
        ax0.set_title("%s, frame %d" % (r.quantity, r.frame_id))
        if state["cbar"] is None:
            state["cbar"] = fig.colorbar(im, ax=ax0, label=r.units)
        else:
            state["cbar"].update_normal(im)
        ax1.imshow(valid, cmap="gray", vmin=0, vmax=1)
        ax1.set_title("valid (1) / occluded (0)")
        fig.suptitle("%s  E=%.0f  compute %.3f s%s" % (r.spec, r.energy, r.seconds_compute,
                                                       "  (warm start)" if r.warm_start else ""))
        if a.show:
            plt.pause(0.001)
        else:
            fig.savefig(os.path.join(a.out, "frame_%06d.png" % r.frame_id), dpi=80)
        print("frame %d: %dx%d %s, energy %.1f, %.3f s compute, %.3f s total" % (
            r.frame_id, r.width, r.height, r.quantity, r.energy, r.seconds_compute, r.seconds_total))
        state["n"] += 1

    def on_status(channel, data):
        s = status_t.decode(data)
        if s.level >= status_t.WARNING:
            print("status %s: %s (frame %d)" % (s.code, s.text, s.frame_id))

    lc.subscribe(a.channel, on_result)
    lc.subscribe(a.status, on_status)
    try:
        while a.count <= 0 or state["n"] < a.count:
            lc.handle_timeout(200)
    except KeyboardInterrupt:
        pass
    return 0


if __name__ == "__main__":
    sys.exit(main())
