/*
 * test_mrf.c -- multi-label optimizers against brute force.
 *
 *  - exact (layered graph) == brute-force minimum on random small problems
 *    (random convex V, symmetric and not, linear fast path), any pair graph;
 *  - expansion / swap: energy never increases (checked after every move in the
 *    progress callback against an independent evaluation), the result is a local
 *    minimum for every expansion (swap) move by enumeration, and for Potts stays
 *    within 2x of the optimum;
 *  - condition checks (metric / semimetric / convex) reject with the message;
 *  - fallback truncation, cancel, warm start, seeds, grids, bad inputs, OOM loop.
 * Prints "N passed, M failed".
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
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

/* ---- tiny PRNG (tests only) ---- */
static unsigned long rs = 12345;
static unsigned long rnd(void)
{
    rs = (rs * 1103515245UL + 12345UL) & 0x7fffffffUL;
    return rs >> 4;
}
static int rint_(int n) { return (int)(rnd() % (unsigned long)n); }

/* ---- a problem description independent of the library ---- */
typedef struct prob {
    int n, L, m;
    double D[64 * 8];
    int s1[200], s2[200];
    double w[200];
    double V[8 * 8];
} prob;

static double energy(const prob *P, const int *f)
{
    double e = 0;
    int p, k;
    for (p = 0; p < P->n; p++) e += P->D[p * P->L + f[p]];
    for (k = 0; k < P->m; k++) e += P->w[k] * P->V[f[P->s1[k]] * P->L + f[P->s2[k]]];
    return e;
}

static double brute(const prob *P, int *best)
{
    int f[16], p, i;
    double be = HUGE_VAL;
    long total = 1, c;
    for (p = 0; p < P->n; p++) total *= P->L;
    for (c = 0; c < total; c++) {
        long r = c;
        double e;
        for (p = 0; p < P->n; p++) { f[p] = (int)(r % P->L); r /= P->L; }
        e = energy(P, f);
        if (e < be) { be = e; if (best) for (i = 0; i < P->n; i++) best[i] = f[i]; }
    }
    return be;
}

static void random_graph(prob *P, int n, int L, int m)
{
    int k, p;
    P->n = n; P->L = L; P->m = 0;
    for (p = 0; p < n * L; p++) P->D[p] = rint_(21);
    for (k = 0; k < m; k++) {
        int a = rint_(n), b = rint_(n);
        if (a == b) continue;
        P->s1[P->m] = a; P->s2[P->m] = b; P->w[P->m] = 1 + rint_(4);
        P->m++;
    }
}

static gcut_mrf *make(const prob *P, int table_kind)
{
    gcut_mrf *m = NULL;
    if (gcut_mrf_create(&m, P->n, P->L, NULL) != GCUT_OK) return NULL;
    gcut_mrf_set_data_costs(m, P->D, (size_t)P->n * P->L);
    if (table_kind == GCUT_V_CONVEX) {
        double g[8]; int d;
        for (d = 0; d < P->L; d++) g[d] = P->V[d * P->L]; /* V(d,0) */
        gcut_mrf_set_smooth_table(m, GCUT_V_CONVEX, g, (size_t)P->L);
    } else {
        gcut_mrf_set_smooth_table(m, GCUT_V_TABLE, P->V, (size_t)P->L * P->L);
    }
    gcut_mrf_add_neighbors(m, (size_t)P->m, P->s1, P->s2, P->w);
    return m;
}

/* ---- progress checker ---- */
typedef struct chk {
    gcut_mrf *m;
    const prob *P;
    double last;
    int bad, calls, cancel_after;
} chk;

static int progress(void *ud, int cycle, int label, double e)
{
    chk *c = (chk *)ud;
    int f[64];
    double ind;
    (void)cycle; (void)label;
    c->calls++;
    gcut_mrf_get_labels(c->m, f, (size_t)c->P->n);
    ind = energy(c->P, f);
    if (fabs(ind - e) > 1e-6 * (1 + fabs(e))) c->bad |= 1;
    if (e > c->last + 1e-9) c->bad |= 2;
    c->last = e;
    return c->cancel_after > 0 && c->calls >= c->cancel_after;
}

/* every alpha-expansion (swap == 0) or alpha-beta swap of f is no better */
static int is_local_min(const prob *P, const int *f, int swap)
{
    double e0 = energy(P, f);
    int a, b, p, g[16];
    for (a = 0; a < P->L; a++)
        for (b = swap ? a + 1 : 0; b < (swap ? P->L : 1); b++) {
            int idx[16], k = 0;
            long s, tot;
            for (p = 0; p < P->n; p++)
                if (swap ? (f[p] == a || f[p] == b) : f[p] != a) idx[k++] = p;
            tot = 1L << k;
            for (s = 1; s < tot; s++) {
                int i;
                memcpy(g, f, sizeof(int) * P->n);
                for (i = 0; i < k; i++)
                    if (s & (1L << i)) g[idx[i]] = swap ? (f[idx[i]] == a ? b : a) : a;
                if (energy(P, g) < e0 - 1e-9) return 0;
            }
        }
    return 1;
}


/* ---- per-move oracle: after each move the energy equals
 *      min(previous energy, brute-force best move from the previous labeling) ---- */
typedef struct orc {
    gcut_mrf *m;
    const prob *P;
    int prev[16];
    double prev_e;
    int bad, moves, swap;
} orc;

static double best_move(const prob *P, const int *f, int swap, int a, int b)
{
    int idx[16], k = 0, p, g[16], i;
    long s, tot;
    double best = energy(P, f);
    for (p = 0; p < P->n; p++)
        if (swap ? (f[p] == a || f[p] == b) : f[p] != a) idx[k++] = p;
    tot = 1L << k;
    for (s = 1; s < tot; s++) {
        double e;
        memcpy(g, f, sizeof(int) * P->n);
        for (i = 0; i < k; i++)
            if (swap) g[idx[i]] = (s & (1L << i)) ? b : a;
            else if (s & (1L << i)) g[idx[i]] = a;
        e = energy(P, g);
        if (e < best) best = e;
    }
    if (swap) { /* the all-alpha / all-beta patterns with s == 0 */
        memcpy(g, f, sizeof(int) * P->n);
        for (i = 0; i < k; i++) g[idx[i]] = a;
        if (energy(P, g) < best) best = energy(P, g);
    }
    return best;
}

static int oracle_cb(void *ud, int cycle, int label, double e)
{
    orc *o = (orc *)ud;
    int a = o->swap ? label / o->P->L : label, b = o->swap ? label % o->P->L : -1;
    double want = best_move(o->P, o->prev, o->swap, a, b);
    (void)cycle;
    if (want > o->prev_e) want = o->prev_e;
    if (fabs(e - want) > 1e-7 * (1 + fabs(want))) {
        if (o->bad < 3) printf("  oracle: move %d label %d: energy %.10g, best possible %.10g\n", o->moves, label, e, want);
        o->bad++;
    }
    gcut_mrf_get_labels(o->m, o->prev, (size_t)o->P->n);
    if (fabs(energy(o->P, o->prev) - e) > 1e-7 * (1 + fabs(e))) o->bad++;
    o->prev_e = e;
    o->moves++;
    return 0;
}

/* grid problem: W x H x Z sites, pairs listed like set_grid does */
static void grid_prob(prob *P, int W, int H, int Z, int conn, int L, double *gw)
{
    int off[39], no = gcut_grid_offsets(conn, off), k, x, y, z, n = W * H * Z;
    P->n = n; P->L = L; P->m = 0;
    for (k = 0; k < n * L; k++) P->D[k] = rint_(21);
    for (k = 0; k < no * n; k++) gw[k] = rint_(5) == 0 ? 0 : 1 + rint_(4);
    for (z = 0; z < Z; z++) for (y = 0; y < H; y++) for (x = 0; x < W; x++) for (k = 0; k < no; k++) {
        int qx = x + off[3 * k], qy = y + off[3 * k + 1], qz = z + off[3 * k + 2], p = (z * H + y) * W + x;
        if (qx < 0 || qx >= W || qy < 0 || qy >= H || qz >= Z) continue;
        if (gw[k * n + p] == 0) continue;
        P->s1[P->m] = p; P->s2[P->m] = (qz * H + qy) * W + qx; P->w[P->m] = gw[k * n + p]; P->m++;
    }
}

