/*
 * dsl_speed_ref.c -- hand-written C reference for the DSL speed target (issue 4,
 * item 3): the stereo-potts costs (Birchfield-Tomasi with 4-neighbour intervals,
 * averaged over R,G,B and truncated; contrast-sensitive Potts weights 3*lambda if
 * max_c |I_p - I_q| < contrast else lambda), computed directly, and the same costs
 * through energies/stereo-potts.gce (gcut_spec_build), timed side by side.
 *
 *   dsl_speed_ref LEFT.ppm RIGHT.ppm LABELS SPEC [REPS]
 *
 * Prints one line: ref_seconds=... dsl_seconds=... ratio=... max_abs_diff=...
 * (median of REPS runs each; both allocate their outputs inside the timed part).
 * Built with the library's flags by scripts/bench_dsl.sh.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "gcut.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static float *read_ppm(const char *path, int *w, int *h)
{
    FILE *f = fopen(path, "rb");
    char magic[3] = {0};
    int maxv, c;
    size_t n, i;
    unsigned char *b;
    float *r;
    if (f == NULL) return NULL;
    if (fscanf(f, "%2s", magic) != 1 || strcmp(magic, "P6") != 0) { fclose(f); return NULL; }
    for (i = 0; i < 3; i++) {
        int v;
        while ((c = fgetc(f)) == '#' || c == ' ' || c == '\n' || c == '\r' || c == '\t')
            if (c == '#') while ((c = fgetc(f)) != '\n' && c != EOF) {}
        ungetc(c, f);
        if (fscanf(f, "%d", &v) != 1) { fclose(f); return NULL; }
        if (i == 0) *w = v; else if (i == 1) *h = v; else maxv = v;
    }
    fgetc(f);
    (void)maxv;
    n = (size_t)*w * (size_t)*h * 3;
    b = malloc(n);
    r = malloc(n * sizeof(float));
    if (fread(b, 1, n, f) != n) { fclose(f); free(b); free(r); return NULL; }
    fclose(f);
    for (i = 0; i < n; i++) r[i] = b[i];
    free(b);
    return r;
}

/* ---- the reference --------------------------------------------------------------- */
static void intervals(const float *I, int W, int H, float *lo, float *hi)
{
    int x, y, c;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++)
            for (c = 0; c < 3; c++) {
                size_t p = ((size_t)y * W + x) * 3 + c;
                float v = I[p], mn = v, mx = v, m;
                if (x > 0) { m = 0.5f * (v + I[p - 3]); if (m < mn) mn = m; if (m > mx) mx = m; }
                if (x + 1 < W) { m = 0.5f * (v + I[p + 3]); if (m < mn) mn = m; if (m > mx) mx = m; }
                if (y > 0) { m = 0.5f * (v + I[p - (size_t)W * 3]); if (m < mn) mn = m; if (m > mx) mx = m; }
                if (y + 1 < H) { m = 0.5f * (v + I[p + (size_t)W * 3]); if (m < mn) mn = m; if (m > mx) mx = m; }
                lo[p] = mn; hi[p] = mx;
            }
}

static void reference(const float *A, const float *B, int W, int H, int L, float trunc,
                      float lambda, float contrast, float **costs_out, double **w_out)
{
    size_t n = (size_t)W * H * 3, np = (size_t)W * H;
    float *alo = malloc(n * sizeof(float)), *ahi = malloc(n * sizeof(float));
    float *blo = malloc(n * sizeof(float)), *bhi = malloc(n * sizeof(float));
    float *costs = malloc(np * (size_t)L * sizeof(float));
    double *w = malloc(2 * np * sizeof(double));
    int x, y, d, c;
    intervals(A, W, H, alo, ahi);
    intervals(B, W, H, blo, bhi);
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            size_t p = (size_t)y * W + x;
            float *out = costs + p * (size_t)L;
            for (d = 0; d < L; d++) {
                int xs = x - d < 0 ? 0 : x - d;
                size_t q = (size_t)y * W + xs;
                float sum = 0;
                for (c = 0; c < 3; c++) {
                    float a = A[p * 3 + c], b = B[q * 3 + c], d1, d2;
                    d1 = a - bhi[q * 3 + c];
                    if (blo[q * 3 + c] - a > d1) d1 = blo[q * 3 + c] - a;
                    d2 = b - ahi[p * 3 + c];
                    if (alo[p * 3 + c] - b > d2) d2 = alo[p * 3 + c] - b;
                    if (d2 < d1) d1 = d2;
                    sum += d1 > 0 ? d1 : 0;
                }
                sum *= 1.0f / 3.0f;
                out[d] = sum < trunc ? sum : trunc;
            }
            for (d = 0; d < 2; d++) {
                int qx = x + (d == 0), qy = y + (d == 1);
                float mx = 0;
                if (qx >= W || qy >= H) { w[d * np + p] = 0; continue; }
                for (c = 0; c < 3; c++) {
                    float t = A[p * 3 + c] - A[((size_t)qy * W + qx) * 3 + c];
                    if (t < 0) t = -t;
                    if (t > mx) mx = t;
                }
                w[d * np + p] = mx < contrast ? 3 * lambda : lambda;
            }
        }
    free(alo); free(ahi); free(blo); free(bhi);
    *costs_out = costs;
    *w_out = w;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

