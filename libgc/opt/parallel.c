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

#ifndef GCUT_ARCS_CSR
/* ---- in-place blocks (default linked arc layout) ------------------------------------
 * No copy: each thread unlinks the crossing arcs from its nodes' arc lists (the lists
 * are restored from saved_first/saved_aux afterwards), starts BK on a "view" -- a copy
 * of g's header with its own queues, orphan buffer, time and flow -- and BK then only
 * ever reaches its own block.  The view of block [0,h) has n_nodes = h, so BK's
 * timestamp renormalisation stays inside it; the view of [h,n) could renormalise all
 * n nodes, so it is used only when that cannot happen (integer capacities with a
 * terminal total below the time limit: every augmentation pushes >= 1). */
typedef struct view_job {
    gcut_graph *g;
    gcut_graph v;
    gcut_index lo, hi;
    gcut_index *saved_first, *saved_aux;
    unsigned char *bnd;    /* bnd[i] = 1: node i has an arc to the other block */
    double flow;
    gcut_status st;
} view_job;

static void *view_run(void *arg)
{
    view_job *jb = (view_job *)arg;
    gcut_graph *g = jb->g, *v = &jb->v;
    gcut__node *nodes = g->nodes;
    gcut__arc *arcs = g->arcs;
    gcut_index lo = jb->lo, hi = jb->hi, i, a, *link, k, top, d, *stack;
    /* 1. intra-block arc lists; nodes start as in a fresh solve, queued as changed */
    for (i = lo; i < hi; i++) {
        gcut__node *p = &nodes[i];
        gcut_index nx;
        a = p->first;
        jb->saved_first[i] = a;
        link = &p->first;
        while (a != GCUT__NONE) {
            gcut_index h = arcs[a].head;
            nx = arcs[a].aux;
            jb->saved_aux[a] = nx;
            if (h >= lo && h < hi) {
                *link = a;
                link = &arcs[a].aux;
            } else {
                jb->bnd[i] = 1;
            }
            a = nx;
        }
        *link = GCUT__NONE;
        p->next = GCUT__NONE;
        p->changed = 0;
        p->ts = 0;
        p->dist = 1;
        if (p->tr_cap != 0) {
            p->is_sink = (unsigned char)(p->tr_cap < 0);
            p->parent = GCUT__TERMINAL;
            p->changed = 1;
            if (v->q2_last != GCUT__NONE) nodes[v->q2_last].next = i;
            else v->q2_first = i;
            v->q2_last = i;
            p->next = i;
            v->n_changed++;
        } else {
            p->parent = GCUT__NONE;
        }
    }
    /* 2. solve (the re-solve entry only visits the queued nodes) */
#ifdef GCUT_OPT_TIMING
    struct timespec c0, c1, c2;
    double wa = gcut__opt_now();
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
#endif
    jb->st = gcut__maxflow_bk(v, GCUT_REUSE_TREES, &jb->flow);
#ifdef GCUT_OPT_TIMING
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
    fprintf(stderr, "view %ld: bk wall %.3f cpu %.3f\n", (long)lo, gcut__opt_now() - wa, (c1.tv_sec - c0.tv_sec) + 1e-9 * (c1.tv_nsec - c0.tv_nsec));
    (void)c2;
#endif
    /* 3. exact depths (see exact_depths) and timestamps 0 */
    if (jb->st == GCUT_OK) {
        stack = v->orph;
        for (i = lo; i < hi; i++) nodes[i].dist = 0;
        for (i = lo; i < hi; i++) {
            nodes[i].ts = 0;
            if (nodes[i].parent == GCUT__NONE || nodes[i].dist != 0) continue;
            top = 0;
            k = i;
            while (nodes[k].dist == 0 && nodes[k].parent >= 0) {
                stack[top++] = k;
                k = arcs[nodes[k].parent].head;
            }
            if (nodes[k].dist == 0) nodes[k].dist = 1;
            d = nodes[k].dist;
            while (top > 0) nodes[stack[--top]].dist = ++d;
        }
    }
    /* 4. the full arc lists again */
    for (i = lo; i < hi; i++) {
        nodes[i].first = jb->saved_first[i];
        for (a = jb->saved_first[i]; a != GCUT__NONE; a = jb->saved_aux[a])
            arcs[a].aux = jb->saved_aux[a];
    }
    return NULL;
}

