#!/usr/bin/env bash
# gcut-stream tests (make test-stream).  Network traffic only inside a private
# network namespace made here (unshare -n); where that is not permitted, the
# same checks run on LCM's file:// provider (log files), which needs no network.
set -u
cd "$(dirname "$0")/../.."
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
# private copies of the binaries: a parallel `make` relinking build/bin must not
# swap them under a running test
B=${BUILD:-build}
mkdir -p "$T/bin"
for f in "$B/bin/gcut-stream" "$B/bin/gcut" "$B/tests/stream_c_subscriber" "$B/tests/stream_direct"; do
  [ -e "$f" ] && cp "$f" "$T/bin/"
done
export STREAM_BIN=$T/bin
if [ "${GCUT_STREAM_MODE:-}" != file ] && unshare -n true 2>/dev/null; then
  unshare -n bash -c 'ip link set lo up && ip route add 224.0.0.0/4 dev lo && exec tests/stream/scenarios.sh netns "$0"' "$T"
else
  echo "test-stream: unshare -n not permitted here; running on the file:// provider" >&2
  tests/stream/scenarios.sh file "$T"
fi
