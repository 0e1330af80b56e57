/*
 * order.c -- node renumbering for memory locality before a max-flow solve.
 *
 *   GCUT_ORDER_BFS    Cuthill-McKee-like breadth-first order from a pseudo-peripheral
 *                     node (one extra BFS sweep per component), O(n + m), no package;
 *   GCUT_ORDER_AMD    SuiteSparse AMD (approximate minimum degree) on the adjacency pattern;
 *   GCUT_ORDER_METIS  CHOLMOD's METIS nested dissection (cholmod_metis);
 *   GCUT_ORDER_AUTO   BFS if the graph has >= 5 arcs per node and sampled arc spans
 *                     show no locality, else none.
 *
 * The graph (either arc form) is copied in the new order into a node-contiguous shadow
 * graph, solved by the BK core's CSR code, and flows, trees and segments are written
 * back, so that g ends exactly as a serial solve leaves it (segments, edge flows,
 * GCUT_REUSE_TREES re-solves), in its own arc form.
 */
#define _POSIX_C_SOURCE 200112L
#include <string.h>
#include "opt_internal.h"
#ifdef GCUT_OPT_TIMING
#include <stdio.h>
#define TPRINT(what) fprintf(stderr, "ordered: %s %.3f\n", what, gcut__opt_now() - t0)
#else
#define TPRINT(what) ((void)0)
#endif

#if defined(GCUT_HAVE_SUITESPARSE) && !defined(GCUT_INDEX64)
#include <suitesparse/amd.h>
#include <suitesparse/cholmod.h>
#endif

/* ---- AUTO: do node ids have locality? ---------------------------------------------- */

int gcut__order_auto_wants(const gcut_graph *g)
{
    gcut_index n = g->n_nodes, m = 2 * g->n_edges, k, a, samples = 4096, big = 0, tot = 0;
    unsigned long x = 12345UL;
    if (n < 65536 || m == 0) return 0; /* fits the caches anyway */
    /* Sparse graphs (< 5 arcs per node: 2-D N4 grids) gain less from the ordered solve
       than the copy costs (a node record and a block per node, read and written back):
       docs/benchmarks.md, shuffled seg2d_n4 0.8-0.9x, 3-D N6 (6 arcs per node) 1.7x. */
    if ((double)m < 5.0 * (double)n) return 0;
    for (k = 0; k < samples; k++) {
        gcut_index d;
        x = x * 1103515245UL + 12345UL;
        a = (gcut_index)((x >> 8) % (unsigned long)m);
        d = g->arcs[a].head - GCUT__OPT_TAIL(g, a);
        if (d < 0) d = -d;
        /* a span beyond n/16 (and beyond 64K nodes = 2 MB of node records) misses the caches */
        if (d > n / 16 && d > 65536) big++;
        tot++;
    }
    return big * 2 > tot; /* most arcs jump far: ids carry no locality */
}

/* ---- BFS (Cuthill-McKee-like) -------------------------------------------------------- */

/* One breadth-first sweep per connected component, started at the component's first
 * node in id order.  (A pseudo-peripheral start -- one more sweep -- gave the same
 * solve times on the benchmark graphs and doubled the cost, which is all memory
 * latency on a shuffled graph.)  Byte marks keep the visited set cache-resident. */
static gcut_status order_bfs(gcut_graph *g, gcut_index *perm)
{
    gcut_index n = g->n_nodes, i, k, tail = 0, head = 0, a, a_end, j;
    gcut_index *q = NULL;
    unsigned char *mark = NULL;
    gcut_status st;
    st = gcut__opt_alloc(g, (void **)&q, (size_t)n, sizeof(gcut_index), "order");
    if (st != GCUT_OK) return st;
    st = gcut__opt_alloc(g, (void **)&mark, (size_t)n, 1, "order");
    if (st != GCUT_OK) {
        gcut__opt_free(g, q, (size_t)n, sizeof(gcut_index));
        return st;
    }
    memset(mark, 0, (size_t)n);
    for (i = 0; i < n; i++) {
        if (mark[i]) continue;
        mark[i] = 1;
        q[tail++] = i;
        while (head < tail) {
            gcut_index u = q[head++];
            GCUT__FOR_ARCS(g, u, a, a_end) {
                j = g->arcs[a].head;
                if (!mark[j]) {
                    mark[j] = 1;
                    q[tail++] = j;
                }
            }
        }
    }
    for (k = 0; k < n; k++) perm[q[k]] = k;
    gcut__opt_free(g, mark, (size_t)n, 1);
    gcut__opt_free(g, q, (size_t)n, sizeof(gcut_index));
    return GCUT_OK;
}

