#!/usr/bin/env bash
# scenarios.sh netns|file TMPDIR -- the gcut-stream test cases (run_tests.sh
# calls it, inside a fresh network namespace for netns).
#   roundtrip   publisher -> gcut-stream -> C and Python subscribers; maps equal
#               the oracle's (`gcut run`, or the same compute called directly)
#   warm        --warm-start: energies within the expansion bound of the cold ones and
#               never above their start labeling's; --warm-moves 4: the budget kept
#   bad-input   every kind of bad message reported on GCUT_STATUS, no valid frame lost
#   policy      drop-oldest / keep-latest under overload: every frame accounted for
#   sources     --source files:GLOB and dir:PATH give the oracle's maps
#   workers     --worker 0/2 + 1/2 share the frames by frame_id mod 2
#   shutdown    SIGINT and SIGTERM: exit 0 with a "shutdown" status
set -u
MODE=$1
T=$2
B=${BUILD:-build}
PY=${PYTHON:-python3}
BIN=${STREAM_BIN:-$B/bin}
S=$BIN/gcut-stream
TS=tests/stream
U="udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
SPEC=energies/stereo-potts.gce
[ -f "$SPEC" ] || { SPEC=$T/stand-in.gce; echo "# stand-in: no energies/stereo-potts.gce yet" > "$SPEC"; }
SETS=(--set disparities=16 --set scale=16)
ORACLE_SETS=(disparities=16 scale=16)
ENGINE=$($S "$SPEC" --print-engine | cut -d' ' -f1)
echo "test-stream: mode=$MODE spec=$(basename "$SPEC") engine=$ENGINE"
fails=0
pass() { echo "  PASS $1"; }
fail() { echo "  FAIL $1" >&2; fails=$((fails + 1)); }

wait_file() { local i=0; while [ ! -e "$1" ] && [ $i -lt 600 ]; do sleep 0.05; i=$((i + 1)); done; }
start_stream() { # args...: starts gcut-stream in the background, sets SP
  $S "$SPEC" --lcm "$U" --status-period 0.2 --quiet "${SETS[@]}" "$@" 2>>"$T/stream.err" &
  SP=$!
}
stop_stream() { # SIG: stops it, checks exit 0
  kill -"$1" "$SP" 2>/dev/null; wait "$SP"; local rc=$?
  [ $rc = 0 ] || { echo "gcut-stream exited $rc after SIG$1" >&2; return 1; }
}
oracle() { $PY $TS/check.py oracle "$SPEC" "$1" "$2" "$ENGINE" "${ORACLE_SETS[@]}"; }

# ---- netns (udpm) ------------------------------------------------------------
roundtrip_netns() {
  local d=$T/rt; mkdir -p "$d"
  start_stream --queue 16
  $PY $TS/py_subscriber.py --url "$U" --frames 5 --out "$d" --until-shutdown --timeout 60 --ready "$d/ready" &
  local pyp=$!
  $BIN/stream_c_subscriber "$U" 5 "$d" 60 > "$d/c.txt" &
  local cp=$!
  wait_file "$d/ready"
  $PY $TS/publisher.py --url "$U" --frames 5 --save "$d/in" --wait-status GCUT_STATUS --rate 20 || return 1
  wait $cp || return 1
  stop_stream TERM || return 1
  wait $pyp || return 1
  oracle "$d/in" "$d/ref" || return 1
  $PY $TS/check.py same "$d/ref" "$d" py_ 5 && $PY $TS/check.py same "$d/ref" "$d" c_ 5
}

warm_netns() {
  local d=$T/warm; mkdir -p "$d"
  start_stream --queue 16 --warm-start
  $PY $TS/py_subscriber.py --url "$U" --frames 6 --out "$d" --timeout 60 --ready "$d/ready" &
  local pyp=$!
  wait_file "$d/ready"
  $PY $TS/publisher.py --url "$U" --frames 6 --step 2 --save "$d/in" --wait-status GCUT_STATUS --rate 10 || return 1
  wait $pyp || return 1
  stop_stream INT || return 1
  oracle "$d/in" "$d/ref" || return 1
  $PY $TS/check.py warm "$d/ref" "$d" 6
}

