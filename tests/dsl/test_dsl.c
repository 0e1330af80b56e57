/*
 * test_dsl.c -- unit tests of the .gce language with independent oracles:
 *  - costs evaluated through the DSL == the same formulas written in plain C here
 *    (BT with 2 and 4 neighbours, abs/squared differences, indexing, bilinear,
 *    channel reductions, if, hist, avg, weights towards q, dist, fix, outputs);
 *  - the binary model and the exact optimizer == brute force over all labelings,
 *    with the energy recomputed here from the formulas (not from the library);
 *  - parameters, binding and build errors name what is wrong;
 *  - an allocation-failure loop: every k-th allocation failing gives GCUT_ENOMEM
 *    (or success) and leaks nothing.
 * Usage: test_dsl [seed]
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include "gcut.h"

static int fails = 0;
#define CHECK(c, ...) do { if (!(c)) { fails++; printf("FAIL %s:%d: ", __FILE__, __LINE__); \
    printf(__VA_ARGS__); printf("\n"); } } while (0)

static unsigned rs = 1;
static double urand(void) { rs = rs * 1664525u + 1013904223u; return (rs >> 8) / 16777216.0; }

typedef struct { int W, H, C; float *v; } img;

static img mkimg(int W, int H, int C)
{
    img m;
    int i;
    m.W = W; m.H = H; m.C = C;
    m.v = (float *)malloc(sizeof(float) * W * H * C);
    for (i = 0; i < W * H * C; i++) m.v[i] = (float)floor(urand() * 256);
    return m;
}
static float px(const img *m, int x, int y, int c)
{
    x = x < 0 ? 0 : x >= m->W ? m->W - 1 : x;
    y = y < 0 ? 0 : y >= m->H ? m->H - 1 : y;
    return m->v[(y * m->W + x) * m->C + c];
}

static gcut_spec *parse(const char *text)
{
    gcut_spec *s = NULL;
    gcut_diag d;
    gcut_status st = gcut_spec_parse(&s, text, strlen(text), "test.gce", NULL, &d);
    if (st != GCUT_OK) printf("parse: %s:%d:%d: %s\n", d.source, d.line, d.col, d.msg);
    return s;
}

static int bind(gcut_spec *s, const char *name, const img *m)
{
    gcut_array a;
    a.w = m->W; a.h = m->H; a.d = 1; a.c = m->C; a.data = m->v;
    return gcut_spec_bind(s, name, &a);
}

/* ---- BT oracle: intervals from 2 or 4 neighbours, min of the two one-sided terms */
static void interval(const img *m, int x, int y, int c, int nb, float *lo, float *hi)
{
    float v = px(m, x, y, c), t;
    int k, dx[4] = {-1, 1, 0, 0}, dy[4] = {0, 0, -1, 1};
    *lo = *hi = v;
    for (k = 0; k < nb; k++) {
        int xx = x + dx[k], yy = y + dy[k];
        if (xx < 0 || xx >= m->W || yy < 0 || yy >= m->H) continue;
        t = 0.5f * (v + px(m, xx, yy, c));
        if (t < *lo) *lo = t;
        if (t > *hi) *hi = t;
    }
}
static float bt1(const img *A, const img *B, int x, int y, int xs, int c, int nb)
{
    float alo, ahi, blo, bhi, a = px(A, x, y, c), b, d1, d2;
    xs = xs < 0 ? 0 : xs >= B->W ? B->W - 1 : xs;
    b = px(B, xs, y, c);
    interval(A, x, y, c, nb, &alo, &ahi);
    interval(B, xs, y, c, nb, &blo, &bhi);
    d1 = a - bhi; if (blo - a > d1) d1 = blo - a; if (d1 < 0) d1 = 0;
    d2 = b - ahi; if (alo - b > d2) d2 = alo - b; if (d2 < 0) d2 = 0;
    return d1 < d2 ? d1 : d2;
}

