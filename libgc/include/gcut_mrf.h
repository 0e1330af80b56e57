/*
 * gcut_mrf.h -- multi-label energies (part of gcut.h; include gcut.h).
 *
 *   E(f) = sum_p D_p(f_p) + sum_(p,q) w_pq V(f_p, f_q)
 *
 * Optimizers: alpha-expansion (V a metric) and alpha-beta swap (V a semimetric),
 * Boykov-Veksler-Zabih PAMI 2001, thesis sec. 2.4 / 3.3.2; and the exact global
 * minimum for V convex in (f_p - f_q) on the layered graph of Ishikawa / Roy-Cox
 * (Roy IJCV 1999 sec. 4, thesis sec. 2.3).  A V that does not meet the chosen
 * optimizer's condition fails with GCUT_ENOTREGULAR unless a fallback is chosen.
 */
#ifndef GCUT_MRF_H
#define GCUT_MRF_H

#ifdef __cplusplus
extern "C" {
#endif

typedef struct gcut_mrf gcut_mrf;

/* Smoothness function kinds (gcut_mrf_set_smooth). */
#define GCUT_V_POTTS       1  /* V = (a != b) * p0                                   */
#define GCUT_V_LINEAR      2  /* V = min(|a-b|, p1) * p0     (p1 = trunc; <0: none)   */
#define GCUT_V_QUADRATIC   3  /* V = min((a-b)^2, p1) * p0   (p1 = trunc; <0: none)   */
#define GCUT_V_TABLE       4  /* V = table[a*L+b] (gcut_mrf_set_smooth_table)        */
#define GCUT_V_CONVEX      5  /* V = table[|a-b|], table of length L, convex in a-b  */

/* Optimizers. */
#define GCUT_OPT_EXPANSION 1
#define GCUT_OPT_SWAP      2
#define GCUT_OPT_EXACT     3

/* Fallback when V fails the optimizer's condition (gcut_mrf_set_option). */
#define GCUT_FALLBACK_NONE     0 /* fail with GCUT_ENOTREGULAR (default)            */
#define GCUT_FALLBACK_TRUNCATE 1 /* truncate non-regular move terms (Rother et al. 2005);
                                    the count is reported by gcut_mrf_stat          */

/* Options (gcut_mrf_set_option).  Values are doubles; integer options are rounded. */
#define GCUT_MRF_MAX_CYCLES  1 /* stop after N cycles over all labels (<=0: until convergence,
                                  the default).  A cycle is one pass over all labels
                                  (expansion) or all label pairs (swap).                 */
#define GCUT_MRF_SEED        2 /* 0: labels in order 0..L-1 (default); else the order is
                                  reshuffled before every cycle by the library's own
                                  xorshift generator seeded with this value (0..2^32-1):
                                  same seed, same run, on every platform.                */
#define GCUT_MRF_FALLBACK    3 /* GCUT_FALLBACK_* (default GCUT_FALLBACK_NONE)          */
#define GCUT_MRF_REUSE_FLOW  4 /* 1 (default): on the grid path, expansion keeps one residual
                                  graph and its search trees per label and re-solves it
                                  from the previous flow after the label changes of the
                                  other moves (Kohli-Torr dynamic cuts), if all of them fit
                                  in 2 GiB; 0: every move is solved from scratch.  The
                                  general path always reuses the graph's memory only.    */
#define GCUT_MRF_GRID_SOLVER 5 /* 1 (default): expansion on a set_grid neighbourhood (with
                                  no extra pairs) uses the library's grid max-flow (BK on
                                  implicit grid arcs, no adjacency lists); 0: the general
                                  gcut_graph path.  Both find optimal moves; ties between
                                  equally good moves may be broken differently (the grid
                                  path gives ties to alpha).                              */
