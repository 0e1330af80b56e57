/*
 * gcut_graph.h -- s-t max-flow / min-cut graphs (part of gcut.h; include gcut.h).
 *
 * Algorithm: Boykov-Kolmogorov (Kolmogorov's thesis ch. 5, sec. 5.2), with tree
 * reuse for dynamic re-solves (Kohli & Torr, ICCV 2005).  Optional alternatives
 * (GCUT_ALGO_*), node ordering and two-thread solving are selected by options.
 *
 * Value types: capacities and flows are doubles (see gcut.h): integer-valued
 * inputs are exact; the calls below return GCUT_EOVERFLOW instead of losing
 * exactness (per edge cap + rev < 2^53, sum of |terminal capacities| < 2^53).
 *
 * Memory (32-bit ids): 32 bytes per node and 16 per arc (two arcs per edge), plus
 * 8 per edge for the caller's capacity and 4 per node for the solver's orphan
 * buffer: 36 B/node + 40 B/edge.  With GCUT_INDEX64: 48 + 8 per node, 56 per
 * edge.  (Kolmogorov's maxflow 3.0x on LP64 with double capacities: 48 B/node,
 * 64 B/edge.)  gcut_graph_estimate_bytes() gives the exact formula.
 *
 * Limits: ids are gcut_index; nodes < GCUT_INDEX_MAX - 1, arcs (2 * edges) <
 * GCUT_INDEX_MAX - 1 (2^31 - 2 with 32-bit ids; use make INDEX64=1 beyond).
 * GCUT_OPT_MAX_NODES / MAX_ARCS / MEMORY_LIMIT lower them (GCUT_ELIMIT).
 */
#ifndef GCUT_GRAPH_H
#define GCUT_GRAPH_H

#ifdef __cplusplus
extern "C" {
#endif

typedef struct gcut_graph gcut_graph;

/* Node sides of the minimum cut. */
#define GCUT_SOURCE 0
#define GCUT_SINK   1

/* Flags for gcut_graph_maxflow. */
#define GCUT_REUSE_TREES 1  /* re-solve from the previous flow and search trees;
                               only nodes changed since (or marked) are revisited.
                               The result equals a fresh solve's flow value. */

/* Options (gcut_graph_set_option / get_option).  Key + value so new options never
 * change the ABI.  Values are doubles; integer options are rounded. */
#define GCUT_OPT_MAX_NODES    1  /* refuse to grow past this many nodes (default: index limit) */
#define GCUT_OPT_MAX_ARCS     2  /* refuse to grow past this many arcs  (default: index limit) */
#define GCUT_OPT_MEMORY_LIMIT 3  /* bytes of the graph's arrays (not the handle itself); 0 =
                                    none.  Growth beyond fails with GCUT_ELIMIT             */
#define GCUT_OPT_ALGORITHM    4  /* GCUT_ALGO_* (default GCUT_ALGO_AUTO: BK, or the
                                    incremental-BFS solver on the graph shapes where it
                                    was measured faster, see libgc/src/maxflow_alt.c); a
                                    value not built in fails at maxflow (GCUT_EUNSUPPORTED) */
#define GCUT_OPT_ORDER        5  /* GCUT_ORDER_* node renumbering before solving (default
                                    AUTO); applied by gcut_graph_maxflow when the library
                                    is built with libgc/opt (gcut_opt.h)                  */
#define GCUT_OPT_THREADS      6  /* threads for a fresh solve (default 1; 2 = two-thread
                                    BK, gcut_opt.h); applied by gcut_graph_maxflow        */
#define GCUT_OPT_PREFLOW      7  /* GCUT_PREFLOW_*: flow pushed along the rows and columns
                                    of a grid-ordered graph before a fresh serial BK solve
                                    (default AUTO: alpha-expansion-like graphs, see
                                    libgc/src/maxflow_preflow.c).  Same result either way */

#define GCUT_ALGO_AUTO 0
#define GCUT_ALGO_BK   1
#define GCUT_ALGO_EIBFS 2 /* or another second algorithm; GCUT_EUNSUPPORTED if not built */

#define GCUT_ORDER_NONE 0
#define GCUT_ORDER_AUTO 1
#define GCUT_ORDER_BFS  2  /* reverse Cuthill-McKee-like BFS order (core, no package)  */
#define GCUT_ORDER_AMD  3  /* SuiteSparse AMD (optional module)                          */
#define GCUT_ORDER_METIS 4 /* SuiteSparse CHOLMOD nested dissection (optional module)    */

