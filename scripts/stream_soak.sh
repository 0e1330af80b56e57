#!/usr/bin/env bash
# stream_soak.sh -- long run of gcut-stream (a script, not CI): N frames (default
# 10000) published at RATE frames/s (default 40) inside a private network
# namespace; checks zero loss (every frame has a result, nothing dropped, no bad
# message) and flat memory (gcut-stream's RSS sampled every second: the last
# tenth of the run may not exceed the first tenth after start-up by more than
# 2 MiB).  Frames are SIZE crops of Tsukuba (default 96x72) so the consumer keeps
# up on one core; pass a bigger SIZE with a lower RATE for full-size soaks.
#
#   scripts/stream_soak.sh [N] [RATE] [SIZE] [--warm-start]
set -u
case "${1:-}" in -h|--help) sed -n '2,/^[^#]/{/^#/s/^# \{0,1\}//p}' "$0"; exit 0;; esac
cd "$(dirname "$0")/.."
N=${1:-10000}
RATE=${2:-40}
SIZE=${3:-96x72}
WARM=${4:-}
if [ "${GCUT_SOAK_NETNS:-}" != 1 ]; then
  exec unshare -n env GCUT_SOAK_NETNS=1 bash -c 'ip link set lo up && ip route add 224.0.0.0/4 dev lo && exec "$0" "$@"' "$0" "$@"
fi
B=${BUILD:-build}
PY=${PYTHON:-python3}
U="udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
OUT=$B/stream_soak
mkdir -p "$OUT"
taskset -c 0 $B/bin/gcut-stream energies/stereo-potts.gce --lcm "$U" --quiet --queue 64 \
    --set disparities=16 --set scale=16 $WARM &
SP=$!
( while kill -0 $SP 2>/dev/null; do
    echo "$(date +%s) $(awk '/VmRSS/ {print $2}' /proc/$SP/status 2>/dev/null)"; sleep 1; done ) > "$OUT/rss.txt" &
MP=$!
taskset -c 1 $PY tests/stream/py_subscriber.py --url "$U" --frames "$N" --out "$T/sub" --no-images \
    --timeout $(( N / RATE * 3 + 120 )) --ready "$T/ready" &
PP=$!
while [ ! -e "$T/ready" ]; do sleep 0.1; done
t0=$(date +%s)
taskset -c 1 $PY tests/stream/publisher.py --url "$U" --frames "$N" --size "$SIZE" --rate "$RATE" \
    --wait-status GCUT_STATUS --step 1
wait $PP; sub_rc=$?
sleep 1.5
kill -TERM $SP; wait $SP; stream_rc=$?
kill $MP 2>/dev/null; wait $MP 2>/dev/null
t1=$(date +%s)
$PY - "$T/sub/py_summary.json" "$OUT/rss.txt" "$N" "$RATE" "$SIZE" "$((t1 - t0))" "$sub_rc" "$stream_rc" "$WARM" <<'PYEOF' | tee "$OUT/summary.md"
import json, sys
summ = json.load(open(sys.argv[1]))
rss = [int(l.split()[1]) for l in open(sys.argv[2]) if len(l.split()) == 2]
n, rate, size, secs, sub_rc, stream_rc, warm = int(sys.argv[3]), sys.argv[4], sys.argv[5], sys.argv[6], int(sys.argv[7]), int(sys.argv[8]), sys.argv[9]
ids = sorted(set(r["frame_id"] for r in summ["results"]))
last = [s for s in summ["status"] if s["code"] in ("heartbeat", "shutdown")]
last = last[-1] if last else {"dropped": -1, "bad": -1, "received": -1}
lat = sorted(summ["latency_ms"])
k = max(1, len(rss) // 10)
skip = min(5, len(rss) // 10)
first = max(rss[skip:skip + k]) if rss else 0
tail = max(rss[-k:]) if rss else 0
loss = n - len(ids)
ok = loss == 0 and last["dropped"] == 0 and last["bad"] == 0 and tail - first <= 2048 and sub_rc == 0 and stream_rc == 0
print("| frames | rate /s | size | warm | seconds | results | lost | dropped | RSS start KiB | RSS end KiB | latency median / p95 ms | verdict |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
print("| %d | %s | %s | %s | %s | %d | %d | %d | %d | %d | %.1f / %.1f | %s |" % (
    n, rate, size, "on" if warm else "off", secs, len(ids), loss, last["dropped"], first, tail,
    lat[len(lat) // 2] if lat else 0, lat[int(0.95 * (len(lat) - 1))] if lat else 0, "PASS" if ok else "FAIL"))
sys.exit(0 if ok else 1)
PYEOF
