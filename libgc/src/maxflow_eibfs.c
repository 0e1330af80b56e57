/*
 * maxflow_eibfs.c -- incremental breadth-first search max-flow (IBFS: Goldberg,
 * Hed, Kaplan, Tarjan, Werneck, ESA 2011; with the excess view of its successor
 * EIBFS, Goldberg, Hed, Kaplan, Kohli, Tarjan, Werneck, ESA 2015), written from
 * the papers' description:
 *
 *   - two search forests S (grown from the nodes with residual source capacity,
 *     tr_cap > 0) and T (nodes with tr_cap < 0), each with distance labels
 *     that are valid (for a residual arc u -> v inside S: d(v) <= d(u) + 1,
 *     and the mirror in T, so d is a lower bound of the residual distance
 *     from the forest's roots) and never decrease along a tree path:
 *     d(child) >= d(parent) + 1 when the child joins, d(child) >= d(parent)
 *     after the parent's relabels (see adoption);
 *   - growth one level at a time: a pass over the S (or T) frontier at level D
 *     scans each frontier node once, adds free neighbours at level D + 1 and
 *     augments through every arc that reaches the other forest; the forest
 *     whose frontier is not deeper than the other's is grown next;
 *   - after an augmentation the orphans are re-adopted (the path orphans, in
 *     increasing label order, merged with a FIFO of the orphans adoption
 *     makes): in one pass over its arcs from the current arc on (wrapping
 *     round), an orphan at level d takes a parent at level d - 1 (none of its
 *     descendants is that low: no cycle); failing that it is relabelled to
 *     L = (smallest candidate level) + 1 and only its children below L become
 *     orphans -- the ones at L or deeper keep it as their parent, where exact
 *     BFS labels (IBFS proper: d(child) == d(parent) + 1) would orphan every
 *     child of every relabelled node.  On the benchmark graphs this keeps
 *     0.53-0.66 of the orphans (layered 384x288x16: 2.2M instead of 3.4M,
 *     expansion 1024x768: 3.0M instead of 5.3M).  An orphan whose smallest
 *     candidate lies beyond the scanned levels becomes free (a frontier node
 *     will reach it);
 *   - the collapsed t-link tr_cap of graph_internal.h plays the role of the
 *     EIBFS excess/deficit: a node with tr_cap > 0 is a root of S, one with
 *     tr_cap < 0 a root of T.
 * The search ends when the T forest can no longer grow: T is then closed (every
 * residual arc into T starts in T), i.e. exactly the set of nodes that reach the
 * sink in the residual graph -- the sink side BK reports, so gcut_graph_segment
 * gives the same partition with either algorithm.  (If S stops growing first,
 * the flow is already maximum and T is grown to its closure.)
 *
 * Storage: the solve needs the arcs in the CSR form of graph_internal.h
 * (node-contiguous, aux = sister position).  When the graph holds them so
 * (g->rt_csr: the runtime CSR form of the default build; g->csr: libgc/opt's
 * shadow graphs and -DGCUT_ARCS_CSR builds) it works on them in place;
 * otherwise (the linked EDGE form) it builds a CSR copy at the start (one
 * counting-sort pass) and writes the residuals back at the end.  The nodes
 * are the graph's own records (see ib_node below), left as BK leaves them.
 * Temporary memory per solve, through the graph's counting allocator
 * (GCUT_OPT_MEMORY_LIMIT applies), freed before returning:
 *     per node  16 bytes  (three frontier-list arrays and the orphan FIFO; 32
 *                          with GCUT_INDEX64), + 4 (8) for a copy; the path
 *                          orphans use the graph's orph
 *     per arc    0 bytes in place, 16 bytes (24 with GCUT_INDEX64) for the copy
 * so a solve holds the graph (20 bytes/arc, 36 bytes/node, graph.c) plus
 * 16 bytes/node, and 16 bytes/arc more when it copies (BK: the graph alone).
 * (A separate 32-byte node record per solve, as before, cost its page faults:
 * 2048^2 N4 0.30 s against 0.23-0.25 s in place.)
 *
 * REUSE_TREES: the forests are not kept; the graph is left with g->solved = 0,
 * so a later BK re-solve starts fresh trees from the current residual graph
 * (the flow is kept), and so does this solver.
 */
#include "maxflow_eibfs.h"

