/*
 * parallel.c -- two-thread exact max-flow (POSIX threads; optional module).
 *
 * Scheme (bottom-up merging in the spirit of Liu & Sun, "Parallel graph-cuts by
 * adaptive bottom-up merging", CVPR 2010, with two blocks):
 *   1. split the nodes into two contiguous id ranges [0,h) and [h,n) (grids in scan
 *      order give two slabs);
 *   2. each thread copies its block's internal edges and t-links into a private shadow
 *      graph and solves it with the BK core (edges crossing the blocks are left out,
 *      i.e. carry no flow);
 *   3. residual capacities, terminal residuals and search trees of both blocks are
 *      written back into g (disjoint memory: each internal edge belongs to one block),
 *      with exact tree depths; g->flow grows by both block flows;
 *   4. the endpoints of crossing edges are marked changed and one serial BK pass with
 *      GCUT_REUSE_TREES finishes: it starts from both blocks' trees and only has to
 *      route flow across the split.
 * A block flow is a feasible flow of the whole graph, and BK's re-solve from any
 * feasible state ends at a maximum flow (cut identity, graph_internal.h), so the
 * result is exactly the serial solver's minimum-cut value.
 */
#define _POSIX_C_SOURCE 200112L
#include <pthread.h>
#include <string.h>
#include "opt_internal.h"
#ifdef GCUT_OPT_TIMING
#include <stdio.h>
#include <time.h>
#endif

typedef struct block_job {
    gcut_graph *g;
    gcut_index lo, hi;   /* nodes [lo, hi) */
    gcut_index ne;       /* internal edges */
    gcut_index *elist;   /* ne internal edges (one arc each) */
    gcut_index *amap;    /* 2 ne: g arc of each shadow arc */
    gcut__shadow sh;
    double flow;
    gcut_status st;
} block_job;

/* exact tree depths: the blocks' timestamps are reset, and BK's parent reassignment
   (isCloser) needs dist to be true depths when timestamps are equal, else it could
   link a node below its own descendant */
static void exact_depths(gcut_graph *s)
{
    gcut__node *nn = s->nodes;
    gcut__arc *na = s->arcs;
    gcut_index n = s->n_nodes, i, k, top, *stack = s->orph, d;
    for (i = 0; i < n; i++) nn[i].dist = 0;
    for (i = 0; i < n; i++) {
        if (nn[i].parent == GCUT__NONE || nn[i].dist != 0) continue;
        top = 0;
        k = i;
        while (nn[k].dist == 0 && nn[k].parent >= 0) {
            stack[top++] = k;
            k = na[nn[k].parent].head;
        }
        if (nn[k].dist == 0) nn[k].dist = 1; /* a root: child of its terminal */
        d = nn[k].dist;
        while (top > 0) nn[stack[--top]].dist = ++d;
    }
}

static void *block_run(void *arg)
{
    block_job *jb = (block_job *)arg;
    gcut_graph *g = jb->g;
    gcut_index lo = jb->lo, hi = jb->hi, m = 2 * g->n_edges, a, k = 0;
#ifdef GCUT_OPT_TIMING
    double w0 = gcut__opt_now();
#endif
    /* internal edges, in arc order */
    for (a = 0; a < m; a++) {
        gcut_index sa = GCUT__SISTER(g->arcs, a), u, v;
        if (a > sa) continue;
        u = g->arcs[a].head;
        v = g->arcs[sa].head;
        if (u >= lo && u < hi && v >= lo && v < hi) jb->elist[k++] = a;
    }
#ifdef GCUT_OPT_TIMING
    struct timespec c0, c1, c2;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
#endif
    gcut__shadow_fill(g, &jb->sh, NULL, NULL, lo, jb->elist, jb->ne, jb->amap);
#ifdef GCUT_OPT_TIMING
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
#endif
    jb->st = gcut__maxflow_bk(&jb->sh.g, 0, &jb->flow);
#ifdef GCUT_OPT_TIMING
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c2);
    fprintf(stderr, "block %ld: fill cpu %.3f bk cpu %.3f\n", (long)lo, (c1.tv_sec - c0.tv_sec) + 1e-9 * (c1.tv_nsec - c0.tv_nsec), (c2.tv_sec - c1.tv_sec) + 1e-9 * (c2.tv_nsec - c1.tv_nsec));
#endif
    if (jb->st != GCUT_OK) return NULL;
#ifdef GCUT_OPT_TIMING
    double w1 = gcut__opt_now();
#endif
    exact_depths(&jb->sh.g);
#ifdef GCUT_OPT_TIMING
    double w2 = gcut__opt_now();
#endif
    gcut__shadow_writeback(g, &jb->sh, NULL, lo, jb->amap, 0);
#ifdef GCUT_OPT_TIMING
    fprintf(stderr, "block %ld: wall %.3f  (to bk end %.3f, depths %.3f)\n", (long)lo, gcut__opt_now() - w0, w1 - w0, w2 - w1);
#endif
    return NULL;
}

static void mark(gcut_graph *g, gcut_index i)
{
    gcut__node *p = &g->nodes[i];
    if (p->changed) return;
    p->changed = 1;
    g->n_changed++;
    if (p->next == GCUT__NONE) {
        if (g->q2_last != GCUT__NONE) g->nodes[g->q2_last].next = i;
        else g->q2_first = i;
        g->q2_last = i;
        p->next = i;
    }
}

