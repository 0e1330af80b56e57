/*
 * test_unchanged.c -- the failure contract of gcut.h, for the graph, the binary
 * energy and the multi-label MRF: every call that can fail returns a status and
 * a message naming the problem, and a failed call leaves the object as it was
 * and usable.
 *
 * Method: an object A and its twin T (same seeded random small problem) get the
 * same valid calls in lockstep; A also gets failing calls -- bad ids, NaN /
 * negative / infinite values, a bulk or grid call whose k-th entry is bad after
 * valid ones, integer-exactness overflow, node / arc / memory limits, calls in
 * the wrong order.  After each failure the status and the message are checked,
 * and A's observable state must equal T's:
 *   graph:  node and edge counts, options, flow value, every node's segment,
 *           every edge's flow and residual capacities;
 *   energy: variable count, E at every assignment, the minimizer's values;
 *   mrf:    labels, energy, statistics (and E at random labelings, probed on
 *           both).
 * In the second mode A's allocator fails its k-th allocation, for every k over
 * the whole script: the call that gets GCUT_ENOMEM must say so and leave A
 * equal to T; it is then repeated (the failure is one-shot).  Finally both
 * solve and must agree exactly; nothing may leak.
 *
 *   test_unchanged [graph_seeds] [seed]
 */
#include <math.h>
#include "testutil.h"

static unsigned long cur_seed;
static const double P52 = 4503599627370496.0; /* 2^52 */
static const double P53 = 9007199254740992.0; /* 2^53 */

static gcut_index idx_max(void)
{
    return gcut_index_bits() == 64 ? (gcut_index)0x7fffffffffffffffLL : (gcut_index)0x7fffffff;
}

static double nan_value(void)
{
    volatile double z = 0.0;
    return z / z;
}

static int same_d(double a, double b) { return a == b || (a != a && b != b); }

/* ======================================================================== graph */

#define GMAXN 100
#define GMAXE 6000
#define GBULK 48

typedef struct {
    gcut_index nn, ne;
    double opts[6];
    double flow;
    int seg[GMAXN];
    double ef[GMAXE], rf[GMAXE], rr[GMAXE];
} gsnap;

static gsnap SA, ST;

static void gsnap_take(const gcut_graph *g, gsnap *s)
{
    gcut_index i;
    int o;
    s->nn = gcut_graph_node_count(g);
    s->ne = gcut_graph_edge_count(g);
    for (o = 0; o < 6; o++)
        if (gcut_graph_get_option(g, o + 1, &s->opts[o]) != GCUT_OK) s->opts[o] = -99;
    s->flow = gcut_graph_flow(g);
    for (i = 0; i < s->nn && i < GMAXN; i++) s->seg[i] = gcut_graph_segment(g, i);
    for (i = 0; i < s->ne && i < GMAXE; i++)
        if (gcut_graph_edge_flow(g, i, &s->ef[i], &s->rf[i], &s->rr[i]) != GCUT_OK)
            s->ef[i] = s->rf[i] = s->rr[i] = -99;
}

/* 1 if equal; else prints the first difference */
static int gsnap_eq(const gsnap *a, const gsnap *b, const char *what)
{
    gcut_index i;
    int o;
    if (a->nn != b->nn || a->ne != b->ne) {
        fprintf(stderr, "  seed %lu %s: counts %ld/%ld vs %ld/%ld\n", cur_seed, what, (long)a->nn,
                (long)a->ne, (long)b->nn, (long)b->ne);
        return 0;
    }
    for (o = 0; o < 6; o++)
        if (!same_d(a->opts[o], b->opts[o])) {
            fprintf(stderr, "  seed %lu %s: option %d %g vs %g\n", cur_seed, what, o + 1, a->opts[o],
                    b->opts[o]);
            return 0;
        }
    if (!same_d(a->flow, b->flow)) {
        fprintf(stderr, "  seed %lu %s: flow %.17g vs %.17g\n", cur_seed, what, a->flow, b->flow);
        return 0;
    }
    for (i = 0; i < a->nn && i < GMAXN; i++)
        if (a->seg[i] != b->seg[i]) {
            fprintf(stderr, "  seed %lu %s: segment of node %ld %d vs %d\n", cur_seed, what, (long)i,
                    a->seg[i], b->seg[i]);
            return 0;
        }
    for (i = 0; i < a->ne && i < GMAXE; i++)
        if (!same_d(a->ef[i], b->ef[i]) || !same_d(a->rf[i], b->rf[i]) ||
            !same_d(a->rr[i], b->rr[i])) {
            fprintf(stderr, "  seed %lu %s: edge %ld flow/residuals %g %g %g vs %g %g %g\n",
                    cur_seed, what, (long)i, a->ef[i], a->rf[i], a->rr[i], b->ef[i], b->rf[i],
                    b->rr[i]);
            return 0;
        }
    return 1;
}

enum {
    G_NODES, G_EDGE, G_EDGES, G_TW, G_TWB, G_TWR, G_GRID, G_GRIDS, G_SETCAP, G_MARK,
    G_RESERVE, G_MAXFLOW, G_OPTION, G_NOPS
};

typedef struct {
    int type;
    gcut_index n, i, j, first;
    double c, r;
    size_t k;
    gcut_index ii[GBULK], jj[GBULK];
    double cc[GBULK], rr[GBULK];
    int ndim, nof, flags, offs[9], use_rev, use_w, use_sc, use_rsc, opt;
    gcut_index shape[3];
    double gcap[3 * GBULK], grev[3 * GBULK], sc[3], rsc[3];
    double val, flow_out;
} gop;

static gcut_status gapply(gcut_graph *g, gop *op)
{
    switch (op->type) {
    case G_NODES: return gcut_graph_add_nodes(g, op->n, NULL);
    case G_EDGE: return gcut_graph_add_edge(g, op->i, op->j, op->c, op->r, NULL);
    case G_EDGES: return gcut_graph_add_edges(g, op->k, op->ii, op->jj, op->cc, op->rr);
    case G_TW: return gcut_graph_add_tweights(g, op->i, op->c, op->r);
    case G_TWB: return gcut_graph_add_tweights_bulk(g, op->k, op->ii, op->cc, op->rr);
    case G_TWR: return gcut_graph_add_tweights_range(g, op->first, op->k, op->cc, op->rr);
    case G_GRID:
        return gcut_graph_add_grid_edges(g, op->first, op->ndim, op->shape, op->nof, op->offs,
                                         op->gcap, op->use_rev ? op->grev : NULL, op->flags);
    case G_GRIDS:
        return gcut_graph_add_grid_edges_scaled(g, op->first, op->ndim, op->shape, op->nof,
                                                op->offs, op->use_w ? op->gcap : NULL,
                                                op->use_sc ? op->sc : NULL,
                                                op->use_rsc ? op->rsc : NULL, op->flags);
    case G_SETCAP: return gcut_graph_set_edge_capacity(g, op->i, op->c, op->r);
    case G_MARK: return gcut_graph_mark_node(g, op->i);
    case G_RESERVE: return gcut_graph_reserve(g, op->n, op->i);
    case G_MAXFLOW: op->flow_out = -7; return gcut_graph_maxflow(g, op->flags, &op->flow_out);
    case G_OPTION: return gcut_graph_set_option(g, op->opt, op->val);
    default: return GCUT_EINVAL;
    }
}

typedef struct {
    gcut_graph *a, *t;
    count_alloc *ca; /* A's allocator */
    rng r;
    int oom;         /* allocation-failure mode: ENOMEM is checked and retried */
    int solved;      /* a maxflow has succeeded */
    gcut_index inf_edge;
    long n_checked, n_enomem;
} gctx;

/* the grid of op: product of the shape */
static gcut_index grid_n(const gop *op)
{
    gcut_index n = 1;
    int d;
    for (d = 0; d < op->ndim; d++) n *= op->shape[d];
    return n;
}

/* position p's neighbour at offset k inside the grid? */
static int grid_inside(const gop *op, gcut_index p, int k)
{
    gcut_index c[3], rem = p;
    int d;
    for (d = op->ndim - 1; d >= 0; d--) {
        c[d] = rem % op->shape[d];
        rem /= op->shape[d];
    }
    for (d = 0; d < op->ndim; d++) {
        gcut_index q = c[d] + op->offs[k * op->ndim + d];
        if (q < 0 || q >= op->shape[d]) return 0;
    }
    return 1;
}

static void gen_grid(gctx *c, gop *op, gcut_index nn, int scaled)
{
    rng *r = &c->r;
    gcut_index n, p, lim = nn < GBULK ? nn : GBULK;
    int d, k;
    op->type = scaled ? G_GRIDS : G_GRID;
    do {
        op->ndim = 1 + rng_int(r, 3);
        for (d = 0; d < op->ndim; d++) op->shape[d] = 1 + rng_int(r, op->ndim == 1 ? 12 : 4);
    } while (grid_n(op) > lim);
    n = grid_n(op);
    op->first = rng_int(r, (int)(nn - n + 1));
    op->nof = 1 + rng_int(r, 3);
    for (k = 0; k < op->nof; k++) {
        int nz;
        do {
            nz = 0;
            for (d = 0; d < op->ndim; d++) {
                op->offs[k * op->ndim + d] = rng_int(r, 3) - 1;
                nz |= op->offs[k * op->ndim + d] != 0;
            }
        } while (!nz);
    }
    for (p = 0; p < (gcut_index)op->nof * n; p++) {
        op->gcap[p] = rng_int(r, 3) == 0 ? 0 : rng_int(r, 6);
        op->grev[p] = rng_int(r, 3) == 0 ? 0 : rng_int(r, 6);
    }
    op->use_rev = rng_int(r, 2);
    op->use_w = rng_int(r, 4) != 0;
    op->use_sc = rng_int(r, 3) != 0;
    op->use_rsc = rng_int(r, 2);
    for (k = 0; k < 3; k++) {
        op->sc[k] = rng_int(r, 4);
        op->rsc[k] = rng_int(r, 4);
    }
    op->flags = rng_int(r, 3) == 0 ? GCUT_GRID_SKIP_ZERO : 0;
}

static double small_cap(rng *r) { return rng_int(r, 4) == 0 ? 0 : 1 + rng_int(r, 9); }

/* A valid call for the current graph. */
static void gen_valid(gctx *c, gop *op)
{
    rng *r = &c->r;
    gcut_index nn = gcut_graph_node_count(c->t), ne = gcut_graph_edge_count(c->t);
    size_t k;
    int w;
    memset(op, 0, sizeof *op);
    if (nn < 2) {
        op->type = G_NODES;
        op->n = 2 + rng_int(r, 30);
        return;
    }
    for (;;) {
        w = rng_int(r, 40);
        if (w < 2) op->type = G_NODES;
        else if (w < 8) op->type = G_EDGE;
        else if (w < 12) op->type = G_EDGES;
        else if (w < 16) op->type = G_TW;
        else if (w < 18) op->type = G_TWB;
        else if (w < 20) op->type = G_TWR;
        else if (w < 23) op->type = G_GRID;
        else if (w < 25) op->type = G_GRIDS;
        else if (w < 29) op->type = G_SETCAP;
        else if (w < 31) op->type = G_MARK;
        else if (w < 32) op->type = G_RESERVE;
        else if (w < 37) op->type = G_MAXFLOW;
        else op->type = G_OPTION;
        if (op->type == G_NODES && nn > GMAXN - 12) continue;
        if ((op->type == G_EDGES || op->type == G_EDGE || op->type == G_GRID ||
             op->type == G_GRIDS) && ne > GMAXE - 3 * GBULK - 2)
            continue;
        if (op->type == G_SETCAP && ne == 0) continue;
        break;
    }
    switch (op->type) {
    case G_NODES: op->n = rng_int(r, 9); break;
    case G_EDGE:
        op->i = rng_int(r, (int)nn);
        op->j = rng_int(r, (int)nn);
        op->c = small_cap(r);
        op->r = small_cap(r);
        if (rng_int(r, 15) == 0) op->c = GCUT_INF;
        if (rng_int(r, 25) == 0 && op->i != op->j && c->inf_edge < 0) {
            op->c = op->r = GCUT_INF; /* infinite both ways: set_edge_capacity refuses it later */
            c->inf_edge = ne;
        }
        break;
    case G_EDGES:
        op->k = 1 + (size_t)rng_int(r, GBULK);
        for (k = 0; k < op->k; k++) {
            op->ii[k] = rng_int(r, (int)nn);
            op->jj[k] = rng_int(r, (int)nn);
            op->cc[k] = small_cap(r);
            op->rr[k] = small_cap(r);
        }
        break;
    case G_TW:
        op->i = rng_int(r, (int)nn);
        op->c = small_cap(r);
        op->r = small_cap(r);
        break;
    case G_TWB:
        op->k = 1 + (size_t)rng_int(r, GBULK);
        for (k = 0; k < op->k; k++) {
            op->ii[k] = rng_int(r, (int)nn);
            op->cc[k] = small_cap(r);
            op->rr[k] = small_cap(r);
        }
        break;
    case G_TWR:
        op->first = rng_int(r, (int)nn);
        op->k = (size_t)rng_int(r, (int)(nn - op->first) + 1);
        if (op->k > GBULK) op->k = GBULK;
        for (k = 0; k < op->k; k++) {
            op->cc[k] = small_cap(r);
            op->rr[k] = small_cap(r);
        }
        break;
    case G_GRID: gen_grid(c, op, nn, 0); break;
    case G_GRIDS: gen_grid(c, op, nn, 1); break;
    case G_SETCAP:
        op->i = rng_int(r, (int)ne);
        if (op->i == c->inf_edge) op->i = (op->i + 1) % ne;
        if (op->i == c->inf_edge) { op->type = G_MARK; op->i = 0; break; }
        op->c = small_cap(r);
        op->r = small_cap(r);
        break;
    case G_MARK: op->i = rng_int(r, (int)nn); break;
    case G_RESERVE:
        op->n = rng_int(r, 10);
        op->i = rng_int(r, 30);
        break;
    case G_MAXFLOW: op->flags = rng_int(r, 2) ? GCUT_REUSE_TREES : 0; break;
    case G_OPTION:
        if (rng_int(r, 2)) {
            static const double alg[3] = {GCUT_ALGO_AUTO, GCUT_ALGO_BK, GCUT_ALGO_EIBFS};
            op->opt = GCUT_OPT_ALGORITHM;
            op->val = alg[rng_int(r, 3)];
        } else {
            static const double ord[3] = {GCUT_ORDER_NONE, GCUT_ORDER_AUTO, GCUT_ORDER_BFS};
            op->opt = GCUT_OPT_ORDER;
            op->val = ord[rng_int(r, 3)];
        }
        break;
    }
}