static gcut_status parallel_inplace(gcut_graph *g, gcut_index h, double *flow)
{
    view_job jb[2];
    pthread_t th;
    gcut_index n = g->n_nodes, m = 2 * g->n_edges, i, *saved_first = NULL, *saved_aux = NULL;
    unsigned char *bnd = NULL;
    gcut_status st;
    int b, started = 0;
    st = gcut__opt_alloc(g, (void **)&saved_first, (size_t)n, sizeof(gcut_index), "maxflow (threads)");
    if (st != GCUT_OK) return st;
    st = gcut__opt_alloc(g, (void **)&saved_aux, (size_t)m, sizeof(gcut_index), "maxflow (threads)");
    if (st == GCUT_OK) st = gcut__opt_alloc(g, (void **)&bnd, (size_t)n, 1, "maxflow (threads)");
    if (st != GCUT_OK) {
        gcut__opt_free(g, saved_aux, (size_t)m, sizeof(gcut_index));
        gcut__opt_free(g, saved_first, (size_t)n, sizeof(gcut_index));
        return st;
    }
    memset(bnd, 0, (size_t)n);
    for (b = 0; b < 2; b++) {
        view_job *j = &jb[b];
        j->g = g;
        j->v = *g;
        j->lo = b == 0 ? 0 : h;
        j->hi = b == 0 ? h : n;
        j->saved_first = saved_first;
        j->saved_aux = saved_aux;
        j->bnd = bnd;
        j->flow = 0;
        j->st = GCUT_OK;
        j->v.n_nodes = b == 0 ? h : n;
        j->v.orph = g->orph + j->lo;
        j->v.orph_cap = j->hi - j->lo;
        j->v.q1_first = j->v.q1_last = j->v.q2_first = j->v.q2_last = GCUT__NONE;
        j->v.n_changed = 0;
        j->v.time = 0;
        j->v.flow = 0;
        j->v.solved = 1;
        j->v.errmsg[0] = '\0';
    }
#ifdef GCUT_OPT_TIMING
    double t_a = gcut__opt_now();
#endif
    if (pthread_create(&th, NULL, view_run, &jb[1]) == 0) started = 1;
    view_run(&jb[0]);
#ifdef GCUT_OPT_TIMING
    fprintf(stderr, "inplace: block 0 done %.3f\n", gcut__opt_now() - t_a);
#endif
    if (started) pthread_join(th, NULL);
    else view_run(&jb[1]);
#ifdef GCUT_OPT_TIMING
    fprintf(stderr, "inplace: both done %.3f flows %g %g\n", gcut__opt_now() - t_a, jb[0].flow, jb[1].flow);
#endif
    gcut__opt_free(g, saved_aux, (size_t)m, sizeof(gcut_index));
    gcut__opt_free(g, saved_first, (size_t)n, sizeof(gcut_index));
    (void)m;
    /* both blocks' augmentations happened in g: the cut identity needs their flow */
    g->flow += jb[0].flow + jb[1].flow;
    for (b = 0; b < 2; b++)
        if (jb[b].st != GCUT_OK) {
            memcpy(g->errmsg, jb[b].v.errmsg, GCUT_ERRMSG_SIZE);
            g->solved = 0;
            g->q1_first = g->q1_last = g->q2_first = g->q2_last = GCUT__NONE;
            for (i = 0; i < n; i++) { g->nodes[i].next = GCUT__NONE; g->nodes[i].changed = 0; }
            g->n_changed = 0;
            gcut__opt_free(g, bnd, (size_t)n, 1);
            return jb[b].st;
        }
    g->q1_first = g->q1_last = g->q2_first = g->q2_last = GCUT__NONE;
    g->n_changed = 0;
    g->time = 0;
    g->solved = 1;
    g->ever_solved = 1;
    for (i = 0; i < n; i++)
        if (bnd[i]) mark(g, i);
    gcut__opt_free(g, bnd, (size_t)n, 1);
#ifdef GCUT_OPT_DEBUG
    if (gcut__graph_check(g) != 0) return GCUT_EINVAL;
#endif
#ifdef GCUT_OPT_TIMING
    fprintf(stderr, "inplace: merge start %.3f (%ld marked)\n", gcut__opt_now() - t_a, (long)g->n_changed);
    st = gcut_graph_maxflow(g, GCUT_REUSE_TREES, flow);
    fprintf(stderr, "inplace: merge done %.3f\n", gcut__opt_now() - t_a);
    return st;
#else
    return gcut_graph_maxflow(g, GCUT_REUSE_TREES, flow);
#endif
}
#endif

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
#ifndef GCUT_ARCS_CSR
    /* in place when the block [h,n) cannot reach BK's timestamp limit (see above) */
    if (g->all_int) {
        /* block [h,n)'s flow (>= its number of augmentations) is at most the smaller of
           its total source and total sink capacity */
        double ss = 0, st2 = 0;
        gcut_index i;
        for (i = h; i < n; i++) {
            double t = g->nodes[i].tr_cap;
            if (t > 0) ss += t;
            else st2 -= t;
        }
        if ((ss < st2 ? ss : st2) < (double)(g->time_limit / 4))
            return parallel_inplace(g, h, flow);
    }
#endif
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