/* ---- SuiteSparse ------------------------------------------------------------------------ */

double gcut__order_ss_bytes(int order, double n, double m)
{
    const double I = (double)sizeof(int);
    if (order == GCUT_ORDER_AMD)   /* Ap, Ai, P here; amd_order's workspace */
        return (2 * n + 1 + m) * I + (2.6 * m + 9 * n + 1024) * I;
    if (order == GCUT_ORDER_METIS) /* P here; the CHOLMOD pattern (upper half); METIS */
        return n * I + (n + 1 + m / 2) * I + (2 * m + 10 * n + 64) * I;
    return 0;
}

#if defined(GCUT_HAVE_SUITESPARSE) && !defined(GCUT_INDEX64)
/* SuiteSparse allocates its workspace with its own malloc, unseen by the graph's
 * counting allocator: the estimate is checked against the memory limit first, so a
 * limit still holds (GCUT_ELIMIT rather than an unaccounted peak). */
static gcut_status ss_fits(gcut_graph *g, int order, const char *what)
{
    double need = gcut__order_ss_bytes(order, (double)g->n_nodes, 2.0 * (double)g->n_edges);
    if (g->mem.limit > 0 && (double)g->mem.live + need > (double)g->mem.limit)
        return gcut__fail(g->errmsg, GCUT_ELIMIT,
                          "%s: the ordering needs about %.15g bytes (SuiteSparse's workspace "
                          "included) on top of the %.15g in use: over the memory limit of "
                          "%.15g bytes", what, need, (double)g->mem.live, (double)g->mem.limit);
    return GCUT_OK;
}

/* Column pointers = CSR firsts, row indices = heads (the pattern is symmetric: every
 * arc has its sister).  AMD accepts duplicates (multi-edges). */
static gcut_status order_amd(gcut_graph *g, gcut_index *perm)
{
    gcut_index n = g->n_nodes, i, k;
    int *Ap = NULL, *Ai = NULL, *P = NULL, r;
    gcut_index m = 2 * g->n_edges;
    double control[AMD_CONTROL], info[AMD_INFO];
    gcut_status st = ss_fits(g, GCUT_ORDER_AMD, "order amd");
    if (st != GCUT_OK) return st;
    st = gcut__opt_alloc(g, (void **)&Ap, (size_t)n + 1, sizeof(int), "order amd");
    if (st != GCUT_OK) return st;
    st = gcut__opt_alloc(g, (void **)&Ai, (size_t)m, sizeof(int), "order amd");
    if (st != GCUT_OK) goto done;
    st = gcut__opt_alloc(g, (void **)&P, (size_t)n, sizeof(int), "order amd");
    if (st != GCUT_OK) goto done;
    k = 0;
    for (i = 0; i < n; i++) {
        gcut_index a, a_end;
        Ap[i] = (int)k;
        GCUT__FOR_ARCS(g, i, a, a_end) Ai[k++] = (int)g->arcs[a].head;
    }
    Ap[n] = (int)k;
    amd_defaults(control);
    r = amd_order(n, Ap, Ai, P, control, info);
    if (r != AMD_OK && r != AMD_OK_BUT_JUMBLED) {
        st = gcut__fail(g->errmsg, r == AMD_OUT_OF_MEMORY ? GCUT_ENOMEM : GCUT_EINVAL,
                        "order amd: amd_order failed (status %d)", r);
        goto done;
    }
    for (k = 0; k < n; k++) perm[P[k]] = k;
done:
    gcut__opt_free(g, P, (size_t)n, sizeof(int));
    gcut__opt_free(g, Ai, (size_t)m, sizeof(int));
    gcut__opt_free(g, Ap, (size_t)n + 1, sizeof(int));
    return st;
}

