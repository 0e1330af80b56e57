/*
 * gcut_spec.h -- the .gce energy-spec language (part of gcut.h; include gcut.h).
 * The language is described in docs/dsl.md; the specs shipped are in energies/.
 *
 * Life cycle (every call returns a gcut_status; the message of the last failure
 * is gcut_spec_errmsg(s), "file:line:col: message" when it concerns the text):
 *
 *     gcut_spec *s;  gcut_diag dg;  gcut_array out;  double e;
 *     if (gcut_spec_parse_file(&s, "energies/stereo-potts.gce", NULL, &dg) != GCUT_OK) {
 *         fprintf(stderr, "%s:%d:%d: %s\n", dg.source, dg.line, dg.col, dg.msg);
 *         return 1;                                       (s is NULL then)
 *     }
 *     gcut_spec_set_param_str(s, "disparities", "16");    range-checked, names the param
 *     gcut_spec_bind(s, "left", &left);                   gcut_array, float samples, copied
 *     gcut_spec_bind(s, "right", &right);                 sizes checked against other inputs
 *     if (gcut_spec_run(s, &e) != GCUT_OK) puts(gcut_spec_errmsg(s));
 *     gcut_spec_output(s, 0, NULL, &out);                 first declared output (e.g. disparity*scale)
 *     gcut_spec_free(s);
 *
 * Parsing also checks the spec with the parameters' defaults (names, contexts,
 * shapes, label set, and whether the smooth term suits the optimizer: metric for
 * expansion, semimetric for swap, convex in a-b for exact, regular for binary).
 * Checks that depend on values set later are repeated by gcut_spec_check and by
 * gcut_spec_build/run, and are reported at the offending term's line:col.
 */
#ifndef GCUT_SPEC_H
#define GCUT_SPEC_H