#define GCUT_PREFLOW_AUTO   0 /* where measured to pay: node-contiguous integer graphs with
                                 <= 4.5 arcs per node and weak t-links                    */
#define GCUT_PREFLOW_NONE   1
#define GCUT_PREFLOW_CHAINS 2 /* whenever the graph is node-contiguous (DIMACS reader,
                                 in-place move graphs) with integer capacities            */

/* Create an empty graph.  node_hint/edge_hint are only hints (0 is fine): they
 * reserve memory (GCUT_ENOMEM if that fails).  a == NULL: malloc. */
GCUT_API gcut_status gcut_graph_create(gcut_graph **out, gcut_index node_hint,
                                       gcut_index edge_hint, const gcut_allocator *a);
GCUT_API void gcut_graph_free(gcut_graph *g);

/* Message of the last failure on g ("" if none).  Never NULL; valid until the
 * next call on g.  gcut_graph_errmsg(NULL) returns a static text. */
GCUT_API const char *gcut_graph_errmsg(const gcut_graph *g);

GCUT_API gcut_status gcut_graph_set_option(gcut_graph *g, int option, double value);
GCUT_API gcut_status gcut_graph_get_option(const gcut_graph *g, int option, double *value);

/* Add n nodes; their ids are first..first+n-1 (first may be NULL). */
GCUT_API gcut_status gcut_graph_add_nodes(gcut_graph *g, gcut_index n, gcut_index *first);
GCUT_API gcut_index  gcut_graph_node_count(const gcut_graph *g);
GCUT_API gcut_index  gcut_graph_edge_count(const gcut_graph *g);

/* Edge i->j with capacity cap and j->i with capacity rev (both >= 0, not NaN; may
 * be GCUT_INF).  i == j is a no-op (no edge id is assigned: *edge = -1).
 * *edge (may be NULL) receives the edge id, 0..edge_count-1, in call order.
 * Errors: GCUT_ERANGE (id), GCUT_EINVAL (NaN/negative), GCUT_EOVERFLOW (exactness,
 * index range), GCUT_ELIMIT, GCUT_ENOMEM; the graph is unchanged on failure.
 * May be called after a maxflow: the end nodes are then marked changed. */
GCUT_API gcut_status gcut_graph_add_edge(gcut_graph *g, gcut_index i, gcut_index j,
                                         double cap, double rev, gcut_index *edge);
/* Bulk form: n edges, arrays of length n.  All are checked before any is added;
 * loops (i[k] == j[k]) are skipped and get no id, the others get consecutive ids. */
GCUT_API gcut_status gcut_graph_add_edges(gcut_graph *g, size_t n, const gcut_index *i,
                                          const gcut_index *j, const double *cap,
                                          const double *rev);

/* Grid edges in one call (PyMaxflow's add_grid_edges, vectorised in C).
 * The grid is nodes first .. first+n-1 in row-major (C) order of shape[0..ndim)
 * (ndim 1..3, n = prod(shape), shape[d] >= 0); offsets holds n_offsets
 * ndim-tuples (offsets[k*ndim + d]), none all zero.  For every offset k and
 * every grid position p whose neighbour q = p + offset_k is inside the grid
 * (no wrap-around), an edge first+p -> first+q gets capacity cap[k*n + p] and
 * the reverse capacity rev[k*n + p] (rev NULL: the same as cap, symmetric).
 * Entries of positions whose neighbour is outside are never read.
 * Edge ids: consecutive from edge_count, offset by offset (k = 0 first), inside
 * an offset in row-major order of p -- the order of the equivalent
 * gcut_graph_add_edges call, so the ids are those it would give.  With
 * GCUT_GRID_SKIP_ZERO in flags, pairs with cap == rev == 0 add no edge (and
 * get no id; the later ones close up): only use it when no caller needs the
 * ids by that formula.  Everything is checked before anything is added:
 * GCUT_EINVAL (ndim, shape, NULL arrays, zero offset, unknown flags, NaN or
 * negative capacity -- the message names offset k and position p),
 * GCUT_ERANGE (grid nodes not in the graph), GCUT_EOVERFLOW (exactness as
 * add_edge, index range), GCUT_ELIMIT, GCUT_ENOMEM; the graph is unchanged on
 * failure.  May be called after a maxflow (the end nodes are marked changed). */
#define GCUT_GRID_SKIP_ZERO 1
GCUT_API gcut_status gcut_graph_add_grid_edges(gcut_graph *g, gcut_index first, int ndim,
                                               const gcut_index *shape, int n_offsets,
                                               const int *offsets, const double *cap,
                                               const double *rev, int flags);

