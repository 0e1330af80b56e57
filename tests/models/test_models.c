/*
 * test_models.c -- scene models of thesis ch. 4 (gcut_models.h) on tiny scenes.
 *
 *  - BT costs of the library == a direct implementation of sec. 4.5.1;
 *  - the default K and lambda == the sec. 4.5.2 heuristics computed from them;
 *  - every alpha-expansion energy of algorithm II (kz2) and algorithm I
 *    (multicam) on random tiny scenes and random valid configurations is
 *    regular and, for EVERY assignment of its binary variables, equal to an
 *    independent evaluation of the thesis energy (4.4 resp. 4.2, hard
 *    constraints = infinity) of the configuration it encodes; its minimum
 *    equals the enumerated minimum;
 *  - runs to convergence: no further alpha-expansion lowers the energy (kz2,
 *    multicam, I+II);
 *  - full runs: uniqueness (kz2) / visibility (multicam) hold on every result,
 *    the reported energy equals the independent evaluation and is not above
 *    the initial one;
 *  - algorithm I+II (energy 4.1): every expansion energy regular, equal for
 *    every assignment to an independent evaluation of energy 4.1 of the
 *    configuration it encodes, its minimum equal to an independent enumeration
 *    of the sec. 4.4 expansion set and not above the current energy; full runs
 *    keep visibility and consistency, report energy 4.1, never increase it;
 *  - random-dot stereograms with planes at disparity 0, 4, 8: >= 99% of the
 *    pixels visible in both views and more than 2 px from a depth edge get
 *    exactly the right disparity (kz2 on two views, multicam on three).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include "model_internal.h"

static int failures = 0;
#define CHECK(c, ...) do { if (!(c)) { failures++; if (failures < 30) { \
    printf("FAIL %s:%d: %s: ", __FILE__, __LINE__, #c); printf(__VA_ARGS__); printf("\n"); } } } while (0)

static unsigned long rs = 12345;
static unsigned long rnd(void) { rs = rs * 6364136223846793005UL + 1442695040888963407UL; return (rs >> 33) & 0x7fffffffUL; }
static int irand(int lo, int hi) { return lo + (int)(rnd() % (unsigned long)(hi - lo + 1)); }

#define BIG HUGE_VAL

/* ---- test-side definitions ------------------------------------------------------- */
typedef struct { int nv, W, H, C, D; unsigned char *img[4]; double off[4]; double step; } scene_def;

static int dI(const scene_def *d, int v, long a, long b)
{
    int c, m = 0;
    for (c = 0; c < d->C; c++) {
        int x = abs((int)d->img[v][a * d->C + c] - (int)d->img[v][b * d->C + c]);
        if (x > m) m = x;
    }
    return m;
}

static int delta(const scene_def *d, int i, int j, int l) { return (int)floor((d->off[j] - d->off[i]) * d->step * l + 0.5); }

static int bt_per_band = 0; /* GCUT_SCENE_BAND_MEAN */

/* BT (sec. 4.5.1): intervals from the 4 neighbours, min of both directions, mean over bands */
static double bt_ref(const scene_def *d, int i, long p, int j, long q, int power, double trunc)
{
    int c, k;
    double sum = 0;
    for (c = 0; c < d->C; c++) {
        double Ip = d->img[i][p * d->C + c], Iq = d->img[j][q * d->C + c], r[2];
        for (k = 0; k < 2; k++) {
            int v = k ? i : j;
            long u = k ? p : q;
            double me = d->img[v][u * d->C + c], lo = me, hi = me, other = k ? Iq : Ip, h;
            int x = (int)(u % d->W), y = (int)(u / d->W), n;
            long nb[4];
            int cnt = 0;
            if (x > 0) nb[cnt++] = u - 1;
            if (x < d->W - 1) nb[cnt++] = u + 1;
            if (y > 0) nb[cnt++] = u - d->W;
            if (y < d->H - 1) nb[cnt++] = u + d->W;
            for (n = 0; n < cnt; n++) {
                h = 0.5 * (me + d->img[v][nb[n] * d->C + c]);
                if (h < lo) lo = h;
                if (h > hi) hi = h;
            }
            r[k] = other > hi ? other - hi : (other < lo ? lo - other : 0);
        }
        if (bt_per_band) {
            double m = r[0] < r[1] ? r[0] : r[1];
            if (m > trunc) m = trunc;
            sum += power == 2 ? m * m : m;
            continue;
        }
        sum += r[0] < r[1] ? r[0] : r[1];
    }
    if (bt_per_band) return sum / d->C;
    sum /= d->C;
    if (sum > trunc) sum = trunc;
    return power == 2 ? sum * sum : sum;
}

/* energy 4.4 of an arbitrary set of active assignments act[p*D+d] */
static double kz2_ref(const gcut_scene *s, const scene_def *d, const unsigned char *act)
{
    long N = (long)d->W * d->H, p;
    int l, x, y, W = d->W;
    double e = 0;
    int *cntL = calloc((size_t)N, sizeof(int)), *cntR = calloc((size_t)N, sizeof(int));
    for (p = 0; p < N; p++)
        for (l = 0; l < d->D; l++) {
            int xq = (int)(p % W) + delta(d, 0, 1, l);
            if (!act[p * d->D + l]) continue;
            if (xq < 0 || xq >= W) { free(cntL); free(cntR); return BIG; }
            cntL[p]++;
            cntR[p - p % W + xq]++;
            e += bt_ref(d, 0, p, 1, p - p % W + xq, 2, 30) - s->K;
        }
    for (p = 0; p < N; p++) if (cntL[p] > 1 || cntR[p] > 1) { free(cntL); free(cntR); return BIG; }
    free(cntL); free(cntR);
    for (y = 0; y < d->H; y++)
        for (x = 0; x < W; x++)
            for (l = 0; l < d->D; l++) {
                int k;
                p = (long)y * W + x;
                for (k = 0; k < 2; k++) {
                    long p2 = k ? p + W : p + 1, q, q2;
                    int xq = x + delta(d, 0, 1, l), xq2;
                    double V;
                    if (k == 0 && x + 1 >= W) continue;
                    if (k == 1 && y + 1 >= d->H) continue;
                    xq2 = (int)(p2 % W) + delta(d, 0, 1, l);
                    if (xq < 0 || xq >= W || xq2 < 0 || xq2 >= W) continue; /* no such interaction */
                    q = p - x + xq; q2 = p2 - p2 % W + xq2;
                    V = (dI(d, 0, p, p2) < s->thresh && dI(d, 1, q, q2) < s->thresh) ? 3 * s->lambda : s->lambda;
                    if (act[p * d->D + l] != act[p2 * d->D + l]) e += V;
                }
            }
    return e;
}

static int n_pairs_ref(const scene_def *d, int mode, int pv[][2])
{
    int i, j, n = 0;
    if (mode == GCUT_PAIRS_ALL) { for (i = 0; i < d->nv; i++) for (j = i + 1; j < d->nv; j++) { pv[n][0] = i; pv[n][1] = j; n++; } }
    else if (mode == GCUT_PAIRS_STAR) { for (j = 1; j < d->nv; j++) { pv[n][0] = 0; pv[n][1] = j; n++; } }
    else for (i = 0; i + 1 < d->nv; i++) { pv[n][0] = i; pv[n][1] = i + 1; n++; }
    return n;
}

