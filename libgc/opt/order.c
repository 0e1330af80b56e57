/*
 * order.c -- node renumbering for memory locality before a max-flow solve.
 *
 *   GCUT_ORDER_BFS    Cuthill-McKee-like breadth-first order from a pseudo-peripheral
 *                     node (one extra BFS sweep per component), O(n + m), no package;
 *   GCUT_ORDER_AMD    SuiteSparse AMD (approximate minimum degree) on the adjacency pattern;
 *   GCUT_ORDER_METIS  CHOLMOD's METIS nested dissection (cholmod_metis);
 *   GCUT_ORDER_AUTO   BFS if sampled arc spans show no locality, else none.
 *
 * The graph (CSR form) is copied in the new order into a shadow graph, solved by the
 * BK core, and flows, trees and segments are written back, so that g ends exactly as a
 * serial solve leaves it (segments, edge flows, GCUT_REUSE_TREES re-solves).
 */
#define _POSIX_C_SOURCE 200112L
#include <string.h>
#include "opt_internal.h"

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
    for (k = 0; k < samples; k++) {
        gcut_index d;
        x = x * 1103515245UL + 12345UL;
        a = (gcut_index)((x >> 8) % (unsigned long)m);
        d = g->arcs[a].head - GCUT__OPT_TAIL(g->arcs, a);
        if (d < 0) d = -d;
        /* a span beyond n/16 (and beyond 64K nodes = 2 MB of node records) misses the caches */
        if (d > n / 16 && d > 65536) big++;
        tot++;
    }
    return big * 2 > tot; /* most arcs jump far: ids carry no locality */
}

/* ---- BFS (Cuthill-McKee-like) -------------------------------------------------------- */

/* BFS from start over unvisited nodes (mark == stamp means visited in this sweep);
 * appends to q from *qn.  Returns the last node reached. */
static gcut_index bfs_sweep(const gcut_graph *g, gcut_index start, int *mark, int stamp,
                            gcut_index *q, gcut_index *qn)
{
    gcut_index head = *qn, tail = *qn, a, a_end, j, last = start;
    q[tail++] = start;
    mark[start] = stamp;
    while (head < tail) {
        gcut_index i = q[head++];
        last = i;
        GCUT__FOR_ARCS(g, i, a, a_end) {
            j = g->arcs[a].head;
            if (mark[j] != stamp && mark[j] != -1) {
                mark[j] = stamp;
                q[tail++] = j;
            }
        }
    }
    *qn = tail;
    return last;
}

static gcut_status order_bfs(gcut_graph *g, gcut_index *perm)
{
    gcut_index n = g->n_nodes, i, qn = 0, k, c0;
    gcut_index *q = NULL;
    int *mark = NULL;
    gcut_status st;
    st = gcut__opt_alloc(g, (void **)&q, (size_t)n, sizeof(gcut_index), "order");
    if (st != GCUT_OK) return st;
    st = gcut__opt_alloc(g, (void **)&mark, (size_t)n, sizeof(int), "order");
    if (st != GCUT_OK) {
        gcut__opt_free(g, q, (size_t)n, sizeof(gcut_index));
        return st;
    }
    for (i = 0; i < n; i++) mark[i] = 0;
    for (i = 0; i < n; i++) {
        gcut_index far, tmp;
        if (mark[i] != 0) continue;
        /* sweep 1 finds a far node of this component; its nodes get stamp 1 */
        c0 = qn;
        tmp = qn;
        far = bfs_sweep(g, i, mark, 1, q, &tmp);
        /* reset this component's marks to 0, then the real sweep with stamp -1 */
        for (k = c0; k < tmp; k++) mark[q[k]] = 0;
        qn = c0;
        {
            gcut_index head = qn, tail = qn, a, a_end, j;
            q[tail++] = far;
            mark[far] = -1;
            while (head < tail) {
                gcut_index u = q[head++];
                GCUT__FOR_ARCS(g, u, a, a_end) {
                    j = g->arcs[a].head;
                    if (mark[j] == 0) {
                        mark[j] = -1;
                        q[tail++] = j;
                    }
                }
            }
            qn = tail;
        }
    }
    for (k = 0; k < n; k++) perm[q[k]] = k;
    gcut__opt_free(g, mark, (size_t)n, sizeof(int));
    gcut__opt_free(g, q, (size_t)n, sizeof(gcut_index));
    return GCUT_OK;
}

/* ---- SuiteSparse ------------------------------------------------------------------------ */

#if defined(GCUT_HAVE_SUITESPARSE) && !defined(GCUT_INDEX64)
/* Column pointers = CSR firsts, row indices = heads (the pattern is symmetric: every
 * arc has its sister).  AMD accepts duplicates (multi-edges). */
