/*
 * graph.c -- the gcut_graph API: storage, argument checks, dynamic capacity
 * changes, options, memory accounting.  The max-flow itself is in
 * maxflow_bk.c; the structure and its invariants are in graph_internal.h.
 *
 * Value types: capacities and flows are doubles.  Integer-valued inputs are
 * exact: while every capacity given is an integer (or GCUT_INF), the graph
 * keeps   sum |terminal capacities and deltas| < 2^53   and
 * cap + rev < 2^53 for every edge; these bound every flow value, residual and
 * partial sum the solver forms, so all arithmetic is exact.  A call that would
 * break a bound fails with GCUT_EOVERFLOW.  Once a non-integer value is given,
 * results are ordinary floating point and the bounds are not checked.
 */
#include <string.h>
#include <math.h>
#include "graph_internal.h"

#define NONE GCUT__NONE

static int is_int(double v) { return v == floor(v); }

/* Fast filter for loops: 0 when |v| is an integer below 2^52 (or infinite);
 * 1 otherwise (a non-integer, NaN, or a large integer: the caller then checks
 * exactly with is_int).  (|v| + 2^52) - 2^52 rounds |v| to an integer. */
static int maybe_frac(double v)
{
    const double big = 4503599627370496.0; /* 2^52 (C without -ffast-math keeps the order) */
    double a = fabs(v);
    return ((a + big) - big) != a;
}

/* ---- allocation ---------------------------------------------------------------- */

gcut_status gcut__graph_realloc(gcut_graph *g, void **p, size_t old_n, size_t new_n,
                                const char *what)
{
    void *q;
    if (new_n <= old_n && *p != NULL) return GCUT_OK;
    q = gcut__realloc(&g->mem, *p, old_n, new_n);
    if (q == NULL && g->mem.refused) /* the counting allocator checks the limit */
        return gcut__fail(g->errmsg, GCUT_ELIMIT,
                          "%s: memory limit of %lu bytes would be exceeded (%lu in use, %lu more needed)",
                          what, (unsigned long)g->mem.limit, (unsigned long)g->mem.live,
                          (unsigned long)(new_n - old_n));
    if (q == NULL)
        return gcut__fail(g->errmsg, GCUT_ENOMEM, "%s: out of memory (allocating %lu bytes)",
                          what, (unsigned long)new_n);
    *p = q;
    return GCUT_OK;
}

/* Grow an array of elements of size `size` from *cap to at least `need`
 * (1.5x growth, never past `limit` elements). */
static gcut_status grow_array(gcut_graph *g, void **p, gcut_index *cap, gcut_index need,
                              gcut_index limit, size_t size, const char *what)
{
    gcut_index nc;
    size_t old_b, new_b;
    gcut_status st;
    if (need <= *cap && *p != NULL) return GCUT_OK;
    nc = *cap + *cap / 2;
    if (nc < need || nc > limit) nc = need;
    if (nc < 16 && limit >= 16) nc = nc < need ? need : (need > 16 ? need : 16);
    if (gcut__mul_size((size_t)nc, size, &new_b) != 0)
        return gcut__fail(g->errmsg, GCUT_EOVERFLOW, "%s: %ld elements of %lu bytes overflow size_t",
                          what, (long)nc, (unsigned long)size);
    old_b = (size_t)*cap * size;
    if (*p == NULL) old_b = 0;
    st = gcut__graph_realloc(g, p, old_b, new_b, what);
    if (st != GCUT_OK && nc > need) {
        /* retry with exactly what is needed */
        nc = need;
        if (gcut__mul_size((size_t)nc, size, &new_b) != 0) return st;
        st = gcut__graph_realloc(g, p, old_b, new_b, what);
    }
    if (st == GCUT_OK) *cap = nc;
    return st;
}

/* ---- create / free ---------------------------------------------------------------- */

static void init_fields(gcut_graph *g)
{
    g->errmsg[0] = '\0';
    g->n_nodes = 0;
    g->n_edges = 0;
    g->max_span = 0;
    g->csr = 0;
    g->rt_csr = 0;
    g->q1_first = g->q1_last = g->q2_first = g->q2_last = NONE;
    g->time = 0;
    g->flow = 0;
    g->solved = 0;
    g->ever_solved = 0;
    g->auto_few_t = -1;
    g->cut_stale = 0;
    g->inf_flow = 0;
    g->n_changed = 0;
    g->all_int = 1;
    g->t_abs_sum = 0;
    g->n_aug = 0;
    g->n_orphans = 0;
    g->dimacs_n = g->dimacs_s = g->dimacs_t = 0;
    if (g->nodes != NULL) {
        memset(&g->nodes[0], 0, sizeof(gcut__node));
        g->nodes[0].first = 0;
    }
}

gcut_status gcut_graph_create(gcut_graph **out, gcut_index node_hint, gcut_index edge_hint,
                              const gcut_allocator *a)
{
    gcut_graph *g;
    gcut_status st = GCUT_OK;
    if (out == NULL) return GCUT_EINVAL;
    *out = NULL;
    if (node_hint < 0 || edge_hint < 0) return GCUT_EINVAL;
    g = (gcut_graph *)gcut__alloc_raw(a, sizeof(gcut_graph));
    if (g == NULL) return GCUT_ENOMEM;
    memset(g, 0, sizeof(*g));
    gcut__mem_init(&g->mem, a);
    g->nodes = NULL; g->arcs = NULL; g->ecap = NULL; g->edge_pos = NULL; g->orph = NULL;
    g->node_cap = g->arc_cap = g->ecap_cap = g->edge_pos_cap = g->orph_cap = 0;
    g->max_nodes = (double)(GCUT_INDEX_MAX - 1);
    g->max_arcs = (double)(GCUT_INDEX_MAX - 1);
    g->algorithm = GCUT_ALGO_AUTO;
    g->order = GCUT_ORDER_AUTO; /* libgc/opt: reorders only where it pays (gcut_opt.h) */
    g->threads = 1;
    g->preflow = GCUT_PREFLOW_AUTO;
    g->time_limit = 0x7ffffff0;
    /* sentinel node always present */
    st = grow_array(g, (void **)&g->nodes, &g->node_cap,
                    node_hint < GCUT_INDEX_MAX - 1 ? node_hint + 1 : GCUT_INDEX_MAX,
                    GCUT_INDEX_MAX, sizeof(gcut__node), "create");
    if (st == GCUT_OK && edge_hint > 0) {
        gcut_index arcs = edge_hint <= (GCUT_INDEX_MAX - 1) / 2 ? 2 * edge_hint : GCUT_INDEX_MAX - 1;
        st = grow_array(g, (void **)&g->arcs, &g->arc_cap, arcs, GCUT_INDEX_MAX - 1,
                        sizeof(gcut__arc), "create");
        if (st == GCUT_OK)
            st = grow_array(g, (void **)&g->ecap, &g->ecap_cap, arcs / 2, GCUT_INDEX_MAX,
                            sizeof(double), "create");
    }
    if (st != GCUT_OK) {
        gcut_graph_free(g);
        return st;
    }
    init_fields(g);
    *out = g;
    return GCUT_OK;
}

void gcut_graph_free(gcut_graph *g)
{
    gcut_allocator a;
    if (g == NULL) return;
    gcut__free(&g->mem, g->nodes, (size_t)g->node_cap * sizeof(gcut__node));
    gcut__free(&g->mem, g->arcs, (size_t)g->arc_cap * sizeof(gcut__arc));
    gcut__free(&g->mem, g->ecap, (size_t)g->ecap_cap * sizeof(double));
    gcut__free(&g->mem, g->edge_pos, (size_t)g->edge_pos_cap * sizeof(gcut_index));
    gcut__free(&g->mem, g->orph, (size_t)g->orph_cap * sizeof(gcut_index));
    a = g->mem.a;
    gcut__free_raw(&a, g, sizeof(gcut_graph));
}

const char *gcut_graph_errmsg(const gcut_graph *g)
{
    if (g == NULL) return "gcut_graph: NULL handle";
    return g->errmsg;
}

void gcut_graph_reset(gcut_graph *g)
{
    if (g == NULL) return;
    init_fields(g);
}

/* ---- options ------------------------------------------------------------------------ */