/* energy 4.2 of a labeling of all views; BIG on a visibility violation */
static double mc_ref(const gcut_scene *s, const scene_def *d, int mode, const int *lab)
{
    int pv[16][2], np = n_pairs_ref(d, mode, pv), k, v, x, y, W = d->W, l;
    long N = (long)d->W * d->H, p;
    double e = 0;
    for (k = 0; k < np; k++) {
        int i = pv[k][0], j = pv[k][1];
        for (p = 0; p < N; p++)
            for (l = 0; l < d->D; l++) {
                int xq = (int)(p % W) + delta(d, i, j, l);
                long q;
                int fp, fq;
                if (xq < 0 || xq >= W) continue;
                q = p - p % W + xq;
                fp = lab[i * N + p]; fq = lab[j * N + q];
                if ((fp == l && fq < l) || (fq == l && fp < l)) return BIG;
                if (fp == l && fq == l) {
                    double c = bt_ref(d, i, p, j, q, 2, 30) - s->K;
                    if (c < 0) e += c;
                }
            }
    }
    for (v = 0; v < d->nv; v++)
        for (y = 0; y < d->H; y++)
            for (x = 0; x < W; x++) {
                p = (long)y * W + x;
                if (x + 1 < W && lab[v * N + p] != lab[v * N + p + 1])
                    e += dI(d, v, p, p + 1) < s->thresh ? 3 * s->lambda : s->lambda;
                if (y + 1 < d->H && lab[v * N + p] != lab[v * N + p + W])
                    e += dI(d, v, p, p + W) < s->thresh ? 3 * s->lambda : s->lambda;
            }
    return e;
}

static gcut_scene *make_scene(scene_def *d)
{
    gcut_scene *s = NULL;
    const unsigned char *im[4];
    int v;
    for (v = 0; v < d->nv; v++) im[v] = d->img[v];
    if (d->step <= 0) d->step = 1;
    if (gcut_scene_create(&s, d->nv, d->W, d->H, d->C, im, d->off, d->D, NULL) != GCUT_OK) return NULL;
    if (d->step != 1) gcut_scene_set_option(s, GCUT_SCENE_LABEL_STEP, d->step);
    /* the reference implementation below uses min(BT, 30)^2 */
    gcut_scene_set_option(s, GCUT_SCENE_DATA_POWER, 2);
    gcut_scene_set_option(s, GCUT_SCENE_TRUNC, 30);
    return s;
}

static void random_images(scene_def *d, int levels)
{
    int v;
    long k, n = (long)d->W * d->H * d->C;
    for (v = 0; v < d->nv; v++) {
        d->img[v] = malloc((size_t)n);
        for (k = 0; k < n; k++) d->img[v][k] = (unsigned char)(irand(0, levels - 1) * (255 / (levels - 1)));
    }
}
static void free_images(scene_def *d) { int v; for (v = 0; v < d->nv; v++) free(d->img[v]); }

static int close_enough(double a, double b)
{
    if (a == BIG || b == BIG) return a == b;
    return fabs(a - b) <= 1e-4 * (1 + fabs(a)); /* costs are stored as float */
}

/* ---- 1. BT costs ------------------------------------------------------------------ */
static void test_costs(void)
{
    int it;
    for (it = 0; it < 20; it++) {
        scene_def d = {0}; /* step 0 = 1 (make_scene) */
        gcut_scene *s;
        int l;
        long p, N;
        d.nv = 2; d.W = irand(2, 9); d.H = irand(1, 5); d.C = irand(0, 1) ? 3 : 1; d.D = irand(1, 5);
        d.off[0] = 0; d.off[1] = -1;
        random_images(&d, 256);
        s = make_scene(&d);
        CHECK(s != NULL, "create");
        if (!s) { free_images(&d); continue; }
        bt_per_band = it % 2;
        gcut_scene_set_option(s, GCUT_SCENE_BAND_MEAN, bt_per_band);
        CHECK(gcut__scene_costs(s, GCUT_PAIRS_ADJACENT, 30) == GCUT_OK, "costs");
        N = (long)d.W * d.H;
        for (l = 0; l < d.D; l++)
            for (p = 0; p < N; p++) {
                int xq = (int)(p % d.W) - l;
                float c = s->cost[(size_t)l * N + p];
                if (xq < 0) { CHECK(c < 0, "missing partner must be < 0"); continue; }
                CHECK(fabs(c - bt_ref(&d, 0, p, 1, p - l, 2, 30)) < 1e-3, "BT %g vs %g", c,
                      bt_ref(&d, 0, p, 1, p - l, 2, 30));
            }
        gcut_scene_free(s);
        free_images(&d);
    }
    bt_per_band = 0;
}

/* ---- 1b. the parameter heuristics of sec. 4.5.2 ------------------------------------ */
static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* K = mean over the pixels of both views of the first pair of the k-th smallest cost
 * of their interactions (k = labels / 4, at least 3, at most the labels; pixels with
 * fewer than k interactions skipped), lambda = K / 5; costs from bt_ref */
static void test_heuristics(void)
{
    static const double offs[] = {-1, 1, -2, -0.5, 1.5};
    int it;
    for (it = 0; it < 40; it++) {
        scene_def d = {0};
        gcut_scene *s;
        int v, l, k;
        long p, N, cnt = 0;
        double sum = 0, K;
        d.nv = 2; d.W = irand(3, 12); d.H = irand(1, 4); d.C = irand(0, 1) ? 3 : 1;
        d.D = irand(1, 17);
        d.off[0] = 0; d.off[1] = offs[it % 5];
        random_images(&d, 256);
        s = make_scene(&d);
        CHECK(s != NULL, "create");
        if (!s) { free_images(&d); continue; }
        CHECK(gcut__scene_prepare(s, GCUT_PAIRS_ADJACENT, 30, 8) == GCUT_OK, "prepare");
        N = (long)d.W * d.H;
        k = d.D / 4 < 3 ? 3 : d.D / 4;
        if (k > d.D) k = d.D;
        for (v = 0; v < 2; v++)
            for (p = 0; p < N; p++) {
                double c[32];
                int n = 0;
                for (l = 0; l < d.D; l++) {
                    int x = (int)(p % d.W) + (v == 0 ? delta(&d, 0, 1, l) : -delta(&d, 0, 1, l));
                    long q = p - p % d.W + x;
                    if (x < 0 || x >= d.W) continue;
                    c[n++] = v == 0 ? bt_ref(&d, 0, p, 1, q, 2, 30) : bt_ref(&d, 0, q, 1, p, 2, 30);
                }
                if (n < k) continue;
                qsort(c, (size_t)n, sizeof c[0], cmp_double);
                sum += c[k - 1];
                cnt++;
            }
        K = cnt ? sum / (double)cnt : 1.0;
        CHECK(fabs(s->K - K) <= 1e-3 * (1 + K), "D=%d offset %g: K %g, expected %g (%ld pixels)",
              d.D, d.off[1], s->K, K, cnt);
        CHECK(fabs(s->lambda - 0.2 * s->K) <= 1e-9 * (1 + s->K), "lambda %g, K %g", s->lambda, s->K);
        if (d.D <= 2) CHECK(cnt > 0, "D=%d: no pixel used", d.D);
        gcut_scene_free(s);
        free_images(&d);
    }
}