static void test_costs(void)
{
    const char *spec =
        "input left : rgb\ninput right : rgb\ninput g : gray\n"
        "param n : int = 5 in [2, 10]\nparam t : real = 12\n"
        "labels 0 .. n - 1\n"
        "let d = label\n"
        "data = min(mean(bt(left, right, -d)), t) + 0.5 * maxc(bt(left, right, -d, 2)) "
        "+ 0.25 * sum(abs(left - right[x - d, y])) + 0.01 * sq(g - label * 10) "
        "+ if(g > 128, 1, 0) * bilinear(g, x + 0.25 * label, y + 0.5) / 100 + minc(left) / 1000 "
        "+ 0.1 * sum(bt(right, left, (x % 3) + label))\n"
        "weight = if(maxc(abs(left[p] - left[q])) < 40, 3, 1) * exp(-sqdiff(g[p], g[q]) / 5000) / dist\n"
        "neighbours 8\n"
        "output o = label * 3 + g / 256\n";
    gcut_spec *s = parse(spec);
    img L = mkimg(9, 7, 3), R = mkimg(9, 7, 3), G = mkimg(9, 7, 1);
    const float *c;
    const double *w;
    size_t n, nw;
    int nl, no, x, y, l, k, offs[4][2] = {{1, 0}, {0, 1}, {1, 1}, {-1, 1}};
    double maxd = 0, maxw = 0;
    CHECK(s != NULL, "parse");
    if (s == NULL) return;
    CHECK(bind(s, "left", &L) == GCUT_OK, "bind left");
    CHECK(bind(s, "right", &R) == GCUT_OK, "bind right");
    CHECK(bind(s, "g", &G) == GCUT_OK, "bind g");
    CHECK(gcut_spec_build(s) == GCUT_OK, "build: %s", gcut_spec_errmsg(s));
    if (gcut_spec_data_costs(s, &c, &n, &nl) != GCUT_OK) { gcut_spec_free(s); return; }
    CHECK(nl == 5 && n == (size_t)9 * 7 * 5, "cost volume size");
    for (y = 0; y < 7; y++)
        for (x = 0; x < 9; x++)
            for (l = 0; l < nl; l++) {
                double e = 0, m4 = 0, mx2 = 0, sa = 0, gv = px(&G, x, y, 0), bil, mn, bw = 0;
                int ch;
                for (ch = 0; ch < 3; ch++) {
                    float b2 = bt1(&L, &R, x, y, x - l, ch, 2);
                    m4 += bt1(&L, &R, x, y, x - l, ch, 4) / 3.0;
                    if (b2 > mx2) mx2 = b2;
                    sa += fabs(px(&L, x, y, ch) - px(&R, x - l, y, ch));
                    bw += bt1(&R, &L, x, y, x + (x % 3) + l, ch, 4);
                }
                {
                    double fx = x + 0.25 * l, fy = y + 0.5, ax, ay;
                    int x0, y0, x1, y1;
                    if (fx > 8) fx = 8;
                    if (fy > 6) fy = 6;
                    x0 = (int)floor(fx); y0 = (int)floor(fy); ax = fx - x0; ay = fy - y0;
                    x1 = x0 + 1 < 9 ? x0 + 1 : x0; y1 = y0 + 1 < 7 ? y0 + 1 : y0;
                    bil = (1 - ay) * ((1 - ax) * px(&G, x0, y0, 0) + ax * px(&G, x1, y0, 0)) +
                          ay * ((1 - ax) * px(&G, x0, y1, 0) + ax * px(&G, x1, y1, 0));
                }
                mn = px(&L, x, y, 0);
                if (px(&L, x, y, 1) < mn) mn = px(&L, x, y, 1);
                if (px(&L, x, y, 2) < mn) mn = px(&L, x, y, 2);
                e = (m4 < 12 ? m4 : 12) + 0.5 * mx2 + 0.25 * sa + 0.01 * (gv - l * 10) * (gv - l * 10) +
                    (gv > 128 ? bil / 100 : 0) + mn / 1000 + 0.1 * bw;
                e = fabs(e - c[(y * 9 + x) * nl + l]) / (1 + fabs(e));
                if (e > maxd) maxd = e;
            }
    CHECK(maxd < 1e-5, "data costs differ from the oracle by %g (relative)", maxd);
    gcut_spec_weights(s, &w, &nw, &no);
    CHECK(no == 4 && nw == (size_t)4 * 63, "weights size %d %lu", no, (unsigned long)nw);
    for (k = 0; k < no && k < 4; k++)
        for (y = 0; y < 7; y++)
            for (x = 0; x < 9; x++) {
                int qx = x + offs[k][0], qy = y + offs[k][1], ch;
                double e = 0, mx = 0, dg;
                if (qx >= 0 && qx < 9 && qy < 7) {
                    for (ch = 0; ch < 3; ch++) {
                        double t = fabs(px(&L, x, y, ch) - px(&L, qx, qy, ch));
                        if (t > mx) mx = t;
                    }
                    dg = px(&G, x, y, 0) - px(&G, qx, qy, 0);
                    e = (mx < 40 ? 3 : 1) * exp(-dg * dg / 5000) /
                        sqrt((double)(offs[k][0] * offs[k][0] + offs[k][1] * offs[k][1]));
                }
                e = fabs(e - w[k * 63 + y * 9 + x]);
                if (e > maxw) maxw = e;
            }
    CHECK(maxw < 1e-5, "weights differ from the oracle by %g", maxw);
    gcut_spec_free(s);
    free(L.v); free(R.v); free(G.v);
}