badinput_netns() {
  local d=$T/bad; mkdir -p "$d"
  start_stream --queue 64
  local n expect
  n=$($PY $TS/bad_sender.py --url "$U" --save "$d/in" --count-only | sed -n 's/^valid=//p')
  expect=$($PY $TS/bad_sender.py --url "$U" --save "$d/in" --count-only | sed -n 's/^expect=//p')
  $PY $TS/py_subscriber.py --url "$U" --frames "$n" --out "$d" --timeout 60 --ready "$d/ready" &
  local pyp=$!
  wait_file "$d/ready"
  $PY $TS/bad_sender.py --url "$U" --save "$d/in" > "$d/sent.txt" || return 1
  wait $pyp || return 1
  sleep 0.5   # one more heartbeat with the final counters
  $PY $TS/py_subscriber.py --url "$U" --frames 0 --out "$d/final" --until-shutdown --timeout 20 --ready "$d/ready2" &
  pyp=$!
  wait_file "$d/ready2"
  stop_stream TERM || return 1
  wait $pyp
  # merge: results from the first subscriber, status from both
  $PY - "$d" <<'PYEOF' || return 1
import json, sys
d = sys.argv[1]
a = json.load(open(d + "/py_summary.json")); b = json.load(open(d + "/final/py_summary.json"))
a["status"] += b["status"]; json.dump(a, open(d + "/py_summary.json", "w"))
PYEOF
  oracle "$d/in" "$d/ref" || return 1
  $PY $TS/check.py bad "$d" "$expect" "$n" && $PY $TS/check.py same "$d/ref" "$d" py_ "$n"
}

policy_netns() { # POLICY
  local d=$T/policy-$1; mkdir -p "$d"
  start_stream --policy "$1" --queue 2
  $PY $TS/py_subscriber.py --url "$U" --frames 0 --out "$d" --until-shutdown --timeout 60 --no-images --ready "$d/ready" &
  local pyp=$!
  wait_file "$d/ready"
  $PY $TS/publisher.py --url "$U" --frames 20 --size 192x144 --wait-status GCUT_STATUS || return 1
  sleep 1.5
  stop_stream TERM || return 1
  wait $pyp || return 1
  $PY $TS/check.py accounting "$d" 20
}

