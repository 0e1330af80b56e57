/*
 * test_roy.c -- Roy-Cox n-camera max-flow stereo (Roy, IJCV 1999).
 *
 *   - gcut_roy_solve == brute-force minimum of eq. 5 on tiny problems (random
 *     costs, K, weights), labels always one disparity per pixel, no folds on
 *     larger random volumes;
 *   - gcut_roy_cost_rectified == a direct evaluation of eq. 3;
 *   - random-dot stereogram with planes at 0, 4 and 8 px (Roy fig. 9), two and
 *     three cameras: >= 99 % exact disparities on pixels visible in both views
 *     and more than 2 px from a depth edge;
 *   - bad inputs.
 *   test_roy bench   prints run times for growing image size / depth resolution.
 * GCUT_ROY_SMALL=1 shrinks the stereogram (sanitizer runs).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <time.h>
#include "gcut.h"

static int n_pass, n_fail;
#define CHECK(c, ...)                                                      \
    do {                                                                   \
        if (c) n_pass++;                                                   \
        else {                                                             \
            n_fail++;                                                      \
            printf("FAIL %s:%d: ", __FILE__, __LINE__);                    \
            printf(__VA_ARGS__);                                           \
            printf("\n");                                                  \
        }                                                                  \
    } while (0)

static unsigned long rs = 777;
static unsigned long rnd(void)
{
    rs = (rs * 1103515245UL + 12345UL) & 0x7fffffffUL;
    return rs >> 4;
}
static int rint_(int n) { return (int)(rnd() % (unsigned long)n); }

/* eq. 5: sum cost + K * sum over 4-neighbour pairs (each once) |L_p - L_q| * weight */
static double eq5(int W, int H, int D, const float *c, double K, const double *w, const int *L)
{
    double e = 0;
    int x, y;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            int p = y * W + x;
            e += c[p * D + L[p]];
            if (x + 1 < W) e += K * (w ? w[p] : 1) * abs(L[p] - L[p + 1]);
            if (y + 1 < H) e += K * (w ? w[W * H + p] : 1) * abs(L[p] - L[p + W]);
        }
    return e;
}

static void test_brute(void)
{
    int t, ok = 0, T = 300;
    for (t = 0; t < T; t++) {
        int W = 1 + rint_(3), H = 1 + rint_(2), D = 2 + rint_(3), n = W * H, p, L[8], Lb[8];
        float c[8 * 5];
        double w[16], K = rint_(4) + (t % 3 == 0 ? 0.5 : 0), e = -1, be = HUGE_VAL;
        long tot = 1, k;
        gcut_index dims[2];
        char err[256];
        gcut_status st;
        int use_w = t % 2, inrange = 1;
        dims[0] = W; dims[1] = H;
        for (p = 0; p < n * D; p++) c[p] = (float)rint_(30);
        for (p = 0; p < 2 * n; p++) w[p] = 1 + rint_(3);
        for (p = 0; p < n; p++) tot *= D;
        for (k = 0; k < tot; k++) {
            long r = k; double ee;
            for (p = 0; p < n; p++) { Lb[p] = (int)(r % D); r /= D; }
            ee = eq5(W, H, D, c, K, use_w ? w : NULL, Lb);
            if (ee < be) be = ee;
        }
        st = gcut_roy_solve(dims, D, c, (size_t)n * D, K, use_w ? w : NULL, use_w ? 2 * (size_t)n : 0,
                            L, (size_t)n, &e, err, sizeof err);
        for (p = 0; p < n; p++) if (L[p] < 0 || L[p] >= D) inrange = 0;
        if (st == GCUT_OK && inrange && fabs(e - be) < 1e-6 &&
            fabs(eq5(W, H, D, c, K, use_w ? w : NULL, L) - be) < 1e-6)
            ok++;
        else
            printf("  t=%d %dx%d D=%d K=%g st=%d e=%g brute=%g %s\n", t, W, H, D, K, st, e, be, err);
    }
    CHECK(ok == T, "roy == brute force of eq. 5 (%d/%d)", ok, T);
}

/* larger random volumes through the mrf API: the fold counter stays 0 and the
 * energy equals eq. 5 of the labels */
