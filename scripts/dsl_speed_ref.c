/*
 * dsl_speed_ref.c -- hand-written C reference for the DSL speed target (issue 4,
 * item 3): the stereo-potts costs (Birchfield-Tomasi with left/right half-sample
 * intervals per channel, averaged over R,G,B and truncated; contrast-sensitive
 * Potts weights 3*lambda if mean_c |I_p - I_q| < contrast else lambda), computed
 * directly, and the same costs through energies/stereo-potts.gce (bind + build),
 * timed side by side.
 *
 *   dsl_speed_ref LEFT.ppm RIGHT.ppm LABELS SPEC [REPS]
 *
 * Two references: `reference` is the straightforward per-pixel loop over
 * interleaved RGB; `reference_tuned` uses the layout a careful C programmer would
 * (row-planar samples and intervals, disparity loop outside a contiguous pixel
 * loop, 64-pixel chunks).  All three results are compared value by value.
 * Prints one line: ref_seconds= tuned_seconds= dsl_seconds= ratio= (DSL/plain)
 * ratio_tuned= (DSL/tuned) max_abs_diff= tuned_max_abs_diff= (median of REPS runs;
 * each allocates its outputs inside the timed part).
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
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts); /* CPU time: robust to other load */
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
/* four = 0: BT98 intervals (left/right half-way samples), as stereo-potts.gce uses */
static const int four = 0;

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
                if (four && y > 0) { m = 0.5f * (v + I[p - (size_t)W * 3]); if (m < mn) mn = m; if (m > mx) mx = m; }
                if (four && y + 1 < H) { m = 0.5f * (v + I[p + (size_t)W * 3]); if (m < mn) mn = m; if (m > mx) mx = m; }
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
                float sum = 0;
                if (qx >= W || qy >= H) { w[d * np + p] = 0; continue; }
                for (c = 0; c < 3; c++) {
                    float t = A[p * 3 + c] - A[((size_t)qy * W + qx) * 3 + c];
                    sum += t < 0 ? -t : t;
                }
                sum *= 1.0f / 3.0f;
                w[d * np + p] = sum < contrast ? 3 * lambda : lambda;
            }
        }
    free(alo); free(ahi); free(blo); free(bhi);
    *costs_out = costs;
    *w_out = w;
}

/* ---- a tuned reference: row-planar samples and intervals, the disparity loop
 * outside the pixel loop (contiguous, vectorisable), 64-pixel chunks so the
 * chunk's cost block stays in cache, clamped borders handled apart. ---------- */
static void planar(const float *I, const float *lo, const float *hi, int W, int H,
                   float *pv, float *pl, float *ph)
{
    int x, y, c;
    for (y = 0; y < H; y++)
        for (c = 0; c < 3; c++)
            for (x = 0; x < W; x++) {
                size_t src = ((size_t)y * W + x) * 3 + c, dst = ((size_t)y * 3 + c) * W + x;
                pv[dst] = I[src]; pl[dst] = lo[src]; ph[dst] = hi[src];
            }
}

static float bt_one(float a, float al, float ah, float b, float bl, float bh)
{
    float d1 = a - bh, d2 = b - ah, t;
    t = bl - a; d1 = t > d1 ? t : d1;
    t = al - b; d2 = t > d2 ? t : d2;
    d1 = d2 < d1 ? d2 : d1;
    return d1 > 0 ? d1 : 0;
}