gcut_status gcut_graph_maxflow_parallel(gcut_graph *g, int threads, double *flow)
{
    block_job jb[2];
    pthread_t th;
    gcut_index n, m, h, a;
    gcut_status st = GCUT_OK;
    int b, started = 0;
#ifdef GCUT_OPT_TIMING
    double t_start = gcut__opt_now();
#endif

    if (g == NULL) return GCUT_EINVAL;
    n = g->n_nodes;
    if (threads <= 1 || n < 2) return gcut_graph_maxflow(g, 0, flow);
    if (g->inf_flow)
        return gcut__fail(g->errmsg, GCUT_EINFINITE,
                          "maxflow: a node has infinite source and sink capacity");
    st = gcut__graph_finalize(g);
    if (st != GCUT_OK) return st;
    st = gcut__graph_solver_buffers(g);
    if (st != GCUT_OK) return st;
    m = 2 * g->n_edges;
    h = n / 2;
    memset(jb, 0, sizeof jb);
    jb[0].lo = 0;
    jb[0].hi = h;
    jb[1].lo = h;
    jb[1].hi = n;
    for (a = 0; a < m; a++) {
        gcut_index sa = GCUT__SISTER(g->arcs, a), u, v;
        if (a > sa) continue;
        u = g->arcs[a].head;
        v = g->arcs[sa].head;
        if (u < h && v < h) jb[0].ne++;
        else if (u >= h && v >= h) jb[1].ne++;
    }
    /* allocations in this thread (the caller's allocator need not be thread-safe) */
    for (b = 0; b < 2 && st == GCUT_OK; b++) {
        jb[b].g = g;
        st = gcut__opt_alloc(g, (void **)&jb[b].elist, (size_t)jb[b].ne, sizeof(gcut_index),
                             "maxflow (threads)");
        if (st == GCUT_OK)
            st = gcut__opt_alloc(g, (void **)&jb[b].amap, 2 * (size_t)jb[b].ne, sizeof(gcut_index),
                                 "maxflow (threads)");
        if (st == GCUT_OK) st = gcut__shadow_alloc(g, &jb[b].sh, jb[b].hi - jb[b].lo, 2 * jb[b].ne);
    }
#ifdef GCUT_OPT_TIMING
    fprintf(stderr, "parallel: setup %.3f\n", gcut__opt_now() - t_start);
#endif
    if (st == GCUT_OK) {
        if (pthread_create(&th, NULL, block_run, &jb[1]) == 0) started = 1;
        block_run(&jb[0]);
        if (started) pthread_join(th, NULL);
        else block_run(&jb[1]);
    }
#ifdef GCUT_OPT_TIMING
    fprintf(stderr, "parallel: blocks done %.3f (block flows %g %g)\n", gcut__opt_now() - t_start, jb[0].flow, jb[1].flow);
#endif
    for (b = 0; b < 2; b++) {
        if (jb[b].st != GCUT_OK && st == GCUT_OK) {
            st = jb[b].st;
            memcpy(g->errmsg, jb[b].sh.g.errmsg, GCUT_ERRMSG_SIZE);
        }
    }
    for (b = 0; b < 2; b++) {
        if (jb[b].sh.g.nodes != NULL) gcut__shadow_free(g, &jb[b].sh);
        gcut__opt_free(g, jb[b].amap, 2 * (size_t)jb[b].ne, sizeof(gcut_index));
        gcut__opt_free(g, jb[b].elist, (size_t)jb[b].ne, sizeof(gcut_index));
    }
    if (st != GCUT_OK) {
        if (jb[0].st == GCUT_OK && jb[1].st == GCUT_OK) return st; /* allocation: g unchanged */
        /* a block found an infinite path; a block that succeeded was written back with
           its flow (the cut identity holds); the trees are not valid */
        if (jb[0].st == GCUT_OK) g->flow += jb[0].flow;
        if (jb[1].st == GCUT_OK) g->flow += jb[1].flow;
        g->solved = 0;
        return st;
    }
    g->flow += jb[0].flow + jb[1].flow;
    g->q1_first = g->q1_last = g->q2_first = g->q2_last = GCUT__NONE;
    g->n_changed = 0;
    g->time = 0;
    g->solved = 1;
    g->ever_solved = 1;
    /* 4. endpoints of crossing edges */
    for (a = 0; a < m; a++) {
        gcut_index sa = GCUT__SISTER(g->arcs, a), u, v;
        if (a > sa) continue;
        u = g->arcs[a].head;
        v = g->arcs[sa].head;
        if ((u < h) != (v < h)) {
            mark(g, u);
            mark(g, v);
        }
    }
#ifdef GCUT_OPT_DEBUG
    if (gcut__graph_check(g) != 0) return GCUT_EINVAL;
#endif
#ifdef GCUT_OPT_TIMING
    fprintf(stderr, "parallel: merge start %.3f (%ld marked)\n", gcut__opt_now() - t_start, (long)g->n_changed);
    st = gcut_graph_maxflow(g, GCUT_REUSE_TREES, flow);
    fprintf(stderr, "parallel: done %.3f\n", gcut__opt_now() - t_start);
    return st;
#else
    return gcut_graph_maxflow(g, GCUT_REUSE_TREES, flow);
#endif
}