static void g_check_same(gctx *c, const char *what)
{
    gsnap_take(c->t, &ST);
    gsnap_take(c->a, &SA);
    CHECK(gsnap_eq(&SA, &ST, what), "seed %lu: graph differs from its twin after %s", cur_seed, what);
}

/* the same valid call on both */
static void g_dual(gctx *c, gop *op)
{
    gcut_status sa, st;
    double fa;
    sa = gapply(c->a, op);
    fa = op->flow_out;
    if (sa == GCUT_ENOMEM && c->oom) {
        const char *m = gcut_graph_errmsg(c->a);
        c->n_enomem++;
        CHECK(strstr(m, "out of memory") != NULL, "seed %lu: op %d: ENOMEM message '%s'", cur_seed,
              op->type, m);
        gsnap_take(c->a, &SA);
        CHECK(gsnap_eq(&SA, &ST, "ENOMEM"), "seed %lu: op %d: graph changed by a call that failed "
              "with ENOMEM (%s)", cur_seed, op->type, m);
        sa = gapply(c->a, op); /* the failure was one-shot */
        fa = op->flow_out;
    }
    st = gapply(c->t, op);
    CHECK(sa == st, "seed %lu: op %d: status %d vs twin %d (%s / %s)", cur_seed, op->type, sa, st,
          gcut_graph_errmsg(c->a), gcut_graph_errmsg(c->t));
    if (op->type == G_MAXFLOW && sa == GCUT_OK) {
        CHECK(fa == op->flow_out, "seed %lu: maxflow %.17g vs twin %.17g", cur_seed, fa, op->flow_out);
        c->solved = 1;
    }
    g_check_same(c, "a valid call");
}

/* after a failing call on A: status, message, state == twin's */
static void g_expect(gctx *c, const char *what, gcut_status st, gcut_status want, const char *sub)
{
    const char *m = gcut_graph_errmsg(c->a);
    c->n_checked++;
    CHECK(st == want, "seed %lu: %s: status %d (%s), expected %d", cur_seed, what, st, m, want);
    CHECK(m[0] != '\0' && (sub == NULL || strstr(m, sub) != NULL),
          "seed %lu: %s: message '%s' does not contain '%s'", cur_seed, what, m, sub ? sub : "");
    gsnap_take(c->a, &SA);
    CHECK(gsnap_eq(&SA, &ST, what), "seed %lu: %s: the failed call changed the graph", cur_seed, what);
}

static char want_buf[256];

static const char *fmt1(const char *fmt, long a, long b, long d)
{
    sprintf(want_buf, fmt, a, b, d);
    return want_buf;
}

