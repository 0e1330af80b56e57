#!/usr/bin/env python3
"""Oracle and checks of the gcut-stream tests (called by scenarios.sh).

  check.py oracle SPEC INDIR OUTDIR [P=V ...]   run the oracle on INDIR/left_*.png
        `gcut run` when the streamer runs the spec API and build/bin/gcut has `run`,
        else build/tests/stream_direct (the same compute, called directly);
        writes OUTDIR/ref_<id>.png and OUTDIR/ref.json {id: energy}
  check.py same REFDIR GOTDIR PREFIX N          py_/c_ maps equal the oracle's for ids 0..N-1
  check.py warm REFDIR GOTDIR N [MOVES]         warm-start energies vs the cold oracle and
        their start labelings; MOVES: the --warm-moves budget (checked), -1: runs
        stopped by --warm-tolerance (no expansion bound, no move cap)
  check.py bad GOTDIR EXPECT_CODES N            every bad input reported, every valid frame done
  check.py accounting GOTDIR PUBLISHED          received = done + dropped + left over
"""
import json
import os
import re
import subprocess
import sys

import numpy as np

import common as C


def gcut_run_available(spec):
    gcut = os.path.join(os.environ.get("STREAM_BIN", os.path.join(C.BUILD, "bin")), "gcut")
    if not os.path.exists(gcut):
        return None
    p = subprocess.run([gcut, "run", "--help"], capture_output=True, text=True)
    if p.returncode != 0 and "unknown command" in (p.stderr + p.stdout).lower():
        return None
    p = subprocess.run([gcut, "describe", spec], capture_output=True, text=True)
    return gcut if p.returncode == 0 else None


def oracle(spec, indir, outdir, sets, engine):
    os.makedirs(outdir, exist_ok=True)
    ids = sorted(int(m.group(1)) for f in os.listdir(indir)
                 for m in [re.match(r"left_(\d+)\.png$", f)] if m)
    gcut = gcut_run_available(spec) if engine == "spec" else None
    energies = {}
    for i in ids:
        L = os.path.join(indir, "left_%05d.png" % i)
        R = os.path.join(indir, "right_%05d.png" % i)
        O = os.path.join(outdir, "ref_%05d.png" % i)
        if gcut:
            cmd = [gcut, "run", spec, "left=" + L, "right=" + R, "-o", O]
            for s in sets:
                cmd += ["--set", s]
        else:
            direct = os.path.join(os.environ.get("STREAM_BIN", ""), "stream_direct")
            if not os.path.exists(direct):
                direct = os.path.join(C.BUILD, "tests", "stream_direct")
            cmd = [direct, spec, O, L, R]
            for s in sets:
                cmd += ["--set", s]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            print("oracle failed: %s\n%s" % (" ".join(cmd), p.stderr), file=sys.stderr)
            return 1
        last = p.stdout.strip().splitlines()[-1]
        energies[i] = float(re.search(r"energy=(\S+)", last).group(1))
    with open(os.path.join(outdir, "ref.json"), "w") as f:
        json.dump({"oracle": "gcut run" if gcut else "stream_direct", "energy": energies}, f)
    print("oracle: %s on %d frames" % ("gcut run" if gcut else "stream_direct (same compute, no LCM)", len(ids)))
    return 0


def load_ref(refdir):
    with open(os.path.join(refdir, "ref.json")) as f:
        d = json.load(f)
    return d["oracle"], {int(k): v for k, v in d["energy"].items()}


def same(refdir, gotdir, prefix, n):
    ext = ".pgm" if prefix == "c_" else ".png"
    bad = 0
    for i in range(n):
        ref = C.load_png(os.path.join(refdir, "ref_%05d.png" % i))
        p = os.path.join(gotdir, "%s%05d%s" % (prefix, i, ext))
        if not os.path.exists(p):
            print("frame %d: no %s result" % (i, prefix), file=sys.stderr)
            bad += 1
            continue
        got = C.load_png(p)
        if got.shape != ref.shape or not np.array_equal(got, ref):
            diff = "shape %s vs %s" % (got.shape, ref.shape) if got.shape != ref.shape else \
                "%d pixels differ" % int((got != ref).sum())
            print("frame %d: %s result differs from the oracle: %s" % (i, prefix, diff), file=sys.stderr)
            bad += 1
    if prefix == "py_":
        with open(os.path.join(gotdir, "py_summary.json")) as f:
            summ = json.load(f)
        _, energies = load_ref(refdir)
        for r in summ["results"]:
            e = energies.get(r["frame_id"])
            if e is not None and not r["warm"] and abs(r["energy"] - e) > 1e-6 * max(1.0, abs(e)):
                print("frame %d: energy %.10g, oracle %.10g" % (r["frame_id"], r["energy"], e),
                      file=sys.stderr)
                bad += 1
    return 1 if bad else 0