static void test_oracle(void)
{
    int t, total = 0, bad = 0, moves = 0;
    for (t = 0; t < 480; t++) {
        prob P;
        gcut_mrf *m;
        orc o;
        double gw[13 * 16], e;
        int conns[5] = {4, 8, 6, 18, 26};
        int a, b, f[16], swap = t % 5 == 4, grid = t % 3 != 0, conn = conns[(t / 3) % 5], L = 2 + rint_(3);
        int gz = conn == 4 || conn == 8 ? 1 : 2, gy = gz == 1 ? 3 : 2;
        int kind = (t / 3) % 3;
        gcut_status st;
        if (grid) grid_prob(&P, gz == 1 ? 4 : 3, gy, gz, conn, L, gw);
        else random_graph(&P, 3 + rint_(5), L, 14);
        for (a = 0; a < L; a++) for (b = 0; b < L; b++) {
            double d = abs(a - b);
            P.V[a * L + b] = kind == 0 ? (a != b) * 3.0 : kind == 1 ? 2 * (d < 2 ? d : 2) : (a != b) * (1.0 + 0.5 * ((a + b) % 2));
        }
        m = NULL;
        gcut_mrf_create(&m, P.n, P.L, NULL);
        gcut_mrf_set_data_costs(m, P.D, (size_t)P.n * P.L);
        if (kind == 0) gcut_mrf_set_smooth(m, GCUT_V_POTTS, 3.0, 0);
        else gcut_mrf_set_smooth_table(m, GCUT_V_TABLE, P.V, (size_t)L * L);
        if (grid) {
            gcut_index dims[3];
            dims[0] = gz == 1 ? 4 : 3; dims[1] = gy; dims[2] = gz;
            if (gcut_mrf_set_grid(m, dims, conn, gw, (size_t)gcut_grid_offsets(conn, NULL) * P.n) != GCUT_OK)
                printf("  set_grid: %s\n", gcut_mrf_errmsg(m));
        } else {
            gcut_mrf_add_neighbors(m, (size_t)P.m, P.s1, P.s2, P.w);
        }
        gcut_mrf_set_option(m, GCUT_MRF_GRID_SOLVER, (t / 2) % 2 ? 0 : 1);
        gcut_mrf_set_option(m, GCUT_MRF_REUSE_FLOW, (t / 4) % 2 ? 0 : 1);
        gcut_mrf_set_option(m, GCUT_MRF_RECYCLE_LIMIT, (t / 8) % 2 ? 1.0 : 0.25);
        gcut_mrf_set_option(m, GCUT_MRF_SEED, t % 7);
        for (a = 0; a < P.n; a++) f[a] = rint_(L);
        gcut_mrf_set_labels(m, f, (size_t)P.n);
        memset(&o, 0, sizeof o);
        o.m = m; o.P = &P; o.swap = swap;
        memcpy(o.prev, f, sizeof f);
        o.prev_e = energy(&P, f);
        gcut_mrf_set_progress(m, oracle_cb, &o);
        st = gcut_mrf_optimize(m, swap ? GCUT_OPT_SWAP : GCUT_OPT_EXPANSION, &e);
        /* a second run from the result: recycled graphs are invalidated, nothing changes */
        if (st == GCUT_OK) st = gcut_mrf_optimize(m, swap ? GCUT_OPT_SWAP : GCUT_OPT_EXPANSION, &e);
        total++;
        moves += o.moves;
        if (st != GCUT_OK || o.bad) { bad++; printf("  oracle t=%d grid=%d conn=%d swap=%d kind=%d st=%d bad=%d %s\n", t, grid, conn, swap, kind, st, o.bad, gcut_mrf_errmsg(m)); }
        gcut_mrf_free(m);
    }
    CHECK(bad == 0, "every move optimal (brute-force oracle), %d runs, %d moves, grid and general, recycled and not: %d bad", total, moves, bad);
}

static void set_convex(prob *P, int asym)
{
    /* V(a,b) = g(a-b), g convex: random non-negative second differences */
    double g[16], slope;
    int k, a, b, L = P->L;
    g[L - 1] = rint_(5); /* g(0) at index L-1 */
    slope = rint_(4) - 2;
    for (k = 1; k < L; k++) { slope += rint_(3); g[L - 1 + k] = g[L - 2 + k] + slope; }
    slope = -(rint_(4) - 2);
    if (!asym) for (k = 1; k < L; k++) g[L - 1 - k] = g[L - 1 + k];
    else {
        slope = rint_(3) - 1;
        for (k = 1; k < L; k++) { slope += rint_(3); g[L - 1 - k] = g[L - k] + slope; }
    }
    /* make the function convex across 0: g(1)+g(-1) >= 2 g(0) */
    if (g[L] + g[L - 2] < 2 * g[L - 1]) {
        double fix = 2 * g[L - 1] - g[L] - g[L - 2];
        for (k = 1; k < L; k++) { g[L - 1 + k] += fix * k; }
    }
    for (a = 0; a < L; a++) for (b = 0; b < L; b++) P->V[a * L + b] = g[L - 1 + a - b];
}

static int convex_ok(const prob *P)
{
    int a, b, L = P->L;
    for (a = 0; a + 1 < L; a++) for (b = 0; b + 1 < L; b++)
        if (P->V[a * L + b] + P->V[(a + 1) * L + b + 1] > P->V[(a + 1) * L + b] + P->V[a * L + b + 1])
            return 0;
    return 1;
}

static void test_exact(void)
{
    int t, ok = 0, tried = 0;
    for (t = 0; t < 400; t++) {
        prob P;
        gcut_mrf *m;
        int f[16];
        double e = 0, be, folds = -1;
        gcut_status st;
        int n = 2 + rint_(6), L = 2 + rint_(3);
        random_graph(&P, n, L, rint_(2 * n + 1));
        if (t % 4 == 3) { /* linear: Roy's fast path */
            int a, b; double K = rint_(6), K2 = (t % 8 == 7) ? rint_(6) : K;
            for (a = 0; a < L; a++) for (b = 0; b < L; b++)
                P.V[a * L + b] = 1 + (a > b ? K * (a - b) : K2 * (b - a));
        } else {
            set_convex(&P, t % 2);
        }
        if (!convex_ok(&P)) continue;
        tried++;
        m = make(&P, GCUT_V_TABLE);
        st = gcut_mrf_optimize(m, GCUT_OPT_EXACT, &e);
        gcut_mrf_get_labels(m, f, (size_t)n);
        gcut_mrf_stat(m, GCUT_STAT_FOLDS, &folds);
        be = brute(&P, NULL);
        if (st == GCUT_OK && fabs(e - be) < 1e-9 && fabs(energy(&P, f) - be) < 1e-9 && folds == 0) ok++;
        else printf("  exact t=%d n=%d L=%d st=%d e=%g brute=%g folds=%g (%s)\n", t, n, L, st, e, be,
                    folds, gcut_mrf_errmsg(m));
        gcut_mrf_free(m);
    }
    CHECK(tried > 300 && ok == tried, "exact == brute force on %d/%d problems", ok, tried);
    /* symmetric convex kind GCUT_V_CONVEX and the quadratic kind */
    {
        int okc = 0;
        for (t = 0; t < 100; t++) {
            prob P; gcut_mrf *m; double e, be;
            do {
                random_graph(&P, 2 + rint_(5), 2 + rint_(3), 8);
                set_convex(&P, 0);
                { int a, b; for (a = 0; a < P.L; a++) for (b = 0; b < P.L; b++)
                    P.V[a * P.L + b] = P.V[abs(a - b) * P.L]; }
            } while (!convex_ok(&P));
            m = make(&P, GCUT_V_CONVEX);
            be = brute(&P, NULL);
            if (gcut_mrf_optimize(m, GCUT_OPT_EXACT, &e) == GCUT_OK && fabs(e - be) < 1e-9) okc++;
            else printf("  convex t=%d n=%d L=%d e=%g be=%g (%s)\n", t, P.n, P.L, e, be, gcut_mrf_errmsg(m));
            gcut_mrf_free(m);
        }
        CHECK(okc == 100, "GCUT_V_CONVEX exact == brute (%d/100)", okc);
    }
    {
        prob P; gcut_mrf *m; double e, be; int a, b, okq = 0;
        for (t = 0; t < 50; t++) {
            random_graph(&P, 5, 4, 9);
            for (a = 0; a < 4; a++) for (b = 0; b < 4; b++) P.V[a * 4 + b] = 2.0 * (a - b) * (a - b);
            m = make(&P, GCUT_V_TABLE);
            gcut_mrf_set_smooth(m, GCUT_V_QUADRATIC, 2.0, -1);
            be = brute(&P, NULL);
            if (gcut_mrf_optimize(m, GCUT_OPT_EXACT, &e) == GCUT_OK && fabs(e - be) < 1e-9) okq++;
            gcut_mrf_free(m);
        }
        CHECK(okq == 50, "quadratic exact == brute (%d/50)", okq);
    }
}