static void test_folds(void)
{
    int t, ok = 0;
    for (t = 0; t < 6; t++) {
        int W = 20 + t * 5, H = 15, D = 6 + t, n = W * H, p;
        float *c = malloc(sizeof(float) * n * D);
        int *L = malloc(sizeof(int) * n);
        gcut_mrf *m;
        gcut_index dims[3];
        double e, folds = -1, K = 3 + 5 * t;
        dims[0] = W; dims[1] = H; dims[2] = 1;
        for (p = 0; p < n * D; p++) c[p] = (float)rint_(100);
        gcut_mrf_create(&m, n, D, NULL);
        gcut_mrf_set_data_costs_f(m, c, (size_t)n * D);
        gcut_mrf_set_smooth(m, GCUT_V_LINEAR, K, -1);
        gcut_mrf_set_grid(m, dims, 4, NULL, 0);
        if (gcut_mrf_optimize(m, GCUT_OPT_EXACT, &e) == GCUT_OK) {
            gcut_mrf_stat(m, GCUT_STAT_FOLDS, &folds);
            gcut_mrf_get_labels(m, L, (size_t)n);
            if (folds == 0 && fabs(eq5(W, H, D, c, K, NULL, L) - e) < 1e-6 * (1 + e)) ok++;
        }
        gcut_mrf_free(m);
        free(c); free(L);
    }
    CHECK(ok == 6, "exactly one cut per pixel column on random volumes (%d/6)", ok);
}

static void test_cost(void)
{
    int W = 7, H = 5, C = 2, D = 4, x, y, d, ch, ok = 1;
    float *im[3], *cost = malloc(sizeof(float) * W * H * D);
    double off[6] = {0, 0, -1, 0, 1, 0};
    char err[256];
    int v;
    for (v = 0; v < 3; v++) {
        im[v] = malloc(sizeof(float) * W * H * C);
        for (x = 0; x < W * H * C; x++) im[v][x] = (float)rint_(256);
    }
    CHECK(gcut_roy_cost_rectified(3, (const float *const *)im, W, H, C, off, D, NULL, cost,
                                  (size_t)W * H * D, err, sizeof err) == GCUT_OK, "cost: %s", err);
    for (y = 0; y < H; y++) for (x = 0; x < W; x++) for (d = 0; d < D; d++) {
        double tot = 0;
        for (ch = 0; ch < C; ch++) {
            double s[3], mean = 0, var = 0;
            for (v = 0; v < 3; v++) {
                int xx = x + (int)off[2 * v] * d;
                if (xx < 0) xx = 0;
                if (xx > W - 1) xx = W - 1;
                s[v] = im[v][(y * W + xx) * C + ch];
                mean += s[v] / 3;
            }
            for (v = 0; v < 3; v++) var += (s[v] - mean) * (s[v] - mean) / 3;
            tot += var;
        }
        if (fabs(tot - cost[(y * W + x) * D + d]) > 1e-3 * (1 + tot)) ok = 0;
    }
    CHECK(ok, "variance cost (eq. 3) == direct evaluation");
    /* half-pixel disparities: bilinear sampling between two pixels */
    {
        double disp[2] = {0.5, 1.5};
        float c2[7 * 5 * 2];
        double off2[4] = {0, 0, -1, 0}, a, b, want;
        gcut_roy_cost_rectified(2, (const float *const *)im, W, H, C, off2, 2, disp, c2, (size_t)W * H * 2,
                                err, sizeof err);
        /* pixel (3,2) at s = 1.5: view 1 at x = 1.5 */
        want = 0;
        for (ch = 0; ch < C; ch++) {
            a = im[0][(2 * W + 3) * C + ch];
            b = 0.5 * im[1][(2 * W + 1) * C + ch] + 0.5 * im[1][(2 * W + 2) * C + ch];
            want += (a - b) * (a - b) / 4;
        }
        CHECK(fabs(c2[(2 * W + 3) * 2 + 1] - want) < 1e-3 * (1 + want), "bilinear at s=1.5: %g vs %g",
              c2[(2 * W + 3) * 2 + 1], want);
    }
    /* values whose variance passes the float range: an error, not +inf costs */
    {
        float big0[4] = {0, 0, 0, 0}, big1[4] = {3e38f, -3e38f, 1e30f, 0}, c3[4];
        const float *bv[2];
        double off3[4] = {0, 0, -1, 0};
        gcut_status st;
        bv[0] = big0; bv[1] = big1;
        st = gcut_roy_cost_rectified(2, bv, 4, 1, 1, off3, 1, NULL, c3, 4, err, sizeof err);
        CHECK(st == GCUT_EOVERFLOW && strstr(err, "past the float range") != NULL,
              "variance past FLT_MAX: status %d, '%s'", st, err);
    }
    for (v = 0; v < 3; v++) free(im[v]);
    free(cost);
}