/* ---- 2. kz2 expansion energies ------------------------------------------------------ */
static void test_kz2_moves(int count)
{
    int it;
    long checked = 0, nmoves = 0, ngraph = 0, npruned = 0;
    for (it = 0; it < count; it++) {
        scene_def d = {0}; /* step 0 = 1 (make_scene) */
        gcut_scene *s;
        int *disp, *nw, alpha, x;
        long p, N;
        unsigned char *act, *y;
        d.nv = 2; d.W = irand(2, 4); d.H = irand(1, 2); d.C = irand(0, 1) ? 3 : 1; d.D = irand(1, 3);
        d.off[0] = 0; d.off[1] = -1;
        random_images(&d, irand(2, 4));
        N = (long)d.W * d.H;
        s = make_scene(&d);
        CHECK(s != NULL, "create");
        gcut__scene_costs(s, GCUT_PAIRS_ADJACENT, 30);
        if (irand(0, 1)) gcut_scene_set_option(s, GCUT_SCENE_K, irand(0, 40));
        if (irand(0, 1)) gcut_scene_set_option(s, GCUT_SCENE_LAMBDA, irand(0, 10));
        gcut__scene_params(s, 8.0);
        gcut__scene_sim(s);
        disp = malloc(sizeof(int) * (size_t)N);
        nw = malloc(sizeof(int) * (size_t)N);
        act = malloc((size_t)N * d.D);
        y = malloc(64);
        /* random valid configuration (uniqueness, partner in range) */
        {
            int *used = calloc((size_t)N, sizeof(int));
            for (p = 0; p < N; p++) {
                int dd = irand(-1, d.D - 1), xq = (int)(p % d.W) - dd;
                disp[p] = -1;
                if (dd >= 0 && xq >= 0 && !used[p - dd]) { disp[p] = dd; used[p - dd] = 1; }
            }
            free(used);
        }
        for (alpha = 0; alpha < d.D; alpha++) {
            gcut_index nv;
            long a, best_a = -1;
            double best = BIG, val, ref, ev;
            CHECK(gcut__kz2_build(s, alpha, disp) == GCUT_OK, "build: %s", gcut_scene_errmsg(s));
            nv = gcut_energy_var_count(s->en);
            CHECK(gcut_energy_check(s->en) == GCUT_OK, "kz2 move not regular: %s", gcut_energy_errmsg(s->en));
            if (nv > 16) continue;
            nmoves++;
            for (a = 0; a < (1L << nv); a++) {
                for (x = 0; x < nv; x++) y[x] = (unsigned char)((a >> x) & 1);
                memset(act, 0, (size_t)N * d.D);
                for (p = 0; p < N; p++) {
                    if (disp[p] >= 0 && disp[p] != alpha) act[p * d.D + disp[p]] = (unsigned char)!y[s->v0[p]];
                    if (s->vA[p] >= 0) act[p * d.D + alpha] = y[s->vA[p]];
                }
                ref = kz2_ref(s, &d, act);
                gcut_energy_evaluate(s->en, y, (size_t)nv, &ev);
                CHECK(close_enough(ev, ref), "it=%d alpha=%d a=%ld: move energy %g, thesis energy %g", it, alpha, a, ev, ref);
                if (ref < best) { best = ref; best_a = a; }
                checked++;
            }
            (void)best_a;
            CHECK(gcut_energy_minimize(s->en, 0, &val) == GCUT_OK && close_enough(val, best),
                  "it=%d: move min %g vs enumerated %g", it, val, best);
            /* the directly built graph (pruned <p, alpha>) reaches the same minimum */
            {
                long np = -1;
                CHECK(gcut__kz2_graph_move(s, alpha, disp, nw, &np) == GCUT_OK, "graph move: %s", gcut_scene_errmsg(s));
                memset(act, 0, (size_t)N * d.D);
                for (p = 0; p < N; p++) {
                    CHECK(nw[p] == disp[p] || nw[p] == alpha || nw[p] == -1, "graph move: pixel %ld %d -> %d", p, disp[p], nw[p]);
                    if (nw[p] >= 0) act[p * d.D + nw[p]] = 1;
                }
                ref = kz2_ref(s, &d, act);
                CHECK(close_enough(ref, best), "it=%d alpha=%d: graph move energy %g vs enumerated min %g", it, alpha, ref, best);
                CHECK(close_enough(gcut__kz2_energy(s, nw), ref), "library energy 4.4 %g vs %g", gcut__kz2_energy(s, nw), ref);
                npruned += np;
                ngraph++;
            }
        }
        free(disp); free(act); free(y); free(nw);
        gcut_scene_free(s);
        free_images(&d);
    }
    printf("kz2: %ld expansion energies, %ld assignments equal to energy 4.4; %ld direct graphs at the minimum (%ld <p,alpha> pruned)\n",
           nmoves, checked, ngraph, npruned);
}

/* random valid multicam labeling: start at 0, random feasible single changes */
static void random_labeling(const gcut_scene *s, const scene_def *d, int mode, int *lab)
{
    long NT = (long)d->nv * d->W * d->H, p;
    int t;
    for (p = 0; p < NT; p++) lab[p] = 0;
    for (t = 0; t < 40; t++) {
        long q = irand(0, (int)NT - 1);
        int old = lab[q];
        lab[q] = irand(0, d->D - 1);
        if (mc_ref(s, d, mode, lab) == BIG) lab[q] = old;
    }
}

static void test_mc_moves(int count)
{
    int it;
    long checked = 0, nmoves = 0;
    for (it = 0; it < count; it++) {
        scene_def d = {0}; /* step 0 = 1 (make_scene) */
        gcut_scene *s;
        int *lab, *lx, alpha, x, mode;
        long p, NT;
        unsigned char y[64];
        d.nv = irand(2, 3); d.W = irand(2, 4); d.H = irand(1, 2); d.C = irand(0, 1) ? 3 : 1; d.D = irand(2, 4);
        if (d.nv * d.W * d.H > 14) d.H = 1;
        d.off[0] = 0; d.off[1] = -1; d.off[2] = 1;
        if (irand(0, 1)) { d.off[0] = 1; d.off[1] = 0; d.off[2] = -1; }
        mode = d.nv == 3 ? irand(0, 2) : 0;
        d.step = irand(0, 2) == 0 ? 0.5 : 1; /* half-pixel planes (GCUT_SCENE_LABEL_STEP) */
        random_images(&d, irand(2, 4));
        NT = (long)d.nv * d.W * d.H;
        s = make_scene(&d);
        CHECK(s != NULL, "create");
        gcut__scene_costs(s, mode, 30);
        if (irand(0, 1)) gcut_scene_set_option(s, GCUT_SCENE_K, irand(0, 40));
        if (irand(0, 1)) gcut_scene_set_option(s, GCUT_SCENE_LAMBDA, irand(0, 10));
        gcut__scene_params(s, 5.0);
        gcut__scene_sim(s);
        lab = malloc(sizeof(int) * (size_t)NT);
        lx = malloc(sizeof(int) * (size_t)NT);
        random_labeling(s, &d, mode, lab);
        CHECK(mc_ref(s, &d, mode, lab) != BIG, "start labeling valid");
        CHECK(close_enough(gcut__mc_energy(s, lab), mc_ref(s, &d, mode, lab)), "library energy 4.2 %g vs %g",
              gcut__mc_energy(s, lab), mc_ref(s, &d, mode, lab));
        for (alpha = 0; alpha < d.D; alpha++) {
            gcut_index nv;
            long a;
            double best = BIG, val, ref, ev;
            gcut_status rc = gcut__mc_build(s, alpha, lab);
            CHECK(rc == GCUT_OK, "build: %s", gcut_scene_errmsg(s));
            if (rc != GCUT_OK) continue;
            nv = gcut_energy_var_count(s->en);
            CHECK(gcut_energy_check(s->en) == GCUT_OK, "multicam move not regular: %s", gcut_energy_errmsg(s->en));
            if (nv > 15) continue;
            nmoves++;
            for (a = 0; a < (1L << nv); a++) {
                for (x = 0; x < nv; x++) y[x] = (unsigned char)((a >> x) & 1);
                for (p = 0; p < NT; p++) lx[p] = (s->mv[p] >= 0 && y[s->mv[p]]) ? alpha : lab[p];
                ref = mc_ref(s, &d, mode, lx);
                gcut_energy_evaluate(s->en, y, (size_t)nv, &ev);
                CHECK(close_enough(ev, ref), "it=%d alpha=%d a=%ld: move energy %g, thesis energy %g", it, alpha, a, ev, ref);
                if (ref < best) best = ref;
                checked++;
            }
            CHECK(gcut_energy_minimize(s->en, 0, &val) == GCUT_OK && close_enough(val, best),
                  "it=%d: move min %g vs enumerated %g", it, val, best);
        }
        free(lab); free(lx);
        gcut_scene_free(s);
        free_images(&d);
    }
    printf("multicam: %ld expansion energies, %ld assignments equal to energy 4.2\n", nmoves, checked);
}

