/*
 * fuzz_stream_decode.c -- libFuzzer target for gcut-stream's message decoders
 * (frontends/stream/msg_decode.c).  Besides "never crash, never read past the
 * buffer", it checks them against lcm-gen's C decoders: a buffer one accepts,
 * the other accepts too, with the same fields.
 *
 *   clang -fsanitize=fuzzer,address,undefined ... (scripts/stream_fuzz.sh)
 *   build/tests/stream_decode_fuzz (decode_driver.c: seeds + mutations, in make test)
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gcut_msgs_frame_t.h"
#include "gcut_msgs_param_t.h"
#include "msg_decode.h"

static void check(int cond, const char *what)
{
    if (!cond) {
        fprintf(stderr, "fuzz_stream_decode: %s\n", what);
        abort();
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static gs_frame_view f;
    static gs_param_view p;
    char err[256];
    int rc, rc2, i;
    gcut_msgs_frame_t g;
    gcut_msgs_param_t q;
    if (size > (1u << 24)) return 0;
    rc = gs_decode_frame(data, size, (int64_t)__gcut_msgs_frame_t_get_hash(), &f, err, sizeof err);
    check(rc == GS_OK || err[0] != '\0', "frame error without a message");
    /* lcm-gen's decoder trusts lengths (it would malloc a lying size): only run
     * it on what ours accepted, whose lengths are known to fit the buffer. */
    if (rc == GS_OK) {
        memset(&g, 0, sizeof g);
        rc2 = gcut_msgs_frame_t_decode(data, 0, (int)size, &g);
        check(rc2 == (int)size, "lcm-gen rejects a frame that msg_decode accepted");
        check(g.frame_id == f.frame_id && g.n_images == f.n_images, "frame fields differ");
        for (i = 0; i < f.n_images; i++) {
            check(strcmp(g.images[i].camera, f.images[i].camera) == 0, "camera differs");
            check(strcmp(g.images[i].encoding, f.images[i].encoding) == 0, "encoding differs");
            check(g.images[i].size == f.images[i].size &&
                      (f.images[i].size == 0 ||
                       memcmp(g.images[i].data, f.images[i].data, (size_t)f.images[i].size) == 0),
                  "image data differs");
        }
        gcut_msgs_frame_t_decode_cleanup(&g);
    }
    rc = gs_decode_param(data, size, (int64_t)__gcut_msgs_param_t_get_hash(), &p, err, sizeof err);
    check(rc == GS_OK || err[0] != '\0', "param error without a message");
    if (rc == GS_OK) {
        memset(&q, 0, sizeof q);
        rc2 = gcut_msgs_param_t_decode(data, 0, (int)size, &q);
        check(rc2 == (int)size, "lcm-gen rejects a param_t that msg_decode accepted");
        check(q.n == p.n && q.seq == p.seq, "param fields differ");
        for (i = 0; i < p.n; i++)
            check(strcmp(q.names[i], p.names[i]) == 0 &&
                      memcmp(&q.values[i], &p.values[i], sizeof(double)) == 0,
                  "param entry differs");
        gcut_msgs_param_t_decode_cleanup(&q);
    }
    return 0;
}
