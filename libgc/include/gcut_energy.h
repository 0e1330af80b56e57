/*
 * gcut_energy.h -- binary energies of up to three variables per term
 * (part of gcut.h; include gcut.h).
 *
 *   E(x) = const + sum_i E_i(x_i) + sum_ij E_ij(x_i,x_j) + sum_ijk E_ijk(x_i,x_j,x_k)
 *
 * Terms are given as full value tables (any sign) and need not be regular one by
 * one.  They are kept in a canonical form -- the multilinear polynomial
 *
 *   E(x) = c0 + sum_i a_i x_i + sum_{i<j} b_ij x_i x_j + sum_{i<j<k} c_ijk x_i x_j x_k
 *
 * with one coefficient per variable, per pair and per triple -- which is the
 * regrouping of thesis sec. 3.4.2 (theorem 3.8) done once for the whole sum.  The
 * projection of E onto (x_i, x_j) has E00+E11-E01-E10 = b_ij + sum_k c_ijk x_k, so
 * the SUM is regular (def. 3.6) iff, for every pair,
 *
 *   b_ij + sum_k max(0, c_ijk) <= 0.
 *
 * When that fails, gcut_energy_minimize / gcut_energy_check return
 * GCUT_ENOTREGULAR with a message naming the worst pair and the amount, e.g.
 * "x3,x7: E00+E11 exceeds E01+E10 by 2.5 (and 4 more pairs)"; the energy stays
 * usable (add more terms and try again).
 *
 * Graph (thesis sec. 3.7): one node per variable, no extra node for pairwise
 * parts, one auxiliary node per triple whose cubic coefficient is non-zero (3
 * n-link edges + 1 t-link), one edge per pair whose merged coefficient is
 * non-zero (parallel contributions are merged); unary parts are t-links.
 *
 * Tolerance (doubles): a pair counts as regular when the excess is at most
 * tol * S, where S is the sum of the absolute values of all contributions to
 * that pair's coefficients (so rounding in long sums is forgiven, nothing
 * else).  Default tol = 1e-9 (GCUT_ENERGY_OPT_TOLERANCE; 0 = exact).  When every
 * 2- and 3-variable table entry given since the last reset is an integer and
 * their magnitudes sum to less than 2^53, every sum is exact and no excess is
 * forgiven whatever the tolerance (an excess of 1 is an excess).  An excess
 * within the tolerance is clamped to 0 in the graph.
 *
 * Values: every table entry must be finite with |v| <= GCUT_ENERGY_VALUE_MAX
 * (1e100, so no sum of terms can overflow); NaN/inf give GCUT_EINVAL, larger
 * values GCUT_EOVERFLOW.  Hard constraints use gcut_energy_add_hard1/2 (they
 * become infinite-capacity links); forbidding (0,0) or (1,1) of a pair is not
 * regular and is refused.  The regularity verdict concerns the finite part,
 * except on a pair that carries a hard constraint (forbidding (0,1) or (1,0))
 * or has a variable fixed by add_hard1: its projections have an infinite entry,
 * so it is regular whatever its finite table, and its quadratic part becomes a
 * unary term on the states the constraint allows (with (0,1) forbidden,
 * x*y = y).
 *
 * Every failed call leaves the energy unchanged.
 */
#ifndef GCUT_ENERGY_H
#define GCUT_ENERGY_H