/* One failing call on A (T unchanged). */
static void g_fail(gctx *c)
{
    rng *r = &c->r;
    gop op;
    gcut_index nn = gcut_graph_node_count(c->a), ne = gcut_graph_edge_count(c->a);
    double nanv = nan_value();
    gcut_status st;
    int kind = rng_int(r, 30);
    size_t k, bad;
    memset(&op, 0, sizeof op);
    switch (kind) {
    case 0: /* add_edge: node id */
        op.type = G_EDGE;
        op.i = rng_int(r, 2) ? nn + rng_int(r, 3) : -1 - rng_int(r, 3);
        op.j = rng_int(r, (int)nn);
        if (rng_int(r, 2)) { gcut_index t = op.i; op.i = op.j; op.j = t; }
        op.c = 1; op.r = 1;
        st = gapply(c->a, &op);
        g_expect(c, "add_edge(bad id)", st, GCUT_ERANGE,
                 fmt1("add_edge: node %ld not in [0,%ld)", (long)(op.i < 0 || op.i >= nn ? op.i : op.j),
                      (long)nn, 0));
        break;
    case 1: /* add_edge: capacity */
        op.type = G_EDGE;
        op.i = rng_int(r, (int)nn);
        op.j = (op.i + 1) % nn;
        op.c = 1; op.r = 2;
        if (rng_int(r, 2)) op.c = rng_int(r, 2) ? nanv : -1.5; else op.r = rng_int(r, 2) ? -GCUT_INF : -3;
        st = gapply(c->a, &op);
        g_expect(c, "add_edge(bad capacity)", st, GCUT_EINVAL, "is negative or NaN");
        break;
    case 2: /* add_edge: exactness */
        op.type = G_EDGE;
        op.i = rng_int(r, (int)nn);
        op.j = (op.i + 1) % nn;
        op.c = P52; op.r = P52;
        st = gapply(c->a, &op);
        g_expect(c, "add_edge(2^53)", st, GCUT_EOVERFLOW, "reach 2^53");
        break;
    case 3: case 4: { /* add_edges: entry `bad` is bad, the others valid */
        int how = rng_int(r, 4);
        op.type = G_EDGES;
        op.k = 2 + (size_t)rng_int(r, GBULK - 1);
        for (k = 0; k < op.k; k++) {
            op.ii[k] = rng_int(r, (int)nn);
            op.jj[k] = rng_int(r, (int)nn);
            op.cc[k] = small_cap(r);
            op.rr[k] = small_cap(r);
        }
        bad = (size_t)rng_int(r, (int)op.k);
        if (how == 0) {
            op.jj[bad] = nn + rng_int(r, 4);
            st = gapply(c->a, &op);
            sprintf(want_buf, "add_edges: edge %lu: node %ld not in [0,%ld)", (unsigned long)bad,
                    (long)op.jj[bad], (long)nn);
            g_expect(c, "add_edges(k-th id)", st, GCUT_ERANGE, want_buf);
        } else if (how == 1) {
            op.cc[bad] = nanv;
            st = gapply(c->a, &op);
            sprintf(want_buf, "add_edges: edge %lu (%ld, %ld): capacity ",
                    (unsigned long)bad, (long)op.ii[bad], (long)op.jj[bad]);
            g_expect(c, "add_edges(k-th NaN)", st, GCUT_EINVAL, want_buf);
        } else if (how == 2) {
            op.rr[bad] = -2;
            st = gapply(c->a, &op);
            sprintf(want_buf, "add_edges: edge %lu (%ld, %ld): capacity -2 is negative or NaN",
                    (unsigned long)bad, (long)op.ii[bad], (long)op.jj[bad]);
            g_expect(c, "add_edges(k-th negative)", st, GCUT_EINVAL, want_buf);
        } else {
            op.cc[bad] = P52 + 2;
            op.rr[bad] = P52;
            st = gapply(c->a, &op);
            sprintf(want_buf, "add_edges(%ld, %ld): integer capacities", (long)op.ii[bad],
                    (long)op.jj[bad]);
            g_expect(c, "add_edges(k-th 2^53)", st, GCUT_EOVERFLOW, want_buf);
        }
        break;
    }
    case 5: /* add_tweights */
        op.type = G_TW;
        op.i = rng_int(r, (int)nn);
        op.c = 1; op.r = 1;
        switch (rng_int(r, 4)) {
        case 0:
            op.i = rng_int(r, 2) ? nn + rng_int(r, 3) : -1;
            st = gapply(c->a, &op);
            g_expect(c, "add_tweights(bad id)", st, GCUT_ERANGE,
                     fmt1("add_tweights: node %ld not in [0,%ld)", (long)op.i, (long)nn, 0));
            break;
        case 1:
            if (rng_int(r, 2)) op.c = nanv; else op.r = -GCUT_INF;
            st = gapply(c->a, &op);
            g_expect(c, "add_tweights(NaN/-inf)", st, GCUT_EINVAL, "is NaN or -inf");
            break;
        case 2:
            if (c->solved) return; /* negative deltas are allowed after a maxflow */
            op.r = -1;
            st = gapply(c->a, &op);
            g_expect(c, "add_tweights(negative)", st, GCUT_EINVAL, "negative capacity -1 before the first maxflow");
            break;
        default:
            op.c = P53 - 1;
            st = gapply(c->a, &op);
            g_expect(c, "add_tweights(2^53)", st, GCUT_EOVERFLOW, "integer terminal capacities sum to");
            break;
        }
        break;
    case 6: case 7: { /* t-links in bulk / range, entry `bad` is bad */
        int how = rng_int(r, 3), range = kind == 7;
        op.type = range ? G_TWR : G_TWB;
        if (range) {
            op.first = rng_int(r, (int)nn - 1);
            op.k = 1 + (size_t)rng_int(r, (int)(nn - op.first));
            if (op.k > GBULK) op.k = GBULK;
        } else {
            op.k = 1 + (size_t)rng_int(r, GBULK);
        }
        for (k = 0; k < op.k; k++) {
            op.ii[k] = rng_int(r, (int)nn);
            op.cc[k] = small_cap(r);
            op.rr[k] = small_cap(r);
        }
        bad = (size_t)rng_int(r, (int)op.k);
        if (how == 0 && !range) {
            op.ii[bad] = nn + 2;
            st = gapply(c->a, &op);
            sprintf(want_buf, "add_tweights_bulk: node %ld not in [0,%ld) at entry %lu (node %ld)",
                    (long)(nn + 2), (long)nn, (unsigned long)bad, (long)(nn + 2));
            g_expect(c, "add_tweights_bulk(k-th id)", st, GCUT_ERANGE, want_buf);
        } else if (how == 0) {
            op.k = (size_t)(nn - op.first) + 1 + (size_t)rng_int(r, 3);
            if (op.k > GBULK) { op.first = nn - GBULK + 2; op.k = GBULK; }
            st = gapply(c->a, &op);
            g_expect(c, "add_tweights_range(range)", st, GCUT_ERANGE, "add_tweights_range: nodes");
        } else if (how == 1) {
            if (rng_int(r, 2) || c->solved) op.cc[bad] = nanv; else op.rr[bad] = -4;
            st = gapply(c->a, &op);
            sprintf(want_buf, "%s: entry %lu (node %ld): ", range ? "add_tweights_range" : "add_tweights_bulk",
                    (unsigned long)bad, (long)(range ? op.first + (gcut_index)bad : op.ii[bad]));
            g_expect(c, "t-links(k-th value)", st, GCUT_EINVAL, want_buf);
        } else {
            op.cc[bad] = P53 - 1;
            op.rr[bad] = 1;
            st = gapply(c->a, &op);
            g_expect(c, "t-links(k-th 2^53)", st, GCUT_EOVERFLOW, "integer terminal capacities sum to");
        }
        break;
    }
    case 8: case 9: case 10: { /* grid: a bad entry in the middle */
        gcut_index n, p = 0;
        int kk = 0, found = 0, tries, how = rng_int(r, 3);
        const char *name = kind == 10 ? "add_grid_edges_scaled" : "add_grid_edges";
        gen_grid(c, &op, nn, kind == 10);
        n = grid_n(&op);
        for (tries = 0; tries < 50 && !found; tries++) {
            kk = rng_int(r, op.nof);
            p = rng_int(r, (int)n);
            found = grid_inside(&op, p, kk);
        }
        if (!found) return;
        if (kind != 10) {
            double *v = (op.use_rev && rng_int(r, 2)) ? op.grev : op.gcap;
            if (how == 0) v[kk * n + p] = nanv;
            else if (how == 1) v[kk * n + p] = -1;
            else { op.gcap[kk * n + p] = P52; op.grev[kk * n + p] = P52; }
        } else {
            int q;
            op.use_w = 1;
            op.use_sc = 1;
            for (q = 0; q < 3; q++) { op.sc[q] = 1 + rng_int(r, 3); op.rsc[q] = 1 + rng_int(r, 3); }
            if (how == 2) op.sc[kk] = op.rsc[kk] = 1;
            op.gcap[p] = how == 0 ? nanv : how == 1 ? -1 : P52;
            for (q = 0; q < op.nof; q++) /* the first offset that reads it */
                if (grid_inside(&op, p, q)) { kk = q; break; }
            if (how == 2) { /* 2^52 x scale: the first offset with sum >= 2^53 */
                for (q = 0; q < op.nof; q++)
                    if (grid_inside(&op, p, q) &&
                        P52 * op.sc[q] + P52 * (op.use_rsc ? op.rsc[q] : op.sc[q]) >= P53) {
                        kk = q;
                        break;
                    }
            }
        }
        st = gapply(c->a, &op);
        sprintf(want_buf, "%s: offset %d, position %ld (node %ld -> ", name, kk, (long)p,
                (long)(op.first + p));
        g_expect(c, "grid(bad entry in the middle)", st, how == 2 ? GCUT_EOVERFLOW : GCUT_EINVAL,
                 want_buf);
        break;
    }
    case 11: { /* grid: structural errors */
        int how = rng_int(r, 5);
        gen_grid(c, &op, nn, rng_int(r, 2));
        if (how == 0) {
            op.first = nn - grid_n(&op) + 1 + rng_int(r, 3);
            st = gapply(c->a, &op);
            g_expect(c, "grid(outside)", st, GCUT_ERANGE, "is not inside [0,");
        } else if (how == 1) {
            int d, k2 = rng_int(r, op.nof);
            for (d = 0; d < op.ndim; d++) op.offs[k2 * op.ndim + d] = 0;
            st = gapply(c->a, &op);
            sprintf(want_buf, "offset %d is all zero", k2);
            g_expect(c, "grid(zero offset)", st, GCUT_EINVAL, want_buf);
        } else if (how == 2) {
            op.flags = 6;
            st = gapply(c->a, &op);
            g_expect(c, "grid(flags)", st, GCUT_EINVAL, "unknown flags");
        } else if (how == 3) {
            op.type = G_GRIDS;
            op.use_sc = 1;
            op.sc[rng_int(r, op.nof)] = rng_int(r, 2) ? -1 : nanv;
            st = gapply(c->a, &op);
            g_expect(c, "grid(scale)", st, GCUT_EINVAL, "is negative or NaN");
        } else {
            op.shape[rng_int(r, op.ndim)] = -2;
            st = gapply(c->a, &op);
            g_expect(c, "grid(shape)", st, GCUT_EINVAL, "< 0");
        }
        break;
    }
    case 12: case 13: /* set_edge_capacity */
        op.type = G_SETCAP;
        if (ne == 0 || rng_int(r, 3) == 0) {
            op.i = rng_int(r, 2) ? ne + rng_int(r, 3) : -1;
            op.c = op.r = 1;
            st = gapply(c->a, &op);
            g_expect(c, "set_edge_capacity(bad id)", st, GCUT_ERANGE,
                     fmt1("set_edge_capacity: edge %ld not in [0,%ld)", (long)op.i, (long)ne, 0));
        } else if (c->inf_edge >= 0 && c->solved && rng_int(r, 2)) {
            op.i = c->inf_edge;
            op.c = 1; op.r = GCUT_INF;
            st = gapply(c->a, &op);
            g_expect(c, "set_edge_capacity(inf-inf edge)", st, GCUT_EUNSUPPORTED,
                     "infinite in both directions");
        } else {
            int how = rng_int(r, 2);
            op.i = rng_int(r, (int)ne);
            op.c = how ? P52 : 1;
            op.r = how ? P52 : (rng_int(r, 2) ? nanv : -1);
            st = gapply(c->a, &op);
            g_expect(c, "set_edge_capacity(bad value)", st, how ? GCUT_EOVERFLOW : GCUT_EINVAL,
                     how ? "reach 2^53" : "is negative or NaN");
        }
        break;
    case 14: /* mark_node */
        op.type = G_MARK;
        op.i = rng_int(r, 2) ? nn : -2;
        st = gapply(c->a, &op);
        g_expect(c, "mark_node(bad id)", st, GCUT_ERANGE,
                 fmt1("mark_node: node %ld not in [0,%ld)", (long)op.i, (long)nn, 0));
        break;
    case 15: /* maxflow: flags */
        op.type = G_MAXFLOW;
        op.flags = 2 << rng_int(r, 4);
        st = gapply(c->a, &op);
        g_expect(c, "maxflow(flags)", st, GCUT_EINVAL, "maxflow: unknown flags");
        CHECK(op.flow_out == -7, "seed %lu: failed maxflow wrote *flow", cur_seed);
        break;
    case 16: /* add_nodes / reserve */
        switch (rng_int(r, 3)) {
        case 0:
            st = gcut_graph_add_nodes(c->a, -1 - rng_int(r, 5), NULL);
            g_expect(c, "add_nodes(negative)", st, GCUT_EINVAL, "add_nodes: n = -");
            break;
        case 1:
            st = gcut_graph_add_nodes(c->a, idx_max() - 2 - nn + 1 + rng_int(r, 3), NULL);
            g_expect(c, "add_nodes(index range)", st, GCUT_EOVERFLOW, "exceed the index range");
            break;
        default: {
            gcut_index rn = rng_int(r, 2) ? -1 : 3, re = rng_int(r, 2) ? 5 : -7;
            st = gcut_graph_reserve(c->a, rn, re);
            if (st == GCUT_OK) { /* (3, 5) is valid: on the twin too (it may change the arc form) */
                CHECK(gcut_graph_reserve(c->t, rn, re) == GCUT_OK, "reserve");
                g_check_same(c, "reserve");
                return;
            }
            g_expect(c, "reserve(negative)", st, GCUT_EINVAL, "reserve: negative count");
            break;
        }
        }
        break;
    case 17: { /* options */
        static const int optv[7] = {99, GCUT_OPT_MAX_NODES, GCUT_OPT_MAX_ARCS, GCUT_OPT_MEMORY_LIMIT,
                                    GCUT_OPT_ALGORITHM, GCUT_OPT_ORDER, GCUT_OPT_THREADS};
        static const double badv[7] = {1, -1, -5, -1, 7, 9, 0};
        static const char *subs[7] = {"unknown option 99", "negative limit", "negative limit",
                                      "memory limit -1 < 0", "unknown algorithm 7",
                                      "unknown order 9", "threads 0 not in"};
        int o = rng_int(r, 8);
        double v;
        if (o == 7) {
            st = gcut_graph_set_option(c->a, 1 + rng_int(r, 6), nanv);
            g_expect(c, "set_option(NaN)", st, GCUT_EINVAL, "value is NaN");
        } else {
            st = gcut_graph_set_option(c->a, optv[o], badv[o]);
            g_expect(c, "set_option(bad)", st, GCUT_EINVAL, subs[o]);
        }
        st = gcut_graph_get_option(c->a, 77, &v);
        g_expect(c, "get_option(unknown)", st, GCUT_EINVAL, "get_option: unknown option 77");
        break;
    }
    case 18: { /* results: wrong size, wrong order, bad id */
        unsigned char seg[GMAXN + 4];
        double f;
        st = gcut_graph_get_segments(c->a, seg, (size_t)nn + 1);
        sprintf(want_buf, "get_segments: n = %lu but the graph has %ld nodes",
                (unsigned long)nn + 1, (long)nn);
        g_expect(c, "get_segments(n)", st, GCUT_EINVAL, want_buf);
        if (!c->solved) {
            st = gcut_graph_get_segments(c->a, seg, (size_t)nn);
            /* a failed maxflow (EINFINITE excepted) leaves "no maxflow has run" */
            g_expect(c, "get_segments(before maxflow)", st, GCUT_EMISUSE, "no maxflow has run");
        }
        st = gcut_graph_edge_flow(c->a, ne, &f, NULL, NULL);
        g_expect(c, "edge_flow(bad id)", st, GCUT_ERANGE,
                 fmt1("edge_flow: edge %ld not in [0,%ld)", (long)ne, (long)ne, 0));
        break;
    }
    case 19: case 20: { /* node and arc limits */
        double old;
        gcut_graph_get_option(c->a, GCUT_OPT_MAX_NODES, &old);
        gcut_graph_set_option(c->a, GCUT_OPT_MAX_NODES, (double)nn);
        st = gcut_graph_add_nodes(c->a, 1 + rng_int(r, 4), NULL);
        gcut_graph_set_option(c->a, GCUT_OPT_MAX_NODES, old);
        g_expect(c, "add_nodes(node limit)", st, GCUT_ELIMIT, "exceed the node limit");
        gcut_graph_set_option(c->a, GCUT_OPT_MAX_NODES, (double)nn);
        st = gcut_graph_reserve(c->a, 1, 0);
        gcut_graph_set_option(c->a, GCUT_OPT_MAX_NODES, old);
        g_expect(c, "reserve(node limit)", st, GCUT_ELIMIT, "exceed the node limit");

        gcut_graph_get_option(c->a, GCUT_OPT_MAX_ARCS, &old);
        gcut_graph_set_option(c->a, GCUT_OPT_MAX_ARCS, (double)(2 * ne + rng_int(r, 2)));
        switch (rng_int(r, 4)) {
        case 0:
            op.type = G_EDGE; op.i = 0; op.j = 1; op.c = 1; op.r = 0;
            break;
        case 1:
            op.type = G_EDGES; op.k = 3;
            op.ii[0] = 0; op.jj[0] = 1; op.ii[1] = 1; op.jj[1] = 0; op.ii[2] = 0; op.jj[2] = 0;
            op.cc[0] = op.cc[1] = op.cc[2] = op.rr[0] = op.rr[1] = op.rr[2] = 1;
            break;
        case 2:
            op.type = G_RESERVE; op.n = 0; op.i = 1 + rng_int(r, 5);
            break;
        default:
            gen_grid(c, &op, nn, rng_int(r, 2));
            { /* at least one edge: offset 0 along axis 0, shape[0] >= 2 */
                int d;
                op.offs[0] = 1;
                for (d = 1; d < op.ndim; d++) { op.offs[d] = 0; op.shape[d] = 1; }
                if (op.shape[0] < 2) op.shape[0] = 2;
                op.first = 0;
            }
            op.flags = 0;
            op.use_sc = 0; op.use_rsc = 0; op.use_w = 0;
            break;
        }
        st = gapply(c->a, &op);
        gcut_graph_set_option(c->a, GCUT_OPT_MAX_ARCS, old);
        g_expect(c, "edges(arc limit)", st, GCUT_ELIMIT, "exceed the arc limit");
        break;
    }
    case 21: case 22: { /* memory limit */
        static gcut_index big_i[20000], big_j[20000];
        static double big_c[20000];
        int how = rng_int(r, 4);
        size_t used = gcut_graph_memory_used(c->a);
        gcut_graph_set_option(c->a, GCUT_OPT_MEMORY_LIMIT, (double)used + rng_int(r, 64));
        if (how == 0) {
            st = gcut_graph_add_nodes(c->a, 100000, NULL);
            gcut_graph_set_option(c->a, GCUT_OPT_MEMORY_LIMIT, 0);
            g_expect(c, "add_nodes(memory limit)", st, GCUT_ELIMIT, "add_nodes: memory limit of ");
        } else if (how == 1) {
            for (k = 0; k < 20000; k++) { big_i[k] = 0; big_j[k] = 1; big_c[k] = 1; }
            st = gcut_graph_add_edges(c->a, 20000, big_i, big_j, big_c, big_c);
            gcut_graph_set_option(c->a, GCUT_OPT_MEMORY_LIMIT, 0);
            g_expect(c, "add_edges(memory limit)", st, GCUT_ELIMIT, "add_edges: memory limit of ");
        } else if (how == 2) {
            st = gcut_graph_reserve(c->a, 1000, 1000);
            gcut_graph_set_option(c->a, GCUT_OPT_MEMORY_LIMIT, 0);
            g_expect(c, "reserve(memory limit)", st, GCUT_ELIMIT, "reserve: memory limit of ");
        } else {
            /* a solve under a tight limit: fails (buffers, ordered copy) or works */
            op.type = G_MAXFLOW;
            op.flags = rng_int(r, 2) ? GCUT_REUSE_TREES : 0;
            gcut_graph_set_option(c->a, GCUT_OPT_MEMORY_LIMIT, (double)used);
            st = gapply(c->a, &op);
            gcut_graph_set_option(c->a, GCUT_OPT_MEMORY_LIMIT, 0);
            if (st == GCUT_OK) {
                double fa = op.flow_out;
                CHECK(gapply(c->t, &op) == GCUT_OK && fa == op.flow_out, "seed %lu: maxflow", cur_seed);
                c->solved = 1;
                g_check_same(c, "maxflow under a memory limit");
            } else {
                g_expect(c, "maxflow(memory limit)", st, GCUT_ELIMIT, "memory limit of ");
            }
        }
        break;
    }
    default:
        return;
    }
}

