/*
 * maxflow_preflow.c -- chain pre-flow before a fresh BK solve: flow pushed
 * along the rows and columns of a graph whose node ids are in grid scan order,
 * so that BK starts from a flow that already carries most of what the long
 * paths of an alpha-expansion move graph would carry.
 *
 * Why: on the move graphs of stereo alpha-expansion (weak data terms, strong
 * Potts links) BK finds hundreds of thousands of long augmenting paths and
 * adopts about as many orphans (expansion 1024x768: 364k augmentations, 883k
 * orphans).  A chain of the grid (a row, or a column) is a path graph, and on a
 * path the flow from its source-linked nodes to its sink-linked nodes further
 * down can be computed exactly in two sweeps.  Doing that for the four grid
 * directions in turn leaves BK 28k augmentations and 184k orphans on that graph.
 * It is the same pre-flow as the grid expansion path's (mrf_grid.c, chain1),
 * here for any graph in the node-contiguous (CSR) form whose arcs go to i +- 1
 * and i +- W for one W (found from a sample of arcs).
 *
 * One chain, direction +o (arc i -> i+o, residual rf[i], 0 if absent):
 *   sweep 1 (from the end): ab[i] = sink(i) + min(rf[i], ab[i+o]), the flow that
 *     can enter node i and reach a sink further down;
 *   sweep 2 (from the start): the flow arriving at i goes to i's sink first,
 *     the rest on down; node i adds as much of its own source capacity as the
 *     rest of the chain can take (min(rf[i], ab[i+o]) minus what passes through).
 * Conservation and the capacity bounds hold at every node, so the result is a
 * feasible flow and BK started from it ends at a maximum flow (its usual
 * invariant: it may start from any flow; graph_internal.h, the cut identity).
 * All chains of a direction are done at once by sweeps over the node ids (a
 * chain of direction +o visits i, i+o, i+2o, ...; it ends where rf is 0), so
 * every sweep reads arrays in order, and the second sweep of one direction
 * shares its pass with the first sweep of the next (fused_pass).  The
 * residuals of the four directions and the terminal capacities are copied into
 * dense arrays first (one pass over the arcs) and written back at the end (one
 * more): a sweep then reads 24-32 bytes per node instead of the node record and
 * a cache line of arcs.
 *
 * Exactness: only for graphs whose capacities are all integers (g->all_int):
 * the sweeps' sums and minima are then exact in doubles.  Graphs with an
 * infinite capacity on a chain arc or a t-link are left alone (BK decides
 * those).  Temporary memory: 6 doubles per node (48 bytes; the chain arcs
 * themselves are kept in the node records' search-tree fields), through the
 * graph's counting allocator; when it is not available the pre-flow is skipped
 * (the solve does not need it).
 *
 * When (GCUT_PREFLOW_AUTO): node-contiguous graphs of >= 4096 nodes with at most
 * 4.5 arcs per node (the shapes AUTO gives to BK) whose data terms are weak:
 * in a sample of nodes, most have a residual t-link below 1/20 of the residual
 * capacity of their edges (both directions).  Measured (session 9): the
 * expansion graphs 384x288 and 1024x768 have medians 0.027 and 0.028, the 2-D
 * N4 segmentation grids 0.096-0.113 (0.026 with their t-links divided by 4,
 * where the pre-flow pays: BK 0.069 -> 0.050 s on 1024^2);
 * on the segmentation grids the pre-flow carries half of the flow but BK's time
 * stays (its tree growth over every node dominates), so there it only costs.
 * AUTO also requires that the graph plus these arrays stay within the memory
 * Kolmogorov's maxflow 3.0x takes for the same graph (the bound the README
 * states for the core): with 32-bit ids from about 3.6 arcs per node for a graph
 * read from DIMACS (22 bytes per arc), never with 64-bit ids.
 */
#ifdef GCUT_PREFLOW_TIMING /* phase times on stderr (benchmarking only) */
#include <stdio.h>
#include <time.h>
#define PT_DECL clock_t c0 = clock(), c1 = 0, c2 = 0;
#define PT_SET(v) (v = clock())
#else
#define PT_DECL
#define PT_SET(v) ((void)0)
#endif
#include "graph_internal.h"

