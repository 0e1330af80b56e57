/*
 * test_opt.c -- tests of the optional modules (libgc/opt/): ordered and two-thread
 * solves against the serial BK solve and an independent Edmonds-Karp oracle, cut
 * validity from the original capacities, re-solves after ordered/parallel solves,
 * memory planning (measured vs estimated) and limits, bad input.
 *
 *   test_opt [N_RANDOM [SEED]]
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "gcut.h"
#include "gcut_opt.h"

static int failures = 0;
#define CHECK(c, ...)                                                                   \
    do {                                                                                \
        if (!(c)) {                                                                     \
            failures++;                                                                 \
            fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__);                        \
            fprintf(stderr, __VA_ARGS__);                                               \
            fprintf(stderr, "\n");                                                      \
            if (failures > 20) exit(1);                                                 \
        }                                                                               \
    } while (0)

static unsigned long rng_state = 1;
static unsigned rnd(unsigned k)
{
    rng_state = rng_state * 6364136223846793005UL + 1442695040888963407UL;
    return (unsigned)((rng_state >> 33) % k);
}

/* A problem kept as arrays (the original capacities) */
typedef struct prob {
    int n, m;
    int *u, *v;
    double *c, *r, *ts, *tt;
} prob;

static void prob_free(prob *p)
{
    free(p->u); free(p->v); free(p->c); free(p->r); free(p->ts); free(p->tt);
}

static void prob_alloc(prob *p, int n, int m)
{
    p->n = n;
    p->m = 0;
    p->u = calloc((size_t)m + 1, sizeof(int));
    p->v = calloc((size_t)m + 1, sizeof(int));
    p->c = calloc((size_t)m + 1, sizeof(double));
    p->r = calloc((size_t)m + 1, sizeof(double));
    p->ts = calloc((size_t)n + 1, sizeof(double));
    p->tt = calloc((size_t)n + 1, sizeof(double));
}

static void add(prob *p, int u, int v, double c, double r)
{
    p->u[p->m] = u; p->v[p->m] = v; p->c[p->m] = c; p->r[p->m] = r; p->m++;
}

static gcut_graph *build(const prob *p, const int *perm)
{
    gcut_graph *g;
    int k;
    if (gcut_graph_create(&g, p->n, p->m, NULL) != GCUT_OK) return NULL;
    gcut_graph_add_nodes(g, p->n, NULL);
    for (k = 0; k < p->m; k++) {
        int u = perm ? perm[p->u[k]] : p->u[k], v = perm ? perm[p->v[k]] : p->v[k];
        gcut_graph_add_edge(g, u, v, p->c[k], p->r[k], NULL);
    }
    for (k = 0; k < p->n; k++)
        gcut_graph_add_tweights(g, perm ? perm[k] : k, p->ts[k], p->tt[k]);
    return g;
}

/* cut capacity of the graph's segmentation, from the original capacities */
static double cut_capacity(const prob *p, gcut_graph *g, const int *perm)
{
    double s = 0;
    int k;
    for (k = 0; k < p->n; k++) {
        int side = gcut_graph_segment(g, perm ? perm[k] : k);
        if (side == GCUT_SINK) s += p->ts[k];
        else s += p->tt[k];
    }
    for (k = 0; k < p->m; k++) {
        int su = gcut_graph_segment(g, perm ? perm[p->u[k]] : p->u[k]);
        int sv = gcut_graph_segment(g, perm ? perm[p->v[k]] : p->v[k]);
        if (su == GCUT_SOURCE && sv == GCUT_SINK) s += p->c[k];
        if (su == GCUT_SINK && sv == GCUT_SOURCE) s += p->r[k];
    }
    return s;
}

/* Independent oracle: Edmonds-Karp on a dense matrix (small n only). */
static double edmonds_karp(const prob *p)
{
    int N = p->n + 2, S = p->n, T = p->n + 1, k, i;
    double *cap = calloc((size_t)N * N, sizeof(double)), flow = 0;
    int *prev = malloc(sizeof(int) * N), *q = malloc(sizeof(int) * N);
    for (k = 0; k < p->m; k++) {
        cap[p->u[k] * N + p->v[k]] += p->c[k];
        cap[p->v[k] * N + p->u[k]] += p->r[k];
    }
    for (k = 0; k < p->n; k++) {
        cap[S * N + k] += p->ts[k];
        cap[k * N + T] += p->tt[k];
    }
    for (;;) {
        int h = 0, t = 0;
        double d = HUGE_VAL;
        for (i = 0; i < N; i++) prev[i] = -1;
        prev[S] = S;
        q[t++] = S;
        while (h < t && prev[T] < 0) {
            int x = q[h++];
            for (i = 0; i < N; i++)
                if (prev[i] < 0 && cap[x * N + i] > 0) { prev[i] = x; q[t++] = i; }
        }
        if (prev[T] < 0) break;
        for (i = T; i != S; i = prev[i]) if (cap[prev[i] * N + i] < d) d = cap[prev[i] * N + i];
        for (i = T; i != S; i = prev[i]) { cap[prev[i] * N + i] -= d; cap[i * N + prev[i]] += d; }
        flow += d;
    }
    free(cap); free(prev); free(q);
    return flow;
}

static void random_prob(prob *p, int n, int m)
{
    int k;
    /* half of the graphs get half-integer capacities (exact in binary): they are not
       integer-valued, which selects the copying variant of the two-thread solve */
    double sc = rnd(2) ? 0.5 : 1.0;
    prob_alloc(p, n, m);
    for (k = 0; k < m; k++) {
        int u = (int)rnd((unsigned)n), v = (int)rnd((unsigned)n);
        if (u == v) continue;
        add(p, u, v, sc * rnd(10), rnd(3) ? sc * rnd(10) : 0.0);
    }
    for (k = 0; k < n; k++) {
        if (rnd(3) == 0) p->ts[k] = sc * rnd(20);
        if (rnd(3) == 0) p->tt[k] = sc * rnd(20);
    }
}

/* grid: dims (w,h,d) with N4/N8 (d=1) or N6/N26 (d>1), segmentation-like capacities */
static void grid_prob(prob *p, int w, int h, int d, int full)
{
    int x, y, z, dx, dy, dz, n = w * h * d;
    prob_alloc(p, n, n * 13 + 1);
    for (z = 0; z < d; z++)
        for (y = 0; y < h; y++)
            for (x = 0; x < w; x++) {
                int i = (z * h + y) * w + x;
                double val = ((x - w / 2) * (x - w / 2) + (y - h / 2) * (y - h / 2) +
                              (z - d / 2) * (z - d / 2)) < (w * w) / 8 ? 1.0 : 0.0;
                double noise = (double)rnd(100) / 100.0;
                double like = val * 0.6 + noise * 0.4;
                if (like > 0.5) p->ts[i] = floor(20 * (like - 0.5));
                else p->tt[i] = floor(20 * (0.5 - like));
                for (dz = -1; dz <= 1; dz++)
                    for (dy = -1; dy <= 1; dy++)
                        for (dx = -1; dx <= 1; dx++) {
                            int x2 = x + dx, y2 = y + dy, z2 = z + dz, j, man;
                            if (d == 1 && dz != 0) continue;
                            man = abs(dx) + abs(dy) + abs(dz);
                            if (man == 0 || (!full && man != 1)) continue;
                            if (x2 < 0 || y2 < 0 || z2 < 0 || x2 >= w || y2 >= h || z2 >= d) continue;
                            j = (z2 * h + y2) * w + x2;
                            if (j <= i) continue;
                            add(p, i, j, (double)(1 + rnd(6)), (double)(1 + rnd(6)));
                        }
            }
}

