/*
 * model_internal.h -- private structure of gcut_scene (models of thesis ch. 4),
 * shared by model_scene.c, model_kz2.c, model_multicam.c, model_m12.c and the tests.
 */
#ifndef GCUT_MODEL_INTERNAL_H
#define GCUT_MODEL_INTERNAL_H

#include "gcut_internal.h"
#include "gcut_models.h"

struct gcut_scene {
    gcut__mem mem;
    char msg[GCUT_ERRMSG_SIZE];
    int nv, W, H, C, D;
    long N;                    /* W*H */
    unsigned char **img;       /* nv copies */
    double *off;               /* s_i */
    /* BT intervals per view: N*C each */
    float **imin, **imax;

    /* options (negative = default) */
    double opt_K, opt_lambda, opt_cycles, opt_seed, opt_trunc, opt_power, opt_thresh,
        opt_pairs, opt_fill, opt_kfactor, opt_init, opt_lfactor, opt_move_api,
        opt_kviews, opt_step, opt_band, opt_kpair, opt_algorithm;

    /* interacting view pairs and their costs: cost[(k*D + l)*N + p] for pixel p
     * of view pv[k][0]; < 0 where the partner is out of the image */
    int npairs, pairs_mode;    /* pairs_mode the cost table was built for, -1 none */
    double cost_trunc;         /* truncation it was built with */
    int (*pv)[2];
    float *cost;
    size_t cost_bytes;

    /* progress callback (gcut_scene_set_progress); running: inside a run, where
     * the scene's setters and runs are refused */
    gcut_progress_fn progress;
    void *progress_ud;
    int running;

    /* effective parameters of the run */
    double K, lambda, thresh;
    int *order;                /* label order */
    int *delta01;              /* kz2: column offset view 0 -> 1 per label */
    unsigned char **sim;       /* per view: bit 0 right neighbour, bit 1 lower
                                  neighbour with intensity change < thresh */

    /* scratch of the moves */
    gcut_energy *en;
    gcut_index *v0, *vA;       /* kz2: per pixel of view 0, -1 none */
    int *rmatch;               /* kz2: right pixel -> left pixel */
    gcut_index *mv;            /* multicam: var per pixel of all views */
    /* multicam I+II: per pair k and pixel p of view pv[k][0] (k*N + p): the
     * variable of the active interaction at f(p) != alpha (y0) and of the
     * interaction at alpha (yA), -1 none; m12_cap entries each */
    gcut_index *m12_y0, *m12_yA;
    size_t m12_cap;
    /* kz2 direct graph (the default move path; gcut__kz2_build is the
     * energy-API path used for checking, GCUT_SCENE_MOVE_API) */
    gcut_graph *g;
    double *tsrc, *tsnk;       /* per node: E(1), E(0) of the unary parts */
    gcut_index *ei, *ej;       /* edge buffer */
    double *ec, *er;
    size_t ebuf_cap, tbuf_cap;
    long st_pruned;            /* kz2: <p, alpha> fixed inactive by the bound (all moves) */

    /* statistics */
    double st_moves, st_seconds, st_maxflow, st_energy, st_cycles, st_occluded;
};

/* partner column offset of views i -> j at label l */
int gcut__scene_delta(const gcut_scene *s, int i, int j, int l);
/* ensure the cost table for the pair mode (0: the single pair (0,1)); the BT
 * truncation is GCUT_SCENE_TRUNC or, when unset, default_trunc */
gcut_status gcut__scene_costs(gcut_scene *s, int pairs_mode, double default_trunc);
/* K heuristic and lambda from the options (pair 0 of the table) */
void gcut__scene_params(gcut_scene *s, double default_thresh);
/* intensity change between pixels a and b of view v: max over bands */
int gcut__scene_dI(const gcut_scene *s, int v, long a, long b);
/* label order for the run */
gcut_status gcut__scene_order(gcut_scene *s);
/* similarity bits s->sim for the threshold s->thresh */
gcut_status gcut__scene_sim(gcut_scene *s);
/* the setup of a run, in this order: costs (pairs_mode, default_trunc), params
 * (default_thresh), label order, similarity bits */