#ifdef __cplusplus
extern "C" {
#endif

typedef struct gcut_spec gcut_spec;

/* Where a parse/check error was found.  Columns are 1-based bytes, tab = 1.
 * line == 0 when the error has no place in the text (e.g. file not found). */
typedef struct gcut_diag {
    char source[256];
    int line, col;
    char msg[512];
} gcut_diag;

/* An array input or output: w x h x d sites (d == 1 for images), c channels,
 * float samples, x fastest, then y, then z, channels interleaved. */
typedef struct gcut_array {
    gcut_index w, h, d;
    int c;
    float *data;
} gcut_array;

/* ---- limits (enforced; exceeding one is GCUT_ELIMIT with file:line:col) ---- */
#define GCUT_SPEC_MAX_BYTES      (1L << 20) /* size of a spec text                  */
#define GCUT_SPEC_MAX_TOKEN      256        /* bytes in one token (number, string)  */
#define GCUT_SPEC_MAX_NAME       63         /* bytes in a name                      */
#define GCUT_SPEC_MAX_DEPTH      64         /* expression nesting depth             */
#define GCUT_SPEC_MAX_NODES      8192       /* expression nodes in a spec           */
#define GCUT_SPEC_MAX_STATEMENTS 512        /* statements in a spec                 */
#define GCUT_SPEC_MAX_INPUTS     16
#define GCUT_SPEC_MAX_PARAMS     64
#define GCUT_SPEC_MAX_LETS       128
#define GCUT_SPEC_MAX_OUTPUTS    8
#define GCUT_SPEC_MAX_FIXES      8
#define GCUT_SPEC_MAX_LABELS     1024       /* labels in a labeling model           */
#define GCUT_SPEC_MAX_PROGRAM    1024       /* compiled instructions per term       */
#define GCUT_SPEC_MAX_CHANNELS   4

/* Cost used for "inf" data costs in labeling models (the binary model uses true
 * infinite t-links). */
#define GCUT_SPEC_HARD_COST 1e9

/* ---- input kinds and parameter types (describe) --------------------------- */
#define GCUT_SPEC_IN_GRAY    1 /* 2-D, 1 channel                                  */
#define GCUT_SPEC_IN_RGB     2 /* 2-D, 3 channels                                 */
#define GCUT_SPEC_IN_VOLUME  3 /* 3-D, 1 channel                                  */
#define GCUT_SPEC_IN_SEEDS   4 /* 2-D or 3-D, 1 channel: 255 object, 0 bkg, else free */
#define GCUT_SPEC_IN_CAMERAS 5 /* camera set (multi-view models; see docs/dsl.md)  */

#define GCUT_SPEC_P_INT    1
#define GCUT_SPEC_P_REAL   2
#define GCUT_SPEC_P_BOOL   3
#define GCUT_SPEC_P_CHOICE 4 /* value = index of the chosen name                  */

/* Statistics (gcut_spec_stat). */
#define GCUT_SPEC_STAT_BUILD_SECONDS    1 /* evaluating data costs, weights, seeds   */
#define GCUT_SPEC_STAT_OPTIMIZE_SECONDS 2 /* graph construction + max-flow(s)        */
#define GCUT_SPEC_STAT_ENERGY           3
#define GCUT_SPEC_STAT_LABELS           4
#define GCUT_SPEC_STAT_SITES            5
#define GCUT_SPEC_STAT_CYCLES           6
#define GCUT_SPEC_STAT_SMOOTH_KIND      7 /* GCUT_V_* chosen for the smooth term      */
#define GCUT_SPEC_STAT_GLOBAL_MIN       8 /* 1 if the optimizer finds the global minimum
                                             (binary model, exact), 0 (expansion/swap) */
#define GCUT_SPEC_STAT_MODEL_K          9 /* kz, multicam: the K used (set or sec. 4.5.2) */
#define GCUT_SPEC_STAT_MODEL_LAMBDA    10 /* kz, multicam: the lambda used             */
#define GCUT_SPEC_STAT_OCCLUDED        11 /* kz: occluded reference pixels (before fill) */
#define GCUT_SPEC_STAT_MOVES          12 /* labeling models: max-flow moves of the last run */
#define GCUT_SPEC_STAT_WARM           13 /* 1 if the last run started from gcut_spec_set_labels */
#define GCUT_SPEC_STAT_START_ENERGY   14 /* energy of that start labeling (NaN if cold)     */
#define GCUT_SPEC_STAT_STOPPED        15 /* 1 if the last run was stopped by a run option
                                             (GCUT_SPEC_RUN_MAX_MOVES, _TOLERANCE)          */

/* Run options (gcut_spec_set_run_option).  They override the spec's 'optimize'
 * statement for the move optimizers of the labeling model (expansion, swap) and
 * stay until changed; the default of each is "as the spec says". */
#define GCUT_SPEC_RUN_CYCLES      1 /* max cycles; -1 (default): the spec's 'cycles';
                                       0: until convergence                          */
#define GCUT_SPEC_RUN_WARM_CYCLES 2 /* the same for runs that start from a labeling
                                       given by gcut_spec_set_labels; -1 (default):
                                       as GCUT_SPEC_RUN_CYCLES                       */
#define GCUT_SPEC_RUN_MAX_MOVES   3 /* stop after N max-flow moves (part of a cycle is
                                       fine); 0 (default): no limit                  */
#define GCUT_SPEC_RUN_TOLERANCE   4 /* stop as soon as the last W moves (W = the
                                       window below) together lowered the energy by
                                       less than this fraction of it; 0 (default): off */
#define GCUT_SPEC_RUN_SEED        5 /* label order seed (see GCUT_MRF_SEED); -1
                                       (default): the spec's 'seed'                  */
#define GCUT_SPEC_RUN_WINDOW      6 /* W of GCUT_SPEC_RUN_TOLERANCE, in moves (at most
                                       GCUT_SPEC_MAX_LABELS); 0 (default): n_labels,
                                       one cycle's worth                             */

/* ---- parse ------------------------------------------------------------------
 * text[0..len) need not be NUL-terminated; name is used in messages (may be NULL:
 * "<spec>").  On failure *out is NULL and diag (may be NULL) holds the place and
 * the message; the status is GCUT_EPARSE (syntax, names, types), GCUT_ELIMIT,
 * GCUT_ENOTREGULAR (smooth term unfit for the optimizer), GCUT_ERANGE (a default
 * outside its range), GCUT_ENOMEM or GCUT_EIO. */
GCUT_API gcut_status gcut_spec_parse(gcut_spec **out, const char *text, size_t len,
                                     const char *name, const gcut_allocator *a,
                                     gcut_diag *diag);
GCUT_API gcut_status gcut_spec_parse_file(gcut_spec **out, const char *path,
                                          const gcut_allocator *a, gcut_diag *diag);
GCUT_API void gcut_spec_free(gcut_spec *s);

/* Message of the last failure on s ("" if none); never NULL. */
GCUT_API const char *gcut_spec_errmsg(const gcut_spec *s);
/* The place of the last failure on s (line 0 if none or not in the text). */
GCUT_API const gcut_diag *gcut_spec_last_diag(const gcut_spec *s);