static int *random_perm(int n)
{
    int *perm = malloc(sizeof(int) * (size_t)(n > 0 ? n : 1)), k;
    for (k = 0; k < n; k++) perm[k] = k;
    for (k = n - 1; k > 0; k--) {
        int j = (int)rnd((unsigned)k + 1), t = perm[k];
        perm[k] = perm[j];
        perm[j] = t;
    }
    return perm;
}

enum { M_SERIAL, M_BFS, M_AMD, M_METIS, M_AUTO, M_PAR, M_OPT_PAR, M_PLAIN_T2, M_PLAIN_BFS,
       M_PLAIN_AUTO, M_EIBFS_BFS, M_EIBFS_T2, M_COUNT };
static const char *mname[M_COUNT] = {"serial", "bfs", "amd", "metis", "auto", "parallel",
                                     "opt(threads=2)", "maxflow(threads=2)", "maxflow(order=bfs)",
                                     "maxflow(order=auto)", "maxflow(eibfs, order=bfs)",
                                     "maxflow(eibfs, threads=2)"};

static gcut_status solve(gcut_graph *g, int method, double *flow)
{
    switch (method) {
    case M_SERIAL: return gcut_graph_maxflow(g, 0, flow);
    case M_BFS: return gcut_graph_maxflow_ordered(g, GCUT_ORDER_BFS, flow, NULL);
    case M_AMD: return gcut_graph_maxflow_ordered(g, GCUT_ORDER_AMD, flow, NULL);
    case M_METIS: return gcut_graph_maxflow_ordered(g, GCUT_ORDER_METIS, flow, NULL);
    case M_AUTO: return gcut_graph_maxflow_ordered(g, GCUT_ORDER_AUTO, flow, NULL);
    case M_PAR: return gcut_graph_maxflow_parallel(g, 2, flow);
    /* the options through the plain entry point (graph.c's hook into libgc/opt) */
    case M_PLAIN_T2:
        gcut_graph_set_option(g, GCUT_OPT_THREADS, 2);
        return gcut_graph_maxflow(g, 0, flow);
    case M_PLAIN_BFS:
        gcut_graph_set_option(g, GCUT_OPT_ORDER, GCUT_ORDER_BFS);
        return gcut_graph_maxflow(g, 0, flow);
    case M_PLAIN_AUTO:
        gcut_graph_set_option(g, GCUT_OPT_ORDER, GCUT_ORDER_AUTO);
        return gcut_graph_maxflow(g, 0, flow);
    /* with the second algorithm, ordering and threads give way to its serial solve */
    case M_EIBFS_BFS:
        gcut_graph_set_option(g, GCUT_OPT_ALGORITHM, GCUT_ALGO_EIBFS);
        gcut_graph_set_option(g, GCUT_OPT_ORDER, GCUT_ORDER_BFS);
        return gcut_graph_maxflow(g, 0, flow);
    case M_EIBFS_T2:
        gcut_graph_set_option(g, GCUT_OPT_ALGORITHM, GCUT_ALGO_EIBFS);
        gcut_graph_set_option(g, GCUT_OPT_THREADS, 2);
        return gcut_graph_maxflow(g, 0, flow);
    default: {
        gcut_solve_info info;
        gcut_graph_set_option(g, GCUT_OPT_THREADS, 2);
        return gcut_graph_maxflow_opt(g, 0, flow, &info);
    }
    }
}

/* Check every method on p (ids permuted by perm if given); oracle flow if >= 0. */
static void check_all(const char *what, prob *p, const int *perm, double oracle, int resolve)
{
    double ref = -1, f;
    int meth;
    for (meth = 0; meth < M_COUNT; meth++) {
        gcut_graph *g;
        gcut_status st;
        if ((meth == M_AMD || meth == M_METIS) && !gcut_opt_available(meth == M_AMD ? GCUT_ORDER_AMD : GCUT_ORDER_METIS))
            continue;
        g = build(p, perm);
        CHECK(g != NULL, "%s: build", what);
        if (g == NULL) return;
        st = solve(g, meth, &f);
        CHECK(st == GCUT_OK, "%s %s: status %d (%s)", what, mname[meth], st, gcut_graph_errmsg(g));
        if (st != GCUT_OK) { gcut_graph_free(g); continue; }
        if (meth == M_SERIAL) ref = f;
        if (oracle >= 0) CHECK(f == oracle, "%s %s: flow %g, oracle %g", what, mname[meth], f, oracle);
        CHECK(f == ref, "%s %s: flow %g, serial %g", what, mname[meth], f, ref);
        CHECK(gcut_graph_flow(g) == f, "%s %s: gcut_graph_flow %g != %g", what, mname[meth],
              gcut_graph_flow(g), f);
        {
            double cc = cut_capacity(p, g, perm);
            CHECK(cc == f, "%s %s: cut capacity %g != flow %g", what, mname[meth], cc, f);
        }
        if (resolve && p->n > 0) {
            /* change some t-links, re-solve reusing the trees, compare with a fresh solve */
            int k, changes = 1 + (int)rnd(5);
            double f2, f3;
            prob q = *p;
            double *ts = malloc(sizeof(double) * (size_t)p->n), *tt = malloc(sizeof(double) * (size_t)p->n);
            memcpy(ts, p->ts, sizeof(double) * (size_t)p->n);
            memcpy(tt, p->tt, sizeof(double) * (size_t)p->n);
            for (k = 0; k < changes; k++) {
                int i = (int)rnd((unsigned)p->n);
                double ds = (double)rnd(8), dt = (double)rnd(8);
                gcut_graph_add_tweights(g, perm ? perm[i] : i, ds, dt);
                ts[i] += ds;
                tt[i] += dt;
            }
            st = gcut_graph_maxflow(g, GCUT_REUSE_TREES, &f2);
            CHECK(st == GCUT_OK, "%s %s: re-solve status %d", what, mname[meth], st);
            q.ts = ts;
            q.tt = tt;
            {
                gcut_graph *h = build(&q, perm);
                gcut_graph_maxflow(h, 0, &f3);
                CHECK(f2 == f3, "%s %s: re-solve %g != fresh %g", what, mname[meth], f2, f3);
                CHECK(cut_capacity(&q, g, perm) == f2, "%s %s: re-solve cut invalid", what, mname[meth]);
                gcut_graph_free(h);
            }
            free(ts);
            free(tt);
        }
        gcut_graph_free(g);
    }
}

