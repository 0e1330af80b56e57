/*
 * test_grid_edges.c -- gcut_graph_add_grid_edges against the same graph built
 * edge by edge with gcut_graph_add_edges (the reference enumerates the grid
 * independently, with plain index arithmetic): equal edge counts, flows,
 * segments and per-edge flows (so equal edge ids), on random 1-D/2-D/3-D shapes
 * with random offsets (incl. full N26 and offsets longer than the grid),
 * symmetric and asymmetric capacities, GCUT_INF, GCUT_GRID_SKIP_ZERO, nodes
 * before/after the grid, and additions after a maxflow (GCUT_REUSE_TREES).
 * Bad inputs return the right status and leave the graph unchanged; failed
 * allocations too.  gcut_graph_reserve.
 *
 *   test_grid_edges [N_RANDOM] [SEED]
 */
#include <math.h>
#include <string.h>
#include "testutil.h"
#include "graph_internal.h"

#define MAXN 512

typedef struct {
    int ndim;
    gcut_index shape[3];
    int n_off;
    int off[27 * 3];
    gcut_index pre, post, n; /* nodes before/after the grid, grid size */
    double *cap, *rev;       /* n_off * n; rev may be NULL */
    double *ts, *tt;         /* terminal capacities of all pre + n + post nodes */
    int skip;
} problem;

/* Reference edge list: offset-major, row-major positions, neighbours inside. */
static size_t ref_edges(const problem *P, gcut_index *I, gcut_index *J, double *C, double *R)
{
    size_t m = 0;
    int k, d;
    gcut_index p;
    for (k = 0; k < P->n_off; k++)
        for (p = 0; p < P->n; p++) {
            gcut_index coord[3], rest = p, q = 0;
            int inside = 1;
            for (d = P->ndim - 1; d >= 0; d--) {
                coord[d] = rest % P->shape[d];
                rest /= P->shape[d];
            }
            for (d = 0; d < P->ndim; d++) {
                long c = (long)coord[d] + P->off[k * P->ndim + d];
                if (c < 0 || c >= (long)P->shape[d]) inside = 0;
                q = q * P->shape[d] + (gcut_index)c;
            }
            if (!inside) continue;
            {
                double c = P->cap[(size_t)k * P->n + p];
                double r = P->rev ? P->rev[(size_t)k * P->n + p] : c;
                if (P->skip && c == 0 && r == 0) continue;
                I[m] = P->pre + p;
                J[m] = P->pre + q;
                C[m] = c;
                R[m] = r;
                m++;
            }
        }
    return m;
}

static double rand_cap(rng *r, int allow_inf)
{
    int u = rng_int(r, 10);
    if (u < 3) return 0;
    if (allow_inf && u == 9 && rng_int(r, 4) == 0) return GCUT_INF;
    return (double)(1 + rng_int(r, 6));
}

