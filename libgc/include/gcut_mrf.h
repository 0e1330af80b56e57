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

/* Options. */
#define GCUT_MRF_MAX_CYCLES  1 /* stop after N cycles over all labels (<=0: until convergence) */
#define GCUT_MRF_SEED        2 /* 0: labels in order 0..L-1; else shuffled with this seed      */
#define GCUT_MRF_FALLBACK    3 /* GCUT_FALLBACK_*                                             */
#define GCUT_MRF_REUSE_FLOW  4 /* 1: reuse the graph between moves where possible            */

/* Statistics (gcut_mrf_stat). */
#define GCUT_STAT_CYCLES        1
#define GCUT_STAT_MOVES         2
#define GCUT_STAT_TRUNCATED     3  /* non-regular move terms truncated by the fallback */
#define GCUT_STAT_MAXFLOW_SECONDS 4
#define GCUT_STAT_ENERGY        5

/* Progress callback: called after every move with the current energy; returning
 * non-zero cancels (the optimizer returns GCUT_ECANCELLED with the best labeling
 * so far kept). */
typedef int (*gcut_progress_fn)(void *ud, int cycle, int label, double energy);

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

/* General neighbourhood: n pairs (s1[k], s2[k]) with weights w[k] >= 0 (w may be NULL: 1). */
GCUT_API gcut_status gcut_mrf_add_neighbors(gcut_mrf *m, size_t n, const gcut_index *s1,
                                            const gcut_index *s2, const double *w);
/* Grid neighbourhood: sites are a dims[0] x dims[1] x dims[2] grid, x fastest
 * (dims[2] == 1 for 2-D).  connectivity 4/8 (2-D) or 6/18/26 (3-D).  weights may be
 * NULL (all 1) or hold, for each offset of the neighbourhood in the order listed by
 * gcut_grid_offsets, one weight per site (n_offsets * n_sites doubles; the weight
 * of the edge from site p to p + offset). */
GCUT_API gcut_status gcut_mrf_set_grid(gcut_mrf *m, const gcut_index dims[3],
                                       int connectivity, const double *weights,
                                       size_t n_weights);
/* The forward offsets (dx,dy,dz triples) of a connectivity; returns their count
 * (2, 4, 3, 9, 13) or -1 for an unknown connectivity.  offsets may be NULL. */
GCUT_API int gcut_grid_offsets(int connectivity, int *offsets);

/* Warm start / read back: labels[p] in 0..L-1, n == n_sites. */
GCUT_API gcut_status gcut_mrf_set_labels(gcut_mrf *m, const int *labels, size_t n);
GCUT_API gcut_status gcut_mrf_get_labels(const gcut_mrf *m, int *labels, size_t n);

GCUT_API gcut_status gcut_mrf_set_progress(gcut_mrf *m, gcut_progress_fn fn, void *ud);

/* Run an optimizer (GCUT_OPT_*).  *energy (may be NULL) receives E(f). */
GCUT_API gcut_status gcut_mrf_optimize(gcut_mrf *m, int optimizer, double *energy);
GCUT_API gcut_status gcut_mrf_energy(const gcut_mrf *m, double *energy);
GCUT_API gcut_status gcut_mrf_stat(const gcut_mrf *m, int stat, double *value);

#ifdef __cplusplus
}
#endif
#endif /* GCUT_MRF_H */