/* The problem as DIMACS text (nodes 1..n, source n+1, sink n+2), read back by the
   core's reader, which lays the arcs out in the runtime CSR form: the two-thread solve
   and the ordered solves (BFS fused with the copy; AMD / METIS: a given permutation)
   then work on that form without converting it.  Flow and cut (through
   gcut_dimacs_node) against the reference, also through gcut_graph_maxflow's options
   and after a re-solve reusing the trees. */
static void check_dimacs(const char *what, const prob *p, double ref)
{
    size_t cap = 64 + (size_t)(p->m + 2 * p->n) * 48, len = 0;
    char *text = malloc(cap), err[256];
    int k, variant, na = 0;
    for (k = 0; k < p->m; k++) na += (p->c[k] > 0) + (p->r[k] > 0);
    for (k = 0; k < p->n; k++) na += (p->ts[k] > 0) + (p->tt[k] > 0);
    len += (size_t)sprintf(text + len, "p max %d %d\nn %d s\nn %d t\n", p->n + 2, na,
                           p->n + 1, p->n + 2);
    for (k = 0; k < p->m; k++) {
        if (p->c[k] > 0) len += (size_t)sprintf(text + len, "a %d %d %.17g\n", p->u[k] + 1, p->v[k] + 1, p->c[k]);
        if (p->r[k] > 0) len += (size_t)sprintf(text + len, "a %d %d %.17g\n", p->v[k] + 1, p->u[k] + 1, p->r[k]);
    }
    for (k = 0; k < p->n; k++) {
        if (p->ts[k] > 0) len += (size_t)sprintf(text + len, "a %d %d %.17g\n", p->n + 1, k + 1, p->ts[k]);
        if (p->tt[k] > 0) len += (size_t)sprintf(text + len, "a %d %d %.17g\n", k + 1, p->n + 2, p->tt[k]);
    }
    static const char *vname[6] = {"parallel", "maxflow(threads=2)", "ordered bfs",
                                   "maxflow(order=bfs)", "ordered amd", "ordered metis"};
    for (variant = 0; variant < 6; variant++) {
        gcut_graph *g = NULL;
        double f = -1, cc = 0;
        gcut_status st;
        if ((variant == 4 && !gcut_opt_available(GCUT_ORDER_AMD)) ||
            (variant == 5 && !gcut_opt_available(GCUT_ORDER_METIS)))
            continue;
        st = gcut_dimacs_parse(&g, text, len, "t.max", NULL, err, sizeof err);
        CHECK(st == GCUT_OK, "%s dimacs: %d %s", what, st, err);
        if (st != GCUT_OK) break;
        if (variant == 0) {
            st = gcut_graph_maxflow_parallel(g, 2, &f);
        } else if (variant == 1) {
            gcut_graph_set_option(g, GCUT_OPT_THREADS, 2);
            st = gcut_graph_maxflow(g, 0, &f);
        } else if (variant == 3) {
            gcut_graph_set_option(g, GCUT_OPT_ORDER, GCUT_ORDER_BFS);
            st = gcut_graph_maxflow(g, 0, &f);
        } else {
            st = gcut_graph_maxflow_ordered(g, variant == 2 ? GCUT_ORDER_BFS : variant == 4 ?
                                            GCUT_ORDER_AMD : GCUT_ORDER_METIS, &f, NULL);
        }
        CHECK(st == GCUT_OK && f == ref, "%s dimacs %s: %d flow %g, want %g", what,
              vname[variant], st, f, ref);
        for (k = 0; k < p->n; k++) {
            int sk = gcut_graph_segment(g, gcut_dimacs_graph_node(g, k + 1));
            cc += sk == GCUT_SINK ? p->ts[k] : p->tt[k];
        }
        for (k = 0; k < p->m; k++) {
            int su = gcut_graph_segment(g, gcut_dimacs_graph_node(g, p->u[k] + 1));
            int sv = gcut_graph_segment(g, gcut_dimacs_graph_node(g, p->v[k] + 1));
            if (su == GCUT_SOURCE && sv == GCUT_SINK) cc += p->c[k];
            if (su == GCUT_SINK && sv == GCUT_SOURCE) cc += p->r[k];
        }
        CHECK(cc == f, "%s dimacs: cut %g != flow %g", what, cc, f);
        if (variant != 0 && variant != 2 && p->n > 0) {
            /* a re-solve reusing the trees == a fresh serial solve of the changed graph */
            gcut_graph *h = NULL;
            double f2 = -1, f3 = -2;
            int i = (int)rnd((unsigned)p->n);
            gcut_dimacs_parse(&h, text, len, "t.max", NULL, err, sizeof err);
            gcut_graph_add_tweights(g, gcut_dimacs_graph_node(g, i + 1), 5, 0);
            gcut_graph_add_tweights(h, gcut_dimacs_graph_node(h, i + 1), 5, 0);
            st = gcut_graph_maxflow(g, GCUT_REUSE_TREES, &f2);
            gcut_graph_maxflow(h, 0, &f3);
            CHECK(st == GCUT_OK && f2 == f3, "%s dimacs %s: re-solve %g vs fresh %g", what,
                  vname[variant], f2, f3);
            gcut_graph_free(h);
        }
        gcut_graph_free(g);
    }
    free(text);
}

static void test_random(int count)
{
    int t;
    char what[64];
    for (t = 0; t < count; t++) {
        prob p;
        int n = 2 + (int)rnd(30), m = (int)rnd((unsigned)(n * 4 + 1));
        random_prob(&p, n, m);
        sprintf(what, "random #%d (n=%d m=%d)", t, n, p.m);
        check_all(what, &p, NULL, edmonds_karp(&p), t % 2 == 0);
        check_dimacs(what, &p, edmonds_karp(&p));
        prob_free(&p);
    }
}