static void test_globals(void)
{
    const char *spec =
        "input im : gray\ninput seeds : seeds\n"
        "param m : real = avg(im) \"mean\"\n"
        "model binary\n"
        "data = if(label == 1, -log(hist(im, seeds == 255, 4)), abs(im - m))\n"
        "fix 0 where seeds == 0\n";
    gcut_spec *s = parse(spec);
    img I = mkimg(8, 6, 1), S = mkimg(8, 6, 1);
    const float *c;
    size_t n;
    int L, i, cnt[4] = {0, 0, 0, 0}, tot = 0;
    double mean = 0, v, maxd = 0;
    CHECK(s != NULL, "parse globals");
    if (s == NULL) return;
    for (i = 0; i < 48; i++) S.v[i] = (float)(i % 5 == 0 ? 255 : i % 7 == 0 ? 0 : 3);
    for (i = 0; i < 48; i++) mean += I.v[i] / 48.0;
    for (i = 0; i < 48; i++) if (S.v[i] == 255) { cnt[(int)(I.v[i] * 4 / 256)]++; tot++; }
    bind(s, "im", &I);
    bind(s, "seeds", &S);
    CHECK(gcut_spec_build(s) == GCUT_OK, "build: %s", gcut_spec_errmsg(s));
    gcut_spec_get_param(s, "m", &v);
    CHECK(fabs(v - mean) < 1e-3, "avg %g vs %g", v, mean);
    gcut_spec_data_costs(s, &c, &n, &L);
    for (i = 0; i < 48; i++) {
        double p = (cnt[(int)(I.v[i] * 4 / 256)] + 1.0) / (tot + 4.0);
        double e1 = -log(p), e0 = fabs(I.v[i] - mean);
        if (fabs(c[2 * i + 1] - e1) > maxd) maxd = fabs(c[2 * i + 1] - e1);
        if (fabs(c[2 * i] - e0) > 1e-3 * (1 + e0)) maxd = 1;
    }
    CHECK(maxd < 1e-4, "hist/avg costs differ by %g", maxd);
    gcut_spec_free(s);
    free(I.v); free(S.v);
}

/* brute force over all labelings of a W x H grid with L labels, 4-neighbourhood */
static double brute(int W, int H, int L, const double *D, const double *V, const double *wx,
                    const double *wy, const int *fixed)
{
    int n = W * H, i, f[16];
    double best = HUGE_VAL;
    long total = 1, k;
    for (i = 0; i < n; i++) total *= L;
    for (k = 0; k < total; k++) {
        long t = k;
        double e = 0;
        int x, y, ok = 1;
        for (i = 0; i < n; i++) { f[i] = (int)(t % L); t /= L; if (fixed && fixed[i] >= 0 && f[i] != fixed[i]) ok = 0; }
        if (!ok) continue;
        for (i = 0; i < n; i++) e += D[i * L + f[i]];
        for (y = 0; y < H; y++)
            for (x = 0; x < W; x++) {
                if (x + 1 < W) e += wx[y * W + x] * V[f[y * W + x] * L + f[y * W + x + 1]];
                if (y + 1 < H) e += wy[y * W + x] * V[f[y * W + x] * L + f[(y + 1) * W + x]];
            }
        if (e < best) best = e;
    }
    return best;
}

/* ud = int[2]: calls made, cancel (non-zero) */
static int binary_progress(void *ud, int cycle, int label, double energy)
{
    int *c = (int *)ud;
    (void)cycle; (void)label; (void)energy;
    c[0]++;
    return c[1];
}

static void test_binary_brute(void)
{
    int trial;
    for (trial = 0; trial < 20; trial++) {
        const char *spec =
            "input im : gray\ninput seeds : seeds\nparam lam : real = 0.03\n"
            "model binary\n"
            "data = if(label == 1, abs(im - 200) * lam, abs(im - 60) * lam)\n"
            "smooth = a != b\n"
            "weight = exp(-sq(im[p] - im[q]) / 3000)\n"
            "fix 1 where seeds == 255\nfix 0 where seeds == 0\n"
            "output m = label * 255\n";
        gcut_spec *s = parse(spec);
        img I = mkimg(4, 3, 1), S = mkimg(4, 3, 1);
        double D[24], V[4] = {0, 1, 1, 0}, wx[12], wy[12], e, b;
        int fixed[12], i, x, y;
        if (s == NULL) { CHECK(0, "parse"); return; }
        for (i = 0; i < 12; i++) {
            S.v[i] = (float)(urand() < 0.15 ? 255 : urand() < 0.15 ? 0 : 7);
            fixed[i] = S.v[i] == 255 ? 1 : S.v[i] == 0 ? 0 : -1;
            D[2 * i] = fabs(I.v[i] - 60) * 0.03; D[2 * i + 1] = fabs(I.v[i] - 200) * 0.03;
        }
        for (y = 0; y < 3; y++)
            for (x = 0; x < 4; x++) {
                float v = I.v[y * 4 + x];
                wx[y * 4 + x] = x + 1 < 4 ? exp(-(v - I.v[y * 4 + x + 1]) * (v - I.v[y * 4 + x + 1]) / 3000.0) : 0;
                wy[y * 4 + x] = y + 1 < 3 ? exp(-(v - I.v[(y + 1) * 4 + x]) * (v - I.v[(y + 1) * 4 + x]) / 3000.0) : 0;
            }
        bind(s, "im", &I);
        bind(s, "seeds", &S);
        if (gcut_spec_run(s, &e) != GCUT_OK) { CHECK(0, "run: %s", gcut_spec_errmsg(s)); gcut_spec_free(s); return; }
        b = brute(4, 3, 2, D, V, wx, wy, fixed);
        CHECK(fabs(e - b) < 1e-4 * (1 + b), "binary: energy %g, brute force %g (trial %d)", e, b, trial);
        {
            gcut_array o;
            CHECK(gcut_spec_output(s, 0, NULL, &o) == GCUT_OK, "output");
            for (i = 0; i < 12; i++)
                if (fixed[i] >= 0) CHECK(o.data[i] == fixed[i] * 255, "seed %d not kept", i);
        }
        if (trial == 0) { /* the callback: once, after the cut; non-zero cancels, result kept */
            int calls[2] = {0, 0};
            double e2 = -1;
            gcut_spec_set_progress(s, binary_progress, calls);
            CHECK(gcut_spec_run(s, &e2) == GCUT_OK && calls[0] == 1 && e2 == e, "binary progress: %d calls",
                  calls[0]);
            calls[0] = 0; calls[1] = 1;
            CHECK(gcut_spec_run(s, &e2) == GCUT_ECANCELLED && calls[0] == 1 && e2 == e &&
                      strstr(gcut_spec_errmsg(s), "cancelled") != NULL,
                  "binary cancel: %d calls, E %g (%s)", calls[0], e2, gcut_spec_errmsg(s));
            {
                gcut_array o;
                CHECK(gcut_spec_output(s, 0, NULL, &o) == GCUT_OK, "output after a cancel");
            }
            gcut_spec_set_progress(s, NULL, NULL);
        }
        gcut_spec_free(s);
        free(I.v); free(S.v);
    }
}