static void test_moves(int swap)
{
    int t, mono = 0, local = 0, within2 = 0, total = 0, potts = 0;
    for (t = 0; t < 300; t++) {
        prob P;
        gcut_mrf *m;
        chk c;
        int f[16], a, b, n = 2 + rint_(6), L = 2 + rint_(3);
        double e, be;
        gcut_status st;
        int kind = t % 3; /* 0 Potts, 1 truncated linear, 2 random metric / semimetric */
        random_graph(&P, n, L, rint_(3 * n + 1));
        for (a = 0; a < L; a++)
            for (b = 0; b < L; b++) {
                double d = abs(a - b), v;
                if (kind == 0) v = a != b ? 3 : 0;
                else if (kind == 1) v = 2 * (d < 2 ? d : 2);
                else v = swap ? (a == b ? 0 : d * d) : (a == b ? 0 : 2 + (double)rint_(2));
                P.V[a * L + b] = v;
            }
        if (kind == 2)
            for (a = 0; a < L; a++) for (b = 0; b < a; b++) P.V[a * L + b] = P.V[b * L + a];
        m = make(&P, GCUT_V_TABLE);
        memset(&c, 0, sizeof c);
        c.m = m; c.P = &P;
        for (a = 0; a < n; a++) f[a] = rint_(L);
        gcut_mrf_set_labels(m, f, (size_t)n);
        c.last = energy(&P, f);
        gcut_mrf_set_progress(m, progress, &c);
        gcut_mrf_set_option(m, GCUT_MRF_SEED, (double)(t % 2 ? t : 0));
        st = gcut_mrf_optimize(m, swap ? GCUT_OPT_SWAP : GCUT_OPT_EXPANSION, &e);
        gcut_mrf_get_labels(m, f, (size_t)n);
        be = brute(&P, NULL);
        total++;
        if (st == GCUT_OK && !c.bad && fabs(e - energy(&P, f)) < 1e-9) mono++;
        else printf("  %s t=%d st=%d bad=%d (%s)\n", swap ? "swap" : "expansion", t, st, c.bad,
                    gcut_mrf_errmsg(m));
        if (is_local_min(&P, f, swap)) local++;
        else printf("  %s t=%d not a local minimum: e=%g\n", swap ? "swap" : "expansion", t, e);
        if (kind == 0) { potts++; if (e <= 2 * be + 1e-9) within2++; }
        gcut_mrf_free(m);
    }
    CHECK(mono == total, "%s: energy never increases, callback energy exact (%d/%d)",
          swap ? "swap" : "expansion", mono, total);
    CHECK(local == total, "%s: result is a local minimum for every move (%d/%d)",
          swap ? "swap" : "expansion", local, total);
    CHECK(within2 == potts, "%s: Potts within 2x of optimum (%d/%d)", swap ? "swap" : "expansion",
          within2, potts);
}

static void test_checks(void)
{
    gcut_mrf *m;
    double d[3 * 3] = {0}, V[9], e;
    gcut_index s1[2] = {0, 1}, s2[2] = {1, 2};
    gcut_status st;
    int a, b;
    gcut_mrf_create(&m, 3, 3, NULL);
    gcut_mrf_set_data_costs(m, d, 9);
    gcut_mrf_add_neighbors(m, 2, s1, s2, NULL);
    /* truncated quadratic, scale 1, trunc 3: V(0,2)=3 > V(0,1)+V(1,2)=2 */
    gcut_mrf_set_smooth(m, GCUT_V_QUADRATIC, 1.0, 3.0);
    st = gcut_mrf_optimize(m, GCUT_OPT_EXPANSION, &e);
    CHECK(st == GCUT_ENOTREGULAR, "truncated quadratic rejected for expansion (st=%d)", st);
    CHECK(strstr(gcut_mrf_errmsg(m), "smooth costs must be a metric for expansion: V(0,2)=3 > V(0,1)+V(1,2)=2") != NULL,
          "metric message: %s", gcut_mrf_errmsg(m));
    st = gcut_mrf_optimize(m, GCUT_OPT_SWAP, &e);
    CHECK(st == GCUT_OK, "truncated quadratic accepted for swap (st=%d %s)", st, gcut_mrf_errmsg(m));
    /* Potts: not convex for L >= 3 */
    gcut_mrf_set_smooth(m, GCUT_V_POTTS, 1.0, 0);
    st = gcut_mrf_optimize(m, GCUT_OPT_EXACT, &e);
    CHECK(st == GCUT_ENOTREGULAR, "Potts (L=3) rejected by exact: %s", gcut_mrf_errmsg(m));
    /* table that is not a semimetric: V(1,1)=5 */
    for (a = 0; a < 3; a++) for (b = 0; b < 3; b++) V[a * 3 + b] = a == b ? 0 : 1;
    V[4] = 5;
    gcut_mrf_set_smooth_table(m, GCUT_V_TABLE, V, 9);
    st = gcut_mrf_optimize(m, GCUT_OPT_SWAP, &e);
    CHECK(st == GCUT_ENOTREGULAR && strstr(gcut_mrf_errmsg(m), "semimetric for swap: V(0,0)+V(1,1)=5 > V(0,1)+V(1,0)=2"),
          "semimetric message: %s", gcut_mrf_errmsg(m));
    st = gcut_mrf_optimize(m, GCUT_OPT_EXPANSION, &e);
    CHECK(st == GCUT_ENOTREGULAR, "V(1,1)=5 rejected by expansion: %s", gcut_mrf_errmsg(m));
    /* fallback: accepted, never worse */
    gcut_mrf_set_option(m, GCUT_MRF_FALLBACK, GCUT_FALLBACK_TRUNCATE);
    st = gcut_mrf_optimize(m, GCUT_OPT_EXPANSION, &e);
    CHECK(st == GCUT_OK, "fallback truncate runs (st=%d %s)", st, gcut_mrf_errmsg(m));
    st = gcut_mrf_set_option(m, GCUT_MRF_FALLBACK, 7);
    CHECK(st == GCUT_EINVAL, "unknown fallback rejected");
    gcut_mrf_free(m);
    /* truncated quadratic on 4 labels is not convex */
    {
        double d4[12] = {0};
        gcut_mrf_create(&m, 3, 4, NULL);
        gcut_mrf_set_data_costs(m, d4, 12);
        gcut_mrf_add_neighbors(m, 2, s1, s2, NULL);
        gcut_mrf_set_smooth(m, GCUT_V_QUADRATIC, 1.0, 3.0);
        st = gcut_mrf_optimize(m, GCUT_OPT_EXACT, &e);
        CHECK(st == GCUT_ENOTREGULAR && strstr(gcut_mrf_errmsg(m), "convex in (a-b) for the exact optimizer: V(1,1)+V(2,2)=0 > V(2,1)+V(1,2)=-") == NULL &&
              strstr(gcut_mrf_errmsg(m), "convex in (a-b)") != NULL,
              "truncated quadratic rejected for exact: %s", gcut_mrf_errmsg(m));
        gcut_mrf_free(m);
    }
}

