/*
 * opt.c -- common part of the optional modules: shadow graphs, feature test, the
 * option-driven entry point gcut_graph_maxflow_opt and memory planning.
 */
#define _POSIX_C_SOURCE 200112L
#define _DEFAULT_SOURCE /* madvise, MADV_HUGEPAGE (Linux) */
#include <string.h>
#include <time.h>
#include <stdint.h>
#if defined(__linux__)
#include <sys/mman.h>
#endif
#include "opt_internal.h"

/* Large temporary arrays are written once, right after allocation: on Linux, ask for
 * transparent huge pages (where the system leaves that to madvise), which makes the
 * first touch -- otherwise one page fault per 4 KB, a good part of a permuted copy's
 * cost -- several times cheaper.  Advice only: ignored where not applicable (e.g.
 * memory from a caller's allocator that is not an anonymous mapping). */
static void opt_advise(void *p, size_t bytes)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    const uintptr_t huge = (uintptr_t)1 << 21;
    uintptr_t lo = ((uintptr_t)p + huge - 1) & ~(huge - 1), hi = ((uintptr_t)p + bytes) & ~(huge - 1);
    if (bytes >= 4 * (size_t)huge && hi > lo) (void)madvise((void *)lo, (size_t)(hi - lo), MADV_HUGEPAGE);
#else
    (void)p;
    (void)bytes;
#endif
}

double gcut__opt_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

gcut_status gcut__opt_walkable(gcut_graph *g)
{
#ifdef GCUT_ARCS_CSR
    return gcut__graph_finalize(g);
#else
    (void)g;
    return GCUT_OK;
#endif
}

gcut_status gcut__opt_alloc(gcut_graph *parent, void **p, size_t n, size_t size,
                            const char *what)
{
    size_t bytes;
    gcut_status st;
    *p = NULL;
    if (n == 0) n = 1;
    if (gcut__mul_size(n, size, &bytes) != 0)
        return gcut__fail(parent->errmsg, GCUT_EOVERFLOW, "%s: size overflows", what);
    st = gcut__graph_realloc(parent, p, 0, bytes, what);
    if (st == GCUT_OK) opt_advise(*p, bytes);
    return st;
}

void gcut__opt_free(gcut_graph *parent, void *p, size_t n, size_t size)
{
    if (p == NULL) return;
    if (n == 0) n = 1;
    gcut__free(&parent->mem, p, n * size);
}

gcut_status gcut__shadow_alloc(gcut_graph *parent, gcut__shadow *sh, gcut_index n,
                               gcut_index m)
{
    gcut_status st;
    gcut_graph *s = &sh->g;
    memset(sh, 0, sizeof *sh);
    st = gcut__opt_alloc(parent, (void **)&s->nodes, (size_t)n + 1, sizeof(gcut__node),
                         "maxflow (temporary copy)");
    if (st != GCUT_OK) return st;
    st = gcut__opt_alloc(parent, (void **)&s->arcs, (size_t)m, sizeof(gcut__arc),
                         "maxflow (temporary copy)");
    if (st != GCUT_OK) {
        gcut__opt_free(parent, s->nodes, (size_t)n + 1, sizeof(gcut__node));
        memset(sh, 0, sizeof *sh);
        return st;
    }
    st = gcut__opt_alloc(parent, (void **)&s->orph, (size_t)(n > 0 ? n : 1), sizeof(gcut_index),
                         "maxflow (temporary copy)");
    if (st != GCUT_OK) {
        gcut__opt_free(parent, s->arcs, (size_t)m, sizeof(gcut__arc));
        gcut__opt_free(parent, s->nodes, (size_t)n + 1, sizeof(gcut__node));
        memset(sh, 0, sizeof *sh);
        return st;
    }
    s->mem = parent->mem;
    s->n_nodes = n;
    s->node_cap = n + 1;
    s->n_edges = m / 2;
    s->max_span = n; /* not tracked for copies: no locality assumed */
    s->arc_cap = m;
    s->csr = 1;
    s->orph_cap = n > 0 ? n : 1;
    s->q1_first = s->q1_last = s->q2_first = s->q2_last = GCUT__NONE;
    s->time_limit = parent->time_limit;
    s->all_int = parent->all_int;
    s->algorithm = GCUT_ALGO_BK;
    s->threads = 1;
    sh->bytes = ((size_t)n + 1) * sizeof(gcut__node) + (size_t)m * sizeof(gcut__arc) +
                (size_t)(n > 0 ? n : 1) * sizeof(gcut_index);
    return GCUT_OK;
}