/* One random graph's life: valid calls in lockstep, failing calls on A. */
static int g_script(unsigned long seed, count_alloc *ca, int oom, int inject, long *checked,
                    long *enomem)
{
    gctx c;
    gop op;
    gcut_status st;
    int step, steps;
    memset(&c, 0, sizeof c);
    cur_seed = seed;
    rng_seed(&c.r, seed);
    c.ca = ca;
    c.oom = oom;
    c.inf_edge = -1;
    steps = 20 + rng_int(&c.r, 40);
    if (rng_int(&c.r, 3) == 0) {
        /* from DIMACS text: the reader leaves the graph in its node-contiguous
           (CSR) arc form, which later edge additions convert back */
        char text[8192], err[256];
        size_t len = 0;
        int nd = 4 + rng_int(&c.r, 20), m = rng_int(&c.r, 60), s = 1 + rng_int(&c.r, nd), t, a;
        do t = 1 + rng_int(&c.r, nd); while (t == s);
        len += (size_t)sprintf(text + len, "c random\np max %d %d\nn %d s\nn %d t\n", nd, m, s, t);
        for (a = 0; a < m; a++) {
            int u = 1 + rng_int(&c.r, nd), v = 1 + rng_int(&c.r, nd);
            len += (size_t)sprintf(text + len, "a %d %d %d\n", u, v, rng_int(&c.r, 9));
        }
        {
            /* the reader tolerates a failed CSR conversion (the graph then stays in
               the linked form: same graph, other arc order, so other but equally
               maximal flows): allocation failures start after it */
            long fk = ca->fail_at;
            ca->fail_at = -1;
            st = gcut_dimacs_parse(&c.a, text, len, "random", &ca->a, err, sizeof err);
            ca->fail_at = fk >= 0 ? fk + ca->count : -1;
        }
        CHECK(st == GCUT_OK, "seed %lu: dimacs: %s", seed, err);
        CHECK(gcut_dimacs_parse(&c.t, text, len, "random", NULL, err, sizeof err) == GCUT_OK, "dimacs");
        if (st != GCUT_OK) return 0;
        if (gcut_graph_edge_count(c.t) > 0) {
            gop tw;
            memset(&tw, 0, sizeof tw);
            tw.type = G_TW;
            tw.c = 1;
            tw.r = 0;
            gsnap_take(c.t, &ST);
            g_dual(&c, &tw);
        }
    } else {
        gcut_index nh = rng_int(&c.r, 3) ? 0 : 10, eh = rng_int(&c.r, 3) ? 0 : 20;
        do {
            st = gcut_graph_create(&c.a, nh, eh, &ca->a);
        } while (st == GCUT_ENOMEM && oom && (c.n_enomem++, 1));
        CHECK(st == GCUT_OK, "create");
        CHECK(gcut_graph_create(&c.t, nh, eh, NULL) == GCUT_OK, "create");
        if (st != GCUT_OK) return 0;
    }
    gsnap_take(c.t, &ST);
    for (step = 0; step < steps; step++) {
        gen_valid(&c, &op);
        g_dual(&c, &op);
        if (inject) {
            int f, nf = rng_int(&c.r, 4);
            if (gcut_graph_node_count(c.t) < 2) nf = 0;
            for (f = 0; f < nf; f++) g_fail(&c);
        }
        if (t_failures > 10) break;
    }
    /* the end: a fresh solve, changes, a re-solve -- both exactly alike */
    memset(&op, 0, sizeof op);
    op.type = G_MAXFLOW;
    g_dual(&c, &op);
    for (step = 0; step < 6; step++) {
        gen_valid(&c, &op);
        if (op.type == G_OPTION) continue;
        g_dual(&c, &op);
        if (inject) g_fail(&c);
    }
    memset(&op, 0, sizeof op);
    op.type = G_MAXFLOW;
    op.flags = GCUT_REUSE_TREES;
    g_dual(&c, &op);
    {
        unsigned char sa[GMAXN], s2[GMAXN];
        gcut_index nn = gcut_graph_node_count(c.t);
        CHECK(gcut_graph_get_segments(c.a, sa, (size_t)nn) == GCUT_OK &&
              gcut_graph_get_segments(c.t, s2, (size_t)nn) == GCUT_OK &&
              memcmp(sa, s2, (size_t)nn) == 0, "seed %lu: segments", seed);
    }
    gcut_graph_free(c.a);
    gcut_graph_free(c.t);
    CHECK(ca->live_bytes == 0 && ca->live_blocks == 0, "seed %lu: leaked %ld bytes", seed,
          ca->live_bytes);
    *checked += c.n_checked;
    *enomem += c.n_enomem;
    return 1;
}

/* An infinite s-t path: GCUT_EINFINITE; after the path is made finite the graph
 * solves to its twin's flow and cut (the twin had the finite capacity from the
 * start). */
static void g_infinite(unsigned long seed, long *checked)
{
    gcut_graph *a = NULL, *t = NULL;
    rng r;
    int n, k, len, prior;
    double fa = -1, ft = -2, cap;
    gcut_index e_fix = -1, i;
    gcut_status st;
    cur_seed = seed;
    rng_seed(&r, seed * 7 + 3);
    n = 6 + rng_int(&r, 20);
    len = 2 + rng_int(&r, n - 3);
    cap = 1 + rng_int(&r, 5);
    prior = rng_int(&r, 2);
    gcut_graph_create(&a, 0, 0, NULL);
    gcut_graph_create(&t, 0, 0, NULL);
    gcut_graph_add_nodes(a, n, NULL);
    gcut_graph_add_nodes(t, n, NULL);
    /* random finite part */
    for (k = 0; k < 3 * n; k++) {
        gcut_index x = rng_int(&r, n), y = rng_int(&r, n);
        double c1 = rng_int(&r, 5), c2 = rng_int(&r, 5);
        gcut_graph_add_edge(a, x, y, c1, c2, NULL);
        gcut_graph_add_edge(t, x, y, c1, c2, NULL);
    }
    for (k = 0; k < n; k++) {
        double c1 = rng_int(&r, 5), c2 = rng_int(&r, 5);
        gcut_graph_add_tweights(a, k, c1, c2);
        gcut_graph_add_tweights(t, k, c1, c2);
    }
    /* infinite chain 0 -> 1 -> ... -> len, source INF at 0, sink INF at len */
    gcut_graph_add_tweights(a, 0, GCUT_INF, 0);
    gcut_graph_add_tweights(t, 0, GCUT_INF, 0);
    gcut_graph_add_tweights(a, len, 0, GCUT_INF);
    gcut_graph_add_tweights(t, len, 0, GCUT_INF);
    for (i = 0; i < len; i++) {
        gcut_index e;
        gcut_graph_add_edge(a, i, i + 1, GCUT_INF, 0, &e);
        if (i == len / 2) {
            e_fix = e;
            if (prior) gcut_graph_set_edge_capacity(a, e, cap, 0);
            gcut_graph_add_edge(t, i, i + 1, cap, 0, NULL);
        }
        else gcut_graph_add_edge(t, i, i + 1, GCUT_INF, 0, NULL);
    }
    if (prior) { /* solved once with the finite edge; then it becomes infinite */
        CHECK(gcut_graph_maxflow(a, 0, &fa) == GCUT_OK && gcut_graph_maxflow(t, 0, &ft) == GCUT_OK &&
              fa == ft, "seed %lu: first solve %.17g vs %.17g", seed, fa, ft);
        CHECK(gcut_graph_set_edge_capacity(a, e_fix, GCUT_INF, 0) == GCUT_OK, "to infinite");
        cap = 1 + rng_int(&r, 5);
        CHECK(gcut_graph_set_edge_capacity(t, e_fix, cap, 0) == GCUT_OK, "twin");
    }
    st = gcut_graph_maxflow(a, rng_int(&r, 2) ? GCUT_REUSE_TREES : 0, &fa);
    (*checked)++;
    CHECK(st == GCUT_EINFINITE && strstr(gcut_graph_errmsg(a), "infinite-capacity path") != NULL,
          "seed %lu: infinite path: %d %s", seed, st, gcut_graph_errmsg(a));
    CHECK(gcut_graph_node_count(a) == n, "counts");
    /* usable: make the path finite, solve again (a REUSE_TREES solve after the
       failed one starts fresh from the flow already pushed) */
    st = gcut_graph_set_edge_capacity(a, e_fix, cap, 0);
    CHECK(st == GCUT_OK, "seed %lu: set_edge_capacity after EINFINITE: %s", seed, gcut_graph_errmsg(a));
    st = gcut_graph_maxflow(a, rng_int(&r, 2) ? GCUT_REUSE_TREES : 0, &fa);
    CHECK(st == GCUT_OK, "seed %lu: maxflow after EINFINITE: %s", seed, gcut_graph_errmsg(a));
    CHECK(gcut_graph_maxflow(t, prior ? GCUT_REUSE_TREES : 0, &ft) == GCUT_OK, "twin maxflow");
    CHECK(fa == ft, "seed %lu: flow after EINFINITE %.17g, twin %.17g", seed, fa, ft);
    for (i = 0; i < n; i++)
        CHECK(gcut_graph_segment(a, i) == gcut_graph_segment(t, i), "seed %lu: segment %ld", seed,
              (long)i);
    /* and a re-solve after a change */
    gcut_graph_add_tweights(a, n - 1, 0, 3);
    gcut_graph_add_tweights(t, n - 1, 0, 3);
    CHECK(gcut_graph_maxflow(a, GCUT_REUSE_TREES, &fa) == GCUT_OK &&
          gcut_graph_maxflow(t, GCUT_REUSE_TREES, &ft) == GCUT_OK && fa == ft,
          "seed %lu: re-solve after EINFINITE %.17g vs %.17g", seed, fa, ft);
    gcut_graph_free(a);
    gcut_graph_free(t);
}

/* Every observable of two graphs of any size: 1 if equal. */
static int g_full_eq(const gcut_graph *a, const gcut_graph *t, const char *what)
{
    gcut_index n = gcut_graph_node_count(a), m = gcut_graph_edge_count(a), i;
    if (n != gcut_graph_node_count(t) || m != gcut_graph_edge_count(t) ||
        !same_d(gcut_graph_flow(a), gcut_graph_flow(t))) {
        fprintf(stderr, "  seed %lu %s: counts or flow differ (%.17g vs %.17g)\n", cur_seed, what,
                gcut_graph_flow(a), gcut_graph_flow(t));
        return 0;
    }
    for (i = 0; i < n; i++)
        if (gcut_graph_segment(a, i) != gcut_graph_segment(t, i)) {
            fprintf(stderr, "  seed %lu %s: segment of node %ld\n", cur_seed, what, (long)i);
            return 0;
        }
    for (i = 0; i < m; i++) {
        double f1, r1, s1, f2, r2, s2;
        gcut_graph_edge_flow(a, i, &f1, &r1, &s1);
        gcut_graph_edge_flow(t, i, &f2, &r2, &s2);
        if (!same_d(f1, f2) || !same_d(r1, r2) || !same_d(s1, s2)) {
            fprintf(stderr, "  seed %lu %s: edge %ld: %g %g %g vs %g %g %g\n", cur_seed, what,
                    (long)i, f1, r1, s1, f2, r2, s2);
            return 0;
        }
    }
    return 1;
}

/* The two-thread solve (GCUT_OPT_THREADS 2, graphs of >= 4096 nodes; serial in
 * builds without libgc/opt): a 64 x 64 grid, solved, changed, solved afresh
 * again, with the k-th allocation of A failing. */
