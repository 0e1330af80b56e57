/*
 * maxflow_bk.c -- the Boykov-Kolmogorov max-flow algorithm, written from
 * V. Kolmogorov's PhD thesis (Cornell 2004), ch. 5, sec. 5.2-5.2.6, with the
 * thesis' tuning:
 *   - two search trees S (source) and T (sink), grown from active nodes;
 *   - active nodes kept in two FIFO queues Q1/Q2: new active nodes go to the
 *     rear of Q2, nodes are taken from the front of Q1, the queues are swapped
 *     when Q1 runs empty (sec. 5.2.4);
 *   - orphans of an augmentation processed in path order (closest to the
 *     terminal first), the orphans they create in FIFO order before the next
 *     path orphan (sec. 5.2.4);
 *   - an orphan's new parent is the valid candidate closest to its terminal;
 *     origins are checked with the TS/DIST "marking" heuristic (sec. 5.2.5);
 *   - parents are reassigned during growth when isCloser(p,q) (sec. 5.2.5).
 * Re-solves (GCUT_REUSE_TREES) keep trees and flow and revisit only the nodes
 * marked changed (Kohli & Torr, ICCV 2005): see init_reuse().
 *
 * Storage, node/arc fields and invariants: graph_internal.h.  The part that
 * walks arcs is compiled once per arc form (this file includes itself with
 * GCUT__BK_BODY defined): the linked form of the default build and the CSR form
 * (-DGCUT_ARCS_CSR builds, and the default build's runtime CSR form).
 */
#ifndef GCUT__BK_BODY
#include "graph_internal.h"

#define NONE     GCUT__NONE
#define TERMINAL GCUT__TERMINAL
#define ORPHAN   GCUT__ORPHAN

/* Working state of one solve (locals cached from the graph). */
typedef struct bk {
    gcut_graph *g;
    gcut__node *nodes;
    gcut__arc *arcs;
    gcut_index *orph;
    gcut_index orph_cap;
    gcut_index f_head, f_tail; /* FIFO orphans: orph[f_head..f_tail)            */
    gcut_index a_lo;           /* path orphans: orph[a_lo..orph_cap), in order   */
    int time;
    double flow;
    long n_aug, n_orphans;
} bk;

/* ---- active queues ---------------------------------------------------------- */

static void set_active(gcut_graph *g, gcut__node *nodes, gcut_index i)
{
    if (nodes[i].next == NONE) {
        if (g->q2_last != NONE) nodes[g->q2_last].next = i;
        else g->q2_first = i;
        g->q2_last = i;
        nodes[i].next = i;
    }
}

/* Front of Q1 (swapping in Q2 when Q1 is empty); skips nodes that became free.
 * The returned node has next == NONE. */
static gcut_index next_active(gcut_graph *g, gcut__node *nodes)
{
    gcut_index i;
    for (;;) {
        i = g->q1_first;
        if (i == NONE) {
            g->q1_first = g->q2_first; g->q1_last = g->q2_last;
            g->q2_first = NONE; g->q2_last = NONE;
            i = g->q1_first;
            if (i == NONE) return NONE;
        }
        if (nodes[i].next == i) { g->q1_first = NONE; g->q1_last = NONE; }
        else g->q1_first = nodes[i].next;
        nodes[i].next = NONE;
        if (nodes[i].parent != NONE) return i;
    }
}

/* ---- orphans ----------------------------------------------------------------- */

/* An orphan found while augmenting.  Augmentation walks from the contact arc
 * towards each terminal, i.e. meets the orphans farthest-first; prepending
 * stores them closest-to-the-terminal first. */
static void orphan_path(bk *s, gcut_index i)
{
    s->nodes[i].parent = ORPHAN;
    GCUT_ASSERT(s->a_lo > s->f_tail);
    s->orph[--s->a_lo] = i;
}

/* An orphan created during adoption (or by a re-solve's invalidation): FIFO. */
static void orphan_fifo(bk *s, gcut_index i)
{
    s->nodes[i].parent = ORPHAN;
    GCUT_ASSERT(s->f_tail < s->a_lo);
    s->orph[s->f_tail++] = i;
}

