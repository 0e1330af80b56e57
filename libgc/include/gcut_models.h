/*
 * gcut_models.h -- scene reconstruction models of Kolmogorov's thesis ch. 4
 * (include gcut.h first, or this header includes it).
 *
 * A gcut_scene holds n >= 2 rectified views of equal size with multi-baseline
 * offsets: view i has a horizontal offset factor s_i relative to the reference
 * view, so the 3-D point on depth plane d seen by a pixel at column x of view
 * i is seen at column x + round((s_j - s_i) * d) of view j (same row).  A
 * classic left/right pair is offsets {0, -1} (right pixel = x - d).  Labels
 * d = 0..ndisp-1 are disparities: larger d = closer to the cameras.
 *
 * Models (every expansion move is built as a regular binary energy through
 * gcut_energy.h and minimized with one cut):
 *
 *  gcut_scene_kz2       -- algorithm II (thesis sec. 4.3.2, energy 4.4;
 *                          Kolmogorov & Zabih ICCV 2001): two views; active
 *                          assignments <p, d> pay D(a) - K (inactive ones K,
 *                          i.e. occluded pixels cost K/2), smoothness on
 *                          neighbouring assignments of equal disparity, hard
 *                          uniqueness.  Output: disparity of view 0 with
 *                          occluded pixels flagged.  Each move is one
 *                          max-flow on a graph built directly (gcut_graph.h;
 *                          GCUT_SCENE_MOVE_API = 1: through gcut_energy.h).
 *  gcut_scene_multicam  -- algorithm I (sec. 4.3.1 energy 4.2, expansion of
 *                          sec. 4.4): a label for every pixel of every view;
 *                          data D = min(cost - K, 0) on interactions of the
 *                          selected view pairs, Potts smoothness in each view,
 *                          hard visibility on the same interactions.
 *
 * Data cost: Birchfield-Tomasi dissimilarity with intensity intervals from the
 * four neighbours, per band, averaged over the bands (sec. 4.5.1), truncated
 * at GCUT_SCENE_TRUNC levels, then squared (GCUT_SCENE_DATA_POWER 2, default)
 * or not (1): cost = min(BT, 10)^2 for kz2 and min(BT, 30)^2 for multicam by
 * default (the better of 10/30 for each on Tsukuba, see the eval script).
 * Defaults (sec. 4.5.2): K = mean over the pixels of both views of one fixed
 * interacting pair (the first; GCUT_SCENE_K_PAIR) of the k-th smallest
 * cost of their interactions, k = max(3, ndisp/4) but at most ndisp (pixels
 * with fewer than k interactions are left out; K = 1 if no pixel has any);
 * lambda = K/5; smoothness 3*lambda where the intensity change is below the
 * threshold (8 for alg. II on both images, 5 for alg. I), else lambda; labels
 * in a seeded random order kept for all cycles, 3 cycles.
 */
#ifndef GCUT_MODELS_H
#define GCUT_MODELS_H

#include "gcut.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct gcut_scene gcut_scene;

/* Options (gcut_scene_set_option).  A negative value = "unset" = default. */
#define GCUT_SCENE_K           1  /* penalty K (default: heuristic of sec. 4.5.2)            */
#define GCUT_SCENE_LAMBDA      2  /* lambda (default K/5)                                     */
#define GCUT_SCENE_CYCLES      3  /* cycles over all labels (default 3; 0 = until no change)  */
#define GCUT_SCENE_SEED        4  /* label order: 0 = 0..ndisp-1, else shuffled (default 1)   */
#define GCUT_SCENE_TRUNC       5  /* BT truncation in levels, before the power (kz2 10, multicam 30) */
#define GCUT_SCENE_DATA_POWER  6  /* 1 = |.|, 2 = squared (default 2)                        */
#define GCUT_SCENE_EDGE_THRESH 7  /* intensity threshold of the smoothness (8 alg II, 5 alg I) */
#define GCUT_SCENE_PAIRS       8  /* multicam: GCUT_PAIRS_ADJACENT (default), _ALL or _STAR     */
#define GCUT_SCENE_FILL        9  /* kz2: 1 = fill occluded pixels (sec. 4.5.3; default 0)    */
#define GCUT_SCENE_K_FACTOR   10  /* multiply the heuristic K by this (default 1)            */
#define GCUT_SCENE_INIT       11  /* initial label for all pixels: multicam default 0 (= deepest);
                                     kz2: every pixel matched at it (default: all occluded)        */
#define GCUT_SCENE_LAMBDA_FACTOR 12 /* lambda = factor * K when LAMBDA is unset (default 0.2)  */
#define GCUT_SCENE_MOVE_API   13  /* kz2: 0 = moves as graphs built directly (default), 1 = through
                                     gcut_energy.h (slower; the same minima, for checking)       */
#define GCUT_SCENE_K_VIEWS    14  /* K heuristic over the pixels of: 2 = both views of the first
                                     pair (default, sec. 4.5.2 "every pixel"), 1 = its first view */
#define GCUT_SCENE_LABEL_STEP 15  /* multicam: reference disparity per label (default 1): label l is
                                     the plane at disparity l*step, seen at x + round((s_j - s_i) *
                                     step * l) in view j.  Sec. 4.5.1 spaces the planes so that one
                                     label moves every interacting pair by at most one pixel: step =
                                     1 / (largest |s_j - s_i|).  kz2 needs step 1.                  */