/* Arcs in the CSR form of graph_internal.h: node-contiguous, aux = the
 * position of the sister arc.  The graph's own arcs when it is in that form
 * (g->rt_csr, g->csr), else a copy. */
typedef gcut__arc ib_arc;

/* The solve works in the graph's own node records (no per-solve copy of the
 * nodes): tr_cap and first as the graph has them (first: the CSR firsts; for a
 * graph in the linked form the firsts of the arc copy, the list heads being
 * saved and restored), and for the solve
 *   dist    the label: > 0 in S at level dist, < 0 in T at level -dist, 0 free;
 *   parent  the arc to the parent (CSR), or IB_ROOT / IB_ORPHAN; stale when free;
 *   next    the current arc of the adoption scan;
 *   is_sink 1 while the node is in an S frontier list, changed likewise for T.
 * write_back() leaves them as BK does (graph_internal.h). */
typedef gcut__node ib_node;

#define IB_NONE   (-1) /* no arc / parent: stale when free              */
#define IB_ROOT   (-2) /* parent: the terminal (tr_cap has the sign)   */
#define IB_ORPHAN (-3) /* parent: lost, queued for adoption            */

/* A frontier list: the nodes pushed since it was started, in push order
 * (stale entries are skipped when popped: their label is checked); no node
 * twice (the is_sink / changed flags), so n entries suffice. */
typedef struct ib_list {
    gcut_index *a;
    gcut_index count;
} ib_list;

typedef struct ib {
    gcut_graph *g;
    ib_node *nodes;
    ib_arc *arcs;
    gcut_index n, m;
    int in_place;                /* arcs are the graph's (CSR form)       */
    gcut_index ds, dt;           /* last level scanned (or being scanned) in S, T */
    ib_list s_cur, s_next, t_cur, t_next;
    gcut_index *spare;           /* the third list array: s_next, t_next and
                                    the list being scanned take turns      */
    gcut_index *lfirst;          /* linked form: the graph's list heads (n + 1) */
    gcut_index *path;            /* orphans of the last augmentation: S ones
                                    from path[0] up, T ones from path[n-1]
                                    down, each in decreasing label order    */
    gcut_index ps, pt;           /* path[0..ps) S, path[pt..n) T            */
    gcut_index *fifo;            /* orphans made by adoption (circular, n)  */
    gcut_index f_head, f_count;
    double flow;
    long n_aug, n_orphans;
} ib;


/* ---- frontier lists ------------------------------------------------------- */

/* Append i to the S frontier list (no-op if it is in an S list: a node still
 * in the list being scanned is moved when popped, see pass_one()). */
static void push_s(ib *s, gcut_index i)
{
    ib_node *nodes = s->nodes;
    if (nodes[i].is_sink) return;
    nodes[i].is_sink = 1;
    s->s_next.a[s->s_next.count++] = i;
}

static void push_t(ib *s, gcut_index i)
{
    ib_node *nodes = s->nodes;
    if (nodes[i].changed) return;
    nodes[i].changed = 1;
    s->t_next.a[s->t_next.count++] = i;
}

/* ---- orphans ---------------------------------------------------------------- */

/* An orphan of the augmenting path: met from the contact arc towards the
 * root, i.e. in decreasing label order. */
static void orphan_path_s(ib *s, gcut_index i)
{
    s->nodes[i].parent = IB_ORPHAN;
    s->path[s->ps++] = i;
}

static void orphan_path_t(ib *s, gcut_index i)
{
    s->nodes[i].parent = IB_ORPHAN;
    s->path[--s->pt] = i;
}

/* An orphan made while adopting (a child of a relabelled or freed node); its
 * label is at least its old parent's, so mostly (not always) in label order. */
static void orphan(ib *s, gcut_index i)
{
    gcut_index k;
    s->nodes[i].parent = IB_ORPHAN;
    k = s->f_head + s->f_count;
    if (k >= s->n) k -= s->n;
    s->fifo[k] = i;
    s->f_count++;
}

/* Adoption of an S orphan v at level d, in one pass over its arcs from the
 * current arc on (wrapping round): a parent at level d - 1 ends the pass;
 * meanwhile the lowest S neighbour with a residual arc into v (for a relabel)
 * and v's children (orphaned if below v's new level; up to IB_KIDS
 * remembered, else found by a second pass) are noted. */
#define IB_KIDS 32
#define IB_FREE GCUT_INDEX_MAX /* the 'level' of a freed orphan: above every child */