gcut_status gcut_graph_set_option(gcut_graph *g, int option, double value)
{
    if (g == NULL) return GCUT_EINVAL;
    if (value != value)
        return gcut__fail(g->errmsg, GCUT_EINVAL, "set_option: option %d: value is NaN", option);
    switch (option) {
    case GCUT_OPT_MAX_NODES:
    case GCUT_OPT_MAX_ARCS:
        if (value < 0)
            return gcut__fail(g->errmsg, GCUT_EINVAL, "set_option: option %d: negative limit %g",
                              option, value);
        if (value > (double)(GCUT_INDEX_MAX - 1)) value = (double)(GCUT_INDEX_MAX - 1);
        value = floor(value + 0.5);
        if (option == GCUT_OPT_MAX_NODES) g->max_nodes = value;
        else g->max_arcs = value;
        return GCUT_OK;
    case GCUT_OPT_MEMORY_LIMIT:
        if (value < 0)
            return gcut__fail(g->errmsg, GCUT_EINVAL, "set_option: memory limit %g < 0", value);
        if (value != value)
            return gcut__fail(g->errmsg, GCUT_EINVAL, "set_option: memory limit is NaN");
        if (value >= (double)((size_t)-1)) g->mem.limit = 0;
        else g->mem.limit = (size_t)ceil(value); /* 0.4 is a 1-byte limit, not 0 = none */
        return GCUT_OK;
    case GCUT_OPT_ALGORITHM:
        value = floor(value + 0.5);
        if (value != GCUT_ALGO_AUTO && value != GCUT_ALGO_BK && value != GCUT_ALGO_EIBFS)
            return gcut__fail(g->errmsg, GCUT_EINVAL, "set_option: unknown algorithm %g", value);
        g->algorithm = (int)value;
        return GCUT_OK;
    case GCUT_OPT_ORDER:
        value = floor(value + 0.5);
        if (value < GCUT_ORDER_NONE || value > GCUT_ORDER_METIS)
            return gcut__fail(g->errmsg, GCUT_EINVAL, "set_option: unknown order %g", value);
        g->order = (int)value;
        return GCUT_OK;
    case GCUT_OPT_THREADS:
        value = floor(value + 0.5);
        if (value < 1 || value > 1024)
            return gcut__fail(g->errmsg, GCUT_EINVAL, "set_option: threads %g not in [1,1024]",
                              value);
        g->threads = (int)value;
        return GCUT_OK;
    case GCUT_OPT_PREFLOW:
        value = floor(value + 0.5);
        if (value < GCUT_PREFLOW_AUTO || value > GCUT_PREFLOW_CHAINS)
            return gcut__fail(g->errmsg, GCUT_EINVAL, "set_option: unknown preflow %g", value);
        g->preflow = (int)value;
        return GCUT_OK;
    default:
        return gcut__fail(g->errmsg, GCUT_EINVAL, "set_option: unknown option %d", option);
    }
}

gcut_status gcut_graph_get_option(const gcut_graph *g, int option, double *value)
{
    double v;
    if (g == NULL) return GCUT_EINVAL;
    if (value == NULL)
        return gcut__fail(((gcut_graph *)g)->errmsg, GCUT_EINVAL, "get_option: no value pointer");
    switch (option) {
    case GCUT_OPT_MAX_NODES: v = g->max_nodes; break;
    case GCUT_OPT_MAX_ARCS: v = g->max_arcs; break;
    case GCUT_OPT_MEMORY_LIMIT: v = (double)g->mem.limit; break;
    case GCUT_OPT_ALGORITHM: v = g->algorithm; break;
    case GCUT_OPT_ORDER: v = g->order; break;
    case GCUT_OPT_THREADS: v = g->threads; break;
    case GCUT_OPT_PREFLOW: v = g->preflow; break;
    default:
        return gcut__fail(((gcut_graph *)g)->errmsg, GCUT_EINVAL,
                          "get_option: unknown option %d", option);
    }
    *value = v;
    return GCUT_OK;
}

/* ---- nodes ------------------------------------------------------------------------- */

gcut_status gcut_graph_add_nodes(gcut_graph *g, gcut_index n, gcut_index *first)
{
    gcut_index i, old = 0, end;
    gcut_status st;
    if (g == NULL) return GCUT_EINVAL;
    old = g->n_nodes;
    if (n < 0)
        return gcut__fail(g->errmsg, GCUT_EINVAL, "add_nodes: n = %ld < 0", (long)n);
    if (n > GCUT_INDEX_MAX - 2 - old)
        return gcut__fail(g->errmsg, GCUT_EOVERFLOW,
                          "add_nodes: %ld + %ld nodes exceed the index range (%d-bit ids)",
                          (long)old, (long)n, (int)(sizeof(gcut_index) * 8));
    if ((double)n > g->max_nodes - (double)old)
        return gcut__fail(g->errmsg, GCUT_ELIMIT,
                          "add_nodes: %ld + %ld nodes exceed the node limit %.17g",
                          (long)old, (long)n, g->max_nodes);
    st = grow_array(g, (void **)&g->nodes, &g->node_cap, old + n + 1, GCUT_INDEX_MAX,
                    sizeof(gcut__node), "add_nodes");
    if (st != GCUT_OK) return st;
#ifndef GCUT_ARCS_CSR
    end = g->rt_csr ? 2 * g->n_edges : NONE;
#else
    end = g->csr ? 2 * g->n_edges : 0;
#endif
    for (i = old; i <= old + n; i++) gcut__node_init(&g->nodes[i], 0.0, end);
    g->n_nodes = old + n;
    if (first != NULL) *first = old;
    return GCUT_OK;
}

gcut_index gcut_graph_node_count(const gcut_graph *g) { return g == NULL ? 0 : g->n_nodes; }
gcut_index gcut_graph_edge_count(const gcut_graph *g) { return g == NULL ? 0 : g->n_edges; }

/* Mark node i for the next GCUT_REUSE_TREES solve (only meaningful once trees
 * exist).  Between solves the active queue Q2 is the list of changed nodes. */
static void mark_changed(gcut_graph *g, gcut_index i)
{
    gcut__node *p;
    if (!g->solved) return;
    p = &g->nodes[i];
    if (p->changed) return;
    p->changed = 1;
    g->n_changed++;
    if (p->next == NONE) {
        if (g->q2_last != NONE) g->nodes[g->q2_last].next = i;
        else g->q2_first = i;
        g->q2_last = i;
        p->next = i;
    }
}

gcut_status gcut_graph_mark_node(gcut_graph *g, gcut_index i)
{
    if (g == NULL) return GCUT_EINVAL;
    if (i < 0 || i >= g->n_nodes)
        return gcut__fail(g->errmsg, GCUT_ERANGE, "mark_node: node %ld not in [0,%ld)", (long)i,
                          (long)g->n_nodes);
    mark_changed(g, i);
    return GCUT_OK;
}

/* ---- CSR form ------------------------------------------------------------------------ */

/* EDGE (or linked) -> CSR form.  Out of place (one sequential pass over the old
 * arcs, writes into one stream per node row): the old array is freed
 * afterwards, so the conversion briefly holds both (see
 * gcut_graph_estimate_bytes).  have_degrees: node.first holds the out-degrees
 * (EDGE form of -DGCUT_ARCS_CSR builds); else (linked form) they are counted
 * here.  Everything is allocated before anything changes. */
static gcut_status make_csr(gcut_graph *g, int have_degrees, const char *what)
{
    gcut_index n = g->n_nodes, m = 2 * g->n_edges, i, a, e, t, p, q;
    gcut__node *nodes = g->nodes;
    gcut__arc *old = g->arcs, *arcs = NULL;
    gcut_status st;
    size_t bytes;

    st = grow_array(g, (void **)&g->edge_pos, &g->edge_pos_cap, g->n_edges > 0 ? g->n_edges : 1,
                    GCUT_INDEX_MAX, sizeof(gcut_index), what);
    if (st != GCUT_OK) return st;
    if (m > 0) {
        if (gcut__mul_size((size_t)m, sizeof(gcut__arc), &bytes) != 0)
            return gcut__fail(g->errmsg, GCUT_EOVERFLOW, "%s: arc count overflows size_t", what);
        st = gcut__graph_realloc(g, (void **)&arcs, 0, bytes, what);
        if (st != GCUT_OK) return st;
    }
    if (!have_degrees) {
        for (i = 0; i < n; i++) nodes[i].first = 0;
        for (a = 0; a < m; a++) nodes[old[a ^ 1].head].first++; /* tail of a */
    }
    /* counting sort of the arcs by tail: turn the out-degrees into the END of
     * each node's range, then fill each range backwards walking the edges
     * backwards, which leaves node.first at the start of the range and keeps
     * the arcs in edge order. */
    t = 0;
    for (i = 0; i < n; i++) {
        t += nodes[i].first;
        nodes[i].first = t;
    }
    nodes[n].first = m;
    for (e = g->n_edges - 1; e >= 0; e--) {
        const gcut__arc *fa = &old[2 * e], *ra = &old[2 * e + 1];
        p = --nodes[ra->head].first; /* the forward arc leaves ra->head */
        q = --nodes[fa->head].first;
        arcs[p].head = fa->head; arcs[p].aux = q; arcs[p].r_cap = fa->r_cap;
        arcs[q].head = ra->head; arcs[q].aux = p; arcs[q].r_cap = ra->r_cap;
        g->edge_pos[e] = p;
    }
    if (g->ever_solved || g->solved) {
        for (i = 0; i < n; i++) {
            gcut_index pa = nodes[i].parent;
            if (pa >= 0) {
                p = g->edge_pos[pa >> 1];
                nodes[i].parent = (pa & 1) ? arcs[p].aux : p;
            }
        }
    }
    gcut__free(&g->mem, old, (size_t)g->arc_cap * sizeof(gcut__arc));
    g->arcs = arcs;
    g->arc_cap = m;
    return GCUT_OK;
}

/* The arcs of a node-contiguous form (runtime CSR, or CSR of the GCUT_ARCS_CSR
 * build; edge_pos[e] = position of arc 2e, its aux = the sister's position) in
 * edge order again, in a new array *out of new_cap >= 2 * n_edges arcs (none
 * for 0): arcs 2e, 2e+1 of edge e, their aux 0.  g->arcs stays, with the aux
 * of each position turned into its new index (for mapping tree parents); the
 * caller frees it. */