static void test_exact_brute(void)
{
    int trial;
    for (trial = 0; trial < 6; trial++) {
        const char *spec =
            "input im : gray\nparam lam : real = 0.7\n"
            "labels 0 .. 255 step 85\n"
            "data = abs(im - label) / 10\n"
            "smooth = lam * abs(a - b) / 85\n"
            "weight = 1 + (x % 2)\n"
            "optimize exact\n";
        gcut_spec *s = parse(spec);
        img I = mkimg(3, 3, 1);
        double D[36], V[16], wx[9], wy[9], e, b;
        int i, j, x, y;
        if (s == NULL) { CHECK(0, "parse"); return; }
        for (i = 0; i < 9; i++) for (j = 0; j < 4; j++) D[i * 4 + j] = fabs(I.v[i] - 85.0 * j) / 10;
        for (i = 0; i < 4; i++) for (j = 0; j < 4; j++) V[i * 4 + j] = 0.7 * abs(i - j);
        for (y = 0; y < 3; y++) for (x = 0; x < 3; x++) {
            wx[y * 3 + x] = x + 1 < 3 ? 1 + x % 2 : 0;
            wy[y * 3 + x] = y + 1 < 3 ? 1 + x % 2 : 0;
        }
        bind(s, "im", &I);
        if (gcut_spec_run(s, &e) != GCUT_OK) { CHECK(0, "run: %s", gcut_spec_errmsg(s)); gcut_spec_free(s); return; }
        b = brute(3, 3, 4, D, V, wx, wy, NULL);
        CHECK(fabs(e - b) < 1e-4 * (1 + b), "exact: energy %g, brute force %g", e, b);
        gcut_spec_free(s);
        free(I.v);
    }
}