/* ---- algorithm I+II (energy 4.1, both smoothness terms) ------------------------------- */
/* G[(k*D + l)*N + p]: the interaction of pixel p of view pv[k][0] at label l is
 * active.  Energy 4.1 minus the constant K * #interactions; BIG on a visibility
 * or consistency violation. */
static double m12_ref(const gcut_scene *s, const scene_def *d, int mode, const int *lab, const unsigned char *G)
{
    int pv[16][2], np = n_pairs_ref(d, mode, pv), k, v, x, y, W = d->W, l, m;
    long N = (long)d->W * d->H, p;
    double e = 0, l1 = s->lambda / 2, l2 = s->lambda / 2;
    for (k = 0; k < np; k++) {
        int i = pv[k][0], j = pv[k][1];
        for (l = 0; l < d->D; l++)
            for (p = 0; p < N; p++) {
                int xq = (int)(p % W) + delta(d, i, j, l), fp, fq;
                long q;
                if (xq < 0 || xq >= W) { if (G[((long)k * d->D + l) * N + p]) return BIG; continue; }
                q = p - p % W + xq;
                fp = lab[i * N + p]; fq = lab[j * N + q];
                if ((fp == l && fq < l) || (fq == l && fp < l)) return BIG;           /* visibility */
                if (G[((long)k * d->D + l) * N + p]) {
                    if (fp != l || fq != l) return BIG;                                 /* consistency */
                    e += bt_ref(d, i, p, j, q, 2, 30) - s->K;                           /* D(1) - D(0) */
                }
                /* smoothness on g: right and lower neighbour interactions */
                for (m = 0; m < 2; m++) {
                    long p2 = m ? p + W : p + 1, q2 = m ? q + W : q + 1;
                    int a, b;
                    if (m == 0 && (p % W + 1 >= W || xq + 1 >= W)) continue;
                    if (m == 1 && p / W + 1 >= d->H) continue;
                    if (G[((long)k * d->D + l) * N + p] == G[((long)k * d->D + l) * N + p2]) continue;
                    a = dI(d, i, p, p2); b = dI(d, j, q, q2);
                    e += (a > b ? a : b) < 8 ? 3 * l2 : l2;
                }
            }
    }
    for (v = 0; v < d->nv; v++)
        for (y = 0; y < d->H; y++)
            for (x = 0; x < W; x++) {
                p = (long)y * W + x;
                if (x + 1 < W && lab[v * N + p] != lab[v * N + p + 1])
                    e += dI(d, v, p, p + 1) < s->thresh ? 3 * l1 : l1;
                if (y + 1 < d->H && lab[v * N + p] != lab[v * N + p + W])
                    e += dI(d, v, p, p + W) < s->thresh ? 3 * l1 : l1;
            }
    return e;
}

/* per-pixel act table of the library (k*N + p, at f(p)) -> full table G */
static void act_to_G(const scene_def *d, int np, const int *pv0, const int *lab, const unsigned char *act, unsigned char *G)
{
    long N = (long)d->W * d->H, p;
    int k;
    memset(G, 0, (size_t)np * d->D * N);
    for (k = 0; k < np; k++)
        for (p = 0; p < N; p++)
            if (act[k * N + p]) G[((long)k * d->D + lab[pv0[k] * N + p]) * N + p] = 1;
}