void gcut__shadow_free(gcut_graph *parent, gcut__shadow *sh)
{
    gcut_graph *s = &sh->g;
    gcut__opt_free(parent, s->orph, (size_t)s->orph_cap, sizeof(gcut_index));
    gcut__opt_free(parent, s->arcs, (size_t)s->arc_cap, sizeof(gcut__arc));
    gcut__opt_free(parent, s->nodes, (size_t)s->node_cap, sizeof(gcut__node));
    s->orph = NULL;
    s->arcs = NULL;
    s->nodes = NULL;
}

void gcut__shadow_fill(const gcut_graph *g, gcut__shadow *sh, const gcut_index *nmap,
                       const gcut_index *inv, gcut_index off, const gcut_index *elist,
                       gcut_index ne, gcut_index *amap)
{
    gcut__node *nn = sh->g.nodes;
    gcut__arc *na = sh->g.arcs;
    const gcut__node *on = g->nodes;
    const gcut__arc *oa = g->arcs;
    gcut_index n = sh->g.n_nodes, k, e, x;
    for (k = 0; k < n; k++)   /* (first: set by the arc pass below) */
        gcut__node_init(&nn[k], on[inv ? inv[k] : k + off].tr_cap, GCUT__NONE);
#ifndef GCUT_ARCS_CSR
    /* linked layout: shadow edge e owns arcs 2e (copy of elist[e]) and 2e+1 (its sister) */
    for (e = 0; e < ne; e++) {
        gcut_index a = elist[e], sa = GCUT__SISTER(oa, a), h1 = oa[a].head, h2 = oa[sa].head;
        na[2 * e].head = nmap ? nmap[h1] : h1 - off;
        na[2 * e].r_cap = oa[a].r_cap;
        na[2 * e + 1].head = nmap ? nmap[h2] : h2 - off;
        na[2 * e + 1].r_cap = oa[sa].r_cap;
        amap[2 * e] = a;
        amap[2 * e + 1] = sa;
    }
    for (k = 0; k < n; k++) nn[k].first = GCUT__NONE;
    nn[n].first = GCUT__NONE;
    /* prepend from the last arc: every list ends up in increasing arc order */
    for (x = 2 * ne - 1; x >= 0; x--) {
        gcut_index t = na[x ^ 1].head;
        na[x].aux = nn[t].first;
        nn[t].first = x;
    }
#else
    {
        gcut_index *cur = sh->g.orph, s = 0, d;
        for (k = 0; k <= n; k++) nn[k].first = 0;
        for (e = 0; e < ne; e++) {
            gcut_index a = elist[e], sa = GCUT__SISTER(oa, a);
            nn[nmap ? nmap[oa[sa].head] : oa[sa].head - off].first++;
            nn[nmap ? nmap[oa[a].head] : oa[a].head - off].first++;
        }
        for (k = 0; k <= n; k++) {
            d = nn[k].first;
            nn[k].first = s;
            if (k < n) cur[k] = s;
            s += d;
        }
        for (e = 0; e < ne; e++) {
            gcut_index a = elist[e], sa = GCUT__SISTER(oa, a);
            gcut_index t1 = nmap ? nmap[oa[sa].head] : oa[sa].head - off;
            gcut_index t2 = nmap ? nmap[oa[a].head] : oa[a].head - off;
            gcut_index p1 = cur[t1]++, p2 = cur[t2]++;
            na[p1].head = t2; na[p1].aux = p2; na[p1].r_cap = oa[a].r_cap;
            na[p2].head = t1; na[p2].aux = p1; na[p2].r_cap = oa[sa].r_cap;
            amap[p1] = a;
            amap[p2] = sa;
        }
    }
#endif
    (void)x;
}