static void test_errors(void)
{
    gcut_spec *s = parse("input ia : rgb\ninput ib : rgb\nparam n : int = 4 in [2, 8]\n"
                         "param fill : bool = false\n"
                         "labels 0 .. n - 1\ndata = mean(abs(ia - ib)) * label\n");
    img A = mkimg(5, 4, 3), B = mkimg(6, 4, 3), G = mkimg(5, 4, 1);
    double v = -1;
    if (s == NULL) { CHECK(0, "parse"); return; }
    /* a failed lookup leaves a message (gcut-stream reports it to its peers) */
    CHECK(gcut_spec_get_param(s, "lambada", &v) == GCUT_EINVAL && v == -1 &&
          strstr(gcut_spec_errmsg(s), "unknown parameter 'lambada'") != NULL, "get unknown: %s",
          gcut_spec_errmsg(s));
    CHECK(gcut_spec_get_param(s, "n", NULL) == GCUT_EINVAL && strstr(gcut_spec_errmsg(s), "get_param") != NULL,
          "get NULL: %s", gcut_spec_errmsg(s));
    CHECK(gcut_spec_set_param_str(s, "fill", "yes") == GCUT_OK && gcut_spec_get_param(s, "fill", &v) == GCUT_OK &&
          v == 1, "bool yes: %g", v);
    CHECK(gcut_spec_set_param_str(s, "fill", "no") == GCUT_OK && gcut_spec_get_param(s, "fill", &v) == GCUT_OK &&
          v == 0, "bool no: %g", v);
    CHECK(gcut_spec_set_param_str(s, "fill", "maybe") == GCUT_ERANGE &&
          strstr(gcut_spec_errmsg(s), "'maybe' is not a boolean (0/1, true/false, on/off, yes/no)") != NULL,
          "bool bad: %s", gcut_spec_errmsg(s));
    CHECK(gcut_spec_set_param(s, "m", 3) == GCUT_EINVAL &&
          strstr(gcut_spec_errmsg(s), "unknown parameter 'm'") != NULL, "unknown param: %s", gcut_spec_errmsg(s));
    CHECK(gcut_spec_set_param(s, "n", 9) == GCUT_ERANGE &&
          strstr(gcut_spec_errmsg(s), "'n' = 9 is outside [2, 8]") != NULL, "range: %s", gcut_spec_errmsg(s));
    CHECK(gcut_spec_set_param(s, "n", 2.5) == GCUT_ERANGE &&
          strstr(gcut_spec_errmsg(s), "not an integer") != NULL, "int: %s", gcut_spec_errmsg(s));
    CHECK(gcut_spec_set_param_str(s, "n", "abc") == GCUT_ERANGE &&
          strstr(gcut_spec_errmsg(s), "'abc' is not a number") != NULL, "num: %s", gcut_spec_errmsg(s));
    {   /* only decimal text: strtod alone takes hex, inf, nan, blanks and overflow */
        static const char *const bad[] = {"0x4", "0X4", "inf", "-inf", "nan", " 4", "4 ", "4e",
                                          "4e+", ".", "+", "", "1e999", "4.0f", "4,0", "0b11"};
        size_t k;
        for (k = 0; k < sizeof bad / sizeof bad[0]; k++) {
            CHECK(gcut_spec_set_param_str(s, "n", "6") == GCUT_OK, "set n");
            CHECK(gcut_spec_set_param_str(s, "n", bad[k]) == GCUT_ERANGE &&
                  strstr(gcut_spec_errmsg(s), "is not a number") != NULL &&
                  gcut_spec_get_param(s, "n", &v) == GCUT_OK && v == 6,
                  "'%s' taken as a number (%s, n = %g)", bad[k], gcut_spec_errmsg(s), v);
        }
        CHECK(gcut_spec_set_param_str(s, "n", "+4") == GCUT_OK && gcut_spec_get_param(s, "n", &v) == GCUT_OK &&
              v == 4, "+4: %g", v);
        CHECK(gcut_spec_set_param_str(s, "n", "0.5e1") == GCUT_OK && gcut_spec_get_param(s, "n", &v) == GCUT_OK &&
              v == 5, "0.5e1: %g", v);
        CHECK(gcut_spec_set_param_str(s, "n", "7.") == GCUT_OK && gcut_spec_get_param(s, "n", &v) == GCUT_OK &&
              v == 7, "7.: %g", v);
    }
    CHECK(gcut_spec_set_param_str(s, "n", "6") == GCUT_OK, "set n");
    CHECK(bind(s, "ia", &G) == GCUT_EINVAL && strstr(gcut_spec_errmsg(s), "input 'ia' is rgb") != NULL,
          "channels: %s", gcut_spec_errmsg(s));
    CHECK(bind(s, "c", &A) == GCUT_EINVAL && strstr(gcut_spec_errmsg(s), "unknown input 'c'") != NULL,
          "unknown input: %s", gcut_spec_errmsg(s));
    CHECK(bind(s, "ia", &A) == GCUT_OK, "bind a");
    CHECK(gcut_spec_build(s) == GCUT_EMISUSE && strstr(gcut_spec_errmsg(s), "input 'ib' is not bound") != NULL,
          "unbound: %s", gcut_spec_errmsg(s));
    CHECK(bind(s, "ib", &B) == GCUT_EINVAL &&
          strstr(gcut_spec_errmsg(s), "input 'ib' is 6x4x1 but 'ia' is 5x4x1") != NULL, "size: %s", gcut_spec_errmsg(s));
    gcut_spec_free(s);
    free(A.v); free(B.v); free(G.v);
}

/* ---- allocation failures ---------------------------------------------------------- */
typedef struct { long count, fail_at; size_t live; } fa_t;
static void *fa_alloc(void *ud, size_t n)
{
    fa_t *f = (fa_t *)ud;
    void *p;
    if (f->count++ == f->fail_at) return NULL;
    p = malloc(n);
    if (p) f->live += n;
    return p;
}
static void *fa_realloc(void *ud, void *p, size_t o, size_t n)
{
    fa_t *f = (fa_t *)ud;
    void *q;
    if (f->count++ == f->fail_at) return NULL;
    q = realloc(p, n);
    if (q) f->live = f->live - o + n;
    return q;
}
static void fa_free(void *ud, void *p, size_t n)
{
    fa_t *f = (fa_t *)ud;
    if (p) { f->live -= n; free(p); }
}

/* An allocator whose allocation number k (from 0) fails; f counts and tracks. */
static gcut_allocator failing_at(fa_t *f, long k)
{
    gcut_allocator a;
    f->count = 0; f->fail_at = k; f->live = 0;
    a.alloc = fa_alloc; a.realloc = fa_realloc; a.free = fa_free; a.ud = f;
    return a;
}