static gcut_status order_metis(gcut_graph *g, gcut_index *perm)
{
    cholmod_common c;
    cholmod_sparse *A;
    gcut_index n = g->n_nodes, i, k, m = 2 * g->n_edges;
    int *P = NULL, *Ap, *Ai, ok;
    gcut_status st = ss_fits(g, GCUT_ORDER_METIS, "order metis");
    if (st != GCUT_OK) return st;
    cholmod_start(&c);
    c.print = 0;
    A = cholmod_allocate_sparse((size_t)n, (size_t)n, (size_t)(m > 0 ? m : 1), 1, 1, 1,
                                CHOLMOD_PATTERN, &c);
    if (A == NULL) {
        cholmod_finish(&c);
        return gcut__fail(g->errmsg, GCUT_ENOMEM, "order metis: cholmod_allocate_sparse failed");
    }
    Ap = (int *)A->p;
    Ai = (int *)A->i;
    st = gcut__opt_alloc(g, (void **)&P, (size_t)n, sizeof(int), "order metis");
    if (st == GCUT_OK) {
        /* upper part only (stype = 1), without duplicates (multi-edges): METIS needs a
           simple graph.  P serves as the "last column that saw row j" marker. */
        for (i = 0; i < n; i++) P[i] = -1;
        k = 0;
        for (i = 0; i < n; i++) {
            gcut_index a, a_end, j;
            Ap[i] = (int)k;
            GCUT__FOR_ARCS(g, i, a, a_end) {
                j = g->arcs[a].head;
                if (j < i && P[j] != (int)i) {
                    P[j] = (int)i;
                    Ai[k++] = (int)j;
                }
            }
        }
        Ap[n] = (int)k;
        A->sorted = 0;
        A->packed = 1;
        ok = cholmod_metis(A, NULL, 0, 0, P, &c);
        if (!ok) {
            st = gcut__fail(g->errmsg, c.status == CHOLMOD_OUT_OF_MEMORY ? GCUT_ENOMEM : GCUT_EINVAL,
                            "order metis: cholmod_metis failed (status %d)", c.status);
        } else {
            for (k = 0; k < n; k++) perm[P[k]] = k;
        }
        gcut__opt_free(g, P, (size_t)n, sizeof(int));
    }
    cholmod_free_sparse(&A, &c);
    cholmod_finish(&c);
    return st;
}
#endif

gcut_status gcut__order_compute(gcut_graph *g, int order, gcut_index *perm, int *used)
{
    gcut_index i;
    *used = order;
    switch (order) {
    case GCUT_ORDER_AUTO:
        if (gcut__order_auto_wants(g)) {
            *used = GCUT_ORDER_BFS;
            return order_bfs(g, perm);
        }
        *used = GCUT_ORDER_NONE;
        /* fall through */
    case GCUT_ORDER_NONE:
        for (i = 0; i < g->n_nodes; i++) perm[i] = i;
        return GCUT_OK;
    case GCUT_ORDER_BFS:
        return order_bfs(g, perm);
#if defined(GCUT_HAVE_SUITESPARSE) && !defined(GCUT_INDEX64)
    case GCUT_ORDER_AMD:
        return order_amd(g, perm);
    case GCUT_ORDER_METIS:
        return order_metis(g, perm);
#else
    case GCUT_ORDER_AMD:
    case GCUT_ORDER_METIS:
        return gcut__fail(g->errmsg, GCUT_EUNSUPPORTED,
                          "order: %s needs SuiteSparse, which this libgcut was built without",
                          order == GCUT_ORDER_AMD ? "AMD" : "METIS");
#endif
    default:
        return gcut__fail(g->errmsg, GCUT_EINVAL, "order: unknown ordering %d", order);
    }
}

gcut_status gcut_graph_compute_order(gcut_graph *g, int order, gcut_index *perm, size_t n)
{
    gcut_status st;
    int used;
    if (g == NULL) return GCUT_EINVAL;
    if (n == 0 && g->n_nodes == 0) { /* nothing to order (perm may be NULL) */
        if (order < GCUT_ORDER_NONE || order > GCUT_ORDER_METIS)
            return gcut__fail(g->errmsg, GCUT_EINVAL, "order: unknown ordering %d", order);
        return GCUT_OK;
    }
    if (perm == NULL || n != (size_t)g->n_nodes)
        return gcut__fail(g->errmsg, GCUT_EINVAL, "compute_order: perm must have %ld entries",
                          (long)g->n_nodes);
    st = gcut__opt_walkable(g);
    if (st != GCUT_OK) return st;
    return gcut__order_compute(g, order, perm, &used);
}

