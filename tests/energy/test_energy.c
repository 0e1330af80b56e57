/*
 * test_energy.c -- binary energies (gcut_energy.h) against brute force.
 *
 *   random F3 energies on <= 12 variables: verdict == brute-force check of every
 *   two-variable projection (def. 3.6), reported excess == brute-force maximum,
 *   minimum and minimizer == enumeration, graph size == sec. 3.7 count derived
 *   from the brute-force table (Moebius coefficients);
 *   re-minimize with GCUT_REUSE_TREES == fresh solve; hard constraints;
 *   OOM loop with a fault-injecting allocator; bad inputs.
 *
 * Usage: test_energy [N_RANDOM [SEED]]   (default 12000, seed 1)
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include "gcut.h"

static int failures = 0;
#define CHECK(c, ...) do { if (!(c)) { failures++; if (failures < 30) { \
    printf("FAIL %s:%d: %s: ", __FILE__, __LINE__, #c); printf(__VA_ARGS__); printf("\n"); } } } while (0)

/* ---- rng ------------------------------------------------------------------------ */
static unsigned long rng_s = 1;
static unsigned long rnd(void)
{
    rng_s = rng_s * 6364136223846793005UL + 1442695040888963407UL;
    return (rng_s >> 33) & 0x7fffffffUL;
}
static int irand(int lo, int hi) { return lo + (int)(rnd() % (unsigned long)(hi - lo + 1)); }
static double drand01(void) { return (double)rnd() / 2147483648.0; }

/* ---- a term list and its brute-force table --------------------------------------- */
#define MAXV 12
#define MAXT 80
typedef struct { int k; int v[3]; double t[8]; } term;
typedef struct {
    int n, nt;
    term T[MAXT];
    int nh1, h1v[8], h1a[8];
    int nh2, h2x[8], h2y[8], h2a[8], h2b[8];
} prob;

static void table(const prob *p, double *E, unsigned char *feas)
{
    int x, k, s = 1 << p->n;
    for (x = 0; x < s; x++) {
        double v = 0;
        int ok = 1;
        for (k = 0; k < p->nt; k++) {
            const term *t = &p->T[k];
            int idx = 0, m;
            for (m = 0; m < t->k; m++) idx = idx * 2 + ((x >> t->v[m]) & 1);
            v += t->t[idx];
        }
        for (k = 0; k < p->nh1; k++) if (((x >> p->h1v[k]) & 1) == p->h1a[k]) ok = 0;
        for (k = 0; k < p->nh2; k++)
            if (((x >> p->h2x[k]) & 1) == p->h2a[k] && ((x >> p->h2y[k]) & 1) == p->h2b[k]) ok = 0;
        E[x] = v;
        if (feas) feas[x] = (unsigned char)ok;
    }
}

/* max over pairs and other assignments of E00+E11-E01-E10 */
static double brute_excess(const prob *p, const double *E, int *wi, int *wj)
{
    int i, j, x, s = 1 << p->n;
    double w = -HUGE_VAL;
    *wi = *wj = -1;
    for (i = 0; i < p->n; i++)
        for (j = i + 1; j < p->n; j++) {
            int bi = 1 << i, bj = 1 << j;
            for (x = 0; x < s; x++) {
                double q;
                if (x & (bi | bj)) continue;
                q = E[x] + E[x | bi | bj] - E[x | bi] - E[x | bj];
                if (q > w) { w = q; *wi = i; *wj = j; }
            }
        }
    return w;
}

static void random_table(double *t, int m, int isint)
{
    int k;
    for (k = 0; k < m; k++) t[k] = isint ? (double)irand(-10, 10) : (drand01() - 0.5) * 20.0;
}

static void pick_vars(int n, int k, int *v)
{
    int a, b;
    for (a = 0; a < k; a++) {
        do { v[a] = irand(0, n - 1); for (b = 0; b < a; b++) if (v[b] == v[a]) break; } while (b < a);
    }
}

/* regular 2-table: E00+E11 <= E01+E10 */
static void regular2(double *t, int isint)
{
    random_table(t, 4, isint);
    if (t[0] + t[3] > t[1] + t[2]) t[3] -= (t[0] + t[3] - t[1] - t[2]) + (isint ? irand(0, 3) : drand01());
}

/* add a term to p */
static void add(prob *p, int k, const int *v, const double *t)
{
    term *T;
    if (p->nt >= MAXT) return;
    T = &p->T[p->nt++];
    T->k = k;
    memcpy(T->v, v, sizeof(int) * (size_t)k);
    memcpy(T->t, t, sizeof(double) * (size_t)(1 << k));
}

/* Generate a random problem.  Modes mix individually non-regular terms whose sum
 * is regular (splits), pure random sums, and sums at the regularity boundary. */