/* t = 0: v in S (labels > 0, a parent u needs a residual arc u -> v, the
 * sister of v's arc); t = 1: v in T (labels < 0, arc v -> u).  sg = the sign
 * of the forest's labels. */
static void adopt_one(ib *s, gcut_index v, const int t)
{
    ib_node *nodes = s->nodes;
    ib_arc *arcs = s->arcs;
    ib_node *nv = &nodes[v];
    const gcut_index sg = t ? -1 : 1, d = sg * nv->dist, first = nv->first,
                     end = nodes[v + 1].first, D = t ? s->dt : s->ds;
    gcut_index a, stop, best = IB_NONE, m = 0, u, lu, L, kids[IB_KIDS];
    int nk = 0, pass;

    if (sg * nv->tr_cap > 0) { nv->parent = IB_ROOT; return; }
    a = nv->next;
    stop = end;
    for (pass = 0; pass < 2; pass++) {
        for (; a < stop; a++) {
            u = arcs[a].head;
            lu = sg * nodes[u].dist;
            if (lu <= 0) continue;
            if (lu == d - 1) {
                if (arcs[t ? a : arcs[a].aux].r_cap > 0) {
                    nv->parent = a;
                    nv->next = a;
                    return;
                }
                continue;
            }
            if (lu >= d && nodes[u].parent == arcs[a].aux) {
                /* a child: orphaned below if v's new level passes it, but
                   still a candidate (v may not go free while it has one) */
                if (nk < IB_KIDS) kids[nk] = u;
                nk++;
            }
            if ((best == IB_NONE || lu < m) && arcs[t ? a : arcs[a].aux].r_cap > 0) { best = a; m = lu; }
        }
        a = first;
        stop = nv->next;
    }
    if (best != IB_NONE && m <= D) {
        L = m + 1;
        nv->parent = best;
        nv->next = best;
        nv->dist = sg * L;
        if (L == D + 1) {
            if (t) push_t(s, v);
            else push_s(s, v);
        }
    } else {
        L = IB_FREE;
        nv->dist = 0;
        nv->parent = IB_NONE;
    }
    /* v's level rose to L: the children below L lose their parent.  (No cycle:
       labels never decrease down a tree path, so if the new parent (level
       L - 1) were v's descendant, the child of v on the way would be below L
       and is cut here.  Unprocessed orphans count as candidates: v must not
       go free while a node of its forest that was scanned has a residual arc
       to it.) */
    if (nk <= IB_KIDS) {
        int k;
        for (k = 0; k < nk; k++)
            if (sg * nodes[kids[k]].dist < L) orphan(s, kids[k]);
    } else {
        for (a = first; a < end; a++) {
            u = arcs[a].head;
            lu = sg * nodes[u].dist;
            if (lu >= d && lu < L && nodes[u].parent == arcs[a].aux) orphan(s, u);
        }
    }
}

static void adopt_s(ib *s, gcut_index v) { adopt_one(s, v, 0); }
static void adopt_t(ib *s, gcut_index v) { adopt_one(s, v, 1); }

/* Orphans are processed about in increasing label order (per forest): the path
 * orphans (a sorted stack) merged with the FIFO of the orphans that adoption
 * makes.  The order only matters for speed: a node adopted by a parent that is
 * still an orphan is re-attached (or orphaned again) when that parent is
 * processed, and the relabel rule keeps the forest acyclic in any order. */
static gcut_index pop_fifo(ib *s)
{
    gcut_index v = s->fifo[s->f_head];
    if (++s->f_head == s->n) s->f_head = 0;
    s->f_count--;
    return v;
}

static void adopt(ib *s)
{
    const ib_node *nodes = s->nodes;
    gcut_index v;
    for (;;) {
        if (s->ps > 0 && (s->f_count == 0 ||
                          nodes[s->path[s->ps - 1]].dist <= nodes[s->fifo[s->f_head]].dist))
            v = s->path[--s->ps];
        else if (s->f_count > 0)
            v = pop_fifo(s);
        else
            break;
        s->n_orphans++;
        adopt_s(s, v);
    }
    for (;;) {
        if (s->pt < s->n && (s->f_count == 0 ||
                             nodes[s->path[s->pt]].dist >= nodes[s->fifo[s->f_head]].dist))
            v = s->path[s->pt++];
        else if (s->f_count > 0)
            v = pop_fifo(s);
        else
            break;
        s->n_orphans++;
        adopt_t(s, v);
    }
    s->f_head = 0;
}