/* The same grid edges with PyMaxflow's weights x structure capacities, without
 * a per-offset capacity array: the edge of offset k at position p gets capacity
 * weights[p] * scale[k] and reverse capacity weights[p] * rev_scale[k]
 * (weights NULL: all 1; scale NULL: all 1; rev_scale NULL: the same as scale,
 * symmetric).  A zero factor gives capacity 0, also against an infinite one.
 * Scales must be >= 0 (GCUT_EINVAL).  Edge ids, checks, flags and failure
 * behaviour as gcut_graph_add_grid_edges. */
GCUT_API gcut_status gcut_graph_add_grid_edges_scaled(gcut_graph *g, gcut_index first, int ndim,
                                                      const gcut_index *shape, int n_offsets,
                                                      const int *offsets, const double *weights,
                                                      const double *scale,
                                                      const double *rev_scale, int flags);

/* Reserve memory for `nodes` more nodes and `edges` more edges (adds neither);
 * later additions up to that size do not reallocate.  GCUT_EINVAL (negative),
 * GCUT_EOVERFLOW, GCUT_ELIMIT, GCUT_ENOMEM; the graph is unchanged on failure. */
GCUT_API gcut_status gcut_graph_reserve(gcut_graph *g, gcut_index nodes, gcut_index edges);

/* Add cap_source to the source->i capacity and cap_sink to i->sink.  Before the
 * first maxflow both must be >= 0.  After a maxflow, deltas of either sign are
 * allowed as long as the resulting capacities stay >= 0 (the caller's
 * responsibility); the node is marked changed for GCUT_REUSE_TREES. */
GCUT_API gcut_status gcut_graph_add_tweights(gcut_graph *g, gcut_index i,
                                             double cap_source, double cap_sink);
GCUT_API gcut_status gcut_graph_add_tweights_bulk(gcut_graph *g, size_t n,
                                                  const gcut_index *i,
                                                  const double *cap_source,
                                                  const double *cap_sink);
/* gcut_graph_add_tweights for the n nodes first .. first+n-1 (cap_source[k] and
 * cap_sink[k] for node first+k): the bulk call without an index array.  Same
 * checks; all or nothing. */
GCUT_API gcut_status gcut_graph_add_tweights_range(gcut_graph *g, gcut_index first, size_t n,
                                                   const double *cap_source,
                                                   const double *cap_sink);

/* Change the capacities of an existing edge to new absolute values (>= 0) after
 * or before a maxflow; for dynamic re-solves.  Its end nodes are marked changed.
 * Flow above a new capacity is sent back and balanced through the end nodes'
 * t-links (Kohli & Torr), so later flow values and cuts are those of the new
 * graph; the edge flows (gcut_graph_edge_flow) respect the new capacities but
 * need not be conserved at those end nodes (the excess is carried by their
 * t-links; the same holds after negative t-link deltas).  A graph built afresh
 * gives a conserving flow.  GCUT_EUNSUPPORTED for an edge infinite in both
 * directions after a maxflow, also one that failed with GCUT_EINFINITE (its
 * flow is not tracked). */
GCUT_API gcut_status gcut_graph_set_edge_capacity(gcut_graph *g, gcut_index edge,
                                                  double cap, double rev);

/* Mark node i so that the next GCUT_REUSE_TREES solve revisits it. */
GCUT_API gcut_status gcut_graph_mark_node(gcut_graph *g, gcut_index i);

/* Compute the maximum flow.  flags: 0 or GCUT_REUSE_TREES (before any solve, or
 * after a failed one, GCUT_REUSE_TREES does a fresh solve: not an error).  *flow
 * (may be NULL) receives the flow value == the minimum cut capacity.  A fresh
 * solve keeps the flow already pushed (only the search trees are rebuilt).
 * GCUT_EINFINITE if an infinite-capacity path joins source and sink (detected
 * when it is found; the graph stays usable), GCUT_ENOMEM/GCUT_ELIMIT for the
 * solver's buffers (graph unchanged), GCUT_EOVERFLOW if finite real capacities
 * near DBL_MAX made the flow value infinite, or if integer capacities gave a
 * flow of 2^53 or more, which may be inexact (possible only with infinite
 * t-links on both sides; the cut is valid in both cases).  After GCUT_EINFINITE
 * the flow pushed so far stays: capacity changes then follow the rules for a
 * solved graph. */
GCUT_API gcut_status gcut_graph_maxflow(gcut_graph *g, int flags, double *flow);