static void gen(prob *p, int isint)
{
    int mode = irand(0, 5), nterm, k, a;
    double t[8], u[8];
    int v[3];
    memset(p, 0, sizeof *p);
    p->n = irand(1, MAXV);
    if (p->n < 3 && mode >= 3) mode = 1;
    nterm = irand(1, 3 * p->n + 2);
    for (k = 0; k < nterm && p->nt < MAXT - 4; k++) {
        int kind = irand(1, 3);
        if (kind == 3 && p->n < 3) kind = p->n;
        if (kind == 2 && p->n < 2) kind = 1;
        pick_vars(p->n, kind, v);
        if (kind == 1) { random_table(t, 2, isint); add(p, 1, v, t); continue; }
        if (kind == 2) {
            if (mode == 0) { random_table(t, 4, isint); add(p, 2, v, t); }
            else {
                /* split a regular table S into two (likely non-regular) halves */
                regular2(t, isint);
                random_table(u, 4, isint);
                add(p, 2, v, u);
                for (a = 0; a < 4; a++) u[a] = t[a] - u[a];
                add(p, 2, v, u);
            }
            continue;
        }
        /* triples */
        random_table(t, 8, isint);
        if (mode >= 1) {
            /* make the triple's own projections regular often, else compensate with
             * pairwise terms on its pairs so that only the sum is regular */
            double c, bxy, bxz, byz;
            c = t[7] - t[6] - t[5] - t[3] + t[4] + t[2] + t[1] - t[0];
            bxy = t[6] - t[4] - t[2] + t[0];
            bxz = t[5] - t[4] - t[1] + t[0];
            byz = t[3] - t[2] - t[1] + t[0];
            add(p, 3, v, t);
            {
                double need[3], cp = c > 0 ? c : 0;
                int pv[3][2];
                need[0] = bxy + cp; need[1] = bxz + cp; need[2] = byz + cp;
                pv[0][0] = v[0]; pv[0][1] = v[1]; pv[1][0] = v[0]; pv[1][1] = v[2];
                pv[2][0] = v[1]; pv[2][1] = v[2];
                for (a = 0; a < 3; a++) {
                    double slack = (mode == 2 || mode == 5) ? 0.0 : (isint ? (double)irand(0, 3) : drand01() * 2);
                    double tt[4];
                    if (mode == 4 && a == 0) slack = -(isint ? 1.0 : 0.5); /* just non-regular */
                    /* add a pairwise term with b = -(need + slack), spread over entries */
                    random_table(tt, 4, isint);
                    {
                        double bq = tt[0] + tt[3] - tt[1] - tt[2];
                        tt[3] += -(need[a] + slack) - bq;
                    }
                    add(p, 2, pv[a], tt);
                }
            }
        } else {
            add(p, 3, v, t);
        }
    }
    if (irand(0, 3) == 0) { /* a constant-ish unary on a random var */
        v[0] = irand(0, p->n - 1);
        random_table(t, 2, isint);
        add(p, 1, v, t);
    }
}

static gcut_status load(gcut_energy *e, const prob *p)
{
    int k;
    gcut_status rc;
    if ((rc = gcut_energy_add_vars(e, p->n, NULL)) != GCUT_OK) return rc;
    for (k = 0; k < p->nt; k++) {
        const term *t = &p->T[k];
        if (t->k == 1) rc = gcut_energy_add_term1(e, t->v[0], t->t[0], t->t[1]);
        else if (t->k == 2) rc = gcut_energy_add_term2(e, t->v[0], t->v[1], t->t);
        else rc = gcut_energy_add_term3(e, t->v[0], t->v[1], t->v[2], t->t);
        if (rc != GCUT_OK) return rc;
    }
    for (k = 0; k < p->nh1; k++)
        if ((rc = gcut_energy_add_hard1(e, p->h1v[k], p->h1a[k])) != GCUT_OK) return rc;
    for (k = 0; k < p->nh2; k++)
        if ((rc = gcut_energy_add_hard2(e, p->h2x[k], p->h2y[k], p->h2a[k], p->h2b[k])) != GCUT_OK) return rc;
    return GCUT_OK;
}

/* sec. 3.7 graph size from the brute-force table: Moebius coefficients. */
static void expected_size(const prob *p, const double *E, long *nodes, long *edges)
{
    int i, j, k, n = p->n;
    static double c3[MAXV][MAXV][MAXV];
    long aux = 0, ed = 0;
    for (i = 0; i < n; i++) for (j = i + 1; j < n; j++) for (k = j + 1; k < n; k++) {
        int bi = 1 << i, bj = 1 << j, bk = 1 << k;
        double c = E[bi | bj | bk] - E[bi | bj] - E[bi | bk] - E[bj | bk] + E[bi] + E[bj] + E[bk] - E[0];
        c3[i][j][k] = c;
        if (c != 0) aux++;
    }
    for (i = 0; i < n; i++) for (j = i + 1; j < n; j++) {
        int bi = 1 << i, bj = 1 << j;
        double b = E[bi | bj] - E[bi] - E[bj] + E[0];
        for (k = 0; k < n; k++) {
            double c;
            if (k == i || k == j) continue;
            if (k < i) c = c3[k][i][j]; else if (k < j) c = c3[i][k][j]; else c = c3[i][j][k];
            if (c > 0) b += c;
        }
        if (b != 0) ed++;
    }
    *nodes = n + aux;
    *edges = ed + 3 * aux;
}