int main(int argc, char **argv)
{
    int W, H, W2, H2, L, reps = 7, r;
    float *A, *B, *rc = NULL;
    double *rw = NULL, tref[64], tdsl[64], maxd = 0, lam, tr, con;
    gcut_spec *s;
    gcut_diag dg;
    gcut_array a;
    char num[32];
    if (argc < 5) {
        fprintf(stderr, "usage: dsl_speed_ref LEFT.ppm RIGHT.ppm LABELS SPEC [REPS]\n");
        return 2;
    }
    A = read_ppm(argv[1], &W, &H);
    B = read_ppm(argv[2], &W2, &H2);
    if (A == NULL || B == NULL || W != W2 || H != H2) {
        fprintf(stderr, "cannot read the PPM pair\n");
        return 1;
    }
    L = atoi(argv[3]);
    if (argc > 5) reps = atoi(argv[5]);
    if (reps < 1) reps = 1;
    if (reps > 64) reps = 64;
    if (gcut_spec_parse_file(&s, argv[4], NULL, &dg) != GCUT_OK) {
        fprintf(stderr, "%s:%d:%d: %s\n", dg.source, dg.line, dg.col, dg.msg);
        return 1;
    }
    sprintf(num, "%d", L);
    if (gcut_spec_set_param_str(s, "disparities", num) != GCUT_OK) {
        fprintf(stderr, "%s\n", gcut_spec_errmsg(s));
        return 1;
    }
    a.w = W; a.h = H; a.d = 1; a.c = 3; a.data = A;
    if (gcut_spec_bind(s, "left", &a) != GCUT_OK) { fprintf(stderr, "%s\n", gcut_spec_errmsg(s)); return 1; }
    a.data = B;
    if (gcut_spec_bind(s, "right", &a) != GCUT_OK) { fprintf(stderr, "%s\n", gcut_spec_errmsg(s)); return 1; }
    if (gcut_spec_get_param(s, "lambda", &lam) != GCUT_OK ||
        gcut_spec_get_param(s, "truncation", &tr) != GCUT_OK ||
        gcut_spec_get_param(s, "contrast", &con) != GCUT_OK) {
        fprintf(stderr, "the spec lacks lambda/truncation/contrast\n");
        return 1;
    }
    for (r = 0; r < reps; r++) {
        double t0 = now();
        float *c;
        double *w;
        reference(A, B, W, H, L, (float)tr, (float)lam, (float)con, &c, &w);
        tref[r] = now() - t0;
        if (r + 1 < reps) { free(c); free(w); } else { rc = c; rw = w; }
        t0 = now();
        /* a fresh build each time: binding drops the built costs */
        gcut_spec_set_param(s, "disparities", (double)L);
        if (gcut_spec_build(s) != GCUT_OK) { fprintf(stderr, "%s\n", gcut_spec_errmsg(s)); return 1; }
        tdsl[r] = now() - t0;
    }
    {
        const float *dc;
        const double *dw;
        size_t n, nw, i;
        int nl, no;
        gcut_spec_data_costs(s, &dc, &n, &nl);
        gcut_spec_weights(s, &dw, &nw, &no);
        for (i = 0; i < n; i++) {
            double t = dc[i] - rc[i];
            if (t < 0) t = -t;
            if (t > maxd) maxd = t;
        }
        for (i = 0; i < nw; i++) {
            double t = dw[i] - rw[i];
            if (t < 0) t = -t;
            if (t > maxd) maxd = t;
        }
    }
    qsort(tref, (size_t)reps, sizeof(double), cmp);
    qsort(tdsl, (size_t)reps, sizeof(double), cmp);
    printf("size=%dx%d labels=%d ref_seconds=%.4f dsl_seconds=%.4f ratio=%.3f max_abs_diff=%g\n",
           W, H, L, tref[reps / 2], tdsl[reps / 2], tdsl[reps / 2] / tref[reps / 2], maxd);
    free(rc); free(rw); free(A); free(B);
    gcut_spec_free(s);
    return maxd > 1e-4 ? 3 : 0;
}
