#!/usr/bin/env bash
# stream_fuzz.sh SECONDS -- libFuzzer run of gcut-stream's LCM message decoders
# (tests/stream/fuzz_stream_decode.c, which also checks them against lcm-gen's
# decoders), seeded with valid frame_t/param_t encodings.  Needs clang with
# libclang-rt (libFuzzer, ASan, UBSan) and `make` run once (generated types).
set -eu
cd "$(dirname "$0")/.."
SECS=${1:-60}
B=${BUILD:-build}
make -s "$B/gen/.stamp" "$B/tests/stream_decode_fuzz"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
mkdir -p "$T/corpus"
"$B/tests/stream_decode_fuzz" --seeds "$T/corpus"
clang -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -Ifrontends/stream \
    -I"$B/gen/c" tests/stream/fuzz_stream_decode.c frontends/stream/msg_decode.c "$B"/gen/c/*.c \
    -llcm -o "$T/fuzz_stream_decode"
"$T/fuzz_stream_decode" -max_total_time="$SECS" -max_len=8192 -print_final_stats=1 "$T/corpus" 2>&1 | tail -5