#define GCUT_MRF_RECYCLE_LIMIT 6 /* with GCUT_MRF_REUSE_FLOW on the grid path: the fraction
                                  of sites (0..1, default 0.25) whose label may have changed
                                  since the label's last move for that move to be re-solved
                                  from its recycled flow; above it the move is solved from
                                  scratch (a chain pre-flow, then fresh search trees), which
                                  is cheaper after large changes.  1: always recycle.
                                  Every move is optimal either way.  A run of one cycle
                                  (GCUT_MRF_MAX_CYCLES 1) never recycles.                  */

/* Statistics (gcut_mrf_stat), about the last gcut_mrf_optimize. */
#define GCUT_STAT_CYCLES        1
#define GCUT_STAT_MOVES         2  /* max-flow moves solved (skipped ones not counted) */
#define GCUT_STAT_TRUNCATED     3  /* non-regular move terms truncated by the fallback */
#define GCUT_STAT_MAXFLOW_SECONDS 4
#define GCUT_STAT_ENERGY        5
#define GCUT_STAT_SKIPPED       6  /* expansion moves skipped because the labeling had not
                                      changed since the same move last failed (exact:
                                      such a move cannot succeed)                        */
#define GCUT_STAT_FOLDS         7  /* exact optimizer: pixel columns whose cut was not a
                                      single label edge (always 0: the reverse label edges
                                      are infinite; reported so tests can check it)      */
#define GCUT_STAT_SECONDS       8  /* total seconds of the last optimize (CPU clock)     */

/* Progress callback: called after every max-flow move with the current energy
 * (never higher than before the move).  label: the expansion label alpha; for a
 * swap, alpha * n_labels + beta; -1 for the exact optimizer (called once).
 * Returning non-zero cancels: gcut_mrf_optimize returns GCUT_ECANCELLED and keeps
 * the current labeling (the best so far; readable by gcut_mrf_get_labels).
 * The callback may read the MRF or spec it reports on (labels, energy, stats)
 * but not change it: every setter, optimize and run called from inside it
 * returns GCUT_EMISUSE; freeing the handle there is undefined. */
typedef int (*gcut_progress_fn)(void *ud, int cycle, int label, double energy);

/* Typical use (a 2-D image of W x H pixels, L labels, Potts smoothness):
 *
 *     gcut_mrf *m;  gcut_index dims[3] = {W, H, 1};  double e;
 *     gcut_mrf_create(&m, W * H, L, NULL);
 *     gcut_mrf_set_data_costs(m, costs, (size_t)W * H * L);     costs[p*L + l]
 *     gcut_mrf_set_smooth(m, GCUT_V_POTTS, 1.0, 0.0);
 *     gcut_mrf_set_grid(m, dims, 4, weights, 2 * (size_t)W * H);  or NULL weights
 *     if (gcut_mrf_optimize(m, GCUT_OPT_EXPANSION, &e) != GCUT_OK)
 *         puts(gcut_mrf_errmsg(m));
 *     gcut_mrf_get_labels(m, labels, (size_t)W * H);
 *     gcut_mrf_free(m);
 *
 * Conditions checked by gcut_mrf_optimize (with the offending labels in the
 * message, status GCUT_ENOTREGULAR):
 *   expansion: V(b,c) + V(a,a) <= V(b,a) + V(a,c) for all labels a, b, c (every
 *              expansion move regular; for V(a,a) == 0 the triangle inequality);
 *   swap:      V(a,a) + V(b,b) <= V(a,b) + V(b,a) for all a, b (semimetric);
 *   exact:     V(a,b) + V(a+1,b+1) <= V(a+1,b) + V(a,b+1) for all a, b (for
 *              V(a,b) = g(a-b): g convex).  No fallback exists for exact.
 * Neighbour weights w_pq must be >= 0 and finite; costs finite (use a large finite
 * value for "forbidden"); self-pairs (p,p) are rejected.  Costs, table entries,
 * the scale p0 and weights are at most GCUT_MRF_VALUE_MAX in magnitude (larger:
 * GCUT_EOVERFLOW), so no move term w * V or energy sum can overflow.  The checks
 * above are exact for integer-valued tables (below 2^52); other tables may
 * break them by rounding (1e-12 relative). */