#define PRE_MIN_NODES 4096
#define PRE_SAMPLE 4096
#define PRE_WEAK 0.05          /* |t-link| / residual of its edges, both ways: weak below */
#define PRE_MAX_ARCS_PER_NODE 4.5

/* the residuals of one direction pair (+o, -o) */
typedef struct chain_dir {
    gcut_index o;     /* offset (> 0) */
    double *rf;       /* rf[i]: residual of i -> i+o (0 if none) */
    double *rb;       /* rb[i]: residual of i -> i-o (the sister of node i-o's chain arc; 0 if none) */
} chain_dir;

/* The most frequent span j - i > 1 of the sampled arcs if it is at least half of
 * them (a 2-D grid in scan order: its width), else 0. */
static gcut_index grid_span(const gcut_graph *g)
{
    const gcut__node *nodes = g->nodes;
    const gcut__arc *arcs = g->arcs;
    gcut_index n = g->n_nodes, step = n / PRE_SAMPLE, i, a, cand = 0;
    long votes = 0, total = 0, hits = 0;
    if (step < 1) step = 1;
    /* Boyer-Moore majority vote, then a count */
    for (i = 0; i < n; i += step)
        for (a = nodes[i].first; a < nodes[i + 1].first; a++) {
            gcut_index sp = arcs[a].head - i;
            if (sp <= 1) continue;
            if (votes == 0) { cand = sp; votes = 1; }
            else if (sp == cand) votes++;
            else votes--;
        }
    if (cand == 0) return 0;
    for (i = 0; i < n; i += step)
        for (a = nodes[i].first; a < nodes[i + 1].first; a++) {
            gcut_index sp = arcs[a].head - i;
            if (sp <= 1) continue;
            total++;
            if (sp == cand) hits++;
        }
    return 2 * hits >= total ? cand : 0;
}

/* AUTO's test of weak data terms (see the header comment). */
static int weak_data(const gcut_graph *g)
{
    const gcut__node *nodes = g->nodes;
    const gcut__arc *arcs = g->arcs;
    gcut_index n = g->n_nodes, step = n / PRE_SAMPLE, i, a;
    long weak = 0, seen = 0;
    if (step < 1) step = 1;
    for (i = 0; i < n; i += step) {
        double sum = 0, t = nodes[i].tr_cap < 0 ? -nodes[i].tr_cap : nodes[i].tr_cap;
        for (a = nodes[i].first; a < nodes[i + 1].first; a++)
            sum += arcs[a].r_cap + arcs[arcs[a].aux].r_cap;
        if (!(sum > 0)) continue;
        seen++;
        if (t < PRE_WEAK * sum) weak++;
    }
    return seen > 0 && 2 * weak > seen;
}

/* One step of sweep 2 of direction (c, sign) at node i: the flow that arrived
 * from the previous node of the chain goes to i's sink first, then on down the
 * chain together with as much of i's own source capacity as the rest of the
 * chain can take.  The flow sent on to the next node j is stored in ab[j],
 * whose value (the capacity below j) only i reads, just before: no separate
 * array for the arriving flow.  Every node with a next index writes ab[j], so
 * ab[i] holds the arriving flow whenever i has a previous index. */
static double sweep2(const chain_dir *c, int sign, gcut_index n, gcut_index i, double *tc,
                     double *ab)
{
    /* written with min/max instead of data-dependent branches (the signs of the
     * terminal capacities along a chain are random): a node with nothing to
     * pass on computes push = 0 and stores what it read */
    const gcut_index o = c->o;
    const int has_prev = sign > 0 ? i >= o : i < n - o;
    const int has_next = sign > 0 ? i < n - o : i >= o;
    double in = has_prev ? ab[i] : 0, tr = tc[i], room = 0, r = 0, sink, dl, src, take;
    double *fw = sign > 0 ? c->rf : c->rb; /* residual of the chain arc out of i */
    double *bw = sign > 0 ? c->rb : c->rf; /* ... of its sister, at the next node */
    gcut_index j = sign > 0 ? i + o : i - o;
    if (has_next) {
        r = fw[i];
        room = r < ab[j] ? r : ab[j]; /* ab >= 0, so 0 when r is */
    }
    sink = tr < 0 ? -tr : 0;
    dl = in < sink ? in : sink;        /* to i's sink first */
    in -= dl;
    in = in < room ? in : room;        /* no-op: in <= the capacity below i (exact integers) */
    src = tr > 0 ? tr : 0;
    take = room - in < src ? room - in : src; /* i's own source capacity that fits */
    tc[i] = tr + dl - take;
    if (has_next) {
        double push = in + take;
        ab[j] = push;
        fw[i] = r - push;
        bw[j] += push;
    }
    return dl;
}

