/*
 * c_subscriber.c -- the C subscriber of the gcut-stream round-trip tests, on
 * the C types lcm-gen makes from frontends/lcm/types.
 *
 *   stream_c_subscriber URL N OUTDIR [TIMEOUT_S]
 *
 * Receives N results on GCUT_RESULT, writes OUTDIR/c_<id>.pgm (16-bit binary
 * PGM of round(map * scale), the values `gcut run` puts in its PNG) and prints
 * one line per result: "frame=<id> energy=<e> w=<w> h=<h> warm=<0|1>".
 * Exit 0 when N results arrived before the timeout.
 */
#include <lcm/lcm.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "gcut_msgs_result_t.h"

static int got = 0;
static const char *outdir;

static void on_result(const lcm_recv_buf_t *rbuf, const char *channel,
                      const gcut_msgs_result_t *r, void *user)
{
    char path[4096];
    FILE *f;
    int i;
    (void)rbuf; (void)channel; (void)user;
    if (r->n_pixels != r->width * r->height) {
        fprintf(stderr, "c_subscriber: frame %ld: n_pixels %d != %dx%d\n", (long)r->frame_id,
                r->n_pixels, r->width, r->height);
        return;
    }
    snprintf(path, sizeof path, "%s/c_%05ld.pgm", outdir, (long)r->frame_id);
    f = fopen(path, "wb");
    if (!f) { perror(path); return; }
    fprintf(f, "P5\n%d %d\n65535\n", r->width, r->height);
    for (i = 0; i < r->n_pixels; i++) {
        double v = floor((double)(r->map[i] * r->scale) + 0.5);
        unsigned u = v < 0 ? 0u : v > 65535 ? 65535u : (unsigned)v;
        fputc((int)(u >> 8), f);
        fputc((int)(u & 255), f);
    }
    fclose(f);
    printf("frame=%ld energy=%.17g w=%d h=%d warm=%d\n", (long)r->frame_id, r->energy,
           r->width, r->height, (int)r->warm_start);
    fflush(stdout);
    got++;
}

int main(int argc, char **argv)
{
    lcm_t *lc;
    int n;
    double timeout = 60;
    time_t t0;
    if (argc < 4) {
        fprintf(stderr, "usage: stream_c_subscriber URL N OUTDIR [TIMEOUT_S]\n");
        return 2;
    }
    n = atoi(argv[2]);
    outdir = argv[3];
    if (argc > 4) timeout = atof(argv[4]);
    lc = lcm_create(argv[1]);
    if (!lc) {
        fprintf(stderr, "c_subscriber: cannot open %s\n", argv[1]);
        return 1;
    }
    gcut_msgs_result_t_subscribe(lc, "GCUT_RESULT", on_result, NULL);
    t0 = time(NULL);
    while (got < n && difftime(time(NULL), t0) < timeout)
        if (lcm_handle_timeout(lc, 100) < 0) break;
    lcm_destroy(lc);
    if (got < n) fprintf(stderr, "c_subscriber: got %d of %d results\n", got, n);
    return got >= n ? 0 : 1;
}
