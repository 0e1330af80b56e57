/*
 * mrf_internal.h -- private layout of gcut_mrf, shared by mrf*.c and roy*.c.
 */
#ifndef GCUT_MRF_INTERNAL_H
#define GCUT_MRF_INTERNAL_H

#include "gcut_internal.h"

typedef struct gcut__gridflow gcut__gridflow; /* mrf_grid.c */

struct gcut_mrf {
    gcut__mem mem;
    gcut_allocator user_a; /* the caller's allocator, also given to the graph */
    int has_user_a;
    char err[GCUT_ERRMSG_SIZE];

    gcut_index n; /* sites */
    int L;        /* labels */
    int *f;       /* current labeling, n */

    double *D; /* data costs, D[p*L + l] */
    int have_data;

    int vkind;     /* GCUT_V_* */
    double p0, p1; /* POTTS / LINEAR / QUADRATIC parameters */
    double *V;     /* TABLE: L*L, CONVEX: L */
    size_t V_len;
    int have_smooth;

    /* pairs (e1[k], e2[k]) with weight ew[k] > 0: term ew[k] * V(f[e1], f[e2]) */
    size_t m, m_cap;
    gcut_index *e1, *e2;
    double *ew;
    int grid, conn;
    gcut_index dims[3];
    double *gw;     /* grid weights, K*n (offset-major, 0 outside the grid); NULL: all 1 */
    size_t gw_len;
    size_t grid_m;  /* pairs made by set_grid; more pairs => no grid fast path */
    int grid_solver; /* GCUT_MRF_GRID_SOLVER */
    gcut__gridflow *gf;
    double grid_e_new, st_trunc_move;

    /* options */
    int max_cycles;
    unsigned long seed;
    int fallback;
    int reuse;
    double recycle_limit; /* GCUT_MRF_RECYCLE_LIMIT */
    gcut_progress_fn cb;
    void *cb_ud;
    int running; /* inside gcut_mrf_optimize: the progress callback may only read */

    /* statistics of the last optimize */
    double st_cycles, st_moves, st_trunc, st_mfsec, st_energy, st_skipped, st_folds,
        st_seconds;

    gcut_graph *g; /* the move graph, kept (and reset) between moves and calls */
};

double gcut__mrf_V(const gcut_mrf *m, int a, int b);
double gcut__mrf_energy_of(const gcut_mrf *m, const int *f);
gcut_status gcut__mrf_check_metric(gcut_mrf *m);
gcut_status gcut__mrf_check_semimetric(gcut_mrf *m);
gcut_status gcut__mrf_check_convex(gcut_mrf *m);
/* mrf_move.c: swap == 0 expansion, 1 swap */
gcut_status gcut__mrf_moves(gcut_mrf *m, int swap);
/* mrf_exact.c */
gcut_status gcut__mrf_exact(gcut_mrf *m);
/* mrf_grid.c: grid fast path for expansion */
gcut_status gcut__mrf_grid_expand(gcut_mrf *m, int alpha, double *t0, double *t1, double *E,
                                  int *accepted);
int gcut__mrf_grid_sink(const gcut_mrf *m, size_t s);
size_t gcut__mrf_grid_take(gcut_mrf *m, int alpha, int *oldf, unsigned char *seg);
void gcut__gridflow_free(gcut_mrf *m);
void gcut__gridflow_invalidate(gcut_mrf *m);
/* the graph of m, created on first use with m's allocator, else reset */
gcut_status gcut__mrf_graph(gcut_mrf *m, gcut_index node_hint, gcut_index edge_hint);

#endif