/* ---- TS renormalisation --------------------------------------------------------
 * TIME is an int; before it would overflow, restart it at 1 and give every tree
 * node its exact distance with TS = 1, which satisfies invariants I5-I8.  Called
 * only between augmentations, when there are no orphans. */
static void renormalise(bk *s)
{
    gcut__node *nodes = s->nodes;
    gcut__arc *arcs = s->arcs;
    gcut_index n = s->g->n_nodes, i, k, d;
    for (i = 0; i < n; i++) nodes[i].ts = 0;
    for (i = 0; i < n; i++) {
        if (nodes[i].parent == NONE || nodes[i].ts == 1) continue;
        d = 0;
        for (k = i;; k = arcs[nodes[k].parent].head) {
            if (nodes[k].ts == 1) { d += nodes[k].dist; break; }
            d++;
            if (nodes[k].parent == TERMINAL) { nodes[k].ts = 1; nodes[k].dist = 1; break; }
        }
        for (k = i; nodes[k].ts != 1; k = arcs[nodes[k].parent].head) {
            nodes[k].ts = 1;
            nodes[k].dist = d--;
        }
    }
    s->time = 1;
}

static void tick(bk *s)
{
    if (s->time >= s->g->time_limit) renormalise(s);
    s->time++;
}

/* ---- initialisation -------------------------------------------------------------- */

static void init_fresh(bk *s)
{
    gcut_graph *g = s->g;
    gcut__node *nodes = s->nodes;
    gcut_index i, n = g->n_nodes, last = n;
    gcut_index sentinel_next = nodes[n].next;
    s->time = 0;
    /* Every node with a t-link residual becomes a root of its tree and joins Q2
     * in id order.  Written without data-dependent branches (the sign of tr_cap
     * is random on vision graphs, a mispredicted branch per node): the queue
     * append always stores into the current tail, which starts as the sentinel
     * node n and is put back afterwards. */
    for (i = 0; i < n; i++) {
        gcut__node *p = &nodes[i];
        const double tr = p->tr_cap;
        const int on = tr != 0;
        p->changed = 0;
        p->ts = 0;
        p->dist = 1;
        p->is_sink = (unsigned char)(tr < 0);
        p->parent = on ? TERMINAL : NONE;
        p->next = on ? i : NONE;
        nodes[last].next = on ? i : nodes[last].next;
        last = on ? i : last;
    }
    g->q1_first = g->q1_last = NONE;
    if (last != n) {
        g->q2_first = nodes[n].next;
        g->q2_last = last;
    } else {
        g->q2_first = g->q2_last = NONE;
    }
    nodes[n].next = sentinel_next;
    g->n_changed = 0;
}


/* ---- the arc-walking part, once per form ----------------------------------------- */
#define GCUT__BK_BODY 1
#ifndef GCUT_ARCS_CSR
#define BK_SIS(arcs, a) ((a) ^ 1)
#define BK_END(nodes, i) NONE
#define BK_MORE(a, end) ((a) != (end))
#define BK_NEXT(arcs, a) ((arcs)[a].aux)
#define BK_FN(name) name##_linked
#include "maxflow_bk.c"
#undef BK_SIS
#undef BK_END
#undef BK_MORE
#undef BK_NEXT
#undef BK_FN
#endif
#define BK_SIS(arcs, a) ((arcs)[a].aux)
#define BK_END(nodes, i) ((nodes)[(i) + 1].first)
#define BK_MORE(a, end) ((a) < (end))
#define BK_NEXT(arcs, a) ((a) + 1)
#define BK_FN(name) name##_csr
#include "maxflow_bk.c"

gcut_status gcut__maxflow_bk(gcut_graph *g, int flags, double *flow)
{
#ifndef GCUT_ARCS_CSR
    if (!g->rt_csr) return solve_linked(g, flags, flow);
#endif
    return solve_csr(g, flags, flow);
}

#else /* GCUT__BK_BODY: the layout-dependent functions (BK_* macros above) */

/* ---- augmentation ---------------------------------------------------------------
 * Path: source ... u -a-> v ... sink, u in S, v in T.  Returns GCUT_EINFINITE
 * (nothing changed) if the bottleneck is infinite. */