def warm(refdir, gotdir, n, max_moves=0):
    _, energies = load_ref(refdir)
    with open(os.path.join(gotdir, "py_summary.json")) as f:
        summ = json.load(f)
    res = sorted(summ["results"], key=lambda r: r["frame_id"])
    if len(res) < n:
        print("warm: %d of %d results" % (len(res), n), file=sys.stderr)
        return 1
    bad = 0
    ratios = []
    for r in res:
        e0 = energies[r["frame_id"]]
        ratio = r["energy"] / e0 if e0 > 0 else 1.0
        ratios.append(ratio)
        # alpha-expansion: E(local min) <= 2 E* for Potts; E* <= E(cold), so a
        # warm result above 2 E(cold) violates the guarantee.
        # (a move budget ends before the local minimum: no such bound then)
        if not max_moves and r["energy"] > 2.0 * e0 + 1e-9:
            print("frame %d: warm energy %.6g > 2 x cold %.6g" % (r["frame_id"], r["energy"], e0),
                  file=sys.stderr)
            bad += 1
        # expansion moves never raise the energy: a warm result is at most its
        # start labeling's energy (the previous labels on this frame's costs)
        if r["warm"] and not (r["energy"] <= r["start_energy"] * (1 + 1e-9)):
            print("frame %d: warm energy %.10g above its start labeling's %.10g" % (
                r["frame_id"], r["energy"], r["start_energy"]), file=sys.stderr)
            bad += 1
        if not r["warm"] and r["start_energy"] == r["start_energy"]:
            print("frame %d: cold result with a start energy" % r["frame_id"], file=sys.stderr)
            bad += 1
        if max_moves > 0 and r["warm"] and r["moves"] > max_moves:
            print("frame %d: %d moves, budget %d" % (r["frame_id"], r["moves"], max_moves), file=sys.stderr)
            bad += 1
        if r["frame_id"] == 0 and r["warm"]:
            print("frame 0 claims a warm start without a previous frame", file=sys.stderr)
            bad += 1
    if not any(r["warm"] for r in res[1:]):
        print("warm: no frame after the first was warm-started", file=sys.stderr)
        bad += 1
    print("warm start%s: energy / cold energy per frame: " % (
        " (%d moves per frame)" % max_moves if max_moves > 0 else " (stopped by a tolerance)" if max_moves else "")
          + " ".join("%.4f" % x for x in ratios))
    return 1 if bad else 0


def badcheck(gotdir, expect, n):
    with open(os.path.join(gotdir, "py_summary.json")) as f:
        summ = json.load(f)
    codes = [s["code"] for s in summ["status"] if s["level"] == 3]
    bad = 0
    rest = list(codes)
    for c in expect.split(","):
        if c in rest:
            rest.remove(c)
        else:
            print("bad input '%s' was not reported (errors seen: %s)" % (c, codes), file=sys.stderr)
            bad += 1
    if rest:
        print("unexpected errors: %s" % rest, file=sys.stderr)
        bad += 1
    # every error names what was wrong (an empty text once came from a lookup
    # that set no message); the unknown parameter is named
    errs = [s for s in summ["status"] if s["level"] == 3]
    for s in errs:
        t = s["text"].replace(" (message ignored)", "").strip()
        if not t or t.endswith(":"):
            print("error status '%s' without a message: %r" % (s["code"], s["text"]), file=sys.stderr)
            bad += 1
    unk = [s for s in errs if s["code"] == "param-unknown"]
    if unk and not all("unknown parameter 'no_such_parameter'" in s["text"] for s in unk):
        print("param-unknown does not name the parameter: %r" % [s["text"] for s in unk],
              file=sys.stderr)
        bad += 1
    ids = sorted(r["frame_id"] for r in summ["results"])
    if ids != list(range(n)):
        print("valid frames: results for %s, expected 0..%d" % (ids, n - 1), file=sys.stderr)
        bad += 1
    last = [s for s in summ["status"] if s["code"] in ("heartbeat", "shutdown")][-1]
    if last["bad"] != len(expect.split(",")):
        print("status counts %d bad messages, sent %d" % (last["bad"], len(expect.split(","))),
              file=sys.stderr)
        bad += 1
    print("bad input: %d errors reported (%s), %d valid frames all computed"
          % (len(codes), ",".join(sorted(set(codes))), n))
    return 1 if bad else 0


def accounting(gotdir, published):
    with open(os.path.join(gotdir, "py_summary.json")) as f:
        summ = json.load(f)
    sh = [s for s in summ["status"] if s["code"] == "shutdown"]
    if not sh:
        print("no shutdown status", file=sys.stderr)
        return 1
    s = sh[-1]
    left = int(re.search(r"(\d+) queued", s["text"]).group(1))
    got = len(summ["results"])
    # Every frame gcut-stream received is computed, dropped by the policy, or
    # reported as left in the queue at shutdown.  Frames lost before it (socket
    # buffers overflowing under a burst) are not its to count: reported only.
    ok = s["done"] == got and s["done"] + s["dropped"] + left == s["received"]
    ok = ok and s["received"] <= published
    ids = [r["frame_id"] for r in summ["results"]]
    ok = ok and ids == sorted(ids)
    depth = max(x["queue_depth"] for x in summ["status"])
    cap = max(x.get("queue_capacity", 0) for x in summ["status"])
    print("accounting: published=%d received=%d results=%d dropped=%d unprocessed=%d "
          "max queue depth=%d (lost before gcut-stream: %d)"
          % (published, s["received"], got, s["dropped"], left, depth, published - s["received"]))
    if not ok:
        print("accounting does not add up: %s" % s, file=sys.stderr)
    return 0 if ok else 1


def main(argv):
    cmd = argv[1]
    if cmd == "oracle":
        return oracle(argv[2], argv[3], argv[4], argv[6:], argv[5])
    if cmd == "same":
        return same(argv[2], argv[3], argv[4], int(argv[5]))
    if cmd == "warm":
        return warm(argv[2], argv[3], int(argv[4]), int(argv[5]) if len(argv) > 5 else 0)
    if cmd == "bad":
        return badcheck(argv[2], argv[3], int(argv[4]))
    if cmd == "accounting":
        return accounting(argv[2], int(argv[3]))
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