void gcut__shadow_writeback(gcut_graph *g, const gcut__shadow *sh, const gcut_index *inv,
                            gcut_index off, const gcut_index *amap, int keep_ts)
{
    const gcut__node *nn = sh->g.nodes;
    const gcut__arc *na = sh->g.arcs;
    gcut__node *on = g->nodes;
    gcut__arc *oa = g->arcs;
    gcut_index n = sh->g.n_nodes, m = 2 * sh->g.n_edges, k, x;
    for (x = 0; x < m; x++) oa[amap[x]].r_cap = na[x].r_cap;
    for (k = 0; k < n; k++) {
        const gcut__node *q = &nn[k];
        gcut__node *p = &on[inv ? inv[k] : k + off];
        p->tr_cap = q->tr_cap;
            p->parent = q->parent >= 0 ? amap[q->parent] : q->parent;
        p->is_sink = q->is_sink;
        p->dist = q->dist;
        p->ts = keep_ts ? q->ts : 0;
        p->next = GCUT__NONE;
        p->changed = 0;
    }
}

int gcut_opt_available(int feature)
{
    switch (feature) {
    case GCUT_ORDER_NONE:
    case GCUT_ORDER_AUTO:
    case GCUT_ORDER_BFS:
        return 1;
#if defined(GCUT_HAVE_SUITESPARSE) && !defined(GCUT_INDEX64)
    case GCUT_ORDER_AMD:
    case GCUT_ORDER_METIS:
        return 1;
#endif
    case GCUT_OPT_THREADS:
        return 1;
    default:
        return 0;
    }
}

static void set_extra(const gcut_graph *g, gcut_solve_info *info)
{
    double a = 0, b = 0;
    if (info->order_used == GCUT_ORDER_NONE) return;
    if (gcut_plan_maxflow((double)g->n_nodes, (double)g->n_edges, info->order_used,
                          info->threads_used, 0, &a, NULL, 0) == GCUT_OK &&
        gcut_plan_maxflow((double)g->n_nodes, (double)g->n_edges, GCUT_ORDER_NONE, 1, 0, &b,
                          NULL, 0) == GCUT_OK && a > b)
        info->extra_bytes = a - b;
}

/* Smallest graphs worth a second thread / an AUTO check (below, the serial solve takes
   well under a millisecond and fits the caches). */
#define OPT_MIN_PARALLEL 4096
#define OPT_MIN_AUTO 65536

/* Called by gcut_graph_maxflow (graph.c) for every solve: a cheap test of the options
   only; the AUTO decision itself (sampled arc spans) is made by gcut__opt_maxflow. */
int gcut__opt_wants(const gcut_graph *g, int flags)
{
    if (flags & ~GCUT_REUSE_TREES) return 0;            /* the serial path reports it */
    if ((flags & GCUT_REUSE_TREES) && g->solved) return 0; /* re-solves reuse the trees */
    if (g->inf_flow) return 0;
    if (g->threads >= 2 && g->n_nodes >= OPT_MIN_PARALLEL) return 1;
    if (g->order == GCUT_ORDER_AUTO) return g->n_nodes >= OPT_MIN_AUTO;
    return g->order != GCUT_ORDER_NONE;
}

/* The option-driven solve behind gcut_graph_maxflow and gcut_graph_maxflow_opt:
 *   threads >= 2 (n >= 4096, algorithm BK), order NONE or AUTO-without-reordering:
 *     two-thread solve;
 *   order AUTO: BFS-ordered serial solve if the ids show no locality, else serial;
 *   order BFS/AMD/METIS: ordered serial solve (with threads >= 2 too: not combined);
 * graphs set to EIBFS or given to it by AUTO for their shape (not for their density
 * alone: gcut__maxflow_choose_why), re-solves with GCUT_REUSE_TREES and small
 * graphs take the serial path (and the unordered single-thread case runs AUTO's
 * choice there).  Never calls gcut_graph_maxflow (no recursion). */
