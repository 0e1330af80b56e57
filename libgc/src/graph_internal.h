/*
 * graph_internal.h -- the gcut_graph structure shared by graph.c (API, storage,
 * checks), maxflow_bk.c (Boykov-Kolmogorov) and any further max-flow algorithm
 * (maxflow_alt.c).  Not API.
 *
 * Storage (with -DGCUT_ARCS_CSR; the default layout keeps the EDGE form, see
 * "Arc iteration" below) has two forms:
 *
 *  EDGE form (g->csr == 0; while the graph is being built).  Edge e owns arcs
 *    2e (i->j) and 2e+1 (j->i): sister(a) == a ^ 1 and the tail of arc a is
 *    arcs[a ^ 1].head.  node.first and arc.aux are unused.
 *
 *  CSR form (g->csr == 1; made by gcut__graph_finalize at the first maxflow).
 *    Arcs are sorted by tail: the arcs leaving node i are
 *    arcs[nodes[i].first .. nodes[i+1].first) (nodes[n] is a sentinel), and
 *    arc.aux is the index of the sister arc.  edge_pos[e] is the position of
 *    edge e's forward arc (i->j); its reverse is arcs[edge_pos[e]].aux.
 *    Adding an edge in CSR form converts back to EDGE form (gcut__graph_unfinalize).
 *
 * Flow state (both forms), the "cut identity": for every s-t cut X,
 *    original_cut(X) == g->flow + residual_cut(X),
 * where the residual graph has arc capacities arcs[a].r_cap, a source->i
 * capacity max(tr_cap,0) and an i->sink capacity max(-tr_cap,0).  Every call
 * that changes capacities keeps this identity (see add_tweights in graph.c), so
 * a solve may start from any state and its final g->flow is the minimum cut.
 */
#ifndef GCUT_GRAPH_INTERNAL_H
#define GCUT_GRAPH_INTERNAL_H

#include "gcut_internal.h"

/* Runtime CSR form of the default build (g->rt_csr == 1).  The default build can
 * also hold its arcs in the CSR form above (node-contiguous, arc.aux = sister,
 * edge_pos), made by gcut__graph_to_csr when the whole graph is known before the
 * solve (the DIMACS reader).  The BK solver (maxflow_bk.c, compiled for both
 * forms) and graph.c handle it; the GCUT__ARC_* / GCUT__SISTER macros below
 * describe the linked form only, so any other code walking arcs must call
 * gcut__graph_finalize first, which turns the runtime CSR form back into the
 * linked one (a no-op when linked).  Adding edges does the same. */

/* Arc iteration.  Two layouts (compile time):
 *  default ("linked"): EDGE form only, never converted -- arc.aux links the
 *    arcs leaving a node (list head node.first, end GCUT__NONE), sister(a) ==
 *    a ^ 1.  No conversion cost at the first solve, 16 bytes per arc.
 *  -DGCUT_ARCS_CSR: the CSR form described above (arcs of a node contiguous,
 *    sister stored in arc.aux, edge_pos); its solve is faster on some graphs but
 *    the conversion at the first solve costs more than it saves on 2-D grids
 *    (tests/core/bench_vs_pymaxflow.py), so it is not the default. */
#ifndef GCUT_ARCS_CSR
#define GCUT__SISTER(arcs, a) ((a) ^ 1)
#define GCUT__ARCS_END(nodes, i) GCUT__NONE
#define GCUT__ARC_MORE(a, end) ((a) != (end))
#define GCUT__ARC_NEXT(arcs, a) ((arcs)[a].aux)
#else
#define GCUT__SISTER(arcs, a) ((arcs)[a].aux)
#define GCUT__ARCS_END(nodes, i) ((nodes)[(i) + 1].first)
#define GCUT__ARC_MORE(a, end) ((a) < (end))
#define GCUT__ARC_NEXT(arcs, a) ((a) + 1)
#endif

/* Special values of node.parent. */
#define GCUT__NONE     (-1) /* free node: in no search tree                    */
#define GCUT__TERMINAL (-2) /* child of its terminal (source if !is_sink)       */
#define GCUT__ORPHAN   (-3) /* in a tree, parent link lost, waiting for adoption */

typedef struct gcut__arc {
    gcut_index head;  /* node the arc points to                                   */
    gcut_index aux;   /* default layout: next arc leaving the same tail (GCUT__NONE
                         ends the list); CSR form: index of the sister arc     */
    double r_cap;     /* residual capacity, >= 0 (GCUT_INF allowed)               */
} gcut__arc;          /* 16 bytes (24 with GCUT_INDEX64)                          */