static void make_problem(problem *P, rng *r)
{
    int d, k, all = 1;
    size_t i, nn;
    memset(P, 0, sizeof(*P));
    P->ndim = 1 + rng_int(r, 3);
    P->n = 1;
    for (d = 0; d < P->ndim; d++) {
        P->shape[d] = rng_int(r, 8) == 0 ? rng_int(r, 2) : 1 + rng_int(r, P->ndim == 3 ? 6 : 9);
        P->n *= P->shape[d];
    }
    for (d = 0; d < P->ndim; d++) all *= 3;
    if (rng_int(r, 4) == 0) { /* full neighbourhood: N2 / N8 / N26 */
        int t;
        for (t = 0; t < all; t++) {
            int v = t, zero = 1, o[3];
            for (d = P->ndim - 1; d >= 0; d--) { o[d] = v % 3 - 1; v /= 3; if (o[d]) zero = 0; }
            if (zero) continue;
            for (d = 0; d < P->ndim; d++) P->off[P->n_off * P->ndim + d] = o[d];
            P->n_off++;
        }
    } else {
        P->n_off = rng_int(r, 7);
        for (k = 0; k < P->n_off; k++) {
            int zero;
            do {
                zero = 1;
                for (d = 0; d < P->ndim; d++) {
                    int v = rng_int(r, 5) - 2;
                    if (rng_int(r, 12) == 0) v = (rng_int(r, 2) ? 1 : -1) * (8 + rng_int(r, 5));
                    P->off[k * P->ndim + d] = v;
                    if (v) zero = 0;
                }
            } while (zero);
        }
    }
    P->pre = rng_int(r, 3);
    P->post = rng_int(r, 3);
    P->skip = rng_int(r, 4) == 0;
    nn = (size_t)P->n_off * (size_t)P->n + 1;
    P->cap = malloc(nn * sizeof(double));
    P->rev = rng_int(r, 2) ? malloc(nn * sizeof(double)) : NULL;
    for (i = 0; i < nn; i++) {
        P->cap[i] = rand_cap(r, 1);
        if (P->rev) P->rev[i] = rand_cap(r, 1);
    }
    nn = (size_t)(P->pre + P->n + P->post) + 1;
    P->ts = malloc(nn * sizeof(double));
    P->tt = malloc(nn * sizeof(double));
    for (i = 0; i < nn; i++) {
        P->ts[i] = rng_int(r, 3) == 0 ? (double)rng_int(r, 20) : 0;
        P->tt[i] = rng_int(r, 3) == 0 ? (double)rng_int(r, 20) : 0;
    }
}

static void free_problem(problem *P)
{
    free(P->cap); free(P->rev); free(P->ts); free(P->tt);
}

/* The nodes plus the t-links; edges follow. */
static gcut_graph *new_graph(const problem *P)
{
    gcut_graph *g = NULL;
    gcut_index k, tot = P->pre + P->n + P->post;
    if (gcut_graph_create(&g, 0, 0, NULL) != GCUT_OK) return NULL;
    gcut_graph_add_nodes(g, tot, NULL);
    for (k = 0; k < tot; k++) gcut_graph_add_tweights(g, k, P->ts[k], P->tt[k]);
    return g;
}

/* Both graphs solved: equal flow, segments and edge flows. */
static void compare(gcut_graph *a, gcut_graph *b, int it, const char *when)
{
    gcut_index e, k, n = gcut_graph_node_count(a);
    double fa = gcut_graph_flow(a), fb = gcut_graph_flow(b);
    CHECK(gcut_graph_edge_count(a) == gcut_graph_edge_count(b), "it %d %s: edges %ld vs %ld", it,
          when, (long)gcut_graph_edge_count(a), (long)gcut_graph_edge_count(b));
    CHECK(fa == fb, "it %d %s: flow %g vs %g", it, when, fa, fb);
    for (k = 0; k < n; k++)
        if (gcut_graph_segment(a, k) != gcut_graph_segment(b, k)) {
            CHECK(0, "it %d %s: segment of node %ld differs", it, when, (long)k);
            break;
        }
    for (e = 0; e < gcut_graph_edge_count(a) && e < gcut_graph_edge_count(b); e++) {
        double x, y, rx, ry, sx, sy;
        gcut_graph_edge_flow(a, e, &x, &rx, &sx);
        gcut_graph_edge_flow(b, e, &y, &ry, &sy);
        if (x != y || rx != ry || sx != sy) {
            CHECK(0, "it %d %s: edge %ld flow %g/%g/%g vs %g/%g/%g", it, when, (long)e, x, rx, sx,
                  y, ry, sy);
            break;
        }
    }
    CHECK(gcut__graph_check(a) == 0, "it %d %s: check: %s", it, when, gcut_graph_errmsg(a));
}

