/*
 * spec_internal.h -- private structures of the .gce language (lexer/parser in
 * spec_parse.c, compiler/evaluator in spec_eval.c, API in spec_api.c, solvers in
 * spec_run.c).  Not API.
 */
#ifndef GCUT_SPEC_INTERNAL_H
#define GCUT_SPEC_INTERNAL_H

#include "gcut_internal.h"

/* ---- expressions ----------------------------------------------------------- */
#define SX_NUM   1  /* num                                      */
#define SX_NAME  2  /* name                                     */
#define SX_CALL  3  /* name(kid...)                             */
#define SX_BIN   4  /* kid[0] op kid[1]                         */
#define SX_UN    5  /* op kid[0]                                */
#define SX_INDEX 6  /* name[kid...]                             */

/* operator codes beyond single characters */
#define OP_EQ  256
#define OP_NE  257
#define OP_LE  258
#define OP_GE  259
#define OP_AND 260
#define OP_OR  261
#define OP_DOTDOT 262

#define SX_MAXKID 4

typedef struct gcut__sx gcut__sx;
struct gcut__sx {
    int kind, op, line, col, nkid;
    double num;
    const char *name;
    gcut__sx *kid[SX_MAXKID];
};

/* ---- declarations ------------------------------------------------------------ */
typedef struct sp_input {
    const char *name, *doc;
    int kind, bits, line, col;
    int bound;
    gcut_array arr;           /* arr.data owned (copied at bind)           */
    size_t n;                 /* floats in arr.data                        */
    float *bt_lo[2], *bt_hi[2]; /* BT intervals, [0]: 2 neighbours, [1]: 4  */
    float *bt_val;            /* row-planar copy of the samples for bt()   */
    int n_views;              /* cameras: views bound                      */
    int optional;             /* declared 'optional': need not be bound     */
    float **vimg;             /* cameras: n_views images (owned), vw x vh x vc */
    double *vP;               /* cameras: 12 per view, row-major 3x4 P      */
    int v_cap, vc;
    gcut_index vw, vh;
} sp_input;

typedef struct sp_param {
    const char *name, *doc, *deftext, *choices;
    int type, line, col, has_range, is_set, is_auto;
    double value, lo, hi;
    gcut__sx *def;
} sp_param;

typedef struct sp_let {
    const char *name;
    gcut__sx *e;
    int line, col, busy;
} sp_let;

typedef struct sp_output {
    const char *name, *doc;
    gcut__sx *e;
    int line, col;
} sp_output;

typedef struct sp_fix {
    gcut__sx *value, *cond;
    int line, col;
} sp_fix;

#define MODEL_LABELING 1
#define MODEL_BINARY   2
#define MODEL_KZ       3 /* multi-view models (spec_views.c)                */
#define MODEL_MULTICAM 4
#define MODEL_ROY      5

typedef struct sp_block { struct sp_block *next; size_t size, used; } sp_block;

#define SPEC_N_RUNOPT 7            /* GCUT_SPEC_RUN_* are 1..6                 */

struct gcut_spec {
    gcut__mem mem;
    char errmsg[GCUT_ERRMSG_SIZE];
    gcut_diag diag;
    char source[256];
    sp_block *arena;
    int n_nodes;

    const char *desc;
    sp_input in[GCUT_SPEC_MAX_INPUTS];   int n_in;
    sp_param par[GCUT_SPEC_MAX_PARAMS];  int n_par;
    sp_let let[GCUT_SPEC_MAX_LETS];      int n_let;
    sp_output out[GCUT_SPEC_MAX_OUTPUTS]; int n_out;
    sp_fix fix[GCUT_SPEC_MAX_FIXES];     int n_fix;

    gcut__sx *lab_lo, *lab_hi, *lab_step; int lab_line, lab_col;
    int model, model_line, model_col;
    int nbh, nbh_line, nbh_col;
    gcut__sx *data, *smooth, *weight;
    int optimizer, opt_line, opt_col, fallback;
    gcut__sx *opt_cycles, *opt_seed;

    /* derived when built */
    int L;
    double *labval;            /* L label values                          */
    double *vtab;              /* L*L smooth table (label indices)        */
    int vkind;                 /* GCUT_V_* classified                     */
    double vp0, vp1;
    gcut_index W, H, D;
    size_t n_sites;
    float *costs;  size_t n_costs;
    double *wts;   size_t n_wts;  int n_off;
    int offs[3 * 13];
    int *fixlab;               /* n_sites: -1 free, else label index      */
    int built;
    int costs_big;             /* some data cost > GCUT_SPEC_HARD_COST (or inf) */
    /* results */
    float *occ;                /* model kz: n_sites, 1 = occluded (last run)  */
    double mv_K, mv_lambda, mv_occluded; /* multi-view: last run's K, lambda, occlusions */
    float *res_label;
    float *res_out[GCUT_SPEC_MAX_OUTPUTS];
    int has_result;
    double energy, t_build, t_opt, cycles;
    gcut_progress_fn progress; void *progress_ud;
    int running;               /* inside gcut_spec_run: the callback may only read */
    int par_limit;             /* CTX_PARAM: params [0, par_limit) visible */