#define GCUT_SCENE_K_PAIR     17  /* the fixed pair of the K heuristic: 0 (default) the first
                                     interacting pair, 1 the one with the smallest baseline      */
#define GCUT_SCENE_ALGORITHM  18  /* gcut_scene_multicam: 1 = algorithm I (default), 12 = I+II
                                     (gcut_scene_multicam12 without the active output)        */
#define GCUT_SCENE_BAND_MEAN  16  /* 0 (default): cost = min(mean over bands of BT, trunc)^power;
                                     1: mean over bands of min(BT_band, trunc)^power.  Sec. 4.5.1
                                     ("intensity intervals for each band ... then take the average
                                     data penalty") does not say whether the average is taken
                                     before or after truncating and squaring; both are offered */

#define GCUT_PAIRS_ADJACENT 0     /* views (i, i+1) in the given order */
#define GCUT_PAIRS_ALL      1     /* all i < j */
#define GCUT_PAIRS_STAR     2     /* (0, j) for every j >= 1: view 0 with each other view */

/* Statistics (gcut_scene_stat) of the last run. */
#define GCUT_SCENE_STAT_K        1
#define GCUT_SCENE_STAT_LAMBDA   2
#define GCUT_SCENE_STAT_MOVES    3
#define GCUT_SCENE_STAT_SECONDS  4  /* total, including cost computation          */
#define GCUT_SCENE_STAT_MAXFLOW_SECONDS 5
#define GCUT_SCENE_STAT_ENERGY   6
#define GCUT_SCENE_STAT_CYCLES   7
#define GCUT_SCENE_STAT_OCCLUDED 8  /* kz2: occluded pixels of view 0 before filling */

/* Limits of gcut_scene_create (GCUT_EINVAL past them). */
#define GCUT_SCENE_MAX_OFFSET      1e6   /* |offsets[i]|                         */
#define GCUT_SCENE_MAX_DISPARITIES 4096  /* ndisp                                */

/* images[i]: width*height*channels bytes, row-major, interleaved channels
 * (channels 1 or 3).  offsets[i]: s_i.  The images are copied. */
GCUT_API gcut_status gcut_scene_create(gcut_scene **out, int nviews, int width, int height,
                                       int channels, const unsigned char *const *images,
                                       const double *offsets, int ndisp,
                                       const gcut_allocator *a);
GCUT_API void gcut_scene_free(gcut_scene *s);
GCUT_API const char *gcut_scene_errmsg(const gcut_scene *s);
GCUT_API gcut_status gcut_scene_set_option(gcut_scene *s, int option, double value);
GCUT_API gcut_status gcut_scene_stat(const gcut_scene *s, int stat, double *value);
/* Progress callback of the expansion runs (kz2, multicam, multicam12), as
 * gcut_mrf_set_progress: called after every expansion move with the cycle (from 1), the
 * label alpha and the energy (never higher than before); returning non-zero
 * cancels the run, which returns GCUT_ECANCELLED with the best labeling so far
 * in its outputs (kz2: occlusions and filling applied to it).  From inside the
 * callback set_option, set_progress and the runs return GCUT_EMISUSE.  fn NULL
 * removes it. */
GCUT_API gcut_status gcut_scene_set_progress(gcut_scene *s, gcut_progress_fn fn, void *ud);

/* Algorithm II on views 0 (reference) and 1.  disp: width*height ints,
 * disparity of view 0 (occluded pixels: -1, or filled when GCUT_SCENE_FILL);
 * occluded (may be NULL): 1 where the pixel of view 0 is occluded (before
 * filling).  *energy (may be NULL): final energy 4.4 (without its constant). */
GCUT_API gcut_status gcut_scene_kz2(gcut_scene *s, int *disp, unsigned char *occluded,
                                    double *energy);

/* Algorithm I on all views.  labels: nviews*width*height ints (view-major):
 * the label of every pixel of every view.  *energy: final energy 4.2. */
GCUT_API gcut_status gcut_scene_multicam(gcut_scene *s, int *labels, double *energy);

/* Algorithm I+II (sec. 4.2 energy 4.1, expansion moves of sec. 4.4 with a
 * binary variable per pixel and per interaction): labels f of every pixel of
 * every view and active interactions g on the selected view pairs; data K for
 * an inactive and cost for an active interaction, Potts smoothness lambda1 on
 * f (threshold GCUT_SCENE_EDGE_THRESH, default 5), smoothness lambda2 on g
 * between neighbouring interactions of one pair at one label (3*lambda2 where
 * the intensity change in both views is below 8), hard visibility and
 * consistency; lambda1 = lambda2 = lambda / 2 (default K/10 as in sec. 4.5.5).
 * labels: nviews*width*height ints as for gcut_scene_multicam; active (may be
 * NULL): npairs*width*height bytes, npairs = the number of interacting pairs
 * (ADJACENT and STAR nviews-1, ALL nviews*(nviews-1)/2, in the order given at
 * GCUT_PAIRS_*): active[k*width*height + p] = 1 when the interaction of pixel
 * p of the first view i of pair k with its partner in the second view j at
 * label labels[i][p] is active (then the partner has that label too).  A pixel
 * in no active interaction is "occluded" for I+II.
 * *energy: final energy 4.1 without its constant K * #interactions. */
GCUT_API gcut_status gcut_scene_multicam12(gcut_scene *s, int *labels, unsigned char *active,
                                           double *energy);

#ifdef __cplusplus
}
#endif
#endif /* GCUT_MODELS_H */