static void test_fallback(void)
{
    int t, ok = 0, truncs = 0;
    for (t = 0; t < 200; t++) {
        prob P; gcut_mrf *m; chk c; int a, b, f[16]; double e, tr = 0;
        gcut_status st;
        random_graph(&P, 2 + rint_(6), 3 + rint_(2), 12);
        for (a = 0; a < P.L; a++) for (b = 0; b < P.L; b++) {
            double d = (a - b) * (a - b);
            P.V[a * P.L + b] = d < 4 ? d : 4; /* truncated quadratic: not a metric */
        }
        m = make(&P, GCUT_V_TABLE);
        memset(&c, 0, sizeof c); c.m = m; c.P = &P; c.last = energy(&P, (int[16]){0});
        gcut_mrf_set_progress(m, progress, &c);
        gcut_mrf_set_option(m, GCUT_MRF_FALLBACK, GCUT_FALLBACK_TRUNCATE);
        st = gcut_mrf_optimize(m, GCUT_OPT_EXPANSION, &e);
        gcut_mrf_stat(m, GCUT_STAT_TRUNCATED, &tr);
        gcut_mrf_get_labels(m, f, (size_t)P.n);
        if (st == GCUT_OK && !c.bad && fabs(e - energy(&P, f)) < 1e-9) ok++;
        if (tr > 0) truncs++;
        gcut_mrf_free(m);
    }
    CHECK(ok == 200, "truncation fallback never increases the energy (%d/200)", ok);
    CHECK(truncs >= 3, "truncation count reported (%d runs truncated)", truncs);
}

static void test_cancel_warm_seed(void)
{
    prob P; gcut_mrf *m; chk c; int f[16], opt[16], g[16]; double e, be, moves, e2;
    gcut_status st;
    int a, b, same = 1, i;
    random_graph(&P, 7, 4, 16);
    for (a = 0; a < 4; a++) for (b = 0; b < 4; b++) P.V[a * 4 + b] = a != b ? 4 : 0;
    be = brute(&P, opt);
    /* cancel after the second move */
    m = make(&P, GCUT_V_TABLE);
    memset(&c, 0, sizeof c); c.m = m; c.P = &P; c.cancel_after = 2; c.last = HUGE_VAL;
    gcut_mrf_set_progress(m, progress, &c);
    st = gcut_mrf_optimize(m, GCUT_OPT_EXPANSION, &e);
    gcut_mrf_stat(m, GCUT_STAT_MOVES, &moves);
    gcut_mrf_get_labels(m, f, 7);
    CHECK(st == GCUT_ECANCELLED && c.calls == 2 && moves == 2 && fabs(e - energy(&P, f)) < 1e-9,
          "cancel after 2 moves (st=%d calls=%d moves=%g)", st, c.calls, moves);
    CHECK(strstr(gcut_mrf_errmsg(m), "cancel") != NULL, "cancel message: %s", gcut_mrf_errmsg(m));
    /* resume: continues from the kept labeling */
    gcut_mrf_set_progress(m, NULL, NULL);
    st = gcut_mrf_optimize(m, GCUT_OPT_EXPANSION, &e2);
    CHECK(st == GCUT_OK && e2 <= e, "resume after cancel (%g <= %g)", e2, e);
    gcut_mrf_free(m);
    /* warm start at the optimum: stays there, one cycle, nothing accepted */
    m = make(&P, GCUT_V_TABLE);
    gcut_mrf_set_labels(m, opt, 7);
    st = gcut_mrf_optimize(m, GCUT_OPT_EXPANSION, &e);
    gcut_mrf_get_labels(m, f, 7);
    gcut_mrf_stat(m, GCUT_STAT_CYCLES, &moves);
    CHECK(st == GCUT_OK && fabs(e - be) < 1e-9 && moves == 1, "warm start at optimum (e=%g be=%g cycles=%g)",
          e, be, moves);
    for (i = 0; i < 7; i++) if (f[i] != opt[i]) same = 0;
    CHECK(same, "warm start keeps the optimal labeling");
    gcut_mrf_free(m);
    /* max cycles */
    m = make(&P, GCUT_V_TABLE);
    gcut_mrf_set_option(m, GCUT_MRF_MAX_CYCLES, 1);
    gcut_mrf_optimize(m, GCUT_OPT_SWAP, &e);
    gcut_mrf_stat(m, GCUT_STAT_CYCLES, &moves);
    CHECK(moves == 1, "max cycles 1 -> %g cycles", moves);
    gcut_mrf_free(m);
    /* seeds: same seed same labels; order recorded through the callback */
    {
        int run, lab[2][16];
        for (run = 0; run < 2; run++) {
            m = make(&P, GCUT_V_TABLE);
            gcut_mrf_set_option(m, GCUT_MRF_SEED, 99);
            gcut_mrf_optimize(m, GCUT_OPT_EXPANSION, &e);
            gcut_mrf_get_labels(m, lab[run], 7);
            gcut_mrf_free(m);
        }
        CHECK(memcmp(lab[0], lab[1], sizeof(int) * 7) == 0, "same seed, same labels");
    }
    (void)g;
}

/* record the order of expansion labels */
static int rec_order(void *ud, int cycle, int label, double e)
{
    int *o = (int *)ud;
    (void)e;
    if (cycle == 1 && o[0] < 8) o[1 + o[0]++] = label;
    return 0;
}

static void test_order(void)
{
    prob P; gcut_mrf *m; int o[10], i, inorder = 1, perm = 1, seen[8] = {0}; double e;
    random_graph(&P, 6, 8, 10);
    for (i = 0; i < 64; i++) P.V[i] = (i / 8 != i % 8) ? 1 : 0;
    m = make(&P, GCUT_V_TABLE);
    o[0] = 0;
    gcut_mrf_set_progress(m, rec_order, o);
    gcut_mrf_optimize(m, GCUT_OPT_EXPANSION, &e);
    for (i = 0; i < o[0]; i++) if (o[1 + i] != i) inorder = 0;
    CHECK(o[0] == 8 && inorder, "seed 0: labels in order 0..L-1");
    gcut_mrf_free(m);
    m = make(&P, GCUT_V_TABLE);
    o[0] = 0;
    gcut_mrf_set_progress(m, rec_order, o);
    gcut_mrf_set_option(m, GCUT_MRF_SEED, 5);
    gcut_mrf_optimize(m, GCUT_OPT_EXPANSION, &e);
    inorder = 1;
    for (i = 0; i < o[0]; i++) { if (o[1 + i] != i) inorder = 0; seen[o[1 + i]]++; }
    for (i = 0; i < 8; i++) if (seen[i] != 1) perm = 0;
    CHECK(o[0] == 8 && perm && !inorder, "seed 5: a shuffled permutation");
    gcut_mrf_free(m);
}

