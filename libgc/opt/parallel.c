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
#include <stdlib.h>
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

#ifdef GCUT_OPT_DEBUG
/* The per-arc invariant the merge relies on (tests): for every tree arc child -> parent,
   TS(child) <= TS(parent), and DIST(child) > DIST(parent) when the TS are equal. */
static int ts_invariant(gcut_graph *g)
{
    gcut_index i, n = g->n_nodes;
    for (i = 0; i < n; i++) {
        const gcut__node *c = &g->nodes[i], *p;
        if (c->parent < 0) continue;
        p = &g->nodes[g->arcs[c->parent].head];
        if (c->ts > p->ts || (c->ts == p->ts && c->dist <= p->dist)) {
            gcut__fail(g->errmsg, GCUT_EINVAL, "parallel: TS/DIST invariant fails at node %ld "
                       "(ts %d dist %ld, parent ts %d dist %ld)", (long)i, c->ts, (long)c->dist,
                       p->ts, (long)p->dist);
            return -1;
        }
    }
    return 0;
}
#endif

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
 * No copy of the graph.  The nodes are cut into K contiguous id ranges (blocks; K = 2,
 * or 4 on large graphs, so that two threads stay busy when the blocks' work differs);
 * two threads then:
 *   1. each scan half of the edge array (sequentially) for edges joining two blocks;
 *      -- barrier --
 *   2. take the next unsolved block (dynamic scheduling) and initialise its nodes as a
 *      fresh solve would (t-linked nodes active, in id order), unlink the crossing arcs
 *      leaving its nodes from their arc lists, logging (arc, predecessor) so that the
 *      lists can be restored exactly;
 *   3. run the BK core on a "view" of the block: a copy of g's header with its own
 *      queues, orphan buffer, time and flow.  BK only reaches arcs through the lists, so
 *      it stays inside the block (no shared writes, no locks);
 *   4. restore the block's lists (log in reverse order), and go back to 2.
 * The blocks' residuals, trees, DIST and TS are kept as the block solves left them:
 * each is a BK end state of its block and every tree arc lies inside one block, so the
 * per-arc invariants BK relies on (TS(child) <= TS(parent), and DIST(child) >
 * DIST(parent) when equal) hold for the union (checked in the GCUT_OPT_DEBUG build);
 * g->time becomes the largest block clock, so every mark is stale for the next solve.
 * The endpoints of the crossing arcs are then marked changed and one serial BK re-solve
 * (GCUT_REUSE_TREES) augments across the splits.  This is the bottom-up merging of
 * J. Liu and J. Sun, "Parallel graph-cuts by adaptive bottom-up merging", CVPR 2010
 * (subgraphs solved in parallel by BK, then merged, reusing their search trees), with
 * one merge level.  Block flows are feasible flows of the whole graph and BK's re-solve
 * from any feasible state ends at a maximum flow (cut identity, graph_internal.h), so
 * the result is exactly the serial solver's minimum-cut value.
 * Cost beyond BK: one sequential read of the arcs (split over the threads) and
 * O(crossing arcs) list surgery.
 *
 * The view of block 0 has n_nodes = its end, so BK's TS renormalisation stays inside
 * it; the view of a later block has n_nodes = its end too and could renormalise nodes of
 * lower blocks, which only happens after time_limit augmentations: with integer
 * capacities every augmentation pushes >= 1, so a block flow bound below time_limit / 2
 * (its smaller terminal total) makes it impossible.  A block without that bound is not
 * solved in its thread: the merge (then a fresh BK from the residual state the other
 * blocks left, still exact) solves it. */
#define IP_MAX_BLOCKS 8

typedef struct ip_shared {
    gcut_graph *g;
    int nblocks, nthreads;
    gcut_index bound[IP_MAX_BLOCKS + 1]; /* block k = nodes [bound[k], bound[k+1])   */
    gcut_index ne, cap;         /* edges; capacity of each thread's crossing list  */
    gcut_index *cross[2];       /* crossing edges found by each scanning thread    */
    gcut_index ncross[2];
    int overflow[2];
    gcut_index *log_pool, *bnd_pool; /* per-block slices (offsets from the counts)   */
    pthread_barrier_t bar;
    pthread_mutex_t lock;
    int next_block;             /* dynamic scheduling (under lock)                 */
} ip_shared;

typedef struct ip_block {
    gcut_index lo, hi;
    gcut_graph v;               /* BK view of the block                            */
    gcut_index *log;            /* pairs (arc, predecessor: arc id or -1 - node)   */
    gcut_index nlog;
    gcut_index *bnd;            /* boundary nodes of the block                     */
    gcut_index nbnd;
    int skipped;                /* left to the merge (see above)                   */
    double flow;
    gcut_status st;
#ifdef GCUT_OPT_TIMING
    double c_init, c_bk, w_bk;
    int thread;
#endif
} ip_block;

typedef struct ip_thread_arg {
    ip_shared *sh;
    ip_block *blk;
    int t;
#ifdef GCUT_OPT_TIMING
    double c_scan;
#endif
} ip_thread_arg;

#ifdef GCUT_OPT_TIMING
static double thread_cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
#endif

static int block_of(const ip_shared *sh, gcut_index i)
{
    int k = 0;
    while (i >= sh->bound[k + 1]) k++;
    return k;
}

/* phase 1: crossing edges among this thread's share of the edges (arcs 2e, 2e+1) */
static void ip_scan(ip_thread_arg *ta)
{
    ip_shared *sh = ta->sh;
    const gcut__arc *arcs = sh->g->arcs;
    gcut_index e0 = (gcut_index)((double)sh->ne * ta->t / sh->nthreads);
    gcut_index e1 = (gcut_index)((double)sh->ne * (ta->t + 1) / sh->nthreads), e;
    gcut_index k = 0, cap = sh->cap, *out = sh->cross[ta->t];
#ifdef GCUT_OPT_TIMING
    double c0 = thread_cpu();
#endif
    if (ta->t == sh->nthreads - 1) e1 = sh->ne;
    if (sh->nblocks == 2) {
        gcut_index h = sh->bound[1];
        for (e = e0; e < e1; e++) {
            gcut_index u = arcs[2 * e].head, v = arcs[2 * e + 1].head;
            if ((u < h) != (v < h)) {
                if (k == cap) { sh->overflow[ta->t] = 1; break; }
                out[k++] = e;
            }
        }
    } else {
        for (e = e0; e < e1; e++) {
            gcut_index u = arcs[2 * e].head, v = arcs[2 * e + 1].head;
            int bu = block_of(sh, u);
            if (v < sh->bound[bu] || v >= sh->bound[bu + 1]) {
                if (k == cap) { sh->overflow[ta->t] = 1; break; }
                out[k++] = e;
            }
        }
    }
    sh->ncross[ta->t] = k;
#ifdef GCUT_OPT_TIMING
    ta->c_scan = thread_cpu() - c0;
#endif
}

/* Slices of the log / boundary pools: block k gets room for every crossing arc whose
   tail it holds (each crossing edge has one arc leaving each of its two blocks). */
static void ip_slices(ip_shared *sh, ip_block *blk)
{
    gcut_index cnt[IP_MAX_BLOCKS], off = 0, c;
    const gcut__arc *arcs = sh->g->arcs;
    int k, t;
    for (k = 0; k < sh->nblocks; k++) cnt[k] = 0;
    for (t = 0; t < sh->nthreads; t++)
        for (c = 0; c < sh->ncross[t]; c++) {
            gcut_index e = sh->cross[t][c];
            cnt[block_of(sh, arcs[2 * e].head)]++;
            cnt[block_of(sh, arcs[2 * e + 1].head)]++;
        }
    for (k = 0; k < sh->nblocks; k++) {
        blk[k].log = sh->log_pool + 2 * off;
        blk[k].bnd = sh->bnd_pool + off;
        off += cnt[k];
    }
}

/* phases 2-4 for block b */
static void ip_solve(ip_shared *sh, ip_block *jb)
{
    gcut_graph *g = sh->g, *v = &jb->v;
    gcut__node *nodes = g->nodes;
    gcut__arc *arcs = g->arcs;
    gcut_index lo = jb->lo, hi = jb->hi, i, c, x, a, *link, last = GCUT__NONE;
    double ss = 0, st = 0;
    int t;
#ifdef GCUT_OPT_TIMING
    double c0 = thread_cpu(), c1, w0;
#endif
    /* 2a. fresh-solve state; t-linked nodes form the active queue Q1, in id order */
    v->q1_first = GCUT__NONE;
    for (i = lo; i < hi; i++) {
        gcut__node *p = &nodes[i];
        double tc = p->tr_cap;
        p->next = GCUT__NONE;
        p->changed = 0;
        p->ts = 0;
        p->dist = 1;
        if (tc != 0) {
            if (tc > 0) ss += tc;
            else st -= tc;
            p->is_sink = (unsigned char)(tc < 0);
            p->parent = GCUT__TERMINAL;
            if (last != GCUT__NONE) nodes[last].next = i;
            else v->q1_first = i;
            last = i;
        } else {
            p->parent = GCUT__NONE;
        }
    }
    if (last != GCUT__NONE) nodes[last].next = last;
    v->q1_last = last;
    /* 2b. unlink the crossing arcs leaving this block's nodes (changed = seen mark) */
    for (t = 0; t < sh->nthreads; t++)
        for (c = 0; c < sh->ncross[t]; c++) {
            gcut_index e = sh->cross[t][c], tl;
            tl = arcs[2 * e + 1].head; /* tail of arc 2e */
            if (tl < lo || tl >= hi) {
                tl = arcs[2 * e].head;
                if (tl < lo || tl >= hi) continue;
            }
            if (nodes[tl].changed) continue;
            nodes[tl].changed = 1;
            jb->bnd[jb->nbnd++] = tl;
            link = &nodes[tl].first;
            x = -1 - tl;
            for (a = nodes[tl].first; a != GCUT__NONE; a = arcs[a].aux) {
                gcut_index hd = arcs[a].head;
                if (hd < lo || hd >= hi) {
                    *link = arcs[a].aux;
                    jb->log[2 * jb->nlog] = a;
                    jb->log[2 * jb->nlog + 1] = x;
                    jb->nlog++;
                } else {
                    link = &arcs[a].aux;
                    x = a;
                }
            }
        }
    for (c = 0; c < jb->nbnd; c++) nodes[jb->bnd[c]].changed = 0;
#ifdef GCUT_OPT_TIMING
    c1 = thread_cpu();
    w0 = gcut__opt_now();
#endif
    /* 3. BK on the view; a block above the first only when it cannot reach the TS limit */
    jb->st = GCUT_OK;
    jb->flow = 0;
    if (lo > 0 && !(g->all_int && (ss < st ? ss : st) < (double)(g->time_limit / 2))) {
        jb->skipped = 1;
        for (i = lo; i < hi; i++) {
            nodes[i].next = GCUT__NONE;
            nodes[i].parent = GCUT__NONE;
        }
    } else {
        jb->st = gcut__maxflow_bk(v, GCUT_REUSE_TREES, &jb->flow);
        /* the flow the block pushed, also when it stopped at an infinite path (the
           view's flow started at 0; its augmentations stay in g's residuals, so by
           the cut identity g->flow must count them) */
        jb->flow = v->flow;
    }
#ifdef GCUT_OPT_TIMING
    jb->c_bk = thread_cpu() - c1;
    jb->w_bk = gcut__opt_now() - w0;
    jb->c_init = c1 - c0;
#endif
    /* 4. restore the lists: undo the unlinks in reverse order */
    for (c = jb->nlog - 1; c >= 0; c--) {
        a = jb->log[2 * c];
        x = jb->log[2 * c + 1];
        if (x >= 0) arcs[x].aux = a;
        else nodes[-1 - x].first = a;
    }
}

/* ---- shared by both in-place variants ---------------------------------------------- */

/* K contiguous blocks of [0, n) into bound[0..K]; returns K (4 on large graphs, so that
   two threads stay busy when the blocks' work differs, else 2) */
static int ip_bounds(gcut_index n, gcut_index *bound)
{
    int b, nblocks = n >= (1L << 20) ? 4 : 2;
#ifdef GCUT_OPT_TIMING
    if (getenv("GCUT_OPT_BLOCKS")) nblocks = atoi(getenv("GCUT_OPT_BLOCKS"));
#endif
    for (b = 0; b <= nblocks; b++) bound[b] = (gcut_index)((double)n * b / nblocks);
    bound[nblocks] = n;
    return nblocks;
}

/* the BK views of the blocks: g's header with the block's range, orphan buffer slice,
   own queues, clock and flow */
static void ip_views(gcut_graph *g, ip_block *blk, const gcut_index *bound, int nblocks)
{
    int b;
    for (b = 0; b < nblocks; b++) {
        ip_block *j = &blk[b];
        j->lo = bound[b];
        j->hi = bound[b + 1];
        j->v = *g;
        j->v.n_nodes = j->hi;
        j->v.orph = g->orph + j->lo;
        j->v.orph_cap = j->hi - j->lo;
        j->v.q2_first = j->v.q2_last = GCUT__NONE;
        j->v.n_changed = 0;
        j->v.time = 0;
        j->v.flow = 0;
        j->v.solved = 1;
        j->v.errmsg[0] = '\0';
    }
}

/* next unsolved block (dynamic scheduling), -1 when none is left */
static int ip_next(pthread_mutex_t *lock, int *next_block, int nblocks)
{
    int k;
    pthread_mutex_lock(lock);
    k = *next_block < nblocks ? (*next_block)++ : -1;
    pthread_mutex_unlock(lock);
    return k;
}

/* lock, barrier of two and the second thread running fn(arg); returns 1 when it was
   started (else the caller runs the phases itself, one after the other) */
static int ip_start(pthread_mutex_t *lock, pthread_barrier_t *bar, int *have_lock, int *have_bar,
                    pthread_t *th, void *(*fn)(void *), void *arg)
{
    if (pthread_mutex_init(lock, NULL) != 0) return 0;
    *have_lock = 1;
    if (pthread_barrier_init(bar, NULL, 2) != 0) return 0;
    *have_bar = 1;
    return pthread_create(th, NULL, fn, arg) == 0;
}

/* After the block solves: g takes the blocks' flows and the largest block clock.
   Returns 1 when *st is the final result (a block failed: g unsolved; a block was left
   to the merge: a fresh BK from the residual state the other blocks left, by the cut
   identity), 0 when g is solved and the caller marks the crossing arcs' ends for the
   merge. */
/* After a failed two-thread solve (an infinite path): no search tree, active queue
   or change mark survives, so the next solve starts fresh from the residuals. */
static void forget_trees(gcut_graph *g)
{
    gcut_index i;
    g->q1_first = g->q1_last = g->q2_first = g->q2_last = GCUT__NONE;
    g->n_changed = 0;
    g->solved = 0;
    for (i = 0; i < g->n_nodes; i++) {
        g->nodes[i].next = GCUT__NONE;
        g->nodes[i].changed = 0;
    }
}

static int ip_gather(gcut_graph *g, ip_block *blk, int nblocks, double *flow, gcut_status *st)
{
    int b, time = 0;
    for (b = 0; b < nblocks; b++) g->flow += blk[b].flow;
    g->q1_first = g->q1_last = g->q2_first = g->q2_last = GCUT__NONE;
    g->n_changed = 0;
    for (b = 0; b < nblocks; b++)
        if (blk[b].st != GCUT_OK) {
            memcpy(g->errmsg, blk[b].v.errmsg, GCUT_ERRMSG_SIZE);
            forget_trees(g);
            *st = blk[b].st;
            return 1;
        }
    for (b = 0; b < nblocks; b++)
        if (blk[b].skipped) {
            g->solved = 0;
            *st = gcut__maxflow_bk(g, 0, flow);
            return 1;
        }
    for (b = 0; b < nblocks; b++)
        if (blk[b].v.time > time) time = blk[b].v.time;
    g->time = time;
    g->solved = 1;
    g->ever_solved = 1;
    return 0;
}

static void *ip_thread(void *arg)
{
    ip_thread_arg *ta = (ip_thread_arg *)arg;
    ip_shared *sh = ta->sh;
    int k, t;
    ip_scan(ta);
    pthread_barrier_wait(&sh->bar);
    for (t = 0; t < sh->nthreads; t++)
        if (sh->overflow[t]) return NULL;
    if (ta->t == 0) ip_slices(sh, ta->blk);
    pthread_barrier_wait(&sh->bar); /* slices set */
    while ((k = ip_next(&sh->lock, &sh->next_block, sh->nblocks)) >= 0) {
#ifdef GCUT_OPT_TIMING
        ta->blk[k].thread = ta->t;
#endif
        ip_solve(sh, &ta->blk[k]);
    }
    return NULL;
}

/* GCUT_OK after a full solve; GCUT_EUNSUPPORTED (g untouched) when too many edges
   cross the splits for the scheme to pay. */
static gcut_status parallel_inplace(gcut_graph *g, double *flow, double *extra)
{
    ip_shared sh;
    ip_block blk[IP_MAX_BLOCKS];
    ip_thread_arg ta[2];
    pthread_t th;
    gcut_index n = g->n_nodes, c, cap;
    gcut_status st = GCUT_OK;
    int b, t, started = 0, have_bar = 0, have_lock = 0;
#ifdef GCUT_OPT_TIMING
    double t_a = gcut__opt_now();
#endif
    memset(&sh, 0, sizeof sh);
    memset(blk, 0, sizeof blk);
    memset(ta, 0, sizeof ta);
    sh.g = g;
    sh.nthreads = 2;
    sh.nblocks = ip_bounds(n, sh.bound);
    sh.ne = g->n_edges;
    /* splits crossed by more than 1/64 of the edges do not pay: serial then */
    sh.cap = cap = g->n_edges / 64 + 1024;
    *extra = 7.0 * sh.nthreads * (double)cap * (double)sizeof(gcut_index);
    for (t = 0; t < sh.nthreads && st == GCUT_OK; t++)
        st = gcut__opt_alloc(g, (void **)&sh.cross[t], (size_t)cap, sizeof(gcut_index),
                             "maxflow (threads)");
    if (st == GCUT_OK)
        st = gcut__opt_alloc(g, (void **)&sh.log_pool, 4 * (size_t)sh.nthreads * (size_t)cap,
                             sizeof(gcut_index), "maxflow (threads)");
    if (st == GCUT_OK)
        st = gcut__opt_alloc(g, (void **)&sh.bnd_pool, 2 * (size_t)sh.nthreads * (size_t)cap,
                             sizeof(gcut_index), "maxflow (threads)");
    if (st != GCUT_OK) goto done;
    ip_views(g, blk, sh.bound, sh.nblocks);
    for (t = 0; t < sh.nthreads; t++) {
        ta[t].sh = &sh;
        ta[t].blk = blk;
        ta[t].t = t;
    }
    started = ip_start(&sh.lock, &sh.bar, &have_lock, &have_bar, &th, ip_thread, &ta[1]);
    if (started) {
        ip_thread(&ta[0]);
        pthread_join(th, NULL);
    } else {
        /* no second thread: the same phases, one after the other */
        for (t = 0; t < sh.nthreads; t++) ip_scan(&ta[t]);
        if (!sh.overflow[0] && !sh.overflow[1]) {
            ip_slices(&sh, blk);
            for (b = 0; b < sh.nblocks; b++) ip_solve(&sh, &blk[b]);
        }
    }
    if (have_bar) pthread_barrier_destroy(&sh.bar);
    if (have_lock) pthread_mutex_destroy(&sh.lock);
#ifdef GCUT_OPT_TIMING
    fprintf(stderr, "inplace: blocks done %.3f wall; crossing %ld+%ld; scan cpu %.3f %.3f\n",
            gcut__opt_now() - t_a, (long)sh.ncross[0], (long)sh.ncross[1], ta[0].c_scan,
            ta[1].c_scan);
    for (b = 0; b < sh.nblocks; b++)
        fprintf(stderr, "  block %d (thread %d): cpu init+unlink %.3f bk %.3f (wall %.3f) flow %g%s\n",
                b, blk[b].thread, blk[b].c_init, blk[b].c_bk, blk[b].w_bk, blk[b].flow,
                blk[b].skipped ? " (skipped)" : "");
#endif
    if (sh.overflow[0] || sh.overflow[1]) {
        st = GCUT_EUNSUPPORTED; /* nothing was changed */
        goto done;
    }
    /* the blocks' augmentations happened in g: the cut identity needs their flow */
    if (ip_gather(g, blk, sh.nblocks, flow, &st)) goto done;
    for (b = 0; b < sh.nblocks; b++)
        for (c = 0; c < blk[b].nbnd; c++) mark(g, blk[b].bnd[c]);
#ifdef GCUT_OPT_DEBUG
    if (gcut__graph_check(g) != 0 || ts_invariant(g) != 0) {
        st = GCUT_EINVAL;
        goto done;
    }
#endif
#ifdef GCUT_OPT_TIMING
    {
        double c0 = thread_cpu(), w0 = gcut__opt_now();
        long marked = (long)g->n_changed;
        st = gcut__maxflow_bk(g, GCUT_REUSE_TREES, flow);
        fprintf(stderr, "inplace: merge (%ld marked) cpu %.3f wall %.3f; total %.3f\n",
                marked, thread_cpu() - c0, gcut__opt_now() - w0, gcut__opt_now() - t_a);
    }
#else
    st = gcut__maxflow_bk(g, GCUT_REUSE_TREES, flow);
#endif
done:
    gcut__opt_free(g, sh.bnd_pool, 2 * (size_t)sh.nthreads * (size_t)cap, sizeof(gcut_index));
    gcut__opt_free(g, sh.log_pool, 4 * (size_t)sh.nthreads * (size_t)cap, sizeof(gcut_index));
    for (t = 0; t < sh.nthreads; t++)
        gcut__opt_free(g, sh.cross[t], (size_t)cap, sizeof(gcut_index));
    return st;
}
#endif

#ifndef GCUT_ARCS_CSR
/* ---- in-place blocks on the runtime CSR form (g->rt_csr, graph_internal.h) ------------
 * Same scheme as above, but the arcs of a node are a contiguous range that cannot be
 * shortened, so instead of unlinking, every crossing arc is neutralised for the time of
 * the block solves: its head is pointed at the sentinel node record nodes[n] (kept free:
 * parent NONE) and its residual set to 0 -- and so is its sister's, which is a crossing
 * arc too.  BK then never follows it: growth needs a residual (and meets a free node
 * with no residual on the sister), adoption finds no tree node behind it.  Nothing
 * outside a block is written by its thread and the sentinel is only read.  Phase 1 (one
 * sequential pass over the arcs, by node ranges, split over both threads) finds,
 * saves (head, residual) and neutralises the crossing arcs leaving its nodes; after the
 * block solves they are restored and their tails marked for the merge. */
typedef struct cs_shared {
    gcut_graph *g;
    int nblocks, nthreads;
    gcut_index bound[IP_MAX_BLOCKS + 1];
    gcut_index cap;
    gcut_index *arc[2], *tail[2], *head[2]; /* per scanning thread                  */
    double *rcap[2];
    gcut_index ncross[2];
    int overflow[2];
    pthread_barrier_t bar;
    pthread_mutex_t lock;
    int next_block;
} cs_shared;

typedef struct cs_arg {
    cs_shared *sh;
    ip_block *blk;
    int t;
} cs_arg;

static void cs_scan(cs_arg *ta)
{
    cs_shared *sh = ta->sh;
    gcut_graph *g = sh->g;
    gcut__node *nodes = g->nodes;
    gcut__arc *arcs = g->arcs;
    gcut_index n = g->n_nodes, i, a, a_end, k = 0, cap = sh->cap, lo, hi, span = g->max_span;
    gcut_index i0 = (gcut_index)((double)n * ta->t / sh->nthreads);
    gcut_index i1 = ta->t == sh->nthreads - 1 ? n : (gcut_index)((double)n * (ta->t + 1) / sh->nthreads);
    int b = 0;
    while (i0 >= sh->bound[b + 1]) b++;
    lo = sh->bound[b];
    hi = sh->bound[b + 1];
    for (i = i0; i < i1; i++) {
        if (i >= hi) {
            b++;
            lo = sh->bound[b];
            hi = sh->bound[b + 1];
        }
        /* every arc of i ends within span of i (g->max_span): a node at least span
           away from both ends of its block has no crossing arc (on a 2-D grid in scan
           order only the rows next to a border are read) */
        if (span < hi - lo && i - lo >= span && hi - 1 - i >= span) {
            i = hi - span - 1; /* the loop's i++ goes on at hi - span */
            continue;
        }
        a_end = nodes[i + 1].first;
        for (a = nodes[i].first; a < a_end; a++) {
            gcut_index h = arcs[a].head;
            if (h < lo || h >= hi) {
                if (k == cap) {
                    sh->overflow[ta->t] = 1;
                    sh->ncross[ta->t] = k;
                    return;
                }
                sh->arc[ta->t][k] = a;
                sh->tail[ta->t][k] = i;
                sh->head[ta->t][k] = h;
                sh->rcap[ta->t][k] = arcs[a].r_cap;
                arcs[a].head = n;
                arcs[a].r_cap = 0;
                k++;
            }
        }
    }
    sh->ncross[ta->t] = k;
}

static void *cs_thread(void *arg)
{
    cs_arg *ta = (cs_arg *)arg;
    cs_shared *sh = ta->sh;
    int k, t;
    cs_scan(ta);
    pthread_barrier_wait(&sh->bar);
    for (t = 0; t < sh->nthreads; t++)
        if (sh->overflow[t]) return NULL;
    while ((k = ip_next(&sh->lock, &sh->next_block, sh->nblocks)) >= 0) {
        ip_shared dummy;
#ifdef GCUT_OPT_TIMING
        ta->blk[k].thread = ta->t;
#endif /* ip_solve's unlink step sees no crossing edges */
        memset(&dummy, 0, sizeof dummy);
        dummy.g = sh->g;
        dummy.nthreads = 0;
        ip_solve(&dummy, &ta->blk[k]);
    }
    return NULL;
}

static void cs_restore(cs_shared *sh)
{
    gcut__arc *arcs = sh->g->arcs;
    gcut_index c;
    int t;
    for (t = 0; t < sh->nthreads; t++)
        for (c = 0; c < sh->ncross[t]; c++) {
            gcut_index a = sh->arc[t][c];
            arcs[a].head = sh->head[t][c];
            arcs[a].r_cap = sh->rcap[t][c];
        }
}

static gcut_status parallel_csr(gcut_graph *g, double *flow, double *extra)
{
    cs_shared sh;
    ip_block blk[IP_MAX_BLOCKS];
    cs_arg ta[2];
    pthread_t th;
    gcut__node sentinel;
    gcut_index n = g->n_nodes, c, cap;
    gcut_status st = GCUT_OK;
    int b, t, started = 0, have_bar = 0, have_lock = 0;
#ifdef GCUT_OPT_TIMING
    double t_a = gcut__opt_now();
#endif
    memset(&sh, 0, sizeof sh);
    memset(blk, 0, sizeof blk);
    memset(ta, 0, sizeof ta);
    sh.g = g;
    sh.nthreads = 2;
    sh.nblocks = ip_bounds(n, sh.bound);
    /* crossing arcs (two per crossing edge): beyond 1/32 of the arcs, serial */
    sh.cap = cap = g->n_edges / 32 + 1024;
    *extra = (double)sh.nthreads * (double)cap * (3.0 * sizeof(gcut_index) + sizeof(double));
    for (t = 0; t < sh.nthreads && st == GCUT_OK; t++) {
        st = gcut__opt_alloc(g, (void **)&sh.arc[t], (size_t)cap, sizeof(gcut_index), "maxflow (threads)");
        if (st == GCUT_OK)
            st = gcut__opt_alloc(g, (void **)&sh.tail[t], (size_t)cap, sizeof(gcut_index), "maxflow (threads)");
        if (st == GCUT_OK)
            st = gcut__opt_alloc(g, (void **)&sh.head[t], (size_t)cap, sizeof(gcut_index), "maxflow (threads)");
        if (st == GCUT_OK)
            st = gcut__opt_alloc(g, (void **)&sh.rcap[t], (size_t)cap, sizeof(double), "maxflow (threads)");
    }
    if (st != GCUT_OK) goto done;
    ip_views(g, blk, sh.bound, sh.nblocks);
    for (t = 0; t < sh.nthreads; t++) {
        ta[t].sh = &sh;
        ta[t].blk = blk;
        ta[t].t = t;
    }
    /* the sentinel record stands for "a free node outside the block" */
    sentinel = g->nodes[n];
    g->nodes[n].parent = GCUT__NONE;
    g->nodes[n].is_sink = 0;
    g->nodes[n].next = GCUT__NONE;
    started = ip_start(&sh.lock, &sh.bar, &have_lock, &have_bar, &th, cs_thread, &ta[1]);
    if (started) {
        cs_thread(&ta[0]);
        pthread_join(th, NULL);
    } else {
        for (t = 0; t < sh.nthreads; t++) cs_scan(&ta[t]);
        if (!sh.overflow[0] && !sh.overflow[1]) {
            ip_shared dummy;
            memset(&dummy, 0, sizeof dummy);
            dummy.g = g;
            for (b = 0; b < sh.nblocks; b++) ip_solve(&dummy, &blk[b]);
        }
    }
    if (have_bar) pthread_barrier_destroy(&sh.bar);
    if (have_lock) pthread_mutex_destroy(&sh.lock);
    cs_restore(&sh);
    {
        gcut_index first = g->nodes[n].first;
        g->nodes[n] = sentinel;
        g->nodes[n].first = first;
    }
#ifdef GCUT_OPT_TIMING
    fprintf(stderr, "csr: blocks done %.3f wall; crossing arcs %ld+%ld\n", gcut__opt_now() - t_a,
            (long)sh.ncross[0], (long)sh.ncross[1]);
    for (b = 0; b < sh.nblocks; b++)
        fprintf(stderr, "  block %d (thread %d): cpu init %.3f bk %.3f (wall %.3f) flow %g%s\n", b,
                blk[b].thread, blk[b].c_init, blk[b].c_bk, blk[b].w_bk, blk[b].flow,
                blk[b].skipped ? " (skipped)" : "");
#endif
    if (sh.overflow[0] || sh.overflow[1]) {
        st = GCUT_EUNSUPPORTED; /* restored: nothing was changed */
        goto done;
    }
    if (ip_gather(g, blk, sh.nblocks, flow, &st)) goto done;
    for (t = 0; t < sh.nthreads; t++)
        for (c = 0; c < sh.ncross[t]; c++) mark(g, sh.tail[t][c]);
#ifdef GCUT_OPT_DEBUG
    if (ts_invariant(g) != 0) {
        st = GCUT_EINVAL;
        goto done;
    }
#endif
    st = gcut__maxflow_bk(g, GCUT_REUSE_TREES, flow);
#ifdef GCUT_OPT_TIMING
    fprintf(stderr, "csr: total %.3f\n", gcut__opt_now() - t_a);
#endif
done:
    for (t = 0; t < sh.nthreads; t++) {
        gcut__opt_free(g, sh.rcap[t], (size_t)cap, sizeof(double));
        gcut__opt_free(g, sh.head[t], (size_t)cap, sizeof(gcut_index));
        gcut__opt_free(g, sh.tail[t], (size_t)cap, sizeof(gcut_index));
        gcut__opt_free(g, sh.arc[t], (size_t)cap, sizeof(gcut_index));
    }
    return st;
}
#endif

gcut_status gcut_graph_maxflow_parallel(gcut_graph *g, int threads, double *flow)
{
    int used;
    double extra;
    return gcut__graph_solved_as(g, gcut__parallel(g, threads, flow, &used, &extra));
}

gcut_status gcut__parallel(gcut_graph *g, int threads, double *flow, int *used, double *extra)
{
    block_job jb[2];
    pthread_t th;
    gcut_index n, m, h, a;
    gcut_status st = GCUT_OK;
    int b, started = 0;
#ifdef GCUT_OPT_TIMING
    double t_start = gcut__opt_now();
#endif

    *used = 1;
    *extra = 0;
    if (g == NULL) return GCUT_EINVAL;
    n = g->n_nodes;
    if (threads <= 1 || n < 2) return gcut__graph_maxflow_serial(g, 0, flow);
    if (g->inf_flow)
        return gcut__fail(g->errmsg, GCUT_EINFINITE,
                          "maxflow: a node has infinite source and sink capacity");
#ifndef GCUT_ARCS_CSR
    if (g->rt_csr && g->all_int) {
        /* the runtime CSR form, in place (no conversion back to the linked form) */
        st = gcut__graph_solver_buffers(g);
        if (st != GCUT_OK) return st;
        st = parallel_csr(g, flow, extra);
        if (st != GCUT_EUNSUPPORTED) {
            *used = (st == GCUT_ENOMEM || st == GCUT_ELIMIT) ? 1 : 2; /* no block ran */
            return st;
        }
        *extra = 0;
        return gcut__graph_maxflow_serial(g, 0, flow);
    }
#endif
    st = gcut__graph_finalize(g);
    if (st != GCUT_OK) return st;
    st = gcut__graph_solver_buffers(g);
    if (st != GCUT_OK) return st;
    m = 2 * g->n_edges;
    h = n / 2;
#ifndef GCUT_ARCS_CSR
    /* in place for integer capacities (see above); the copying variant below otherwise */
    if (g->all_int) {
        st = parallel_inplace(g, flow, extra);
        if (st != GCUT_EUNSUPPORTED) {
            *used = (st == GCUT_ENOMEM || st == GCUT_ELIMIT) ? 1 : 2; /* no block ran */
            return st;
        }
        *extra = 0;
        return gcut__graph_maxflow_serial(g, 0, flow); /* too many crossing edges */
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
    *used = st == GCUT_OK ? 2 : 1; /* the blocks run only if their copies were made */
    for (b = 0; b < 2; b++)
        *extra += (double)jb[b].sh.bytes + 3.0 * (double)jb[b].ne * (double)sizeof(gcut_index);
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
        forget_trees(g);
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
    st = gcut__maxflow_bk(g, GCUT_REUSE_TREES, flow);
    fprintf(stderr, "parallel: done %.3f\n", gcut__opt_now() - t_start);
    return st;
#else
    return gcut__maxflow_bk(g, GCUT_REUSE_TREES, flow);
#endif
}