static void random_tests(int count, unsigned long long seed)
{
    static gcut_index I[27 * MAXN], J[27 * MAXN];
    static double C[27 * MAXN], R[27 * MAXN];
    rng r;
    int it;
    rng_seed(&r, seed);
    for (it = 0; it < count; it++) {
        problem P;
        gcut_graph *a, *b;
        size_t m;
        gcut_status st, sa, sb;
        int flags, after;
        gcut_index before;
        make_problem(&P, &r);
        flags = P.skip ? GCUT_GRID_SKIP_ZERO : 0;
        m = ref_edges(&P, I, J, C, R);
        a = new_graph(&P);
        b = new_graph(&P);
        after = rng_int(&r, 3) == 0; /* add the grid to a solved graph */
        if (after) {
            gcut_graph_add_edge(a, 0, P.pre + P.n + P.post - 1, 3, 1, NULL);
            gcut_graph_add_edge(b, 0, P.pre + P.n + P.post - 1, 3, 1, NULL);
            sa = gcut_graph_maxflow(a, 0, NULL);
            sb = gcut_graph_maxflow(b, 0, NULL);
            CHECK(sa == sb, "it %d: first solve %d vs %d", it, sa, sb);
        }
        before = gcut_graph_edge_count(a); /* the extra edge is a loop on 1 node */
        st = gcut_graph_add_grid_edges(a, P.pre, P.ndim, P.shape, P.n_off, P.off, P.cap, P.rev,
                                       flags);
        CHECK(st == GCUT_OK, "it %d: add_grid_edges: %s", it, gcut_graph_errmsg(a));
        if (m > 0) {
            st = gcut_graph_add_edges(b, m, I, J, C, R);
            CHECK(st == GCUT_OK, "it %d: add_edges: %s", it, gcut_graph_errmsg(b));
        }
        CHECK((size_t)gcut_graph_edge_count(a) == m + (size_t)before,
              "it %d: %ld edges, expected %lu", it, (long)gcut_graph_edge_count(a),
              (unsigned long)m);
        sa = gcut_graph_maxflow(a, after ? GCUT_REUSE_TREES : 0, NULL);
        sb = gcut_graph_maxflow(b, after ? GCUT_REUSE_TREES : 0, NULL);
        CHECK(sa == sb, "it %d: solve %d vs %d", it, sa, sb);
        if (sa == GCUT_OK && sb == GCUT_OK) compare(a, b, it, after ? "re-solve" : "solve");
        gcut_graph_free(a);
        gcut_graph_free(b);
        free_problem(&P);
    }
}

/* ---- gcut_graph_add_grid_edges_scaled, gcut_graph_add_tweights_range -------------------
 * The capacities weights[p] * scale[k] are expanded here into the per-offset
 * arrays of the problem, so ref_edges gives the reference edge list. */
static double mul0(double w, double s) { return (w == 0 || s == 0) ? 0 : w * s; }