typedef struct gcut__node {
    double tr_cap;     /* residual terminal capacity: > 0 from the source, < 0 to
                          the sink (the two t-links are collapsed into one value) */
    gcut_index first;  /* default layout: first arc leaving the node (list through
                          arc.aux).  -DGCUT_ARCS_CSR: CSR form: first arc of the
                          range ending at nodes[i+1].first; EDGE form: out-degree */
    gcut_index parent; /* arc from this node to its parent in its search tree
                          (tree S: flow goes parent->node through sister(parent);
                          tree T: node->parent through parent), or GCUT__NONE /
                          GCUT__TERMINAL / GCUT__ORPHAN                          */
    gcut_index next;   /* next node in the active queue (itself if last), or
                          GCUT__NONE if not queued.  Between solves the queue Q2
                          holds exactly the nodes marked changed                 */
    gcut_index dist;   /* DIST: distance estimate to the terminal (thesis 5.2.5) */
    int ts;            /* TS: timestamp of dist (<= g->time)                     */
    unsigned char is_sink; /* tree membership when parent != GCUT__NONE: 0 S, 1 T */
    unsigned char changed; /* marked for the next GCUT_REUSE_TREES solve         */
} gcut__node;          /* 32 bytes (48 with GCUT_INDEX64)                        */

struct gcut_graph {
    gcut__mem mem;                 /* counting allocator; mem.limit = option   */
    char errmsg[GCUT_ERRMSG_SIZE]; /* last failure ("" if none)                 */

    gcut__node *nodes;   /* n_nodes + 1 entries used (sentinel), node_cap allocated */
    gcut_index n_nodes, node_cap;
    gcut__arc *arcs;     /* 2 * n_edges used, arc_cap allocated                   */
    gcut_index n_edges, arc_cap;
    gcut_index max_span; /* >= |i - j| of every edge (i, j): node-id locality, used by
                            libgc/opt/parallel.c to skip nodes far from a block border */
    double *ecap;        /* per edge: the caller's capacity of arc i->j; when that is
                            infinite (r_cap of the arc is then GCUT_INF too), the
                            capacity of j->i.  The other one is derived from the
                            invariant r(i->j) + r(j->i) == cap + rev             */
    gcut_index ecap_cap;
    gcut_index *edge_pos;/* CSR form only: see above; NULL or stale in EDGE form  */
    gcut_index edge_pos_cap;
    int csr;             /* -DGCUT_ARCS_CSR builds: 1 in CSR form (solver-ready).
                            Default layout: unused by the core (0); the optional
                            modules set it on their temporary graphs            */
    int rt_csr;          /* default build: 1 while the arcs are in the runtime CSR
                            form (see above); always 0 in -DGCUT_ARCS_CSR builds */

    /* solver state */
    gcut_index *orph;    /* orphan buffer, orph_cap >= n_nodes entries            */
    gcut_index orph_cap;
    gcut_index q1_first, q1_last, q2_first, q2_last; /* active queues (GCUT__NONE empty) */
    int time;            /* TIME counter of the marking heuristic                */
    int time_limit;      /* renormalise TS when time reaches this (tests lower it) */
    double flow;         /* see the cut identity above                           */
    int solved;          /* trees are valid (last maxflow completed); then all
                            next == GCUT__NONE except the changed nodes in Q2   */
    int ever_solved;     /* a maxflow has completed once: negative t-deltas allowed */
    int auto_few_t;      /* AUTO's many-layer test (few nodes with a t-link) as read before
                            the first solve, -1 not read: after a solve most residual
                            t-links are 0 and would read as layered (maxflow_alt.c) */
    int cut_stale;       /* the last maxflow failed with GCUT_EINFINITE: the search trees
                            are half-built, no cut until a maxflow succeeds */
    int inf_flow;        /* a node got infinite source and sink capacity         */
    gcut_index n_changed; /* nodes marked since the last solve (statistics)     */

    /* exactness of integer-valued inputs (GCUT_EXACT_LIMIT) */
    int all_int;         /* every capacity given so far is integer-valued (or inf) */
    double t_abs_sum;    /* sum of |finite terminal deltas| (bounds |flow|, |tr_cap|) */

    /* options */
    double max_nodes, max_arcs;
    int algorithm, order, threads, preflow;

    /* set by the DIMACS reader (dimacs.c): node count, source and sink ids; 0 if
       the graph was not read from DIMACS */
    long dimacs_n, dimacs_s, dimacs_t;

    /* statistics of the last solve */
    long n_aug, n_orphans;
    double pre_flow;     /* flow the chain pre-flow delivered (maxflow_preflow.c), 0 if none */
};