/* GCUT_EMISUSE for a call made from inside the progress callback */
gcut_status gcut__scene_refuse_running(gcut_scene *s, const char *what);
/* Calls the progress callback (if any) after a move; non-zero: cancel. */
int gcut__scene_report(gcut_scene *s, int cycle, int label, double energy);
gcut_status gcut__scene_prepare(gcut_scene *s, int pairs_mode, double default_trunc,
                                double default_thresh);

/* kz2: energy 4.4 of a configuration (disp[p] = -1 occluded); INF when it
 * violates uniqueness. */
double gcut__kz2_energy(const gcut_scene *s, const int *disp);
/* kz2: build the alpha-expansion energy around disp into s->en (reset first);
 * s->v0[p] / s->vA[p] = variable of the active assignment of p (d != alpha)
 * and of <p, alpha>. */
gcut_status gcut__kz2_build(gcut_scene *s, int alpha, const int *disp);
/* kz2: the same move as a graph built directly (gcut_graph.h), with the
 * assignments <p, alpha> that cannot be active in any minimizer of the move
 * left out (D - K > sum of their smoothness weights); solves it and writes the
 * configuration of the minimizer into nw.  *pruned: how many were left out. */
gcut_status gcut__kz2_graph_move(gcut_scene *s, int alpha, const int *disp, int *nw, long *pruned);
/* smoothness weight of alg. II between left pixels p, p2 (neighbours) at d */
double gcut__kz2_V(const gcut_scene *s, long p, long p2, int d);

/* multicam: energy 4.2 (INF on a visibility violation) of labels (nv*N). */
double gcut__mc_energy(const gcut_scene *s, const int *lab);
gcut_status gcut__mc_build(gcut_scene *s, int alpha, const int *lab);
/* multicam: add the visibility terms of the expansion on alpha around lab
 * (variables s->mv) to s->en */
gcut_status gcut__mc_add_vis(gcut_scene *s, int alpha, const int *lab);
/* multicam and I+II: Potts smoothness in every view with weight lambda (3 lambda
 * between neighbours of similar intensity, s->sim): gcut__mc_potts_energy returns e
 * plus its value for lab; gcut__mc_add_potts adds its terms of the expansion around
 * lab (variables s->mv) to s->en and returns the first failing gcut_energy status
 * (s->msg untouched) */
double gcut__mc_potts_energy(const gcut_scene *s, const int *lab, double lambda, double e);
gcut_status gcut__mc_add_potts(gcut_scene *s, const int *lab, double lambda);

/* multicam I+II (sec. 4.2 energy 4.1 with both smoothness terms; lambda1 =
 * lambda2 = lambda / 2).  act[k*N + p] = 1 when the interaction of pixel p of
 * view pv[k][0] at its label f(p) is active.  Energy 4.1 without its constant
 * (sum over active interactions of cost - K, Potts lambda1 with threshold
 * s->thresh, interaction smoothness lambda2 with threshold 8); INF when
 * visibility or consistency is violated. */
double gcut__m12_energy(const gcut_scene *s, const int *lab, const unsigned char *act);
/* the expansion on alpha around (lab, act) into s->en: x = s->mv (pixels),
 * y = s->m12_y0 / s->m12_yA (interactions) */
gcut_status gcut__m12_build(gcut_scene *s, int alpha, const int *lab, const unsigned char *act);
/* the configuration encoded by an assignment of the move's variables
 * (val[var] in {0,1}) */
void gcut__m12_decode(const gcut_scene *s, int alpha, const int *lab, const unsigned char *act,
                      const unsigned char *val, int *nlab, unsigned char *nact);

/* number of violated visibility pairs (0 for a valid configuration) */
long gcut__mc_violations(const gcut_scene *s, const int *lab);

#endif