static void test_grids(void)
{
    static const int cfg[][4] = {{64, 64, 1, 0}, {64, 64, 1, 1}, {200, 150, 1, 0},
                                 {16, 16, 16, 0}, {12, 12, 12, 1}, {40, 40, 40, 0}};
    int c;
    char what[96];
    for (c = 0; c < (int)(sizeof cfg / sizeof cfg[0]); c++) {
        prob p;
        int *perm;
        grid_prob(&p, cfg[c][0], cfg[c][1], cfg[c][2], cfg[c][3]);
        if (c % 2 == 1) { /* half-integer capacities: not integer-valued */
            int k;
            for (k = 0; k < p.m; k++) { p.c[k] *= 0.5; p.r[k] *= 0.5; }
            for (k = 0; k < p.n; k++) { p.ts[k] *= 0.5; p.tt[k] *= 0.5; }
        }
        sprintf(what, "grid %dx%dx%d %s", cfg[c][0], cfg[c][1], cfg[c][2], cfg[c][3] ? "full" : "N4/N6");
        check_all(what, &p, NULL, p.n <= 300 ? edmonds_karp(&p) : -1, 1);
        {
            gcut_graph *g0 = build(&p, NULL);
            double f0 = -1;
            gcut_graph_maxflow(g0, 0, &f0);
            check_dimacs(what, &p, f0);
            gcut_graph_free(g0);
        }
        perm = random_perm(p.n);
        strcat(what, " shuffled");
        check_all(what, &p, perm, -1, 1);
        free(perm);
        prob_free(&p);
    }
}

/* AUTO reorders a shuffled N8 grid and leaves a scan-order one alone (through both
   entry points), and leaves a shuffled N4 grid alone (< 5 arcs per node: ordering does
   not pay there); same flows either way. */
static void test_auto(void)
{
    int full;
    for (full = 1; full >= 0; full--) {
        prob p;
        int *perm, k;
        double f[2] = {0, 0};
        grid_prob(&p, 800, 600, 1, full); /* AUTO looks only at graphs beyond the caches */
        perm = random_perm(p.n);
        for (k = 0; k < 2; k++) {
            gcut_graph *g = build(&p, k ? perm : NULL);
            gcut_solve_info info;
            gcut_status st;
            int want = (k && full) ? GCUT_ORDER_BFS : GCUT_ORDER_NONE;
            gcut_graph_set_option(g, GCUT_OPT_ORDER, GCUT_ORDER_AUTO);
            st = gcut_graph_maxflow_opt(g, 0, &f[k], &info);
            CHECK(st == GCUT_OK, "auto %d: %d", k, st);
            CHECK(info.order_used == want, "auto on a %s N%d grid used order %d",
                  k ? "shuffled" : "scan-order", full ? 8 : 4, info.order_used);
            CHECK(info.order_seconds >= 0 && info.solve_seconds >= 0, "auto: times");
            CHECK(cut_capacity(&p, g, k ? perm : NULL) == f[k], "auto %d: cut", k);
            gcut_graph_free(g);
        }
        CHECK(f[0] == f[1], "auto: flows %g %g", f[0], f[1]);
        if (full) {
            /* AUTO is the default; with no memory for the copy it solves unordered */
            gcut_graph *g = build(&p, perm);
            gcut_solve_info info;
            double f2 = -1;
            gcut_status st;
            double order = -1;
            gcut_graph_get_option(g, GCUT_OPT_ORDER, &order);
            CHECK(order == GCUT_ORDER_AUTO, "default order %g", order);
            gcut_graph_set_option(g, GCUT_OPT_MEMORY_LIMIT, 1.2 * (double)gcut_graph_memory_used(g));
            st = gcut_graph_maxflow_opt(g, 0, &f2, &info);
            CHECK(st == GCUT_OK && f2 == f[0] && info.order_used == GCUT_ORDER_NONE,
                  "auto over the memory limit: %d, flow %g vs %g, order %d", st, f2, f[0],
                  info.order_used);
            CHECK(cut_capacity(&p, g, perm) == f2, "auto over the limit: cut");
            gcut_graph_free(g);
        }
        free(perm);
        prob_free(&p);
    }
}

/* The two-thread solve's other paths: a split crossed by many edges (serial fallback),
   a block [h,n) with infinite source and sink t-links (left to the merge), non-integer
   capacities (copying variant), threads through gcut_graph_maxflow; all == serial. */
static void test_parallel_paths(void)
{
    int variant;
    for (variant = 0; variant < 4; variant++) {
        prob p;
        int k, n = 6000;
        double f1 = -1, f2 = -2;
        gcut_graph *g1, *g2;
        gcut_status st;
        if (variant == 0) {
            random_prob(&p, n, 5 * n); /* random edges: half of them cross the split */
        } else {
            grid_prob(&p, 100, 60, 1, variant == 3);
            n = p.n;
        }
        if (variant == 1) {
            /* infinite t-links on both sides, in the upper half, far apart */
            p.ts[n - 1] = GCUT_INF; p.tt[n - 1] = 0;
            p.tt[n / 2 + 150] = GCUT_INF; p.ts[n / 2 + 150] = 0;
        }
        if (variant == 2)
            for (k = 0; k < p.m; k++) p.c[k] += 0.25;
        g1 = build(&p, NULL);
        g2 = build(&p, NULL);
        st = gcut_graph_maxflow(g1, 0, &f1);
        CHECK(st == GCUT_OK, "paths %d: serial %d", variant, st);
        if (variant == 3) {
            gcut_graph_set_option(g2, GCUT_OPT_THREADS, 2);
            st = gcut_graph_maxflow(g2, 0, &f2);
        } else {
            st = gcut_graph_maxflow_parallel(g2, 2, &f2);
        }
        CHECK(st == GCUT_OK, "paths %d: parallel %d (%s)", variant, st, gcut_graph_errmsg(g2));
        CHECK(f1 == f2, "paths %d: parallel %g serial %g", variant, f2, f1);
        CHECK(cut_capacity(&p, g2, NULL) == f2, "paths %d: cut", variant);
        /* a re-solve after it */
        for (k = 0; k < 20; k++) {
            int i = (int)rnd((unsigned)n);
            gcut_graph_add_tweights(g1, i, 3, 1);
            gcut_graph_add_tweights(g2, i, 3, 1);
        }
        gcut_graph_maxflow(g1, GCUT_REUSE_TREES, &f1);
        st = gcut_graph_maxflow(g2, GCUT_REUSE_TREES, &f2);
        CHECK(st == GCUT_OK && f1 == f2, "paths %d: re-solve %g vs %g", variant, f2, f1);
        gcut_graph_free(g1);
        gcut_graph_free(g2);
        prob_free(&p);
    }
}

