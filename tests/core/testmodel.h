/*
 * testmodel.h -- the edge-list model of a max-flow graph shared by the oracle
 * tests of the core (test_maxflow.c: BK, test_alt.c: EIBFS): the model types,
 * its Edmonds-Karp flow (tests/oracle/ek.c), the capacity of gcut's cut under
 * it, random capacities and changes, and the checks of a solved graph.
 */
#ifndef GCUT_TESTMODEL_H
#define GCUT_TESTMODEL_H

#include <math.h>
#include "testutil.h"
#include "graph_internal.h"
#include "../oracle/ek.h"

typedef struct { int i, j; double cap, rev; } medge;
typedef struct {
    int n, m, cap_m; /* cap_m: room in e for add_medge (test_alt.c) */
    double *cs, *ct;
    medge *e;
} model;

static void model_free(model *md) { free(md->cs); free(md->ct); free(md->e); }

/* An empty model of n nodes (no t-links, no edges) that add_medge grows. */
T_MAYBE_UNUSED static void model_init(model *md, int n)
{
    md->n = n; md->m = 0; md->cap_m = 0; md->e = NULL;
    md->cs = calloc((size_t)n + 1, sizeof(double));
    md->ct = calloc((size_t)n + 1, sizeof(double));
}

T_MAYBE_UNUSED static void add_medge(model *md, int i, int j, double cap, double rev)
{
    if (md->m == md->cap_m) {
        md->cap_m = md->cap_m * 2 + 16;
        md->e = realloc(md->e, sizeof(medge) * (size_t)md->cap_m);
    }
    md->e[md->m].i = i; md->e[md->m].j = j; md->e[md->m].cap = cap; md->e[md->m].rev = rev;
    md->m++;
}

/* the oracle's flow; side (n entries, may be NULL) gets its cut */
static double ek_of(const model *md, int *side)
{
    ek_graph eg;
    int k;
    double f;
    ek_init(&eg, md->n);
    for (k = 0; k < md->n; k++) ek_add_tweights(&eg, k, md->cs[k], md->ct[k]);
    for (k = 0; k < md->m; k++) ek_add_edge(&eg, md->e[k].i, md->e[k].j, md->e[k].cap, md->e[k].rev);
    f = ek_maxflow(&eg, side);
    ek_free(&eg);
    return f;
}

/* Cut capacity of gcut's segmentation under the model's capacities. */
static double cut_of(const model *md, const gcut_graph *g)
{
    double c = 0;
    int k;
    for (k = 0; k < md->n; k++) {
        if (gcut_graph_segment(g, k) == GCUT_SOURCE) c += md->ct[k];
        else c += md->cs[k];
    }
    for (k = 0; k < md->m; k++) {
        int si = gcut_graph_segment(g, md->e[k].i), sj = gcut_graph_segment(g, md->e[k].j);
        if (si == GCUT_SOURCE && sj == GCUT_SINK) c += md->e[k].cap;
        if (sj == GCUT_SOURCE && si == GCUT_SINK) c += md->e[k].rev;
    }
    return c;
}

static double rcap(rng *r, int real)
{
    if (rng_int(r, 4) == 0) return 0;
    if (real) return rng_unit(r) * 10;
    return (double)rng_int(r, 10);
}

static int close_enough(double a, double b, int real)
{
    if (a == b) return 1;
    if (!real) return 0;
    return fabs(a - b) <= 1e-9 * (1 + fabs(a) + fabs(b));
}

/* random t-links of the n nodes (none, source, sink or both) */
static void random_tlinks(model *md, rng *r, int real)
{
    int k;
    for (k = 0; k < md->n; k++) {
        int kind = rng_int(r, 4);
        if (kind == 0) md->cs[k] = rcap(r, real);
        else if (kind == 1) md->ct[k] = rcap(r, real);
        else if (kind == 2) { md->cs[k] = rcap(r, real); md->ct[k] = rcap(r, real); }
    }
}

/* The capacity changes of the random re-solves, in g and in the model: kind 0
 * or 1 new absolute t-link capacities of node i (deltas of either sign), kind
 * 2 new capacities of a random edge (when there is one).  Returns 0 (nothing
 * drawn or changed) for any other case. */
static int change_caps(model *md, gcut_graph *g, rng *r, int kind, int i, int real)
{
    if (kind <= 1) {
        double ncs = rcap(r, real), nct = rcap(r, real);
        CHECK(gcut_graph_add_tweights(g, i, ncs - md->cs[i], nct - md->ct[i]) == GCUT_OK, "%s",
              gcut_graph_errmsg(g));
        md->cs[i] = ncs; md->ct[i] = nct;
        return 1;
    }
    if (kind == 2 && md->m > 0) {
        int e = rng_int(r, md->m);
        double nc = rcap(r, real), nr = rcap(r, real);
        CHECK(gcut_graph_set_edge_capacity(g, e, nc, nr) == GCUT_OK, "%s", gcut_graph_errmsg(g));
        md->e[e].cap = nc; md->e[e].rev = nr;
        return 1;
    }
    return 0;
}

/* interactive-segmentation style change of a grid: 10 pixels get new hard
 * seeds (source or sink 50) */
static void new_seeds(model *md, gcut_graph *g, rng *r)
{
    int k;
    for (k = 0; k < 10; k++) {
        int p = rng_int(r, md->n);
        double ncs = rng_int(r, 2) ? 50 : 0, nct = ncs > 0 ? 0 : 50;
        gcut_graph_add_tweights(g, p, ncs - md->cs[p], nct - md->ct[p]);
        md->cs[p] = ncs; md->ct[p] = nct;
    }
}

/* A solved g against the model: flow and cut capacity equal to the oracle's
 * flow, gcut_graph_flow, gcut__graph_check, residuals >= 0. */
static void verify_flow(const model *md, gcut_graph *g, double flow, const char *what,
                        unsigned long seed, int real)
{
    double ref = ek_of(md, NULL), cut = cut_of(md, g);
    int k;
    CHECK(close_enough(flow, ref, real), "%s seed %lu: flow %.17g, oracle %.17g", what, seed, flow, ref);
    CHECK(close_enough(cut, ref, real), "%s seed %lu: cut capacity %.17g, oracle flow %.17g", what, seed,
          cut, ref);
    CHECK(close_enough(gcut_graph_flow(g), flow, real), "%s: gcut_graph_flow", what);
    CHECK(gcut__graph_check(g) == 0, "%s seed %lu: %s", what, seed, gcut_graph_errmsg(g));
    for (k = 0; k < gcut_graph_edge_count(g); k++) {
        double f, rf, rr;
        CHECK(gcut_graph_edge_flow(g, k, &f, &rf, &rr) == GCUT_OK, "edge_flow");
        CHECK(rf >= 0 && rr >= 0, "%s seed %lu: edge %d residuals %g %g", what, seed, k, rf, rr);
    }
}

#endif