sources_netns() {
  local d=$T/src; mkdir -p "$d/dir/left" "$d/dir/right"
  [ -d "$T/rt/in" ] || return 1
  for f in "$T"/rt/in/left_*.png; do cp "$f" "$d/dir/left/"; done
  for f in "$T"/rt/in/right_*.png; do cp "$f" "$d/dir/right/"; done
  local kind
  for kind in "files:$T/rt/in/{camera}_*.png" "dir:$d/dir"; do
    local o=$d/out-${kind%%:*}; mkdir -p "$o"
    $PY $TS/py_subscriber.py --url "$U" --frames 5 --out "$o" --until-shutdown --timeout 60 --ready "$o/ready" &
    local pyp=$!
    wait_file "$o/ready"
    $S "$SPEC" --lcm "$U" --quiet "${SETS[@]}" --source "$kind" 2>>"$T/stream.err" || return 1
    wait $pyp || return 1
    $PY $TS/check.py same "$T/rt/ref" "$o" py_ 5 || return 1
  done
  # --max-frames with a block queue: the summary's counters add up
  # (received = done + dropped + failed + left) and name the frame limit
  local sum
  sum=$($S "$SPEC" --lcm "$U" "${SETS[@]}" --source "files:$T/rt/in/{camera}_*.png" --queue 1 \
        --max-frames 2 2>&1 >/dev/null | tail -1)
  echo "$sum" | grep -q "frame limit reached" || { echo "summary: $sum"; return 1; }
  $PY - "$sum" <<'PYEOF' || return 1
import re, sys
c = {k: int(v) for k, v in re.findall(r"(\w+)=(\d+)", sys.argv[1])}
ok = c["done"] == 2 and c["received"] == c["done"] + c["dropped"] + c["failed"] + c["left"]
print("  max-frames summary:", sys.argv[1].split("; ", 1)[1])
sys.exit(0 if ok else 1)
PYEOF
  # a video that cannot be opened exits 1; a file:// input log without --lcm-out, 2
  local rc=0
  $S "$SPEC" --lcm "$U" --quiet "${SETS[@]}" --source "video:$d/missing.avi" 2>/dev/null || rc=$?
  [ "$rc" = 1 ] || { echo "missing video: exit $rc"; return 1; }
  rc=0
  $S "$SPEC" --lcm "file://$d/none.lcmlog" --quiet "${SETS[@]}" 2>/dev/null || rc=$?
  [ "$rc" = 2 ] || { echo "file:// log without --lcm-out: exit $rc"; return 1; }
  # results that cannot be written (a full disk) are failed frames and exit 1 (LCM's
  # file provider reported success: the frames were counted as done)
  if [ -w /dev/full ]; then
    rc=0
    $S "$SPEC" --source "files:$T/rt/in/{camera}_*.png" --lcm-out "file:///dev/full?mode=w" --quiet \
       "${SETS[@]}" 2>"$d/full.err" || rc=$?
    [ "$rc" = 1 ] && grep -q "5 result(s) and .* status message(s) could not be published" "$d/full.err" ||
      { echo "--lcm-out /dev/full: exit $rc: $(cat "$d/full.err")"; return 1; }
  fi
  local bad
  for bad in 5s 0 -1 ""; do   # a bad command line is exit 2 (5s was read as 5)
    rc=0
    $S "$SPEC" --quiet --status-period "$bad" 2>/dev/null || rc=$?
    [ "$rc" = 2 ] || { echo "--status-period '$bad': exit $rc"; return 1; }
  done
  for bad in 0x10 inf nan " 8" 8e ""; do   # --set values are decimal, as in gcut run
    rc=0
    $S "$SPEC" --quiet --set "disparities=$bad" 2>/dev/null || rc=$?
    [ "$rc" = 2 ] || { echo "--set disparities='$bad': exit $rc"; return 1; }
  done
  # video: a lossless (FFV1) side-by-side stereo video of the same frames, made
  # with Python's cv2 when it is installed (opencv-python-headless)
  if $PY -c "import cv2" 2>/dev/null; then
    $PY - "$T/rt/in" "$d/sbs.avi" <<'PYEOF' || return 1
import sys, glob, cv2, numpy as np
ls = sorted(glob.glob(sys.argv[1] + "/left_*.png"))
w = None
for l in ls:
    a, b = cv2.imread(l), cv2.imread(l.replace("left_", "right_"))
    f = np.hstack([a, b])
    if w is None:
        w = cv2.VideoWriter(sys.argv[2], cv2.VideoWriter_fourcc(*"FFV1"), 10, (f.shape[1], f.shape[0]))
    w.write(f)
w.release()
PYEOF
    local o=$d/out-video; mkdir -p "$o"
    $PY $TS/py_subscriber.py --url "$U" --frames 5 --out "$o" --until-shutdown --timeout 60 --ready "$o/ready" &
    local pyp=$!
    wait_file "$o/ready"
    $S "$SPEC" --lcm "$U" --quiet "${SETS[@]}" --source "video:$d/sbs.avi" 2>>"$T/stream.err" || return 1
    wait $pyp || return 1
    $PY $TS/check.py same "$T/rt/ref" "$o" py_ 5 || return 1
  else
    echo "  (video source not tested: Python cv2 missing)"
  fi
}