/* ---- describe ----------------------------------------------------------------
 * Strings returned stay valid until gcut_spec_free.  Indices are 0-based in
 * declaration order. */
GCUT_API const char *gcut_spec_description(const gcut_spec *s); /* "" if none      */
GCUT_API int gcut_spec_input_count(const gcut_spec *s);
/* kind GCUT_SPEC_IN_*, bits 8/16 (0: not stated), doc "" if none.  Any out
 * pointer may be NULL. */
GCUT_API gcut_status gcut_spec_input_info(const gcut_spec *s, int i, const char **name,
                                          int *kind, int *bits, const char **doc);
/* 1 if input i was declared 'optional' (it need not be bound: e.g. roy.gce takes
 * either a camera set 'views' or the pair 'left', 'right'). */
GCUT_API int gcut_spec_input_optional(const gcut_spec *s, int i);
GCUT_API int gcut_spec_param_count(const gcut_spec *s);
/* type GCUT_SPEC_P_*; value = the current value (the default until set; NaN for
 * an input-dependent default not yet computed); lo/hi the documented range;
 * deflt = the default as written ("16", "sqrt(avg(...))"); choices = the names of
 * a choice parameter separated by '|' ("" otherwise). */
GCUT_API gcut_status gcut_spec_param_info(const gcut_spec *s, int i, const char **name,
                                          int *type, double *value, double *lo,
                                          double *hi, const char **deflt,
                                          const char **choices, const char **doc);
GCUT_API int gcut_spec_output_count(const gcut_spec *s);
GCUT_API gcut_status gcut_spec_output_info(const gcut_spec *s, int i, const char **name,
                                           const char **doc);
/* A ready-made text listing (what `gcut describe` prints), NUL-terminated into
 * buf[0..size); *needed (may be NULL) receives the full length + 1.  GCUT_EOVERFLOW
 * when it does not fit (the listing is cut at size - 1 bytes; pass size 0 to ask). */
GCUT_API gcut_status gcut_spec_describe(const gcut_spec *s, char *buf, size_t size,
                                        size_t *needed);

/* ---- parameters ----------------------------------------------------------------
 * By name; GCUT_EINVAL "unknown parameter 'x'" (get_param too: the message is
 * in gcut_spec_errmsg), GCUT_ERANGE "parameter 'x' = v is outside [lo, hi]" /
 * "is not an integer".  set_param_str parses a decimal number ([+-]digits[.digits]
 * [e[+-]digits]; no hex, inf, nan or blanks), true/false, on/off or yes/no for
 * bool, or a choice name. */
GCUT_API gcut_status gcut_spec_set_param(gcut_spec *s, const char *name, double value);
GCUT_API gcut_status gcut_spec_set_param_str(gcut_spec *s, const char *name,
                                             const char *value);
GCUT_API gcut_status gcut_spec_get_param(const gcut_spec *s, const char *name,
                                         double *value);
/* Re-run the load-time checks with the current parameter values (no inputs). */
GCUT_API gcut_status gcut_spec_check(gcut_spec *s);

/* ---- inputs --------------------------------------------------------------------
 * Bind an array to a declared input (the samples are copied).  Checks: the name
 * exists, channels fit the kind (gray/volume/seeds 1, rgb 3), images have d == 1,
 * and every bound grid input has the same w x h x d as the others
 * ("input 'right' is 450x375x1 but 'left' is 384x288x1"). */
GCUT_API gcut_status gcut_spec_bind(gcut_spec *s, const char *name, const gcut_array *a);
/* Forget the array (or camera set) bound to input `name`, or to every input when
 * name is NULL, with the costs and results built from it: a new set of inputs of
 * another size can then be bound one by one (a stream whose frame size changes).
 * GCUT_EINVAL for an unknown name. */
GCUT_API gcut_status gcut_spec_unbind(gcut_spec *s, const char *name);
/* Camera sets (multi-view models): view i of input `name`, image + row-major
 * 3x4 projection matrix P.  Views are bound in order 0, 1, 2, ... (binding view
 * i < count again replaces it); all views have the same size and channels (1 or
 * 3, samples 0..255).  The models kz, multicam and roy take rectified sets: P =
 * c [I | (ox, oy, 0)^T] for any c != 0 (docs/cameras.md sec. 4), i.e. at
 * disparity d the reference pixel (x, y) is seen at (x + ox d, y + oy d); the
 * reference view is the one with (ox, oy) = (0, 0).  P == NULL means [I | 0]. */