static void scaled_tests(int count, unsigned long long seed)
{
    static gcut_index I[27 * MAXN], J[27 * MAXN];
    static double C[27 * MAXN], R[27 * MAXN];
    rng r;
    int it;
    rng_seed(&r, seed);
    for (it = 0; it < count; it++) {
        problem P;
        gcut_graph *a = NULL, *b;
        double w[MAXN + 1], sc[27], rs[27];
        int k, use_w = rng_int(&r, 4) != 0, use_sc = rng_int(&r, 4) != 0;
        int use_rs = rng_int(&r, 2), flags;
        gcut_index p, tot;
        size_t m;
        gcut_status st, sa, sb;
        make_problem(&P, &r);
        flags = P.skip ? GCUT_GRID_SKIP_ZERO : 0;
        for (p = 0; p < P.n; p++) w[p] = use_w ? rand_cap(&r, 1) : 1;
        for (k = 0; k < P.n_off; k++) {
            sc[k] = use_sc ? (double)rng_int(&r, 4) : 1;
            rs[k] = (double)rng_int(&r, 3);
        }
        if (!use_rs) { free(P.rev); P.rev = NULL; }
        else if (P.rev == NULL) P.rev = malloc(((size_t)P.n_off * (size_t)P.n + 1) * sizeof(double));
        for (k = 0; k < P.n_off; k++)
            for (p = 0; p < P.n; p++) {
                P.cap[(size_t)k * P.n + p] = mul0(w[p], sc[k]);
                if (P.rev) P.rev[(size_t)k * P.n + p] = mul0(w[p], rs[k]);
            }
        m = ref_edges(&P, I, J, C, R);
        /* a: nodes, t-links in one range call, scaled grid; b: reference */
        tot = P.pre + P.n + P.post;
        gcut_graph_create(&a, 0, 0, NULL);
        gcut_graph_add_nodes(a, tot, NULL);
        st = gcut_graph_add_tweights_range(a, 0, (size_t)tot, P.ts, P.tt);
        CHECK(st == GCUT_OK, "it %d: add_tweights_range: %s", it, gcut_graph_errmsg(a));
        b = new_graph(&P);
        st = gcut_graph_add_grid_edges_scaled(a, P.pre, P.ndim, P.shape, P.n_off, P.off,
                                              use_w ? w : NULL, use_sc ? sc : NULL,
                                              use_rs ? rs : NULL, flags);
        CHECK(st == GCUT_OK, "it %d: add_grid_edges_scaled: %s", it, gcut_graph_errmsg(a));
        if (m > 0) {
            st = gcut_graph_add_edges(b, m, I, J, C, R);
            CHECK(st == GCUT_OK, "it %d: add_edges: %s", it, gcut_graph_errmsg(b));
        }
        sa = gcut_graph_maxflow(a, 0, NULL);
        sb = gcut_graph_maxflow(b, 0, NULL);
        CHECK(sa == sb, "it %d: scaled solve %d vs %d", it, sa, sb);
        if (sa == GCUT_OK && sb == GCUT_OK) compare(a, b, it, "scaled");
        /* after a solve: range deltas of either sign, re-solve == reference re-solve */
        if (sa == GCUT_OK && sb == GCUT_OK && tot > 0) {
            double *ds = malloc((size_t)tot * sizeof(double)), *dt = malloc((size_t)tot * sizeof(double));
            for (p = 0; p < tot; p++) {
                ds[p] = rng_int(&r, 3) == 0 ? (double)rng_int(&r, 5) : 0;
                dt[p] = rng_int(&r, 3) == 0 ? (double)rng_int(&r, 5) : 0;
            }
            st = gcut_graph_add_tweights_range(a, 0, (size_t)tot, ds, dt);
            CHECK(st == GCUT_OK, "it %d: range after solve: %s", it, gcut_graph_errmsg(a));
            CHECK(gcut_graph_add_tweights_bulk(b, 0, NULL, NULL, NULL) == GCUT_OK, "bulk n=0");
            for (p = 0; p < tot; p++) gcut_graph_add_tweights(b, p, ds[p], dt[p]);
            sa = gcut_graph_maxflow(a, GCUT_REUSE_TREES, NULL);
            sb = gcut_graph_maxflow(b, 0, NULL);
            CHECK(sa == sb, "it %d: range re-solve %d vs %d", it, sa, sb);
            if (sa == GCUT_OK && sb == GCUT_OK) {
                CHECK(gcut_graph_flow(a) == gcut_graph_flow(b), "it %d: range re-solve flow %g vs %g",
                      it, gcut_graph_flow(a), gcut_graph_flow(b));
                CHECK(gcut__graph_check(a) == 0, "it %d: check: %s", it, gcut_graph_errmsg(a));
            }
            free(ds);
            free(dt);
        }
        gcut_graph_free(a);
        gcut_graph_free(b);
        free_problem(&P);
    }
}

