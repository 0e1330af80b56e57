/*
 * gcut_energy.h -- binary energies of up to three variables per term
 * (part of gcut.h; include gcut.h).
 *
 *   E(x) = const + sum_i E_i(x_i) + sum_ij E_ij(x_i,x_j) + sum_ijk E_ijk(x_i,x_j,x_k)
 *
 * Terms are given as full value tables and need not be regular one by one: they
 * are regrouped (thesis sec. 3.4.2, theorem 3.8) and the energy is accepted when
 * the SUM is regular (every projection onto two variables regular, def. 3.6).
 * Otherwise gcut_energy_minimize fails with GCUT_ENOTREGULAR and a message such as
 * "x3,x7: E00+E11 exceeds E01+E10 by 2.5"; the energy stays usable.
 * Graph construction: thesis sec. 3.7 (no extra node for pairwise terms, one per
 * triple with a non-zero cubic part).
 */
#ifndef GCUT_ENERGY_H
#define GCUT_ENERGY_H

#ifdef __cplusplus
extern "C" {
#endif

typedef struct gcut_energy gcut_energy;

GCUT_API gcut_status gcut_energy_create(gcut_energy **out, gcut_index var_hint,
                                        gcut_index term_hint, const gcut_allocator *a);
GCUT_API void gcut_energy_free(gcut_energy *e);
GCUT_API const char *gcut_energy_errmsg(const gcut_energy *e);

/* Add n variables; ids first..first+n-1 (first may be NULL). */
GCUT_API gcut_status gcut_energy_add_vars(gcut_energy *e, gcut_index n, gcut_index *first);
GCUT_API gcut_index  gcut_energy_var_count(const gcut_energy *e);

GCUT_API gcut_status gcut_energy_add_constant(gcut_energy *e, double c);
/* E(x=0) = e0, E(x=1) = e1. */
GCUT_API gcut_status gcut_energy_add_term1(gcut_energy *e, gcut_index x, double e0, double e1);
/* t[2*a+b] = E(x=a, y=b): e00, e01, e10, e11.  x != y. */
GCUT_API gcut_status gcut_energy_add_term2(gcut_energy *e, gcut_index x, gcut_index y,
                                           const double t[4]);
/* t[4*a+2*b+c] = E(x=a, y=b, z=c).  x, y, z distinct. */
GCUT_API gcut_status gcut_energy_add_term3(gcut_energy *e, gcut_index x, gcut_index y,
                                           gcut_index z, const double t[8]);
/* Bulk pairwise terms: n terms, x[k], y[k], t[4k..4k+3]. */
GCUT_API gcut_status gcut_energy_add_terms2(gcut_energy *e, size_t n, const gcut_index *x,
                                            const gcut_index *y, const double *t);

/* Check regularity of the sum without minimizing. GCUT_OK or GCUT_ENOTREGULAR. */
GCUT_API gcut_status gcut_energy_check(gcut_energy *e);

/* Minimize.  flags: 0, or GCUT_REUSE_TREES to re-solve after terms were added
 * since the last minimize, reusing the previous flow (terms can only be added;
 * adding the negative of an old term removes it).  *value receives min E. */
GCUT_API gcut_status gcut_energy_minimize(gcut_energy *e, int flags, double *value);

/* Value (0/1) of x in the last minimizer; -1 if out of range / not minimized. */
GCUT_API int gcut_energy_value(const gcut_energy *e, gcut_index x);
GCUT_API gcut_status gcut_energy_get_values(const gcut_energy *e, unsigned char *out, size_t n);

/* E at an arbitrary assignment (n == var_count). */
GCUT_API gcut_status gcut_energy_evaluate(const gcut_energy *e, const unsigned char *x,
                                          size_t n, double *value);

/* Counts of the graph built by the last minimize (for tests of sec. 3.7). */
GCUT_API gcut_status gcut_energy_graph_size(const gcut_energy *e, gcut_index *nodes,
                                            gcut_index *edges);

#ifdef __cplusplus
}
#endif
#endif /* GCUT_ENERGY_H */