    /* warm start and run options (gcut_spec_set_labels, gcut_spec_get_labels,
     * gcut_spec_set_run_option; spec_api.c, spec_run.c) */
    int *start;                /* start labeling of the next run, or NULL (owned) */
    size_t n_start;
    int *last;                 /* label indices of the last run, or NULL (owned)  */
    size_t n_last;
    int labels_current;        /* L and labval match the parameters            */
    double runopt[SPEC_N_RUNOPT]; /* [GCUT_SPEC_RUN_*]; [0] unused            */
    int warm, stopped;         /* last run: started from a labeling; stopped by a run option */
    double start_energy;       /* last run: energy of the start labeling, NaN if none */
    double moves;              /* last run: max-flow moves                     */
};

/* ---- spec_parse.c ------------------------------------------------------------ */
gcut_status gcut__spec_parse_text(gcut_spec *s, const char *text, size_t len);
void *gcut__spec_arena(gcut_spec *s, size_t n);
/* record a failure located at line:col in s->diag and s->errmsg */
gcut_status gcut__spec_err(gcut_spec *s, gcut_status code, int line, int col,
                           const char *fmt, ...);
int gcut__spec_builtin(const char *name, int *min_args, int *max_args);

/* ---- spec_eval.c --------------------------------------------------------------- */
/* evaluation contexts */
#define CTX_CONST  1 /* params, labels bounds, optimizer settings            */
#define CTX_PARAM  2 /* param defaults: constants + global functions of inputs */
#define CTX_DATA   3 /* x y z label, inputs                                  */
#define CTX_SMOOTH 4 /* a b                                                  */
#define CTX_WEIGHT 5 /* x y z dist, inputs at p, input[q]                     */
#define CTX_SITE   6 /* fix: x y z, inputs                                   */
#define CTX_OUTPUT 7 /* x y z label, inputs                                  */

typedef struct gcut__prog gcut__prog;

/* Compile e for context ctx.  check_only: no inputs are needed (channel counts
 * from the kinds).  Returns NULL with the error recorded in s. */
gcut__prog *gcut__prog_compile(gcut_spec *s, const gcut__sx *e, int ctx, int check_only,
                               gcut_status *st);
void gcut__prog_free(gcut_spec *s, gcut__prog *p);
/* 1 if the program used a parameter whose value is not known yet (check mode). */
int gcut__prog_uses_unknown(const gcut__prog *p);
/* A scalar expression (CTX_CONST / CTX_PARAM) -> value. */
gcut_status gcut__eval_scalar(gcut_spec *s, const gcut__sx *e, int ctx, double *v);
/* Evaluate a constant-context expression quickly when it has no input dependence;
 * returns 1 and *v, or 0 when it needs inputs. */
/* 1 if e is constant (no inputs, no parameter computed from them); 0 if not,
 * with *status GCUT_ENOMEM (and the message set) when that could not be told */
int gcut__sx_is_const(gcut_spec *s, const gcut__sx *e, gcut_status *status);
/* Smooth table: V(labval[i], labval[j]) into s->vtab (L*L). */
gcut_status gcut__eval_smooth(gcut_spec *s);
/* Data costs into s->costs (also applies fixes), weights into s->wts. */
gcut_status gcut__eval_data(gcut_spec *s);
gcut_status gcut__eval_weights(gcut_spec *s);
gcut_status gcut__eval_fixes(gcut_spec *s);
/* Output k (or -1: label map) per site into dst. */
gcut_status gcut__eval_output(gcut_spec *s, int k, const int *labels, float *dst);
/* Compile-only check of a term (load time, no inputs). */
gcut_status gcut__check_term(gcut_spec *s, const gcut__sx *e, int ctx);
/* Prepare the BT interval images of input i for nb neighbours (2 or 4). */
gcut_status gcut__bt_prepare(gcut_spec *s, sp_input *in, int nb);

/* Forward grid offsets (dx,dy,dz) of a connectivity, in the spec's own order
 * (x-major forward half of the neighbourhood); returns the count. */
int gcut__spec_offsets(int connectivity, int *offs);
/* E(labels) = sum D + sum w V, from the built costs. */
double gcut__spec_energy(const gcut_spec *s, const int *labels);

/* ---- spec_api.c ------------------------------------------------------------------ */
gcut_status gcut__spec_resolve_params(gcut_spec *s);
gcut_status gcut__spec_check_smooth(gcut_spec *s, int at_load);

/* ---- spec_run.c ------------------------------------------------------------------ */
gcut_status gcut__spec_optimize(gcut_spec *s, int *labels);
/* optimize from start (NULL: all 0), with the run options in s->runopt */
gcut_status gcut__spec_optimize_ex(gcut_spec *s, int *labels, const int *start);

/* ---- spec_views.c (models kz, multicam, roy) ---------------------------------------- */
#define SPEC_MULTIVIEW(s) ((s)->model == MODEL_KZ || (s)->model == MODEL_MULTICAM || (s)->model == MODEL_ROY)
#define SPEC_MAX_VIEWS 64
gcut_status gcut__spec_views_bind(gcut_spec *s, sp_input *in, int view, const gcut_array *im,
                                  const double P[12]);
void gcut__spec_views_free(gcut_spec *s, sp_input *in);
/* load-time checks of the inputs and labels of a multi-view model */
gcut_status gcut__spec_views_check(gcut_spec *s);
/* build (after params are resolved): sizes, labels, Roy's cost volume */
gcut_status gcut__spec_views_build(gcut_spec *s);
gcut_status gcut__spec_views_optimize(gcut_spec *s, int *labels);

#endif /* GCUT_SPEC_INTERNAL_H */