static void range_bad_inputs(void)
{
    gcut_graph *g = NULL;
    double cs[4] = {1, 2, 3, 4}, ct[4] = {0, 0, 5, 0}, f = -1, f2 = -1;
    size_t mem;
    gcut_graph_create(&g, 0, 0, NULL);
    gcut_graph_add_nodes(g, 6, NULL);
    gcut_graph_add_edge(g, 1, 3, 2, 2, NULL);
    mem = gcut_graph_memory_used(g);
    CHECK(gcut_graph_add_tweights_range(NULL, 0, 1, cs, ct) == GCUT_EINVAL, "range: NULL graph");
    CHECK(gcut_graph_add_tweights_range(g, 0, 4, NULL, ct) == GCUT_EINVAL, "range: NULL array");
    CHECK(gcut_graph_add_tweights_range(g, 3, 4, cs, ct) == GCUT_ERANGE, "range: past the end");
    CHECK(gcut_graph_add_tweights_range(g, -1, 4, cs, ct) == GCUT_ERANGE, "range: first < 0");
    ct[3] = -1;
    CHECK(gcut_graph_add_tweights_range(g, 0, 4, cs, ct) == GCUT_EINVAL,
          "range: negative before a solve");
    CHECK(strstr(gcut_graph_errmsg(g), "entry 3") != NULL, "range: message '%s'",
          gcut_graph_errmsg(g));
    ct[3] = sqrt(-1.0);
    CHECK(gcut_graph_add_tweights_range(g, 0, 4, cs, ct) == GCUT_EINVAL, "range: NaN");
    ct[3] = 0;
    cs[2] = GCUT_EXACT_LIMIT;
    CHECK(gcut_graph_add_tweights_range(g, 0, 4, cs, ct) == GCUT_EOVERFLOW, "range: exactness");
    cs[2] = 3;
    CHECK(gcut_graph_memory_used(g) == mem, "range: memory changed");
    /* scaled grid edges: a zero scale cancels an infinite weight, not a NaN or negative one */
    {
        gcut_index shape[2] = {2, 3};
        int offs[2] = {0, 1};
        double w[6] = {1, 1, 1, 1, 1, 1}, zero_scale = 0;
        size_t e0 = (size_t)gcut_graph_edge_count(g);
        w[4] = sqrt(-1.0);
        CHECK(gcut_graph_add_grid_edges_scaled(g, 0, 2, shape, 1, offs, w, &zero_scale, NULL, 0) ==
                  GCUT_EINVAL && strstr(gcut_graph_errmsg(g), "position 4") != NULL,
              "scaled: NaN weight x scale 0 accepted ('%s')", gcut_graph_errmsg(g));
        w[4] = -2;
        CHECK(gcut_graph_add_grid_edges_scaled(g, 0, 2, shape, 1, offs, w, &zero_scale, NULL, 0) ==
                  GCUT_EINVAL, "scaled: negative weight x scale 0 accepted");
        w[4] = GCUT_INF;
        CHECK(gcut_graph_add_grid_edges_scaled(g, 0, 2, shape, 1, offs, w, &zero_scale, NULL,
                                               GCUT_GRID_SKIP_ZERO) == GCUT_OK &&
                  (size_t)gcut_graph_edge_count(g) == e0,
              "scaled: inf weight x scale 0 is capacity 0 (%s)", gcut_graph_errmsg(g));
        /* a weight of -0 with a positive scale is capacity +0, a tiny negative weight
         * whose product underflows is not "negative" and gives +0 (it gave -0); a zero
         * weight times an infinite scale is 0, not NaN */
        {
            gcut_graph *h = NULL;
            double two = 2, tiny = 1e-300, f0, r0, r1;
            gcut_index e;
            w[4] = 1;
            w[0] = -0.0;
            w[1] = -1e-300;
            gcut_graph_create(&h, 0, 0, NULL);
            gcut_graph_add_nodes(h, 6, NULL);
            CHECK(gcut_graph_add_grid_edges_scaled(h, 0, 2, shape, 1, offs, w, &two, NULL, 0) ==
                      GCUT_EINVAL, "scaled: -1e-300 x 2 accepted");
            CHECK(gcut_graph_add_grid_edges_scaled(h, 0, 2, shape, 1, offs, w, &tiny, NULL, 0) ==
                      GCUT_OK, "scaled: -1e-300 x 1e-300 (= -0) refused: %s", gcut_graph_errmsg(h));
            for (e = 0; e < 2; e++) {
                CHECK(gcut_graph_edge_flow(h, e, &f0, &r0, &r1) == GCUT_OK && r0 == 0 && r1 == 0 &&
                          !signbit(r0) && !signbit(r1),
                      "scaled: edge %ld capacity %g / %g (want +0)", (long)e, r0, r1);
            }
            {
                double inf_scale = GCUT_INF;
                w[1] = 0;
                CHECK(gcut_graph_add_grid_edges_scaled(h, 0, 2, shape, 1, offs, w, &inf_scale,
                                                       NULL, 0) == GCUT_OK &&
                          gcut_graph_edge_flow(h, 5, &f0, &r0, &r1) == GCUT_OK && r0 == 0 &&
                          !signbit(r0),
                      "scaled: 0 x inf scale (%s, capacity %g)", gcut_graph_errmsg(h), r0);
            }
            gcut_graph_free(h);
            w[0] = w[1] = 1;
        }
        mem = gcut_graph_memory_used(g);
    }
    CHECK(gcut_graph_maxflow(g, 0, &f) == GCUT_OK && f == 0, "range: a failed call changed the "
          "graph (flow %g)", f);
    CHECK(gcut_graph_add_tweights_range(g, 0, 4, cs, ct) == GCUT_OK, "range: %s",
          gcut_graph_errmsg(g));
    CHECK(gcut_graph_maxflow(g, 0, &f) == GCUT_OK, "range: solve");
    /* node 1 (2 -> 0) feeds node 3's sink only through the edge 1-3 (cap 2);
       node 2 sends min(3, 5) straight through */
    CHECK(f == 3 + 0, "range: flow %g, want 3", f);
    cs[0] = cs[1] = cs[2] = cs[3] = 0;
    ct[0] = ct[1] = ct[2] = 0;
    ct[3] = 7;
    CHECK(gcut_graph_add_tweights_range(g, 0, 4, cs, ct) == GCUT_OK, "range 2: %s",
          gcut_graph_errmsg(g));
    /* node 3 now has source 4 and sink 7 (4 straight through), node 1 adds 2 */
    CHECK(gcut_graph_maxflow(g, GCUT_REUSE_TREES, &f2) == GCUT_OK && f2 == 3 + 4 + 2,
          "range: re-solve flow %g, want 9", f2);
    gcut_graph_free(g);
}