static gcut_status opt_solve(gcut_graph *g, int flags, double *flow, gcut_solve_info *info)
{
    gcut_status st;
    double t0 = gcut__opt_now(), os = 0;
    int order = g->order, par, serial;
    /* ordering and threads are built on BK (its trees): a graph whose algorithm
       is another one (EIBFS, set or chosen by AUTO) is solved serially by it --
       unless AUTO took EIBFS for the density alone: then an ordering (of ids
       without locality) or the threads asked for go first, and only a plain
       solve stays with EIBFS */
    if (!gcut__opt_wants(g, flags)) serial = 1;
    else if (g->algorithm == GCUT_ALGO_AUTO) serial = gcut__maxflow_choose_why(g, flags) == GCUT__ALT_STRONG;
    else serial = g->algorithm != GCUT_ALGO_BK;
    if (serial) {
        st = gcut__graph_maxflow_serial(g, flags, flow);
        info->solve_seconds = gcut__opt_now() - t0;
        return st;
    }
    par = g->threads >= 2 && g->n_nodes >= OPT_MIN_PARALLEL;
    if (order == GCUT_ORDER_AUTO) {
        st = gcut__opt_walkable(g);
        if (st != GCUT_OK) return st;
        order = (g->n_nodes >= OPT_MIN_AUTO && gcut__order_auto_wants(g)) ? GCUT_ORDER_BFS
                                                                        : GCUT_ORDER_NONE;
        os = gcut__opt_now() - t0; /* the check: ~0.1 ms */
    }
    if (order == GCUT_ORDER_NONE) {
        double t1 = gcut__opt_now();
        if (par) {
            st = gcut__parallel(g, g->threads, flow, &info->threads_used, &info->extra_bytes);
        } else {
            st = gcut__graph_maxflow_serial(g, 0, flow);
        }
        info->order_seconds = os;
        info->solve_seconds = gcut__opt_now() - t1;
        return st;
    }
    info->order_used = order;
    {
        double check = os;
        st = gcut_graph_maxflow_ordered(g, order, flow, &os);
        info->order_seconds = check + os;
        if ((st == GCUT_ENOMEM || st == GCUT_ELIMIT) && g->order == GCUT_ORDER_AUTO) {
            /* AUTO (the default) never makes a solve fail for want of memory for the
               copy: g is unchanged, solve it as it is */
            double t1 = gcut__opt_now();
            info->order_used = GCUT_ORDER_NONE;
            st = gcut__graph_maxflow_serial(g, 0, flow);
            info->solve_seconds = gcut__opt_now() - t1;
            return st;
        }
    }
    info->solve_seconds = gcut__opt_now() - t0 - info->order_seconds;
    if (info->solve_seconds < 0) info->solve_seconds = 0;
    set_extra(g, info);
    return st;
}

gcut_status gcut__opt_maxflow(gcut_graph *g, int flags, double *flow)
{
    gcut_solve_info info;
    memset(&info, 0, sizeof info);
    info.threads_used = 1;
    return opt_solve(g, flags, flow, &info);
}

gcut_status gcut_graph_maxflow_opt(gcut_graph *g, int flags, double *flow, gcut_solve_info *info)
{
    gcut_solve_info tmp;
    if (info == NULL) info = &tmp;
    memset(info, 0, sizeof *info);
    info->threads_used = 1;
    if (g == NULL) return GCUT_EINVAL;
    return gcut__graph_solved_as(g, opt_solve(g, flags, flow, info));
}

/* ---- memory planning ------------------------------------------------------------------ */

static gcut_status plan_finish(double bytes, double limit, const char *what, double *out,
                               char *msg, size_t msg_len)
{
    if (out != NULL) *out = bytes;
    if (msg != NULL && msg_len > 0) msg[0] = '\0';
    if (limit > 0 && bytes > limit) {
        if (msg != NULL && msg_len > 0)
            gcut__format(msg, msg_len,
                         "estimated %.15g bytes for %s exceed the memory limit of %.15g bytes",
                         bytes, what, limit);
        return GCUT_ELIMIT;
    }
    return GCUT_OK;
}