static void test_m12_moves(int count)
{
    int it;
    long checked = 0, nmoves = 0, nenum = 0;
    for (it = 0; it < count; it++) {
        scene_def d = {0};
        gcut_scene *s;
        int *lab, *lx, alpha, x, mode, pv[16][2], pv0[16], np, k;
        long p, N, NT, NA, NG;
        unsigned char val[64], *act, *ax, *G, *Gx;
        d.nv = irand(2, 3); d.W = irand(2, 4); d.H = irand(1, 2); d.C = irand(0, 1) ? 3 : 1; d.D = irand(2, 3);
        if (d.nv * d.W * d.H > 12) d.H = 1;
        d.off[0] = 0; d.off[1] = -1; d.off[2] = 1;
        if (irand(0, 1)) { d.off[0] = 1; d.off[1] = 0; d.off[2] = -1; }
        mode = d.nv == 3 ? irand(0, 2) : 0;
        d.step = irand(0, 2) == 0 ? 0.5 : 1;
        random_images(&d, irand(2, 4));
        N = (long)d.W * d.H; NT = (long)d.nv * N;
        np = n_pairs_ref(&d, mode, pv);
        for (k = 0; k < np; k++) pv0[k] = pv[k][0];
        NA = np * N; NG = NA * d.D;
        s = make_scene(&d);
        CHECK(s != NULL, "create");
        gcut__scene_costs(s, mode, 30);
        CHECK(s->npairs == np, "pairs");
        if (irand(0, 1)) gcut_scene_set_option(s, GCUT_SCENE_K, irand(0, 40));
        /* large lambda too: smoothness-dominated moves (where the pruning of
         * interactions at alpha matters) */
        if (irand(0, 1)) gcut_scene_set_option(s, GCUT_SCENE_LAMBDA, irand(0, 2) ? irand(0, 20) : irand(20, 400));
        gcut__scene_params(s, 5.0);
        gcut__scene_sim(s);
        lab = malloc(sizeof(int) * (size_t)NT); lx = malloc(sizeof(int) * (size_t)NT);
        act = calloc((size_t)NA, 1); ax = calloc((size_t)NA, 1);
        G = calloc((size_t)NG, 1); Gx = calloc((size_t)NG, 1);
        random_labeling(s, &d, mode, lab);
        /* random consistent active interactions */
        for (k = 0; k < np; k++)
            for (p = 0; p < N; p++) {
                int l = lab[pv[k][0] * N + p], xq = (int)(p % d.W) + delta(&d, pv[k][0], pv[k][1], l);
                if (xq >= 0 && xq < d.W && lab[pv[k][1] * N + p - p % d.W + xq] == l && irand(0, 1)) act[k * N + p] = 1;
            }
        act_to_G(&d, np, pv0, lab, act, G);
        CHECK(m12_ref(s, &d, mode, lab, G) != BIG, "start configuration valid");
        CHECK(close_enough(gcut__m12_energy(s, lab, act), m12_ref(s, &d, mode, lab, G)),
              "it=%d library energy 4.1 %g vs %g", it, gcut__m12_energy(s, lab, act), m12_ref(s, &d, mode, lab, G));
        for (alpha = 0; alpha < d.D; alpha++) {
            gcut_index nv;
            long a, fv[64], nfv = 0, gv[64], ngv = 0;
            double best = BIG, best2 = BIG, vmin, ref, ev, e0 = m12_ref(s, &d, mode, lab, G);
            gcut_status rc = gcut__m12_build(s, alpha, lab, act);
            CHECK(rc == GCUT_OK, "m12 build: %s", gcut_scene_errmsg(s));
            if (rc != GCUT_OK) continue;
            nv = gcut_energy_var_count(s->en);
            CHECK(gcut_energy_check(s->en) == GCUT_OK, "I+II move not regular: %s", gcut_energy_errmsg(s->en));
            if (nv > 16) continue;
            nmoves++;
            /* every assignment of the move's variables = energy 4.1 of the configuration it encodes */
            for (a = 0; a < (1L << nv); a++) {
                for (x = 0; x < nv; x++) val[x] = (unsigned char)((a >> x) & 1);
                /* the configuration of sec. 4.4: f from x, g = 1 - y on I^0, y on I^alpha */
                for (p = 0; p < NT; p++) lx[p] = (s->mv[p] >= 0 && val[s->mv[p]]) ? alpha : lab[p];
                memset(Gx, 0, (size_t)NG);
                for (k = 0; k < np; k++)
                    for (p = 0; p < N; p++) {
                        gcut_index v0 = s->m12_y0[k * N + p], vA = s->m12_yA[k * N + p];
                        if (v0 >= 0) Gx[((long)k * d.D + lab[pv[k][0] * N + p]) * N + p] = (unsigned char)!val[v0];
                        if (vA >= 0) Gx[((long)k * d.D + alpha) * N + p] = val[vA];
                        CHECK(v0 >= 0 || !act[k * N + p] || lab[pv[k][0] * N + p] == alpha, "active interaction without variable");
                    }
                ref = m12_ref(s, &d, mode, lx, Gx);
                gcut_energy_evaluate(s->en, val, (size_t)nv, &ev);
                CHECK(close_enough(ev, ref), "it=%d alpha=%d a=%ld: I+II move energy %g, energy 4.1 %g", it, alpha, a, ev, ref);
                if (ref != BIG) {   /* the library's decoding gives the same configuration */
                    unsigned char *G2 = malloc((size_t)NG);
                    gcut__m12_decode(s, alpha, lab, act, val, lx, ax);
                    act_to_G(&d, np, pv0, lx, ax, G2);
                    CHECK(memcmp(G2, Gx, (size_t)NG) == 0, "it=%d alpha=%d a=%ld: decode", it, alpha, a);
                    free(G2);
                }
                if (ref < best) best = ref;
                checked++;
            }
            /* independent enumeration of the alpha-expansion (sec. 4.4): f'(p) in {f(p), alpha};
             * g'(i) free for active i and for every i at alpha, else 0 */
            for (p = 0; p < NT; p++) if (lab[p] != alpha) fv[nfv++] = p;
            for (a = 0; a < NG; a++) if (G[a] || (a / N) % d.D == alpha) {
                long kk = a / N / d.D, pp = a % N;
                int xq = (int)(pp % d.W) + delta(&d, pv[kk][0], pv[kk][1], alpha);
                if (!G[a] && (xq < 0 || xq >= d.W)) continue;   /* no such interaction */
                if (ngv < 64) gv[ngv++] = a;
            }
            if (nfv + ngv <= 18) {
                nenum++;
                for (a = 0; a < (1L << (nfv + ngv)); a++) {
                    memcpy(lx, lab, sizeof(int) * (size_t)NT);
                    memset(Gx, 0, (size_t)NG);
                    for (x = 0; x < nfv; x++) if ((a >> x) & 1) lx[fv[x]] = alpha;
                    for (x = 0; x < ngv; x++) if ((a >> (nfv + x)) & 1) Gx[gv[x]] = 1;
                    ref = m12_ref(s, &d, mode, lx, Gx);
                    if (ref < best2) best2 = ref;
                }
                CHECK(close_enough(best, best2), "it=%d alpha=%d: move space min %g vs enumerated expansion %g", it, alpha, best, best2);
            }
            CHECK(gcut_energy_minimize(s->en, 0, &vmin) == GCUT_OK && close_enough(vmin, best),
                  "it=%d: I+II move min %g vs enumerated %g", it, vmin, best);
            CHECK(vmin <= e0 + 1e-9 * (1 + fabs(e0)), "it=%d: move min %g above the current energy %g", it, vmin, e0);
        }
        free(lab); free(lx); free(act); free(ax); free(G); free(Gx);
        gcut_scene_free(s);
        free_images(&d);
    }
    printf("multicam I+II: %ld expansion energies, %ld assignments equal to energy 4.1, %ld moves enumerated independently\n",
           nmoves, checked, nenum);
}

/* full I+II runs: hard constraints, reported energy = energy 4.1, never above the start,
 * and the energy after each cycle count is not above the one with fewer cycles */
static void test_m12_runs(int count)
{
    int it;
    for (it = 0; it < count; it++) {
        scene_def d = {0};
        gcut_scene *s;
        long N, NT, NA;
        int *lab, mode, np, pv[16][2], pv0[16], k, cyc;
        unsigned char *act, *G;
        double e, prev = 0;
        d.nv = irand(2, 3); d.W = irand(3, 10); d.H = irand(1, 5); d.C = 3; d.D = irand(2, 5);
        d.off[0] = 0; d.off[1] = -1; d.off[2] = -2;
        random_images(&d, irand(2, 8));
        N = (long)d.W * d.H; NT = N * d.nv;
        mode = irand(0, 2);
        np = n_pairs_ref(&d, mode, pv);
        for (k = 0; k < np; k++) pv0[k] = pv[k][0];
        NA = np * N;
        s = make_scene(&d);
        gcut_scene_set_option(s, GCUT_SCENE_PAIRS, mode);
        gcut_scene_set_option(s, GCUT_SCENE_SEED, irand(0, 5));
        lab = malloc(sizeof(int) * (size_t)NT);
        act = malloc((size_t)NA);
        G = malloc((size_t)NA * d.D);
        for (cyc = 1; cyc <= 3; cyc++) {
            double r;
            gcut_scene_set_option(s, GCUT_SCENE_CYCLES, cyc);
            CHECK(gcut_scene_multicam12(s, lab, act, &e) == GCUT_OK, "I+II run: %s", gcut_scene_errmsg(s));
            act_to_G(&d, np, pv0, lab, act, G);
            r = m12_ref(s, &d, mode, lab, G);
            CHECK(r != BIG, "it=%d I+II result violates visibility or consistency", it);
            CHECK(gcut__mc_violations(s, lab) == 0, "violations");
            CHECK(close_enough(r, e), "it=%d I+II energy %g vs energy 4.1 %g", it, e, r);
            CHECK(e <= prev + 1e-9 * (1 + fabs(prev)), "it=%d: %d cycles energy %g above %g", it, cyc, e, prev);
            prev = e;
        }
        /* the algorithm option dispatches to the same run */
        gcut_scene_set_option(s, GCUT_SCENE_ALGORITHM, 12);
        CHECK(gcut_scene_multicam(s, lab, &e) == GCUT_OK && close_enough(e, prev), "ALGORITHM=12 %g vs %g", e, prev);
        free(lab); free(act); free(G);
        gcut_scene_free(s);
        free_images(&d);
    }
}

