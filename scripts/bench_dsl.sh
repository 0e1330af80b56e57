#!/bin/bash
# bench_dsl.sh [DATA] -- speed of the .gce evaluator (issue 4, item 3): the stereo-potts
# costs (BT + contrast-sensitive Potts weights) through energies/stereo-potts.gce
# (gcut_spec_bind of both images + gcut_spec_build) against the hand-written C of
# scripts/dsl_speed_ref.c (a plain per-pixel loop, and a tuned row-planar version),
# built with the same flags, side by side in one process; CPU seconds (robust to
# other load on the machine), median of REPS runs; all three results compared value
# by value.  Target: DSL / C <= 1.25.  Reads the PPM pairs of DATA (default ../shared/data).
set -euo pipefail
case "${1:-}" in -h|--help) sed -n '2,/^[^#]/{/^#/s/^# \{0,1\}//p}' "$0"; exit 0;; esac
cd "$(dirname "$0")/.."
data=${1:-../shared/data}
reps=${REPS:-7}
bin=build/bin/dsl_speed_ref
[ -x "$bin" ] || make --no-print-directory "$bin" > /dev/null
echo "| image | size | labels | C reference (s) | tuned C (s) | DSL (s) | DSL / C | DSL / tuned C | max abs diff |"
echo "|---|---|---|---|---|---|---|---|---|"
run() { # name left right labels
    local out
    out=$("$bin" "$2" "$3" "$4" energies/stereo-potts.gce "$reps")
    echo "$out" | awk -v n="$1" '{for(i=1;i<=NF;i++){split($i,kv,"=");v[kv[1]]=kv[2]}
        d = v["max_abs_diff"] > v["tuned_max_abs_diff"] ? v["max_abs_diff"] : v["tuned_max_abs_diff"]
        printf "| %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", n, v["size"], v["labels"], v["ref_seconds"], v["tuned_seconds"], v["dsl_seconds"], v["ratio"], v["ratio_tuned"], d}'
}
run Tsukuba "$data/multiview/tsukuba/scene1.row3.col3.ppm" "$data/multiview/tsukuba/scene1.row3.col4.ppm" 16
run Teddy "$data/stereo/teddy/original/im2.ppm" "$data/stereo/teddy/original/im6.ppm" 60
echo
echo "command: scripts/bench_dsl.sh $data   (REPS=$reps, $(nproc)-core $(uname -s), $(${CC:-cc} --version | head -1))"