gcut_status gcut_plan_maxflow(double nodes, double edges, int order, int threads, double limit,
                              double *bytes, char *msg, size_t msg_len)
{
    double b, extra = 0, steady;
    char what[160];
    gcut_status st = gcut_graph_estimate_bytes(nodes, edges, &b);
    if (st != GCUT_OK) return st;
    if (!(limit >= 0)) return GCUT_EINVAL;
    if (order < GCUT_ORDER_NONE || order > GCUT_ORDER_METIS || threads < 0) {
        if (msg != NULL && msg_len > 0)
            gcut__format(msg, msg_len, "plan: unknown ordering %d or threads %d < 0", order,
                         threads);
        return GCUT_EINVAL;
    }
    /* the core's estimate is the peak of building (CSR conversion included); a solve
       with a temporary copy peaks at the steady graph plus the copy */
    steady = (double)sizeof(gcut_graph) + (nodes + 1) * (double)sizeof(gcut__node) +
             nodes * (double)sizeof(gcut_index) + 2 * edges * (double)sizeof(gcut__arc) +
             edges * (double)sizeof(double);
#ifdef GCUT_ARCS_CSR
    steady += edges * (double)sizeof(gcut_index); /* edge_pos */
#endif
    if (order != GCUT_ORDER_NONE && order != GCUT_ORDER_AUTO) {
        /* permuted copy (nodes, arcs, orphans) + perm, inverse, block shifts (CSR graphs)
           or arc map and its inverse (linked graphs: 2 per arc); the ordering's own work
           arrays are freed before these */
        extra = (nodes + 1) * (double)sizeof(gcut__node) + 2 * edges * (double)sizeof(gcut__arc) +
                (4 * nodes + 1) * (double)sizeof(gcut_index) + 4 * edges * (double)sizeof(gcut_index);
        if (order == GCUT_ORDER_AMD || order == GCUT_ORDER_METIS) {
            /* while ordering: perm plus the ordering's arrays and SuiteSparse's
               workspace (freed before the copy) */
            double e1 = nodes * (double)sizeof(gcut_index) +
                        gcut__order_ss_bytes(order, nodes, 2 * edges);
            if (e1 > extra) extra = e1;
        }
    }
    if (threads >= 2) {
        /* both blocks: shadow nodes/arcs/orphans, edge lists and arc maps */
        double e2 = (nodes + 2) * (double)sizeof(gcut__node) +
                    2 * edges * (double)sizeof(gcut__arc) + 3 * edges * (double)sizeof(gcut_index) +
                    nodes * (double)sizeof(gcut_index);
        if (e2 > extra) extra = e2;
    }
    if (steady + extra > b) b = steady + extra;
    gcut__format(what, sizeof what, "a max-flow graph of %.15g nodes and %.15g edges", nodes,
                 edges);
    return plan_finish(b, limit, what, bytes, msg, msg_len);
}

gcut_status gcut_plan_grid(const long *dims, int ndim, long layers, int nbh, int order,
                           int threads, double limit, double *bytes, char *msg, size_t msg_len)
{
    double sites = 1, nodes, edges;
    int k;
    if (dims == NULL || ndim < 1 || ndim > 4 || layers < 1 || nbh < 0) return GCUT_EINVAL;
    for (k = 0; k < ndim; k++) {
        if (dims[k] < 1) return GCUT_EINVAL;
        sites *= (double)dims[k];
    }
    nodes = sites * (double)layers;
    edges = sites * (double)nbh / 2.0 * (double)layers + sites * (double)(layers - 1);
    return gcut_plan_maxflow(nodes, edges, order, threads, limit, bytes, msg, msg_len);
}

/* ---- energies (gcut_energy.h) --------------------------------------------------------
 * Mirrors energy.c's storage: per variable a 32-byte record (40 with GCUT_INDEX64), per
 * pair 64 (80), per triple 56 (88); arrays grow by 1.5x, so up to 1.5 times that;
 * the triple hash (a power of two >= 2 x triples, 32 minimum) and, at worst, the pair
 * hash of variables with 24+ pairs (same rule); at minimize: the graph (one node per
 * variable and per triple, one edge per pair and three per triple), two doubles of
 * t-link state per node and the bulk-building buffers (two ids and two doubles per
 * item, for max(pairs, variables, 1024) items).  tests/opt/test_opt.c checks it
 * against the measured peak. */