/* Make the arcs the layout the GCUT__ARC_* macros describe: CSR form in
 * -DGCUT_ARCS_CSR builds (no-op if already); in the default build the linked
 * form (converting back from the runtime CSR form, else nothing).
 * GCUT_ENOMEM/GCUT_ELIMIT with the graph unchanged on failure. */
gcut_status gcut__graph_finalize(gcut_graph *g);
/* Node-contiguous arcs for the BK solver: the runtime CSR form in the default
 * build (trees and flows kept), gcut__graph_finalize in -DGCUT_ARCS_CSR builds.
 * Failure as gcut__graph_finalize (the graph stays usable, linked). */
gcut_status gcut__graph_to_csr(gcut_graph *g);
/* Chain pre-flow before a fresh BK solve (maxflow_preflow.c): pushes flow along
 * the chains i, i+o, i+2o, ... (o = 1 and the grid width) of a node-contiguous
 * graph with integer capacities.  force == 0: only where GCUT_PREFLOW_AUTO's rule
 * holds.  Leaves a feasible flow (g->flow grows by what it delivered); skips
 * (returns 0, nothing changed) when the graph does not qualify or its temporary
 * arrays cannot be allocated.  Returns 1 if flow was pushed. */
int gcut__preflow_chains(gcut_graph *g, int force);
/* Release unused arc/capacity reserve (best effort; the graph is unchanged). */
void gcut__graph_shrink(gcut_graph *g);
/* Ensure the solver buffers (orph) fit n_nodes. */
gcut_status gcut__graph_solver_buffers(gcut_graph *g);

/* The Boykov-Kolmogorov max-flow (maxflow_bk.c).  Requires gcut__graph_finalize
 * and gcut__graph_solver_buffers to have succeeded.  flags: 0 or GCUT_REUSE_TREES (only honoured when g->solved).  On
 * GCUT_OK sets g->flow, g->solved = g->ever_solved = 1 and *flow. */
gcut_status gcut__maxflow_bk(gcut_graph *g, int flags, double *flow);

/* A second algorithm (maxflow_alt.c), same contract as gcut__maxflow_bk; it
 * fails with GCUT_EUNSUPPORTED when not built in.  gcut__maxflow_choose picks
 * GCUT_ALGO_BK or GCUT_ALGO_EIBFS for GCUT_ALGO_AUTO from the graph's shape; it
 * writes only g->auto_few_t (its look at the t-links, remembered before the first
 * solve). */
gcut_status gcut__maxflow_alt(gcut_graph *g, int flags, double *flow);
int gcut__maxflow_choose(gcut_graph *g, int flags);
/* Why: GCUT__ALT_NO (BK), GCUT__ALT_STRONG (many-layer or >= 18 arcs per node: EIBFS
 * whatever else is asked) or GCUT__ALT_DENSE (only the 5..18 arcs per node rule: EIBFS
 * for a plain serial solve, but libgc/opt's node ordering and threads, built on BK,
 * go first where they apply). */
#define GCUT__ALT_NO     0
#define GCUT__ALT_DENSE  1
#define GCUT__ALT_STRONG 2
int gcut__maxflow_choose_why(gcut_graph *g, int flags);

/* The core's own solve (graph.c), without the optional module's ordering and
 * threads; libgc/opt calls this one to avoid recursion. */
gcut_status gcut__graph_maxflow_serial(gcut_graph *g, int flags, double *flow);
#ifdef GCUT_HAVE_OPT
/* libgc/opt: whether GCUT_OPT_ORDER / GCUT_OPT_THREADS ask for its solve. */
int gcut__opt_wants(const gcut_graph *g, int flags);
gcut_status gcut__opt_maxflow(gcut_graph *g, int flags, double *flow);
#endif

/* Internal consistency check of the storage and trees (tests): 0 if OK, else
 * writes a description into g->errmsg and returns -1. */
int gcut__graph_check(gcut_graph *g);

/* A node with terminal capacity tr_cap, arc-list head `first` and no search-tree
 * state (not in a tree, not queued, not changed).  graph.c, libgc/opt. */
void gcut__node_init(gcut__node *p, double tr_cap, gcut_index first);

/* The result of a public maxflow call, noted in g (cut_stale); returns st. */
gcut_status gcut__graph_solved_as(gcut_graph *g, gcut_status st);

/* Allocation helpers distinguishing the memory limit (GCUT_ELIMIT) from a
 * failed allocation (GCUT_ENOMEM).  *p is untouched on failure. */
gcut_status gcut__graph_realloc(gcut_graph *g, void **p, size_t old_n, size_t new_n,
                                const char *what);

#endif /* GCUT_GRAPH_INTERNAL_H */