static int g_threads_run(unsigned long seed, count_alloc *ca, long *enomem)
{
    enum { W = 64, N = W * W };
    static double cap[2 * N], rev[2 * N], cs[N], ct[N];
    static const int offs[4] = {0, 1, 1, 0};
    gcut_index shape[2] = {W, W};
    gcut_graph *a = NULL, *t = NULL;
    rng r;
    int step, k;
    double fa, ft;
    gcut_status sa, st;
    cur_seed = seed;
    rng_seed(&r, seed);
    for (k = 0; k < 2 * N; k++) { cap[k] = rng_int(&r, 6); rev[k] = rng_int(&r, 6); }
    for (k = 0; k < N; k++) { cs[k] = rng_int(&r, 4) ? 0 : rng_int(&r, 12); ct[k] = rng_int(&r, 4) ? 0 : rng_int(&r, 12); }
    while ((sa = gcut_graph_create(&a, 0, 0, &ca->a)) == GCUT_ENOMEM) (*enomem)++;
    if (sa != GCUT_OK || gcut_graph_create(&t, 0, 0, NULL) != GCUT_OK) return 0;
    gcut_graph_set_option(a, GCUT_OPT_THREADS, 2);
    gcut_graph_set_option(t, GCUT_OPT_THREADS, 2);
    if (seed % 2 == 0) { /* threads are built on BK; AUTO may pick the other solver */
        gcut_graph_set_option(a, GCUT_OPT_ALGORITHM, GCUT_ALGO_BK);
        gcut_graph_set_option(t, GCUT_OPT_ALGORITHM, GCUT_ALGO_BK);
    }
    for (step = 0; step < 8; step++) {
        double d[2];
        fa = ft = -1;
        /* A first; on ENOMEM it must equal T (which has not made the call yet) */
#define TWIN_CALL(CALL_A, CALL_T)                                                          \
        do {                                                                               \
            sa = (CALL_A);                                                                 \
            if (sa == GCUT_ENOMEM) {                                                       \
                (*enomem)++;                                                               \
                CHECK(strstr(gcut_graph_errmsg(a), "out of memory") != NULL,               \
                      "seed %lu step %d: ENOMEM message '%s'", seed, step, gcut_graph_errmsg(a)); \
                CHECK(g_full_eq(a, t, "ENOMEM"), "seed %lu step %d: changed by a failed call", \
                      seed, step);                                                         \
                sa = (CALL_A);                                                             \
            }                                                                              \
            st = (CALL_T);                                                                 \
            CHECK(sa == st && sa == GCUT_OK, "seed %lu step %d: %d vs %d (%s)", seed, step, sa, st, \
                  gcut_graph_errmsg(a));                                                   \
        } while (0)
        switch (step) {
        case 0: TWIN_CALL(gcut_graph_add_nodes(a, N, NULL), gcut_graph_add_nodes(t, N, NULL)); break;
        case 1:
            TWIN_CALL(gcut_graph_add_grid_edges(a, 0, 2, shape, 2, offs, cap, rev, 0),
                      gcut_graph_add_grid_edges(t, 0, 2, shape, 2, offs, cap, rev, 0));
            break;
        case 2:
            TWIN_CALL(gcut_graph_add_tweights_range(a, 0, N, cs, ct),
                      gcut_graph_add_tweights_range(t, 0, N, cs, ct));
            break;
        case 3: case 6:
            TWIN_CALL(gcut_graph_maxflow(a, 0, &fa), gcut_graph_maxflow(t, 0, &ft));
            CHECK(fa == ft, "seed %lu: flow %.17g vs %.17g", seed, fa, ft);
            break;
        case 4:
            d[0] = 5; d[1] = rng_int(&r, N);
            TWIN_CALL(gcut_graph_add_tweights(a, (gcut_index)d[1], d[0], 0),
                      gcut_graph_add_tweights(t, (gcut_index)d[1], d[0], 0));
            TWIN_CALL(gcut_graph_set_edge_capacity(a, 7, 1, 1), gcut_graph_set_edge_capacity(t, 7, 1, 1));
            break;
        case 5:
            TWIN_CALL(gcut_graph_maxflow(a, GCUT_REUSE_TREES, &fa),
                      gcut_graph_maxflow(t, GCUT_REUSE_TREES, &ft));
            CHECK(fa == ft, "seed %lu: re-solve %.17g vs %.17g", seed, fa, ft);
            break;
        default:
            TWIN_CALL(gcut_graph_add_edge(a, 0, N - 1, 3, 3, NULL), gcut_graph_add_edge(t, 0, N - 1, 3, 3, NULL));
            TWIN_CALL(gcut_graph_maxflow(a, 0, &fa), gcut_graph_maxflow(t, 0, &ft));
            break;
        }
#undef TWIN_CALL
        CHECK(g_full_eq(a, t, "a valid call"), "seed %lu step %d: differs from the twin", seed, step);
        if (t_failures > 10) break;
    }
    gcut_graph_free(a);
    gcut_graph_free(t);
    CHECK(ca->live_bytes == 0 && ca->live_blocks == 0, "seed %lu: leaked %ld bytes", seed, ca->live_bytes);
    return 1;
}

/* ---- drivers shared by the graph, energy and MRF parts -------------------------- */

typedef void (*script_fn)(unsigned long seed, count_alloc *ca, int oom, int inject,
                          long *checked, long *enomem);

/* Scripts of n_seeds/8 + 1 seeds from base on, each rerun with its k-th allocation
   failing, for every k up to the allocations of a clean run; returns the runs. */
static long oom_every_k(script_fn fn, int n_seeds, unsigned long base, long *enomem)
{
    long runs = 0, s;
    count_alloc ca;
    for (s = 0; s < n_seeds / 8 + 1 && t_failures <= 10; s++) {
        long total, k, dummy = 0;
        unsigned long seed = base + (unsigned long)s;
        ca_init(&ca, -1);
        fn(seed, &ca, 1, 0, &dummy, &dummy);
        total = ca.count;
        for (k = 0; k <= total && t_failures <= 10; k++) {
            ca_init(&ca, k);
            fn(seed, &ca, 1, 0, &dummy, enomem);
            runs++;
        }
    }
    return runs;
}

static void g_script_v(unsigned long seed, count_alloc *ca, int oom, int inject, long *checked,
                       long *enomem)
{
    (void)g_script(seed, ca, oom, inject, checked, enomem);
}

static void test_graph(int n_seeds, unsigned long base)
{
    long checked = 0, enomem = 0, runs = 0, s;
    count_alloc ca;
    for (s = 0; s < n_seeds && t_failures <= 10; s++) {
        ca_init(&ca, -1);
        g_script(base + (unsigned long)s, &ca, 0, 1, &checked, &enomem);
        g_infinite(base + (unsigned long)s, &checked);
    }
    printf("graph: %d random graphs, %ld failing calls checked (status, message, state == twin)\n",
           n_seeds, checked);
    /* the k-th allocation fails, for every k */
    runs = oom_every_k(g_script_v, n_seeds, base + 100000, &enomem);
    printf("graph: allocation failures: %ld runs, %ld ENOMEM returns checked and retried\n", runs,
           enomem);
    CHECK(enomem > 0, "no ENOMEM seen");
    runs = enomem = 0;
    for (s = 0; s < 2 && t_failures <= 10; s++) {
        long total, k, dummy = 0;
        ca_init(&ca, -1);
        g_threads_run(base + 200000 + (unsigned long)s, &ca, &dummy);
        total = ca.count;
        for (k = 0; k <= total && t_failures <= 10; k++) {
            ca_init(&ca, k);
            g_threads_run(base + 200000 + (unsigned long)s, &ca, &enomem);
            runs++;
        }
    }
    printf("graph: two-thread solves of a 64 x 64 grid: %ld runs, %ld ENOMEM returns checked\n",
           runs, enomem);
}

/* ======================================================================= energy */

#define EMAXV 10

typedef struct {
    gcut_index nv;
    double ev[1 << EMAXV];
    int val[EMAXV + 4];
    double tol;
} esnap;

static esnap EA, ET;

static void esnap_take(const gcut_energy *e, esnap *s)
{
    unsigned char x[EMAXV + 4];
    gcut_index nv = gcut_energy_var_count(e), v;
    long a;
    s->nv = nv;
    if (gcut_energy_get_option(e, GCUT_ENERGY_OPT_TOLERANCE, &s->tol) != GCUT_OK) s->tol = -1;
    for (a = 0; a < (1L << nv) && nv <= EMAXV; a++) {
        for (v = 0; v < nv; v++) x[v] = (unsigned char)((a >> v) & 1);
        if (gcut_energy_evaluate(e, x, (size_t)nv, &s->ev[a]) != GCUT_OK) s->ev[a] = -77;
    }
    for (v = 0; v < nv + 2 && v < EMAXV + 4; v++) s->val[v] = gcut_energy_value(e, v);
}

static int esnap_eq(const esnap *a, const esnap *b, const char *what)
{
    long k;
    gcut_index v;
    if (a->nv != b->nv) {
        fprintf(stderr, "  seed %lu %s: %ld vs %ld variables\n", cur_seed, what, (long)a->nv, (long)b->nv);
        return 0;
    }
    if (!same_d(a->tol, b->tol)) {
        fprintf(stderr, "  seed %lu %s: tolerance %g vs %g\n", cur_seed, what, a->tol, b->tol);
        return 0;
    }
    for (k = 0; k < (1L << a->nv); k++)
        if (!same_d(a->ev[k], b->ev[k])) {
            fprintf(stderr, "  seed %lu %s: E(%ld) %.17g vs %.17g\n", cur_seed, what, k, a->ev[k], b->ev[k]);
            return 0;
        }
    for (v = 0; v < a->nv + 2; v++)
        if (a->val[v] != b->val[v]) {
            fprintf(stderr, "  seed %lu %s: value of x%ld %d vs %d\n", cur_seed, what, (long)v, a->val[v],
                    b->val[v]);
            return 0;
        }
    return 1;
}

enum { E_VARS, E_CONST, E_T1, E_T2, E_T3, E_TS1, E_TS2, E_TS3, E_H1, E_H2, E_MIN, E_OPT };

typedef struct {
    int type, a, b, flags, opt;
    gcut_index n, x, y, z, xs[8], ys[8], zs[8];
    double c, t[64], val, out;
    size_t k;
} eop;

static gcut_status eapply(gcut_energy *e, eop *op)
{
    switch (op->type) {
    case E_VARS: return gcut_energy_add_vars(e, op->n, NULL);
    case E_CONST: return gcut_energy_add_constant(e, op->c);
    case E_T1: return gcut_energy_add_term1(e, op->x, op->t[0], op->t[1]);
    case E_T2: return gcut_energy_add_term2(e, op->x, op->y, op->t);
    case E_T3: return gcut_energy_add_term3(e, op->x, op->y, op->z, op->t);
    case E_TS1: return gcut_energy_add_terms1(e, op->k, op->xs, op->t);
    case E_TS2: return gcut_energy_add_terms2(e, op->k, op->xs, op->ys, op->t);
    case E_TS3: return gcut_energy_add_terms3(e, op->k, op->xs, op->ys, op->zs, op->t);
    case E_H1: return gcut_energy_add_hard1(e, op->x, op->a);
    case E_H2: return gcut_energy_add_hard2(e, op->x, op->y, op->a, op->b);
    case E_MIN: op->out = -7; return gcut_energy_minimize(e, op->flags, &op->out);
    case E_OPT: return gcut_energy_set_option(e, op->opt, op->val);
    default: return GCUT_EINVAL;
    }
}

/* a regular pair table (mostly), integer values */
static void e_table2(rng *r, double *t)
{
    t[0] = rng_int(r, 7) - 3;
    t[1] = rng_int(r, 7) - 1;
    t[2] = rng_int(r, 7) - 1;
    t[3] = t[1] + t[2] - t[0] - rng_int(r, 4);
    if (rng_int(r, 12) == 0) t[3] += 5; /* not regular */
}

/* a table whose cubic part is <= 0 and pairs regular: unaries + -c [x y z] */
static void e_table3(rng *r, double *t)
{
    int k;
    double u0 = rng_int(r, 5), u1 = rng_int(r, 5), u2 = rng_int(r, 5), cc = rng_int(r, 4);
    for (k = 0; k < 8; k++)
        t[k] = ((k >> 2) & 1) * u0 + ((k >> 1) & 1) * u1 + (k & 1) * u2 - (k == 7 ? cc : 0);
}

static void e_distinct(rng *r, gcut_index nv, gcut_index *x, gcut_index *y, gcut_index *z)
{
    *x = rng_int(r, (int)nv);
    do *y = rng_int(r, (int)nv); while (*y == *x);
    if (z != NULL) do *z = rng_int(r, (int)nv); while (*z == *x || *z == *y);
}

typedef struct {
    gcut_energy *a, *t;
    rng r;
    int oom;
    long n_checked, n_enomem;
} ectx;