gcut_status gcut_plan_energy(double vars, double pairs, double triples, int order, int threads,
                             double limit, double *bytes, char *msg, size_t msg_len)
{
    const double ix = (double)sizeof(gcut_index);
    double rv, rp, rt, tables, graph = 0, hash, items, b;
    char what[200];
    gcut_status st;
    if (!(vars >= 0) || !(pairs >= 0) || !(triples >= 0) || !(limit >= 0) ||
        vars > 1e18 || pairs > 1e18 || triples > 1e18)
        return GCUT_EINVAL;
    rv = ix > 4 ? 40 : 32;
    rp = ix > 4 ? 80 : 64;
    rt = ix > 4 ? 88 : 56;
    tables = 1.5 * (vars * rv + pairs * rp + triples * rt) + 3 * 16 * (rv + rp + rt);
    hash = ix * (4 * triples + 32) + ix * (4 * pairs + 64);
    st = gcut_plan_maxflow(vars + triples, pairs + 3 * triples, order, threads, 0, &graph, NULL,
                           0);
    if (st != GCUT_OK) return st;
    items = pairs > vars ? pairs : vars;
    if (items < 1024) items = 1024;
    b = tables + hash + graph + 1.5 * 16 * (vars + triples) + items * (2 * ix + 16);
    gcut__format(what, sizeof what,
                 "an energy of %.15g variables, %.15g pairs and %.15g triples", vars, pairs,
                 triples);
    return plan_finish(b, limit, what, bytes, msg, msg_len);
}

/* ---- specs (gcut_spec.h) -----------------------------------------------------------------
 * Per site: the inputs (floats, `channels` in all), the data and weight tables of the
 * spec engine and the graph of its solve:
 *   base   = 4 channels + 64 + 24 (nbh / 2)        inputs, per-site state, n-link weights
 *   binary   base + graph of one node and nbh/2 edges per site (gcut_plan_grid)
 *   moves    base + 128 (move state) + 20 per label (float costs, double copy and
 *            double working copy) + the graph of one move (as binary)
 *   exact    base + 16 per label (costs) + per label but one 2 x (36 + 40 (nbh / 2 + 1))
 *            (the layered graph of (labels - 1) nodes per site, grown by doubling)
 * The per-site constants were checked against the engine's measured peak
 * (tests/opt/test_opt.c); the limit message names the estimate and the limit. */
gcut_status gcut_plan_spec(const long *dims, int ndim, int channels, int labels, int nbh,
                           int model, double limit, double *bytes, char *msg, size_t msg_len)
{
    double sites = 1, base, b, graph = 0, L = (double)labels;
    char what[200];
    gcut_status st;
    int k;
    if (dims == NULL || ndim < 1 || ndim > 3 || channels < 0 || labels < 2 || nbh < 0 ||
        nbh > 26 || model < GCUT_PLAN_BINARY || model > GCUT_PLAN_EXACT || !(limit >= 0) ||
        (model == GCUT_PLAN_BINARY && labels != 2))
        return GCUT_EINVAL;
    for (k = 0; k < ndim; k++) {
        if (dims[k] < 1) return GCUT_EINVAL;
        sites *= (double)dims[k];
    }
    base = 4.0 * channels + 64 + 24.0 * (nbh / 2);
    if (model == GCUT_PLAN_EXACT) {
        b = sites * (base + 16 * L + (L - 1) * 2 * (36 + 40.0 * (nbh / 2 + 1)));
    } else {
        st = gcut_plan_grid(dims, ndim, 1, nbh, GCUT_ORDER_NONE, 1, 0, &graph, NULL, 0);
        if (st != GCUT_OK) return st;
        b = sites * base + graph;
        if (model == GCUT_PLAN_MOVES) b += sites * (128 + 20 * L);
    }
    b += 1 << 20; /* the spec itself, histograms, tables (bounded by its limits) */
    gcut__format(what, sizeof what, "%s spec on %.15g sites with %d labels (neighbourhood %d)",
                 model == GCUT_PLAN_BINARY ? "a binary" : model == GCUT_PLAN_MOVES ? "a move-making"
                                                                                   : "an exact",
                 sites, labels, nbh);
    return plan_finish(b, limit, what, bytes, msg, msg_len);
}