GCUT_API gcut_status gcut_spec_bind_view(gcut_spec *s, const char *name, int view,
                                         const gcut_array *image, const double P[12]);

/* ---- evaluate and run ----------------------------------------------------------
 * build: evaluate the data costs (sites x labels, label fastest), the per-edge
 * weights and the fixed sites.  run: build (if needed) + optimize + outputs.
 * *energy (may be NULL) gets the energy of the result. */
GCUT_API gcut_status gcut_spec_build(gcut_spec *s);
/* The callback is called after every move (gcut_mrf_set_progress); for the scene
 * models (kz, multicam) after every expansion move, for roy and the binary model
 * once after their one max-flow (label -1).  Non-zero cancels: GCUT_ECANCELLED, the
 * best result so far readable (for roy and binary: the whole result). */
GCUT_API gcut_status gcut_spec_set_progress(gcut_spec *s, gcut_progress_fn fn, void *ud);
GCUT_API gcut_status gcut_spec_run(gcut_spec *s, double *energy);

/* The built costs (valid until the next build/run/bind/set_param or free):
 * data[p*L + l]; weights: one block of n_sites doubles per grid offset in the
 * order of gcut_grid_offsets (weight of edge p -> p + offset; 0 past the border). */
GCUT_API gcut_status gcut_spec_data_costs(const gcut_spec *s, const float **data,
                                          size_t *n, int *n_labels);
GCUT_API gcut_status gcut_spec_weights(const gcut_spec *s, const double **w, size_t *n,
                                       int *n_offsets);
/* Label values (label i has value values[i]). */
GCUT_API gcut_status gcut_spec_label_values(const gcut_spec *s, const double **values,
                                            int *n_labels);

/* Results of the last run: i in 0..output_count-1 are the declared outputs in
 * order; i == -1 is the label map (label values).  Or by name (i ignored when
 * name != NULL; "label" is the label map).  out->data belongs to s and stays valid
 * until the next bind, set_param, build, run or free.  GCUT_EMISUSE before a run. */
GCUT_API gcut_status gcut_spec_output(const gcut_spec *s, int i, const char *name,
                                      gcut_array *out);
GCUT_API gcut_status gcut_spec_stat(const gcut_spec *s, int stat, double *value);

/* ---- warm start -----------------------------------------------------------------
 * gcut_spec_set_labels: the labeling the next gcut_spec_run starts from, instead of
 * all label 0: label indices 0..L-1 (label i has value values[i] of
 * gcut_spec_label_values), one per site, x fastest (n == sites).  Checked at once
 * as far as the spec knows its sizes (the bound inputs' size; the label count
 * unless a parameter changed since the last check/build), and fully again by the
 * run: GCUT_EINVAL "start labeling has N labels but the spec has M sites",
 * GCUT_ERANGE "start labeling: label 17 at site 5 (x 5, y 0, z 0) is outside
 * 0..15".  The labeling is copied, used by the next run only (cleared by it,
 * whatever its outcome); labels == NULL clears it.  The run's energy is never
 * above the start labeling's (GCUT_SPEC_STAT_START_ENERGY).  Labeling model:
 * expansion and swap move from it; exact and the binary model find the global
 * minimum anyway (the start is checked, then not needed).  Multi-view models:
 * GCUT_EUNSUPPORTED.
 * gcut_spec_get_labels: the label indices of the last run (n == sites);
 * GCUT_EMISUSE before a run or after a bind/set_param/build (like outputs).
 * Typical video loop: run frame k, get_labels(prev), bind frame k+1,
 * set_labels(prev), run. */
GCUT_API gcut_status gcut_spec_set_labels(gcut_spec *s, const int *labels, size_t n);
GCUT_API gcut_status gcut_spec_get_labels(const gcut_spec *s, int *labels, size_t n);
/* GCUT_SPEC_RUN_* options; GCUT_EINVAL for an unknown option, GCUT_ERANGE for a
 * value outside its range (integers where integers are meant). */
GCUT_API gcut_status gcut_spec_set_run_option(gcut_spec *s, int option, double value);
GCUT_API gcut_status gcut_spec_get_run_option(const gcut_spec *s, int option, double *value);

#ifdef __cplusplus
}
#endif
#endif /* GCUT_SPEC_H */