/* ---- bad input -------------------------------------------------------------------- */

static gcut_graph *base_graph(void)
{
    gcut_graph *g = NULL;
    gcut_graph_create(&g, 0, 0, NULL);
    gcut_graph_add_nodes(g, 13, NULL);       /* a 3x4 grid from node 1 */
    gcut_graph_add_tweights(g, 1, 10, 0);
    gcut_graph_add_tweights(g, 12, 0, 10);
    gcut_graph_add_edge(g, 0, 1, 1, 1, NULL);
    return g;
}

static double flow_of(gcut_graph *g)
{
    double f = -1;
    if (gcut_graph_maxflow(g, 0, &f) != GCUT_OK) return -1;
    return f;
}

static void expect_fail(const char *name, gcut_status want, gcut_index first, int ndim,
                        const gcut_index *shape, int n_off, const int *off, const double *cap,
                        const double *rev, int flags)
{
    gcut_graph *g = base_graph(), *ref = base_graph();
    size_t mem = gcut_graph_memory_used(g);
    gcut_status st = gcut_graph_add_grid_edges(g, first, ndim, shape, n_off, off, cap, rev, flags);
    CHECK(st == want, "%s: status %d (%s), want %d", name, st, gcut_graph_errmsg(g), want);
    CHECK(gcut_graph_errmsg(g)[0] != '\0', "%s: no message", name);
    CHECK(gcut_graph_edge_count(g) == 1, "%s: edges %ld after failure", name,
          (long)gcut_graph_edge_count(g));
    CHECK(gcut_graph_memory_used(g) == mem, "%s: memory changed", name);
    CHECK(flow_of(g) == flow_of(ref), "%s: flow differs from the untouched graph", name);
    gcut_graph_free(g);
    gcut_graph_free(ref);
}