/* Random-dot stereogram, planes at 0 (background), 4 and 8 px (nested squares). */
static int depth_at(int x, int y, int W, int H)
{
    if (x >= W * 3 / 8 && x < W * 5 / 8 && y >= H * 3 / 8 && y < H * 5 / 8) return 8;
    if (x >= W / 4 && x < W * 3 / 4 && y >= H / 4 && y < H * 3 / 4) return 4;
    return 0;
}

static void stereogram(int W, int H, int views, int *good, int *counted, double *secs)
{
    float *img[3];
    int *owner = malloc(sizeof(int) * W * H * 3), *lab = malloc(sizeof(int) * W * H);
    int x, y, v, d, D = 9;
    float *cost = malloc(sizeof(float) * W * H * D);
    double off[6] = {0, 0, -1, 0, 1, 0}, e;
    gcut_index dims[2];
    char err[256];
    clock_t t0;
    for (v = 0; v < 3; v++) img[v] = malloc(sizeof(float) * W * H);
    for (x = 0; x < W * H; x++) img[0][x] = (float)rint_(256);
    /* view v sees reference pixel (x,y) of depth d at x + off*d; paint far to near */
    for (v = 1; v < 3; v++) {
        for (x = 0; x < W * H; x++) { img[v][x] = (float)rint_(256); owner[v * W * H + x] = -1; }
        for (d = 0; d <= 8; d += 4)
            for (y = 0; y < H; y++)
                for (x = 0; x < W; x++) {
                    int xx = x + (int)off[2 * v] * d;
                    if (depth_at(x, y, W, H) != d || xx < 0 || xx >= W) continue;
                    img[v][y * W + xx] = img[0][y * W + x];
                    owner[v * W * H + y * W + xx] = y * W + x;
                }
    }
    dims[0] = W; dims[1] = H;
    t0 = clock();
    gcut_roy_cost_rectified(views, (const float *const *)img, W, H, 1, off, D, NULL, cost,
                            (size_t)W * H * D, err, sizeof err);
    if (gcut_roy_solve(dims, D, cost, (size_t)W * H * D, 1500.0, NULL, 0, lab, (size_t)W * H, &e, err,
                       sizeof err) != GCUT_OK)
        printf("  roy_solve: %s\n", err);
    *secs = (double)(clock() - t0) / CLOCKS_PER_SEC;
    *good = *counted = 0;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            int d0 = depth_at(x, y, W, H), vis = 1, dx, dy;
            int xx = x + (int)off[2] * d0;
            /* visible in the reference and view 1 */
            if (xx < 0 || owner[W * H + y * W + xx] != y * W + x) vis = 0;
            for (dy = -2; dy <= 2 && vis; dy++)
                for (dx = -2; dx <= 2; dx++) {
                    int qx = x + dx, qy = y + dy;
                    if (qx < 0 || qy < 0 || qx >= W || qy >= H) continue;
                    if (depth_at(qx, qy, W, H) != d0) vis = 0;
                }
            if (!vis) continue;
            (*counted)++;
            if (lab[y * W + x] == d0) (*good)++;
        }
    for (v = 0; v < 3; v++) free(img[v]);
    free(owner); free(lab); free(cost);
}

static void test_stereogram(int small)
{
    int W = small ? 64 : 160, H = small ? 48 : 120, good, cnt, views;
    double secs;
    for (views = 2; views <= 3; views++) {
        stereogram(W, H, views, &good, &cnt, &secs);
        CHECK(cnt > W * H / 2 && good >= 0.99 * cnt,
              "random-dot stereogram %dx%d, %d cameras: %d/%d = %.2f%% exact (%.2f s)", W, H, views,
              good, cnt, 100.0 * good / (cnt ? cnt : 1), secs);
        printf("  stereogram %dx%d, %d cameras: %.2f%% exact of %d counted pixels, %.2f s\n", W, H,
               views, 100.0 * good / (cnt ? cnt : 1), cnt, secs);
    }
}