/* Side of node i in the minimum cut found by the last maxflow: GCUT_SOURCE or
 * GCUT_SINK (nodes in the sink search tree are GCUT_SINK, all others
 * GCUT_SOURCE); -1 if i is out of range, no maxflow has run, or the last one
 * failed with GCUT_EINFINITE (no cut exists then; gcut_graph_get_segments says
 * so with GCUT_EMISUSE).  Other maxflow failures keep the previous cut. */
GCUT_API int gcut_graph_segment(const gcut_graph *g, gcut_index i);
/* All sides at once: out[k] = side of node k, n must equal node_count. */
GCUT_API gcut_status gcut_graph_get_segments(const gcut_graph *g, unsigned char *out,
                                             size_t n);

/* Flow on edge e (positive: i->j as added) and residual capacities of both arcs
 * (any pointer may be NULL).  The flow of an edge infinite in both directions is
 * reported as 0. */
GCUT_API gcut_status gcut_graph_edge_flow(const gcut_graph *g, gcut_index edge,
                                          double *flow, double *residual_fwd,
                                          double *residual_rev);
/* Flows of edges first .. first+n-1 at once (as gcut_graph_edge_flow) into
 * flow[0..n-1]; GCUT_ERANGE (nothing written) unless that range is inside
 * [0, edge_count). */
GCUT_API gcut_status gcut_graph_get_edge_flows(const gcut_graph *g, gcut_index first, size_t n,
                                               double *flow);
/* The last flow value. */
GCUT_API double gcut_graph_flow(const gcut_graph *g);

/* Bytes currently allocated by g (its arrays plus the handle, so up to
 * sizeof(gcut_graph) more than GCUT_OPT_MEMORY_LIMIT counts; solver buffers
 * allocated by a maxflow stay for the next one, also after a failed one), and a
 * prediction for a graph of the given size (nodes, edges) that does not
 * allocate anything. */
GCUT_API size_t gcut_graph_memory_used(const gcut_graph *g);
GCUT_API gcut_status gcut_graph_estimate_bytes(double nodes, double edges, double *bytes);

/* Reset to an empty graph (no nodes, edges, flow or trees; options kept), keeping
 * the allocated memory. */
GCUT_API void gcut_graph_reset(gcut_graph *g);

/* ---- DIMACS max-flow format --------------------------------------------------
 * Reads "p max N M" (once, first), "n ID s" and "n ID t" (before the arcs) and M
 * "a U V CAP" lines (CAP finite, >= 0); "c" lines are comments.  On success *out
 * is a new graph with N-2 nodes: arcs out of s / into t become t-links, an s->t
 * arc adds its capacity to the flow, arcs into s, out of t and loops are ignored,
 * an arc v->u right after u->v becomes the reverse capacity of the same edge.
 * DIMACS node k (not s, t) is graph node k - 1 - (k > s) - (k > t); see
 * gcut_dimacs_graph_node.  On failure *out is NULL and errbuf (errbuf_len bytes,
 * may be NULL/0) holds "name:line:col: message" (GCUT_EPARSE; col is 1-based in
 * bytes), or a message for GCUT_ENOMEM / GCUT_EIO / GCUT_EOVERFLOW.  name labels
 * the messages (NULL: "<dimacs>").  Free *out with gcut_graph_free. */
GCUT_API gcut_status gcut_dimacs_parse(gcut_graph **out, const char *text, size_t len,
                                       const char *name, const gcut_allocator *a,
                                       char *errbuf, size_t errbuf_len);
GCUT_API gcut_status gcut_dimacs_read_file(gcut_graph **out, const char *path,
                                           const gcut_allocator *a, char *errbuf,
                                           size_t errbuf_len);
/* Graph node of DIMACS node id; -1 for s, t, ids out of range or a graph not read
 * from DIMACS. */
GCUT_API gcut_index gcut_dimacs_graph_node(const gcut_graph *g, long id);
/* After a maxflow, write the minimum cut: one line "n ID 0|1" per DIMACS node
 * 1..N in order (0 = source side; s is 0, t is 1).  GCUT_EMISUSE if g was not read
 * from DIMACS or not solved, GCUT_EIO if the file cannot be written.  The file is
 * written as PATH.partial and renamed to PATH when complete: on failure PATH is
 * untouched (an earlier file stays) and PATH.partial removed. */
GCUT_API gcut_status gcut_dimacs_write_cut(const gcut_graph *g, const char *path);

#ifdef __cplusplus
}
#endif
#endif /* GCUT_GRAPH_H */