static void test_grid(void)
{
    int conns[5] = {4, 8, 6, 18, 26}, counts[5] = {2, 4, 3, 9, 13}, c;
    for (c = 0; c < 5; c++) {
        int off[39], no = gcut_grid_offsets(conns[c], off), k, x, y, z, ok = 1, t;
        gcut_index dims[3] = {4, 3, conns[c] == 4 || conns[c] == 8 ? 1 : 3};
        int n = 4 * 3 * dims[2], L = 3;
        gcut_mrf *a, *b;
        double *D = malloc(sizeof(double) * n * L), *W = malloc(sizeof(double) * n * no);
        gcut_index s1[2000], s2[2000];
        double w[2000];
        int ne = 0;
        CHECK(no == counts[c], "offsets(%d) = %d", conns[c], no);
        for (k = 0; k < n * L; k++) D[k] = rint_(9);
        for (k = 0; k < n * no; k++) W[k] = 1 + rint_(3);
        for (z = 0; z < dims[2]; z++) for (y = 0; y < 3; y++) for (x = 0; x < 4; x++)
            for (k = 0; k < no; k++) {
                int qx = x + off[3 * k], qy = y + off[3 * k + 1], qz = z + off[3 * k + 2];
                int p = (z * 3 + y) * 4 + x;
                if (qx < 0 || qx >= 4 || qy < 0 || qy >= 3 || qz >= dims[2]) continue;
                s1[ne] = p; s2[ne] = (qz * 3 + qy) * 4 + qx; w[ne] = W[k * n + p]; ne++;
            }
        gcut_mrf_create(&a, n, L, NULL);
        gcut_mrf_create(&b, n, L, NULL);
        gcut_mrf_set_data_costs(a, D, (size_t)n * L);
        gcut_mrf_set_data_costs(b, D, (size_t)n * L);
        gcut_mrf_set_smooth(a, GCUT_V_LINEAR, 2, 1);
        gcut_mrf_set_smooth(b, GCUT_V_LINEAR, 2, 1);
        CHECK(gcut_mrf_set_grid(a, dims, conns[c], W, (size_t)n * no) == GCUT_OK, "set_grid %d: %s",
              conns[c], gcut_mrf_errmsg(a));
        gcut_mrf_add_neighbors(b, (size_t)ne, s1, s2, w);
        for (t = 0; t < 20; t++) {
            int f[64]; double ea, eb;
            for (k = 0; k < n; k++) f[k] = rint_(L);
            gcut_mrf_set_labels(a, f, (size_t)n);
            gcut_mrf_set_labels(b, f, (size_t)n);
            gcut_mrf_energy(a, &ea);
            gcut_mrf_energy(b, &eb);
            if (fabs(ea - eb) > 1e-9) ok = 0;
        }
        CHECK(ok, "grid %d energy == explicit pairs", conns[c]);
        gcut_mrf_free(a); gcut_mrf_free(b); free(D); free(W);
    }
    CHECK(gcut_grid_offsets(5, NULL) == -1, "bad connectivity -> -1");
}

static void test_bad_inputs(void)
{
    gcut_mrf *m = NULL;
    double d[6] = {0, 1, 2, 3, 4, 5}, e, w = -1;
    gcut_index s1 = 0, s2 = 0, s3 = 5, dims[3] = {3, 1, 1};
    int lab[3] = {0, 1, 2};
    CHECK(gcut_mrf_create(NULL, 3, 2, NULL) == GCUT_EINVAL, "create NULL out");
    CHECK(gcut_mrf_create(&m, 0, 2, NULL) == GCUT_EINVAL && m == NULL, "create 0 sites");
    CHECK(gcut_mrf_create(&m, 3, 0, NULL) == GCUT_EINVAL, "create 0 labels");
    CHECK(gcut_mrf_optimize(NULL, GCUT_OPT_EXPANSION, &e) == GCUT_EINVAL, "optimize NULL");
    CHECK(strlen(gcut_mrf_errmsg(NULL)) > 0, "errmsg NULL");
    gcut_mrf_free(NULL);
    gcut_mrf_create(&m, 3, 2, NULL);
    CHECK(gcut_mrf_optimize(m, GCUT_OPT_EXPANSION, &e) == GCUT_EMISUSE, "optimize without data: %s",
          gcut_mrf_errmsg(m));
    CHECK(gcut_mrf_set_data_costs(m, d, 5) == GCUT_EINVAL, "wrong data size: %s", gcut_mrf_errmsg(m));
    d[3] = HUGE_VAL;
    CHECK(gcut_mrf_set_data_costs(m, d, 6) == GCUT_EINVAL && strstr(gcut_mrf_errmsg(m), "site 1, label 1"),
          "inf data cost: %s", gcut_mrf_errmsg(m));
    d[3] = 0.0 / 0.0 * 0;
    CHECK(gcut_mrf_set_data_costs(m, d, 6) == GCUT_EINVAL, "NaN data cost");
    d[3] = 3;
    CHECK(gcut_mrf_set_data_costs(m, d, 6) == GCUT_OK, "data ok");
    CHECK(gcut_mrf_optimize(m, GCUT_OPT_EXPANSION, &e) == GCUT_EMISUSE, "optimize without smooth");
    CHECK(gcut_mrf_set_smooth(m, 99, 1, 0) == GCUT_EINVAL, "bad smooth kind");
    CHECK(gcut_mrf_set_smooth(m, GCUT_V_POTTS, -1, 0) == GCUT_EINVAL, "negative scale");
    CHECK(gcut_mrf_set_smooth_table(m, GCUT_V_TABLE, d, 3) == GCUT_EINVAL, "bad table size");
    CHECK(gcut_mrf_add_neighbors(m, 1, &s1, &s2, NULL) == GCUT_EINVAL, "self pair: %s", gcut_mrf_errmsg(m));
    CHECK(gcut_mrf_add_neighbors(m, 1, &s1, &s3, NULL) == GCUT_ERANGE, "pair out of range");
    s2 = 1;
    CHECK(gcut_mrf_add_neighbors(m, 1, &s1, &s2, &w) == GCUT_EINVAL, "negative weight");
    dims[0] = 4;
    CHECK(gcut_mrf_set_grid(m, dims, 4, NULL, 0) == GCUT_EINVAL, "grid dims mismatch: %s", gcut_mrf_errmsg(m));
    dims[0] = 3;
    CHECK(gcut_mrf_set_grid(m, dims, 6, NULL, 0) == GCUT_OK, "3-D conn on a flat grid ok");
    CHECK(gcut_mrf_set_grid(m, dims, 7, NULL, 0) == GCUT_EINVAL, "bad connectivity");
    CHECK(gcut_mrf_set_grid(m, dims, 4, d, 5) == GCUT_EINVAL, "grid weights size");
    CHECK(gcut_mrf_set_labels(m, lab, 3) == GCUT_ERANGE, "label out of range: %s", gcut_mrf_errmsg(m));
    CHECK(gcut_mrf_set_option(m, 1234, 1) == GCUT_EINVAL, "unknown option");
    CHECK(gcut_mrf_set_option(m, GCUT_MRF_SEED, -3) == GCUT_ERANGE, "negative seed");
    CHECK(gcut_mrf_set_option(m, GCUT_MRF_RECYCLE_LIMIT, 1.5) == GCUT_ERANGE &&
          gcut_mrf_set_option(m, GCUT_MRF_RECYCLE_LIMIT, -0.1) == GCUT_ERANGE &&
          gcut_mrf_set_option(m, GCUT_MRF_RECYCLE_LIMIT, 0.5) == GCUT_OK, "recycle limit range: %s",
          gcut_mrf_errmsg(m));
    CHECK(gcut_mrf_stat(m, 999, &e) == GCUT_EINVAL, "unknown stat");
    gcut_mrf_set_smooth(m, GCUT_V_POTTS, 1, 0);
    CHECK(gcut_mrf_optimize(m, 42, &e) == GCUT_EINVAL, "unknown optimizer");
    CHECK(gcut_mrf_optimize(m, GCUT_OPT_EXPANSION, NULL) == GCUT_OK, "optimize, NULL energy: %s",
          gcut_mrf_errmsg(m));
    gcut_mrf_free(m);
}