static void reference_tuned(const float *A, const float *B, int W, int H, int L, float trunc,
                            float lambda, float contrast, float **costs_out, double **w_out)
{
    size_t n = (size_t)W * H * 3, np = (size_t)W * H;
    float *lo = malloc(n * sizeof(float)), *hi = malloc(n * sizeof(float));
    float *av = malloc(n * sizeof(float)), *al = malloc(n * sizeof(float)), *ah = malloc(n * sizeof(float));
    float *bv = malloc(n * sizeof(float)), *bl = malloc(n * sizeof(float)), *bh = malloc(n * sizeof(float));
    float *costs = malloc(np * (size_t)L * sizeof(float));
    double *w = malloc(2 * np * sizeof(double));
    float tmp[64];
    int x, y, d, c, x0;
    intervals(A, W, H, lo, hi); planar(A, lo, hi, W, H, av, al, ah);
    intervals(B, W, H, lo, hi); planar(B, lo, hi, W, H, bv, bl, bh);
    for (y = 0; y < H; y++) {
        for (x0 = 0; x0 < W; x0 += 64) {
            int nx = W - x0 < 64 ? W - x0 : 64;
            for (d = 0; d < L; d++) {
                float *out = costs + ((size_t)y * W + x0) * (size_t)L + d;
                int i0 = d - x0 > 0 ? d - x0 : 0; /* pixels x0+i with x0+i-d < 0 are clamped */
                if (i0 > nx) i0 = nx;
                for (x = 0; x < nx; x++) tmp[x] = 0;
                for (c = 0; c < 3; c++) {
                    size_t r = ((size_t)y * 3 + c) * W + x0;
                    const float *pa = av + r, *pal = al + r, *pah = ah + r;
                    const float *pb = bv + r - d, *pbl = bl + r - d, *pbh = bh + r - d;
                    size_t r0 = ((size_t)y * 3 + c) * W;
                    for (x = 0; x < i0; x++)
                        tmp[x] += bt_one(pa[x], pal[x], pah[x], bv[r0], bl[r0], bh[r0]);
                    for (x = i0; x < nx; x++)
                        tmp[x] += bt_one(pa[x], pal[x], pah[x], pb[x], pbl[x], pbh[x]);
                }
                for (x = 0; x < nx; x++) {
                    float t = tmp[x] * (1.0f / 3.0f);
                    out[(size_t)x * L] = t < trunc ? t : trunc;
                }
            }
        }
        for (x = 0; x < W; x++) {
            size_t p = (size_t)y * W + x;
            for (d = 0; d < 2; d++) {
                int qx = x + (d == 0), qy = y + (d == 1);
                float sum = 0;
                if (qx >= W || qy >= H) { w[d * np + p] = 0; continue; }
                for (c = 0; c < 3; c++) {
                    float t = A[p * 3 + c] - A[((size_t)qy * W + qx) * 3 + c];
                    sum += t < 0 ? -t : t;
                }
                sum *= 1.0f / 3.0f;
                w[d * np + p] = sum < contrast ? 3 * lambda : lambda;
            }
        }
    }
    free(lo); free(hi); free(av); free(al); free(ah); free(bv); free(bl); free(bh);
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
    double *rw = NULL, tref[64], tdsl[64], ttun[64], maxd = 0, maxt = 0, lam, tr, con;
    float *tc = NULL;
    double *tw = NULL;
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
        reference_tuned(A, B, W, H, L, (float)tr, (float)lam, (float)con, &c, &w);
        ttun[r] = now() - t0;
        if (r + 1 < reps) { free(c); free(w); } else { tc = c; tw = w; }
        t0 = now();
        /* bind (copies the images, drops cached intervals) + build, as gcut run does */
        a.data = A;
        if (gcut_spec_bind(s, "left", &a) != GCUT_OK) { fprintf(stderr, "%s\n", gcut_spec_errmsg(s)); return 1; }
        a.data = B;
        if (gcut_spec_bind(s, "right", &a) != GCUT_OK) { fprintf(stderr, "%s\n", gcut_spec_errmsg(s)); return 1; }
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
            double t = dc[i] - rc[i], u = tc[i] - rc[i];
            if (t < 0) t = -t;
            if (t > maxd) maxd = t;
            if (u < 0) u = -u;
            if (u > maxt) maxt = u;
        }
        for (i = 0; i < nw; i++) {
            double t = dw[i] - rw[i];
            if (t < 0) t = -t;
            if (t > maxd) maxd = t;
        }
    }
    qsort(tref, (size_t)reps, sizeof(double), cmp);
    qsort(tdsl, (size_t)reps, sizeof(double), cmp);
    qsort(ttun, (size_t)reps, sizeof(double), cmp);
    printf("size=%dx%d labels=%d ref_seconds=%.4f tuned_seconds=%.4f dsl_seconds=%.4f ratio=%.3f "
           "ratio_tuned=%.3f max_abs_diff=%g tuned_max_abs_diff=%g\n",
           W, H, L, tref[reps / 2], ttun[reps / 2], tdsl[reps / 2], tdsl[reps / 2] / tref[reps / 2],
           tdsl[reps / 2] / ttun[reps / 2], maxd, maxt);
    free(rc); free(rw); free(tc); free(tw); free(A); free(B);
    gcut_spec_free(s);
    return maxd > 1e-4 || maxt > 1e-4 ? 3 : 0;
}