static void test_oom(void)
{
    const char *spec =
        "input im : rgb\ninput seeds : seeds\nparam s : real = sqrt(avg(sum(sq(im - im[x + 1, y]))))\n"
        "model binary\nneighbours 8\n"
        "data = if(label == 1, -log(hist(im, seeds == 255, 8)), -log(hist(im, seeds == 0, 8)))\n"
        "weight = exp(-sum(sq(im[p] - im[q])) / (2 * s^2 + 1)) / dist\n"
        "fix 1 where seeds == 255\nfix 0 where seeds == 0\noutput m = label * 255\n";
    img I = mkimg(6, 5, 3), S = mkimg(6, 5, 1);
    long k;
    int i, done = 0;
    for (i = 0; i < 30; i++) S.v[i] = (float)(i % 6 == 0 ? 0 : i % 6 == 5 ? 255 : 3);
    for (k = 0; k < 2000 && !done; k++) {
        fa_t f;
        gcut_allocator a;
        gcut_spec *s = NULL;
        gcut_diag d;
        gcut_status st;
        gcut_array arr;
        double e;
        a = failing_at(&f, k);
        st = gcut_spec_parse(&s, spec, strlen(spec), "oom.gce", &a, &d);
        if (st == GCUT_OK) {
            arr.w = 6; arr.h = 5; arr.d = 1; arr.c = 3; arr.data = I.v;
            st = gcut_spec_bind(s, "im", &arr);
            arr.c = 1; arr.data = S.v;
            if (st == GCUT_OK) st = gcut_spec_bind(s, "seeds", &arr);
            if (st == GCUT_OK) st = gcut_spec_run(s, &e);
            if (st == GCUT_OK) done = 1;
            gcut_spec_free(s);
        }
        CHECK(st == GCUT_OK || st == GCUT_ENOMEM, "allocation %ld failing gives status %d (%s)", k, st, d.msg);
        CHECK(f.live == 0, "allocation %ld failing leaks %lu bytes", k, (unsigned long)f.live);
    }
    CHECK(done, "the OOM loop never succeeded");
    free(I.v); free(S.v);
}

/* The parameters' current values (NaN: computed from the inputs) and the
 * describe listing, as one text. */
static void describe_params(const gcut_spec *s, char *buf, size_t size)
{
    size_t n;
    int i;
    buf[0] = 0;
    gcut_spec_describe(s, buf, size, NULL);
    for (i = 0; i < gcut_spec_param_count(s); i++) {
        const char *name = "";
        double v = 0;
        n = strlen(buf);
        gcut_spec_param_info(s, i, &name, NULL, &v, NULL, NULL, NULL, NULL, NULL);
        if (n + 80 < size) sprintf(buf + n, "%.40s=%.17g\n", name, v);
    }
}

/* Loading every bundled spec with the k-th allocation failing, for every k:
 * the status is GCUT_ENOMEM (never a syntax or usage error made up from the
 * failed allocation: the constant-folding probe used to report it as one),
 * nothing leaks. */
static void test_oom_parse_bundled(void)
{
    static const char *files[] = {
        "energies/stereo-potts.gce", "energies/stereo-kz.gce", "energies/multicam.gce",
        "energies/roy.gce", "energies/roy-calibrated.gce", "energies/restore-binary.gce",
        "energies/restore-linear.gce", "energies/restore-potts.gce", "energies/segment.gce",
        "energies/segment3d.gce"};
    size_t f_i;
    for (f_i = 0; f_i < sizeof files / sizeof files[0]; f_i++) {
        long k;
        int done = 0, bad = 0, leaks = 0;
        char ref[8192];
        gcut_spec *r = NULL;
        if (gcut_spec_parse_file(&r, files[f_i], NULL, NULL) != GCUT_OK) {
            CHECK(0, "cannot load %s (run from the repository root)", files[f_i]);
            continue;
        }
        describe_params(r, ref, sizeof ref);
        gcut_spec_free(r);
        for (k = 0; k < 5000 && !done; k++) {
            fa_t f;
            gcut_allocator a;
            gcut_spec *s = NULL;
            gcut_diag d;
            gcut_status st;
            a = failing_at(&f, k);
            st = gcut_spec_parse_file(&s, files[f_i], &a, &d);
            if (st == GCUT_OK) {
                /* a success must be the same spec as an unhindered load (a failed
                 * allocation inside the constant-folding probe once made a
                 * constant default input-dependent and skipped the label check) */
                char got[8192];
                describe_params(s, got, sizeof got);
                CHECK(strcmp(got, ref) == 0, "%s: allocation %ld failing gives a different spec:\n%s\nvs\n%s",
                      files[f_i], k, got, ref);
                done = 1;
                gcut_spec_free(s);
            }
            if (st != GCUT_OK && st != GCUT_ENOMEM) {
                if (!bad) CHECK(0, "%s: allocation %ld failing gives status %d: %s:%d:%d: %s", files[f_i],
                                k, st, d.source, d.line, d.col, d.msg);
                bad++;
            }
            if (f.live != 0) leaks++;
        }
        CHECK(done && bad == 0 && leaks == 0, "%s: OOM loop (done=%d, %d wrong statuses, %d leaks)",
              files[f_i], done, bad, leaks);
    }
}