/* ---- 1. random energies ------------------------------------------------------------ */
static long boundary_count;
static void test_random(int count, int isint, long *nreg, long *nnonreg, long *nsplit)
{
    static prob P;
    static double E[1 << MAXV];
    static unsigned char X[MAXV];
    int it;
    char want[128];
    long *nboundary = &boundary_count;
    for (it = 0; it < count; it++) {
        gcut_energy *e = NULL;
        gcut_status rc;
        double ex, bex, mn, val, ev;
        int wi, wj, x, bestx = 0, k, indiv_nonreg = 0;
        gcut_index gx, gy, gn, ge;
        unsigned long seed_here = rng_s;
        gen(&P, isint);
        table(&P, E, NULL);
        for (k = 0; k < P.nt; k++) {
            const term *t = &P.T[k];
            if (t->k == 2 && t->t[0] + t->t[3] > t->t[1] + t->t[2]) indiv_nonreg = 1;
            if (t->k == 3) {
                const double *q = t->t;
                if (q[0] + q[3] > q[1] + q[2] || q[4] + q[7] > q[5] + q[6] ||
                    q[0] + q[5] > q[1] + q[4] || q[2] + q[7] > q[3] + q[6] ||
                    q[0] + q[6] > q[2] + q[4] || q[1] + q[7] > q[3] + q[5]) indiv_nonreg = 1;
            }
        }
        bex = P.n >= 2 ? brute_excess(&P, E, &wi, &wj) : 0.0;
        rc = gcut_energy_create(&e, 0, 0, NULL);
        CHECK(rc == GCUT_OK, "create");
        if (isint) gcut_energy_set_option(e, GCUT_ENERGY_OPT_TOLERANCE, 0.0);
        rc = load(e, &P);
        CHECK(rc == GCUT_OK, "load it=%d: %s", it, gcut_energy_errmsg(e));
        rc = gcut_energy_check_excess(e, &ex, &gx, &gy);
        if (!isint && fabs(bex) < 1e-6) {
            /* at the boundary up to rounding: either verdict is acceptable, but an
             * accepted energy must still be minimized to brute-force accuracy */
            (*nboundary)++;
            if (rc == GCUT_OK) {
                mn = HUGE_VAL;
                for (x = 0; x < (1 << P.n); x++) if (E[x] < mn) mn = E[x];
                rc = gcut_energy_minimize(e, 0, &val);
                CHECK(rc == GCUT_OK && fabs(val - mn) <= 1e-6 * (1 + fabs(mn)), "boundary min %g vs %g", val, mn);
            }
            gcut_energy_free(e);
            continue;
        }
        if (bex > 0) {
            (*nnonreg)++;
            CHECK(rc == GCUT_ENOTREGULAR, "it=%d seed=%lu: brute excess %g but verdict %d", it, seed_here, bex, rc);
            CHECK(isint ? ex == bex : fabs(ex - bex) <= 1e-9 * (1 + fabs(bex)),
                  "it=%d: excess %g vs brute %g", it, ex, bex);
            if (isint && P.n >= 2) {
                /* the named pair really has that excess */
                int bi = 1 << gx, bj = 1 << gy;
                double q = -HUGE_VAL;
                for (x = 0; x < (1 << P.n); x++) {
                    double r;
                    if (x & (bi | bj)) continue;
                    r = E[x] + E[x | bi | bj] - E[x | bi] - E[x | bj];
                    if (r > q) q = r;
                }
                CHECK(q == ex, "it=%d: named pair x%d,x%d has excess %g not %g", it, (int)gx, (int)gy, q, ex);
                sprintf(want, "x%d,x%d: E00+E11 exceeds E01+E10 by %.10g", (int)gx, (int)gy, ex);
                CHECK(strncmp(gcut_energy_errmsg(e), want, strlen(want)) == 0, "msg '%s' want '%s'",
                      gcut_energy_errmsg(e), want);
            }
            rc = gcut_energy_minimize(e, 0, &val);
            CHECK(rc == GCUT_ENOTREGULAR, "minimize of non-regular gave %d", rc);
            gcut_energy_free(e);
            continue;
        }
        (*nreg)++;
        if (indiv_nonreg) (*nsplit)++;
        CHECK(rc == GCUT_OK, "it=%d seed=%lu: brute excess %g but verdict %d: %s", it, seed_here, bex, rc,
              gcut_energy_errmsg(e));
        mn = HUGE_VAL;
        for (x = 0; x < (1 << P.n); x++) if (E[x] < mn) { mn = E[x]; bestx = x; }
        (void)bestx;
        rc = gcut_energy_minimize(e, 0, &val);
        CHECK(rc == GCUT_OK, "it=%d minimize: %s", it, gcut_energy_errmsg(e));
        if (rc == GCUT_OK) {
            int xs = 0;
            for (k = 0; k < P.n; k++) {
                int b = gcut_energy_value(e, k);
                CHECK(b == 0 || b == 1, "value");
                X[k] = (unsigned char)b;
                if (b == 1) xs |= 1 << k;
            }
            CHECK(isint ? val == mn : fabs(val - mn) <= 1e-9 * (1 + fabs(mn)),
                  "it=%d seed=%lu: min %g vs brute %g", it, seed_here, val, mn);
            CHECK(isint ? E[xs] == mn : fabs(E[xs] - mn) <= 1e-9 * (1 + fabs(mn)),
                  "it=%d: E(minimizer) %g vs brute %g", it, E[xs], mn);
            gcut_energy_evaluate(e, X, (size_t)P.n, &ev);
            CHECK(isint ? ev == E[xs] : fabs(ev - E[xs]) <= 1e-9 * (1 + fabs(mn)), "evaluate %g vs %g", ev, E[xs]);
            if (isint) {
                long en, ee;
                expected_size(&P, E, &en, &ee);
                gcut_energy_graph_size(e, &gn, &ge);
                CHECK(gn == en && ge == ee, "it=%d: graph %ld nodes %ld edges, sec. 3.7 says %ld, %ld",
                      it, (long)gn, (long)ge, en, ee);
            }
        }
        gcut_energy_free(e);
    }
}

/* ---- 2. reuse trees ---------------------------------------------------------------- */
static void test_reuse(int count)
{
    static prob P, Q;
    static double E[1 << MAXV];
    int it, round;
    long done = 0;
    for (it = 0; it < count; it++) {
        gcut_energy *e = NULL;
        double val, val2, mn;
        int x;
        gcut_status rc;
        do { gen(&P, 1); table(&P, E, NULL); } while (P.n >= 2 && brute_excess(&P, E, &x, &x) > 0);
        gcut_energy_create(&e, 0, 0, NULL);
        gcut_energy_set_option(e, GCUT_ENERGY_OPT_TOLERANCE, 0.0);
        load(e, &P);
        rc = gcut_energy_minimize(e, 0, &val);
        CHECK(rc == GCUT_OK, "reuse first minimize %s", gcut_energy_errmsg(e));
        for (round = 0; round < 4; round++) {
            /* add terms: a few random regular additions, sometimes the negation of an
             * old term (removal), sometimes a new variable */
            int k, nadd = irand(1, 5), start = P.nt, w;
            Q = P;
            if (Q.n < MAXV && irand(0, 2) == 0) {
                int v[1]; double t[2];
                gcut_energy_add_vars(e, 1, NULL);
                Q.n++;
                v[0] = Q.n - 1; random_table(t, 2, 1);
                add(&Q, 1, v, t);
            }
            for (k = 0; k < nadd; k++) {
                int v[3]; double t[8];
                int kind = irand(1, 4);
                if (kind == 4 && P.nt > 0) { /* remove an old term */
                    term old = P.T[irand(0, P.nt - 1)];
                    for (w = 0; w < (1 << old.k); w++) old.t[w] = -old.t[w];
                    add(&Q, old.k, old.v, old.t);
                    continue;
                }
                if (kind > Q.n) kind = Q.n;
                if (kind == 4) kind = 1;
                pick_vars(Q.n, kind, v);
                if (kind == 1) random_table(t, 2, 1);
                else if (kind == 2) regular2(t, 1);
                else { random_table(t, 8, 1); }
                add(&Q, kind, v, t);
            }
            table(&Q, E, NULL);
            if (Q.n >= 2 && brute_excess(&Q, E, &x, &x) > 0) continue; /* keep P */
            for (k = start; k < Q.nt; k++) {
                const term *t = &Q.T[k];
                if (t->k == 1) gcut_energy_add_term1(e, t->v[0], t->t[0], t->t[1]);
                else if (t->k == 2) gcut_energy_add_term2(e, t->v[0], t->v[1], t->t);
                else gcut_energy_add_term3(e, t->v[0], t->v[1], t->v[2], t->t);
            }
            P = Q;
            rc = gcut_energy_minimize(e, GCUT_REUSE_TREES, &val);
            CHECK(rc == GCUT_OK, "reuse minimize: %s", gcut_energy_errmsg(e));
            mn = HUGE_VAL;
            for (x = 0; x < (1 << P.n); x++) if (E[x] < mn) mn = E[x];
            CHECK(val == mn, "it=%d round=%d: reuse min %g vs brute %g", it, round, val, mn);
            {
                gcut_energy *f = NULL;
                gcut_energy_create(&f, 0, 0, NULL);
                gcut_energy_set_option(f, GCUT_ENERGY_OPT_TOLERANCE, 0.0);
                load(f, &P);
                rc = gcut_energy_minimize(f, 0, &val2);
                CHECK(rc == GCUT_OK && val2 == val, "reuse %g vs fresh %g", val, val2);
                gcut_energy_free(f);
            }
            done++;
        }
        gcut_energy_free(e);
    }
    printf("reuse: %ld re-solves equal to brute force and to a fresh solve\n", done);
}