/* ---- augmentation -------------------------------------------------------------
 * source root ... u -a-> v ... sink root, u in S, v in T.  GCUT_EINFINITE (nothing
 * changed) if the bottleneck is infinite. */
static gcut_status augment(ib *s, gcut_index u, gcut_index a, gcut_index v)
{
    ib_node *nodes = s->nodes;
    ib_arc *arcs = s->arcs;
    gcut_index x, p, sp;
    double d = arcs[a].r_cap;

    for (x = u; (p = nodes[x].parent) != IB_ROOT; x = arcs[p].head) {
        sp = arcs[p].aux;
        if (arcs[sp].r_cap < d) d = arcs[sp].r_cap;
    }
    if (nodes[x].tr_cap < d) d = nodes[x].tr_cap;
    for (x = v; (p = nodes[x].parent) != IB_ROOT; x = arcs[p].head)
        if (arcs[p].r_cap < d) d = arcs[p].r_cap;
    if (-nodes[x].tr_cap < d) d = -nodes[x].tr_cap;
    if (d == GCUT_INF) return GCUT_EINFINITE;

    arcs[a].r_cap -= d;
    arcs[arcs[a].aux].r_cap += d;
    for (x = u; (p = nodes[x].parent) != IB_ROOT; x = arcs[p].head) {
        sp = arcs[p].aux;
        arcs[sp].r_cap -= d;
        arcs[p].r_cap += d;
        if (arcs[sp].r_cap == 0) orphan_path_s(s, x);
    }
    nodes[x].tr_cap -= d;
    if (nodes[x].tr_cap == 0) orphan_path_s(s, x);
    for (x = v; (p = nodes[x].parent) != IB_ROOT; x = arcs[p].head) {
        arcs[p].r_cap -= d;
        arcs[arcs[p].aux].r_cap += d;
        if (arcs[p].r_cap == 0) orphan_path_t(s, x);
    }
    nodes[x].tr_cap += d;
    if (nodes[x].tr_cap == 0) orphan_path_t(s, x);
    s->flow += d;
    s->n_aug++;
    return GCUT_OK;
}

/* ---- growth passes ------------------------------------------------------------ */

/* One growth pass of forest t (0: S, labels > 0; 1: T, labels < 0, sg their
 * sign): every node of its frontier (level D = ds + 1 or dt + 1) scans its
 * arcs; a free neighbour joins at level D + 1, one of the other forest gives
 * an augmenting path.  The residual that counts is the arc's own for S (flow
 * v -> w) and its sister's for T (flow w -> v); T skips its own neighbours
 * before reading it (the sister lies in w's range: one cache line fewer). */
static gcut_status pass_one(ib *s, const int t)
{
    ib_node *nodes = s->nodes;
    ib_arc *arcs = s->arcs;
    ib_list *cur = t ? &s->t_cur : &s->s_cur, *next = t ? &s->t_next : &s->s_next;
    const gcut_index sg = t ? -1 : 1;
    gcut_index v, a, end, w, ra, D, D1, h;
    gcut_status st;

    *cur = *next;
    next->a = s->spare;
    next->count = 0;
    D = t ? ++s->dt : ++s->ds;
    D1 = D + 1;
    for (h = 0; h < cur->count; h++) {
        v = cur->a[h];
        if (t) nodes[v].changed = 0; /* out of the T lists */
        else nodes[v].is_sink = 0;   /* out of the S lists */
        if (nodes[v].dist != sg * D) {
            if (nodes[v].dist == sg * D1) { if (t) push_t(s, v); else push_s(s, v); }
            continue;
        }
        end = nodes[v + 1].first;
        for (a = nodes[v].first; a < end; a++) {
            w = arcs[a].head;
            if (t && nodes[w].dist < 0) continue;
            ra = t ? arcs[a].aux : a;
            if (arcs[ra].r_cap == 0) continue;
            if (nodes[w].dist == 0) {
                nodes[w].dist = sg * D1;
                nodes[w].parent = arcs[a].aux;
                nodes[w].next = arcs[a].aux;
                if (t) push_t(s, w); else push_s(s, w);
            } else if (sg * nodes[w].dist < 0) {
                st = t ? augment(s, w, ra, v) : augment(s, v, a, w);
                if (st != GCUT_OK) return st;
                adopt(s);
                if (nodes[v].dist != sg * D) break;
                a--; /* the same arc again: it may still have residual capacity */
            }
        }
    }
    s->spare = cur->a;
    return GCUT_OK;
}

