/*
 * bench_stereo.c -- time gcut alpha-expansion on a cost file written by
 * bench_stereo.py --dump (int32 W, H, L; then W*H*L doubles data costs; then
 * 2*W*H doubles grid weights for set_grid(..., 4, ...)).  Profiling aid.
 *   bench_stereo FILE [seed]
 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "gcut.h"

int main(int argc, char **argv)
{
    FILE *f;
    int hdr[3], W, H, L, *lab;
    double *d, *w, e, v;
    gcut_mrf *m;
    gcut_index dims[3];
    size_t n;
    clock_t t0;
    if (argc < 2 || (f = fopen(argv[1], "rb")) == NULL) {
        fprintf(stderr, "usage: bench_stereo FILE [seed]\n");
        return 2;
    }
    if (fread(hdr, sizeof(int), 3, f) != 3) return 2;
    W = hdr[0]; H = hdr[1]; L = hdr[2];
    n = (size_t)W * H;
    d = malloc(sizeof(double) * n * L);
    w = malloc(sizeof(double) * 2 * n);
    lab = malloc(sizeof(int) * n);
    if (fread(d, sizeof(double), n * L, f) != n * L || fread(w, sizeof(double), 2 * n, f) != 2 * n) return 2;
    fclose(f);
    t0 = clock();
    dims[0] = W; dims[1] = H; dims[2] = 1;
    gcut_mrf_create(&m, (gcut_index)n, L, NULL);
    gcut_mrf_set_data_costs(m, d, n * L);
    gcut_mrf_set_smooth(m, GCUT_V_POTTS, 1.0, 0);
    gcut_mrf_set_grid(m, dims, 4, w, 2 * n);
    if (argc > 2) gcut_mrf_set_option(m, GCUT_MRF_SEED, atof(argv[2]));
    if (gcut_mrf_optimize(m, GCUT_OPT_EXPANSION, &e) != GCUT_OK) {
        fprintf(stderr, "%s\n", gcut_mrf_errmsg(m));
        return 1;
    }
    printf("energy=%.17g seconds=%.3f", e, (double)(clock() - t0) / CLOCKS_PER_SEC);
    gcut_mrf_stat(m, GCUT_STAT_MAXFLOW_SECONDS, &v); printf(" maxflow_seconds=%.3f", v);
    gcut_mrf_stat(m, GCUT_STAT_CYCLES, &v); printf(" cycles=%g", v);
    gcut_mrf_stat(m, GCUT_STAT_MOVES, &v); printf(" moves=%g", v);
    gcut_mrf_stat(m, GCUT_STAT_SKIPPED, &v); printf(" skipped=%g\n", v);
    gcut_mrf_free(m);
    free(d); free(w); free(lab);
    return 0;
}