/* ---- 3. full runs: constraints hold ---------------------------------------------------- */
static void test_runs(int count)
{
    int it;
    for (it = 0; it < count; it++) {
        scene_def d = {0}; /* step 0 = 1 (make_scene) */
        gcut_scene *s;
        long p, N, NT;
        int *disp, *lab, mode;
        unsigned char *occ, *act;
        double e;
        d.nv = irand(2, 3); d.W = irand(3, 12); d.H = irand(1, 6); d.C = 3; d.D = irand(2, 6);
        d.off[0] = 0; d.off[1] = -1; d.off[2] = -2;
        random_images(&d, irand(2, 8));
        N = (long)d.W * d.H; NT = N * d.nv;
        s = make_scene(&d);
        mode = irand(0, 2);
        gcut_scene_set_option(s, GCUT_SCENE_PAIRS, mode);
        gcut_scene_set_option(s, GCUT_SCENE_CYCLES, irand(0, 3));
        gcut_scene_set_option(s, GCUT_SCENE_SEED, irand(0, 5));
        disp = malloc(sizeof(int) * (size_t)N);
        occ = malloc((size_t)N);
        act = calloc((size_t)N * d.D, 1);
        lab = malloc(sizeof(int) * (size_t)NT);
        if (d.nv == 2) {
            gcut_scene_set_option(s, GCUT_SCENE_MOVE_API, irand(0, 1));
            CHECK(gcut_scene_kz2(s, disp, occ, &e) == GCUT_OK, "kz2 run: %s", gcut_scene_errmsg(s));
            for (p = 0; p < N; p++) {
                CHECK((disp[p] < 0) == (occ[p] != 0), "occlusion flag");
                if (disp[p] >= 0) act[p * d.D + disp[p]] = 1;
            }
            CHECK(kz2_ref(s, &d, act) != BIG, "kz2 result violates uniqueness");
            CHECK(close_enough(kz2_ref(s, &d, act), e), "kz2 energy %g vs %g", e, kz2_ref(s, &d, act));
            CHECK(e <= 0, "kz2 energy above the all-occluded start");
        }
        CHECK(gcut_scene_multicam(s, lab, &e) == GCUT_OK, "multicam run: %s", gcut_scene_errmsg(s));
        {
            double r = mc_ref(s, &d, mode, lab), r0;
            int *z = calloc((size_t)NT, sizeof(int));
            r0 = mc_ref(s, &d, mode, z);
            CHECK(r != BIG, "multicam result violates visibility");
            CHECK(gcut__mc_violations(s, lab) == 0, "violations");
            CHECK(close_enough(r, e), "multicam energy %g vs %g", e, r);
            CHECK(r <= r0 + 1e-9, "multicam energy above start");
            free(z);
        }
        free(disp); free(occ); free(act); free(lab);
        gcut_scene_free(s);
        free_images(&d);
    }
}

/* ---- 3b. runs to convergence are local minima of the expansion -------------------------
 * After a run with GCUT_SCENE_CYCLES = 0 (until no move changes anything), no
 * alpha-expansion lowers the energy: the moves the runs skip ("nothing changed
 * since this alpha's last expansion") were indeed useless.  kz2, multicam and
 * I+II, random scenes, offsets of either sign, random lambda. */
static void test_convergence(int count)
{
    int it, alpha;
    long runs = 0;
    for (it = 0; it < count; it++) {
        scene_def d = {0};
        gcut_scene *s;
        long p, N, NT;
        int *lab, *nw;
        unsigned char *act;
        double E, En, val;
        d.nv = irand(2, 3); d.W = irand(3, 10); d.H = irand(1, 4); d.C = irand(0, 1) ? 3 : 1;
        d.D = irand(2, 7);
        d.off[0] = 0;
        d.off[1] = irand(0, 1) ? 1 : -1;
        d.off[2] = 2 * d.off[1];
        random_images(&d, irand(2, 7));
        N = (long)d.W * d.H; NT = N * d.nv;
        s = make_scene(&d);
        CHECK(s != NULL, "create");
        if (!s) { free_images(&d); continue; }
        gcut_scene_set_option(s, GCUT_SCENE_CYCLES, 0);
        gcut_scene_set_option(s, GCUT_SCENE_SEED, irand(0, 4));
        if (irand(0, 1)) gcut_scene_set_option(s, GCUT_SCENE_LAMBDA, irand(0, 50));
        lab = malloc(sizeof(int) * (size_t)NT);
        nw = malloc(sizeof(int) * (size_t)NT);
        act = malloc((size_t)NT * 3);
        if (d.nv == 2) {
            CHECK(gcut_scene_kz2(s, lab, NULL, &E) == GCUT_OK, "kz2: %s", gcut_scene_errmsg(s));
            runs++;
            for (alpha = 0; alpha < d.D; alpha++) {
                long np;
                CHECK(gcut__kz2_graph_move(s, alpha, lab, nw, &np) == GCUT_OK, "kz2 move");
                En = gcut__kz2_energy(s, nw);
                CHECK(!(En < E - 1e-6 * (1 + fabs(E))),
                      "kz2 it %d: converged at %g, expansion on %d gives %g", it, E, alpha, En);
            }
        }
        CHECK(gcut_scene_multicam(s, lab, &E) == GCUT_OK, "multicam: %s", gcut_scene_errmsg(s));
        runs++;
        for (alpha = 0; alpha < d.D; alpha++) {
            CHECK(gcut__mc_build(s, alpha, lab) == GCUT_OK &&
                      gcut_energy_minimize(s->en, 0, &val) == GCUT_OK, "multicam move");
            for (p = 0; p < NT; p++)
                nw[p] = (s->mv[p] >= 0 && gcut_energy_value(s->en, s->mv[p]) == 1) ? alpha : lab[p];
            En = gcut__mc_energy(s, nw);
            CHECK(!(En < E - 1e-6 * (1 + fabs(E))),
                  "multicam it %d: converged at %g, expansion on %d gives %g", it, E, alpha, En);
        }
        CHECK(gcut_scene_multicam12(s, lab, act, &E) == GCUT_OK, "I+II: %s", gcut_scene_errmsg(s));
        runs++;
        for (alpha = 0; alpha < d.D; alpha++) {
            CHECK(gcut__m12_build(s, alpha, lab, act) == GCUT_OK &&
                      gcut_energy_minimize(s->en, 0, &val) == GCUT_OK, "I+II move");
            CHECK(!(val < E - 1e-6 * (1 + fabs(E))),
                  "I+II it %d: converged at %g, expansion on %d gives %g", it, E, alpha, val);
        }
        free(lab); free(nw); free(act);
        gcut_scene_free(s);
        free_images(&d);
    }
    printf("runs to convergence: %ld, none improvable by one more expansion\n", runs);
}

/* ---- 4. random-dot stereograms ------------------------------------------------------- */
/* reference view 0 with planes at 0 (background), 4 and 8; view k at offset off[k] */
static void rds(scene_def *d, int *truth, unsigned char *vis)
{
    int W = d->W, H = d->H, x, y, v, c;
    long N = (long)W * H, p;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            int t = 0;
            if (x >= W / 5 && x < 4 * W / 5 && y >= H / 6 && y < 5 * H / 6) t = 4;
            if (x >= 2 * W / 5 && x < 3 * W / 5 && y >= H / 3 && y < 2 * H / 3) t = 8;
            truth[(long)y * W + x] = t;
        }
    d->img[0] = malloc((size_t)N * d->C);
    for (p = 0; p < N * d->C; p++) d->img[0][p] = (unsigned char)irand(0, 255);
    for (p = 0; p < N; p++) vis[p] = 1;
    for (v = 1; v < d->nv; v++) {
        int *zb = malloc(sizeof(int) * (size_t)N);
        long *src = malloc(sizeof(long) * (size_t)N);
        unsigned char *seen = calloc((size_t)N, 1);
        d->img[v] = malloc((size_t)N * d->C);
        for (p = 0; p < N; p++) { zb[p] = -1; src[p] = -1; }
        for (p = 0; p < N; p++) {
            int xq = (int)(p % W) + (int)floor(d->off[v] * truth[p] + 0.5);
            long q;
            if (xq < 0 || xq >= W) continue;
            q = p - p % W + xq;
            if (truth[p] > zb[q]) { zb[q] = truth[p]; src[q] = p; }
        }
        for (p = 0; p < N; p++) {
            for (c = 0; c < d->C; c++)
                d->img[v][p * d->C + c] = src[p] >= 0 ? d->img[0][src[p] * d->C + c] : (unsigned char)irand(0, 255);
            if (src[p] >= 0) seen[src[p]] = 1;
        }
        for (p = 0; p < N; p++) if (!seen[p]) vis[p] = 0; /* must be visible in every view */
        free(zb); free(src); free(seen);
    }
}