static void test_order_perm(void)
{
    prob p;
    gcut_graph *g;
    gcut_index *perm;
    char *seen;
    int o, k;
    grid_prob(&p, 30, 20, 1, 1);
    g = build(&p, NULL);
    perm = malloc(sizeof(gcut_index) * (size_t)p.n);
    seen = malloc((size_t)p.n);
    for (o = GCUT_ORDER_NONE; o <= GCUT_ORDER_METIS; o++) {
        gcut_status st = gcut_graph_compute_order(g, o, perm, (size_t)p.n);
        if (!gcut_opt_available(o)) {
            CHECK(st == GCUT_EUNSUPPORTED, "order %d not built in: status %d", o, st);
            continue;
        }
        CHECK(st == GCUT_OK, "compute_order %d: %d %s", o, st, gcut_graph_errmsg(g));
        memset(seen, 0, (size_t)p.n);
        for (k = 0; k < p.n; k++) {
            CHECK(perm[k] >= 0 && perm[k] < p.n && !seen[perm[k]], "order %d: not a permutation", o);
            if (perm[k] >= 0 && perm[k] < p.n) seen[perm[k]] = 1;
        }
    }
    CHECK(gcut_graph_compute_order(g, 99, perm, (size_t)p.n) == GCUT_EINVAL, "unknown order");
    CHECK(gcut_graph_compute_order(g, GCUT_ORDER_BFS, perm, 3) == GCUT_EINVAL, "wrong n");
    CHECK(gcut_graph_compute_order(g, GCUT_ORDER_BFS, NULL, (size_t)p.n) == GCUT_EINVAL, "NULL perm");
    CHECK(gcut_graph_maxflow_ordered(g, 99, NULL, NULL) == GCUT_EINVAL, "ordered: unknown order");
    CHECK(strlen(gcut_graph_errmsg(g)) > 0, "message for unknown order");
    CHECK(gcut_graph_maxflow_ordered(NULL, GCUT_ORDER_BFS, NULL, NULL) == GCUT_EINVAL, "NULL g");
    CHECK(gcut_graph_maxflow_parallel(NULL, 2, NULL) == GCUT_EINVAL, "NULL g (parallel)");
    CHECK(gcut_graph_maxflow_opt(NULL, 0, NULL, NULL) == GCUT_EINVAL, "NULL g (opt)");
    CHECK(gcut_graph_maxflow_opt(g, 8, NULL, NULL) == GCUT_EINVAL, "bad flags (opt)");
    /* infinite path: every method reports GCUT_EINFINITE */
    {
        gcut_graph *h;
        int meth;
        for (meth = 0; meth < M_COUNT; meth++) {
            double f;
            if ((meth == M_AMD || meth == M_METIS) && !gcut_opt_available(meth == M_AMD ? GCUT_ORDER_AMD : GCUT_ORDER_METIS))
                continue;
            gcut_graph_create(&h, 4, 3, NULL);
            gcut_graph_add_nodes(h, 4, NULL);
            gcut_graph_add_tweights(h, 0, GCUT_INF, 0);
            gcut_graph_add_tweights(h, 3, 0, GCUT_INF);
            gcut_graph_add_edge(h, 0, 1, GCUT_INF, 0, NULL);
            gcut_graph_add_edge(h, 1, 2, GCUT_INF, 0, NULL);
            gcut_graph_add_edge(h, 2, 3, GCUT_INF, 0, NULL);
            CHECK(solve(h, meth, &f) == GCUT_EINFINITE, "%s: infinite path not reported", mname[meth]);
            gcut_graph_free(h);
        }
        /* a block that found the infinite path had pushed finite flow first; once the
           path is finite, the flow still counts it (the two-thread solve lost it: 7
           instead of 10).  Nodes 0-1 (finite, 3) and 2-3 (infinite) in the same block,
           the finite path found first; 5000 nodes so that the plain entry point takes
           the threads. */
        for (meth = 0; meth < M_COUNT; meth++) {
            double f = -1;
            gcut_index e;
            gcut_status st;
            if ((meth == M_AMD || meth == M_METIS) && !gcut_opt_available(meth == M_AMD ? GCUT_ORDER_AMD : GCUT_ORDER_METIS))
                continue;
            gcut_graph_create(&h, 0, 0, NULL);
            gcut_graph_add_nodes(h, 5000, NULL);
            gcut_graph_add_tweights(h, 0, 5, 0);
            gcut_graph_add_edge(h, 0, 1, 3, 0, NULL);
            gcut_graph_add_tweights(h, 1, 0, 3);
            gcut_graph_add_tweights(h, 2, GCUT_INF, 0);
            gcut_graph_add_edge(h, 2, 3, GCUT_INF, 0, &e);
            gcut_graph_add_tweights(h, 3, 0, GCUT_INF);
            st = solve(h, meth, &f);
            CHECK(st == GCUT_EINFINITE, "%s: infinite path: %d", mname[meth], st);
            CHECK(gcut_graph_set_edge_capacity(h, e, 7, 0) == GCUT_OK, "set_edge_capacity");
            st = solve(h, meth, &f);
            CHECK(st == GCUT_OK && f == 10, "%s: after the infinite path became finite: flow %g "
                  "(status %d), expected 10", mname[meth], f, st);
            gcut_graph_free(h);
        }
    }
    free(perm);
    free(seen);
    gcut_graph_free(g);
    prob_free(&p);
}

/* counting allocator: live and peak bytes */
typedef struct counter { size_t live, peak; } counter;
static void *c_alloc(void *ud, size_t n)
{
    counter *c = ud;
    void *p = malloc(n);
    if (p) { c->live += n; if (c->live > c->peak) c->peak = c->live; }
    return p;
}
static void *c_realloc(void *ud, void *p, size_t o, size_t n)
{
    counter *c = ud;
    void *q = realloc(p, n);
    if (q) { c->live += n - o; if (c->live > c->peak) c->peak = c->live; }
    return q;
}
static void c_free(void *ud, void *p, size_t n)
{
    counter *c = ud;
    if (p) c->live -= n;
    free(p);
}

