#!/bin/bash
# bench_dsl.sh [DATA] -- speed of the .gce evaluator (issue 4, item 3): the stereo-potts
# costs (BT + contrast-sensitive Potts weights) through energies/stereo-potts.gce
# (gcut_spec_build) against the hand-written C reference scripts/dsl_speed_ref.c, built
# with the same flags ($(OPTFLAGS)), side by side in one process, median of REPS runs.
# Target: ratio <= 1.25.  Reads the PPM pairs of DATA (default ../shared/data).
set -euo pipefail
cd "$(dirname "$0")/.."
data=${1:-../shared/data}
reps=${REPS:-7}
bin=build/bin/dsl_speed_ref
[ -x "$bin" ] || make --no-print-directory "$bin" > /dev/null
echo "| image | size | labels | C reference (s) | DSL (s) | ratio DSL/C | max abs diff |"
echo "|---|---|---|---|---|---|---|"
run() { # name left right labels
    local out
    out=$("$bin" "$2" "$3" "$4" energies/stereo-potts.gce "$reps")
    echo "$out" | awk -v n="$1" '{for(i=1;i<=NF;i++){split($i,kv,"=");v[kv[1]]=kv[2]}
        printf "| %s | %s | %s | %s | %s | %s | %s |\n", n, v["size"], v["labels"], v["ref_seconds"], v["dsl_seconds"], v["ratio"], v["max_abs_diff"]}'
}
run Tsukuba "$data/multiview/tsukuba/scene1.row3.col3.ppm" "$data/multiview/tsukuba/scene1.row3.col4.ppm" 16
run Teddy "$data/stereo/teddy/original/im2.ppm" "$data/stereo/teddy/original/im6.ppm" 60
echo
echo "command: scripts/bench_dsl.sh $data   (REPS=$reps, $(nproc)-core $(uname -s), $(${CC:-cc} --version | head -1))"