static gcut_status edge_order(gcut_graph *g, gcut_index new_cap, gcut__arc **out, const char *what)
{
    gcut_index e;
    gcut__arc *old = g->arcs, *arcs = NULL;
    size_t bytes;
    gcut_status st;
    if (new_cap > 0) {
        if (gcut__mul_size((size_t)new_cap, sizeof(gcut__arc), &bytes) != 0)
            return gcut__fail(g->errmsg, GCUT_EOVERFLOW, "%s: arc count overflows size_t", what);
        st = gcut__graph_realloc(g, (void **)&arcs, 0, bytes, what);
        if (st != GCUT_OK) return st;
    }
    for (e = 0; e < g->n_edges; e++) {
        gcut_index fa = g->edge_pos[e], ra = old[fa].aux;
        arcs[2 * e] = old[fa];
        arcs[2 * e + 1] = old[ra];
        arcs[2 * e].aux = arcs[2 * e + 1].aux = 0;
        old[fa].aux = 2 * e; /* old[] now maps position -> edge-order index */
        old[ra].aux = 2 * e + 1;
    }
    *out = arcs;
    return GCUT_OK;
}

#ifndef GCUT_ARCS_CSR
/* Runtime CSR -> linked form (default build), into a new array of new_cap >=
 * 2 * n_edges arcs: arcs 2e, 2e+1 of edge e again, the lists rebuilt in edge
 * order (as put_edge makes them), tree parents mapped. */
static gcut_status to_linked(gcut_graph *g, gcut_index new_cap, const char *what)
{
    gcut_index n = g->n_nodes, i, e, p;
    gcut__node *nodes = g->nodes;
    gcut__arc *old = g->arcs, *arcs = NULL;
    gcut_status st = edge_order(g, new_cap, &arcs, what);
    if (st != GCUT_OK) return st;
    for (i = 0; i <= n; i++) {
        p = nodes[i].parent;
        if (i < n && p >= 0) nodes[i].parent = old[p].aux;
        nodes[i].first = NONE;
    }
    for (e = 0; e < g->n_edges; e++) {
        gcut_index a = 2 * e, ti = arcs[a + 1].head, tj = arcs[a].head;
        arcs[a].aux = nodes[ti].first;
        nodes[ti].first = a;
        arcs[a + 1].aux = nodes[tj].first;
        nodes[tj].first = a + 1;
    }
    gcut__free(&g->mem, old, (size_t)g->arc_cap * sizeof(gcut__arc));
    gcut__free(&g->mem, g->edge_pos, (size_t)g->edge_pos_cap * sizeof(gcut_index));
    g->edge_pos = NULL;
    g->edge_pos_cap = 0;
    g->arcs = arcs;
    g->arc_cap = new_cap;
    g->rt_csr = 0;
    return GCUT_OK;
}
#endif

void gcut__node_init(gcut__node *p, double tr_cap, gcut_index first)
{
    p->tr_cap = tr_cap;
    p->first = first;
    p->parent = NONE;
    p->next = NONE;
    p->dist = 0;
    p->ts = 0;
    p->is_sink = 0;
    p->changed = 0;
}

gcut_status gcut__graph_finalize(gcut_graph *g)
{
    gcut_status st;
#ifndef GCUT_ARCS_CSR
    if (!g->rt_csr) return GCUT_OK;
    st = to_linked(g, 2 * g->n_edges, "maxflow");
    return st;
#else
    if (g->csr) return GCUT_OK;
    st = make_csr(g, 1, "maxflow");
    if (st == GCUT_OK) g->csr = 1;
    return st;
#endif
}

gcut_status gcut__graph_to_csr(gcut_graph *g)
{
#ifndef GCUT_ARCS_CSR
    gcut_status st;
    if (g->rt_csr || g->csr) return GCUT_OK; /* (csr: a shadow of libgc/opt) */
    st = make_csr(g, 0, "to_csr");
    if (st == GCUT_OK) g->rt_csr = 1;
    return st;
#else
    return gcut__graph_finalize(g);
#endif
}

#ifdef GCUT_ARCS_CSR
/* CSR -> EDGE form (before adding edges to a solved graph), into a new array
 * of new_cap >= 2 * n_edges arcs. */
static gcut_status unfinalize(gcut_graph *g, gcut_index new_cap, const char *what)
{
    gcut_index n = g->n_nodes, i, p;
    gcut__arc *old = g->arcs, *arcs = NULL;
    gcut_status st = edge_order(g, new_cap, &arcs, what);
    if (st != GCUT_OK) return st;
    for (i = 0; i < n; i++) {
        p = g->nodes[i].parent;
        if (p >= 0) g->nodes[i].parent = old[p].aux;
        g->nodes[i].first = g->nodes[i + 1].first - g->nodes[i].first; /* out-degree */
    }
    gcut__free(&g->mem, old, (size_t)g->arc_cap * sizeof(gcut__arc));
    g->arcs = arcs;
    g->arc_cap = new_cap;
    g->csr = 0;
    return GCUT_OK;
}
#endif

void gcut__graph_shrink(gcut_graph *g)
{
    gcut_index m = 2 * g->n_edges;
    void *q;
    if (g->arcs != NULL && m > 0 && m < g->arc_cap) {
        q = gcut__realloc(&g->mem, g->arcs, (size_t)g->arc_cap * sizeof(gcut__arc),
                          (size_t)m * sizeof(gcut__arc));
        if (q != NULL) { g->arcs = (gcut__arc *)q; g->arc_cap = m; }
    }
    if (g->ecap != NULL && g->n_edges > 0 && g->n_edges < g->ecap_cap) {
        q = gcut__realloc(&g->mem, g->ecap, (size_t)g->ecap_cap * sizeof(double),
                          (size_t)g->n_edges * sizeof(double));
        if (q != NULL) { g->ecap = (double *)q; g->ecap_cap = g->n_edges; }
    }
}

gcut_status gcut__graph_solver_buffers(gcut_graph *g)
{
    return grow_array(g, (void **)&g->orph, &g->orph_cap, g->n_nodes > 0 ? g->n_nodes : 1,
                      GCUT_INDEX_MAX, sizeof(gcut_index), "maxflow");
}