/* One pass over the node ids (increasing if inc): sweep 2 of direction (c2, s2)
 * and sweep 1 of the next direction (c1, s1), either may be absent.  At node i
 * the first finishes tc[i] and the residual the second reads (every push into
 * i came from a node before it in this pass) and reads its own ab[i] before the
 * second overwrites it; the second reads ab only behind i, the first writes it
 * only ahead of i, so one ab array serves both. */
static double fused_pass(gcut_index n, int inc, const chain_dir *c2, int s2,
                         const chain_dir *c1, int s1, double *tc, double *ab)
{
    double delivered = 0, carry = 0;
    const int o1 = c1 != NULL && c1->o == 1; /* sweep 1 along rows: its last value */
    gcut_index k, i;
    for (k = 0; k < n; k++) {
        i = inc ? k : n - 1 - k;
        if (c2 != NULL) delivered += sweep2(c2, s2, n, i, tc, ab);
        if (c1 != NULL) {
            /* ab[i] = sink(i) + min(r, ab[next node]); along rows the next node
             * is the previous step's (kept in carry: a chain of dependent loads
             * through memory costs more); r > 0 only inside the graph */
            double sk = tc[i] < 0 ? -tc[i] : 0, r = s1 > 0 ? c1->rf[i] : c1->rb[i], nx = 0;
            if (r > 0) nx = o1 ? carry : ab[s1 > 0 ? i + c1->o : i - c1->o];
            carry = ab[i] = sk + (r < nx ? r : nx);
        }
    }
    return delivered;
}

/* The chain arc of node i in direction k (i -> i + o_k), kept during the
 * pre-flow in the node record's search-tree fields: they are free before a
 * fresh solve, whose initialisation (init_fresh in maxflow_bk.c) overwrites
 * both. */
#define CHAIN_ARC(nodes, k, i) (*((k) == 0 ? &(nodes)[i].parent : &(nodes)[i].next))

/* The arc i -> i - o_k: the sister of node (i - o_k)'s chain arc, or none. */
static gcut_index back_arc(const gcut__node *nodes, const gcut__arc *arcs, int k, gcut_index i,
                           gcut_index o)
{
    gcut_index a;
    if (i < o) return GCUT__NONE;
    a = k == 0 ? nodes[i - o].parent : nodes[i - o].next;
    return a == GCUT__NONE ? GCUT__NONE : arcs[a].aux;
}

/* AUTO keeps the peak memory of the solve (graph + the pre-flow's arrays) within
 * what Kolmogorov's maxflow 3.0x needs for the same graph (48 bytes per node, 32
 * per arc with double capacities), the bound the core is held to (README). */
#define KZ3_NODE_BYTES 48.0
#define KZ3_ARC_BYTES 32.0