/* A 4x3, 4-label spec the reentry and message tests share. */
static const char SMALL_SPEC[] =
    "input im : gray\nparam lam : real = 1\nlabels 0..3\n"
    "data = abs(im - label * 80) * lam\nsmooth = 30 * (a != b)\noutput d = label\n";

/* A progress callback that tries to change the spec it reports on gets
 * GCUT_EMISUSE from every setter and from run/build (the run holds pointers
 * into the costs and the bound images), and the run finishes unaffected. */
typedef struct { gcut_spec *s; const img *I; int calls, refused; } reent;

static int reenter(void *ud, int cycle, int label, double e)
{
    reent *r = (reent *)ud;
    gcut_array a;
    int lab[12] = {0};
    double en;
    (void)cycle; (void)label; (void)e;
    r->calls++;
    a.w = r->I->W; a.h = r->I->H; a.d = 1; a.c = 1; a.data = r->I->v;
    r->refused += gcut_spec_bind(r->s, "im", &a) == GCUT_EMISUSE;
    r->refused += gcut_spec_set_param(r->s, "lam", 2) == GCUT_EMISUSE;
    r->refused += gcut_spec_set_param_str(r->s, "lam", "2") == GCUT_EMISUSE;
    r->refused += gcut_spec_build(r->s) == GCUT_EMISUSE;
    r->refused += gcut_spec_run(r->s, &en) == GCUT_EMISUSE;
    r->refused += gcut_spec_set_labels(r->s, lab, 12) == GCUT_EMISUSE;
    r->refused += gcut_spec_set_run_option(r->s, GCUT_SPEC_RUN_CYCLES, 1) == GCUT_EMISUSE;
    r->refused += gcut_spec_set_progress(r->s, NULL, NULL) == GCUT_EMISUSE;
    return 0;
}

static void test_callback_reentry(void)
{
    gcut_spec *s = parse(SMALL_SPEC);
    img I = mkimg(4, 3, 1);
    reent r;
    double e, e2;
    gcut_status st;
    if (s == NULL) { CHECK(0, "parse"); free(I.v); return; }
    bind(s, "im", &I);
    memset(&r, 0, sizeof r); r.s = s; r.I = &I;
    gcut_spec_set_progress(s, reenter, &r);
    st = gcut_spec_run(s, &e);
    CHECK(st == GCUT_OK && r.calls > 0 && r.refused == 8 * r.calls,
          "changing the spec from its progress callback is refused (st=%d calls=%d refused=%d: %s)",
          st, r.calls, r.refused, gcut_spec_errmsg(s));
    /* afterwards everything is allowed again and gives the same result */
    CHECK(gcut_spec_set_progress(s, NULL, NULL) == GCUT_OK, "set_progress after the run");
    st = gcut_spec_run(s, &e2);
    CHECK(st == GCUT_OK && e2 == e, "re-run after the refused calls (%g vs %g)", e2, e);
    gcut_spec_free(s);
    free(I.v);
}

/* Every failing call leaves a message naming the call and the reason (the
 * read-only calls used to return a status with the previous message). */
static void expect_msg(gcut_spec *s, gcut_status st, gcut_status want, const char *needle, const char *what)
{
    const char *m = gcut_spec_errmsg(s);
    CHECK(st == want && strstr(m, needle) != NULL, "%s: status %d (want %d), message '%s' lacks '%s'",
          what, st, want, m, needle);
}