static gcut_status BK_FN(augment)(bk *s, gcut_index u, gcut_index a, gcut_index v)
{
    gcut__node *nodes = s->nodes;
    gcut__arc *arcs = s->arcs;
    gcut_index i, pa, sa;
    double d;

    /* 1. bottleneck capacity */
    d = arcs[a].r_cap;
    for (i = u;;) {
        pa = nodes[i].parent;
        if (pa == TERMINAL) {
            if (nodes[i].tr_cap < d) d = nodes[i].tr_cap;
            break;
        }
        sa = BK_SIS(arcs, pa);
        if (arcs[sa].r_cap < d) d = arcs[sa].r_cap;
        i = arcs[pa].head;
    }
    for (i = v;;) {
        pa = nodes[i].parent;
        if (pa == TERMINAL) {
            if (-nodes[i].tr_cap < d) d = -nodes[i].tr_cap;
            break;
        }
        if (arcs[pa].r_cap < d) d = arcs[pa].r_cap;
        i = arcs[pa].head;
    }
    if (d == GCUT_INF) return GCUT_EINFINITE;

    /* 2. augmenting */
    arcs[a].r_cap -= d;
    arcs[BK_SIS(arcs, a)].r_cap += d;
    for (i = u;;) {
        pa = nodes[i].parent;
        if (pa == TERMINAL) {
            nodes[i].tr_cap -= d;
            if (nodes[i].tr_cap == 0) orphan_path(s, i);
            break;
        }
        sa = BK_SIS(arcs, pa);
        arcs[sa].r_cap -= d;
        arcs[pa].r_cap += d;
        if (arcs[sa].r_cap == 0) orphan_path(s, i);
        i = arcs[pa].head;
    }
    for (i = v;;) {
        pa = nodes[i].parent;
        if (pa == TERMINAL) {
            nodes[i].tr_cap += d;
            if (nodes[i].tr_cap == 0) orphan_path(s, i);
            break;
        }
        arcs[pa].r_cap -= d;
        arcs[BK_SIS(arcs, pa)].r_cap += d;
        if (arcs[pa].r_cap == 0) orphan_path(s, i);
        i = arcs[pa].head;
    }
    s->flow += d;
    s->n_aug++;
    return GCUT_OK;
}

/* ---- adoption ------------------------------------------------------------------- */

static void BK_FN(process_orphan)(bk *s, gcut_index i)
{
    gcut_graph *g = s->g;
    gcut__node *nodes = s->nodes;
    gcut__arc *arcs = s->arcs;
    gcut__node *ni = &nodes[i];
    unsigned char t = ni->is_sink;
    gcut_index a, a_end, j, k, d, best = NONE, best_d = 0;
    double cap;
    const int time = s->time;

    if (ni->parent != ORPHAN) return; /* re-parented by a re-solve's init */
    s->n_orphans++;
    /* The terminal itself, when its t-link is not saturated: distance 1. */
    if (t ? ni->tr_cap < 0 : ni->tr_cap > 0) {
        ni->parent = TERMINAL;
        ni->ts = time;
        ni->dist = 1;
        return;
    }
    a_end = BK_END(nodes, i);
    for (a = ni->first; BK_MORE(a, a_end); a = BK_NEXT(arcs, a)) {
        j = arcs[a].head;
        if (nodes[j].parent == NONE || nodes[j].is_sink != t) continue;
        cap = t ? arcs[a].r_cap : arcs[BK_SIS(arcs, a)].r_cap;
        if (!(cap > 0)) continue;
        /* origin of j, with the marks */
        d = 0;
        for (k = j;;) {
            if (nodes[k].ts == time) { d += nodes[k].dist; break; }
            d++;
            if (nodes[k].parent == TERMINAL) {
                nodes[k].ts = time;
                nodes[k].dist = 1;
                break;
            }
            if (nodes[k].parent < 0) { d = -1; break; } /* ORPHAN: not a terminal */
            k = arcs[nodes[k].parent].head;
        }
        if (d < 0) continue;
        if (best == NONE || d < best_d) { best = a; best_d = d; }
        for (k = j; nodes[k].ts != time; k = arcs[nodes[k].parent].head) {
            nodes[k].ts = time;
            nodes[k].dist = d--;
        }
    }
    if (best != NONE) {
        ni->parent = best;
        ni->ts = time;
        ni->dist = best_d + 1;
        return;
    }
    /* no parent: i becomes free */
    for (a = ni->first; BK_MORE(a, a_end); a = BK_NEXT(arcs, a)) {
        j = arcs[a].head;
        if (nodes[j].parent == NONE || nodes[j].is_sink != t) continue;
        cap = t ? arcs[a].r_cap : arcs[BK_SIS(arcs, a)].r_cap;
        if (cap > 0) set_active(g, nodes, j);
        k = nodes[j].parent;
        if (k >= 0 && arcs[k].head == i) orphan_fifo(s, j);
    }
    ni->parent = NONE;
}

