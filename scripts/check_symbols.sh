#!/usr/bin/env bash
# scripts/check_symbols.sh [LIB.so] -- the shared library must export only gcut_* names.
# Lists `nm -D --defined-only` and fails on any other global symbol (private gcut__
# names must not be exported either).
set -euo pipefail
cd "$(dirname "$0")/.."
lib=${1:-build/lib/libgcut.so}
[ -f "$lib" ] || { echo "check_symbols: $lib not found (run make)"; exit 1; }
bad=$(nm -D --defined-only "$lib" | awk 'NF >= 3 && $2 ~ /^[A-Z]$/ && $2 != "A" {sub(/@.*/, "", $3); print $3}' \
      | grep -v '^gcut_[a-z0-9]' || true)
n=$(nm -D --defined-only "$lib" | awk 'NF >= 3 && $2 ~ /^[A-Z]$/ && $2 != "A"' | wc -l)
if [ -n "$bad" ]; then
  echo "check_symbols: $lib exports names without the gcut_ prefix:"; echo "$bad"; exit 1
fi
echo "check_symbols: $lib exports $n symbols, all gcut_*"