static void test_bad(void)
{
    gcut_index dims[2] = {2, 2};
    float c[8] = {0};
    int L[4];
    char err[256];
    double off[2] = {0, 0};
    const float *im[1];
    CHECK(gcut_roy_solve(NULL, 2, c, 8, 1, NULL, 0, L, 4, NULL, err, sizeof err) == GCUT_EINVAL, "NULL dims");
    CHECK(gcut_roy_solve(dims, 2, c, 7, 1, NULL, 0, L, 4, NULL, err, sizeof err) == GCUT_EINVAL &&
          strstr(err, "need 8") != NULL, "cost size: %s", err);
    CHECK(gcut_roy_solve(dims, 2, c, 8, -1, NULL, 0, L, 4, NULL, err, sizeof err) == GCUT_EINVAL, "K < 0");
    CHECK(gcut_roy_solve(dims, 2, c, 8, 1, NULL, 0, L, 3, NULL, err, sizeof err) == GCUT_EINVAL, "labels size");
    c[3] = (float)HUGE_VAL;
    CHECK(gcut_roy_solve(dims, 2, c, 8, 1, NULL, 0, L, 4, NULL, err, sizeof err) == GCUT_EINVAL &&
          strstr(err, "not finite") != NULL, "inf cost: %s", err);
    c[3] = 0;
    CHECK(gcut_roy_solve(dims, 2, c, 8, 1, off, 3, L, 4, NULL, err, sizeof err) == GCUT_EINVAL, "weights size: %s", err);
    CHECK(gcut_roy_solve(dims, 1, c, 4, 1, NULL, 0, L, 4, NULL, NULL, 0) == GCUT_OK && L[0] == 0, "one depth");
    im[0] = c;
    CHECK(gcut_roy_cost_rectified(1, im, 2, 2, 1, off, 2, NULL, c, 7, err, sizeof err) == GCUT_EINVAL,
          "cost out size");
    off[0] = 0.0 / 0.0 * 0;
    CHECK(gcut_roy_cost_rectified(1, im, 2, 2, 1, off, 2, NULL, c, 8, err, sizeof err) == GCUT_EINVAL,
          "NaN offset: %s", err);
    CHECK(gcut_roy_cost_rectified(0, im, 2, 2, 1, off, 2, NULL, c, 8, err, sizeof err) == GCUT_EINVAL,
          "0 views");
}

/* Run time against image size (16 steps) and against depth resolution on one
 * scene: a random-dot plane slanted from 0 to 8 px of disparity, sampled with D
 * uniform steps s_d = 8 d / (D-1) (bilinear), smoothness per step K * 8/(D-1). */
static void bench(void)
{
    int sizes[4] = {64, 96, 128, 192}, depths[4] = {9, 17, 33, 65}, i;
    printf("| W x H | depths | nodes | seconds |\n|---|---|---|---|\n");
    for (i = 0; i < 8; i++) {
        int W = i < 4 ? sizes[i] : 128, H = W * 3 / 4, D = i < 4 ? 17 : depths[i - 4], n = W * H, p;
        float *c = malloc(sizeof(float) * n * D), *im[2];
        int *L = malloc(sizeof(int) * n), x, y;
        double off[4] = {0, 0, -1, 0}, K = 1500.0 * 8.0 / (D - 1), *disp = malloc(sizeof(double) * D);
        gcut_index dims[2];
        clock_t t0;
        char err[256];
        im[0] = malloc(sizeof(float) * n); im[1] = malloc(sizeof(float) * n);
        for (p = 0; p < D; p++) disp[p] = 8.0 * p / (D - 1);
        for (p = 0; p < n; p++) im[0][p] = (float)rint_(256);
        /* right view: pixel x of the reference at x - d(x), d(x) = 8 x / W (nearest) */
        for (p = 0; p < n; p++) im[1][p] = (float)rint_(256);
        for (y = 0; y < H; y++) for (x = 0; x < W; x++) {
            int xx = x - (8 * x) / W;
            if (xx >= 0) im[1][y * W + xx] = im[0][y * W + x];
        }
        dims[0] = W; dims[1] = H;
        gcut_roy_cost_rectified(2, (const float *const *)im, W, H, 1, off, D, disp, c, (size_t)n * D, err, 256);
        t0 = clock();
        gcut_roy_solve(dims, D, c, (size_t)n * D, K, NULL, 0, L, (size_t)n, NULL, err, sizeof err);
        printf("| %d x %d | %d | %d | %.3f |\n", W, H, D, n * (D - 1), (double)(clock() - t0) / CLOCKS_PER_SEC);
        free(c); free(L); free(im[0]); free(im[1]); free(disp);
    }
}

int main(int argc, char **argv)
{
    int small = getenv("GCUT_ROY_SMALL") != NULL;
    if (argc > 1 && strcmp(argv[1], "bench") == 0) { bench(); return 0; }
    test_brute();
    test_folds();
    test_cost();
    test_stereogram(small);
    test_bad();
    printf("%d passed, %d failed\n", n_pass, n_fail);
    return n_fail != 0;
}