/* ---- OOM: fail the k-th allocation, for every k ---- */
typedef struct oom { long left; size_t live; } oom;
static void *oa(void *ud, size_t n) { oom *o = ud; void *p; if (o->left-- == 0) return NULL; p = malloc(n); if (p) o->live += n; return p; }
static void *orl(void *ud, void *p, size_t a, size_t b) { oom *o = ud; void *q; if (o->left-- == 0) return NULL; q = realloc(p, b); if (q) o->live += b - a; return q; }
static void of(void *ud, void *p, size_t n) { oom *o = ud; if (p) { o->live -= n; free(p); } }

static void test_oom(void)
{
    long k;
    int done = 0, clean = 1, consistent = 1, opt;
    prob P;
    random_graph(&P, 7, 4, 14);
    { int a, b; for (a = 0; a < 4; a++) for (b = 0; b < 4; b++) P.V[a * 4 + b] = abs(a - b); }
    for (opt = 1; opt <= 3; opt++) {
        done = 0;
        for (k = 0; k < 400 && !done; k++) {
            oom o; gcut_allocator A; gcut_mrf *m = NULL; gcut_status st; double e = 0;
            o.left = k; o.live = 0;
            A.alloc = oa; A.realloc = orl; A.free = of; A.ud = &o;
            st = gcut_mrf_create(&m, P.n, P.L, &A);
            if (st == GCUT_OK) {
                st = gcut_mrf_set_data_costs(m, P.D, (size_t)P.n * P.L);
                if (st == GCUT_OK) st = gcut_mrf_set_smooth_table(m, GCUT_V_TABLE, P.V, 16);
                if (st == GCUT_OK) st = gcut_mrf_add_neighbors(m, (size_t)P.m, P.s1, P.s2, P.w);
                if (st == GCUT_OK) {
                    st = gcut_mrf_optimize(m, opt, &e);
                    if (st == GCUT_OK) done = 1;
                    else {
                        int f[16]; double e2;
                        gcut_mrf_get_labels(m, f, (size_t)P.n);
                        gcut_mrf_energy(m, &e2);
                        if (fabs(e2 - energy(&P, f)) > 1e-9) consistent = 0;
                    }
                }
                if (st != GCUT_OK && st != GCUT_ENOMEM) { printf("  oom k=%ld st=%d %s\n", k, st, gcut_mrf_errmsg(m)); clean = 0; }
                gcut_mrf_free(m);
            } else if (st != GCUT_ENOMEM) clean = 0;
            if (o.live != 0) { printf("  oom leak k=%ld opt=%d: %lu bytes\n", k, opt, (unsigned long)o.live); clean = 0; }
        }
        CHECK(done, "OOM loop optimizer %d reaches success (k=%ld)", opt, k);
    }
    CHECK(clean, "OOM loop: only ENOMEM, no leaks");
    CHECK(consistent, "OOM loop: labeling stays consistent");
}


/* ---- larger grids: every expansion move optimal, checked by an independent solver ----
 * On grids of a few hundred sites (chains long enough for the grid path's chain
 * pre-flow, many moves with few changed sites so that recycled flows are used)
 * each move's energy is compared with the minimum of the same move built as a
 * binary energy (gcut_energy: its own graph construction and max-flow). */
typedef struct gorc {
    gcut_mrf *m;
    int W, H, Z, conn, L, n, potts;
    const double *D, *gw, *V;
    int *prev;
    double prev_e;
    int bad, moves;
} gorc;

static double gorc_V(const gorc *o, int a, int b) { return o->potts ? (a != b) * o->V[0] : o->V[a * o->L + b]; }

static double gorc_energy(const gorc *o, const int *f)
{
    int off[39], no = gcut_grid_offsets(o->conn, off), k, x, y, z;
    double e = 0;
    for (k = 0; k < o->n; k++) e += o->D[k * o->L + f[k]];
    for (z = 0; z < o->Z; z++) for (y = 0; y < o->H; y++) for (x = 0; x < o->W; x++)
        for (k = 0; k < no; k++) {
            int qx = x + off[3 * k], qy = y + off[3 * k + 1], qz = z + off[3 * k + 2];
            int p = (z * o->H + y) * o->W + x;
            if (qx < 0 || qx >= o->W || qy < 0 || qy >= o->H || qz < 0 || qz >= o->Z) continue;
            e += o->gw[k * o->n + p] * gorc_V(o, f[p], f[(qz * o->H + qy) * o->W + qx]);
        }
    return e;
}

/* min over x of the expansion move energy from f (x_p = 1: p takes alpha) */
static double gorc_best_move(const gorc *o, const int *f, int alpha, int *ok)
{
    int off[39], no = gcut_grid_offsets(o->conn, off), k, x, y, z;
    gcut_energy *e = NULL;
    double v = 0;
    *ok = gcut_energy_create(&e, o->n, 4 * o->n, NULL) == GCUT_OK &&
          gcut_energy_add_vars(e, o->n, NULL) == GCUT_OK;
    for (k = 0; k < o->n && *ok; k++)
        *ok = gcut_energy_add_term1(e, k, o->D[k * o->L + f[k]], o->D[k * o->L + alpha]) == GCUT_OK;
    for (z = 0; z < o->Z; z++) for (y = 0; y < o->H; y++) for (x = 0; x < o->W && *ok; x++)
        for (k = 0; k < no && *ok; k++) {
            int qx = x + off[3 * k], qy = y + off[3 * k + 1], qz = z + off[3 * k + 2];
            int p = (z * o->H + y) * o->W + x, q;
            double w = o->gw[k * o->n + p], t[4];
            if (qx < 0 || qx >= o->W || qy < 0 || qy >= o->H || qz < 0 || qz >= o->Z || w == 0) continue;
            q = (qz * o->H + qy) * o->W + qx;
            t[0] = w * gorc_V(o, f[p], f[q]);
            t[1] = w * gorc_V(o, f[p], alpha);
            t[2] = w * gorc_V(o, alpha, f[q]);
            t[3] = w * gorc_V(o, alpha, alpha);
            *ok = gcut_energy_add_term2(e, p, q, t) == GCUT_OK;
        }
    if (*ok) *ok = gcut_energy_minimize(e, 0, &v) == GCUT_OK;
    gcut_energy_free(e);
    return v;
}

static int gorc_cb(void *ud, int cycle, int label, double e)
{
    gorc *o = (gorc *)ud;
    int ok;
    double want = gorc_best_move(o, o->prev, label, &ok), got;
    (void)cycle;
    if (want > o->prev_e) want = o->prev_e;
    if (!ok || fabs(e - want) > 1e-9 * (1 + fabs(want))) {
        if (o->bad < 3) printf("  grid oracle: move %d label %d: energy %.12g, best %.12g (ok %d)\n",
                               o->moves, label, e, want, ok);
        o->bad++;
    }
    gcut_mrf_get_labels(o->m, o->prev, (size_t)o->n);
    got = gorc_energy(o, o->prev);
    if (fabs(got - e) > 1e-9 * (1 + fabs(e))) o->bad++;
    o->prev_e = e;
    o->moves++;
    return 0;
}