static void test_memory(void)
{
    /* methods: serial, BFS-ordered, two threads (integer capacities: in place), two
       threads with half-integer capacities (the copying variant) */
    static const int sizes[][2] = {{1000, 3000}, {100000, 200000}, {250000, 1000000}};
    static const char *what[4] = {"serial", "bfs", "parallel (in place)", "parallel (copy)"};
    int s, meth;
    for (s = 0; s < 3; s++)
        for (meth = 0; meth < 4; meth++) {
            int n = sizes[s][0], m = sizes[s][1], k;
            gcut_graph *g;
            double est, f, c = meth == 3 ? 0.5 : 1;
            size_t used, used_after;
            counter cnt = {0, 0};
            gcut_allocator al;
            gcut_status st;
            al.alloc = c_alloc; al.realloc = c_realloc; al.free = c_free; al.ud = &cnt;
            gcut_graph_create(&g, n, m, &al);
            gcut_graph_add_nodes(g, n, NULL);
            /* local edges (i, i+1..i+7): few cross the two-thread split */
            for (k = 0; k < m; k++) gcut_graph_add_edge(g, k % n, (k % n + 1 + k / n * 3) % n, c, c, NULL);
            for (k = 0; k < n; k += 3) gcut_graph_add_tweights(g, k, 2, 0);
            for (k = 1; k < n; k += 3) gcut_graph_add_tweights(g, k, 0, 2);
            st = solve(g, meth == 0 ? M_SERIAL : meth == 1 ? M_BFS : M_PAR, &f);
            CHECK(st == GCUT_OK, "memory graph solve");
            used = gcut_graph_memory_used(g);
            CHECK(gcut_plan_maxflow(n, m, meth == 1 ? GCUT_ORDER_BFS : GCUT_ORDER_NONE,
                                    meth >= 2 ? 2 : 1, 0, &est, NULL, 0) == GCUT_OK, "plan");
            printf("memory: %d nodes %d edges, %s solve: peak %lu bytes (after solve %lu), "
                   "estimated %.0f (estimate/peak %.3f)\n",
                   n, m, what[meth], (unsigned long)cnt.peak, (unsigned long)cnt.live, est,
                   est / (double)cnt.peak);
            /* the two-thread estimate covers the copying variant (any capacities); the
               in-place one (integer capacities) needs about 1 byte per edge on top */
            CHECK(est >= (double)cnt.peak &&
                      est <= (meth == 2 ? 2.2 : 1.35) * (double)cnt.peak + 4096,
                  "%s: estimate %.0f vs measured peak %lu", what[meth], est, (unsigned long)cnt.peak);
            if (meth == 2) {
                double est1;
                gcut_plan_maxflow(n, m, GCUT_ORDER_NONE, 1, 0, &est1, NULL, 0);
                CHECK((double)cnt.peak - est1 <= 1.75 * m + 60000,
                      "in-place extra %.0f bytes for %d edges", (double)cnt.peak - est1, m);
            }
            /* the graph-level limit covers the temporary copies: ordered / parallel solves
               fail cleanly below what they need, and the graph stays usable */
            if (meth == 0) {
                double f2 = -1, f3 = -1;
                gcut_graph_set_option(g, GCUT_OPT_MEMORY_LIMIT, (double)used + 64);
                st = gcut_graph_maxflow_ordered(g, GCUT_ORDER_BFS, &f2, NULL);
                CHECK(st == GCUT_ELIMIT, "ordered solve over the limit: status %d", st);
                CHECK(strstr(gcut_graph_errmsg(g), "limit") != NULL, "limit message: '%s'",
                      gcut_graph_errmsg(g));
                st = gcut_graph_maxflow_parallel(g, 2, &f2);
                CHECK(st == GCUT_ELIMIT, "parallel solve over the limit: status %d", st);
                /* the option goes through plain gcut_graph_maxflow: its copy hits the limit
                   (BK set, so that the check is about the ordering whatever AUTO picks) */
                gcut_graph_set_option(g, GCUT_OPT_ALGORITHM, GCUT_ALGO_BK);
                gcut_graph_set_option(g, GCUT_OPT_ORDER, GCUT_ORDER_BFS);
                st = gcut_graph_maxflow(g, 0, &f2);
                CHECK(st == GCUT_ELIMIT, "maxflow with order=bfs over the limit: status %d", st);
                gcut_graph_set_option(g, GCUT_OPT_ORDER, GCUT_ORDER_NONE);
                gcut_graph_set_option(g, GCUT_OPT_ALGORITHM, GCUT_ALGO_AUTO);
                /* AUTO over the same limit: whatever it picks, the solve succeeds */
                st = gcut_graph_maxflow(g, 0, &f2);
                CHECK(st == GCUT_OK && f2 == f, "AUTO over the limit: status %d, flow %g vs %g", st, f2, f);
                used_after = gcut_graph_memory_used(g);
                CHECK(used_after == used, "memory after failed solve %lu != %lu",
                      (unsigned long)used_after, (unsigned long)used);
                gcut_graph_set_option(g, GCUT_OPT_MEMORY_LIMIT, 0);
                st = gcut_graph_maxflow_ordered(g, GCUT_ORDER_BFS, &f3, NULL);
                CHECK(st == GCUT_OK && f3 == f, "ordered solve after failures: %d %g vs %g", st, f3, f);
                CHECK(gcut_graph_memory_used(g) == used, "temporary memory released");
            }
            gcut_graph_free(g);
            CHECK(cnt.live == 0, "leak: %lu bytes", (unsigned long)cnt.live);
        }
    {
        char msg[200];
        double b;
        gcut_status st = gcut_plan_maxflow(1e6, 4e6, GCUT_ORDER_NONE, 1, 1e6, &b, msg, sizeof msg);
        CHECK(st == GCUT_ELIMIT, "plan over limit: %d", st);
        CHECK(strstr(msg, "estimated") && strstr(msg, "1000000 bytes"), "plan message: '%s'", msg);
        printf("memory plan message: %s\n", msg);
        st = gcut_plan_maxflow(1e6, 4e6, GCUT_ORDER_NONE, 1, 1e12, &b, msg, sizeof msg);
        CHECK(st == GCUT_OK && msg[0] == 0, "plan under limit");
        {
            long dims[3] = {512, 512, 512};
            st = gcut_plan_grid(dims, 3, 1, 6, GCUT_ORDER_NONE, 1, 8e9, &b, msg, sizeof msg);
            printf("memory plan 512^3 N6: %.3g bytes (%s)\n", b, st == GCUT_ELIMIT ? msg : "fits 8e9");
            CHECK(st == GCUT_ELIMIT, "512^3 N6 should not fit 8 GB");
        }
        CHECK(gcut_plan_maxflow(-1, 0, 0, 1, 0, &b, NULL, 0) == GCUT_EINVAL, "negative nodes");
        /* an unknown ordering or a negative thread count is an error, not a guess */
        CHECK(gcut_plan_maxflow(100, 400, 77, 1, 0, &b, msg, sizeof msg) == GCUT_EINVAL &&
              strstr(msg, "unknown ordering 77") != NULL, "plan order 77: %s", msg);
        CHECK(gcut_plan_maxflow(100, 400, GCUT_ORDER_NONE, -4, 0, &b, NULL, 0) == GCUT_EINVAL,
              "plan threads -4");
        /* an empty graph has an empty order (perm may be NULL) */
        {
            gcut_graph *e0;
            gcut_graph_create(&e0, 0, 0, NULL);
            CHECK(gcut_graph_compute_order(e0, GCUT_ORDER_BFS, NULL, 0) == GCUT_OK, "empty order: %s",
                  gcut_graph_errmsg(e0));
            CHECK(gcut_graph_compute_order(e0, 77, NULL, 0) == GCUT_EINVAL, "empty graph, order 77");
            gcut_graph_free(e0);
        }
        /* AMD / METIS: SuiteSparse's workspace (its own malloc) counts against the limit:
           a limit that holds the graph, the permutation and the copy but not the
           ordering's workspace is refused with GCUT_ELIMIT before SuiteSparse runs */
        {
            int ord;
            for (ord = GCUT_ORDER_AMD; ord <= GCUT_ORDER_METIS; ord++) {
                gcut_graph *h;
                gcut_index i, nn = 20000;
                double f0 = -1, need, used0;
                gcut_status s2;
                if (!gcut_opt_available(ord)) continue;
                gcut_graph_create(&h, nn, 40 * nn, NULL);
                gcut_graph_add_nodes(h, nn, NULL);
                /* dense: 40 edges per node, so the workspace outweighs the copy's nodes */
                for (i = 0; i < nn; i++) {
                    gcut_index k;
                    for (k = 1; k <= 40; k++) gcut_graph_add_edge(h, i, (i + k * 37) % nn, 1, 1, NULL);
                    gcut_graph_add_tweights(h, i, i % 3 == 0 ? 2 : 0, i % 3 == 1 ? 2 : 0);
                }
                gcut_graph_set_option(h, GCUT_OPT_ALGORITHM, GCUT_ALGO_BK);
                used0 = (double)gcut_graph_memory_used(h);
                need = 4.0 * (2.6 * 80.0 * nn); /* below the AMD/METIS workspace estimate */
                gcut_graph_set_option(h, GCUT_OPT_MEMORY_LIMIT, used0 + need * 0.5);
                s2 = gcut_graph_maxflow_ordered(h, ord, &f0, NULL);
                CHECK(s2 == GCUT_ELIMIT && strstr(gcut_graph_errmsg(h), "SuiteSparse") != NULL,
                      "order %d under a limit below its workspace: %d %s", ord, s2, gcut_graph_errmsg(h));
                gcut_graph_set_option(h, GCUT_OPT_MEMORY_LIMIT, 0);
                s2 = gcut_graph_maxflow_ordered(h, ord, &f0, NULL);
                CHECK(s2 == GCUT_OK, "order %d without a limit: %s", ord, gcut_graph_errmsg(h));
                gcut_graph_free(h);
            }
        }
        CHECK(gcut_plan_grid(NULL, 2, 1, 4, 0, 1, 0, &b, NULL, 0) == GCUT_EINVAL, "NULL dims");
    }
}

