#!/usr/bin/env bash
# Brings in the Debian and Python packages gcut needs.  Run as root it installs
# what is missing (apt-get, pip); otherwise it prints exactly what to install.
# Quick when everything is present (used by `make test` and `make demo`).
set -u
APT_PKGS="build-essential pkg-config libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
 libopencv-videoio-dev libeigen3-dev libsuitesparse-dev liblcm-dev liblcm-bin libglib2.0-dev
 clang libclang-rt-14-dev valgrind zlib1g-dev iproute2 util-linux libboost-graph-dev locales"
PIP_PKGS="numpy pillow matplotlib lcm pytest networkx PyMaxflow gco-wrapper"
# Peers for the benchmark scripts only (not needed by make test): installed with --bench.
PIP_BENCH="ortools opencv-python-headless pseudoflow"

want_bench=0
[ "${1:-}" = "--bench" ] && want_bench=1

missing_apt=""
for p in $APT_PKGS; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing_apt="$missing_apt $p"
done
# cargo for the Rust binding's tests (make test-rust): Debian's, unless one is on PATH
command -v cargo >/dev/null 2>&1 || missing_apt="$missing_apt cargo"
PY=${PYTHON:-python3}
missing_pip=""
pyname() { case "$1" in pillow) echo PIL;; PyMaxflow) echo maxflow;; gco-wrapper) echo gco;;
  opencv-python-headless) echo cv2;; *) echo "$1";; esac; }
list="$PIP_PKGS"; [ $want_bench = 1 ] && list="$list $PIP_BENCH"
for p in $list; do
  $PY -c "import $(pyname $p)" 2>/dev/null || missing_pip="$missing_pip $p"
done

if [ -z "$missing_apt$missing_pip" ]; then exit 0; fi
if [ "$(id -u)" != 0 ]; then
  echo "gcut needs these packages; as root run:" >&2
  [ -n "$missing_apt" ] && echo "  apt-get install -y --no-install-recommends$missing_apt" >&2
  [ -n "$missing_pip" ] && echo "  $PY -m pip install$missing_pip" >&2
  exit 1
fi
if [ -n "$missing_apt" ]; then
  echo "install-deps: apt-get install$missing_apt" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get install -y --no-install-recommends $missing_apt >/dev/null 2>&1 || {
    apt-get update >/dev/null 2>&1; apt-get install -y --no-install-recommends $missing_apt >/dev/null || exit 1; }
fi
if [ -n "$missing_pip" ]; then
  echo "install-deps: pip install$missing_pip" >&2
  $PY -m pip install -q $missing_pip 2>/dev/null || $PY -m pip install -q --break-system-packages $missing_pip || exit 1
fi
exit 0