static void test_error_messages(void)
{
    gcut_spec *s = parse(SMALL_SPEC);
    img I = mkimg(4, 3, 1);
    gcut_array out;
    const float *c;
    const double *w;
    double v;
    int lab[12];
    char buf[8];
    gcut_diag d;
    gcut_spec *none = NULL;
    if (s == NULL) { CHECK(0, "parse"); free(I.v); return; }
    expect_msg(s, gcut_spec_output(s, 0, NULL, &out), GCUT_EMISUSE, "gcut_spec_output: no result", "output before run");
    expect_msg(s, gcut_spec_get_labels(s, lab, 12), GCUT_EMISUSE, "get_labels: no result", "labels before run");
    expect_msg(s, gcut_spec_data_costs(s, &c, NULL, NULL), GCUT_EMISUSE, "data_costs: not built", "costs before build");
    expect_msg(s, gcut_spec_weights(s, &w, NULL, NULL), GCUT_EMISUSE, "weights: not built", "weights before build");
    expect_msg(s, gcut_spec_stat(s, 9999, &v), GCUT_EINVAL, "unknown statistic 9999", "bad stat");
    expect_msg(s, gcut_spec_stat(s, GCUT_SPEC_STAT_ENERGY, NULL), GCUT_EINVAL, "stat: no value", "stat NULL");
    expect_msg(s, gcut_spec_get_run_option(s, 777, &v), GCUT_EINVAL, "unknown run option 777", "bad run option");
    expect_msg(s, gcut_spec_input_info(s, 5, NULL, NULL, NULL, NULL), GCUT_ERANGE, "index 5 is outside [0, 1)", "input_info");
    expect_msg(s, gcut_spec_param_info(s, -1, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL), GCUT_ERANGE,
               "param_info: index -1", "param_info");
    expect_msg(s, gcut_spec_output_info(s, 3, NULL, NULL), GCUT_ERANGE, "output_info: index 3", "output_info");
    expect_msg(s, gcut_spec_describe(s, NULL, 8, NULL), GCUT_EINVAL, "describe: no buffer", "describe");
    bind(s, "im", &I);
    CHECK(gcut_spec_run(s, &v) == GCUT_OK, "run: %s", gcut_spec_errmsg(s));
    expect_msg(s, gcut_spec_get_labels(s, lab, 11), GCUT_EINVAL, "holds 11 labels but the result has 12", "labels size");
    expect_msg(s, gcut_spec_output(s, 0, "nope", &out), GCUT_EINVAL, "no output 'nope'", "output name");
    expect_msg(s, gcut_spec_output(s, 4, NULL, &out), GCUT_ERANGE, "index 4", "output index");
    expect_msg(s, gcut_spec_describe(s, buf, sizeof buf, NULL), GCUT_EOVERFLOW, "the buffer holds 8", "describe short");
    CHECK(strlen(buf) == 7, "describe cuts the listing at the buffer ('%s')", buf);
    gcut_spec_free(s);
    CHECK(gcut_spec_parse(&none, NULL, 5, "x.gce", NULL, &d) == GCUT_EINVAL && strstr(d.msg, "no text") != NULL,
          "parse(NULL, 5): '%s'", d.msg);
    CHECK(gcut_spec_parse_file(&none, NULL, NULL, &d) == GCUT_EINVAL && strstr(d.msg, "no path") != NULL,
          "parse_file(NULL): '%s'", d.msg);
    /* a file that cannot be opened: its path and the system's reason */
    CHECK(gcut_spec_parse_file(&none, "no-such-dir/x.gce", NULL, &d) == GCUT_EIO &&
              strstr(d.msg, "cannot open the spec file 'no-such-dir/x.gce': No such file") != NULL,
          "parse_file(missing): '%s'", d.msg);
    free(I.v);
}

/* Unbinding: a two-input spec bound at one size takes a pair of another size
 * only after gcut_spec_unbind (bind checks each new input against the other's
 * old size); the run then uses the new pair. */
static void test_unbind(void)
{
    const char *spec = "input l : gray\ninput r : gray\nlabels 0..2\n"
                       "data = abs(l - r - label)\nsmooth = a != b\n";
    gcut_spec *s = parse(spec);
    img A = mkimg(4, 3, 1), B = mkimg(4, 3, 1), C = mkimg(6, 2, 1), D = mkimg(6, 2, 1);
    gcut_array out;
    double e;
    if (s == NULL) { CHECK(0, "parse"); return; }
    CHECK(bind(s, "l", &A) == GCUT_OK && bind(s, "r", &B) == GCUT_OK, "bind 4x3");
    CHECK(gcut_spec_run(s, &e) == GCUT_OK, "run 4x3: %s", gcut_spec_errmsg(s));
    CHECK(bind(s, "l", &C) == GCUT_EINVAL, "a 6x2 input next to a 4x3 one is refused");
    expect_msg(s, gcut_spec_unbind(s, "nope"), GCUT_EINVAL, "unknown input 'nope'", "unbind unknown");
    CHECK(gcut_spec_unbind(s, NULL) == GCUT_OK, "unbind all: %s", gcut_spec_errmsg(s));
    CHECK(gcut_spec_output(s, 0, "label", &out) == GCUT_EMISUSE, "results dropped with the inputs");
    CHECK(gcut_spec_run(s, &e) == GCUT_EMISUSE, "run with nothing bound");
    CHECK(bind(s, "l", &C) == GCUT_OK && bind(s, "r", &D) == GCUT_OK, "bind 6x2: %s", gcut_spec_errmsg(s));
    CHECK(gcut_spec_run(s, &e) == GCUT_OK && gcut_spec_output(s, 0, "label", &out) == GCUT_OK &&
              out.w == 6 && out.h == 2, "run 6x2: %s", gcut_spec_errmsg(s));
    CHECK(gcut_spec_unbind(s, "r") == GCUT_OK && gcut_spec_run(s, &e) == GCUT_EMISUSE, "unbind one");
    gcut_spec_free(s);
    free(A.v); free(B.v); free(C.v); free(D.v);
}

int main(int argc, char **argv)
{
    if (argc > 1) rs = (unsigned)atoi(argv[1]);
    printf("test_dsl seed %u\n", rs);
    test_costs();
    test_globals();
    test_errors();
    test_binary_brute();
    test_exact_brute();
    test_callback_reentry();
    test_oom();
    test_oom_parse_bundled();
    test_error_messages();
    test_unbind();
    if (fails) { printf("test_dsl: %d failure(s)\n", fails); return 1; }
    printf("test_dsl: all passed\n");
    return 0;
}