/* gcut_plan_energy vs the measured peak of building and minimizing energies (counting
   allocator): a grid energy (unary + N4 pairs, terms added one by one and in bulk), one
   with triples, and a star (a variable with many pairs: hashed).  The limit message. */
static void test_energy_memory(void)
{
    int c;
    for (c = 0; c < 4; c++) {
        int w = c == 0 ? 40 : 300, h = c == 0 ? 30 : 200, n = w * h, k, x, y, np = 0, nt = 0;
        counter cnt = {0, 0};
        gcut_allocator al;
        gcut_energy *e;
        double est, v;
        gcut_status st;
        al.alloc = c_alloc; al.realloc = c_realloc; al.free = c_free; al.ud = &cnt;
        st = gcut_energy_create(&e, 0, 0, &al);
        CHECK(st == GCUT_OK, "energy create");
        gcut_energy_add_vars(e, n, NULL);
        for (k = 0; k < n; k++) gcut_energy_add_term1(e, k, (double)rnd(10), (double)rnd(10));
        if (c == 3) {
            /* a star: variable 0 paired with every other */
            for (k = 1; k < n; k++) {
                static const double t2[4] = {0, 3, 3, 0};
                gcut_energy_add_term2(e, 0, k, t2);
                np++;
            }
        } else {
            for (y = 0; y < h; y++)
                for (x = 0; x < w; x++) {
                    int i = y * w + x;
                    static const double ta[4] = {0, 2, 2, 0}, tb[4] = {0, 2, 3, 0};
                    if (x + 1 < w) { gcut_energy_add_term2(e, i, i + 1, ta); np++; }
                    if (y + 1 < h) { gcut_energy_add_term2(e, i, i + w, tb); np++; }
                    if (c == 2 && x + 1 < w && y + 1 < h) {
                        /* E(1,1,1) = -2: a submodular cubic part on (i, i+1, i+w) */
                        double t[8] = {0, 0, 0, 0, 0, 0, 0, -2};
                        gcut_energy_add_term3(e, i, i + 1, i + w, t);
                        nt++;
                        np++; /* its pair (i+1, i+w) is new; (i,i+1), (i,i+w) exist */
                    }
                }
        }
        if (c == 1) {
            /* the same pairs again (merged: no new pairs) */
            static const double tc[4] = {0, 1, 1, 0};
            for (k = 0; k + 1 < n; k += 2)
                if ((k + 1) % w != 0) gcut_energy_add_term2(e, k, k + 1, tc);
        }
        st = gcut_energy_minimize(e, 0, &v);
        CHECK(st == GCUT_OK, "energy %d minimize: %d %s", c, st, gcut_energy_errmsg(e));
        st = gcut_plan_energy(n, np, nt, GCUT_ORDER_NONE, 1, 0, &est, NULL, 0);
        CHECK(st == GCUT_OK, "plan energy");
        printf("memory: energy %d vars %d pairs %d triples%s: peak %lu bytes, estimated %.0f "
               "(estimate/peak %.3f)\n", n, np, nt, c == 3 ? " (star)" : "",
               (unsigned long)cnt.peak, est, est / (double)cnt.peak);
        CHECK(est >= (double)cnt.peak && est <= 2.0 * (double)cnt.peak + 65536,
              "energy %d: estimate %.0f vs measured peak %lu", c, est, (unsigned long)cnt.peak);
        gcut_energy_free(e);
        CHECK(cnt.live == 0, "energy leak: %lu bytes", (unsigned long)cnt.live);
    }
    {
        char msg[256];
        double b;
        gcut_status st = gcut_plan_energy(1e8, 2e8, 0, GCUT_ORDER_NONE, 1, 1e9, &b, msg, sizeof msg);
        CHECK(st == GCUT_ELIMIT && strstr(msg, "estimated") && strstr(msg, "1000000000 bytes") &&
                  strstr(msg, "energy of 100000000 variables"),
              "energy plan message: %d '%s'", st, msg);
        printf("memory plan message: %s\n", msg);
        CHECK(gcut_plan_energy(-1, 0, 0, 0, 1, 0, &b, NULL, 0) == GCUT_EINVAL, "negative vars");
    }
}

/* gcut_plan_spec vs the measured peak of parsing, building and running specs (counting
   allocator passed to gcut_spec_parse): a binary segmentation (N8, rgb + seeds),
   Potts restoration by expansion (N4) and exact linear restoration (N4), at several
   sizes and label counts. */
static const char *spec_binary =
    "input image : rgb 8 \"the image\"\n"
    "input seeds : seeds \"255 object, 0 background\"\n"
    "param lambda : real = 0.1 in [0, 1e6] \"region weight\"\n"
    "model binary\nneighbours 8\n"
    "let object_cost = -log((hist(image, seeds == 255, 16) + hist(image, seeds != 0, 16)) / 2)\n"
    "let background_cost = -log((hist(image, seeds == 0, 16) + hist(image, seeds != 255, 16)) / 2)\n"
    "data = lambda * if(label == 1, object_cost, background_cost)\n"
    "smooth = a != b\n"
    "weight = exp(-sum(sq(image[p] - image[q])) / 200) / dist\n"
    "fix 1 where seeds == 255\nfix 0 where seeds == 0\n"
    "output mask = label * 255 \"mask\"\n";