/* reuse on a larger grid: unary changes, new pairs, new triples, new variables;
 * fresh solves of the same term lists are the oracle */
typedef struct { int k, v[3]; double t[8]; } gterm;
static void add_g(gcut_energy *e, const gterm *g)
{
    if (g->k == 1) gcut_energy_add_term1(e, g->v[0], g->t[0], g->t[1]);
    else if (g->k == 2) gcut_energy_add_term2(e, g->v[0], g->v[1], g->t);
    else gcut_energy_add_term3(e, g->v[0], g->v[1], g->v[2], g->t);
}
static void test_reuse_grid(void)
{
    enum { W = 40, H = 30, MAXG = 20000 };
    static gterm G[MAXG];
    int ng = 0, round, k, nvar = W * H;
    gcut_energy *e = NULL;
    double val, val2;
    gcut_energy_create(&e, 0, 0, NULL);
    gcut_energy_set_option(e, GCUT_ENERGY_OPT_TOLERANCE, 0.0);
    gcut_energy_add_vars(e, nvar, NULL);
    for (k = 0; k < nvar; k++) { G[ng].k = 1; G[ng].v[0] = k; G[ng].t[0] = irand(-20, 20); G[ng].t[1] = irand(-20, 20); add_g(e, &G[ng++]); }
    for (k = 0; k < nvar; k++) {
        int x = k % W, y = k / W, w = irand(0, 12);
        if (x + 1 < W) { G[ng].k = 2; G[ng].v[0] = k; G[ng].v[1] = k + 1; G[ng].t[0] = G[ng].t[3] = 0; G[ng].t[1] = G[ng].t[2] = w; add_g(e, &G[ng++]); }
        if (y + 1 < H) { G[ng].k = 2; G[ng].v[0] = k; G[ng].v[1] = k + W; G[ng].t[0] = G[ng].t[3] = 0; G[ng].t[1] = G[ng].t[2] = w; add_g(e, &G[ng++]); }
    }
    CHECK(gcut_energy_minimize(e, 0, &val) == GCUT_OK, "grid first");
    for (round = 0; round < 12; round++) {
        gcut_energy *f = NULL;
        int nadd = irand(1, 300);
        if (round % 4 == 3) { gcut_energy_add_vars(e, 5, NULL); nvar += 5; }
        for (k = 0; k < nadd && ng < MAXG - 1; k++) {
            int kind = irand(1, 3), a;
            gterm *g = &G[ng];
            g->k = kind;
            if (kind == 1) { g->v[0] = irand(0, nvar - 1); g->t[0] = irand(-30, 30); g->t[1] = irand(-30, 30); }
            else if (kind == 2) {
                int x = irand(0, nvar - 2);
                g->v[0] = x; g->v[1] = irand(x + 1, nvar - 1);
                for (a = 0; a < 4; a++) g->t[a] = irand(-10, 10);
                if (g->t[0] + g->t[3] > g->t[1] + g->t[2]) g->t[3] -= g->t[0] + g->t[3] - g->t[1] - g->t[2];
            } else {
                /* regular cubic: negative cubic coefficient, regular pairwise parts */
                int x = irand(0, nvar - 3);
                g->v[0] = x; g->v[1] = x + 1; g->v[2] = x + 2;
                for (a = 0; a < 8; a++) g->t[a] = 0;
                g->t[7] = -irand(1, 9);
            }
            add_g(e, g);
            ng++;
        }
        CHECK(gcut_energy_minimize(e, GCUT_REUSE_TREES, &val) == GCUT_OK, "grid reuse: %s", gcut_energy_errmsg(e));
        gcut_energy_create(&f, 0, 0, NULL);
        gcut_energy_set_option(f, GCUT_ENERGY_OPT_TOLERANCE, 0.0);
        gcut_energy_add_vars(f, nvar, NULL);
        for (k = 0; k < ng; k++) add_g(f, &G[k]);
        CHECK(gcut_energy_minimize(f, 0, &val2) == GCUT_OK && val == val2, "grid round %d: reuse %g vs fresh %g",
              round, val, val2);
        gcut_energy_free(f);
    }
    gcut_energy_free(e);
    printf("reuse on a %dx%d grid: 12 re-solves equal to fresh solves\n", W, H);
}