/* ---- copy in / out ---------------------------------------------------------------- */

/* CSR copy of the graph's arcs in the EDGE (linked) form, and back: arcs 2e
 * and 2e + 1 are sisters, the tail of arc a is the head of a ^ 1.  A counting
 * sort by tail in one sequential pass over the edges; the write-back repeats
 * the same placement (the FIFO array serves as the fill cursor both times).
 * The nodes' firsts are the copy's during the solve; the list heads are kept
 * in lfirst and put back.  In the CSR form (g->rt_csr or g->csr) the solve
 * works on the graph's arcs and none of this is needed. */
static void copy_in(ib *s)
{
    gcut_graph *g = s->g;
    const gcut__arc *ga = g->arcs;
    ib_node *nodes = s->nodes;
    ib_arc *arcs = s->arcs;
    gcut_index *fill = s->fifo; /* fill cursors (the FIFO is not in use yet) */
    gcut_index n = s->n, m = s->m, i, a, k, p, q, ti, tj;

    if (s->in_place) return;
    for (i = 0; i <= n; i++) s->lfirst[i] = nodes[i].first;
    for (i = 0; i < n; i++) fill[i] = 0;
    for (a = 0; a < m; a++) fill[ga[a].head]++; /* in-degree == out-degree */
    for (i = 0, k = 0; i < n; i++) {
        nodes[i].first = k;
        k += fill[i];
        fill[i] = nodes[i].first;
    }
    nodes[n].first = k;
    for (a = 0; a < m; a += 2) {
        tj = ga[a].head; /* arc a: ti -> tj */
        ti = ga[a + 1].head;
        p = fill[ti]++;
        q = fill[tj]++;
        arcs[p].head = tj; arcs[p].aux = q; arcs[p].r_cap = ga[a].r_cap;
        arcs[q].head = ti; arcs[q].aux = p; arcs[q].r_cap = ga[a + 1].r_cap;
    }
}

static void write_back_arcs(ib *s)
{
    gcut__arc *ga = s->g->arcs;
    ib_node *nodes = s->nodes;
    const ib_arc *arcs = s->arcs;
    gcut_index *fill = s->fifo; /* no longer in use */
    gcut_index n = s->n, m = s->m, i, a;
    if (s->in_place) return;
    for (i = 0; i < n; i++) fill[i] = nodes[i].first;
    for (a = 0; a < m; a += 2) {
        ga[a].r_cap = arcs[fill[ga[a + 1].head]++].r_cap;
        ga[a + 1].r_cap = arcs[fill[ga[a].head]++].r_cap;
    }
    for (i = 0; i <= n; i++) nodes[i].first = s->lfirst[i];
}

/* The node fields back as BK leaves them; the cut as BK marks it: sink side =
 * in the (closed) T forest. */
static void write_back(ib *s)
{
    ib_node *nodes = s->nodes;
    gcut_index n = s->n, i;

    for (i = 0; i < n; i++) {
        ib_node *p = &nodes[i];
        if (p->dist < 0) {
            p->parent = GCUT__TERMINAL;
            p->is_sink = 1;
        } else {
            p->parent = GCUT__NONE;
            p->is_sink = 0;
        }
        p->next = GCUT__NONE;
        p->changed = 0;
        p->ts = 0;
        p->dist = 0;
    }
    write_back_arcs(s);
}

#ifdef GCUT_ALT_STRICT
/* Tests: T must be closed (every residual arc into T starts in T) and hold
 * every node with tr_cap < 0, and no node of T may have tr_cap > 0. */
static int closed_t(const ib *s)
{
    gcut_index i, a;
    for (i = 0; i < s->n; i++) {
        const ib_node *p = &s->nodes[i];
        if (p->tr_cap < 0 && s->nodes[i].dist >= 0) return 0;
        if (s->nodes[i].dist >= 0) continue;
        if (p->tr_cap > 0) return 0;
        for (a = p->first; a < s->nodes[i + 1].first; a++)
            if (s->arcs[s->arcs[a].aux].r_cap > 0 && s->nodes[s->arcs[a].head].dist >= 0)
                return 0;
    }
    return 1;
}
#endif