static double rds_score(const scene_def *d, const int *truth, const unsigned char *vis, const int *disp, long *counted)
{
    int W = d->W, H = d->H, x, y, a, b;
    long good = 0, n = 0;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            long p = (long)y * W + x;
            int edge = 0;
            if (!vis[p]) continue;
            for (b = -2; b <= 2 && !edge; b++)
                for (a = -2; a <= 2; a++) {
                    int xx = x + a, yy = y + b;
                    if (xx < 0 || yy < 0 || xx >= W || yy >= H) continue;
                    if (truth[(long)yy * W + xx] != truth[p]) { edge = 1; break; }
                }
            if (edge) continue;
            n++;
            if (disp[p] == truth[p]) good++;
        }
    *counted = n;
    return n ? 100.0 * good / n : 0;
}

static void test_rds(void)
{
    scene_def d = {0};
    gcut_scene *s;
    int *truth, *disp, *lab;
    unsigned char *vis;
    long N, n;
    double e, sc;
    /* two views, kz2 */
    d.nv = 2; d.W = 96; d.H = 64; d.C = 3; d.D = 12; d.off[0] = 0; d.off[1] = -1;
    N = (long)d.W * d.H;
    truth = malloc(sizeof(int) * (size_t)N); disp = malloc(sizeof(int) * (size_t)N); vis = malloc((size_t)N);
    rds(&d, truth, vis);
    s = make_scene(&d);
    CHECK(gcut_scene_kz2(s, disp, NULL, &e) == GCUT_OK, "kz2 rds: %s", gcut_scene_errmsg(s));
    sc = rds_score(&d, truth, vis, disp, &n);
    printf("random-dot stereogram, kz2: %.2f%% of %ld pixels exact\n", sc, n);
    CHECK(sc >= 99.0, "kz2 rds %.2f%% < 99%%", sc);
    gcut_scene_free(s);
    free_images(&d);
    /* three views, multicam (reference = view 0 in the middle) */
    d.nv = 3; d.off[0] = 0; d.off[1] = -1; d.off[2] = 1;
    rds(&d, truth, vis);
    s = make_scene(&d);
    lab = malloc(sizeof(int) * (size_t)N * 3);
    gcut_scene_set_option(s, GCUT_SCENE_PAIRS, GCUT_PAIRS_STAR);
    CHECK(gcut_scene_multicam(s, lab, &e) == GCUT_OK, "multicam rds: %s", gcut_scene_errmsg(s));
    CHECK(gcut__mc_violations(s, lab) == 0, "multicam rds visibility");
    sc = rds_score(&d, truth, vis, lab, &n);
    printf("random-dot stereogram, multicam (3 views): %.2f%% of %ld pixels exact\n", sc, n);
    CHECK(sc >= 99.0, "multicam rds %.2f%% < 99%%", sc);
    gcut_scene_free(s);
    free_images(&d);
    free(truth); free(disp); free(vis); free(lab);
}

static void test_bad(void)
{
    gcut_scene *s = NULL;
    unsigned char img[12] = {0};
    const unsigned char *im[2];
    double off[2] = {0, -1}, nan = 0.0;
    int disp[4];
    nan /= nan;
    im[0] = img; im[1] = img;
    CHECK(gcut_scene_create(NULL, 2, 2, 2, 3, im, off, 2, NULL) == GCUT_EINVAL, "NULL out");
    CHECK(gcut_scene_create(&s, 1, 2, 2, 3, im, off, 2, NULL) == GCUT_EINVAL, "1 view");
    CHECK(gcut_scene_create(&s, 2, 0, 2, 3, im, off, 2, NULL) == GCUT_EINVAL, "width 0");
    CHECK(gcut_scene_create(&s, 2, 2, 2, 2, im, off, 2, NULL) == GCUT_EINVAL, "2 channels");
    CHECK(gcut_scene_create(&s, 2, 2, 2, 3, im, off, 0, NULL) == GCUT_EINVAL, "0 labels");
    off[1] = nan;
    CHECK(gcut_scene_create(&s, 2, 2, 2, 3, im, off, 2, NULL) == GCUT_EINVAL, "NaN offset");
    off[1] = -1;
    CHECK(gcut_scene_create(&s, 2, 100000, 100000, 3, im, off, 4000, NULL) == GCUT_EOVERFLOW, "huge");
    CHECK(gcut_scene_create(&s, 2, 2, 2, 3, im, off, 2, NULL) == GCUT_OK, "create");
    CHECK(gcut_scene_set_option(s, 999, 1) == GCUT_EINVAL, "option");
    CHECK(gcut_scene_set_option(s, GCUT_SCENE_K, nan) == GCUT_EINVAL, "NaN option");
    CHECK(gcut_scene_set_option(s, GCUT_SCENE_DATA_POWER, 3) == GCUT_EINVAL, "power");
    CHECK(gcut_scene_set_option(s, GCUT_SCENE_PAIRS, 7) == GCUT_EINVAL, "pairs");
    CHECK(gcut_scene_kz2(s, NULL, NULL, NULL) == GCUT_EINVAL, "NULL disp");
    CHECK(gcut_scene_kz2(s, disp, NULL, NULL) == GCUT_OK, "kz2 on flat: %s", gcut_scene_errmsg(s));
    gcut_scene_free(s);
    gcut_scene_free(NULL);
    CHECK(strlen(gcut_scene_errmsg(NULL)) > 0, "errmsg NULL");
}

/* Allocation failure: the k-th allocation of create + a kz2 run fails, for
 * every k: the status is "out of memory" (or the run completes), nothing leaks,
 * and the scene frees cleanly.  A failure inside gcut_scene_create once freed
 * image slots that were never set (found by an adversarial API review). */
static long oom_left, oom_live;
static void *oom_alloc(void *ud, size_t n)
{
    void *p;
    (void)ud;
    if (oom_left-- == 0) return NULL;
    p = malloc(n ? n : 1);
    if (p) oom_live++;
    return p;
}
static void *oom_realloc(void *ud, void *p, size_t o, size_t n)
{
    void *q;
    (void)ud; (void)o;
    if (oom_left-- == 0) return NULL;
    q = realloc(p, n ? n : 1);
    if (q && !p) oom_live++;
    return q;
}
static void oom_free(void *ud, void *p, size_t n)
{
    (void)ud; (void)n;
    if (p) { oom_live--; free(p); }
}