/* ---- 3. hard constraints ------------------------------------------------------------ */
static void test_hard(int count)
{
    static prob P;
    static double E[1 << MAXV];
    static unsigned char F[1 << MAXV];
    int it, x, k;
    long infeasible = 0;
    for (it = 0; it < count; it++) {
        gcut_energy *e = NULL;
        double val, mn = HUGE_VAL;
        gcut_status rc;
        do { gen(&P, 1); table(&P, E, NULL); } while (P.n < 2 || brute_excess(&P, E, &x, &x) > 0);
        P.nh1 = irand(0, 2);
        for (k = 0; k < P.nh1; k++) { P.h1v[k] = irand(0, P.n - 1); P.h1a[k] = irand(0, 1); }
        P.nh2 = irand(0, 6);
        for (k = 0; k < P.nh2; k++) {
            int v[2];
            pick_vars(P.n, 2, v);
            P.h2x[k] = v[0]; P.h2y[k] = v[1]; P.h2a[k] = irand(0, 1); P.h2b[k] = 1 - P.h2a[k];
        }
        table(&P, E, F);
        for (x = 0; x < (1 << P.n); x++) if (F[x] && E[x] < mn) mn = E[x];
        gcut_energy_create(&e, 0, 0, NULL);
        rc = load(e, &P);
        CHECK(rc == GCUT_OK, "hard load %s", gcut_energy_errmsg(e));
        rc = gcut_energy_minimize(e, 0, &val);
        if (mn == HUGE_VAL) {
            infeasible++;
            CHECK(rc == GCUT_EINFINITE, "it=%d: infeasible but rc=%d", it, rc);
        } else {
            int xs = 0;
            CHECK(rc == GCUT_OK, "hard minimize rc=%d %s", rc, gcut_energy_errmsg(e));
            for (k = 0; k < P.n; k++) if (gcut_energy_value(e, k) == 1) xs |= 1 << k;
            CHECK(val == mn && F[xs] && E[xs] == mn, "it=%d: hard min %g vs brute %g", it, val, mn);
        }
        gcut_energy_free(e);
    }
    printf("hard constraints: %d energies (%ld infeasible)\n", count, infeasible);
}

/* Hard constraints make a pair regular whatever its finite part: forbidding (0,1)
 * or (1,0) of (x, y), or fixing x or y, turns E00+E11 > E01+E10 into a projection
 * with an infinite entry.  Random sums (often not regular) with hard constraints
 * put on some of their non-regular pairs: the verdict equals "every pair whose
 * worst projection of the finite part exceeds 0 carries a hard2 or a fixed
 * variable", and accepted ones minimize to the brute-force feasible minimum. */
static void test_hard_linear(int count)
{
    static prob P;
    static double E[1 << MAXV];
    static unsigned char F[1 << MAXV];
    int it, x, k, i, j;
    long accepted = 0, rejected = 0, rescued = 0;
    for (it = 0; it < count; it++) {
        gcut_energy *e = NULL;
        double val, mn = HUGE_VAL;
        gcut_status rc;
        int want_ok = 1, any_bad = 0, s;
        do { gen(&P, 1); } while (P.n < 2);
        P.nh1 = 0;
        P.nh2 = 0;
        table(&P, E, NULL);
        s = 1 << P.n;
        /* hard constraints on some of the non-regular pairs (and a few random ones) */
        for (i = 0; i < P.n; i++)
            for (j = i + 1; j < P.n; j++) {
                double w = -HUGE_VAL;
                int bi = 1 << i, bj = 1 << j;
                for (x = 0; x < s; x++) {
                    double q;
                    if (x & (bi | bj)) continue;
                    q = E[x] + E[x | bi | bj] - E[x | bi] - E[x | bj];
                    if (q > w) w = q;
                }
                if (w > 0) any_bad = 1;
                if (w > 0 && irand(0, 4) != 0 && P.nh2 < 8 && P.nh1 < 8) {
                    if (irand(0, 3) == 0) {
                        P.h1v[P.nh1] = irand(0, 1) ? i : j; P.h1a[P.nh1] = irand(0, 1); P.nh1++;
                    } else {
                        P.h2x[P.nh2] = i; P.h2y[P.nh2] = j; P.h2a[P.nh2] = irand(0, 1);
                        P.h2b[P.nh2] = 1 - P.h2a[P.nh2]; P.nh2++;
                    }
                } else if (w <= 0 && irand(0, 9) == 0 && P.nh2 < 8) {
                    P.h2x[P.nh2] = i; P.h2y[P.nh2] = j; P.h2a[P.nh2] = irand(0, 1);
                    P.h2b[P.nh2] = 1 - P.h2a[P.nh2]; P.nh2++;
                }
            }
        /* the expected verdict */
        for (i = 0; i < P.n && want_ok; i++)
            for (j = i + 1; j < P.n && want_ok; j++) {
                double w = -HUGE_VAL;
                int bi = 1 << i, bj = 1 << j, cover = 0;
                for (x = 0; x < s; x++) {
                    double q;
                    if (x & (bi | bj)) continue;
                    q = E[x] + E[x | bi | bj] - E[x | bi] - E[x | bj];
                    if (q > w) w = q;
                }
                for (k = 0; k < P.nh1; k++) if (P.h1v[k] == i || P.h1v[k] == j) cover = 1;
                for (k = 0; k < P.nh2; k++)
                    if ((P.h2x[k] == i && P.h2y[k] == j) || (P.h2x[k] == j && P.h2y[k] == i)) cover = 1;
                if (w > 0 && !cover) want_ok = 0;
            }
        table(&P, E, F);
        for (x = 0; x < s; x++) if (F[x] && E[x] < mn) mn = E[x];
        gcut_energy_create(&e, 0, 0, NULL);
        rc = load(e, &P);
        CHECK(rc == GCUT_OK, "hard-linear load %s", gcut_energy_errmsg(e));
        rc = gcut_energy_minimize(e, 0, &val);
        if (!want_ok) {
            rejected++;
            CHECK(rc == GCUT_ENOTREGULAR, "it=%d: not regular but rc=%d", it, rc);
        } else if (mn == HUGE_VAL) {
            CHECK(rc == GCUT_EINFINITE, "it=%d: infeasible but rc=%d (%s)", it, rc, gcut_energy_errmsg(e));
        } else {
            int xs = 0;
            accepted++;
            if (any_bad) rescued++;
            CHECK(rc == GCUT_OK, "it=%d: regular with its hard constraints, rc=%d %s", it, rc,
                  gcut_energy_errmsg(e));
            for (k = 0; k < P.n; k++) if (gcut_energy_value(e, k) == 1) xs |= 1 << k;
            CHECK(rc != GCUT_OK || (val == mn && F[xs] && E[xs] == mn),
                  "it=%d: hard-linear min %g vs brute %g", it, val, mn);
            /* one more (any) table on a constrained pair, re-solved from the flow */
            if (rc == GCUT_OK && P.nh2 > 0 && P.nt < MAXT) {
                double t[4];
                int v2[2];
                k = irand(0, P.nh2 - 1);
                v2[0] = P.h2x[k]; v2[1] = P.h2y[k];
                random_table(t, 4, 1);
                add(&P, 2, v2, t);
                table(&P, E, F);
                mn = HUGE_VAL;
                for (x = 0; x < s; x++) if (F[x] && E[x] < mn) mn = E[x];
                CHECK(gcut_energy_add_term2(e, v2[0], v2[1], t) == GCUT_OK, "add_term2");
                rc = gcut_energy_minimize(e, GCUT_REUSE_TREES, &val);
                xs = 0;
                for (k = 0; k < P.n; k++) if (gcut_energy_value(e, k) == 1) xs |= 1 << k;
                CHECK(rc == GCUT_OK && val == mn && F[xs] && E[xs] == mn,
                      "it=%d: hard-linear re-solve rc=%d min %g vs brute %g (%s)", it, rc, val, mn,
                      gcut_energy_errmsg(e));
            }
        }
        gcut_energy_free(e);
    }
    CHECK(rescued > count / 20 && rejected > count / 20, "hard-linear mix too thin (%ld rescued, %ld rejected)",
          rescued, rejected);
    printf("hard constraints on non-regular pairs: %d energies (%ld accepted, %ld of them regular only "
           "through their hard constraints; %ld not regular)\n", count, accepted, rescued, rejected);
}

