#!/bin/bash
# run_golden.sh TOOL -- golden tests of the .gce language (make test-dsl).
#   tests/dsl/good/X.gce      -> tests/dsl/good/X.out   (describe + cost digest + run)
#   energies/X.gce            -> tests/dsl/good/energies/X.out
#   tests/dsl/bad/X.gce       -> tests/dsl/bad/X.err    (file:line:col: message + status)
# GOLDEN_UPDATE=1 rewrites the expected files (review the diff before committing).
set -u
tool=${1:?usage: run_golden.sh TOOL}
fail=0; n=0
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
compare() { # expected-file
    n=$((n + 1))
    if [ "${GOLDEN_UPDATE:-0}" = 1 ]; then cp "$tmp" "$1"; return; fi
    if [ ! -f "$1" ]; then echo "golden: missing $1"; fail=1; return; fi
    if ! diff -u "$1" "$tmp" > /dev/null; then
        echo "golden: $1 differs:"; diff -u "$1" "$tmp" | head -20; fail=1
    fi
}
mkdir -p tests/dsl/good/energies
for f in tests/dsl/good/*.gce energies/*.gce; do
    { "$tool" check "$f"; "$tool" eval "$f" --run; } > "$tmp" 2>&1
    case $f in
        energies/*) compare "tests/dsl/good/energies/$(basename "${f%.gce}").out" ;;
        *) compare "${f%.gce}.out" ;;
    esac
done
for f in tests/dsl/bad/*.gce; do
    if "$tool" check "$f" > "$tmp" 2>&1; then echo "golden: $f was accepted"; fail=1; fi
    compare "${f%.gce}.err"
done
if [ $fail = 0 ]; then echo "golden: $n files ok"; fi
exit $fail