static void test_grid_oracle(void)
{
    static const int conns[5] = {4, 8, 6, 18, 26};
    int t, bad = 0, moves = 0, runs = 0;
    for (t = 0; t < 30; t++) {
        int conn = conns[t % 5], flat = conn == 4 || conn == 8, L = 3 + t % 4, k, no;
        int W = flat ? 24 + t % 5 : 9, H = flat ? 17 : 7, Z = flat ? 1 : 5, n = W * H * Z;
        int potts = t % 3 != 2, real = t % 2, *f = malloc(sizeof(int) * n);
        double *D = malloc(sizeof(double) * n * L), *gw, V[64], e;
        gcut_index dims[3];
        gcut_mrf *m = NULL;
        gorc o;
        no = gcut_grid_offsets(conn, NULL);
        gw = malloc(sizeof(double) * n * no);
        /* smooth-ish data: a few planes plus noise, so labels form regions */
        for (k = 0; k < n; k++) {
            int l, x = k % W, y = (k / W) % H, pl = (x * 3 / W + y * 2 / H) % L;
            for (l = 0; l < L; l++)
                D[k * L + l] = (l == pl ? 0 : 6 + rint_(9)) + (real ? rint_(1000) / 997.0 : 0);
        }
        for (k = 0; k < n * no; k++)
            gw[k] = rint_(6) == 0 ? 0 : (1 + rint_(4)) * (real ? 1.37 : 1);
        for (k = 0; k < L * L; k++) {
            int a = k / L, b = k % L, d = abs(a - b);
            V[k] = potts ? 0 : 2.0 * (d < 2 ? d : 2);
        }
        V[0] = potts ? 2.5 : V[0];
        gcut_mrf_create(&m, n, L, NULL);
        gcut_mrf_set_data_costs(m, D, (size_t)n * L);
        if (potts) gcut_mrf_set_smooth(m, GCUT_V_POTTS, V[0], 0);
        else gcut_mrf_set_smooth(m, GCUT_V_LINEAR, 2.0, 2.0);
        dims[0] = W; dims[1] = H; dims[2] = Z;
        gcut_mrf_set_grid(m, dims, conn, gw, (size_t)no * n);
        gcut_mrf_set_option(m, GCUT_MRF_RECYCLE_LIMIT, t % 4 == 0 ? 0.0 : t % 4 == 1 ? 1.0 : 0.25);
        gcut_mrf_set_option(m, GCUT_MRF_SEED, t % 3);
        for (k = 0; k < n; k++) f[k] = t % 2 ? 0 : rint_(L);
        gcut_mrf_set_labels(m, f, (size_t)n);
        memset(&o, 0, sizeof o);
        o.m = m; o.W = W; o.H = H; o.Z = Z; o.conn = conn; o.L = L; o.n = n; o.potts = potts;
        o.D = D; o.gw = gw; o.V = V; o.prev = f;
        o.prev_e = gorc_energy(&o, f);
        gcut_mrf_set_progress(m, gorc_cb, &o);
        if (gcut_mrf_optimize(m, GCUT_OPT_EXPANSION, &e) != GCUT_OK) o.bad++;
        if (fabs(e - o.prev_e) > 1e-9 * (1 + fabs(e))) o.bad++;
        if (o.bad) { bad++; printf("  grid oracle t=%d conn=%d L=%d potts=%d real=%d: %d bad\n", t, conn, L, potts, real, o.bad); }
        moves += o.moves;
        runs++;
        gcut_mrf_free(m);
        free(f); free(D); free(gw);
    }
    CHECK(bad == 0, "grid path on larger grids (N4..N26, chain pre-flow, recycled and fresh): every "
          "move optimal vs gcut_energy, %d runs, %d moves, %d bad", runs, moves, bad);
}

/* A progress callback that tries to change the MRF it is reporting on gets
 * GCUT_EMISUSE (the running moves hold pointers into the edge and cost arrays;
 * growing them there was a use-after-free) and the run finishes normally. */
typedef struct reent { gcut_mrf *m; int calls, refused, first_st; } reent;

static int reenter(void *ud, int cycle, int label, double e)
{
    reent *r = (reent *)ud;
    gcut_index s1 = 0, s2 = 1, dims[3] = {2, 2, 1};
    double w = 1, d[64 * 4];
    int f[64];
    gcut_status st[7];
    int k;
    (void)cycle; (void)label; (void)e;
    r->calls++;
    memset(d, 0, sizeof d);
    memset(f, 0, sizeof f);
    st[0] = gcut_mrf_add_neighbors(r->m, 1, &s1, &s2, &w);
    st[1] = gcut_mrf_set_grid(r->m, dims, 4, NULL, 0);
    st[2] = gcut_mrf_set_data_costs(r->m, d, 7 * 4);
    st[3] = gcut_mrf_set_labels(r->m, f, 7);
    st[4] = gcut_mrf_set_smooth(r->m, GCUT_V_POTTS, 1, 0);
    st[5] = gcut_mrf_optimize(r->m, GCUT_OPT_EXPANSION, NULL);
    st[6] = gcut_mrf_set_option(r->m, GCUT_MRF_MAX_CYCLES, 1);
    for (k = 0; k < 7; k++)
        if (st[k] == GCUT_EMISUSE) r->refused++;
    r->first_st = st[0];
    /* reading stays allowed */
    if (gcut_mrf_get_labels(r->m, f, 7) != GCUT_OK) r->refused = -1000;
    return 0;
}

static void test_callback_reentry(void)
{
    prob P; gcut_mrf *m; reent r; double e; gcut_status st; int f[16];
    int a, b;
    random_graph(&P, 7, 4, 17);
    for (a = 0; a < 4; a++) for (b = 0; b < 4; b++) P.V[a * 4 + b] = a != b ? 3 : 0;
    m = make(&P, GCUT_V_TABLE);
    memset(&r, 0, sizeof r); r.m = m;
    gcut_mrf_set_progress(m, reenter, &r);
    st = gcut_mrf_optimize(m, GCUT_OPT_EXPANSION, &e);
    gcut_mrf_get_labels(m, f, 7);
    CHECK(st == GCUT_OK && r.calls > 0 && r.refused == 7 * r.calls && r.first_st == GCUT_EMISUSE,
          "changing the MRF from its progress callback is refused (st=%d calls=%d refused=%d)",
          st, r.calls, r.refused);
    CHECK(fabs(e - energy(&P, f)) < 1e-9, "run unaffected by the refused calls (%g vs %g)", e,
          energy(&P, f));
    /* after the run the MRF is changeable again */
    gcut_mrf_set_progress(m, NULL, NULL);
    st = gcut_mrf_set_smooth(m, GCUT_V_POTTS, 1, 0);
    CHECK(st == GCUT_OK, "set_smooth after the run (st=%d: %s)", st, gcut_mrf_errmsg(m));
    gcut_mrf_free(m);
}

/* The expansion metric check (O(L^2) for costs of a - b, O(L^3) otherwise)
 * against the definition checked here over all label triples, on random
 * translation-invariant tables, convex tables, quadratics and general tables. */
static int metric_brute(int L, const double *V)
{
    int a, b, c;
    for (a = 0; a < L; a++) for (b = 0; b < L; b++) for (c = 0; c < L; c++)
        if (V[b * L + c] + V[a * L + a] > V[b * L + a] + V[a * L + c] + 1e-9) return 0;
    return 1;
}

static void test_metric_check(void)
{
    int trial, agree = 0, yes = 0, no = 0;
    for (trial = 0; trial < 3000; trial++) {
        int L = 2 + rint_(6), kind = trial % 4, a, b, want;
        double V[64], h[16], g[8], d[8 * 2] = {0}, e, p0 = 0, p1 = 0;
        gcut_mrf *m = NULL;
        gcut_index s1 = 0, s2 = 1;
        gcut_status st;
        for (a = 0; a < 2 * L; a++) h[a] = rint_(9) - (rint_(5) == 0 ? 3 : 0);
        h[L - 1] = rint_(3) == 0 ? 0 : h[L - 1];          /* h(0) sometimes 0 */
        for (a = 0; a < L; a++) g[a] = h[L - 1 + a];
        if (kind == 2) { p0 = rint_(4); p1 = rint_(3) == 0 ? -1 : rint_(20); }
        for (a = 0; a < L; a++)
            for (b = 0; b < L; b++) {
                int dd = a > b ? a - b : b - a;
                double q = (double)dd * dd;
                V[a * L + b] = kind == 0 ? h[a - b + L - 1]                  /* h(a - b) table   */
                             : kind == 1 ? g[dd]                              /* convex kind      */
                             : kind == 2 ? (p1 >= 0 && q > p1 ? p1 : q) * p0  /* quadratic kind   */
                             : (a == b ? rint_(2) : 1 + rint_(6));            /* general table    */
            }
        want = metric_brute(L, V);
        gcut_mrf_create(&m, 2, L, NULL);
        gcut_mrf_set_data_costs(m, d, (size_t)2 * L);
        gcut_mrf_add_neighbors(m, 1, &s1, &s2, NULL);
        if (kind == 1) gcut_mrf_set_smooth_table(m, GCUT_V_CONVEX, g, (size_t)L);
        else if (kind == 2) gcut_mrf_set_smooth(m, GCUT_V_QUADRATIC, p0, p1);
        else gcut_mrf_set_smooth_table(m, GCUT_V_TABLE, V, (size_t)L * L);
        st = gcut_mrf_optimize(m, GCUT_OPT_EXPANSION, &e);
        if ((st == GCUT_OK) == want && (st == GCUT_OK || st == GCUT_ENOTREGULAR)) agree++;
        else CHECK(0, "metric check kind %d L %d: st=%d, brute force says %s (%s)", kind, L, st,
                   want ? "metric" : "not metric", gcut_mrf_errmsg(m));
        if (want) yes++; else no++;
        gcut_mrf_free(m);
    }
    CHECK(agree == 3000 && yes > 300 && no > 300, "metric check == brute force (%d of 3000; %d metric, %d not)",
          agree, yes, no);
}