/* ---- the solver --------------------------------------------------------------------- */

gcut_status gcut__maxflow_eibfs(gcut_graph *g, int flags, double *flow_out)
{
    ib s;
    gcut_index n = g->n_nodes, m = 2 * g->n_edges, i, *work = NULL;
    size_t nn = n > 0 ? (size_t)n : 1, ab, wb;
    gcut_status st;
    int s_closed = 0;

    (void)flags; /* REUSE_TREES: see the file comment */
    s.g = g;
    s.n = n;
    s.m = m;
    s.nodes = g->nodes;
    s.arcs = NULL;
#ifdef GCUT_ARCS_CSR
    s.in_place = g->csr;
#else
    s.in_place = g->rt_csr || g->csr;
#endif
    /* one block: three frontier-list arrays and the orphan FIFO (also the fill
       cursors of the CSR copy), n each; the list heads (n + 1) for a copy */
    if (gcut__mul_size(m > 0 ? (size_t)m : 1, sizeof(ib_arc), &ab) != 0 ||
        nn > ((size_t)-1 - 1) / 5 ||
        gcut__mul_size(4 * nn + (s.in_place ? 0 : nn + 1), sizeof(gcut_index), &wb) != 0)
        return gcut__fail(g->errmsg, GCUT_EOVERFLOW, "maxflow (eibfs): graph size overflows size_t");
    st = gcut__graph_realloc(g, (void **)&work, 0, wb, "maxflow (eibfs)");
    if (s.in_place) s.arcs = g->arcs;
    else if (st == GCUT_OK) st = gcut__graph_realloc(g, (void **)&s.arcs, 0, ab, "maxflow (eibfs)");
    if (st != GCUT_OK) {
        if (work != NULL) gcut__free(&g->mem, work, wb);
        return st;
    }
    s.s_next.a = work;
    s.t_next.a = work + nn;
    s.spare = work + 2 * nn;
    s.fifo = work + 3 * nn;
    s.lfirst = s.in_place ? NULL : work + 4 * nn;
    s.s_next.count = s.t_next.count = 0;
    s.s_cur = s.s_next;
    s.t_cur = s.t_next;
    s.path = g->orph;
    s.ps = 0;
    s.pt = n;
    s.f_head = s.f_count = 0;
    s.flow = g->flow;
    s.n_aug = s.n_orphans = 0;
    copy_in(&s);

    s.ds = s.dt = 0;
    for (i = 0; i < n; i++) {
        ib_node *p = &s.nodes[i];
        p->is_sink = p->changed = 0;
        if (p->tr_cap > 0) {
            p->dist = 1;
            p->parent = IB_ROOT;
            p->next = p->first;
            push_s(&s, i);
        } else if (p->tr_cap < 0) {
            p->dist = -1;
            p->parent = IB_ROOT;
            p->next = p->first;
            push_t(&s, i);
        } else {
            p->dist = 0;
            p->parent = IB_NONE;
        }
    }

    st = GCUT_OK;
    for (;;) {
        if (s.t_next.count == 0) break; /* T closed: maximum flow */
        if (s.s_next.count == 0) s_closed = 1;
        if (!s_closed && s.ds <= s.dt) st = pass_one(&s, 0);
        else st = pass_one(&s, 1);
        if (st != GCUT_OK) break;
    }
#ifdef GCUT_ALT_STRICT
    if (st == GCUT_OK && !closed_t(&s))
        st = gcut__fail(g->errmsg, GCUT_EINVAL, "maxflow (eibfs): internal: T not closed at the end");
#endif
    write_back(&s);
    gcut__free(&g->mem, work, wb);
    if (!s.in_place) gcut__free(&g->mem, s.arcs, ab);
    g->q1_first = g->q1_last = g->q2_first = g->q2_last = GCUT__NONE;
    g->n_changed = 0;
    g->flow = s.flow;
    g->n_aug = s.n_aug;
    g->n_orphans = s.n_orphans;
    g->solved = 0; /* no BK trees: a REUSE_TREES re-solve starts fresh */
    if (st == GCUT_EINFINITE)
        return gcut__fail(g->errmsg, GCUT_EINFINITE,
                          "maxflow: an infinite-capacity path joins source and sink");
    if (st != GCUT_OK) return st;
    g->ever_solved = 1;
    if (flow_out != NULL) *flow_out = s.flow;
    return GCUT_OK;
}