static gcut_status order_amd(gcut_graph *g, gcut_index *perm)
{
    gcut_index n = g->n_nodes, i, k;
    int *Ap = NULL, *Ai = NULL, *P = NULL, r;
    gcut_index m = 2 * g->n_edges;
    double control[AMD_CONTROL], info[AMD_INFO];
    gcut_status st;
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
    gcut_status st = GCUT_OK;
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
    if (perm == NULL || n != (size_t)g->n_nodes)
        return gcut__fail(g->errmsg, GCUT_EINVAL, "compute_order: perm must have %ld entries",
                          (long)g->n_nodes);
    st = gcut__graph_finalize(g);
    if (st != GCUT_OK) return st;
    return gcut__order_compute(g, order, perm, &used);
}

/* ---- ordered solve ------------------------------------------------------------------------ */

gcut_status gcut_graph_maxflow_ordered(gcut_graph *g, int order, double *flow,
                                       double *order_seconds)
{
    gcut_index n, m, ne, i, k, a;
    gcut_index *perm = NULL, *inv = NULL, *cnt = NULL, *elist = NULL, *amap = NULL;
    gcut__shadow sh;
    gcut_status st;
    double t0 = gcut__opt_now(), t_solve0, t_solve = 0, f = 0;
    int used;

    if (order_seconds != NULL) *order_seconds = 0;
    if (g == NULL) return GCUT_EINVAL;
    if (order == GCUT_ORDER_NONE) return gcut_graph_maxflow(g, 0, flow);
    if (g->inf_flow)
        return gcut__fail(g->errmsg, GCUT_EINFINITE,
                          "maxflow: a node has infinite source and sink capacity");
    st = gcut__graph_finalize(g);
    if (st != GCUT_OK) return st;
    st = gcut__graph_solver_buffers(g);
    if (st != GCUT_OK) return st;
    n = g->n_nodes;
    m = 2 * g->n_edges;
    ne = g->n_edges;
    memset(&sh, 0, sizeof sh);
    st = gcut__opt_alloc(g, (void **)&perm, (size_t)n, sizeof(gcut_index), "order");
    if (st != GCUT_OK) return st;
    st = gcut__order_compute(g, order, perm, &used);
    if (st != GCUT_OK || used == GCUT_ORDER_NONE) {
        gcut__opt_free(g, perm, (size_t)n, sizeof(gcut_index));
        if (st != GCUT_OK) return st;
        if (order_seconds != NULL) *order_seconds = gcut__opt_now() - t0;
        return gcut_graph_maxflow(g, 0, flow);
    }
    if ((st = gcut__opt_alloc(g, (void **)&inv, (size_t)n, sizeof(gcut_index), "order")) != GCUT_OK ||
        (st = gcut__opt_alloc(g, (void **)&cnt, (size_t)n + 1, sizeof(gcut_index), "order")) != GCUT_OK ||
        (st = gcut__opt_alloc(g, (void **)&elist, (size_t)ne, sizeof(gcut_index), "order")) != GCUT_OK ||
        (st = gcut__opt_alloc(g, (void **)&amap, (size_t)m, sizeof(gcut_index), "order")) != GCUT_OK ||
        (st = gcut__shadow_alloc(g, &sh, n, m)) != GCUT_OK)
        goto done;
    for (i = 0; i < n; i++) inv[perm[i]] = i;
    /* edges sorted (counting sort) by the smaller new id of their ends */
    for (k = 0; k <= n; k++) cnt[k] = 0;
    for (a = 0; a < m; a++) {
        gcut_index sa = GCUT__SISTER(g->arcs, a), u, v;
        if (a > sa) continue;
        u = perm[g->arcs[a].head];
        v = perm[g->arcs[sa].head];
        cnt[(u < v ? u : v) + 1]++;
    }
    for (k = 0; k < n; k++) cnt[k + 1] += cnt[k];
    for (a = 0; a < m; a++) {
        gcut_index sa = GCUT__SISTER(g->arcs, a), u, v;
        if (a > sa) continue;
        u = perm[g->arcs[a].head];
        v = perm[g->arcs[sa].head];
        /* store the arc leaving the smaller end first */
        elist[cnt[u < v ? u : v]++] = (v <= u) ? a : sa;
    }
    gcut__shadow_fill(g, &sh, perm, inv, 0, elist, ne, amap);
    t_solve0 = gcut__opt_now();
    st = gcut__maxflow_bk(&sh.g, 0, &f);
    t_solve = gcut__opt_now() - t_solve0;
    if (st != GCUT_OK) {
        memcpy(g->errmsg, sh.g.errmsg, GCUT_ERRMSG_SIZE);
        goto done;
    }
    gcut__shadow_writeback(g, &sh, inv, 0, amap, 1);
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
    gcut__opt_free(g, amap, (size_t)m, sizeof(gcut_index));
    gcut__opt_free(g, elist, (size_t)ne, sizeof(gcut_index));
    gcut__opt_free(g, cnt, (size_t)n + 1, sizeof(gcut_index));
    gcut__opt_free(g, inv, (size_t)n, sizeof(gcut_index));
    gcut__opt_free(g, perm, (size_t)n, sizeof(gcut_index));
    if (st == GCUT_OK && order_seconds != NULL) *order_seconds = gcut__opt_now() - t0 - t_solve;
    return st;
}