# a non-stereo spec (restore-binary.gce): the result is its first output, as
# `gcut run` writes it (round(map x scale) equals gcut run's PNG), not the label map
nonstereo_netns() {
  local d=$T/ns; mkdir -p "$d/in" "$d/ref" "$d/out"
  $PY - "$d/in" <<'PYEOF' || return 1
import sys, numpy as np
from PIL import Image
rng = np.random.default_rng(5)
for i in range(2):
    clean = np.zeros((24, 32), np.uint8); clean[6:18, 8 + i:24 + i] = 255
    noisy = np.where(rng.random(clean.shape) < 0.15, 255 - clean, clean).astype(np.uint8)
    Image.fromarray(noisy).save("%s/image_%05d.png" % (sys.argv[1], i))
PYEOF
  local i
  for i in 0 1; do
    $B/bin/gcut run energies/restore-binary.gce "image=$d/in/image_0000$i.png" \
      -o "$d/ref/ref_0000$i.png" --depth 16 >/dev/null || return 1
  done
  $PY $TS/py_subscriber.py --url "$U" --frames 2 --out "$d/out" --until-shutdown --timeout 60 \
    --ready "$d/out/ready" &
  local pyp=$!
  wait_file "$d/out/ready"
  $S energies/restore-binary.gce --lcm "$U" --quiet --source "files:$d/in/{camera}_*.png" \
    2>>"$T/stream.err" || return 1
  wait $pyp || return 1
  $PY - "$d" <<'PYEOF' || return 1
import sys, numpy as np
from PIL import Image
d = sys.argv[1]
for i in range(2):
    ref = np.asarray(Image.open("%s/ref/ref_%05d.png" % (d, i)))
    got = np.asarray(Image.open("%s/out/py_%05d.png" % (d, i)))
    if ref.shape != got.shape or not (ref == got).all() or set(np.unique(got)) - {0, 255}:
        print("frame %d: stream %s vs gcut run %s" % (i, np.unique(got), np.unique(ref)))
        sys.exit(1)
PYEOF
}

workers_netns() {
  local d=$T/workers; mkdir -p "$d"
  start_stream --worker 0/2 --queue 16; local w0=$SP
  start_stream --worker 1/2 --queue 16; local w1=$SP
  $PY $TS/py_subscriber.py --url "$U" --frames 6 --out "$d" --timeout 60 --ready "$d/ready" &
  local pyp=$!
  wait_file "$d/ready"
  $PY $TS/publisher.py --url "$U" --frames 6 --save "$d/in" --wait-status GCUT_STATUS --rate 20 || return 1
  wait $pyp || return 1
  SP=$w0; stop_stream TERM || return 1
  SP=$w1; stop_stream TERM || return 1
  $PY - "$d" <<'PYEOF'
import json, sys
r = json.load(open(sys.argv[1] + "/py_summary.json"))["results"]
ids = sorted(x["frame_id"] for x in r)
ok = ids == list(range(6)) and all(x["worker"] == x["frame_id"] % 2 and x["n_workers"] == 2
                                   for x in r) if r and "n_workers" in r[0] else ids == list(range(6)) and all(x["worker"] == x["frame_id"] % 2 for x in r)
print("workers: frames %s computed by workers %s" % (ids, [x["worker"] for x in sorted(r, key=lambda x: x["frame_id"])]))
sys.exit(0 if ok else 1)
PYEOF
}