static void bad_inputs(void)
{
    gcut_index sh[2] = {3, 4}, big[2] = {4, 4}, neg[2] = {3, -1}, sh1[1] = {12};
    int off[4] = {0, 1, 1, 0}, zero[4] = {0, 1, 0, 0};
    double cap[24], rev[24], c2[24];
    int k;
    gcut_graph *g;
    for (k = 0; k < 24; k++) cap[k] = rev[k] = c2[k] = 1;

    expect_fail("null cap", GCUT_EINVAL, 1, 2, sh, 2, off, NULL, NULL, 0);
    expect_fail("null offsets", GCUT_EINVAL, 1, 2, sh, 2, NULL, cap, NULL, 0);
    expect_fail("null shape", GCUT_EINVAL, 1, 2, NULL, 2, off, cap, NULL, 0);
    expect_fail("ndim 0", GCUT_EINVAL, 1, 0, sh, 2, off, cap, NULL, 0);
    expect_fail("ndim 4", GCUT_EINVAL, 1, 4, sh, 2, off, cap, NULL, 0);
    expect_fail("n_offsets < 0", GCUT_EINVAL, 1, 2, sh, -1, off, cap, NULL, 0);
    expect_fail("flags", GCUT_EINVAL, 1, 2, sh, 2, off, cap, NULL, 8);
    expect_fail("zero offset", GCUT_EINVAL, 1, 2, sh, 2, zero, cap, NULL, 0);
    expect_fail("negative shape", GCUT_EINVAL, 1, 2, neg, 2, off, cap, NULL, 0);
    expect_fail("grid past the nodes", GCUT_ERANGE, 2, 2, sh, 2, off, cap, NULL, 0);
    expect_fail("grid too big", GCUT_ERANGE, 0, 2, big, 2, off, cap, NULL, 0);
    expect_fail("first < 0", GCUT_ERANGE, -1, 2, sh, 2, off, cap, NULL, 0);
    expect_fail("first past the end", GCUT_ERANGE, 14, 1, sh1, 0, off, cap, NULL, 0);
    /* a bad value in the last edge: the earlier ones must not be added */
    c2[12 + 10] = -1;   /* offset 1 (down), position 10 -> 14: outside, ignored ... */
    c2[12 + 7] = -2;    /* ... position 7 -> 11 inside */
    expect_fail("negative cap", GCUT_EINVAL, 1, 2, sh, 2, off, c2, NULL, 0);
    c2[12 + 7] = 1;
    rev[5] = sqrt(-1.0);
    expect_fail("NaN rev", GCUT_EINVAL, 1, 2, sh, 2, off, cap, rev, 0);
    rev[5] = 1;
    c2[3] = GCUT_EXACT_LIMIT;  /* offset 0 (right), position 3: the last column, ignored */
    c2[2] = GCUT_EXACT_LIMIT;  /* position 2 -> 3 inside */
    expect_fail("exactness", GCUT_EOVERFLOW, 1, 2, sh, 2, off, c2, NULL, 0);
    /* values at positions whose neighbour is outside are never read */
    g = base_graph();
    c2[2] = 1;
    c2[12 + 7] = 1;
    rev[3] = sqrt(-1.0);
    CHECK(gcut_graph_add_grid_edges(g, 1, 2, sh, 2, off, c2, rev, 0) == GCUT_OK,
          "border values were read: %s", gcut_graph_errmsg(g));
    CHECK(gcut_graph_edge_count(g) == 1 + 9 + 8, "edges %ld", (long)gcut_graph_edge_count(g));
    gcut_graph_free(g);
    /* empty grids and no offsets are fine */
    g = base_graph();
    CHECK(gcut_graph_add_grid_edges(g, 1, 1, sh1, 0, off, cap, NULL, 0) == GCUT_OK, "empty");
    sh1[0] = 0;
    CHECK(gcut_graph_add_grid_edges(g, 13, 1, sh1, 1, off + 1, cap, NULL, 0) == GCUT_OK,
          "0 nodes: %s", gcut_graph_errmsg(g));
    CHECK(gcut_graph_edge_count(g) == 1, "edges added by empty calls");
    gcut_graph_free(g);
    /* arc limit */
    {
        gcut_graph *g2 = base_graph(), *ref = base_graph();
        gcut_graph_set_option(g2, GCUT_OPT_MAX_ARCS, 20);
        CHECK(gcut_graph_add_grid_edges(g2, 1, 2, sh, 2, off, cap, NULL, 0) == GCUT_ELIMIT,
              "arc limit: %s", gcut_graph_errmsg(g2));
        CHECK(gcut_graph_edge_count(g2) == 1 && flow_of(g2) == flow_of(ref), "arc limit: changed");
        gcut_graph_free(g2);
        gcut_graph_free(ref);
    }
    /* failed allocations: status ENOMEM, graph unchanged; eventually OK */
    {
        int fail, ok = 0;
        for (fail = 0; fail < 40 && !ok; fail++) {
            count_alloc ca;
            gcut_graph *h = NULL;
            gcut_status st;
            ca_init(&ca, -1);
            if (gcut_graph_create(&h, 0, 0, &ca.a) != GCUT_OK) continue;
            gcut_graph_add_nodes(h, 13, NULL);
            gcut_graph_add_edge(h, 0, 1, 1, 1, NULL);
            ca.fail_at = ca.count + fail;
            st = gcut_graph_add_grid_edges(h, 1, 2, sh, 2, off, cap, NULL, 0);
            if (st == GCUT_OK) {
                ok = 1;
                CHECK(gcut_graph_edge_count(h) == 18, "OOM loop: %ld edges",
                      (long)gcut_graph_edge_count(h));
            } else {
                CHECK(st == GCUT_ENOMEM, "OOM loop: status %d", st);
                CHECK(gcut_graph_edge_count(h) == 1, "OOM loop: edges added on failure");
                CHECK(gcut__graph_check(h) == 0, "OOM loop: %s", gcut_graph_errmsg(h));
            }
            gcut_graph_free(h);
            CHECK(ca.live_bytes == 0, "OOM loop: leak of %ld bytes", ca.live_bytes);
        }
        CHECK(ok, "OOM loop never succeeded");
    }
}