#define GCUT_MRF_VALUE_MAX 1e100

GCUT_API gcut_status gcut_mrf_create(gcut_mrf **out, gcut_index n_sites, int n_labels,
                                     const gcut_allocator *a);
GCUT_API void gcut_mrf_free(gcut_mrf *m);
GCUT_API const char *gcut_mrf_errmsg(const gcut_mrf *m);
GCUT_API gcut_status gcut_mrf_set_option(gcut_mrf *m, int option, double value);

/* Data costs: d[p*L + l], n == n_sites*n_labels.  Copied. */
GCUT_API gcut_status gcut_mrf_set_data_costs(gcut_mrf *m, const double *d, size_t n);
/* Float variant, for large cost volumes. */
GCUT_API gcut_status gcut_mrf_set_data_costs_f(gcut_mrf *m, const float *d, size_t n);

/* Smoothness: kind GCUT_V_POTTS/LINEAR/QUADRATIC with params p0 (scale), p1 (trunc). */
GCUT_API gcut_status gcut_mrf_set_smooth(gcut_mrf *m, int kind, double p0, double p1);
/* Smoothness as a table: kind GCUT_V_TABLE (n == L*L) or GCUT_V_CONVEX (n == L). */
GCUT_API gcut_status gcut_mrf_set_smooth_table(gcut_mrf *m, int kind, const double *v,
                                               size_t n);

/* General neighbourhood: n pairs (s1[k], s2[k]) with weights w[k] >= 0 (w may be
 * NULL: 1).  Appends to the pairs already set (by earlier calls or set_grid).  The
 * pair is ordered: its term is w V(f[s1], f[s2]) (matters only for asymmetric V). */
GCUT_API gcut_status gcut_mrf_add_neighbors(gcut_mrf *m, size_t n, const gcut_index *s1,
                                            const gcut_index *s2, const double *w);
/* Grid neighbourhood: sites are a dims[0] x dims[1] x dims[2] grid, x fastest
 * (dims[2] == 1 for 2-D).  connectivity 4/8 (2-D) or 6/18/26 (3-D).  weights may be
 * NULL (all 1) or hold, for each offset of the neighbourhood in the order listed by
 * gcut_grid_offsets, one weight per site (n_offsets * n_sites doubles; the weight
 * of the edge from site p to p + offset; entries whose p + offset falls outside
 * the grid are ignored).  Replaces all pairs set before. */
GCUT_API gcut_status gcut_mrf_set_grid(gcut_mrf *m, const gcut_index dims[3],
                                       int connectivity, const double *weights,
                                       size_t n_weights);
/* The forward offsets (dx,dy,dz triples) of a connectivity; returns their count
 * (2, 4, 3, 9, 13) or -1 for an unknown connectivity.  offsets may be NULL. */
GCUT_API int gcut_grid_offsets(int connectivity, int *offsets);

/* Warm start / read back: labels[p] in 0..L-1, n == n_sites.  The initial
 * labeling (before any set_labels) is all 0. */
GCUT_API gcut_status gcut_mrf_set_labels(gcut_mrf *m, const int *labels, size_t n);
GCUT_API gcut_status gcut_mrf_get_labels(const gcut_mrf *m, int *labels, size_t n);

GCUT_API gcut_status gcut_mrf_set_progress(gcut_mrf *m, gcut_progress_fn fn, void *ud);

/* Run an optimizer (GCUT_OPT_*) from the current labeling.  *energy (may be NULL)
 * receives E(f).  Needs data costs and smoothness; no pairs at all is fine.  On
 * GCUT_ENOMEM / GCUT_ECANCELLED the labeling is the last accepted one (its energy
 * is never above the starting energy). */