/* ---- the permuted copy ---------------------------------------------------------------------
 *
 * The copy is always node-contiguous (CSR, solved by BK's CSR code): new node k's arcs
 * are those of old node inv[k], in the same order.
 *
 * CSR g (the DIMACS reader's runtime CSR form): new node k's block is old node inv[k]'s
 * block shifted by dl[k] (new position = old position + dl[k]), so the sister of a
 * copied arc is the old sister shifted by dl[new id of its tail], and nothing maps
 * arcs: the write-back copies each node's block back in place.  With BFS the copy is
 * fused with the search: nodes are scanned in new-id order, so every block's start is
 * known when it is scanned; an arc whose head was scanned before sets both its own and
 * its sister's aux (the sister's block is already written), the others wait for
 * their head's scan.  Each arc is read once, while its node's block is in cache.
 *
 * Linked g (graphs built through the API): amap[x] = old arc of copy arc x, pos the
 * inverse; the sisters are linked in a second pass. */

typedef struct ord {
    gcut_index *perm, *inv, *dl, *amap, *pos;
    gcut_index n, m;
} ord;

/* CSR g, BFS order fused with the copy (same permutation as order_bfs). */
static void fill_csr_bfs(const gcut_graph *g, gcut__shadow *sh, ord *o)
{
    gcut_index n = o->n, i, tail = 0, head = 0, cum = 0;
    gcut_index *perm = o->perm, *inv = o->inv, *dl = o->dl;
    const gcut__node *on = g->nodes;
    const gcut__arc *oa = g->arcs;
    gcut__node *nn = sh->g.nodes;
    gcut__arc *na = sh->g.arcs;
    for (i = 0; i < n; i++) perm[i] = -1;
    for (i = 0; i < n; i++) {
        if (perm[i] >= 0) continue;
        perm[i] = tail;
        inv[tail++] = i;
        while (head < tail) {
            gcut_index u = inv[head], pu = head, b, b0, b1, d;
#if defined(__GNUC__)
            /* the queue is known ahead: fetch node records, then blocks, early */
            if (head + 16 < tail) __builtin_prefetch(&on[inv[head + 16]]);
            if (head + 8 < tail) __builtin_prefetch(&oa[on[inv[head + 8]].first]);
            if (head + 4 < tail) {
                /* and the new ids of the heads (the one random read per arc) */
                gcut_index v = inv[head + 4], c, c1 = on[v + 1].first;
                for (c = on[v].first; c < c1; c++) __builtin_prefetch(&perm[oa[c].head]);
            }
#endif
            head++;
            b0 = on[u].first;
            b1 = on[u + 1].first;
            d = cum - b0;
            dl[pu] = d;
            gcut__node_init(&nn[pu], on[u].tr_cap, cum);
            cum += b1 - b0;
            for (b = b0; b < b1; b++) {
                gcut_index j = oa[b].head, pj = perm[j], x = b + d;
                if (pj < 0) {
                    pj = tail;
                    perm[j] = tail;
                    inv[tail++] = j;
                }
                na[x].head = pj;
                na[x].r_cap = oa[b].r_cap;
                if (pj <= pu) {
                    /* the sister's block is placed (pj == pu: a loop, same block) */
                    gcut_index y = oa[b].aux + dl[pj];
                    na[x].aux = y;
                    na[y].aux = x;
                }
            }
        }
    }
    nn[n].first = cum;
}

/* CSR g, any permutation. */
static void fill_csr_perm(const gcut_graph *g, gcut__shadow *sh, ord *o)
{
    gcut_index n = o->n, k, cum = 0;
    const gcut_index *perm = o->perm, *inv = o->inv;
    gcut_index *dl = o->dl;
    const gcut__node *on = g->nodes;
    const gcut__arc *oa = g->arcs;
    gcut__node *nn = sh->g.nodes;
    gcut__arc *na = sh->g.arcs;
    for (k = 0; k < n; k++) {
        gcut_index u = inv[k];
        dl[k] = cum - on[u].first;
        gcut__node_init(&nn[k], on[u].tr_cap, cum);
        cum += on[u + 1].first - on[u].first;
    }
    nn[n].first = cum;
    for (k = 0; k < n; k++) {
        gcut_index u = inv[k], b, b1 = on[u + 1].first, d = dl[k];
        for (b = on[u].first; b < b1; b++) {
            gcut_index x = b + d, pj = perm[oa[b].head];
            na[x].head = pj;
            na[x].r_cap = oa[b].r_cap;
            na[x].aux = oa[b].aux + dl[pj];
        }
    }
}