static void reserve_tests(void)
{
    gcut_graph *g = NULL;
    gcut_index sh[2] = {30, 40};
    int off[4] = {0, 1, 1, 0};
    double cap[2400];
    size_t mem;
    int k;
    for (k = 0; k < 2400; k++) cap[k] = 1 + k % 3;
    gcut_graph_create(&g, 0, 0, NULL);
    CHECK(gcut_graph_reserve(g, -1, 0) == GCUT_EINVAL, "reserve(-1)");
    CHECK(gcut_graph_reserve(g, 1200, 29 * 40 + 30 * 39) == GCUT_OK, "reserve: %s",
          gcut_graph_errmsg(g));
    CHECK(gcut_graph_node_count(g) == 0 && gcut_graph_edge_count(g) == 0, "reserve added things");
    mem = gcut_graph_memory_used(g);
    gcut_graph_add_nodes(g, 1200, NULL);
    CHECK(gcut_graph_add_grid_edges(g, 0, 2, sh, 2, off, cap, NULL, 0) == GCUT_OK, "grid: %s",
          gcut_graph_errmsg(g));
    CHECK(gcut_graph_edge_count(g) == 29 * 40 + 30 * 39, "edges %ld", (long)gcut_graph_edge_count(g));
    CHECK(gcut_graph_memory_used(g) == mem, "reallocated after reserve: %lu vs %lu bytes",
          (unsigned long)gcut_graph_memory_used(g), (unsigned long)mem);
    gcut_graph_set_option(g, GCUT_OPT_MAX_NODES, 1300);
    CHECK(gcut_graph_reserve(g, 200, 0) == GCUT_ELIMIT, "reserve past the node limit");
    gcut_graph_free(g);
}

int main(int argc, char **argv)
{
    int n = argc > 1 ? atoi(argv[1]) : 3000;
    unsigned long long seed = argc > 2 ? strtoull(argv[2], NULL, 10) : 1;
    random_tests(n, seed);
    scaled_tests(n / 2, seed + 17);
    range_bad_inputs();
    bad_inputs();
    reserve_tests();
    return t_report("test_grid_edges");
}