GCUT_API gcut_status gcut_mrf_optimize(gcut_mrf *m, int optimizer, double *energy);
GCUT_API gcut_status gcut_mrf_energy(const gcut_mrf *m, double *energy);
GCUT_API gcut_status gcut_mrf_stat(const gcut_mrf *m, int stat, double *value);

/* ---- Roy-Cox n-camera stereo (Roy, IJCV 1999, sec. 2-4) -----------------------
 *
 * gcut_roy_solve: the exact minimum of Roy's eq. 5
 *     E(L) = sum_p cost(p, L_p) + K * sum_{p,q 4-neighbours} |L_p - L_q|
 * (each unordered pair once, i.e. Roy's K/2 over ordered pairs), by one max-flow on
 * Roy's 3-D mesh (eq. 4): for each pixel a column of label edges
 * (a,b,d) -> (a,b,d+1) of capacity cost(a,b,d), penalty edges of capacity K in
 * both directions between 4-neighbouring nodes of the same depth d, the front
 * face (d = 0) joined to the source and the back face (d = n_depths) to the sink
 * by infinite edges -- the two faces are merged into the terminals, so the graph
 * holds W*H*(n_depths-1) nodes -- and label edges in the reverse direction
 * (d+1 -> d) of infinite capacity (Roy sec. 4.2, Ishikawa-Geiger), which make every
 * pixel column cut exactly once: one disparity per pixel, no conjecture needed.
 *   dims:      {W, H}, pixel (x, y) is site y*W + x;
 *   costs:     costs[(y*W + x) * n_depths + d], finite, n_costs == W*H*n_depths;
 *   smoothness: K >= 0;
 *   weights:   NULL (all 1) or 2*W*H factors on K: weights[p] for the pair
 *              (p, p+1) (x direction), weights[W*H + p] for (p, p+W);
 *   labels:    out, n_labels == W*H, values 0..n_depths-1;
 *   energy:    out (may be NULL): E(L) with the weights applied;
 *   errbuf:    message on failure (errbuf_len bytes, may be NULL/0).
 * A frontend with general cameras (3x4 matrices, any matching space Q) fills the
 * cost volume itself (eq. 2-3) and calls this. */
GCUT_API gcut_status gcut_roy_solve(const gcut_index dims[2], int n_depths,
                                    const float *costs, size_t n_costs,
                                    double smoothness, const double *weights,
                                    size_t n_weights, int *labels, size_t n_labels,
                                    double *energy, char *errbuf, size_t errbuf_len);

/* gcut_roy_cost_rectified: Roy's variance matching cost (eq. 3) for n rectified
 * cameras (multi-baseline), written into a cost volume for gcut_roy_solve.
 *   images[i]: view i, W*H*channels floats, pixel (x,y) channel c at
 *              [(y*W + x)*channels + c];
 *   offsets:   2*n_views numbers (ox_i, oy_i): at disparity s, reference pixel
 *              (x, y) is seen in view i at (x + ox_i*s, y + oy_i*s).  The reference
 *              view has (0, 0); a right camera of a left-reference pair (-1, 0);
 *   disparities: n_depths values s_d (the matching space Q along the rays): NULL
 *              means s_d = d (uniform disparity steps); for uniform depth steps
 *              pass s_d = f*B / z_d;
 *   costs:     out, [(y*W + x)*n_depths + d] = (1/n) sum_i |v_i - mean(v)|^2,
 *              summed over channels, where v_i is view i bilinearly sampled, with
 *              coordinates clamped to the image (border pixels repeated).
 */
GCUT_API gcut_status gcut_roy_cost_rectified(int n_views, const float *const *images,
                                             gcut_index width, gcut_index height,
                                             int channels, const double *offsets,
                                             int n_depths, const double *disparities,
                                             float *costs, size_t n_costs,
                                             char *errbuf, size_t errbuf_len);

#ifdef __cplusplus
}
#endif
#endif /* GCUT_MRF_H */