# ---- file:// provider ---------------------------------------------------------
file_stream() { # IN OUT args...
  local in=$1 out=$2; shift 2
  $S "$SPEC" --lcm "file://$in?mode=r&speed=0" --lcm-out "file://$out?mode=w" --quiet "${SETS[@]}" "$@" 2>>"$T/stream.err"
}
roundtrip_file() {
  local d=$T/rt; mkdir -p "$d"
  $PY $TS/publisher.py --url "file://$d/in.log?mode=w" --frames 5 --save "$d/in" || return 1
  file_stream "$d/in.log" "$d/out.log" || return 1
  $PY $TS/py_subscriber.py --url "file://$d/out.log?mode=r&speed=0" --frames 5 --out "$d" --until-shutdown --timeout 30 || return 1
  $BIN/stream_c_subscriber "file://$d/out.log?mode=r&speed=0" 5 "$d" 30 > "$d/c.txt" || return 1
  oracle "$d/in" "$d/ref" || return 1
  $PY $TS/check.py same "$d/ref" "$d" py_ 5 && $PY $TS/check.py same "$d/ref" "$d" c_ 5
}
warm_file() { # [MOVES]: --warm-moves budget; -1: --warm-tolerance 0.01 --warm-window 3
  local d=$T/warm${1:-}; mkdir -p "$d"
  local extra=(--warm-start)
  [ -n "${1:-}" ] && extra=(--warm-moves "$1")
  [ "${1:-}" = -1 ] && extra=(--warm-tolerance 0.01 --warm-window 3)
  $PY $TS/publisher.py --url "file://$d/in.log?mode=w" --frames 6 --step 2 --save "$d/in" || return 1
  file_stream "$d/in.log" "$d/out.log" "${extra[@]}" || return 1
  $PY $TS/py_subscriber.py --url "file://$d/out.log?mode=r&speed=0" --frames 6 --out "$d" --timeout 30 || return 1
  oracle "$d/in" "$d/ref" || return 1
  $PY $TS/check.py warm "$d/ref" "$d" 6 ${1:-}
}
badinput_file() {
  local d=$T/bad; mkdir -p "$d"
  local n expect
  n=$($PY $TS/bad_sender.py --url "file://$d/in.log?mode=w" --save "$d/in" --gap 0 --wait-status "" | tee "$d/sent.txt" | sed -n 's/^valid=//p')
  expect=$(sed -n 's/^expect=//p' "$d/sent.txt")
  file_stream "$d/in.log" "$d/out.log" || return 1
  $PY $TS/py_subscriber.py --url "file://$d/out.log?mode=r&speed=0" --frames "$n" --out "$d" --until-shutdown --timeout 30 || return 1
  oracle "$d/in" "$d/ref" || return 1
  $PY $TS/check.py bad "$d" "$expect" "$n" && $PY $TS/check.py same "$d/ref" "$d" py_ "$n"
}

run() { # NAME FUNC [ARGS]
  local name=$1 t0=$SECONDS; shift
  if "$@"; then pass "$name ($((SECONDS - t0)) s)"; else fail "$name"; fi
}
if [ "$MODE" = netns ]; then
  run "roundtrip (C + Python subscribers, udpm in a private netns)" roundtrip_netns
  if [ "$ENGINE" = builtin-wta ]; then echo "  SKIP warm start (libgcut has no optimizer yet: winner-take-all stand-in)"
  else run "warm start within the expansion bound" warm_netns
       run "warm start with a budget of 4 moves per frame (file://)" warm_file 4
       run "warm start stopped by a tolerance (file://)" warm_file -1; fi
  run "bad input reported, no valid frame lost" badinput_netns
  run "policy drop-oldest: frames accounted for" policy_netns drop-oldest
  run "policy keep-latest: frames accounted for" policy_netns keep-latest
  run "sources files:GLOB, dir:PATH, video:PATH" sources_netns
  run "two workers share frames by id mod 2" workers_netns
  run "non-stereo spec: the result is its first output, as gcut run writes it" nonstereo_netns
else
  run "roundtrip (C + Python subscribers, file:// provider)" roundtrip_file
  if [ "$ENGINE" = builtin-wta ]; then echo "  SKIP warm start (libgcut has no optimizer yet: winner-take-all stand-in)"
  else run "warm start within the expansion bound (file://)" warm_file
       run "warm start with a budget of 4 moves per frame (file://)" warm_file 4
       run "warm start stopped by a tolerance (file://)" warm_file -1; fi
  run "bad input reported, no valid frame lost (file://)" badinput_file
fi
if [ $fails -gt 0 ]; then
  echo "test-stream: $fails failed; gcut-stream stderr:" >&2
  tail -20 "$T/stream.err" >&2
  exit 1
fi
echo "test-stream: all passed"
