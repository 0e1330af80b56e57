/*
 * opt_internal.h -- helpers shared by the optional modules (libgc/opt/): temporary
 * "shadow" graphs in CSR form that the BK core can solve directly.  Not API.
 */
#ifndef GCUT_OPT_INTERNAL_H
#define GCUT_OPT_INTERNAL_H

#include "graph_internal.h"
#include "gcut_opt.h"

/* A temporary CSR graph whose arrays are allocated through the parent's counting
 * allocator (so GCUT_OPT_MEMORY_LIMIT covers them).  Only the fields the BK solver
 * uses are set. */
typedef struct gcut__shadow {
    gcut_graph g;
    size_t bytes;
} gcut__shadow;

/* Allocate nodes (n + 1), arcs (m) and the orphan buffer; message in parent->errmsg. */
gcut_status gcut__shadow_alloc(gcut_graph *parent, gcut__shadow *sh, gcut_index n,
                               gcut_index m);
void gcut__shadow_free(gcut_graph *parent, gcut__shadow *sh);

/* Node-contiguous arcs (CSR: node i's arcs are arcs[first[i] .. first[i+1]), aux = the
 * sister): the runtime CSR form of the default build (g->rt_csr), every graph of a
 * -DGCUT_ARCS_CSR build once finalized.  Else the linked form (aux = next arc of the
 * tail, sister = a ^ 1).  The macros below handle both, so the optional modules can
 * walk a graph without converting it (gcut__graph_finalize). */
#ifndef GCUT_ARCS_CSR
#define GCUT__OPT_CSR(g) ((g)->rt_csr)
#else
#define GCUT__OPT_CSR(g) ((g)->csr)
#endif
/* Sister and tail of arc a of g (either form). */
#define GCUT__OPT_SIS(g, a) (GCUT__OPT_CSR(g) ? (g)->arcs[a].aux : GCUT__SISTER((g)->arcs, a))
#define GCUT__OPT_TAIL(g, a) ((g)->arcs[GCUT__OPT_SIS(g, a)].head)
/* for (a = first arc of i; more; next) in either form (end: the range end, or
   GCUT__NONE for the linked form) */
#define GCUT__FOR_ARCS(g, i, a, end)                                                        \
    for ((a) = (g)->nodes[i].first,                                                         \
        (end) = GCUT__OPT_CSR(g) ? (g)->nodes[(i) + 1].first : GCUT__NONE;                 \
         (a) != (end); (a) = GCUT__OPT_CSR(g) ? (a) + 1 : (g)->arcs[a].aux)

/* Fill an allocated shadow (nodes n_new, arcs 2 * ne) from g, in the arc layout the
 * core was built with.  New node k is g's node inv[k] (inv == NULL: node k + off);
 * nmap[old] is the new id of an old node (nmap == NULL: old - off).  elist lists the
 * ne edges to copy as one arc of each sister pair, in the order wanted.  amap (2*ne)
 * receives the g arc of every shadow arc.  Allocates nothing (threads may call it). */
void gcut__shadow_fill(const gcut_graph *g, gcut__shadow *sh, const gcut_index *nmap,
                       const gcut_index *inv, gcut_index off, const gcut_index *elist,
                       gcut_index ne, gcut_index *amap);
/* Write the shadow's residuals, terminal residuals and trees back into g. */
void gcut__shadow_writeback(gcut_graph *g, const gcut__shadow *sh, const gcut_index *inv,
                            gcut_index off, const gcut_index *amap, int keep_ts);

/* Allocate/free a plain array through the parent (GCUT_ENOMEM / GCUT_ELIMIT). */
gcut_status gcut__opt_alloc(gcut_graph *parent, void **p, size_t n, size_t size,
                            const char *what);
void gcut__opt_free(gcut_graph *parent, void *p, size_t n, size_t size);

/* Make g walkable by the macros above: a no-op in the default build (both forms are);
 * -DGCUT_ARCS_CSR builds finalize (EDGE form -> CSR).  Failure as gcut__graph_finalize. */
gcut_status gcut__opt_walkable(gcut_graph *g);

/* Wall-clock seconds (CLOCK_MONOTONIC). */
double gcut__opt_now(void);

/* Two-thread solve (parallel.c): *used = threads that solved (1 when it fell back to
   the serial solve), *extra = temporary bytes it allocated. */
gcut_status gcut__parallel(gcut_graph *g, int threads, double *flow, int *used, double *extra);

/* Permutations (order.c).  perm[i] = new id of node i.  g in either arc form. */
gcut_status gcut__order_compute(gcut_graph *g, int order, gcut_index *perm, int *used);
/* Bytes SuiteSparse allocates with its own malloc (not the graph's allocator) inside
   the AMD / METIS ordering of a graph of n nodes and m arcs, an upper estimate (AMD
   User Guide: about 2.4 m + 8 n integers, measured 2.5 m + 8 n; METIS through CHOLMOD: the pattern copy plus
   the METIS graph and its work arrays), plus the arrays order.c allocates itself.
   order.c counts it against GCUT_OPT_MEMORY_LIMIT before the call; the planner
   (opt.c) uses the same figure.  0 for other orders. */
double gcut__order_ss_bytes(int order, double n, double m);
/* Does AUTO reorder this graph?  (sampled arc spans) */
int gcut__order_auto_wants(const gcut_graph *g);

#endif /* GCUT_OPT_INTERNAL_H */