/* ---- 4. OOM loop -------------------------------------------------------------------- */
typedef struct { long count, fail_at; size_t live; } fault;
static void *fa_alloc(void *ud, size_t n)
{
    fault *f = (fault *)ud;
    void *p;
    if (f->fail_at >= 0 && f->count++ == f->fail_at) return NULL;
    p = malloc(n);
    if (p) f->live += n;
    return p;
}
static void *fa_realloc(void *ud, void *p, size_t o, size_t n)
{
    fault *f = (fault *)ud;
    void *q;
    if (f->fail_at >= 0 && f->count++ == f->fail_at) return NULL;
    q = realloc(p, n);
    if (q) f->live = f->live - o + n;
    return q;
}
static void fa_free(void *ud, void *p, size_t n)
{
    fault *f = (fault *)ud;
    if (p) f->live -= n;
    free(p);
}

static void test_oom(void)
{
    static prob P;
    static double E[1 << MAXV];
    fault f;
    gcut_allocator A;
    long k, calls = 0;
    int x, ok_runs = 0;
    double mn = HUGE_VAL;
    A.alloc = fa_alloc; A.realloc = fa_realloc; A.free = fa_free; A.ud = &f;
    do { gen(&P, 1); table(&P, E, NULL); } while (P.n < 10 || P.nt < 20 || brute_excess(&P, E, &x, &x) > 0);
    for (x = 0; x < (1 << P.n); x++) if (E[x] < mn) mn = E[x];
    for (k = 0; k < 100000; k++) {
        gcut_energy *e = NULL;
        gcut_status rc;
        double val;
        int t, hit = 0;
        f.count = 0; f.fail_at = k; f.live = 0;
        rc = gcut_energy_create(&e, 0, 0, &A);
        if (rc == GCUT_ENOMEM) { CHECK(f.live == 0, "leak after failed create"); continue; }
        /* every call: on ENOMEM retry once (the failure is one-shot) -- the retried
         * call must then succeed, proving the failed call left e unchanged */
        rc = gcut_energy_add_vars(e, P.n, NULL);
        if (rc == GCUT_ENOMEM) { hit = 1; rc = gcut_energy_add_vars(e, P.n, NULL); }
        CHECK(rc == GCUT_OK, "add_vars retry");
        for (t = 0; t < P.nt; t++) {
            const term *T = &P.T[t];
            int r2;
            for (r2 = 0; r2 < 2; r2++) {
                if (T->k == 1) rc = gcut_energy_add_term1(e, T->v[0], T->t[0], T->t[1]);
                else if (T->k == 2) rc = gcut_energy_add_term2(e, T->v[0], T->v[1], T->t);
                else rc = gcut_energy_add_term3(e, T->v[0], T->v[1], T->v[2], T->t);
                if (rc != GCUT_ENOMEM) break;
                hit = 1;
            }
            CHECK(rc == GCUT_OK, "term retry rc=%d", rc);
        }
        rc = gcut_energy_minimize(e, 0, &val);
        if (rc == GCUT_ENOMEM) { hit = 1; rc = gcut_energy_minimize(e, 0, &val); }
        CHECK(rc == GCUT_OK && val == mn, "oom k=%ld: rc=%d val=%g brute %g (%s)", k, rc, val, mn,
              gcut_energy_errmsg(e));
        rc = gcut_energy_minimize(e, GCUT_REUSE_TREES, &val);
        if (rc == GCUT_ENOMEM) { hit = 1; rc = gcut_energy_minimize(e, 0, &val); }
        CHECK(rc == GCUT_OK && val == mn, "oom reuse k=%ld rc=%d", k, rc);
        gcut_energy_free(e);
        CHECK(f.live == 0, "oom k=%ld: %lu bytes leaked", k, (unsigned long)f.live);
        calls++;
        if (!hit && f.count <= k) { ok_runs++; break; }
    }
    printf("oom: %ld injected failures, all recovered, no leaks\n", calls);
    CHECK(ok_runs == 1, "OOM loop did not terminate");
}