int gcut__preflow_chains(gcut_graph *g, int force)
{
    gcut__node *nodes = g->nodes;
    gcut__arc *arcs = g->arcs;
    gcut_index n = g->n_nodes, i, a, W;
    chain_dir d[2];
    int nd, k;
    double *tc, *ab, *buf, flow = 0, apn;
    size_t nb;
    PT_DECL
    if (!g->all_int || n < 2) return 0;
#ifdef GCUT_ARCS_CSR
    if (!g->csr) return 0;
#else
    if (!g->rt_csr && !g->csr) return 0;
#endif
    apn = (double)g->n_edges * 2.0 / (double)n; /* arcs per node */
    if (!force) {
        double own_node = (double)(sizeof(gcut__node) + sizeof(gcut_index));
        double own_arc = (double)sizeof(gcut__arc) + (double)sizeof(double) / 2.0 +
                         (g->edge_pos != NULL ? (double)sizeof(gcut_index) / 2.0 : 0.0);
        if (n < PRE_MIN_NODES) return 0;
        if (apn > PRE_MAX_ARCS_PER_NODE) return 0;
        if (own_node + 6.0 * sizeof(double) + own_arc * apn > KZ3_NODE_BYTES + KZ3_ARC_BYTES * apn)
            return 0;
        if (!weak_data(g)) return 0;
    }
    W = grid_span(g);
    nd = W > 1 ? 2 : 1;
    nb = (size_t)n * (size_t)(2 + 2 * nd);
    buf = (double *)gcut__alloc(&g->mem, nb * sizeof(double));
    if (buf == NULL) return 0;
    tc = buf;
    ab = buf + n;
    for (k = 0; k < 2; k++) { /* both entries set: d[1] is unused when nd == 1 */
        d[k].o = k == 0 ? 1 : (W > 1 ? W : 1);
        d[k].rf = k < nd ? buf + (size_t)(2 + 2 * k) * (size_t)n : NULL;
        d[k].rb = k < nd ? d[k].rf + n : NULL;
    }
    /* copy in, one pass over the arcs in order: the chain arcs (into the node
     * records), their residuals, and the residuals of their sisters, which lie in
     * the range of node i+o and are read when that node is scanned */
    for (i = 0; i < n; i++) {
        gcut_index cb[2];
        tc[i] = nodes[i].tr_cap;
        if (tc[i] == GCUT_INF || tc[i] == -GCUT_INF) goto skip;
        for (k = 0; k < nd; k++) {
            CHAIN_ARC(nodes, k, i) = GCUT__NONE;
            cb[k] = back_arc(nodes, arcs, k, i, d[k].o);
            d[k].rf[i] = 0;
            d[k].rb[i] = 0;
        }
        for (a = nodes[i].first; a < nodes[i + 1].first; a++) {
            gcut_index h = arcs[a].head;
            double r = arcs[a].r_cap;
            for (k = 0; k < nd; k++) {
                if (h == i + d[k].o && CHAIN_ARC(nodes, k, i) == GCUT__NONE) {
                    if (r == GCUT_INF) goto skip;
                    CHAIN_ARC(nodes, k, i) = a;
                    d[k].rf[i] = r;
                }
                if (a == cb[k]) {
                    if (r == GCUT_INF) goto skip;
                    d[k].rb[i] = r;
                }
            }
        }
    }
    PT_SET(c1);
    /* directions +1, -1, +W, -W; sweep 1 of +o runs from the high ids down, its
     * sweep 2 up, and the reverse for -o: five passes for the eight sweeps */
    fused_pass(n, 0, NULL, 0, &d[0], 1, tc, ab);
    flow += fused_pass(n, 1, &d[0], 1, &d[0], -1, tc, ab);
    if (nd == 2) {
        flow += fused_pass(n, 0, &d[0], -1, &d[1], 1, tc, ab);
        flow += fused_pass(n, 1, &d[1], 1, &d[1], -1, tc, ab);
        flow += fused_pass(n, 0, &d[1], -1, NULL, 0, tc, ab);
    } else {
        flow += fused_pass(n, 0, &d[0], -1, NULL, 0, tc, ab);
    }
    PT_SET(c2);
    /* write back what changed (both arcs of a pair lie in their tails' ranges) */
    for (i = 0; i < n; i++) {
        if (nodes[i].tr_cap != tc[i]) nodes[i].tr_cap = tc[i];
        for (k = 0; k < nd; k++) {
            a = CHAIN_ARC(nodes, k, i);
            if (a != GCUT__NONE && arcs[a].r_cap != d[k].rf[i]) arcs[a].r_cap = d[k].rf[i];
            a = back_arc(nodes, arcs, k, i, d[k].o);
            if (a != GCUT__NONE && arcs[a].r_cap != d[k].rb[i]) arcs[a].r_cap = d[k].rb[i];
        }
    }
    g->flow += flow;
    g->pre_flow = flow;
#ifdef GCUT_PREFLOW_TIMING
    fprintf(stderr, "preflow: W=%ld copy %.4f push %.4f back %.4f flow %.0f\n", (long)W,
            (double)(c1 - c0) / CLOCKS_PER_SEC, (double)(c2 - c1) / CLOCKS_PER_SEC,
            (double)(clock() - c2) / CLOCKS_PER_SEC, flow);
#endif
    gcut__free(&g->mem, buf, nb * sizeof(double));
    return flow > 0;
skip:
    gcut__free(&g->mem, buf, nb * sizeof(double));
    return 0;
}