static void e_gen_valid(ectx *c, eop *op)
{
    rng *r = &c->r;
    gcut_index nv = gcut_energy_var_count(c->t);
    size_t k;
    memset(op, 0, sizeof *op);
    if (nv < 3) { op->type = E_VARS; op->n = 3 + rng_int(r, 4); return; }
    for (;;) {
        int w = rng_int(r, 30);
        if (w < 1) op->type = E_VARS;
        else if (w < 2) op->type = E_CONST;
        else if (w < 6) op->type = E_T1;
        else if (w < 12) op->type = E_T2;
        else if (w < 15) op->type = E_T3;
        else if (w < 16) op->type = E_TS1;
        else if (w < 18) op->type = E_TS2;
        else if (w < 19) op->type = E_TS3;
        else if (w < 20) op->type = E_H1;
        else if (w < 21) op->type = E_H2;
        else if (w < 27) op->type = E_MIN;
        else op->type = E_OPT;
        if (op->type == E_VARS && nv >= EMAXV - 1) continue;
        break;
    }
    switch (op->type) {
    case E_VARS: op->n = rng_int(r, 3); break;
    case E_CONST: op->c = rng_int(r, 9) - 4; break;
    case E_T1: op->x = rng_int(r, (int)nv); op->t[0] = rng_int(r, 9) - 4; op->t[1] = rng_int(r, 9) - 4; break;
    case E_T2: e_distinct(r, nv, &op->x, &op->y, NULL); e_table2(r, op->t); break;
    case E_T3: e_distinct(r, nv, &op->x, &op->y, &op->z); e_table3(r, op->t); break;
    case E_TS1:
        op->k = 1 + (size_t)rng_int(r, 8);
        for (k = 0; k < op->k; k++) { op->xs[k] = rng_int(r, (int)nv); op->t[2 * k] = rng_int(r, 5); op->t[2 * k + 1] = rng_int(r, 5); }
        break;
    case E_TS2:
        op->k = 1 + (size_t)rng_int(r, 8);
        for (k = 0; k < op->k; k++) { e_distinct(r, nv, &op->xs[k], &op->ys[k], NULL); e_table2(r, op->t + 4 * k); }
        break;
    case E_TS3:
        op->k = 1 + (size_t)rng_int(r, 6);
        for (k = 0; k < op->k; k++) { e_distinct(r, nv, &op->xs[k], &op->ys[k], &op->zs[k]); e_table3(r, op->t + 8 * k); }
        break;
    case E_H1: op->x = rng_int(r, (int)nv); op->a = rng_int(r, 2); break;
    case E_H2: e_distinct(r, nv, &op->x, &op->y, NULL); op->a = rng_int(r, 2); op->b = 1 - op->a; break;
    case E_MIN: op->flags = rng_int(r, 2) ? GCUT_REUSE_TREES : 0; break;
    case E_OPT: op->opt = GCUT_ENERGY_OPT_TOLERANCE; op->val = rng_int(r, 2) ? 0 : 1e-9; break;
    }
}

static void e_check_same(ectx *c, const char *what)
{
    esnap_take(c->t, &ET);
    esnap_take(c->a, &EA);
    CHECK(esnap_eq(&EA, &ET, what), "seed %lu: energy differs from its twin after %s", cur_seed, what);
}

static void e_dual(ectx *c, eop *op)
{
    gcut_status sa, st;
    double va;
    sa = eapply(c->a, op);
    va = op->out;
    if (sa == GCUT_ENOMEM && c->oom) {
        const char *m = gcut_energy_errmsg(c->a);
        c->n_enomem++;
        CHECK(strstr(m, "out of memory") != NULL, "seed %lu: energy op %d: ENOMEM message '%s'",
              cur_seed, op->type, m);
        esnap_take(c->a, &EA);
        CHECK(esnap_eq(&EA, &ET, "ENOMEM"), "seed %lu: energy op %d changed by a call that failed "
              "with ENOMEM (%s)", cur_seed, op->type, m);
        sa = eapply(c->a, op);
        va = op->out;
    }
    st = eapply(c->t, op);
    CHECK(sa == st, "seed %lu: energy op %d: status %d vs twin %d (%s / %s)", cur_seed, op->type, sa,
          st, gcut_energy_errmsg(c->a), gcut_energy_errmsg(c->t));
    if (op->type == E_MIN && sa == GCUT_OK)
        CHECK(va == op->out, "seed %lu: min %.17g vs twin %.17g", cur_seed, va, op->out);
    e_check_same(c, "a valid call");
}

static void e_expect(ectx *c, const char *what, gcut_status st, gcut_status want, const char *sub)
{
    const char *m = gcut_energy_errmsg(c->a);
    c->n_checked++;
    CHECK(st == want, "seed %lu: %s: status %d (%s), expected %d", cur_seed, what, st, m, want);
    CHECK(m[0] != '\0' && (sub == NULL || strstr(m, sub) != NULL),
          "seed %lu: %s: message '%s' does not contain '%s'", cur_seed, what, m, sub ? sub : "");
    esnap_take(c->a, &EA);
    CHECK(esnap_eq(&EA, &ET, what), "seed %lu: %s: the failed call changed the energy", cur_seed, what);
}

static void e_fail(ectx *c)
{
    rng *r = &c->r;
    eop op;
    gcut_index nv = gcut_energy_var_count(c->a);
    double nanv = nan_value();
    gcut_status st;
    size_t k, bad;
    int kind = rng_int(r, 15);
    memset(&op, 0, sizeof op);
    switch (kind) {
    case 0: /* term1 */
        op.type = E_T1;
        op.x = rng_int(r, (int)nv);
        switch (rng_int(r, 4)) {
        case 0:
            op.x = rng_int(r, 2) ? nv + rng_int(r, 3) : -1;
            st = eapply(c->a, &op);
            e_expect(c, "add_term1(id)", st, GCUT_ERANGE,
                     fmt1("add_term1: variable %ld not in [0,%ld)", (long)op.x, (long)nv, 0));
            break;
        case 1:
            op.t[1] = nanv;
            st = eapply(c->a, &op);
            e_expect(c, "add_term1(NaN)", st, GCUT_EINVAL, "add_term1: value is NaN");
            break;
        case 2:
            op.t[0] = -GCUT_INF;
            st = eapply(c->a, &op);
            e_expect(c, "add_term1(inf)", st, GCUT_EINVAL, "add_term1: value is infinite");
            break;
        default:
            op.t[0] = 2e100;
            st = eapply(c->a, &op);
            e_expect(c, "add_term1(1e100)", st, GCUT_EOVERFLOW, "exceeds GCUT_ENERGY_VALUE_MAX");
            break;
        }
        break;
    case 1: /* term2 / term3 */
        op.type = E_T2;
        e_distinct(r, nv, &op.x, &op.y, &op.z);
        e_table2(r, op.t);
        switch (rng_int(r, 4)) {
        case 0:
            op.y = op.x;
            st = eapply(c->a, &op);
            e_expect(c, "add_term2(x == y)", st, GCUT_EINVAL, "add_term2: x == y");
            break;
        case 1:
            op.t[rng_int(r, 4)] = nanv;
            st = eapply(c->a, &op);
            e_expect(c, "add_term2(NaN)", st, GCUT_EINVAL, "add_term2: value is NaN");
            break;
        case 2:
            op.type = E_T3;
            e_table3(r, op.t);
            op.z = op.y;
            st = eapply(c->a, &op);
            e_expect(c, "add_term3(not distinct)", st, GCUT_EINVAL, "not distinct");
            break;
        default:
            op.type = E_T3;
            e_table3(r, op.t);
            op.z = nv;
            st = eapply(c->a, &op);
            e_expect(c, "add_term3(id)", st, GCUT_ERANGE, "add_term3: variable");
            break;
        }
        break;
    case 2: case 3: case 4: { /* bulk: k-th bad */
        int which = kind - 2;
        const char *nm = which == 0 ? "add_terms1" : which == 1 ? "add_terms2" : "add_terms3";
        int width = which == 0 ? 2 : which == 1 ? 4 : 8;
        op.type = which == 0 ? E_TS1 : which == 1 ? E_TS2 : E_TS3;
        op.k = 2 + (size_t)rng_int(r, 5);
        for (k = 0; k < op.k; k++) {
            if (which == 0) { op.xs[k] = rng_int(r, (int)nv); op.t[2 * k] = 1; op.t[2 * k + 1] = 2; }
            else if (which == 1) { e_distinct(r, nv, &op.xs[k], &op.ys[k], NULL); e_table2(r, op.t + 4 * k); }
            else { e_distinct(r, nv, &op.xs[k], &op.ys[k], &op.zs[k]); e_table3(r, op.t + 8 * k); }
        }
        bad = (size_t)rng_int(r, (int)op.k);
        if (rng_int(r, 2)) {
            op.xs[bad] = nv + 1;
            st = eapply(c->a, &op);
            sprintf(want_buf, "%s[%lu]: variable %ld not in", nm, (unsigned long)bad, (long)(nv + 1));
            e_expect(c, "bulk(k-th id)", st, GCUT_ERANGE, want_buf);
        } else {
            op.t[(size_t)width * bad + (size_t)rng_int(r, width)] = rng_int(r, 2) ? nanv : GCUT_INF;
            st = eapply(c->a, &op);
            sprintf(want_buf, "%s[%lu]: value is", nm, (unsigned long)bad);
            e_expect(c, "bulk(k-th value)", st, GCUT_EINVAL, want_buf);
        }
        break;
    }
    case 5: /* hard constraints */
        e_distinct(r, nv, &op.x, &op.y, NULL);
        if (rng_int(r, 2)) {
            op.type = E_H1;
            op.a = 2;
            st = eapply(c->a, &op);
            e_expect(c, "add_hard1(value)", st, GCUT_EINVAL, "add_hard1: value 2 not 0 or 1");
        } else {
            op.type = E_H2;
            op.a = op.b = rng_int(r, 2);
            st = eapply(c->a, &op);
            e_expect(c, "add_hard2(a == b)", st, GCUT_ENOTREGULAR, "is not regular");
        }
        break;
    case 6: /* wrong order / flags / counts */
        switch (rng_int(r, 3)) {
        case 0:
            op.type = E_MIN;
            op.flags = 4;
            st = eapply(c->a, &op);
            e_expect(c, "minimize(flags)", st, GCUT_EINVAL, "minimize: unknown flags");
            break;
        case 1:
            st = gcut_energy_add_vars(c->a, -2, NULL);
            e_expect(c, "add_vars(negative)", st, GCUT_EINVAL, "add_vars: negative count");
            break;
        default:
            st = gcut_energy_add_vars(c->a, idx_max() - nv + 1, NULL);
            e_expect(c, "add_vars(overflow)", st, GCUT_EOVERFLOW, "would overflow");
            break;
        }
        break;
    case 7: { /* results and options with bad arguments */
        unsigned char x[EMAXV + 4];
        double v;
        gcut_index nn, ee;
        memset(x, 0, sizeof x);
        switch (rng_int(r, 5)) {
        case 0:
            st = gcut_energy_get_values(c->a, x, (size_t)nv + 1);
            e_expect(c, "get_values(n)", st, GCUT_EINVAL, "get_values: n = ");
            break;
        case 1:
            st = gcut_energy_evaluate(c->a, x, (size_t)nv + 2, &v);
            e_expect(c, "evaluate(n)", st, GCUT_EINVAL, "evaluate: n = ");
            break;
        case 2:
            st = gcut_energy_set_option(c->a, GCUT_ENERGY_OPT_TOLERANCE, rng_int(r, 2) ? -1 : nanv);
            e_expect(c, "set_option(tolerance)", st, GCUT_EINVAL, "set_option: ");
            break;
        case 3:
            st = gcut_energy_get_option(c->a, 55, &v);
            e_expect(c, "get_option(unknown)", st, GCUT_EINVAL, "get_option: unknown option 55");
            break;
        default:
            if (gcut_energy_graph_size(c->a, &nn, &ee) == GCUT_OK) return;
            st = gcut_energy_graph_size(c->a, &nn, &ee);
            e_expect(c, "graph_size(no minimize)", st, GCUT_EMISUSE, "graph_size: ");
            break;
        }
        break;
    }
    case 9: { /* memory limit: add_vars, minimize */
        gcut_index nvar = 1000 + rng_int(r, 100);
        gcut_energy_set_option(c->a, GCUT_ENERGY_OPT_MEMORY_LIMIT, 1);
        if (rng_int(r, 2)) {
            st = gcut_energy_add_vars(c->a, nvar, NULL);
            gcut_energy_set_option(c->a, GCUT_ENERGY_OPT_MEMORY_LIMIT, 0);
            e_expect(c, "add_vars(memory limit)", st, GCUT_ELIMIT, "add_vars: memory limit of 1 bytes");
        } else {
            op.type = E_MIN;
            st = eapply(c->a, &op);
            gcut_energy_set_option(c->a, GCUT_ENERGY_OPT_MEMORY_LIMIT, 0);
            if (st == GCUT_OK || st == GCUT_ENOTREGULAR || st == GCUT_EINFINITE) {
                /* the node tables were big enough, or it failed before them: as the twin */
                gcut_status s2 = eapply(c->t, &op);
                CHECK(s2 == st, "seed %lu: minimize %d vs twin %d", cur_seed, st, s2);
                e_check_same(c, "minimize under a memory limit");
            } else {
                e_expect(c, "minimize(memory limit)", st, GCUT_ELIMIT, "minimize (nodes): memory limit of 1 bytes");
            }
        }
        break;
    }
    case 8: { /* memory limit on the energy's tables */
        op.type = E_TS2;
        op.k = 8;
        for (k = 0; k < op.k; k++) { e_distinct(r, nv, &op.xs[k], &op.ys[k], NULL); e_table2(r, op.t + 4 * k); }
        gcut_energy_set_option(c->a, GCUT_ENERGY_OPT_MEMORY_LIMIT, 1);
        st = eapply(c->a, &op);
        gcut_energy_set_option(c->a, GCUT_ENERGY_OPT_MEMORY_LIMIT, 0);
        if (st == GCUT_OK) { /* enough room already: valid */
            CHECK(eapply(c->t, &op) == GCUT_OK, "twin");
            e_check_same(c, "terms under a memory limit");
        } else {
            e_expect(c, "add_terms2(memory limit)", st, GCUT_ELIMIT, "memory limit of 1 bytes exceeded");
        }
        break;
    }
    default:
        return;
    }
}