#ifndef GCUT_ARCS_CSR
/* Linked g, any permutation. */
static void fill_linked(const gcut_graph *g, gcut__shadow *sh, ord *o)
{
    gcut_index n = o->n, k, cum = 0, a, x;
    const gcut_index *perm = o->perm, *inv = o->inv;
    gcut_index *amap = o->amap, *pos = o->pos;
    const gcut__node *on = g->nodes;
    const gcut__arc *oa = g->arcs;
    gcut__node *nn = sh->g.nodes;
    gcut__arc *na = sh->g.arcs;
    for (k = 0; k < n; k++) {
        gcut_index u = inv[k];
        gcut__node_init(&nn[k], on[u].tr_cap, cum);
        for (a = on[u].first; a != GCUT__NONE; a = oa[a].aux) {
            na[cum].head = perm[oa[a].head];
            na[cum].r_cap = oa[a].r_cap;
            amap[cum] = a;
            pos[a] = cum++;
        }
    }
    nn[n].first = cum;
    for (x = 0; x < cum; x++) na[x].aux = pos[amap[x] ^ 1];
}
#endif

/* Residuals, terminal residuals and trees back into g (as a serial solve leaves them). */
static void write_back(gcut_graph *g, const gcut__shadow *sh, const ord *o)
{
    const gcut__node *nn = sh->g.nodes;
    const gcut__arc *na = sh->g.arcs;
    gcut__node *on = g->nodes;
    gcut__arc *oa = g->arcs;
    const gcut_index *inv = o->inv;
    gcut_index n = o->n, k, x;
    for (k = 0; k < n; k++) {
        const gcut__node *q = &nn[k];
        gcut__node *p = &on[inv[k]];
        gcut_index pa = q->parent;
#if defined(__GNUC__)
        if (k + 8 < n) {
            __builtin_prefetch(&on[inv[k + 8]], 1);
            if (o->amap == NULL) __builtin_prefetch(&oa[nn[k + 8].first - o->dl[k + 8]], 1);
        }
#endif
        if (o->amap == NULL) {
            gcut_index d = o->dl[k], x1 = nn[k + 1].first;
            if (pa >= 0) pa -= d;
            for (x = q->first; x < x1; x++) oa[x - d].r_cap = na[x].r_cap;
        } else if (pa >= 0) {
            pa = o->amap[pa];
        }
        p->tr_cap = q->tr_cap;
        p->parent = pa;
        p->is_sink = q->is_sink;
        p->dist = q->dist;
        p->ts = q->ts;
        p->next = GCUT__NONE;
        p->changed = 0;
    }
    if (o->amap != NULL)
        for (x = 0; x < o->m; x++) oa[o->amap[x]].r_cap = na[x].r_cap;
}

/* ---- ordered solve ------------------------------------------------------------------------ */

static gcut_status ordered_solve(gcut_graph *g, int order, double *flow, double *order_seconds);

gcut_status gcut_graph_maxflow_ordered(gcut_graph *g, int order, double *flow,
                                       double *order_seconds)
{
    return gcut__graph_solved_as(g, ordered_solve(g, order, flow, order_seconds));
}