/* Arc indices of edge e in the current form. */
static void edge_arcs(const gcut_graph *g, gcut_index e, gcut_index *fa, gcut_index *ra)
{
#ifndef GCUT_ARCS_CSR
    if (g->rt_csr) {
#else
    if (g->csr) {
#endif
        *fa = g->edge_pos[e];
        *ra = g->arcs[*fa].aux;
    } else {
        *fa = 2 * e;
        *ra = 2 * e + 1;
    }
}

/* The caller's capacities of edge e and the flow i->j on it. */
static void edge_state(const gcut_graph *g, gcut_index e, double *cap, double *rev, double *flow)
{
    gcut_index fa, ra;
    double rf, rr, s = g->ecap[e], c, r, f;
    edge_arcs(g, e, &fa, &ra);
    rf = g->arcs[fa].r_cap;
    rr = g->arcs[ra].r_cap;
    if (rf == GCUT_INF) {
        c = GCUT_INF;
        r = s;
        f = (rr == GCUT_INF) ? 0 : rr - r;
    } else {
        c = s;
        r = (rr == GCUT_INF) ? GCUT_INF : rf + rr - c;
        if (r < 0) r = 0; /* rounding (non-integer capacities only) */
        f = c - rf;
    }
    if (cap) *cap = c;
    if (rev) *rev = r;
    if (flow) *flow = f;
}

/* ---- edges ------------------------------------------------------------------------------ */

static gcut_status check_edge_args(gcut_graph *g, const char *what, size_t k, gcut_index i,
                                   gcut_index j, double cap, double rev, int *all_int)
{
    if (i < 0 || i >= g->n_nodes || j < 0 || j >= g->n_nodes) {
        gcut_index bad = (i < 0 || i >= g->n_nodes) ? i : j;
        if (k == (size_t)-1)
            return gcut__fail(g->errmsg, GCUT_ERANGE, "%s: node %ld not in [0,%ld)", what,
                              (long)bad, (long)g->n_nodes);
        return gcut__fail(g->errmsg, GCUT_ERANGE, "%s: edge %lu: node %ld not in [0,%ld)", what,
                          (unsigned long)k, (long)bad, (long)g->n_nodes);
    }
    if (!(cap >= 0) || !(rev >= 0)) {
        double bad = !(cap >= 0) ? cap : rev;
        if (k == (size_t)-1)
            return gcut__fail(g->errmsg, GCUT_EINVAL,
                              "%s(%ld, %ld): capacity %g is negative or NaN", what, (long)i,
                              (long)j, bad);
        return gcut__fail(g->errmsg, GCUT_EINVAL,
                          "%s: edge %lu (%ld, %ld): capacity %g is negative or NaN", what,
                          (unsigned long)k, (long)i, (long)j, bad);
    }
    if (*all_int && (!is_int(cap) || !is_int(rev))) *all_int = 0;
    if (*all_int) {
        double s = (cap == GCUT_INF ? 0 : cap) + (rev == GCUT_INF ? 0 : rev);
        if (s >= GCUT_EXACT_LIMIT)
            return gcut__fail(g->errmsg, GCUT_EOVERFLOW,
                              "%s(%ld, %ld): integer capacities %.17g + %.17g reach 2^53: results "
                              "would not be exact",
                              what, (long)i, (long)j, cap, rev);
    }
    return GCUT_OK;
}

/* Room for k more edges (arcs, ecap); may switch to EDGE form. */
static gcut_status reserve_edges(gcut_graph *g, size_t k, const char *what)
{
    gcut_index need;
    gcut_status st;
    double narcs = 2.0 * ((double)g->n_edges + (double)k);
    if (narcs > g->max_arcs)
        return gcut__fail(g->errmsg, GCUT_ELIMIT,
                          "%s: %ld + %lu edges (%.17g arcs) exceed the arc limit %.17g", what,
                          (long)g->n_edges, (unsigned long)k, narcs, g->max_arcs);
    if (narcs > (double)(GCUT_INDEX_MAX - 1))
        return gcut__fail(g->errmsg, GCUT_EOVERFLOW,
                          "%s: %.17g arcs exceed the index range (%d-bit ids)", what, narcs,
                          (int)(sizeof(gcut_index) * 8));
    need = (gcut_index)narcs;
    st = grow_array(g, (void **)&g->ecap, &g->ecap_cap, need / 2, GCUT_INDEX_MAX,
                    sizeof(double), what);
    if (st != GCUT_OK) return st;
#ifdef GCUT_ARCS_CSR
    if (g->csr) {
#define GCUT__TO_EDGE_FORM unfinalize
#else
    if (g->rt_csr) {
#define GCUT__TO_EDGE_FORM to_linked
#endif
        gcut_index nc = g->arc_cap + g->arc_cap / 2;
        if (nc < need || nc > GCUT_INDEX_MAX - 1) nc = need;
        st = GCUT__TO_EDGE_FORM(g, nc, what);
        if (st != GCUT_OK && nc > need) st = GCUT__TO_EDGE_FORM(g, need, what);
        return st;
    }
#undef GCUT__TO_EDGE_FORM
    return grow_array(g, (void **)&g->arcs, &g->arc_cap, need, GCUT_INDEX_MAX - 1,
                      sizeof(gcut__arc), what);
}

/* The two arcs of edge e = (i, i + delta) with capacities c, r (EDGE form:
 * prepended to the arc lists of i and i + delta), and its caller capacity. */
static void arc_pair_put(gcut__arc *arcs, gcut__node *nodes, double *ecap, gcut_index e,
                         gcut_index i, gcut_index delta, double c, double r)
{
    gcut_index j = i + delta, a = 2 * e;
    arcs[a].head = j;
    arcs[a].r_cap = c;
    arcs[a + 1].head = i;
    arcs[a + 1].r_cap = r;
#ifndef GCUT_ARCS_CSR
    arcs[a].aux = nodes[i].first;
    nodes[i].first = a;
    arcs[a + 1].aux = nodes[j].first;
    nodes[j].first = a + 1;
#else
    arcs[a].aux = 0;
    arcs[a + 1].aux = 0;
    nodes[i].first++; /* EDGE form: out-degrees, for gcut__graph_finalize */
    nodes[j].first++;
#endif
    ecap[e] = (c == GCUT_INF) ? r : c;
}

static void put_edge(gcut_graph *g, gcut_index i, gcut_index j, double cap, double rev)
{
    gcut_index e = g->n_edges;
    arc_pair_put(g->arcs, g->nodes, g->ecap, e, i, j - i, cap, rev);
    g->n_edges = e + 1;
    if (j - i > g->max_span) g->max_span = j - i;
    if (i - j > g->max_span) g->max_span = i - j;
    mark_changed(g, i);
    mark_changed(g, j);
}

gcut_status gcut_graph_add_edge(gcut_graph *g, gcut_index i, gcut_index j, double cap,
                                double rev, gcut_index *edge)
{
    gcut_status st;
    int all_int;
    if (g == NULL) return GCUT_EINVAL;
    all_int = g->all_int;
    st = check_edge_args(g, "add_edge", (size_t)-1, i, j, cap, rev, &all_int);
    if (st != GCUT_OK) return st;
    if (i == j) {
        if (edge != NULL) *edge = -1;
        return GCUT_OK;
    }
    st = reserve_edges(g, 1, "add_edge");
    if (st != GCUT_OK) return st;
    g->all_int = all_int;
    if (edge != NULL) *edge = g->n_edges;
    put_edge(g, i, j, cap, rev);
    return GCUT_OK;
}

gcut_status gcut_graph_add_edges(gcut_graph *g, size_t n, const gcut_index *i,
                                 const gcut_index *j, const double *cap, const double *rev)
{
    gcut_status st;
    int all_int;
    size_t k, real = 0;
    if (g == NULL) return GCUT_EINVAL;
    if (n == 0) return GCUT_OK;
    if (i == NULL || j == NULL || cap == NULL || rev == NULL)
        return gcut__fail(g->errmsg, GCUT_EINVAL, "add_edges: NULL array (n = %lu)",
                          (unsigned long)n);
    all_int = g->all_int;
    for (k = 0; k < n; k++) {
        st = check_edge_args(g, "add_edges", k, i[k], j[k], cap[k], rev[k], &all_int);
        if (st != GCUT_OK) return st;
        if (i[k] != j[k]) real++;
    }
    if (real == 0) return GCUT_OK;
    st = reserve_edges(g, real, "add_edges");
    if (st != GCUT_OK) return st;
    g->all_int = all_int;
    for (k = 0; k < n; k++)
        if (i[k] != j[k]) put_edge(g, i[k], j[k], cap[k], rev[k]);
    return GCUT_OK;
}

/* gcut_graph_add_edges for a graph that has nodes but no edges yet (a model
 * that knows its whole graph before the solve): the edges go straight into
 * the runtime CSR form (node-contiguous arcs, see graph_internal.h) that
 * gcut__graph_to_csr would make of add_edges' linked lists, without building
 * those lists first, and into arrays kept from the graph's earlier use (no
 * allocation once they are big enough).  Same checks, errors and edge ids as
 * gcut_graph_add_edges; a graph with edges (or the GCUT_ARCS_CSR build) takes
 * that path. */
gcut_status gcut__graph_set_edges(gcut_graph *g, size_t n, const gcut_index *i,
                                  const gcut_index *j, const double *cap, const double *rev)
{
#ifndef GCUT_ARCS_CSR
    gcut_status st;
    gcut_index m, e, t, k, p, q, nn;
    gcut__node *nodes;
    gcut__arc *arcs;
    int all_int;
    size_t x, real = 0;
    if (g == NULL) return GCUT_EINVAL;
    if (g->n_edges != 0 || g->solved || g->rt_csr) return gcut_graph_add_edges(g, n, i, j, cap, rev);
    if (n == 0) return GCUT_OK;
    if (i == NULL || j == NULL || cap == NULL || rev == NULL)
        return gcut__fail(g->errmsg, GCUT_EINVAL, "add_edges: NULL array (n = %lu)",
                          (unsigned long)n);
    all_int = g->all_int;
    for (x = 0; x < n; x++) {
        st = check_edge_args(g, "add_edges", x, i[x], j[x], cap[x], rev[x], &all_int);
        if (st != GCUT_OK) return st;
        if (i[x] != j[x]) real++;
    }
    if (real == 0) return GCUT_OK;
    st = reserve_edges(g, real, "add_edges");
    if (st == GCUT_OK)
        st = grow_array(g, (void **)&g->edge_pos, &g->edge_pos_cap, (gcut_index)real,
                        GCUT_INDEX_MAX, sizeof(gcut_index), "add_edges");
    if (st != GCUT_OK) return st;
    g->all_int = all_int;
    nodes = g->nodes;
    arcs = g->arcs;
    nn = g->n_nodes;
    m = 2 * (gcut_index)real;
    /* out-degrees, their running sums = the END of each node's range, then the
     * ranges filled backwards over the edges backwards (make_csr's order) */
    for (k = 0; k <= nn; k++) nodes[k].first = 0;
    for (x = 0; x < n; x++)
        if (i[x] != j[x]) { nodes[i[x]].first++; nodes[j[x]].first++; }
    t = 0;
    for (k = 0; k < nn; k++) { t += nodes[k].first; nodes[k].first = t; }
    nodes[nn].first = m;
    e = (gcut_index)real;
    for (x = n; x-- > 0;) {
        gcut_index a = i[x], b = j[x];
        double c = cap[x], r = rev[x];
        if (a == b) continue;
        e--;
        p = --nodes[a].first;
        q = --nodes[b].first;
        arcs[p].head = b; arcs[p].aux = q; arcs[p].r_cap = c;
        arcs[q].head = a; arcs[q].aux = p; arcs[q].r_cap = r;
        g->edge_pos[e] = p;
        g->ecap[e] = (c == GCUT_INF) ? r : c;
        if (b - a > g->max_span) g->max_span = b - a;
        if (a - b > g->max_span) g->max_span = a - b;
    }
    g->n_edges = (gcut_index)real;
    g->rt_csr = 1;
    return GCUT_OK;
#else
    return gcut_graph_add_edges(g, n, i, j, cap, rev);
#endif
}

/* ---- grid edges ---------------------------------------------------------------------
 * The grid is padded to 3-D (leading axes of size 1).  For offset o, the
 * positions p with p + o inside form a box [lo, hi) per axis; q - p is the
 * constant delta.  Validation scans exactly the entries that become edges, then
 * one reservation, then a loop writing the arcs directly. */
typedef struct {
    gcut_index lo[3], hi[3];
    gcut_index delta;
} grid_box;

static void grid_offset(int ndim, const int *offsets, int k, long *o)
{
    int d;
    o[0] = o[1] = o[2] = 0;
    for (d = 0; d < ndim; d++) o[3 - ndim + d] = offsets[(size_t)k * (size_t)ndim + (size_t)d];
}

/* 0 if no position of the grid sh has its neighbour at offset o inside. */
static int grid_box_of(const gcut_index *sh, const long *o, grid_box *b)
{
    int d;
    gcut_index stride = 1;
    b->delta = 0;
    for (d = 2; d >= 0; d--) {
        long v = o[d];
        if (v >= (long)sh[d] || v <= -(long)sh[d]) return 0; /* also an empty axis */
        b->lo[d] = v < 0 ? (gcut_index)-v : 0;
        b->hi[d] = v > 0 ? sh[d] - (gcut_index)v : sh[d];
        b->delta += (gcut_index)v * stride;
        stride *= sh[d];
    }
    return 1;
}

/* A grid capacity: weight times scale, where a zero factor gives 0 (also for
 * an infinite other factor). */
static double grid_mul(double w, double sc)
{
    /* a zero factor cancels an infinite weight but not a negative or NaN one:
     * those stay visible to the caller's check */
    if (sc == 0) return w >= 0 ? 0 : w;
    if (w == 0) return 0; /* also for an infinite scale */
    return w * sc + 0.0;  /* + 0.0: a tiny negative weight whose product underflows
                             to -0 gives 0 */
}

/* The two entry points share this.  Capacities of offset k at position p:
 *   per-offset arrays (shared == 0): cap[k*n + p], rev[k*n + p] (rev NULL: cap);
 *   shared weights (shared == 1):     w[p] * scale[k], w[p] * rscale[k], with
 *   w = cap (NULL: all 1), scale NULL: all 1, rscale NULL: the same as scale. */
static gcut_status grid_edges(gcut_graph *g, const char *what, gcut_index first, int ndim,
                              const gcut_index *shape, int n_offsets, const int *offsets,
                              const double *cap, const double *rev, int shared,
                              const double *scale, const double *rscale, int flags)
{
    static const double one = 1.0;
    gcut_index sh[3], n, x, y, z, row;
    long o[3];
    grid_box b;
    int d, k, all_int, skip;
    double nd = 1, total = 0, sk, rk;
    size_t kn, base;
    gcut_status st;

    if (g == NULL) return GCUT_EINVAL;
    if (flags & ~GCUT_GRID_SKIP_ZERO)
        return gcut__fail(g->errmsg, GCUT_EINVAL, "%s: unknown flags %u", what,
                          (unsigned)flags);
    skip = (flags & GCUT_GRID_SKIP_ZERO) != 0;
    if (ndim < 1 || ndim > 3)
        return gcut__fail(g->errmsg, GCUT_EINVAL, "%s: ndim = %d not in 1..3", what, ndim);
    if (shape == NULL || n_offsets < 0 ||
        (n_offsets > 0 && (offsets == NULL || (cap == NULL && !shared))))
        return gcut__fail(g->errmsg, GCUT_EINVAL,
                          "%s: NULL shape/offsets/cap or n_offsets = %d < 0", what, n_offsets);
    sh[0] = sh[1] = sh[2] = 1;
    for (d = 0; d < ndim; d++) {
        if (shape[d] < 0)
            return gcut__fail(g->errmsg, GCUT_EINVAL, "%s: shape[%d] = %ld < 0", what, d,
                              (long)shape[d]);
        sh[3 - ndim + d] = shape[d];
        nd *= (double)shape[d];
    }
    if (first < 0 || first > g->n_nodes || nd > (double)(g->n_nodes - first))
        return gcut__fail(g->errmsg, GCUT_ERANGE,
                          "%s: grid of %.17g nodes from node %ld is not inside [0,%ld)", what, nd,
                          (long)first, (long)g->n_nodes);
    for (k = 0; k < n_offsets; k++) {
        grid_offset(ndim, offsets, k, o);
        if (o[0] == 0 && o[1] == 0 && o[2] == 0)
            return gcut__fail(g->errmsg, GCUT_EINVAL, "%s: offset %d is all zero (a loop)", what,
                              k);
        if (shared && ((scale != NULL && !(scale[k] >= 0)) || (rscale != NULL && !(rscale[k] >= 0))))
            return gcut__fail(g->errmsg, GCUT_EINVAL, "%s: offset %d: scale %g is negative or NaN",
                              what, k,
                              (scale != NULL && !(scale[k] >= 0)) ? scale[k] : rscale[k]);
    }
    /* an empty axis: no edges (and the product of the others may not fit:
     * 65536 x 65536 x 0); otherwise nd <= n_nodes, so n fits in gcut_index */
    if (nd == 0 || n_offsets == 0) return GCUT_OK;
    n = sh[0] * sh[1] * sh[2];
    if (gcut__mul_size((size_t)n, (size_t)n_offsets, &kn) != 0)
        return gcut__fail(g->errmsg, GCUT_EOVERFLOW, "%s: %d x %ld capacities overflow size_t",
                          what, n_offsets, (long)n);

    all_int = g->all_int;
    for (k = 0; k < n_offsets; k++) {
        grid_offset(ndim, offsets, k, o);
        if (!grid_box_of(sh, o, &b)) continue;
        base = shared ? 0 : (size_t)k * (size_t)n;
        sk = (shared && scale != NULL) ? scale[k] : 1;
        rk = (shared && rscale != NULL) ? rscale[k] : sk;
        for (z = b.lo[0]; z < b.hi[0]; z++)
            for (y = b.lo[1]; y < b.hi[1]; y++) {
                const double *cp, *rp;
                int bad = 0, frac = 0;
                gcut_index cnt = 0, cstep = 1, rstep = 1;
                row = (z * sh[1] + y) * sh[2];
                if (cap != NULL) cp = cap + base + (size_t)row;
                else { cp = &one; cstep = 0; } /* weights NULL: all 1 */
                if (rev != NULL) rp = rev + base + (size_t)row;
                else { rp = cp; rstep = cstep; }
                /* branch-free scan of a row; the exact culprit is found below */
                for (x = b.lo[2]; x < b.hi[2]; x++) {
                    double c = grid_mul(cp[x * cstep], sk), r = grid_mul(rp[x * rstep], rk);
                    bad |= !(c >= 0) | !(r >= 0);
                    cnt += !(c == 0 && r == 0);
                }
                if (all_int && !bad)
                    for (x = b.lo[2]; x < b.hi[2]; x++) {
                        double c = grid_mul(cp[x * cstep], sk), r = grid_mul(rp[x * rstep], rk);
                        frac |= maybe_frac(c) | maybe_frac(r) |
                                ((c == GCUT_INF ? 0 : c) + (r == GCUT_INF ? 0 : r) >=
                                 GCUT_EXACT_LIMIT);
                    }
                if (bad || frac)
                    for (x = b.lo[2]; x < b.hi[2]; x++) {
                        double c = grid_mul(cp[x * cstep], sk), r = grid_mul(rp[x * rstep], rk);
                        gcut_index p = row + x;
                        if (!(c >= 0) || !(r >= 0))
                            return gcut__fail(g->errmsg, GCUT_EINVAL,
                                              "%s: offset %d, position %ld (node %ld -> %ld): "
                                              "capacity %g is negative or NaN",
                                              what, k, (long)p, (long)(first + p),
                                              (long)(first + p + b.delta), !(c >= 0) ? c : r);
                        if (all_int && (!is_int(c) || !is_int(r))) all_int = 0;
                        if (all_int && (c == GCUT_INF ? 0 : c) + (r == GCUT_INF ? 0 : r) >=
                                           GCUT_EXACT_LIMIT)
                            return gcut__fail(g->errmsg, GCUT_EOVERFLOW,
                                              "%s: offset %d, position %ld (node %ld -> %ld): "
                                              "integer capacities %.17g + %.17g reach 2^53: "
                                              "results would not be exact",
                                              what, k, (long)p, (long)(first + p),
                                              (long)(first + p + b.delta), c, r);
                    }
                total += skip ? (double)cnt : (double)(b.hi[2] - b.lo[2]);
            }
    }
    if (total == 0) return GCUT_OK;
    if (total > (double)(GCUT_INDEX_MAX - 1))
        return gcut__fail(g->errmsg, GCUT_EOVERFLOW, "%s: %.17g edges exceed the index range",
                          what, total);
    st = reserve_edges(g, (size_t)total, what);
    if (st != GCUT_OK) return st;
    g->all_int = all_int;

    for (k = 0; k < n_offsets; k++) {
        gcut__arc *arcs = g->arcs;
        gcut__node *nodes = g->nodes;
        double *ecap = g->ecap;
        gcut_index e = g->n_edges;
        grid_offset(ndim, offsets, k, o);
        if (!grid_box_of(sh, o, &b)) continue;
        base = shared ? 0 : (size_t)k * (size_t)n;
        sk = (shared && scale != NULL) ? scale[k] : 1;
        rk = (shared && rscale != NULL) ? rscale[k] : sk;
        if (b.delta > g->max_span) g->max_span = b.delta; /* every edge of offset k spans |delta| */
        if (-b.delta > g->max_span) g->max_span = -b.delta;
        for (z = b.lo[0]; z < b.hi[0]; z++)
            for (y = b.lo[1]; y < b.hi[1]; y++) {
                const double *cp, *rp;
                gcut_index cstep = 1, rstep = 1;
                row = (z * sh[1] + y) * sh[2];
                if (cap != NULL) cp = cap + base + (size_t)row;
                else { cp = &one; cstep = 0; }
                if (rev != NULL) rp = rev + base + (size_t)row;
                else { rp = cp; rstep = cstep; }
                if (g->solved || skip) { /* rare: per-edge path (marks, skips) */
                    for (x = b.lo[2]; x < b.hi[2]; x++) {
                        double c = grid_mul(cp[x * cstep], sk), r = grid_mul(rp[x * rstep], rk);
                        if (skip && c == 0 && r == 0) continue;
                        put_edge(g, first + row + x, first + row + x + b.delta, c, r);
                    }
                    e = g->n_edges;
                    continue;
                }
                for (x = b.lo[2]; x < b.hi[2]; x++, e++)
                    arc_pair_put(arcs, nodes, ecap, e, first + row + x, b.delta,
                                 grid_mul(cp[x * cstep], sk), grid_mul(rp[x * rstep], rk));
                g->n_edges = e;
            }
    }
    return GCUT_OK;
}

gcut_status gcut_graph_add_grid_edges(gcut_graph *g, gcut_index first, int ndim,
                                      const gcut_index *shape, int n_offsets, const int *offsets,
                                      const double *cap, const double *rev, int flags)
{
    return grid_edges(g, "add_grid_edges", first, ndim, shape, n_offsets, offsets, cap, rev, 0,
                      NULL, NULL, flags);
}

gcut_status gcut_graph_add_grid_edges_scaled(gcut_graph *g, gcut_index first, int ndim,
                                             const gcut_index *shape, int n_offsets,
                                             const int *offsets, const double *weights,
                                             const double *scale, const double *rev_scale,
                                             int flags)
{
    return grid_edges(g, "add_grid_edges_scaled", first, ndim, shape, n_offsets, offsets,
                      weights, NULL, 1, scale, rev_scale, flags);
}

gcut_status gcut_graph_reserve(gcut_graph *g, gcut_index nodes, gcut_index edges)
{
    gcut_status st;
    if (g == NULL) return GCUT_EINVAL;
    if (nodes < 0 || edges < 0)
        return gcut__fail(g->errmsg, GCUT_EINVAL, "reserve: negative count (%ld nodes, %ld edges)",
                          (long)nodes, (long)edges);
    if (nodes > GCUT_INDEX_MAX - 2 - g->n_nodes)
        return gcut__fail(g->errmsg, GCUT_EOVERFLOW,
                          "reserve: %ld + %ld nodes exceed the index range (%d-bit ids)",
                          (long)g->n_nodes, (long)nodes, (int)(sizeof(gcut_index) * 8));
    if ((double)nodes > g->max_nodes - (double)g->n_nodes)
        return gcut__fail(g->errmsg, GCUT_ELIMIT,
                          "reserve: %ld + %ld nodes exceed the node limit %.17g",
                          (long)g->n_nodes, (long)nodes, g->max_nodes);
    st = grow_array(g, (void **)&g->nodes, &g->node_cap, g->n_nodes + nodes + 1, GCUT_INDEX_MAX,
                    sizeof(gcut__node), "reserve");
    if (st != GCUT_OK || edges == 0) return st;
    return reserve_edges(g, (size_t)edges, "reserve");
}

/* ---- t-links --------------------------------------------------------------------------
 * Adding (ds, dt) to node i's (source, sink) capacities.  With r = tr_cap,
 * a = max(r,0) + ds and b = max(-r,0) + dt are the new residual t-link
 * capacities; min(a,b) can be sent straight through, so
 *     flow += min(a, b),  tr_cap = a - b
 * keeps the cut identity of graph_internal.h for deltas of either sign. */
static void apply_tweights(gcut_graph *g, gcut_index i, double ds, double dt)
{
    gcut__node *p = &g->nodes[i];
    double r = p->tr_cap;
    double a = (r > 0 ? r : 0) + ds, b = (r < 0 ? -r : 0) + dt;
    double m = a < b ? a : b;
    if (m == GCUT_INF) {
        g->inf_flow = 1;
        p->tr_cap = 0;
    } else {
        g->flow += m;
        p->tr_cap = a - b;
    }
    mark_changed(g, i);
}

static gcut_status check_tweights(gcut_graph *g, const char *what, size_t k, gcut_index i,
                                  double cs, double ct, int *all_int, double *abs_sum)
{
    char where[64];
    int bad = (i < 0 || i >= g->n_nodes) || cs != cs || ct != ct || cs == -GCUT_INF ||
              ct == -GCUT_INF || (!g->ever_solved && (cs < 0 || ct < 0));
    where[0] = '\0';
    if (bad) { /* the message is only formatted when needed */
        if (k == (size_t)-1) gcut__format(where, sizeof where, "node %ld", (long)i);
        else gcut__format(where, sizeof where, "entry %lu (node %ld)", (unsigned long)k, (long)i);
    }
    if (i < 0 || i >= g->n_nodes)
        return gcut__fail(g->errmsg, GCUT_ERANGE, "%s: node %ld not in [0,%ld)%s%s", what,
                          (long)i, (long)g->n_nodes, k == (size_t)-1 ? "" : " at ",
                          k == (size_t)-1 ? "" : where);
    if (cs != cs || ct != ct || cs == -GCUT_INF || ct == -GCUT_INF)
        return gcut__fail(g->errmsg, GCUT_EINVAL, "%s: %s: capacity %g is NaN or -inf", what,
                          where, (cs != cs || cs == -GCUT_INF) ? cs : ct);
    if (!g->ever_solved && (cs < 0 || ct < 0))
        return gcut__fail(g->errmsg, GCUT_EINVAL,
                          "%s: %s: negative capacity %g before the first maxflow", what, where,
                          cs < 0 ? cs : ct);
    if (*all_int && (!is_int(cs) || !is_int(ct))) *all_int = 0;
    if (*all_int) {
        *abs_sum += (cs == GCUT_INF ? 0 : fabs(cs)) + (ct == GCUT_INF ? 0 : fabs(ct));
        if (*abs_sum >= GCUT_EXACT_LIMIT) {
            if (k == (size_t)-1) gcut__format(where, sizeof where, "node %ld", (long)i);
            else gcut__format(where, sizeof where, "entry %lu (node %ld)", (unsigned long)k,
                              (long)i);
            return gcut__fail(g->errmsg, GCUT_EOVERFLOW,
                              "%s: %s: integer terminal capacities sum to %.17g >= 2^53: results "
                              "would not be exact",
                              what, where, *abs_sum);
        }
    }
    return GCUT_OK;
}

gcut_status gcut_graph_add_tweights(gcut_graph *g, gcut_index i, double cap_source,
                                    double cap_sink)
{
    gcut_status st;
    int all_int;
    double s;
    if (g == NULL) return GCUT_EINVAL;
    all_int = g->all_int;
    s = g->t_abs_sum;
    st = check_tweights(g, "add_tweights", (size_t)-1, i, cap_source, cap_sink, &all_int, &s);
    if (st != GCUT_OK) return st;
    g->all_int = all_int;
    g->t_abs_sum = s;
    apply_tweights(g, i, cap_source, cap_sink);
    return GCUT_OK;
}

gcut_status gcut_graph_add_tweights_bulk(gcut_graph *g, size_t n, const gcut_index *i,
                                         const double *cap_source, const double *cap_sink)
{
    gcut_status st;
    int all_int;
    double s;
    size_t k;
    if (g == NULL) return GCUT_EINVAL;
    if (n == 0) return GCUT_OK;
    if (i == NULL || cap_source == NULL || cap_sink == NULL)
        return gcut__fail(g->errmsg, GCUT_EINVAL, "add_tweights_bulk: NULL array (n = %lu)",
                          (unsigned long)n);
    all_int = g->all_int;
    s = g->t_abs_sum;
    for (k = 0; k < n; k++) {
        st = check_tweights(g, "add_tweights_bulk", k, i[k], cap_source[k], cap_sink[k],
                            &all_int, &s);
        if (st != GCUT_OK) return st;
    }
    g->all_int = all_int;
    g->t_abs_sum = s;
    for (k = 0; k < n; k++) apply_tweights(g, i[k], cap_source[k], cap_sink[k]);
    return GCUT_OK;
}

gcut_status gcut_graph_add_tweights_range(gcut_graph *g, gcut_index first, size_t n,
                                          const double *cap_source, const double *cap_sink)
{
    static const char what[] = "add_tweights_range";
    gcut_status st;
    int all_int, frac = 0, bad = 0;
    double s, sum = 0;
    size_t k;
    if (g == NULL) return GCUT_EINVAL;
    if (n == 0) return GCUT_OK;
    if (cap_source == NULL || cap_sink == NULL)
        return gcut__fail(g->errmsg, GCUT_EINVAL, "%s: NULL array (n = %lu)", what,
                          (unsigned long)n);
    if (first < 0 || first > g->n_nodes || n > (size_t)(g->n_nodes - first))
        return gcut__fail(g->errmsg, GCUT_ERANGE, "%s: nodes %ld .. %ld + %lu not in [0,%ld]",
                          what, (long)first, (long)first, (unsigned long)n, (long)g->n_nodes);
    all_int = g->all_int;
    s = g->t_abs_sum;
    /* branch-free scan; on anything unusual the per-entry check finds the culprit */
    for (k = 0; k < n; k++) {
        double cs = cap_source[k], ct = cap_sink[k];
        bad |= !(cs >= 0) | !(ct >= 0) | (cs == GCUT_INF) | (ct == GCUT_INF);
        frac |= maybe_frac(cs) | maybe_frac(ct);
        sum += cs + ct;
    }
    if (bad || (all_int && (frac || s + sum >= GCUT_EXACT_LIMIT))) {
        for (k = 0; k < n; k++) {
            st = check_tweights(g, what, k, first + (gcut_index)k, cap_source[k], cap_sink[k],
                                &all_int, &s);
            if (st != GCUT_OK) return st;
        }
    } else if (all_int) {
        s += sum;
    }
    g->all_int = all_int;
    g->t_abs_sum = s;
    if (!g->solved) {
        /* no trees to invalidate: the arithmetic of apply_tweights inline */
        gcut__node *p = &g->nodes[first];
        double flow = g->flow;
        for (k = 0; k < n; k++) {
            double r = p[k].tr_cap;
            double a = (r > 0 ? r : 0) + cap_source[k], b = (r < 0 ? -r : 0) + cap_sink[k];
            double m = a < b ? a : b;
            if (m == GCUT_INF) {
                g->inf_flow = 1;
                p[k].tr_cap = 0;
            } else {
                flow += m;
                p[k].tr_cap = a - b;
            }
        }
        g->flow = flow;
    } else {
        for (k = 0; k < n; k++)
            apply_tweights(g, first + (gcut_index)k, cap_source[k], cap_sink[k]);
    }
    return GCUT_OK;
}

/* ---- dynamic edge changes ---------------------------------------------------------------
 * New absolute capacities (cap, rev) for edge e = (i, j) with flow f:
 *   r(i->j) = cap - f, r(j->i) = rev + f.
 * If cap < f, the excess d = f - cap is pushed back (r(i->j) = 0,
 * r(j->i) = cap + rev); the cut identity then needs -d[i in S] + d[j in S],
 * i.e. the sink capacity of i lowered by d and that of j raised by d
 * (apply_tweights handles negative deltas).  Symmetrically if rev < -f. */
gcut_status gcut_graph_set_edge_capacity(gcut_graph *g, gcut_index edge, double cap, double rev)
{
    gcut_index fa, ra, i, j;
    double oc, orv, f, rf, rr, d = 0, s;
    int all_int, dir = 0;
    if (g == NULL) return GCUT_EINVAL;
    if (edge < 0 || edge >= g->n_edges)
        return gcut__fail(g->errmsg, GCUT_ERANGE, "set_edge_capacity: edge %ld not in [0,%ld)",
                          (long)edge, (long)g->n_edges);
    edge_arcs(g, edge, &fa, &ra);
    i = g->arcs[ra].head;
    j = g->arcs[fa].head;
    all_int = g->all_int;
    {
        gcut_status st = check_edge_args(g, "set_edge_capacity", (size_t)-1, i, j, cap, rev,
                                         &all_int);
        if (st != GCUT_OK) return st;
    }
    edge_state(g, edge, &oc, &orv, &f);
    if (oc == GCUT_INF && orv == GCUT_INF && (cap != GCUT_INF || rev != GCUT_INF) &&
        g->arcs[fa].r_cap == GCUT_INF && g->ever_solved)
        return gcut__fail(g->errmsg, GCUT_EUNSUPPORTED,
                          "set_edge_capacity: edge %ld is infinite in both directions; its flow "
                          "is not tracked, so it cannot be made finite after a maxflow (rebuild "
                          "the graph)",
                          (long)edge);
    rf = (cap == GCUT_INF) ? GCUT_INF : cap - f;
    rr = (rev == GCUT_INF) ? GCUT_INF : rev + f;
    if (rf < 0) { d = -rf; dir = 1; }
    else if (rr < 0) { d = -rr; dir = -1; }
    s = g->t_abs_sum;
    if (all_int && dir != 0) {
        s += 2 * d;
        if (s >= GCUT_EXACT_LIMIT)
            return gcut__fail(g->errmsg, GCUT_EOVERFLOW,
                              "set_edge_capacity: edge %ld: terminal sums reach 2^53: results "
                              "would not be exact",
                              (long)edge);
    }
    g->all_int = all_int;
    g->t_abs_sum = s;
    if (dir == 1) {
        rf = 0;
        rr = (rev == GCUT_INF) ? GCUT_INF : rev + cap;
        apply_tweights(g, i, 0, -d);
        apply_tweights(g, j, 0, d);
    } else if (dir == -1) {
        rr = 0;
        rf = (cap == GCUT_INF) ? GCUT_INF : cap + rev;
        apply_tweights(g, j, 0, -d);
        apply_tweights(g, i, 0, d);
    }
    g->arcs[fa].r_cap = rf;
    g->arcs[ra].r_cap = rr;
    g->ecap[edge] = (cap == GCUT_INF) ? rev : cap;
    mark_changed(g, i);
    mark_changed(g, j);
    return GCUT_OK;
}

/* ---- solve ---------------------------------------------------------------------------------- */

/* The serial solve of the core: BK (maxflow_bk.c) or the second algorithm
 * (maxflow_alt.c), chosen by GCUT_OPT_ALGORITHM; GCUT_ALGO_AUTO asks
 * gcut__maxflow_choose, which looks at the graph's shape. */
gcut_status gcut__graph_maxflow_serial(gcut_graph *g, int flags, double *flow)
{
    gcut_status st;
    int algorithm;
    if (g == NULL) return GCUT_EINVAL;
    if (flags & ~GCUT_REUSE_TREES)
        return gcut__fail(g->errmsg, GCUT_EINVAL, "maxflow: unknown flags %u",
                          (unsigned)flags);
    if (g->inf_flow)
        return gcut__fail(g->errmsg, GCUT_EINFINITE,
                          "maxflow: a node has infinite source and sink capacity");
    algorithm = g->algorithm;
    if (algorithm == GCUT_ALGO_AUTO) algorithm = gcut__maxflow_choose(g, flags);
    g->pre_flow = 0;
#ifdef GCUT_ARCS_CSR
    st = gcut__graph_finalize(g);
#else
    /* both algorithms run on either form (maxflow_eibfs.c works on the runtime
       CSR form in place, else on a copy): no conversion here */
    st = GCUT_OK;
#endif
    if (st != GCUT_OK) return st;
    st = gcut__graph_solver_buffers(g);
    if (st != GCUT_OK) return st;
    if (algorithm == GCUT_ALGO_EIBFS) {
        st = gcut__maxflow_alt(g, flags, flow);
        /* AUTO's choice must not make a solve fail that BK can do: EIBFS needs
           memory of its own, and a failed solve leaves the graph as it was */
        if ((st == GCUT_ENOMEM || st == GCUT_ELIMIT) && g->algorithm == GCUT_ALGO_AUTO)
            st = gcut__maxflow_bk(g, flags, flow);
    } else {
        /* a fresh BK solve may start from the chain pre-flow (maxflow_preflow.c) */
        if (g->preflow != GCUT_PREFLOW_NONE && !((flags & GCUT_REUSE_TREES) && g->solved))
            gcut__preflow_chains(g, g->preflow == GCUT_PREFLOW_CHAINS);
        st = gcut__maxflow_bk(g, flags, flow);
    }
    if (st == GCUT_OK) g->errmsg[0] = '\0';
    return st;
}

/* With the optional module (libgc/opt, -DGCUT_HAVE_OPT in the library build),
 * GCUT_OPT_ORDER / GCUT_OPT_THREADS act here too; the strict core build
 * (make check-c89) has no such hook. */
gcut_status gcut_graph_maxflow(gcut_graph *g, int flags, double *flow)
{
    gcut_status st;
    if (g == NULL) return GCUT_EINVAL;
#ifdef GCUT_HAVE_OPT
    /* libgc/opt walks either arc form (no conversion back to the linked form) */
    if (gcut__opt_wants(g, flags)) st = gcut__opt_maxflow(g, flags, flow);
    else
#endif
        st = gcut__graph_maxflow_serial(g, flags, flow);
    return gcut__graph_solved_as(g, st);
}

/* Every public maxflow entry ends here.  An infinite path may be found in the
 * middle of a solve: the flow pushed so far is kept (a valid flow), but the search
 * trees are no cut, so segments are refused until a maxflow succeeds.  Other
 * failures leave the graph, and its last cut, as they were. */
gcut_status gcut__graph_solved_as(gcut_graph *g, gcut_status st)
{
    if (g == NULL) return st;
    if (st == GCUT_OK) g->cut_stale = 0;
    else if (st == GCUT_EINFINITE) {
        /* flow may have been pushed before the path was found: from now on the
         * graph is in the state of a solved one for capacity changes (negative
         * t-link deltas, the guard on edges infinite both ways) */
        g->cut_stale = 1;
        g->ever_solved = 1;
    }
    if (st == GCUT_OK && !(g->flow - g->flow == 0)) /* +-inf or NaN from finite capacities */
        return gcut__fail(g->errmsg, GCUT_EOVERFLOW,
                          "maxflow: the flow value %g left the range of doubles (finite "
                          "capacities near 1.8e308 summed past it); the cut is still valid",
                          g->flow);
    /* integer capacities: the finite terminal capacities bound the flow (checked
     * as they are added) unless both terminals have infinite t-links; then only
     * the flow itself tells whether every partial sum stayed below 2^53 */
    if (st == GCUT_OK && g->all_int && fabs(g->flow) >= GCUT_EXACT_LIMIT)
        return gcut__fail(g->errmsg, GCUT_EOVERFLOW,
                          "maxflow: integer capacities, but the flow %.17g reached 2^53: it may "
                          "not be exact (infinite t-links on both sides leave it unbounded by the "
                          "terminal capacities)", g->flow);
    return st;
}

/* ---- results ------------------------------------------------------------------------------- */

int gcut_graph_segment(const gcut_graph *g, gcut_index i)
{
    const gcut__node *p;
    if (g == NULL || i < 0 || i >= g->n_nodes || !g->ever_solved || g->cut_stale) return -1;
    p = &g->nodes[i];
    return (p->parent != NONE && p->is_sink) ? GCUT_SINK : GCUT_SOURCE;
}

gcut_status gcut_graph_get_segments(const gcut_graph *g, unsigned char *out, size_t n)
{
    gcut_index i;
    gcut_graph *gm = (gcut_graph *)g;
    if (g == NULL) return GCUT_EINVAL;
    if (out == NULL && n != 0)
        return gcut__fail(gm->errmsg, GCUT_EINVAL, "get_segments: NULL output");
    if (n != (size_t)g->n_nodes)
        return gcut__fail(gm->errmsg, GCUT_EINVAL, "get_segments: n = %lu but the graph has %ld nodes",
                          (unsigned long)n, (long)g->n_nodes);
    if (g->cut_stale)
        return gcut__fail(gm->errmsg, GCUT_EMISUSE,
                          "get_segments: the last maxflow failed (infinite path): no cut until "
                          "a maxflow succeeds");
    if (!g->ever_solved)
        return gcut__fail(gm->errmsg, GCUT_EMISUSE, "get_segments: no maxflow has run");
    for (i = 0; i < g->n_nodes; i++) {
        const gcut__node *p = &g->nodes[i];
        out[i] = (unsigned char)((p->parent != NONE && p->is_sink) ? GCUT_SINK : GCUT_SOURCE);
    }
    return GCUT_OK;
}

gcut_status gcut_graph_edge_flow(const gcut_graph *g, gcut_index edge, double *flow,
                                 double *residual_fwd, double *residual_rev)
{
    gcut_index fa, ra;
    if (g == NULL) return GCUT_EINVAL;
    if (edge < 0 || edge >= g->n_edges)
        return gcut__fail(((gcut_graph *)g)->errmsg, GCUT_ERANGE,
                          "edge_flow: edge %ld not in [0,%ld)", (long)edge, (long)g->n_edges);
    edge_arcs(g, edge, &fa, &ra);
    edge_state(g, edge, NULL, NULL, flow);
    if (residual_fwd) *residual_fwd = g->arcs[fa].r_cap;
    if (residual_rev) *residual_rev = g->arcs[ra].r_cap;
    return GCUT_OK;
}

gcut_status gcut_graph_get_edge_flows(const gcut_graph *g, gcut_index first, size_t n, double *flow)
{
    size_t k;
    if (g == NULL) return GCUT_EINVAL;
    if (flow == NULL && n != 0)
        return gcut__fail(((gcut_graph *)g)->errmsg, GCUT_EINVAL, "get_edge_flows: NULL output");
    if (first < 0 || first > g->n_edges || n > (size_t)(g->n_edges - first))
        return gcut__fail(((gcut_graph *)g)->errmsg, GCUT_ERANGE,
                          "get_edge_flows: edges %ld + %lu not in [0,%ld]", (long)first,
                          (unsigned long)n, (long)g->n_edges);
    for (k = 0; k < n; k++) edge_state(g, first + (gcut_index)k, NULL, NULL, &flow[k]);
    return GCUT_OK;
}

double gcut_graph_flow(const gcut_graph *g) { return g == NULL ? 0 : g->flow; }

/* ---- memory --------------------------------------------------------------------------------- */

size_t gcut_graph_memory_used(const gcut_graph *g)
{
    if (g == NULL) return 0;
    return g->mem.live + sizeof(gcut_graph);
}

/* Peak bytes of a graph built with exact hints and solved once:
 *   sizeof(gcut_graph)
 *   + (nodes + 1) * sizeof(node)        nodes (+ sentinel)
 *   + nodes * sizeof(gcut_index)        orphan buffer of the solver
 *   + 2 * edges * sizeof(arc)           arcs
 *   + edges * sizeof(double)            caller capacity per edge (for flows and
 *                                       set_edge_capacity)
 * With 32-bit ids: 36 bytes per node and 40 per edge (20 per arc); with
 * GCUT_INDEX64: 56 per node and 56 per edge.  (-DGCUT_ARCS_CSR builds add the
 * edge -> arc map, edges * sizeof(gcut_index), and a second arc array while the
 * first solve sorts the arcs.  So does a graph put into the runtime CSR form
 * (graphs read by the DIMACS reader): 44 bytes per edge, 22 per arc, with the
 * second arc array only while the reader converts.) */
gcut_status gcut_graph_estimate_bytes(double nodes, double edges, double *bytes)
{
    if (bytes == NULL) return GCUT_EINVAL;
    if (!(nodes >= 0) || !(edges >= 0) || nodes == GCUT_INF || edges == GCUT_INF) return GCUT_EINVAL;
    *bytes = (double)sizeof(gcut_graph) + (nodes + 1) * (double)sizeof(gcut__node) +
             nodes * (double)sizeof(gcut_index) + 2 * edges * (double)sizeof(gcut__arc) +
             edges * (double)sizeof(double);
#ifdef GCUT_ARCS_CSR
    *bytes += edges * (double)sizeof(gcut_index) + 2 * edges * (double)sizeof(gcut__arc);
#endif
    return GCUT_OK;
}

/* Sister of arc a in either form of the graph. */
#ifndef GCUT_ARCS_CSR
#define SISTER_OF(g, a) ((g)->rt_csr ? (g)->arcs[a].aux : GCUT__SISTER((g)->arcs, a))
#else
#define SISTER_OF(g, a) GCUT__SISTER((g)->arcs, a)
#endif

/* ---- consistency check (tests) --------------------------------------------------------------- */

int gcut__graph_check(gcut_graph *g)
{
    gcut_index n = g->n_nodes, m = 2 * g->n_edges, i, a, k, steps;
    gcut__node *nodes = g->nodes;
    gcut__arc *arcs = g->arcs;
    for (a = 0; a < m; a++) {
        if (arcs[a].head < 0 || arcs[a].head >= n) {
            gcut__fail(g->errmsg, GCUT_EINVAL, "check: arc %ld head %ld out of range", (long)a,
                       (long)arcs[a].head);
            return -1;
        }
        if (!(arcs[a].r_cap >= 0)) {
            gcut__fail(g->errmsg, GCUT_EINVAL, "check: arc %ld residual %g", (long)a, arcs[a].r_cap);
            return -1;
        }
    }
    if (g->csr || g->rt_csr) {
        if (nodes[0].first != 0 || nodes[n].first != m) {
            gcut__fail(g->errmsg, GCUT_EINVAL, "check: CSR bounds");
            return -1;
        }
        for (i = 0; i < n; i++) {
            if (nodes[i].first > nodes[i + 1].first) {
                gcut__fail(g->errmsg, GCUT_EINVAL, "check: CSR order at node %ld", (long)i);
                return -1;
            }
            for (a = nodes[i].first; a < nodes[i + 1].first; a++) {
                gcut_index s = arcs[a].aux;
                if (s < 0 || s >= m || arcs[s].aux != a || arcs[s].head != i) {
                    gcut__fail(g->errmsg, GCUT_EINVAL, "check: sister of arc %ld", (long)a);
                    return -1;
                }
            }
        }
    }
#ifndef GCUT_ARCS_CSR
    if (!g->rt_csr) {
        gcut_index total = 0;
        for (i = 0; i < n; i++)
            for (a = nodes[i].first; a != NONE && total <= m; a = arcs[a].aux, total++)
                if (a < 0 || a >= m || arcs[a ^ 1].head != i) {
                    gcut__fail(g->errmsg, GCUT_EINVAL, "check: arc list of node %ld", (long)i);
                    return -1;
                }
        if (total != m) {
            gcut__fail(g->errmsg, GCUT_EINVAL, "check: arc lists hold %ld of %ld arcs", (long)total,
                       (long)m);
            return -1;
        }
    }
#endif
    if (g->solved) {
        for (i = 0; i < n; i++) {
            gcut_index pa = nodes[i].parent;
            if (pa == GCUT__ORPHAN) {
                gcut__fail(g->errmsg, GCUT_EINVAL, "check: orphan %ld after solve", (long)i);
                return -1;
            }
            if (pa >= 0) {
                gcut_index h = arcs[pa].head;
                double cap;
                if (arcs[SISTER_OF(g, pa)].head != i) {
                    gcut__fail(g->errmsg, GCUT_EINVAL, "check: parent arc of %ld not its own",
                               (long)i);
                    return -1;
                }
                if (nodes[h].parent == NONE || nodes[h].is_sink != nodes[i].is_sink) {
                    gcut__fail(g->errmsg, GCUT_EINVAL, "check: parent of %ld in another tree",
                               (long)i);
                    return -1;
                }
                cap = nodes[i].is_sink ? arcs[pa].r_cap : arcs[SISTER_OF(g, pa)].r_cap;
                if (!(cap > 0)) {
                    gcut__fail(g->errmsg, GCUT_EINVAL, "check: saturated parent link at %ld",
                               (long)i);
                    return -1;
                }
            } else if (pa == GCUT__TERMINAL) {
                if (nodes[i].is_sink ? !(nodes[i].tr_cap < 0) : !(nodes[i].tr_cap > 0)) {
                    gcut__fail(g->errmsg, GCUT_EINVAL, "check: saturated t-link at %ld", (long)i);
                    return -1;
                }
            }
            /* no cycles: the path to the root is at most n long */
            for (k = i, steps = 0; nodes[k].parent >= 0 && steps <= n; steps++)
                k = arcs[nodes[k].parent].head;
            if (steps > n) {
                gcut__fail(g->errmsg, GCUT_EINVAL, "check: cycle through %ld", (long)i);
                return -1;
            }
        }
    }
    return 0;
}