static void e_script(unsigned long seed, count_alloc *ca, int oom, int inject, long *checked,
                     long *enomem)
{
    ectx c;
    eop op;
    gcut_status st;
    int step, steps;
    memset(&c, 0, sizeof c);
    cur_seed = seed;
    rng_seed(&c.r, seed);
    c.oom = oom;
    steps = 15 + rng_int(&c.r, 30);
    do st = gcut_energy_create(&c.a, rng_int(&c.r, 2) ? 0 : 4, 0, &ca->a);
    while (st == GCUT_ENOMEM && oom && (c.n_enomem++, 1));
    CHECK(st == GCUT_OK && gcut_energy_create(&c.t, 0, 0, NULL) == GCUT_OK, "create");
    esnap_take(c.t, &ET);
    for (step = 0; step < steps; step++) {
        e_gen_valid(&c, &op);
        e_dual(&c, &op);
        if (inject) {
            int f, nf = rng_int(&c.r, 3);
            for (f = 0; f < nf && gcut_energy_var_count(c.t) >= 3; f++) e_fail(&c);
        }
        if (t_failures > 10) break;
    }
    memset(&op, 0, sizeof op);
    op.type = E_MIN;
    e_dual(&c, &op);
    op.flags = GCUT_REUSE_TREES;
    e_dual(&c, &op);
    gcut_energy_free(c.a);
    gcut_energy_free(c.t);
    CHECK(ca->live_bytes == 0 && ca->live_blocks == 0, "seed %lu: energy leaked %ld bytes", seed,
          ca->live_bytes);
    *checked += c.n_checked;
    *enomem += c.n_enomem;
}

static void test_energy(int n_seeds, unsigned long base)
{
    long checked = 0, enomem = 0, runs = 0, s;
    count_alloc ca;
    for (s = 0; s < n_seeds && t_failures <= 10; s++) {
        ca_init(&ca, -1);
        e_script(base + 500000 + (unsigned long)s, &ca, 0, 1, &checked, &enomem);
    }
    printf("energy: %d random energies, %ld failing calls checked\n", n_seeds, checked);
    runs = oom_every_k(e_script, n_seeds, base + 600000, &enomem);
    printf("energy: allocation failures: %ld runs, %ld ENOMEM returns checked and retried\n", runs,
           enomem);
    CHECK(enomem > 0, "no ENOMEM seen");
}

/* ========================================================================== mrf */

#define MMAXN 16

typedef struct {
    int f[MMAXN];
    double energy, stats[6];
} msnap;

static msnap MA, MT;

static void msnap_take(const gcut_mrf *m, int n, msnap *s)
{
    static const int st[6] = {GCUT_STAT_CYCLES, GCUT_STAT_MOVES, GCUT_STAT_TRUNCATED,
                              GCUT_STAT_ENERGY, GCUT_STAT_SKIPPED, GCUT_STAT_FOLDS};
    int k;
    if (gcut_mrf_get_labels(m, s->f, (size_t)n) != GCUT_OK) s->f[0] = -99;
    if (gcut_mrf_energy(m, &s->energy) != GCUT_OK) s->energy = -99;
    for (k = 0; k < 6; k++)
        if (gcut_mrf_stat(m, st[k], &s->stats[k]) != GCUT_OK) s->stats[k] = -99;
}

static int msnap_eq(const msnap *a, const msnap *b, int n, const char *what)
{
    int k;
    for (k = 0; k < n; k++)
        if (a->f[k] != b->f[k]) {
            fprintf(stderr, "  seed %lu %s: label of site %d %d vs %d\n", cur_seed, what, k, a->f[k], b->f[k]);
            return 0;
        }
    if (!same_d(a->energy, b->energy)) {
        fprintf(stderr, "  seed %lu %s: energy %.17g vs %.17g\n", cur_seed, what, a->energy, b->energy);
        return 0;
    }
    for (k = 0; k < 6; k++)
        if (!same_d(a->stats[k], b->stats[k])) {
            fprintf(stderr, "  seed %lu %s: stat #%d %g vs %g\n", cur_seed, what, k, a->stats[k], b->stats[k]);
            return 0;
        }
    return 1;
}

enum { M_DATA, M_DATAF, M_SMOOTH, M_TABLE, M_NB, M_GRID, M_LABELS, M_OPTION, M_OPT, M_PROBE };

typedef struct {
    int type, kind, conn, opt, optimizer;
    double d[MMAXN * 4], v[16], w[64], p0, p1, val, out;
    float df[MMAXN * 4];
    gcut_index s1[32], s2[32], dims[3];
    int labels[MMAXN], use_w;
    size_t n;
} mop;

typedef struct {
    gcut_mrf *a, *t;
    rng r;
    int oom, n, L, W, H, ready;
    long n_checked, n_enomem;
} mctx;

static gcut_status mapply(gcut_mrf *m, mop *op)
{
    switch (op->type) {
    case M_DATA: return gcut_mrf_set_data_costs(m, op->d, op->n);
    case M_DATAF: return gcut_mrf_set_data_costs_f(m, op->df, op->n);
    case M_SMOOTH: return gcut_mrf_set_smooth(m, op->kind, op->p0, op->p1);
    case M_TABLE: return gcut_mrf_set_smooth_table(m, op->kind, op->v, op->n);
    case M_NB: return gcut_mrf_add_neighbors(m, op->n, op->s1, op->s2, op->use_w ? op->w : NULL);
    case M_GRID: return gcut_mrf_set_grid(m, op->dims, op->conn, op->use_w ? op->w : NULL, op->n);
    case M_LABELS: return gcut_mrf_set_labels(m, op->labels, op->n);
    case M_OPTION: return gcut_mrf_set_option(m, op->opt, op->val);
    case M_OPT: op->out = -7; return gcut_mrf_optimize(m, op->optimizer, &op->out);
    default: return GCUT_EINVAL;
    }
}

static void m_gen_valid(mctx *c, mop *op)
{
    rng *r = &c->r;
    int k, L = c->L, n = c->n;
    memset(op, 0, sizeof *op);
    if (c->ready < 2) { /* data and smoothness first */
        op->type = c->ready == 0 ? M_DATA : M_SMOOTH;
    } else {
        int w = rng_int(r, 20);
        op->type = w < 2 ? M_DATA : w < 3 ? M_DATAF : w < 5 ? M_SMOOTH : w < 7 ? M_TABLE :
                   w < 9 ? M_NB : w < 10 ? M_GRID : w < 12 ? M_LABELS : w < 13 ? M_OPTION :
                   w < 18 ? M_OPT : M_PROBE;
    }
    switch (op->type) {
    case M_DATA: case M_DATAF:
        op->n = (size_t)(n * L);
        for (k = 0; k < n * L; k++) { op->d[k] = rng_int(r, 10); op->df[k] = (float)rng_int(r, 10); }
        break;
    case M_SMOOTH:
        op->kind = GCUT_V_POTTS + rng_int(r, 3);
        op->p0 = 1 + rng_int(r, 3);
        op->p1 = rng_int(r, 2) ? -1 : 1 + rng_int(r, 4);
        break;
    case M_TABLE:
        if (rng_int(r, 2)) {
            int a, b;
            op->kind = GCUT_V_TABLE;
            op->n = (size_t)(L * L);
            for (a = 0; a < L; a++) for (b = 0; b < L; b++) op->v[a * L + b] = (a == b) ? 0 : 1 + rng_int(r, 3);
        } else {
            op->kind = GCUT_V_CONVEX;
            op->n = (size_t)L;
            for (k = 0; k < L; k++) op->v[k] = k * k;
        }
        break;
    case M_NB:
        op->n = 1 + (size_t)rng_int(r, 12);
        op->use_w = rng_int(r, 2);
        for (k = 0; k < (int)op->n; k++) {
            op->s1[k] = rng_int(r, n);
            do op->s2[k] = rng_int(r, n); while (op->s2[k] == op->s1[k]);
            op->w[k] = rng_int(r, 4);
        }
        break;
    case M_GRID:
        op->dims[0] = c->W; op->dims[1] = c->H; op->dims[2] = 1;
        op->conn = rng_int(r, 2) ? 4 : 8;
        op->use_w = rng_int(r, 2);
        op->n = op->use_w ? (size_t)(gcut_grid_offsets(op->conn, NULL) * n) : 0;
        for (k = 0; k < (int)op->n; k++) op->w[k] = rng_int(r, 4);
        break;
    case M_LABELS:
        op->n = (size_t)n;
        for (k = 0; k < n; k++) op->labels[k] = rng_int(r, L);
        break;
    case M_OPTION:
        if (rng_int(r, 2)) { op->opt = GCUT_MRF_MAX_CYCLES; op->val = rng_int(r, 3); }
        else { op->opt = GCUT_MRF_SEED; op->val = rng_int(r, 5); }
        break;
    case M_OPT: op->optimizer = GCUT_OPT_EXPANSION + rng_int(r, 3); break;
    default: break;
    }
}

static void m_check_same(mctx *c, const char *what)
{
    msnap_take(c->t, c->n, &MT);
    msnap_take(c->a, c->n, &MA);
    CHECK(msnap_eq(&MA, &MT, c->n, what), "seed %lu: mrf differs from its twin after %s", cur_seed, what);
}

/* E at random labelings, on both (labels restored): compares the data, the
 * smoothness and the pairs held by A and T. */
static void m_probe(mctx *c)
{
    int save[MMAXN], lab[MMAXN], k, p;
    double ea, et;
    gcut_mrf_get_labels(c->t, save, (size_t)c->n);
    for (k = 0; k < 4; k++) {
        for (p = 0; p < c->n; p++) lab[p] = rng_int(&c->r, c->L);
        CHECK(gcut_mrf_set_labels(c->a, lab, (size_t)c->n) == GCUT_OK &&
              gcut_mrf_set_labels(c->t, lab, (size_t)c->n) == GCUT_OK, "probe labels");
        gcut_mrf_energy(c->a, &ea);
        gcut_mrf_energy(c->t, &et);
        CHECK(ea == et, "seed %lu: mrf energy at a probe labeling %.17g vs twin %.17g", cur_seed, ea, et);
    }
    gcut_mrf_set_labels(c->a, save, (size_t)c->n);
    gcut_mrf_set_labels(c->t, save, (size_t)c->n);
}

static void m_dual(mctx *c, mop *op)
{
    gcut_status sa, st;
    double ea;
    int before[MMAXN];
    if (op->type == M_PROBE) { m_probe(c); return; }
    gcut_mrf_get_labels(c->t, before, (size_t)c->n);
    sa = mapply(c->a, op);
    ea = op->out;
    if (sa == GCUT_ENOMEM && c->oom) {
        const char *m = gcut_mrf_errmsg(c->a);
        c->n_enomem++;
        CHECK(strstr(m, "out of memory") != NULL, "seed %lu: mrf op %d: ENOMEM message '%s'", cur_seed,
              op->type, m);
        if (op->type == M_OPT) {
            /* documented: the labeling is the last accepted one, its energy not above the
               start; start again from the twin's labeling */
            double e0 = MT.energy, e1;
            gcut_mrf_energy(c->a, &e1);
            CHECK(e1 <= e0, "seed %lu: energy rose after ENOMEM in optimize", cur_seed);
            gcut_mrf_set_labels(c->a, before, (size_t)c->n);
        } else {
            msnap_take(c->a, c->n, &MA);
            CHECK(msnap_eq(&MA, &MT, c->n, "ENOMEM"), "seed %lu: mrf op %d changed by a call that "
                  "failed with ENOMEM (%s)", cur_seed, op->type, m);
        }
        sa = mapply(c->a, op);
        ea = op->out;
    }
    st = mapply(c->t, op);
    CHECK(sa == st, "seed %lu: mrf op %d: status %d vs twin %d (%s / %s)", cur_seed, op->type, sa, st,
          gcut_mrf_errmsg(c->a), gcut_mrf_errmsg(c->t));
    if (op->type == M_OPT && sa == GCUT_OK)
        CHECK(ea == op->out, "seed %lu: mrf optimize %.17g vs twin %.17g", cur_seed, ea, op->out);
    if (sa == GCUT_OK && (op->type == M_DATA || op->type == M_DATAF || op->type == M_SMOOTH ||
                          op->type == M_TABLE) && c->ready < 2)
        c->ready++;
    m_check_same(c, "a valid call");
}