/* ---- 5. bad inputs, messages ------------------------------------------------------ */
static void test_bad(void)
{
    gcut_energy *e = NULL;
    double t4[4] = {0, 1, 1, 0}, t8[8] = {0}, v;
    double nan = 0.0, inf = HUGE_VAL;
    gcut_index id = -5;
    unsigned char xs[16];
    gcut_index xa[2] = {0, 1}, ya[2] = {1, 99};
    double tb[8] = {0, 1, 1, 0, 0, 1, 1, 0};
    nan = nan / nan;
    CHECK(gcut_energy_create(NULL, 0, 0, NULL) == GCUT_EINVAL, "create NULL");
    CHECK(gcut_energy_add_vars(NULL, 1, NULL) == GCUT_EINVAL, "NULL handle");
    CHECK(gcut_energy_minimize(NULL, 0, &v) == GCUT_EINVAL, "NULL handle");
    CHECK(gcut_energy_value(NULL, 0) == -1, "value NULL");
    CHECK(strlen(gcut_energy_errmsg(NULL)) > 0, "errmsg NULL");
    gcut_energy_free(NULL);
    CHECK(gcut_energy_create(&e, 4, 4, NULL) == GCUT_OK, "create");
    CHECK(gcut_energy_var_count(e) == 0, "hint vars not counted");
    CHECK(gcut_energy_add_vars(e, -1, NULL) == GCUT_EINVAL, "negative count");
    CHECK(gcut_energy_add_vars(e, 10, &id) == GCUT_OK && id == 0, "add_vars");
#ifndef GCUT_INDEX64
    CHECK(gcut_energy_add_vars(e, 0x7ffffffe, NULL) == GCUT_EOVERFLOW, "index overflow");
#endif
    CHECK(gcut_energy_var_count(e) == 10, "count unchanged");
    CHECK(gcut_energy_add_term1(e, 10, 0, 1) == GCUT_ERANGE, "range");
    CHECK(gcut_energy_add_term1(e, -1, 0, 1) == GCUT_ERANGE, "range neg");
    CHECK(strstr(gcut_energy_errmsg(e), "variable -1") != NULL, "msg '%s'", gcut_energy_errmsg(e));
    CHECK(gcut_energy_add_term1(e, 0, nan, 1) == GCUT_EINVAL, "nan");
    CHECK(gcut_energy_add_term1(e, 0, 0, inf) == GCUT_EINVAL, "inf");
    CHECK(gcut_energy_add_term1(e, 0, 0, 1e101) == GCUT_EOVERFLOW, "huge");
    CHECK(gcut_energy_add_constant(e, nan) == GCUT_EINVAL, "nan const");
    CHECK(gcut_energy_add_term2(e, 3, 3, t4) == GCUT_EINVAL, "x==y");
    CHECK(gcut_energy_add_term2(e, 3, 4, NULL) == GCUT_EINVAL, "NULL table");
    t4[2] = nan;
    CHECK(gcut_energy_add_term2(e, 3, 4, t4) == GCUT_EINVAL, "nan table");
    t4[2] = 1;
    CHECK(gcut_energy_add_term3(e, 1, 2, 1, t8) == GCUT_EINVAL, "not distinct");
    CHECK(gcut_energy_add_term3(e, 1, 2, 11, t8) == GCUT_ERANGE, "range3");
    CHECK(gcut_energy_add_terms2(e, 2, xa, ya, tb) == GCUT_ERANGE, "bulk range");
    CHECK(strstr(gcut_energy_errmsg(e), "add_terms2[1]") != NULL, "bulk msg '%s'", gcut_energy_errmsg(e));
    CHECK(gcut_energy_add_terms2(e, 2, xa, NULL, tb) == GCUT_EINVAL, "bulk NULL");
    CHECK(gcut_energy_add_hard2(e, 1, 2, 1, 1) == GCUT_ENOTREGULAR, "hard 11");
    CHECK(gcut_energy_add_hard1(e, 1, 2) == GCUT_EINVAL, "hard value");
    CHECK(gcut_energy_minimize(e, 99, &v) == GCUT_EINVAL, "flags");
    CHECK(gcut_energy_set_option(e, GCUT_ENERGY_OPT_TOLERANCE, -1) == GCUT_EINVAL, "tol");
    CHECK(gcut_energy_set_option(e, GCUT_ENERGY_OPT_TOLERANCE, nan) == GCUT_EINVAL, "tol nan");
    CHECK(gcut_energy_set_option(e, 77, 1) == GCUT_EINVAL, "option");
    CHECK(gcut_energy_get_values(e, xs, 10) == GCUT_EMISUSE, "values before minimize");
    CHECK(gcut_energy_value(e, 0) == -1, "value before minimize");
    CHECK(gcut_energy_evaluate(e, xs, 3, &v) == GCUT_EINVAL, "evaluate n");
    CHECK(gcut_energy_graph_size(e, NULL, NULL) == GCUT_EMISUSE, "graph size before");
    /* nothing above changed the (zero) energy */
    memset(xs, 1, sizeof xs);
    CHECK(gcut_energy_evaluate(e, xs, 10, &v) == GCUT_OK && v == 0, "unchanged energy %g", v);
    xs[7] = 2;
    CHECK(gcut_energy_evaluate(e, xs, 10, &v) == GCUT_EINVAL && strstr(gcut_energy_errmsg(e), "x7 = 2") != NULL,
          "evaluate with a 2: %s", gcut_energy_errmsg(e));
    gcut_energy_free(e);

    /* the message of the brief, and usability after ENOTREGULAR */
    e = NULL;
    gcut_energy_create(&e, 0, 0, NULL);
    gcut_energy_add_vars(e, 8, NULL);
    {
        double a[4] = {1.5, 0, 0, 1};   /* E00+E11 - E01-E10 = 2.5 */
        double fix[4] = {0, 2, 1, 0};   /* -3 */
        double t3[8] = {0, 0, 0, 0, 0, 0, 0, -1}; /* cubic -1 on (3,5,7), harmless */
        CHECK(gcut_energy_add_term2(e, 7, 3, a) == GCUT_OK, "add");
        CHECK(gcut_energy_add_term3(e, 3, 5, 7, t3) == GCUT_OK, "add3");
        CHECK(gcut_energy_minimize(e, 0, &v) == GCUT_ENOTREGULAR, "not regular");
        CHECK(strcmp(gcut_energy_errmsg(e), "x3,x7: E00+E11 exceeds E01+E10 by 2.5") == 0,
              "msg '%s'", gcut_energy_errmsg(e));
        CHECK(gcut_energy_add_term2(e, 3, 7, fix) == GCUT_OK, "fix");
        CHECK(gcut_energy_minimize(e, GCUT_REUSE_TREES, &v) == GCUT_OK, "usable after: %s",
              gcut_energy_errmsg(e));
        {
            unsigned char best[8];
            double bv = HUGE_VAL, w;
            int x, k;
            for (x = 0; x < 256; x++) {
                for (k = 0; k < 8; k++) best[k] = (unsigned char)((x >> k) & 1);
                gcut_energy_evaluate(e, best, 8, &w);
                if (w < bv) bv = w;
            }
            CHECK(v == bv, "min %g vs %g", v, bv);
        }
        /* a positive cubic part makes the pair non-regular by its amount */
        t3[7] = 3; /* total cubic +2 on (3,5,7): pairs (3,5),(5,7) have excess 2 */
        gcut_energy_add_term3(e, 7, 5, 3, t3);
        CHECK(gcut_energy_minimize(e, 0, &v) == GCUT_ENOTREGULAR, "cubic not regular");
        CHECK(strstr(gcut_energy_errmsg(e), "by 2 (and 2 more pairs)") != NULL, "msg '%s'",
              gcut_energy_errmsg(e));
    }
    gcut_energy_free(e);

    /* tolerance: a rounding-level excess is accepted with the default, refused exactly */
    e = NULL;
    gcut_energy_create(&e, 0, 0, NULL);
    gcut_energy_add_vars(e, 2, NULL);
    {
        double a[4] = {0.1, 0, 0, 0.2}, b[4] = {0, 0.3, 0, 0}; /* 0.1+0.2-0.3 = 5.55e-17 */
        gcut_energy_add_term2(e, 0, 1, a);
        gcut_energy_add_term2(e, 0, 1, b);
        CHECK(gcut_energy_check(e) == GCUT_OK, "tolerance default");
        gcut_energy_set_option(e, GCUT_ENERGY_OPT_TOLERANCE, 0.0);
        CHECK(gcut_energy_check(e) == GCUT_ENOTREGULAR, "tolerance 0");
        gcut_energy_set_option(e, GCUT_ENERGY_OPT_TOLERANCE, 1e-9);
        CHECK(gcut_energy_minimize(e, 0, &v) == GCUT_OK, "min with tol");
    }
    gcut_energy_free(e);

    /* integer tables: sums are exact, so the tolerance forgives nothing.  Sum
     * [1,0,0,1] (excess 2) from two large integer tables: it used to be accepted
     * (2 <= 1e-9 * 4e9) and minimized to 1 at x = 11, while the minimum is 0 */
    gcut_energy_create(&e, 0, 0, NULL);
    gcut_energy_add_vars(e, 4, NULL);
    {
        double a[4] = {0, 0, 0, -1e9}, b[4] = {1, 0, 0, 1e9 + 1};
        double ex = 0;
        gcut_index x = -1, y = -1;
        gcut_energy_add_term2(e, 0, 1, a);
        gcut_energy_add_term2(e, 0, 1, b);
        CHECK(gcut_energy_check_excess(e, &ex, &x, &y) == GCUT_ENOTREGULAR && ex == 2 && x == 0 &&
                  y == 1, "integer sum not regular by 2: excess %g at x%ld,x%ld", ex, (long)x, (long)y);
        CHECK(strstr(gcut_energy_errmsg(e), "x0,x1: E00+E11 exceeds E01+E10 by 2") != NULL,
              "message: %s", gcut_energy_errmsg(e));
        CHECK(gcut_energy_minimize(e, 0, &v) == GCUT_ENOTREGULAR, "integer sum minimized");
    }
    gcut_energy_reset(e);
    gcut_energy_add_vars(e, 4, NULL);
    {
        /* a forgiven (fractional, rounding-sized) excess on (x0,x1) and a real one on
         * (x2,x3): the verdict and the message name (x2,x3); with only the first,
         * OK and an excess of 0 */
        double a[4] = {0.1, 0, 0, 0.2}, b[4] = {0, 0.3, 0, 0}, c[4] = {1, 0, 0, 0.5};
        double ex = -1;
        gcut_index x = -1, y = -1;
        gcut_energy_add_term2(e, 0, 1, a);
        gcut_energy_add_term2(e, 0, 1, b);
        CHECK(gcut_energy_check_excess(e, &ex, &x, &y) == GCUT_OK && ex == 0,
              "forgiven excess reported as %g", ex);
        gcut_energy_add_term2(e, 2, 3, c);
        CHECK(gcut_energy_check_excess(e, &ex, &x, &y) == GCUT_ENOTREGULAR && ex == 1.5 && x == 2 &&
                  y == 3, "culprit x%ld,x%ld excess %g", (long)x, (long)y, ex);
        CHECK(strstr(gcut_energy_errmsg(e), "x2,x3: E00+E11 exceeds E01+E10 by 1.5") != NULL &&
                  strstr(gcut_energy_errmsg(e), "more pairs") == NULL,
              "message: %s", gcut_energy_errmsg(e));
    }
    gcut_energy_free(e);
}

int main(int argc, char **argv)
{
    int n = argc > 1 ? atoi(argv[1]) : 12000;
    long nreg = 0, nnon = 0, nsplit = 0, dreg = 0, dnon = 0, dsplit = 0;
    rng_s = argc > 2 ? strtoul(argv[2], NULL, 10) : 1;
    test_bad();
    test_random(n, 1, &nreg, &nnon, &nsplit);
    printf("random integer F3 energies: %d (%ld regular, %ld of them with individually non-regular terms; %ld not regular)\n",
           n, nreg, nsplit, nnon);
    test_random(n / 4, 0, &dreg, &dnon, &dsplit);
    printf("random double F3 energies: %d (%ld regular, %ld split; %ld not regular; %ld at the boundary up to rounding)\n",
           n / 4, dreg, dsplit, dnon, boundary_count);
    CHECK(nsplit >= n / 10 && nnon >= n / 10, "mix of cases too thin");
    test_reuse(n / 20 + 1);
    test_reuse_grid();
    test_hard(n / 10 + 1);
    test_hard_linear(n / 5 + 1);
    test_oom();
    if (failures) { printf("test_energy: %d FAILURES\n", failures); return 1; }
    printf("test_energy: all passed\n");
    return 0;
}