static const char *spec_potts =
    "input image : gray 8 \"noisy image\"\n"
    "param levels : int = 16 in [2, 256] \"labels\"\n"
    "labels 0 .. 255 step 255 / (levels - 1)\nneighbours 4\n"
    "data = min(sq(image - label), 1600)\nsmooth = a != b\nweight = 700\n"
    "optimize expansion cycles = 1 seed = 0\noutput image = label \"restored\"\n";
static const char *spec_exact =
    "input image : gray 8 \"noisy image\"\n"
    "param levels : int = 16 in [2, 256] \"labels\"\n"
    "labels 0 .. 255 step 255 / (levels - 1)\nneighbours 4\n"
    "data = abs(image - label)\nsmooth = 0.5 * abs(a - b)\noptimize exact\n"
    "output image = label \"restored\"\n";

static void test_spec_memory(void)
{
    static const int cases[][4] = {/* model, w, h, labels */
                                   {GCUT_PLAN_BINARY, 100, 100, 2}, {GCUT_PLAN_BINARY, 300, 200, 2},
                                   {GCUT_PLAN_MOVES, 100, 100, 4},  {GCUT_PLAN_MOVES, 200, 150, 32},
                                   {GCUT_PLAN_EXACT, 100, 100, 8},  {GCUT_PLAN_EXACT, 160, 120, 24}};
    int c;
    for (c = 0; c < (int)(sizeof cases / sizeof cases[0]); c++) {
        int model = cases[c][0], w = cases[c][1], h = cases[c][2], L = cases[c][3], k;
        const char *text = model == GCUT_PLAN_BINARY ? spec_binary
                           : model == GCUT_PLAN_MOVES ? spec_potts : spec_exact;
        counter cnt = {0, 0};
        gcut_allocator al;
        gcut_spec *sp = NULL;
        gcut_diag dg;
        gcut_array img, seeds;
        double e, est;
        long dims[2];
        gcut_status st;
        char lv[16];
        al.alloc = c_alloc; al.realloc = c_realloc; al.free = c_free; al.ud = &cnt;
        st = gcut_spec_parse(&sp, text, strlen(text), "plan", &al, &dg);
        CHECK(st == GCUT_OK, "spec %d parse: %d %s", c, st, st == GCUT_OK ? "" : dg.msg);
        if (st != GCUT_OK) continue;
        img.w = w; img.h = h; img.d = 1; img.c = model == GCUT_PLAN_BINARY ? 3 : 1;
        img.data = malloc(sizeof(float) * (size_t)(w * h * img.c));
        for (k = 0; k < w * h * img.c; k++) img.data[k] = (float)((k * 7919 + rnd(40)) % 256);
        seeds = img;
        seeds.c = 1;
        seeds.data = malloc(sizeof(float) * (size_t)(w * h));
        for (k = 0; k < w * h; k++) seeds.data[k] = (k % w) < 3 ? 0.f : (k % w) >= w - 3 ? 255.f : 128.f;
        if (model != GCUT_PLAN_BINARY) {
            sprintf(lv, "%d", L);
            gcut_spec_set_param_str(sp, "levels", lv);
        }
        CHECK(gcut_spec_bind(sp, "image", &img) == GCUT_OK, "bind image: %s", gcut_spec_errmsg(sp));
        if (model == GCUT_PLAN_BINARY)
            CHECK(gcut_spec_bind(sp, "seeds", &seeds) == GCUT_OK, "bind seeds: %s", gcut_spec_errmsg(sp));
        st = gcut_spec_run(sp, &e);
        CHECK(st == GCUT_OK, "spec %d run: %d %s", c, st, gcut_spec_errmsg(sp));
        dims[0] = w;
        dims[1] = h;
        st = gcut_plan_spec(dims, 2, model == GCUT_PLAN_BINARY ? 4 : 1, L,
                            model == GCUT_PLAN_BINARY ? 8 : 4, model, 0, &est, NULL, 0);
        CHECK(st == GCUT_OK, "plan spec %d", c);
        printf("memory: spec %s %dx%d, %d labels: peak %lu bytes, estimated %.0f (estimate/peak "
               "%.3f)\n", model == GCUT_PLAN_BINARY ? "binary N8" : model == GCUT_PLAN_MOVES ?
               "expansion N4" : "exact N4", w, h, L, (unsigned long)cnt.peak, est,
               est / (double)cnt.peak);
        CHECK(est >= (double)cnt.peak && est <= 2.0 * (double)cnt.peak + (2 << 20),
              "spec %d: estimate %.0f vs measured peak %lu", c, est, (unsigned long)cnt.peak);
        gcut_spec_free(sp);
        CHECK(cnt.live == 0, "spec leak: %lu bytes", (unsigned long)cnt.live);
        free(img.data);
        free(seeds.data);
    }
    {
        char msg[256];
        double b;
        long dims[3] = {512, 512, 512};
        gcut_status st = gcut_plan_spec(dims, 3, 1, 64, 6, GCUT_PLAN_EXACT, 8e9, &b, msg, sizeof msg);
        CHECK(st == GCUT_ELIMIT && strstr(msg, "estimated") && strstr(msg, "8000000000 bytes") &&
                  strstr(msg, "an exact spec on 134217728 sites with 64 labels"),
              "spec plan message: %d '%s'", st, msg);
        printf("memory plan message: %s\n", msg);
        CHECK(gcut_plan_spec(dims, 3, 1, 3, 6, GCUT_PLAN_BINARY, 0, &b, NULL, 0) == GCUT_EINVAL,
              "binary with 3 labels");
        CHECK(gcut_plan_spec(NULL, 2, 1, 2, 4, GCUT_PLAN_BINARY, 0, &b, NULL, 0) == GCUT_EINVAL,
              "NULL dims");
    }
}

int main(int argc, char **argv)
{
    int n = argc > 1 ? atoi(argv[1]) : 400;
    rng_state = argc > 2 ? strtoul(argv[2], NULL, 10) : 1;
    printf("test_opt: AMD %s, METIS %s\n", gcut_opt_available(GCUT_ORDER_AMD) ? "yes" : "no",
           gcut_opt_available(GCUT_ORDER_METIS) ? "yes" : "no");
    test_order_perm();
    test_random(n);
    test_grids();
    test_auto();
    test_parallel_paths();
    test_memory();
    test_energy_memory();
    test_spec_memory();
    if (failures) {
        printf("test_opt: %d FAILURES\n", failures);
        return 1;
    }
    printf("test_opt: all passed (%d random graphs x %d methods, grids, memory)\n", n, M_COUNT);
    return 0;
}