static void m_expect(mctx *c, const char *what, gcut_status st, gcut_status want, const char *sub)
{
    const char *m = gcut_mrf_errmsg(c->a);
    c->n_checked++;
    CHECK(st == want, "seed %lu: %s: status %d (%s), expected %d", cur_seed, what, st, m, want);
    CHECK(m[0] != '\0' && (sub == NULL || strstr(m, sub) != NULL),
          "seed %lu: %s: message '%s' does not contain '%s'", cur_seed, what, m, sub ? sub : "");
    msnap_take(c->a, c->n, &MA);
    CHECK(msnap_eq(&MA, &MT, c->n, what), "seed %lu: %s: the failed call changed the mrf", cur_seed, what);
}

static void m_fail(mctx *c)
{
    rng *r = &c->r;
    mop op;
    double nanv = nan_value(), v;
    gcut_status st;
    int k, bad, n = c->n, L = c->L;
    int kind = rng_int(r, 12);
    memset(&op, 0, sizeof op);
    switch (kind) {
    case 0: /* data costs: a bad entry in the middle, or the wrong size */
        op.type = rng_int(r, 2) ? M_DATA : M_DATAF;
        op.n = (size_t)(n * L);
        for (k = 0; k < n * L; k++) { op.d[k] = 1 + rng_int(r, 5); op.df[k] = (float)op.d[k]; }
        bad = rng_int(r, n * L);
        if (rng_int(r, 3) == 0) {
            op.n--;
            st = mapply(c->a, &op);
            m_expect(c, "set_data_costs(n)", st, GCUT_EINVAL, "costs (sites x labels), got");
        } else {
            op.d[bad] = rng_int(r, 2) ? nanv : GCUT_INF;
            op.df[bad] = (float)op.d[bad];
            st = mapply(c->a, &op);
            sprintf(want_buf, "cost of site %d, label %d is not finite", bad / L, bad % L);
            m_expect(c, "set_data_costs(k-th)", st, GCUT_EINVAL, want_buf);
        }
        break;
    case 1: /* smoothness */
        op.type = M_SMOOTH;
        switch (rng_int(r, 3)) {
        case 0: op.kind = 9; op.p0 = 1; st = mapply(c->a, &op); m_expect(c, "set_smooth(kind)", st, GCUT_EINVAL, "kind 9 is not"); break;
        case 1: op.kind = GCUT_V_POTTS; op.p0 = -1; st = mapply(c->a, &op); m_expect(c, "set_smooth(p0)", st, GCUT_EINVAL, "must be >= 0"); break;
        default: op.kind = GCUT_V_LINEAR; op.p0 = 1; op.p1 = nanv; st = mapply(c->a, &op); m_expect(c, "set_smooth(NaN)", st, GCUT_EINVAL, "must be finite"); break;
        }
        break;
    case 2: /* smoothness table */
        op.type = M_TABLE;
        op.kind = GCUT_V_TABLE;
        op.n = (size_t)(L * L);
        for (k = 0; k < L * L; k++) op.v[k] = k % (L + 1) ? 1 : 0;
        if (rng_int(r, 2)) {
            bad = rng_int(r, L * L);
            op.v[bad] = nanv;
            st = mapply(c->a, &op);
            sprintf(want_buf, "value %d is not finite", bad);
            m_expect(c, "set_smooth_table(k-th)", st, GCUT_EINVAL, want_buf);
        } else {
            op.n = (size_t)L;
            st = mapply(c->a, &op);
            m_expect(c, "set_smooth_table(n)", st, GCUT_EINVAL, "need ");
        }
        break;
    case 3: case 4: { /* neighbours: k-th bad */
        int how = rng_int(r, 3);
        op.type = M_NB;
        op.n = 2 + (size_t)rng_int(r, 10);
        op.use_w = 1;
        for (k = 0; k < (int)op.n; k++) {
            op.s1[k] = rng_int(r, n);
            do op.s2[k] = rng_int(r, n); while (op.s2[k] == op.s1[k]);
            op.w[k] = rng_int(r, 3);
        }
        bad = rng_int(r, (int)op.n);
        if (how == 0) {
            op.s2[bad] = n + rng_int(r, 3);
            st = mapply(c->a, &op);
            sprintf(want_buf, "pair %d (%ld, %ld) has a site outside", bad, (long)op.s1[bad], (long)op.s2[bad]);
            m_expect(c, "add_neighbors(k-th id)", st, GCUT_ERANGE, want_buf);
        } else if (how == 1) {
            op.s2[bad] = op.s1[bad];
            st = mapply(c->a, &op);
            sprintf(want_buf, "pair %d joins site %ld to itself", bad, (long)op.s1[bad]);
            m_expect(c, "add_neighbors(k-th self)", st, GCUT_EINVAL, want_buf);
        } else {
            op.w[bad] = rng_int(r, 2) ? -1 : nanv;
            st = mapply(c->a, &op);
            sprintf(want_buf, "weight %d is", bad);
            m_expect(c, "add_neighbors(k-th weight)", st, GCUT_EINVAL, want_buf);
        }
        break;
    }
    case 5: { /* grid: a bad weight in the middle, or bad dims / connectivity / size */
        int how = rng_int(r, 4);
        op.type = M_GRID;
        op.dims[0] = c->W; op.dims[1] = c->H; op.dims[2] = 1;
        op.conn = rng_int(r, 2) ? 4 : 8;
        op.use_w = 1;
        op.n = (size_t)(gcut_grid_offsets(op.conn, NULL) * n);
        for (k = 0; k < (int)op.n; k++) op.w[k] = 1 + rng_int(r, 3);
        if (how == 0) {
            bad = rng_int(r, (int)op.n);
            op.w[bad] = rng_int(r, 2) ? -2 : nanv;
            st = mapply(c->a, &op);
            sprintf(want_buf, "weight %d (offset %d, site %d) is", bad, bad / n, bad % n);
            m_expect(c, "set_grid(k-th weight)", st, GCUT_EINVAL, want_buf);
        } else if (how == 1) {
            op.dims[0]++;
            st = mapply(c->a, &op);
            m_expect(c, "set_grid(dims)", st, GCUT_EINVAL, "do not match");
        } else if (how == 2) {
            op.conn = 5;
            st = mapply(c->a, &op);
            m_expect(c, "set_grid(connectivity)", st, GCUT_EINVAL, "connectivity 5 is not");
        } else {
            op.n--;
            st = mapply(c->a, &op);
            m_expect(c, "set_grid(n_weights)", st, GCUT_EINVAL, "weights (");
        }
        break;
    }
    case 6: /* labels: a bad one in the middle */
        op.type = M_LABELS;
        op.n = (size_t)n;
        for (k = 0; k < n; k++) op.labels[k] = rng_int(r, L);
        bad = rng_int(r, n);
        op.labels[bad] = rng_int(r, 2) ? L : -1;
        st = mapply(c->a, &op);
        sprintf(want_buf, "label %d of site %d is outside", op.labels[bad], bad);
        m_expect(c, "set_labels(k-th)", st, GCUT_ERANGE, want_buf);
        break;
    case 7: /* options */
        op.type = M_OPTION;
        switch (rng_int(r, 3)) {
        case 0: op.opt = 4321; op.val = 1; st = mapply(c->a, &op); m_expect(c, "set_option(unknown)", st, GCUT_EINVAL, "unknown option 4321"); break;
        case 1: op.opt = GCUT_MRF_SEED; op.val = -1; st = mapply(c->a, &op); m_expect(c, "set_option(seed)", st, GCUT_ERANGE, NULL); break;
        default: op.opt = GCUT_MRF_MAX_CYCLES; op.val = nanv; st = mapply(c->a, &op); m_expect(c, "set_option(NaN)", st, GCUT_EINVAL, "value is NaN"); break;
        }
        break;
    case 8: /* optimize: unknown optimizer; a V that fails the optimizer's condition */
        op.type = M_OPT;
        op.optimizer = 17;
        st = mapply(c->a, &op);
        m_expect(c, "optimize(optimizer)", st, GCUT_EINVAL, "unknown optimizer 17");
        break;
    case 9: { /* results with bad arguments */
        int lab[MMAXN + 2];
        if (rng_int(r, 2)) {
            st = gcut_mrf_get_labels(c->a, lab, (size_t)n + 1);
            m_expect(c, "get_labels(n)", st, GCUT_EINVAL, "get_labels: need ");
        } else {
            st = gcut_mrf_stat(c->a, 999, &v);
            m_expect(c, "stat(unknown)", st, GCUT_EINVAL, "stat: unknown statistic 999");
        }
        break;
    }
    default:
        return;
    }
}

/* optimize with a V that fails the condition: ENOTREGULAR, nothing changed (the
 * statistics of the last run included) */
static void m_notregular(mctx *c)
{
    mop op;
    gcut_status st;
    int k, L = c->L;
    double v[16];
    if (L < 3) return;
    /* non-metric, non-convex table on A and T, optimize on A only */
    memset(&op, 0, sizeof op);
    op.type = M_TABLE;
    op.kind = GCUT_V_TABLE;
    op.n = (size_t)(L * L);
    for (k = 0; k < L * L; k++) v[k] = 0;
    {
        int a, b;
        for (a = 0; a < L; a++) for (b = 0; b < L; b++) v[a * L + b] = (a - b) * (a - b);
    }
    memcpy(op.v, v, sizeof v);
    m_dual(c, &op); /* quadratic: semimetric (swap), convex (exact), not a metric */
    memset(&op, 0, sizeof op);
    op.type = M_OPT;
    op.optimizer = GCUT_OPT_EXPANSION;
    st = mapply(c->a, &op);
    m_expect(c, "optimize(expansion, not a metric)", st, GCUT_ENOTREGULAR, "must be a metric for expansion");
    CHECK(op.out == -7, "seed %lu: failed optimize wrote *energy", cur_seed);
}

static void m_script(unsigned long seed, count_alloc *ca, int oom, int inject, long *checked,
                     long *enomem)
{
    mctx c;
    mop op;
    gcut_status st;
    int step, steps;
    memset(&c, 0, sizeof c);
    cur_seed = seed;
    rng_seed(&c.r, seed);
    c.oom = oom;
    c.W = 2 + rng_int(&c.r, 3);
    c.H = 1 + rng_int(&c.r, 3);
    c.n = c.W * c.H;
    c.L = 2 + rng_int(&c.r, 3);
    steps = 10 + rng_int(&c.r, 25);
    do st = gcut_mrf_create(&c.a, c.n, c.L, &ca->a);
    while (st == GCUT_ENOMEM && oom && (c.n_enomem++, 1));
    CHECK(st == GCUT_OK && gcut_mrf_create(&c.t, c.n, c.L, NULL) == GCUT_OK, "mrf create");
    msnap_take(c.t, c.n, &MT);
    if (inject) { /* before data: EMISUSE */
        memset(&op, 0, sizeof op);
        op.type = M_OPT;
        op.optimizer = GCUT_OPT_EXPANSION;
        st = mapply(c.a, &op);
        m_expect(&c, "optimize(no data)", st, GCUT_EMISUSE, "no data costs");
    }
    for (step = 0; step < steps; step++) {
        m_gen_valid(&c, &op);
        m_dual(&c, &op);
        if (inject && c.ready >= 2) {
            int f, nf = rng_int(&c.r, 3);
            for (f = 0; f < nf; f++) m_fail(&c);
            if (rng_int(&c.r, 6) == 0) m_notregular(&c);
        }
        if (t_failures > 10) break;
    }
    memset(&op, 0, sizeof op);
    op.type = M_OPT;
    op.optimizer = GCUT_OPT_SWAP;
    m_dual(&c, &op);
    m_probe(&c);
    gcut_mrf_free(c.a);
    gcut_mrf_free(c.t);
    CHECK(ca->live_bytes == 0 && ca->live_blocks == 0, "seed %lu: mrf leaked %ld bytes", seed,
          ca->live_bytes);
    *checked += c.n_checked;
    *enomem += c.n_enomem;
}

static void test_mrf(int n_seeds, unsigned long base)
{
    long checked = 0, enomem = 0, runs = 0, s;
    count_alloc ca;
    for (s = 0; s < n_seeds && t_failures <= 10; s++) {
        ca_init(&ca, -1);
        m_script(base + 700000 + (unsigned long)s, &ca, 0, 1, &checked, &enomem);
    }
    printf("mrf: %d random MRFs, %ld failing calls checked\n", n_seeds, checked);
    runs = oom_every_k(m_script, n_seeds, base + 800000, &enomem);
    printf("mrf: allocation failures: %ld runs, %ld ENOMEM returns checked and retried\n", runs,
           enomem);
    CHECK(enomem > 0, "no ENOMEM seen");
}

int main(int argc, char **argv)
{
    int n = argc > 1 ? atoi(argv[1]) : 400;
    unsigned long base = argc > 2 ? strtoul(argv[2], NULL, 10) : 1;
    (void)rng_unit;
    test_graph(n, base);
    test_energy(n, base);
    test_mrf(n, base);
    return t_report("test_unchanged");
}