static void test_scene_oom(void)
{
    gcut_allocator al;
    unsigned char img[2][4 * 3 * 3];
    const unsigned char *im[2];
    double off[2] = {0, -1};
    int disp[12], k, done = 0, oom = 0, i;
    al.alloc = oom_alloc; al.realloc = oom_realloc; al.free = oom_free; al.ud = NULL;
    for (i = 0; i < 36; i++) { img[0][i] = (unsigned char)(i * 37 % 251); img[1][i] = (unsigned char)(i * 53 % 241); }
    im[0] = img[0]; im[1] = img[1];
    for (k = 0; k < 400 && !done; k++) {
        gcut_scene *s = NULL;
        gcut_status st;
        oom_left = k;
        oom_live = 0;
        st = gcut_scene_create(&s, 2, 4, 3, 3, im, off, 3, &al);
        if (st == GCUT_OK) {
            st = gcut_scene_kz2(s, disp, NULL, NULL);
            CHECK(st == GCUT_OK || st == GCUT_ENOMEM, "oom k=%d: kz2 status %d (%s)", k, (int)st,
                  gcut_scene_errmsg(s));
            if (st == GCUT_OK) done = 1;
            else oom++;
            gcut_scene_free(s);
        } else {
            CHECK(st == GCUT_ENOMEM && s == NULL, "oom k=%d: create status %d", k, (int)st);
            oom++;
        }
        CHECK(oom_live == 0, "oom k=%d: %ld blocks leaked", k, oom_live);
    }
    CHECK(done && oom > 5, "oom loop: %d failures, completed %d", oom, done);
}

/* Progress and cancel of the scene runs: the callback sees every move with a
 * non-increasing energy; the scene refuses changes from inside it; returning
 * non-zero at the k-th call stops the run with GCUT_ECANCELLED and the best
 * labeling so far (its energy is the one last reported, checked against the
 * brute-force evaluation of the thesis' energy). */
typedef struct { gcut_scene *s; int calls, cancel_at, refused, bad_order; double last; } prog_t;
static int scene_progress(void *ud, int cycle, int label, double energy)
{
    prog_t *P = (prog_t *)ud;
    int lab[4];
    (void)cycle; (void)label;
    if (P->calls > 0 && energy > P->last + 1e-9 * (1 + fabs(P->last))) P->bad_order++;
    P->last = energy;
    P->calls++;
    P->refused += gcut_scene_set_option(P->s, GCUT_SCENE_K, 3) == GCUT_EMISUSE;
    P->refused += gcut_scene_set_progress(P->s, NULL, NULL) == GCUT_EMISUSE;
    P->refused += gcut_scene_kz2(P->s, lab, NULL, NULL) == GCUT_EMISUSE;
    P->refused += gcut_scene_multicam(P->s, lab, NULL) == GCUT_EMISUSE;
    return P->cancel_at > 0 && P->calls >= P->cancel_at;
}

static void test_scene_progress(void)
{
    int it;
    for (it = 0; it < 40; it++) {
        scene_def d = {0};
        gcut_scene *s;
        prog_t P;
        long p, N;
        int *disp, *lab, full_calls, k;
        unsigned char *occ, *act, *a12;
        double e;
        gcut_status st;
        d.nv = 2 + it % 2; d.W = irand(6, 12); d.H = irand(2, 5); d.C = 3; d.D = irand(3, 6);
        d.off[0] = 0; d.off[1] = -1; d.off[2] = -2;
        random_images(&d, irand(3, 8));
        N = (long)d.W * d.H;
        s = make_scene(&d);
        gcut_scene_set_option(s, GCUT_SCENE_CYCLES, 3);
        disp = malloc(sizeof(int) * (size_t)N * 3);
        lab = disp;
        occ = malloc((size_t)N);
        act = calloc((size_t)N * d.D, 1);
        a12 = malloc((size_t)N * 3);
        for (k = 0; k < 2; k++) {
            memset(&P, 0, sizeof P);
            P.s = s;
            CHECK(gcut_scene_set_progress(s, scene_progress, &P) == GCUT_OK, "set_progress");
            st = d.nv == 2 ? gcut_scene_kz2(s, disp, occ, &e)
                 : k == 0  ? gcut_scene_multicam(s, lab, &e) : gcut_scene_multicam12(s, lab, a12, &e);
            CHECK(st == GCUT_OK && P.calls > 0 && P.bad_order == 0 && P.refused == 4 * P.calls && e == P.last,
                  "it %d: progress run: st %d calls %d bad order %d refused %d/%d, E %g vs last %g (%s)", it, st,
                  P.calls, P.bad_order, P.refused, 4 * P.calls, e, P.last, gcut_scene_errmsg(s));
            full_calls = P.calls;
            if (full_calls < 2) break;
            memset(&P, 0, sizeof P);
            P.s = s;
            P.cancel_at = irand(1, full_calls - 1);
            st = d.nv == 2 ? gcut_scene_kz2(s, disp, occ, &e)
                 : k == 0  ? gcut_scene_multicam(s, lab, &e) : gcut_scene_multicam12(s, lab, a12, &e);
            CHECK(st == GCUT_ECANCELLED && P.calls == P.cancel_at && e == P.last &&
                      strstr(gcut_scene_errmsg(s), "cancelled") != NULL,
                  "it %d: cancel at %d: st %d calls %d E %g last %g (%s)", it, P.cancel_at, st, P.calls, e, P.last,
                  gcut_scene_errmsg(s));
            if (d.nv == 2) {
                memset(act, 0, (size_t)N * d.D);
                for (p = 0; p < N; p++) if (disp[p] >= 0) act[p * d.D + disp[p]] = 1;
                CHECK(close_enough(kz2_ref(s, &d, act), e), "it %d: cancelled kz2 energy %g vs %g", it, e,
                      kz2_ref(s, &d, act));
            } else if (k == 0) {
                CHECK(close_enough(mc_ref(s, &d, GCUT_PAIRS_ADJACENT, lab), e),
                      "it %d: cancelled multicam energy %g vs %g", it, e, mc_ref(s, &d, GCUT_PAIRS_ADJACENT, lab));
            } else {
                int pv[16][2], pv0[16], np = n_pairs_ref(&d, GCUT_PAIRS_ADJACENT, pv), j;
                unsigned char *G = malloc((size_t)np * N * d.D);
                for (j = 0; j < np; j++) pv0[j] = pv[j][0];
                act_to_G(&d, np, pv0, lab, a12, G);
                CHECK(close_enough(m12_ref(s, &d, GCUT_PAIRS_ADJACENT, lab, G), e),
                      "it %d: cancelled I+II energy %g vs %g", it, e, m12_ref(s, &d, GCUT_PAIRS_ADJACENT, lab, G));
                free(G);
            }
            if (d.nv == 2) break; /* three views: algorithm I, then I+II */
        }
        CHECK(gcut_scene_set_progress(s, NULL, NULL) == GCUT_OK, "remove progress");
        gcut_scene_free(s);
        free_images(&d);
        free(disp); free(occ); free(act); free(a12);
    }
}

int main(int argc, char **argv)
{
    int n = argc > 1 ? atoi(argv[1]) : 150;
    rs = argc > 2 ? strtoul(argv[2], NULL, 10) : 12345;
    test_bad();
    test_scene_oom();
    test_scene_progress();
    test_costs();
    test_heuristics();
    test_kz2_moves(n);
    test_mc_moves(n);
    test_runs(n / 3 + 1);
    test_convergence(n / 3 + 1);
    test_m12_moves(n / 2 + 1);
    test_m12_runs(n / 6 + 1);
    test_rds();
    if (failures) { printf("test_models: %d FAILURES\n", failures); return 1; }
    printf("test_models: all passed\n");
    return 0;
}