static gcut_status ordered_solve(gcut_graph *g, int order, double *flow, double *order_seconds)
{
    gcut_index n, m, i;
    ord o;
    gcut__shadow sh;
    gcut_status st;
    double t0 = gcut__opt_now(), t_solve0, t_solve = 0, f = 0;
    int used = order, csr, bfs;

    if (order_seconds != NULL) *order_seconds = 0;
    if (g == NULL) return GCUT_EINVAL;
    if (order == GCUT_ORDER_NONE) return gcut__graph_maxflow_serial(g, 0, flow);
    if (g->inf_flow)
        return gcut__fail(g->errmsg, GCUT_EINFINITE,
                          "maxflow: a node has infinite source and sink capacity");
    st = gcut__opt_walkable(g);
    if (st != GCUT_OK) return st;
    st = gcut__graph_solver_buffers(g);
    if (st != GCUT_OK) return st;
    n = g->n_nodes;
    m = 2 * g->n_edges;
    csr = GCUT__OPT_CSR(g) != 0;
    memset(&sh, 0, sizeof sh);
    memset(&o, 0, sizeof o);
    o.n = n;
    o.m = m;
    if (order == GCUT_ORDER_AUTO) used = gcut__order_auto_wants(g) ? GCUT_ORDER_BFS : GCUT_ORDER_NONE;
    if (used == GCUT_ORDER_NONE) {
        if (order_seconds != NULL) *order_seconds = gcut__opt_now() - t0;
        return gcut__graph_maxflow_serial(g, 0, flow);
    }
    bfs = csr && used == GCUT_ORDER_BFS;
    st = gcut__opt_alloc(g, (void **)&o.perm, (size_t)n, sizeof(gcut_index), "order");
    if (st != GCUT_OK) return st;
    if (!bfs) {
        st = gcut__order_compute(g, used, o.perm, &used);
        TPRINT("permutation");
        if (st != GCUT_OK) goto done;
    }
    if ((st = gcut__opt_alloc(g, (void **)&o.inv, (size_t)n, sizeof(gcut_index), "order")) != GCUT_OK)
        goto done;
    if (csr) {
        st = gcut__opt_alloc(g, (void **)&o.dl, (size_t)n, sizeof(gcut_index), "order");
    } else {
        if ((st = gcut__opt_alloc(g, (void **)&o.amap, (size_t)m, sizeof(gcut_index), "order")) == GCUT_OK)
            st = gcut__opt_alloc(g, (void **)&o.pos, (size_t)m, sizeof(gcut_index), "order");
    }
    if (st != GCUT_OK || (st = gcut__shadow_alloc(g, &sh, n, m)) != GCUT_OK) goto done;
#ifndef GCUT_ARCS_CSR
    sh.g.rt_csr = 1; /* BK's CSR code solves it */
#endif
    TPRINT("alloc");
    if (!bfs)
        for (i = 0; i < n; i++) o.inv[o.perm[i]] = i;
    if (bfs) fill_csr_bfs(g, &sh, &o);
    else if (csr) fill_csr_perm(g, &sh, &o);
#ifndef GCUT_ARCS_CSR
    else fill_linked(g, &sh, &o);
#endif
    TPRINT("copy");
    t_solve0 = gcut__opt_now();
    st = gcut__maxflow_bk(&sh.g, 0, &f);
    t_solve = gcut__opt_now() - t_solve0;
    if (st != GCUT_OK) {
        memcpy(g->errmsg, sh.g.errmsg, GCUT_ERRMSG_SIZE);
        goto done;
    }
    TPRINT("solve");
    write_back(g, &sh, &o);
    TPRINT("write back");
#ifdef GCUT_OPT_DEBUG
    if (gcut__graph_check(g) != 0) {
        st = GCUT_EINVAL;
        goto done;
    }
#endif
    g->q1_first = g->q1_last = g->q2_first = g->q2_last = GCUT__NONE;
    g->n_changed = 0;
    g->time = sh.g.time;
    g->flow += f;
    g->n_aug = sh.g.n_aug;
    g->n_orphans = sh.g.n_orphans;
    g->solved = 1;
    g->ever_solved = 1;
    g->errmsg[0] = '\0';
    if (flow != NULL) *flow = g->flow;
done:
    if (sh.g.nodes != NULL) gcut__shadow_free(g, &sh);
    gcut__opt_free(g, o.pos, (size_t)m, sizeof(gcut_index));
    gcut__opt_free(g, o.amap, (size_t)m, sizeof(gcut_index));
    gcut__opt_free(g, o.dl, (size_t)n, sizeof(gcut_index));
    gcut__opt_free(g, o.inv, (size_t)n, sizeof(gcut_index));
    gcut__opt_free(g, o.perm, (size_t)n, sizeof(gcut_index));
    if (st == GCUT_OK && order_seconds != NULL) *order_seconds = gcut__opt_now() - t0 - t_solve;
    return st;
}