static void BK_FN(adopt)(bk *s)
{
    gcut_index i;
    for (;;) {
        if (s->f_head < s->f_tail) i = s->orph[s->f_head++];
        else if (s->a_lo < s->orph_cap) i = s->orph[s->a_lo++];
        else break;
        BK_FN(process_orphan)(s, i);
    }
    s->f_head = s->f_tail = 0;
    s->a_lo = s->orph_cap;
}

/* A node marked changed (t-link or incident edge capacity changed, or marked by
 * the caller): make its tree membership valid again and activate it and its
 * tree neighbours (their invariant I4 may no longer hold). */
static void BK_FN(process_changed)(bk *s, gcut_index i)
{
    gcut_graph *g = s->g;
    gcut__node *nodes = s->nodes;
    gcut__arc *arcs = s->arcs;
    gcut__node *p = &nodes[i];
    gcut_index a, a_end = BK_END(nodes, i), j, k;
    double tr = p->tr_cap, cap;
    unsigned char want = (unsigned char)(tr < 0); /* tree the t-link asks for */

    p->changed = 0;
    if (p->parent == NONE) {
        if (tr != 0) {
            p->is_sink = want;
            p->parent = TERMINAL;
            p->ts = s->time;
            p->dist = 1;
        }
    } else {
        /* in a tree (possibly already an orphan: then adoption skips it if it
           gets a parent here) */
        if (tr != 0 && p->is_sink == want) {
            p->parent = TERMINAL;
            p->ts = s->time;
            p->dist = 1;
        } else if (tr != 0) {
            /* in the wrong tree: its children lose their parent */
            for (a = p->first; BK_MORE(a, a_end); a = BK_NEXT(arcs, a)) {
                j = arcs[a].head;
                k = nodes[j].parent;
                if (k >= 0 && nodes[j].is_sink == p->is_sink && arcs[k].head == i)
                    orphan_fifo(s, j);
            }
            p->is_sink = want;
            p->parent = TERMINAL;
            p->ts = s->time;
            p->dist = 1;
        } else if (p->parent == ORPHAN) {
            /* stays an orphan */
        } else if (p->parent == TERMINAL) {
            orphan_fifo(s, i);
        } else {
            k = p->parent;
            cap = p->is_sink ? arcs[k].r_cap : arcs[BK_SIS(arcs, k)].r_cap;
            if (!(cap > 0)) orphan_fifo(s, i);
        }
    }
    for (a = p->first; BK_MORE(a, a_end); a = BK_NEXT(arcs, a)) {
        j = arcs[a].head;
        if (nodes[j].parent != NONE) set_active(g, nodes, j);
    }
}

/* Between solves Q2 holds exactly the changed nodes (Q1 is empty). */
static void BK_FN(init_reuse)(bk *s)
{
    gcut_graph *g = s->g;
    gcut__node *nodes = s->nodes;
    gcut_index i, last = g->q2_last;
    tick(s);
    if (last != NONE) {
        for (i = g->q2_first;; i = nodes[i].next) {
            BK_FN(process_changed)(s, i);
            if (i == last) break;
        }
    }
    g->n_changed = 0;
    BK_FN(adopt)(s);
}

/* ---- the solver ------------------------------------------------------------------- */

