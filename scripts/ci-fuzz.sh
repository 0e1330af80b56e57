#!/usr/bin/env bash
# scripts/ci-fuzz.sh SECONDS -- brief libFuzzer runs of every target in tests/fuzz/.
#
# Each tests/fuzz/fuzz_*.c (or .cpp) is built with clang -fsanitize=fuzzer,address,undefined
# together with the core sources (libgc/src/*.c), then run for SECONDS / number-of-targets
# seconds on its corpus tests/fuzz/corpus/<target>/ (new inputs go to a scratch copy;
# the committed corpus is not modified).  A target that needs more than the core can
# list extra compiler arguments (sources, -I, -l...) in tests/fuzz/<target>.flags
# (whitespace-separated, paths relative to the repo); C++ targets without one are
# skipped with a note.
# Exit status: non-zero if a target fails to build or finds a crash (the crash input is
# kept under build/ci-fuzz/<target>/).  Needs clang with libFuzzer (libclang-rt-dev).
set -euo pipefail
cd "$(dirname "$0")/.."
total=${1:-60}
CLANG=${CLANG:-}
if [ -z "$CLANG" ]; then
  for c in clang clang-16 clang-15 clang-14; do command -v "$c" >/dev/null && { CLANG=$c; break; }; done
fi
[ -n "$CLANG" ] || { echo "ci-fuzz: clang not found (install clang and libclang-rt-dev)"; exit 1; }
CLANGXX=${CLANGXX:-${CLANG/clang/clang++}}
shopt -s nullglob
targets=(tests/fuzz/fuzz_*.c tests/fuzz/fuzz_*.cpp)
[ ${#targets[@]} -gt 0 ] || { echo "ci-fuzz: no targets"; exit 0; }
n_run=0
for src in "${targets[@]}"; do
  name=$(basename "${src%.*}")
  if [[ "$src" == *.c || -f "tests/fuzz/$name.flags" ]]; then n_run=$((n_run + 1)); fi
done
[ "$n_run" -ge 1 ] || n_run=1
per=$(( total / n_run )); [ "$per" -ge 1 ] || per=1
out=build/ci-fuzz
mkdir -p "$out"
core_src=(libgc/src/*.c)
status=0
# the core, once, instrumented for the fuzzers
mkdir -p "$out/core"
objs=()
for c in "${core_src[@]}"; do
  o="$out/core/$(basename "${c%.c}").o"
  "$CLANG" -std=c99 -g -O1 -fsanitize=fuzzer-no-link,address,undefined -Ilibgc/include -Ilibgc/src \
      -c "$c" -o "$o" || { echo "ci-fuzz: cannot build $c"; exit 1; }
  objs+=("$o")
done
for src in "${targets[@]}"; do
  name=$(basename "${src%.*}")
  work="$out/$name"; mkdir -p "$work/corpus"
  extra=()
  if [ -f "tests/fuzz/$name.flags" ]; then
    read -r -a extra < <(tr '\n' ' ' < "tests/fuzz/$name.flags") || true
  elif [[ "$src" == *.cpp ]]; then
    echo "ci-fuzz: $name: skipped (C++ target without tests/fuzz/$name.flags listing its sources/flags)"
    continue
  fi
  flags=(-g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
         -Ilibgc/include -Ilibgc/src)
  if [[ "$src" == *.cpp ]]; then cc=("$CLANGXX" -std=c++17); else cc=("$CLANG" -std=c99); fi
  if ! "${cc[@]}" "${flags[@]}" "$src" "${objs[@]}" "${extra[@]}" -lm -o "$work/$name"; then
    echo "ci-fuzz: $name: build failed"; status=1; continue
  fi
  if [ -d "tests/fuzz/corpus/$name" ]; then cp -r "tests/fuzz/corpus/$name/." "$work/corpus/" 2>/dev/null || true; fi
  echo "ci-fuzz: $name for ${per}s"
  if ! (cd "$work" && "./$name" -max_total_time="$per" -max_len=65536 -rss_limit_mb=1024 \
          -print_final_stats=1 corpus >"$name.log" 2>&1); then
    echo "ci-fuzz: $name FOUND A FAILURE (log and crash input in $work):"; tail -40 "$work/$name.log"; status=1
  else
    grep -E "^(stat::number_of_executed_units|#[0-9]+ +DONE)" "$work/$name.log" | tail -2 || true
  fi
done
exit $status
