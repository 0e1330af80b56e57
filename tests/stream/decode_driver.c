/*
 * decode_driver.c -- runs fuzz_stream_decode's LLVMFuzzerTestOneInput without
 * libFuzzer (make test): on valid frame_t / param_t encodings made with
 * lcm-gen's encoders (which must decode), then on seeded random mutations of
 * them (truncations, bit flips, overwritten length fields, inserted bytes), and
 * on the files given on the command line (a corpus).
 *
 *   stream_decode_fuzz [ITERATIONS] [FILE ...]
 *   stream_decode_fuzz --seeds DIR      write the seed messages into DIR (a corpus)
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gcut_msgs_frame_t.h"
#include "gcut_msgs_param_t.h"
#include "msg_decode.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static uint32_t rng = 12345u;
static uint32_t next(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 17;
    rng ^= rng << 5;
    return rng;
}

static size_t make_frame(uint8_t *buf, size_t cap, int n_images, int bytes)
{
    gcut_msgs_frame_t f;
    gcut_msgs_image_t im[3];
    static uint8_t pix[3][256];
    int i, len;
    char cams[3][8] = {"left", "right", ""};
    char enc[3][8] = {"rgb8", "gray8", "png"};
    memset(&f, 0, sizeof f);
    f.frame_id = 42;
    f.timestamp_us = 1;
    f.publish_us = 2;
    f.n_images = n_images;
    f.images = im;
    for (i = 0; i < n_images; i++) {
        memset(&im[i], 0, sizeof im[i]);
        im[i].camera = cams[i];
        im[i].camera_id = i;
        im[i].frame_id = 42;
        im[i].encoding = enc[i];
        im[i].width = 4;
        im[i].height = 4;
        im[i].stride = 12;
        im[i].size = bytes;
        memset(pix[i], 17 * i + 1, sizeof pix[i]);
        im[i].data = pix[i];
    }
    len = gcut_msgs_frame_t_encode(buf, 0, (int)cap, &f);
    return len > 0 ? (size_t)len : 0;
}

static size_t make_param(uint8_t *buf, size_t cap)
{
    gcut_msgs_param_t p;
    char *names[2] = {"lambda", "disparities"};
    double values[2] = {12.5, 16};
    int len;
    p.seq = 9;
    p.n = 2;
    p.names = names;
    p.values = values;
    len = gcut_msgs_param_t_encode(buf, 0, (int)cap, &p);
    return len > 0 ? (size_t)len : 0;
}

int main(int argc, char **argv)
{
    static uint8_t seeds[4][4096], buf[8192];
    size_t sl[4];
    long iters = argc > 1 ? atol(argv[1]) : 200000, it;
    int k, a;
    static gs_frame_view f;
    static gs_param_view p;
    char err[256];
    sl[0] = make_frame(seeds[0], sizeof seeds[0], 2, 48);
    sl[1] = make_frame(seeds[1], sizeof seeds[1], 3, 16);
    sl[2] = make_frame(seeds[2], sizeof seeds[2], 0, 0);
    sl[3] = make_param(seeds[3], sizeof seeds[3]);
    if (argc == 3 && strcmp(argv[1], "--seeds") == 0) {
        for (k = 0; k < 4; k++) {
            char path[4096];
            FILE *fp;
            snprintf(path, sizeof path, "%s/seed%d", argv[2], k);
            if (!(fp = fopen(path, "wb")) || fwrite(seeds[k], 1, sl[k], fp) != sl[k]) {
                perror(path);
                return 1;
            }
            fclose(fp);
        }
        return 0;
    }
    for (k = 0; k < 3; k++)
        if (!sl[k] || gs_decode_frame(seeds[k], sl[k], (int64_t)__gcut_msgs_frame_t_get_hash(), &f,
                                      err, sizeof err) != GS_OK) {
            fprintf(stderr, "seed frame %d does not decode: %s\n", k, err);
            return 1;
        }
    if (gs_decode_param(seeds[3], sl[3], (int64_t)__gcut_msgs_param_t_get_hash(), &p, err,
                        sizeof err) != GS_OK || p.n != 2 || strcmp(p.names[1], "disparities") ||
        p.values[0] != 12.5) {
        fprintf(stderr, "seed param does not decode: %s\n", err);
        return 1;
    }
    /* each truncation of each seed is rejected */
    for (k = 0; k < 4; k++) {
        size_t n;
        for (n = 0; n < sl[k]; n++) {
            int rc = k < 3 ? gs_decode_frame(seeds[k], n, (int64_t)__gcut_msgs_frame_t_get_hash(),
                                             &f, err, sizeof err)
                           : gs_decode_param(seeds[k], n, (int64_t)__gcut_msgs_param_t_get_hash(),
                                             &p, err, sizeof err);
            if (rc == GS_OK) {
                fprintf(stderr, "seed %d truncated to %lu bytes was accepted\n", k, (unsigned long)n);
                return 1;
            }
        }
    }
    for (it = 0; it < iters; it++) {
        size_t n;
        int m;
        k = (int)(next() % 4);
        n = sl[k];
        memcpy(buf, seeds[k], n);
        for (m = (int)(next() % 4) + 1; m > 0; m--) {
            uint32_t r = next(), pos = n ? next() % (uint32_t)n : 0;
            switch (r % 5) {
            case 0: n = n ? next() % n : 0; break;                        /* truncate */
            case 1: if (n) buf[pos] ^= (uint8_t)(1u << (next() % 8)); break; /* flip */
            case 2: if (n >= 4 && pos <= n - 4) {                           /* lying length */
                        uint32_t v = next() % 3 == 0 ? 0xFFFFFFF0u : next() % 3 == 0 ? 0x80000000u : next() % 300;
                        buf[pos] = (uint8_t)(v >> 24); buf[pos + 1] = (uint8_t)(v >> 16);
                        buf[pos + 2] = (uint8_t)(v >> 8); buf[pos + 3] = (uint8_t)v;
                    } break;
            case 3: if (n < sizeof buf - 8) { memmove(buf + pos + 1, buf + pos, n - pos); buf[pos] = (uint8_t)next(); n++; } break;
            default: if (n) buf[pos] = (uint8_t)next(); break;
            }
        }
        LLVMFuzzerTestOneInput(buf, n);
    }
    for (a = 2; a < argc; a++) {
        FILE *fp = fopen(argv[a], "rb");
        size_t n;
        if (!fp) { perror(argv[a]); return 1; }
        n = fread(buf, 1, sizeof buf, fp);
        fclose(fp);
        LLVMFuzzerTestOneInput(buf, n);
    }
    printf("stream_decode_fuzz: %ld mutated messages + %d files decoded safely, "
           "agreeing with lcm-gen's decoders\n", iters, argc > 2 ? argc - 2 : 0);
    return 0;
}