/* An exact layered graph with more edges than a 32-bit index holds is refused
 * as an overflow naming the count (the hint was cast to int first, so it
 * failed as "invalid argument"). 40 x 30 sites, 1000 labels, untruncated
 * quadratic: about 2330 pairs x 10^6 layer pairs = 2.3e9 edges. */
static void test_exact_edge_overflow(void)
{
    gcut_mrf *m = NULL;
    gcut_index dims[3] = {40, 30, 1};
    double *d, e;
    gcut_status st;
    if (gcut_index_bits() != 32) return;
    d = (double *)calloc((size_t)1200 * 1000, sizeof(double));
    gcut_mrf_create(&m, 1200, 1000, NULL);
    gcut_mrf_set_data_costs(m, d, (size_t)1200 * 1000);
    gcut_mrf_set_grid(m, dims, 4, NULL, 0);
    gcut_mrf_set_smooth(m, GCUT_V_QUADRATIC, 1, -1);
    st = gcut_mrf_optimize(m, GCUT_OPT_EXACT, &e);
    CHECK(st == GCUT_EOVERFLOW && strstr(gcut_mrf_errmsg(m), "edges") != NULL,
          "exact graph past the edge index (st=%d: %s)", st, gcut_mrf_errmsg(m));
    gcut_mrf_free(m);
    free(d);
}

static int cancel_first(void *ud, int cycle, int label, double e)
{
    (void)ud; (void)cycle; (void)label; (void)e;
    return 1;
}

/* Findings of an adversarial review: values so large that a move term overflowed
 * (swap accepted E = 10 from E = 0 with V = Potts 1e308; the general expansion
 * path failed with a NaN capacity) are refused; an integer table that breaks the
 * metric by 1 in 2e13 is refused (a relative tolerance let it through and the
 * moves were truncated without being counted); the exact optimizer honours a
 * cancel (ignored before, so Python lost a callback's exception). */
static void test_review_values(void)
{
    gcut_mrf *m = NULL;
    double D[4] = {0, 5.5, 0, 5.5}, e = -1, big = 1e101, V[9], gw[4] = {1, 1e101, 1, 1};
    gcut_index a = 0, b = 1, dims[3] = {2, 1, 1};
    int f[2] = {-1, -1}, k;
    gcut_status st;
    gcut_mrf_create(&m, 2, 2, NULL);
    CHECK(gcut_mrf_set_data_costs(m, D, 4) == GCUT_OK, "costs");
    gcut_mrf_add_neighbors(m, 1, &a, &b, NULL);
    CHECK(gcut_mrf_set_smooth(m, GCUT_V_POTTS, 1e308, 0) == GCUT_EOVERFLOW &&
              strstr(gcut_mrf_errmsg(m), "1e+308") != NULL,
          "p0 = 1e308 refused: %s", gcut_mrf_errmsg(m));
    /* (fractional costs: integer capacities of 2^53 or more are refused as inexact) */
    CHECK(gcut_mrf_set_smooth(m, GCUT_V_POTTS, 1e100, 0) == GCUT_OK, "p0 = 1e100 accepted");
    st = gcut_mrf_optimize(m, GCUT_OPT_SWAP, &e);
    gcut_mrf_get_labels(m, f, 2);
    CHECK(st == GCUT_OK && e == 0 && f[0] == 0 && f[1] == 0,
          "swap at the value limit keeps E = 0 (st=%d E=%g labels %d %d)", st, e, f[0], f[1]);
    D[1] = big;
    CHECK(gcut_mrf_set_data_costs(m, D, 4) == GCUT_EOVERFLOW, "cost 1e101 refused: %s",
          gcut_mrf_errmsg(m));
    D[1] = 5.5;
    CHECK(gcut_mrf_add_neighbors(m, 1, &a, &b, &big) == GCUT_EOVERFLOW, "weight 1e101 refused: %s",
          gcut_mrf_errmsg(m));
    CHECK(gcut_mrf_set_grid(m, dims, 4, gw, 4) == GCUT_EOVERFLOW, "grid weight 1e101 refused: %s",
          gcut_mrf_errmsg(m));
    for (k = 0; k < 4; k++) V[k] = k == 1 || k == 2 ? big : 0;
    CHECK(gcut_mrf_set_smooth_table(m, GCUT_V_TABLE, V, 4) == GCUT_EOVERFLOW,
          "table entry 1e101 refused: %s", gcut_mrf_errmsg(m));
    gcut_mrf_free(m);

    /* L = 3: V(0,1) = V(1,2) = 1e13, V(0,2) = 2e13 + 19: not a metric (integers) */
    m = NULL;
    gcut_mrf_create(&m, 2, 3, NULL);
    {
        double d6[6] = {0, 0, 0, 0, 0, 0};
        gcut_mrf_set_data_costs(m, d6, 6);
    }
    gcut_mrf_add_neighbors(m, 1, &a, &b, NULL);
    for (k = 0; k < 9; k++) V[k] = 0;
    V[1] = V[3] = V[5] = V[7] = 1e13;
    V[2] = V[6] = 2e13 + 19;
    gcut_mrf_set_smooth_table(m, GCUT_V_TABLE, V, 9);
    st = gcut_mrf_optimize(m, GCUT_OPT_EXPANSION, &e);
    CHECK(st == GCUT_ENOTREGULAR, "integer non-metric within 1e-12 refused (st=%d)", st);
    gcut_mrf_free(m);

    /* exact + cancel: GCUT_ECANCELLED, the optimal labeling kept */
    m = NULL;
    gcut_mrf_create(&m, 2, 2, NULL);
    D[0] = 0; D[1] = 5; D[2] = 5; D[3] = 0;
    gcut_mrf_set_data_costs(m, D, 4);
    gcut_mrf_add_neighbors(m, 1, &a, &b, NULL);
    gcut_mrf_set_smooth(m, GCUT_V_LINEAR, 1, -1);
    gcut_mrf_set_progress(m, cancel_first, NULL);
    st = gcut_mrf_optimize(m, GCUT_OPT_EXACT, &e);
    gcut_mrf_get_labels(m, f, 2);
    CHECK(st == GCUT_ECANCELLED && f[0] == 0 && f[1] == 1 && e == 1,
          "exact honours cancel (st=%d labels %d %d E=%g)", st, f[0], f[1], e);
    gcut_mrf_free(m);
}

int main(void)
{
    test_exact();
    test_moves(0);
    test_moves(1);
    test_oracle();
    test_checks();
    test_metric_check();
    test_exact_edge_overflow();
    test_fallback();
    test_cancel_warm_seed();
    test_callback_reentry();
    test_order();
    test_grid();
    test_grid_oracle();
    test_bad_inputs();
    test_review_values();
    test_oom();
    printf("%d passed, %d failed\n", n_pass, n_fail);
    return n_fail != 0;
}