static gcut_status BK_FN(solve)(gcut_graph *g, int flags, double *flow_out)
{
    bk s;
    gcut__node *nodes = g->nodes;
    gcut__arc *arcs = g->arcs;
    gcut_index p = NONE, q, a, a_end, contact_u = NONE, contact_a = NONE, contact_v = NONE;
    gcut_status st;

    s.g = g;
    s.nodes = nodes;
    s.arcs = arcs;
    s.orph = g->orph;
    s.orph_cap = g->orph_cap;
    s.f_head = s.f_tail = 0;
    s.a_lo = s.orph_cap;
    s.time = g->time;
    s.flow = g->flow;
    s.n_aug = 0;
    s.n_orphans = 0;

    if ((flags & GCUT_REUSE_TREES) && g->solved) BK_FN(init_reuse)(&s);
    else init_fresh(&s);
    g->solved = 0;

    for (;;) {
        /* ---- growth ---- */
        if (p == NONE || nodes[p].parent == NONE) {
            if (p != NONE) nodes[p].next = NONE;
            p = next_active(g, nodes);
            if (p == NONE) break;
            nodes[p].next = p; /* being processed: not queued again */
        }
        contact_a = NONE;
        a_end = BK_END(nodes, p);
        {
            const int pts = nodes[p].ts;
            const gcut_index pd = nodes[p].dist, pd1 = pd + 1;
            gcut__node *nq;
            if (!nodes[p].is_sink) {
                for (a = nodes[p].first; BK_MORE(a, a_end); a = BK_NEXT(arcs, a)) {
                    if (arcs[a].r_cap == 0) continue;
                    q = arcs[a].head;
                    nq = &nodes[q];
                    if (nq->parent == NONE) {
                        nq->is_sink = 0;
                        nq->parent = BK_SIS(arcs, a);
                        nq->ts = pts;
                        nq->dist = pd1;
                        set_active(g, nodes, q);
                    } else if (nq->is_sink) {
                        contact_u = p; contact_a = a; contact_v = q;
                        break;
                    } else if (nq->ts <= pts && nq->dist > pd) {
                        nq->parent = BK_SIS(arcs, a);
                        nq->ts = pts;
                        nq->dist = pd1;
                    }
                }
            } else {
                for (a = nodes[p].first; BK_MORE(a, a_end); a = BK_NEXT(arcs, a)) {
                    gcut_index sa = BK_SIS(arcs, a);
                    q = arcs[a].head;
                    nq = &nodes[q];
                    /* a tree-T neighbour that would not be re-parented is skipped
                       before the residual is read (in the CSR form the sister
                       arc lies in q's range: one cache line fewer) */
                    if (nq->parent != NONE && nq->is_sink && !(nq->ts <= pts && nq->dist > pd))
                        continue;
                    if (arcs[sa].r_cap == 0) continue;
                    if (nq->parent == NONE) {
                        nq->is_sink = 1;
                        nq->parent = sa;
                        nq->ts = pts;
                        nq->dist = pd1;
                        set_active(g, nodes, q);
                    } else if (!nq->is_sink) {
                        contact_u = q; contact_a = sa; contact_v = p;
                        break;
                    } else if (nq->ts <= pts && nq->dist > pd) {
                        nq->parent = sa;
                        nq->ts = pts;
                        nq->dist = pd1;
                    }
                }
            }
        }
        if (contact_a == NONE) {
            /* all neighbours explored: p becomes passive */
            nodes[p].next = NONE;
            p = NONE;
            continue;
        }
        /* ---- augmentation ---- */
        tick(&s);
        st = BK_FN(augment)(&s, contact_u, contact_a, contact_v);
        if (st != GCUT_OK) {
            nodes[p].next = NONE;
            g->time = s.time;
            g->flow = s.flow;
            g->n_aug = s.n_aug;
            g->n_orphans = s.n_orphans;
            return gcut__fail(g->errmsg, GCUT_EINFINITE,
                              "maxflow: an infinite-capacity path joins source and sink");
        }
        /* ---- adoption ---- */
        BK_FN(adopt)(&s);
        /* p stays current: grow from it again if it is still in a tree */
    }

    g->time = s.time;
    g->flow = s.flow;
    g->n_aug = s.n_aug;
    g->n_orphans = s.n_orphans;
    g->solved = 1;
    g->ever_solved = 1;
    if (flow_out != NULL) *flow_out = s.flow;
    return GCUT_OK;
}

#endif /* GCUT__BK_BODY */