#ifdef __cplusplus
extern "C" {
#endif

typedef struct gcut_energy gcut_energy;

#define GCUT_ENERGY_VALUE_MAX 1e100

/* Options (gcut_energy_set_option / get_option). */
#define GCUT_ENERGY_OPT_TOLERANCE    1 /* relative regularity tolerance, >= 0 (default 1e-9) */
#define GCUT_ENERGY_OPT_MEMORY_LIMIT 2 /* bytes for the energy's own tables; 0 = none.  A call
                                          whose tables would pass it fails with GCUT_ELIMIT */

GCUT_API gcut_status gcut_energy_create(gcut_energy **out, gcut_index var_hint,
                                        gcut_index term_hint, const gcut_allocator *a);
GCUT_API void gcut_energy_free(gcut_energy *e);
/* Message of the last failure on e ("" if none); never NULL. */
GCUT_API const char *gcut_energy_errmsg(const gcut_energy *e);
GCUT_API gcut_status gcut_energy_set_option(gcut_energy *e, int option, double value);
GCUT_API gcut_status gcut_energy_get_option(const gcut_energy *e, int option, double *value);
/* Remove all variables and terms, keep the allocated memory (for expansion loops). */
GCUT_API void gcut_energy_reset(gcut_energy *e);

/* Add n >= 0 variables; ids first..first+n-1 (first may be NULL). */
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
/* Bulk forms (for FFI): n terms; term k uses x[k] (y[k], z[k]) and
 * t[2k..2k+1] / t[4k..4k+3] / t[8k..8k+7].  All terms are checked first; on
 * any failure nothing is added. */
GCUT_API gcut_status gcut_energy_add_terms1(gcut_energy *e, size_t n, const gcut_index *x,
                                            const double *t);
GCUT_API gcut_status gcut_energy_add_terms2(gcut_energy *e, size_t n, const gcut_index *x,
                                            const gcut_index *y, const double *t);
GCUT_API gcut_status gcut_energy_add_terms3(gcut_energy *e, size_t n, const gcut_index *x,
                                            const gcut_index *y, const gcut_index *z,
                                            const double *t);

/* Hard constraints: forbid x == a (a in {0,1}); forbid (x == a and y == b) with
 * a != b (a == b is not regular: GCUT_ENOTREGULAR).  Cannot be removed. */
GCUT_API gcut_status gcut_energy_add_hard1(gcut_energy *e, gcut_index x, int a);
GCUT_API gcut_status gcut_energy_add_hard2(gcut_energy *e, gcut_index x, gcut_index y,
                                           int a, int b);

/* Check regularity of the sum without minimizing. GCUT_OK or GCUT_ENOTREGULAR
 * (or GCUT_ENOMEM).  *excess (may be NULL) receives the worst excess (<= 0 when
 * regular, an excess forgiven by the tolerance counting as 0; 0 for an energy
 * without pairs), and *x, *y its pair: the pair the message names. */
GCUT_API gcut_status gcut_energy_check(gcut_energy *e);
GCUT_API gcut_status gcut_energy_check_excess(gcut_energy *e, double *excess,
                                              gcut_index *x, gcut_index *y);

/* Minimize.  flags: 0, or GCUT_REUSE_TREES to re-solve after terms were added
 * since the last successful minimize, reusing the previous graph, flow and
 * search trees (terms can only be added; adding the negative of an old term
 * removes it).  GCUT_REUSE_TREES before any successful minimize is a fresh
 * solve.  *value (may be NULL) receives min E.  GCUT_EINFINITE when the hard
 * constraints cannot all be met. */
GCUT_API gcut_status gcut_energy_minimize(gcut_energy *e, int flags, double *value);

/* Value (0/1) of x in the last minimizer; -1 if out of range / not minimized
 * (variables added after the last minimize have no value yet). */
GCUT_API int gcut_energy_value(const gcut_energy *e, gcut_index x);
/* n must equal var_count; GCUT_EMISUSE if not minimized since vars were added. */
GCUT_API gcut_status gcut_energy_get_values(const gcut_energy *e, unsigned char *out, size_t n);

/* E at an arbitrary assignment (n == var_count; entries 0/1, others GCUT_EINVAL).  GCUT_INF when a
 * hard constraint is violated. */
GCUT_API gcut_status gcut_energy_evaluate(const gcut_energy *e, const unsigned char *x,
                                          size_t n, double *value);

/* Counts of the graph used by the last minimize (for tests of sec. 3.7): nodes
 * (variables + auxiliary) and n-link edges (t-links are not edges). */
GCUT_API gcut_status gcut_energy_graph_size(const gcut_energy *e, gcut_index *nodes,
                                            gcut_index *edges);

#ifdef __cplusplus
}
#endif
#endif /* GCUT_ENERGY_H */
