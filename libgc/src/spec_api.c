/*
 * spec_api.c -- the gcut_spec_* API: parse + load-time checks, describe,
 * parameters, inputs, building the costs, results.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <errno.h>
#include <math.h>
#include "spec_internal.h"

static sp_param *find_param(const gcut_spec *s, const char *name);
static void drop_built(gcut_spec *s);

/* ---- smooth term: classification and the optimizer's condition ---------------- */
static int near(double a, double b) { return fabs(a - b) <= 1e-9 * (1 + fabs(a) + fabs(b)); }

static gcut_status smooth_fail(gcut_spec *s, const char *what, int i, int j, int k)
{
    const double *V = s->vtab, *lv = s->labval;
    int L = s->L, line = s->smooth ? s->smooth->line : s->lab_line;
    int col = s->smooth ? s->smooth->col : s->lab_col;
    char b[400];
    if (k >= 0)
        gcut__format(b, sizeof b, "smooth term is not %s: V(%g, %g) = %g > V(%g, %g) + V(%g, %g) = %g",
                     what, lv[i], lv[k], V[i * L + k], lv[i], lv[j], lv[j], lv[k],
                     V[i * L + j] + V[j * L + k]);
    else
        gcut__format(b, sizeof b, "smooth term is not %s: V(%g, %g) = %g, V(%g, %g) = %g", what,
                     lv[i], lv[j], V[i * L + j], lv[j], lv[i], V[j * L + i]);
    return gcut__spec_err(s, GCUT_ENOTREGULAR, line, col, "%s", b);
}

gcut_status gcut__spec_check_smooth(gcut_spec *s, int at_load)
{
    int L = s->L, i, j, k, dist_only = 1;
    const double *V = s->vtab;
    double sc, T;
    gcut_status st = gcut__eval_smooth(s);
    (void)at_load;
    if (st != GCUT_OK) return st;
    for (i = 0; i < L && dist_only; i++)
        for (j = 0; j < L; j++)
            if (!near(V[i * L + j], V[i > j ? i - j : j - i])) { dist_only = 0; break; }
    s->vkind = GCUT_V_TABLE; s->vp0 = 1; s->vp1 = -1;
    if (dist_only) {
        int potts = 1, lin = 1, quad = 1;
        sc = V[1];
        for (k = 2; k < L; k++) if (!near(V[k], sc)) potts = 0;
        if (!near(V[0], 0)) potts = lin = quad = 0;
        T = sc > 0 ? V[L - 1] / sc : 0;
        for (k = 0; k < L && sc > 0; k++) {
            double kk = (double)k;
            if (!near(V[k], sc * (kk < T ? kk : T))) lin = 0;
            if (!near(V[k], sc * (kk * kk < T ? kk * kk : T))) quad = 0;
        }
        if (sc <= 0) lin = quad = 0;
        if (potts) { s->vkind = GCUT_V_POTTS; s->vp0 = sc; }
        else if (lin) { s->vkind = GCUT_V_LINEAR; s->vp0 = sc; s->vp1 = T >= L - 1 ? -1 : T; }
        else if (quad) { s->vkind = GCUT_V_QUADRATIC; s->vp0 = sc;
                         s->vp1 = T >= (double)(L - 1) * (L - 1) ? -1 : T; }
        else s->vkind = s->optimizer == GCUT_OPT_EXACT ? GCUT_V_CONVEX : GCUT_V_TABLE;
    }
    if (s->model == MODEL_BINARY) {
        if (V[1] + V[2] < V[0] + V[3] - 1e-9 * (1 + fabs(V[0] + V[3])))
        {
            char b[300];
            gcut__format(b, sizeof b, "smooth term is not regular (needed by the binary model): V(0,1) + V(1,0) = %g < V(0,0) + V(1,1) = %g",
                         V[1] + V[2], V[0] + V[3]);
            return gcut__spec_err(s, GCUT_ENOTREGULAR, s->smooth ? s->smooth->line : s->model_line,
                                  s->smooth ? s->smooth->col : s->model_col, "%s", b);
        }
        return GCUT_OK;
    }
    if (s->optimizer == GCUT_OPT_EXACT) {
        if (!dist_only) {
            for (i = 0; i < L; i++) for (j = 0; j < L; j++)
                if (!near(V[i * L + j], V[j * L + i])) return smooth_fail(s, "symmetric (needed by exact)", i, j, -1);
            for (i = 0; i < L; i++) for (j = 0; j < L; j++)
                if (!near(V[i * L + j], V[i > j ? i - j : j - i]))
                    return smooth_fail(s, "a function of a - b (needed by exact)", i, j, -1);
        }
        for (k = 0; k + 1 < L; k++) {
            double left = k == 0 ? V[1] : V[k - 1];
            if (left - 2 * V[k] + V[k + 1] < -1e-9 * (1 + fabs(V[k]))) {
                char b[300];
                gcut__format(b, sizeof b, "smooth term is not convex in a - b (needed by exact): V at |a-b| = %d, %d, %d is %g, %g, %g",
                             k == 0 ? 1 : k - 1, k, k + 1, left, V[k], V[k + 1]);
                return gcut__spec_err(s, GCUT_ENOTREGULAR, s->smooth ? s->smooth->line : s->opt_line,
                                      s->smooth ? s->smooth->col : s->opt_col, "%s", b);
            }
        }
        return GCUT_OK;
    }
    /* expansion: metric; swap: semimetric */
    for (i = 0; i < L; i++)
        for (j = 0; j < L; j++) {
            double v = V[i * L + j];
            if (!near(v, V[j * L + i])) return smooth_fail(s, "symmetric", i, j, -1);
            if ((i == j) != (v == 0)) {
                char b[300];
                gcut__format(b, sizeof b, "smooth term is not a %s: V(%g, %g) = %g (must be 0 exactly when a == b)",
                             s->optimizer == GCUT_OPT_SWAP ? "semimetric" : "metric",
                             s->labval[i], s->labval[j], v);
                return gcut__spec_err(s, GCUT_ENOTREGULAR, s->smooth ? s->smooth->line : s->opt_line,
                                      s->smooth ? s->smooth->col : s->opt_col, "%s", b);
            }
        }
    if (s->optimizer == GCUT_OPT_EXPANSION && s->fallback == GCUT_FALLBACK_NONE) {
        if (dist_only) {
            for (i = 1; i < L; i++)
                for (j = 1; i + j < L; j++)
                    if (V[i + j] > V[i] + V[j] + 1e-9 * (1 + V[i + j]))
                        return smooth_fail(s, "a metric (needed by expansion)", 0, i, i + j);
        } else {
            if (L > 256)
                return gcut__spec_err(s, GCUT_ELIMIT, s->smooth->line, s->smooth->col,
                                      "a general smooth table is limited to 256 labels (have %d)", L);
            for (i = 0; i < L; i++)
                for (j = 0; j < L; j++)
                    for (k = 0; k < L; k++)
                        if (V[i * L + k] > V[i * L + j] + V[j * L + k] + 1e-9 * (1 + V[i * L + k]))
                            return smooth_fail(s, "a metric (needed by expansion)", i, j, k);
        }
    }
    return GCUT_OK;
}

/* ---- labels --------------------------------------------------------------------- */
static gcut_status make_labels(gcut_spec *s)
{
    double lo, hi, step = 1, n;
    int L, i;
    gcut_status st;
    if (s->labval != NULL) {
        gcut__free(&s->mem, s->labval, (size_t)s->L * sizeof(double));
        gcut__free(&s->mem, s->vtab, (size_t)s->L * s->L * sizeof(double));
        s->labval = NULL; s->vtab = NULL;
    }
    if (s->model == MODEL_BINARY) { lo = 0; hi = 1; L = 2; }
    else {
        if (s->lab_lo == NULL)
            return gcut__spec_err(s, GCUT_EPARSE, s->model_line ? s->model_line : 1,
                                  s->model_line ? s->model_col : 1,
                                  "a labeling model needs a 'labels LO .. HI' statement");
        st = gcut__eval_scalar(s, s->lab_lo, CTX_CONST, &lo);
        if (st == GCUT_OK) st = gcut__eval_scalar(s, s->lab_hi, CTX_CONST, &hi);
        if (st == GCUT_OK && s->lab_step) st = gcut__eval_scalar(s, s->lab_step, CTX_CONST, &step);
        if (st != GCUT_OK) return st;
        if (!(step > 0) || step == GCUT_INF)
            return gcut__spec_err(s, GCUT_ERANGE, s->lab_line, s->lab_col, "label step %g must be > 0", step);
        if (lo != lo || hi != hi || fabs(lo) > 1e9 || fabs(hi) > 1e9)
            return gcut__spec_err(s, GCUT_ERANGE, s->lab_line, s->lab_col, "label bounds must be finite%s", "");
        n = floor((hi - lo) / step + 1e-9) + 1;
        if (!(n >= 2))
            return gcut__spec_err(s, GCUT_ERANGE, s->lab_line, s->lab_col,
                                  "label set %g .. %g has fewer than 2 labels", lo, hi);
        if (n > GCUT_SPEC_MAX_LABELS)
            return gcut__spec_err(s, GCUT_ELIMIT, s->lab_line, s->lab_col,
                                  "%g labels (limit is %d)", n, GCUT_SPEC_MAX_LABELS);
        L = (int)n;
    }
    s->labval = (double *)gcut__alloc(&s->mem, (size_t)L * sizeof(double));
    s->vtab = (double *)gcut__alloc(&s->mem, (size_t)L * L * sizeof(double));
    if (s->labval == NULL || s->vtab == NULL) {
        gcut__free(&s->mem, s->labval, (size_t)L * sizeof(double));
        gcut__free(&s->mem, s->vtab, (size_t)L * L * sizeof(double));
        s->labval = NULL; s->vtab = NULL;
        return gcut__fail(s->errmsg, GCUT_ENOMEM, "out of memory (labels)");
    }
    s->L = L;
    s->vkind = 0; /* not tabulated yet */
    for (i = 0; i < L; i++) s->labval[i] = lo + step * i;
    return GCUT_OK;
}

static gcut_status check_param_value(gcut_spec *s, sp_param *pa, double v, int line, int col,
                                     const char *how)
{
    char b[300];
    if (v != v) {
        gcut__format(b, sizeof b, "parameter '%s'%s is not a number", pa->name, how);
        return gcut__spec_err(s, GCUT_ERANGE, line, col, "%s", b);
    }
    if ((pa->type == GCUT_SPEC_P_INT || pa->type == GCUT_SPEC_P_BOOL ||
         pa->type == GCUT_SPEC_P_CHOICE) && v != floor(v)) {
        gcut__format(b, sizeof b, "parameter '%s'%s = %g is not an integer", pa->name, how, v);
        return gcut__spec_err(s, GCUT_ERANGE, line, col, "%s", b);
    }
    if (pa->has_range && !(v >= pa->lo && v <= pa->hi)) {
        gcut__format(b, sizeof b, "parameter '%s'%s = %g is outside [%g, %g]", pa->name, how, v,
                     pa->lo, pa->hi);
        return gcut__spec_err(s, GCUT_ERANGE, line, col, "%s", b);
    }
    return GCUT_OK;
}

/* Evaluate constant defaults (load) or every unset default (build). */
static gcut_status resolve_params(gcut_spec *s, int with_inputs)
{
    int i;
    gcut_status st;
    for (i = 0; i < s->n_par; i++) {
        sp_param *pa = &s->par[i];
        double v;
        if (pa->is_set || pa->def == NULL) continue;
        if (!with_inputs) {
            s->par_limit = i;
            if (!gcut__sx_is_const(s, pa->def, &st)) {
                if (st == GCUT_OK) st = gcut__check_term(s, pa->def, CTX_PARAM);
                s->par_limit = s->n_par;
                if (st != GCUT_OK) return st;
                pa->is_auto = 1;
                pa->value = GCUT_INF - GCUT_INF; /* NaN until built */
                continue;
            }
        } else if (!pa->is_auto) continue;
        s->par_limit = i;
        st = gcut__eval_scalar(s, pa->def, CTX_PARAM, &v);
        s->par_limit = s->n_par;
        if (st != GCUT_OK) return st;
        st = check_param_value(s, pa, v, pa->def->line, pa->def->col,
                               pa->is_auto ? " (default computed from the inputs)" : " default");
        if (st != GCUT_OK) return st;
        pa->value = v;
    }
    return GCUT_OK;
}

gcut_status gcut__spec_resolve_params(gcut_spec *s) { return resolve_params(s, 1); }

static int labels_known(gcut_spec *s, gcut_status *st)
{
    *st = GCUT_OK;
    if (s->model == MODEL_BINARY) return 1;
    if (s->lab_lo == NULL) return 1; /* make_labels reports it */
    return gcut__sx_is_const(s, s->lab_lo, st) && gcut__sx_is_const(s, s->lab_hi, st) &&
           (s->lab_step == NULL || gcut__sx_is_const(s, s->lab_step, st));
}

/* The smooth term can be tabulated at load time unless it uses a parameter whose
 * default is computed from the inputs. */
static int smooth_known(gcut_spec *s, gcut_status *st)
{
    gcut__prog *p;
    int r;
    *st = GCUT_OK;
    if (s->smooth == NULL) return 1;
    p = gcut__prog_compile(s, s->smooth, CTX_SMOOTH, 1, st);
    if (p == NULL) {
        if (*st != GCUT_ENOMEM) *st = GCUT_OK; /* the full check reports it */
        return 0;
    }
    r = !gcut__prog_uses_unknown(p);
    gcut__prog_free(s, p);
    return r;
}

static gcut_status setting(gcut_spec *s, const gcut__sx *e, double def, double lo, double hi,
                           const char *what, double *v)
{
    gcut_status st;
    if (e == NULL) { *v = def; return GCUT_OK; }
    st = gcut__eval_scalar(s, e, CTX_CONST, v);
    if (st != GCUT_OK) return st;
    if (!(*v >= lo && *v <= hi) || *v != floor(*v))
        return gcut__spec_err(s, GCUT_ERANGE, e->line, e->col, "%s must be an integer in [%g, %g]",
                              what, lo, hi);
    return GCUT_OK;
}

/* Checks that need parameter values (labels, smooth, settings). */
static gcut_status check_values(gcut_spec *s, int at_load)
{
    gcut_status st;
    double v;
    if (at_load && !labels_known(s, &st)) return st;
    st = make_labels(s);
    if (st != GCUT_OK) return st;
    s->labels_current = 1;
    if (s->model == MODEL_BINARY && s->lab_lo != NULL) {
        double lo, hi;
        st = gcut__eval_scalar(s, s->lab_lo, CTX_CONST, &lo);
        if (st == GCUT_OK) st = gcut__eval_scalar(s, s->lab_hi, CTX_CONST, &hi);
        if (st != GCUT_OK) return st;
        if (lo != 0 || hi != 1 || s->lab_step)
            return gcut__spec_err(s, GCUT_EPARSE, s->lab_line, s->lab_col,
                                  "the binary model has the labels 0 .. 1%s", "");
    }
    st = setting(s, s->opt_cycles, 0, 0, 1e6, "cycles", &v);
    if (st == GCUT_OK) st = setting(s, s->opt_seed, 0, 0, 2147483647.0, "seed", &v);
    if (st != GCUT_OK) return st;
    if (SPEC_MULTIVIEW(s)) return GCUT_OK; /* no smooth term: the model has its own */
    if (at_load && !smooth_known(s, &st)) return st;
    return gcut__spec_check_smooth(s, at_load);
}

static gcut_status load_check(gcut_spec *s)
{
    gcut_status st;
    int i, grid_inputs = 0, is3d = 0;
    s->par_limit = s->n_par;
    if (s->model == 0) { s->model = MODEL_LABELING; s->model_line = 0; }
    for (i = 0; i < s->n_in; i++) {
        if (s->in[i].kind != GCUT_SPEC_IN_CAMERAS) grid_inputs++;
        if (s->in[i].kind == GCUT_SPEC_IN_VOLUME) is3d = 1;
    }
    if (SPEC_MULTIVIEW(s) && (st = gcut__spec_views_check(s)) != GCUT_OK) return st;
    if (grid_inputs == 0 && s->model != MODEL_MULTICAM && s->model != MODEL_ROY)
        return gcut__spec_err(s, GCUT_EPARSE, 1, 1, "the spec declares no image, volume or seeds input%s", "");
    if (s->nbh == 0) s->nbh = is3d ? 6 : 4;
    else if (is3d && (s->nbh == 4 || s->nbh == 8))
        return gcut__spec_err(s, GCUT_EPARSE, s->nbh_line, s->nbh_col,
                              "neighbourhood %d is 2-D but the spec has a volume input", s->nbh);
    if (s->optimizer == 0) s->optimizer = s->model == MODEL_BINARY ? GCUT_OPT_EXACT : GCUT_OPT_EXPANSION;
    st = resolve_params(s, 0);
    if (st != GCUT_OK) return st;
    if (s->data && (st = gcut__check_term(s, s->data, CTX_DATA)) != GCUT_OK) return st;
    if (s->smooth && (st = gcut__check_term(s, s->smooth, CTX_SMOOTH)) != GCUT_OK) return st;
    if (s->weight && (st = gcut__check_term(s, s->weight, CTX_WEIGHT)) != GCUT_OK) return st;
    for (i = 0; i < s->n_fix; i++) {
        if ((st = gcut__check_term(s, s->fix[i].value, CTX_SITE)) != GCUT_OK) return st;
        if ((st = gcut__check_term(s, s->fix[i].cond, CTX_SITE)) != GCUT_OK) return st;
    }
    for (i = 0; i < s->n_out; i++)
        if ((st = gcut__check_term(s, s->out[i].e, CTX_OUTPUT)) != GCUT_OK) return st;
    if (s->lab_lo) {
        if ((st = gcut__check_term(s, s->lab_lo, CTX_CONST)) != GCUT_OK) return st;
        if ((st = gcut__check_term(s, s->lab_hi, CTX_CONST)) != GCUT_OK) return st;
        if (s->lab_step && (st = gcut__check_term(s, s->lab_step, CTX_CONST)) != GCUT_OK) return st;
    }
    if (s->opt_cycles && (st = gcut__check_term(s, s->opt_cycles, CTX_CONST)) != GCUT_OK) return st;
    if (s->opt_seed && (st = gcut__check_term(s, s->opt_seed, CTX_CONST)) != GCUT_OK) return st;
    if (s->data == NULL && s->model != MODEL_KZ && s->model != MODEL_MULTICAM && s->model != MODEL_ROY)
        return gcut__spec_err(s, GCUT_EPARSE, 1, 1, "the spec has no 'data = ...' term%s", "");
    return check_values(s, 1);
}

/* ---- create / parse / free ------------------------------------------------------ */
static void set_diag_out(gcut_diag *d, const gcut_spec *s)
{
    if (d != NULL) *d = s->diag;
}

static gcut_spec *spec_new(const gcut_allocator *a, const char *name)
{
    gcut_spec *s = (gcut_spec *)gcut__alloc_raw(a, sizeof(gcut_spec));
    if (s == NULL) return NULL;
    memset(s, 0, sizeof *s);
    s->runopt[GCUT_SPEC_RUN_CYCLES] = -1;
    s->runopt[GCUT_SPEC_RUN_WARM_CYCLES] = -1;
    s->runopt[GCUT_SPEC_RUN_SEED] = -1;
    s->start_energy = GCUT_INF - GCUT_INF;
    gcut__mem_init(&s->mem, a);
    gcut__format(s->source, sizeof s->source, "%s", name ? name : "<spec>");
    return s;
}

static void oom_diag(gcut_diag *d, const char *name)
{
    if (d == NULL) return;
    memset(d, 0, sizeof *d);
    gcut__format(d->source, sizeof d->source, "%s", name ? name : "<spec>");
    gcut__format(d->msg, sizeof d->msg, "out of memory");
}

GCUT_API gcut_status gcut_spec_parse(gcut_spec **out, const char *text, size_t len,
                                     const char *name, const gcut_allocator *a,
                                     gcut_diag *diag)
{
    gcut_spec *s;
    gcut_status st;
    if (diag) memset(diag, 0, sizeof *diag);
    if (out == NULL) {
        if (diag) gcut__format(diag->msg, sizeof diag->msg, "gcut_spec_parse: no output pointer");
        return GCUT_EINVAL;
    }
    *out = NULL;
    if (text == NULL && len > 0) {
        if (diag) {
            gcut__format(diag->source, sizeof diag->source, "%s", name ? name : "<spec>");
            gcut__format(diag->msg, sizeof diag->msg, "no text for a length of %lu bytes",
                         (unsigned long)len);
        }
        return GCUT_EINVAL;
    }
    s = spec_new(a, name);
    if (s == NULL) { oom_diag(diag, name); return GCUT_ENOMEM; }
    st = gcut__spec_parse_text(s, text ? text : "", len);
    if (st == GCUT_OK) st = load_check(s);
    if (st != GCUT_OK) {
        if (s->diag.msg[0] == '\0') gcut__spec_err(s, st, 0, 0, "%s", s->errmsg[0] ? s->errmsg : gcut_strerror(st));
        set_diag_out(diag, s);
        gcut_spec_free(s);
        return st;
    }
    s->errmsg[0] = '\0';
    memset(&s->diag, 0, sizeof s->diag);
    *out = s;
    return GCUT_OK;
}

GCUT_API gcut_status gcut_spec_parse_file(gcut_spec **out, const char *path,
                                          const gcut_allocator *a, gcut_diag *diag)
{
    FILE *f;
    char *buf;
    size_t n = 0, cap = 4096;
    gcut_status st;
    if (diag) memset(diag, 0, sizeof *diag);
    if (out == NULL || path == NULL) {
        if (diag) gcut__format(diag->msg, sizeof diag->msg, "gcut_spec_parse_file: no %s",
                               out == NULL ? "output pointer" : "path");
        return GCUT_EINVAL;
    }
    *out = NULL;
    errno = 0;
    f = fopen(path, "rb");
    if (f == NULL) {
        if (diag) {
            int e = errno;
            gcut__format(diag->source, sizeof diag->source, "%s", path);
            gcut__format(diag->msg, sizeof diag->msg, "cannot open the spec file '%s'%s%s", path,
                         e != 0 ? ": " : "", e != 0 ? strerror(e) : "");
        }
        return GCUT_EIO;
    }
    buf = (char *)gcut__alloc_raw(a, cap);
    if (buf == NULL) { fclose(f); oom_diag(diag, path); return GCUT_ENOMEM; }
    for (;;) {
        size_t r;
        if (n == cap) {
            char *nb;
            if (cap > (size_t)GCUT_SPEC_MAX_BYTES) break;
            nb = (char *)gcut__alloc_raw(a, cap * 2);
            if (nb == NULL) { gcut__free_raw(a, buf, cap); fclose(f); oom_diag(diag, path); return GCUT_ENOMEM; }
            memcpy(nb, buf, n);
            gcut__free_raw(a, buf, cap);
            buf = nb; cap *= 2;
        }
        r = fread(buf + n, 1, cap - n, f);
        n += r;
        if (r == 0) break;
    }
    if (ferror(f)) {
        fclose(f);
        gcut__free_raw(a, buf, cap);
        if (diag) {
            gcut__format(diag->source, sizeof diag->source, "%s", path);
            gcut__format(diag->msg, sizeof diag->msg, "error reading the spec file");
        }
        return GCUT_EIO;
    }
    fclose(f);
    st = gcut_spec_parse(out, buf, n, path, a, diag);
    gcut__free_raw(a, buf, cap);
    return st;
}

static void free_input_data(gcut_spec *s, sp_input *in)
{
    int k;
    gcut__free(&s->mem, in->arr.data, in->n * sizeof(float));
    for (k = 0; k < 2; k++) {
        gcut__free(&s->mem, in->bt_lo[k], in->n * sizeof(float));
        gcut__free(&s->mem, in->bt_hi[k], in->n * sizeof(float));
        in->bt_lo[k] = in->bt_hi[k] = NULL;
    }
    gcut__free(&s->mem, in->bt_val, in->n * sizeof(float));
    in->bt_val = NULL;
    gcut__spec_views_free(s, in);
    in->arr.data = NULL;
    in->n = 0;
    in->bound = 0;
}

static void drop_results(gcut_spec *s)
{
    int k;
    gcut__free(&s->mem, s->last, s->n_last * sizeof(int));
    s->last = NULL;
    s->n_last = 0;
    gcut__free(&s->mem, s->res_label, s->n_sites * sizeof(float));
    s->res_label = NULL;
    gcut__free(&s->mem, s->occ, s->n_sites * sizeof(float));
    s->occ = NULL;
    for (k = 0; k < GCUT_SPEC_MAX_OUTPUTS; k++) {
        gcut__free(&s->mem, s->res_out[k], s->n_sites * sizeof(float));
        s->res_out[k] = NULL;
    }
    s->has_result = 0;
}

static void drop_built(gcut_spec *s)
{
    drop_results(s);
    gcut__free(&s->mem, s->costs, s->n_costs * sizeof(float));
    gcut__free(&s->mem, s->wts, s->n_wts * sizeof(double));
    gcut__free(&s->mem, s->fixlab, s->n_sites * sizeof(int));
    s->costs = NULL; s->wts = NULL; s->fixlab = NULL;
    s->n_costs = s->n_wts = 0;
    s->built = 0;
}

GCUT_API void gcut_spec_free(gcut_spec *s)
{
    gcut_allocator a;
    int i;
    sp_block *b;
    if (s == NULL) return;
    drop_built(s);
    gcut_spec_set_labels(s, NULL, 0);
    for (i = 0; i < s->n_in; i++) free_input_data(s, &s->in[i]);
    if (s->labval) gcut__free(&s->mem, s->labval, (size_t)s->L * sizeof(double));
    if (s->vtab) gcut__free(&s->mem, s->vtab, (size_t)s->L * s->L * sizeof(double));
    b = s->arena;
    while (b != NULL) {
        sp_block *nx = b->next;
        gcut__free(&s->mem, b, b->size);
        b = nx;
    }
    a = s->mem.a;
    gcut__free_raw(&a, s, sizeof(gcut_spec));
}

GCUT_API const char *gcut_spec_errmsg(const gcut_spec *s)
{
    if (s == NULL) return "no spec (NULL handle)";
    return s->errmsg;
}

GCUT_API const gcut_diag *gcut_spec_last_diag(const gcut_spec *s)
{
    return s == NULL ? NULL : &s->diag;
}

/* ---- describe ---------------------------------------------------------------------- */
GCUT_API const char *gcut_spec_description(const gcut_spec *s)
{
    return s == NULL || s->desc == NULL ? "" : s->desc;
}
GCUT_API int gcut_spec_input_count(const gcut_spec *s) { return s ? s->n_in : 0; }
GCUT_API int gcut_spec_param_count(const gcut_spec *s) { return s ? s->n_par : 0; }
GCUT_API int gcut_spec_output_count(const gcut_spec *s) { return s ? s->n_out : 0; }

GCUT_API int gcut_spec_input_optional(const gcut_spec *s, int i)
{
    if (s == NULL || i < 0 || i >= s->n_in) return 0;
    return s->in[i].optional;
}

/* The read-only calls record their failure in the handle's message like every
 * other call: the message is not part of the spec's observable state. */
static gcut_status getter_err(const gcut_spec *s, gcut_status code, const char *call,
                              const char *why)
{
    return gcut__spec_err((gcut_spec *)s, code, 0, 0, "gcut_spec_%s: %s", call, why);
}

static gcut_status index_err(const gcut_spec *s, const char *call, int i, int n, const char *what)
{
    char b[160];
    gcut__format(b, sizeof b, "index %d is outside [0, %d) (%s)", i, n, what);
    return getter_err(s, GCUT_ERANGE, call, b);
}

GCUT_API gcut_status gcut_spec_input_info(const gcut_spec *s, int i, const char **name,
                                          int *kind, int *bits, const char **doc)
{
    if (s == NULL) return GCUT_EINVAL;
    if (i < 0 || i >= s->n_in) return index_err(s, "input_info", i, s->n_in, "the spec's inputs");
    if (name) *name = s->in[i].name;
    if (kind) *kind = s->in[i].kind;
    if (bits) *bits = s->in[i].bits;
    if (doc) *doc = s->in[i].doc ? s->in[i].doc : "";
    return GCUT_OK;
}

GCUT_API gcut_status gcut_spec_param_info(const gcut_spec *s, int i, const char **name,
                                          int *type, double *value, double *lo,
                                          double *hi, const char **deflt,
                                          const char **choices, const char **doc)
{
    const sp_param *pa;
    if (s == NULL) return GCUT_EINVAL;
    if (i < 0 || i >= s->n_par) return index_err(s, "param_info", i, s->n_par, "the spec's parameters");
    pa = &s->par[i];
    if (name) *name = pa->name;
    if (type) *type = pa->type;
    if (value) *value = pa->value;
    if (lo) *lo = pa->has_range ? pa->lo : -GCUT_INF;
    if (hi) *hi = pa->has_range ? pa->hi : GCUT_INF;
    if (deflt) *deflt = pa->deftext ? pa->deftext : "";
    if (choices) *choices = pa->choices ? pa->choices : "";
    if (doc) *doc = pa->doc ? pa->doc : "";
    return GCUT_OK;
}

GCUT_API gcut_status gcut_spec_output_info(const gcut_spec *s, int i, const char **name,
                                           const char **doc)
{
    if (s == NULL) return GCUT_EINVAL;
    if (i < 0 || i >= s->n_out) return index_err(s, "output_info", i, s->n_out, "the spec's outputs");
    if (name) *name = s->out[i].name;
    if (doc) *doc = s->out[i].doc ? s->out[i].doc : "";
    return GCUT_OK;
}

typedef struct sbuf { char *b; size_t size, len; } sbuf;

static void sb_put(sbuf *sb, const char *fmt, ...)
{
    char tmp[1024];
    size_t n, room;
    va_list ap;
    va_start(ap, fmt);
    n = gcut__vformat(tmp, sizeof tmp, fmt, ap);
    va_end(ap);
    room = sb->len < sb->size ? sb->size - sb->len : 0;
    if (room > 1) memcpy(sb->b + sb->len, tmp, n < room - 1 ? n : room - 1);
    sb->len += n;
}

static const char *kind_name(int k)
{
    switch (k) {
    case GCUT_SPEC_IN_GRAY: return "gray";
    case GCUT_SPEC_IN_RGB: return "rgb";
    case GCUT_SPEC_IN_VOLUME: return "volume";
    case GCUT_SPEC_IN_SEEDS: return "seeds";
    default: return "cameras";
    }
}

static const char *type_name(int t)
{
    switch (t) {
    case GCUT_SPEC_P_INT: return "int";
    case GCUT_SPEC_P_REAL: return "real";
    case GCUT_SPEC_P_BOOL: return "bool";
    default: return "choice";
    }
}

static const char *vkind_name(int k)
{
    switch (k) {
    case GCUT_V_POTTS: return "potts";
    case GCUT_V_LINEAR: return "linear";
    case GCUT_V_QUADRATIC: return "quadratic";
    case GCUT_V_CONVEX: return "convex table";
    default: return "table";
    }
}

GCUT_API gcut_status gcut_spec_describe(const gcut_spec *s, char *buf, size_t size,
                                        size_t *needed)
{
    sbuf sb;
    int i;
    if (s == NULL) return GCUT_EINVAL;
    if (buf == NULL && size > 0) return getter_err(s, GCUT_EINVAL, "describe", "no buffer for a size > 0");
    sb.b = buf; sb.size = size; sb.len = 0;
    sb_put(&sb, "spec %s\n", s->source);
    if (s->desc && s->desc[0]) sb_put(&sb, "  %s\n", s->desc);
    sb_put(&sb, "inputs:\n");
    for (i = 0; i < s->n_in; i++) {
        const sp_input *in = &s->in[i];
        char k[32];
        if (in->bits) gcut__format(k, sizeof k, "%s %d", kind_name(in->kind), in->bits);
        else gcut__format(k, sizeof k, "%s", kind_name(in->kind));
        if (in->optional) gcut__format(k + strlen(k), sizeof k - strlen(k), " optional");
        sb_put(&sb, "  %s : %s%s%s\n", in->name, k, in->doc && in->doc[0] ? "  -- " : "",
               in->doc ? in->doc : "");
    }
    sb_put(&sb, "parameters:\n");
    for (i = 0; i < s->n_par; i++) {
        const sp_param *pa = &s->par[i];
        char val[64], rng[96];
        if (pa->type == GCUT_SPEC_P_CHOICE) gcut__format(val, sizeof val, "%s", pa->deftext);
        else if (pa->is_auto && !pa->is_set) gcut__format(val, sizeof val, "auto");
        else gcut__format(val, sizeof val, "%g", pa->value);
        if (pa->type == GCUT_SPEC_P_CHOICE) gcut__format(rng, sizeof rng, " one of %s", pa->choices);
        else if (pa->has_range && pa->type != GCUT_SPEC_P_BOOL)
            gcut__format(rng, sizeof rng, " in [%g, %g]", pa->lo, pa->hi);
        else rng[0] = '\0';
        sb_put(&sb, "  %s : %s = %s%s", pa->name, type_name(pa->type), val, rng);
        if (pa->is_auto) sb_put(&sb, " (default %s)", pa->deftext);
        sb_put(&sb, "%s%s\n", pa->doc && pa->doc[0] ? "  -- " : "", pa->doc ? pa->doc : "");
    }
    sb_put(&sb, "outputs:\n");
    for (i = 0; i < s->n_out; i++)
        sb_put(&sb, "  %s%s%s\n", s->out[i].name, s->out[i].doc && s->out[i].doc[0] ? "  -- " : "",
               s->out[i].doc ? s->out[i].doc : "");
    sb_put(&sb, "  label  -- the label map (label values)\n");
    sb_put(&sb, "model %s", s->model == MODEL_BINARY ? "binary" : s->model == MODEL_LABELING ? "labeling" :
           s->model == MODEL_KZ ? "kz" : s->model == MODEL_MULTICAM ? "multicam" : "roy");
    if (SPEC_MULTIVIEW(s)) {
        /* model roy with near/far: calibrated cameras, labels are depth planes (spec_views.c) */
        int calibrated = s->model == MODEL_ROY && find_param(s, "near") != NULL;
        if (s->labval)
            sb_put(&sb, ", %d %s (%g .. %g)", s->L,
                   calibrated ? "depth labels, uniform in inverse depth from near to far" : "disparities",
                   s->labval[0], s->labval[s->L - 1]);
        sb_put(&sb, ", %s\n", s->model == MODEL_KZ ? "algorithm II (gcut_scene_kz2)" :
               s->model == MODEL_MULTICAM ? "algorithm I (gcut_scene_multicam)" :
               calibrated ? "exact, calibrated cameras (variance costs over the reference view's "
                            "matching space + gcut_roy_solve)" :
               "exact (gcut_roy_cost_rectified + gcut_roy_solve)");
        if (needed) *needed = sb.len + 1;
        if (size > 0) buf[sb.len < size ? sb.len : size - 1] = '\0';
        return sb.len < size ? GCUT_OK : GCUT_EOVERFLOW;
    }
    if (s->labval) sb_put(&sb, ", %d labels (%g .. %g)", s->L, s->labval[0], s->labval[s->L - 1]);
    else sb_put(&sb, ", labels depend on the inputs");
    sb_put(&sb, ", neighbours %d", s->nbh);
    if (s->labval && s->vkind == 0) sb_put(&sb, ", smooth depends on the inputs");
    if (s->labval && s->vkind != 0) {
        sb_put(&sb, ", smooth %s", vkind_name(s->vkind));
        if (s->vkind != GCUT_V_TABLE && s->vkind != GCUT_V_CONVEX) {
            sb_put(&sb, " x %g", s->vp0);
            if (s->vp1 >= 0 && s->vkind != GCUT_V_POTTS) sb_put(&sb, " trunc %g", s->vp1);
        }
    }
    sb_put(&sb, ", optimizer %s\n", s->model == MODEL_BINARY ? "exact (graph cut)" :
           s->optimizer == GCUT_OPT_SWAP ? "swap" : s->optimizer == GCUT_OPT_EXACT ? "exact" : "expansion");
    if (needed) *needed = sb.len + 1;
    if (size > 0) buf[sb.len < size ? sb.len : size - 1] = '\0';
    if (sb.len >= size) {
        char b[160];
        gcut__format(b, sizeof b, "the listing needs %lu bytes, the buffer holds %lu (it is cut there)",
                     (unsigned long)(sb.len + 1), (unsigned long)size);
        return getter_err(s, GCUT_EOVERFLOW, "describe", b);
    }
    return GCUT_OK;
}

/* ---- parameters -------------------------------------------------------------------- */
static sp_param *find_param(const gcut_spec *s, const char *name)
{
    int i;
    for (i = 0; i < s->n_par; i++)
        if (strcmp(s->par[i].name, name) == 0) return (sp_param *)&s->par[i];
    return NULL;
}

/* A progress callback may read the spec (labels, outputs of the last run,
 * parameters) but not change it or start another run: the run in progress holds
 * pointers into its costs, weights and images. */
static gcut_status refuse_running(gcut_spec *s, const char *what)
{
    return gcut__spec_err(s, GCUT_EMISUSE, 0, 0,
                          "%s: not allowed from the progress callback of a running gcut_spec_run "
                          "(change the spec after it returns)", what);
}

GCUT_API gcut_status gcut_spec_set_param(gcut_spec *s, const char *name, double value)
{
    sp_param *pa;
    gcut_status st;
    if (s == NULL) return GCUT_EINVAL;
    if (s->running) return refuse_running(s, "gcut_spec_set_param");
    if (name == NULL) return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "set_param: no name");
    pa = find_param(s, name);
    if (pa == NULL) return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "unknown parameter '%s'", name);
    st = check_param_value(s, pa, value, 0, 0, "");
    if (st != GCUT_OK) return st;
    pa->value = value;
    pa->is_set = 1;
    drop_built(s);
    s->labels_current = 0; /* the label set may depend on it */
    return GCUT_OK;
}

GCUT_API gcut_status gcut_spec_set_param_str(gcut_spec *s, const char *name, const char *value)
{
    sp_param *pa;
    double v = 0;
    if (s == NULL) return GCUT_EINVAL;
    if (s->running) return refuse_running(s, "gcut_spec_set_param_str");
    if (name == NULL || value == NULL) return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "set_param: no name or value");
    pa = find_param(s, name);
    if (pa == NULL) return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "unknown parameter '%s'", name);
    if (pa->type == GCUT_SPEC_P_CHOICE) {
        const char *c = pa->choices;
        int k = 0;
        while (*c) {
            size_t l = strcspn(c, "|");
            if (l == strlen(value) && strncmp(c, value, l) == 0) return gcut_spec_set_param(s, name, k);
            c += l; if (*c == '|') c++;
            k++;
        }
        {
            char b[400];
            gcut__format(b, sizeof b, "parameter '%s': '%s' is not one of %s", name, value, pa->choices);
            return gcut__spec_err(s, GCUT_ERANGE, 0, 0, "%s", b);
        }
    }
    if (pa->type == GCUT_SPEC_P_BOOL) {
        if (strcmp(value, "true") == 0 || strcmp(value, "on") == 0 || strcmp(value, "yes") == 0)
            return gcut_spec_set_param(s, name, 1);
        if (strcmp(value, "false") == 0 || strcmp(value, "off") == 0 || strcmp(value, "no") == 0)
            return gcut_spec_set_param(s, name, 0);
    }
    if (gcut__parse_decimal(value, strlen(value), &v) != 0) {
        char b[400];
        gcut__format(b, sizeof b, "parameter '%s': '%s' is not %s", name, value,
                     pa->type == GCUT_SPEC_P_BOOL ? "a boolean (0/1, true/false, on/off, yes/no)"
                                                  : "a number");
        return gcut__spec_err(s, GCUT_ERANGE, 0, 0, "%s", b);
    }
    return gcut_spec_set_param(s, name, v);
}

GCUT_API gcut_status gcut_spec_get_param(const gcut_spec *s, const char *name, double *value)
{
    const sp_param *pa;
    if (s == NULL) return GCUT_EINVAL;
    /* the handle's message is not part of its observable state: a failed
     * lookup records it like every other call (the cast writes only errmsg) */
    if (name == NULL || value == NULL)
        return gcut__spec_err((gcut_spec *)s, GCUT_EINVAL, 0, 0, "get_param: no name or value pointer");
    pa = find_param(s, name);
    if (pa == NULL) return gcut__spec_err((gcut_spec *)s, GCUT_EINVAL, 0, 0, "unknown parameter '%s'", name);
    *value = pa->value;
    return GCUT_OK;
}

GCUT_API gcut_status gcut_spec_check(gcut_spec *s)
{
    if (s == NULL) return GCUT_EINVAL;
    if (s->running) return refuse_running(s, "gcut_spec_check");
    return check_values(s, 1);
}

/* ---- inputs ----------------------------------------------------------------------------- */
GCUT_API gcut_status gcut_spec_bind(gcut_spec *s, const char *name, const gcut_array *a)
{
    int i, j, want;
    sp_input *in = NULL;
    size_t n, k;
    float *d;
    if (s == NULL) return GCUT_EINVAL;
    if (s->running) return refuse_running(s, "gcut_spec_bind");
    if (name == NULL || a == NULL) return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "bind: no name or array");
    for (i = 0; i < s->n_in; i++) if (strcmp(s->in[i].name, name) == 0) { in = &s->in[i]; break; }
    if (in == NULL) return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "unknown input '%s'", name);
    if (in->kind == GCUT_SPEC_IN_CAMERAS)
        return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "input '%s' is a camera set: bind its views with gcut_spec_bind_view", name);
    if (a->w <= 0 || a->h <= 0 || a->d <= 0 || a->data == NULL)
        return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "input '%s': empty array", name);
    want = in->kind == GCUT_SPEC_IN_RGB ? 3 : 1;
    if (a->c != want)
        return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "input '%s' is %s (%d channel%s) but the array has %d",
                              name, kind_name(in->kind), want, want > 1 ? "s" : "", a->c);
    if ((in->kind == GCUT_SPEC_IN_GRAY || in->kind == GCUT_SPEC_IN_RGB) && a->d != 1)
        return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "input '%s' is a 2-D image but the array has depth %ld",
                              name, (long)a->d);
    for (j = 0; j < s->n_in; j++) {
        const sp_input *o = &s->in[j];
        if (j == i || !o->bound || o->kind == GCUT_SPEC_IN_CAMERAS) continue;
        if (o->arr.w != a->w || o->arr.h != a->h || o->arr.d != a->d) {
            char b[300];
            gcut__format(b, sizeof b, "input '%s' is %ldx%ldx%ld but '%s' is %ldx%ldx%ld", name,
                         (long)a->w, (long)a->h, (long)a->d, o->name, (long)o->arr.w,
                         (long)o->arr.h, (long)o->arr.d);
            return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "%s", b);
        }
    }
    if (gcut__mul_size((size_t)a->w, (size_t)a->h, &n) || gcut__mul_size(n, (size_t)a->d, &n) ||
        gcut__mul_size(n, (size_t)a->c, &n) || gcut__mul_size(n, sizeof(float), &k) ||
        n > (size_t)GCUT_INDEX_MAX)
        return gcut__spec_err(s, GCUT_EOVERFLOW, 0, 0, "input '%s' is too large", name);
    for (k = 0; k < n; k++) {
        float v = a->data[k];
        if (!(v - v == 0)) {
            size_t site = k / (size_t)a->c;
            char b[300];
            gcut__format(b, sizeof b, "input '%s' has a non-finite sample (%g) at (%ld, %ld, %ld)", name,
                         (double)v, (long)(site % (size_t)a->w), (long)(site / (size_t)a->w % (size_t)a->h),
                         (long)(site / ((size_t)a->w * (size_t)a->h)));
            return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "%s", b);
        }
    }
    gcut__mul_size(n, sizeof(float), &k);
    d = (float *)gcut__alloc(&s->mem, k);
    if (d == NULL) return gcut__spec_err(s, GCUT_ENOMEM, 0, 0, "out of memory binding '%s'", name);
    memcpy(d, a->data, k);
    drop_built(s);
    free_input_data(s, in);
    in->arr = *a;
    in->arr.data = d;
    in->n = n;
    in->bound = 1;
    return GCUT_OK;
}

GCUT_API gcut_status gcut_spec_unbind(gcut_spec *s, const char *name)
{
    int i, found = 0;
    if (s == NULL) return GCUT_EINVAL;
    if (s->running) return refuse_running(s, "gcut_spec_unbind");
    for (i = 0; i < s->n_in; i++)
        if (name == NULL || strcmp(s->in[i].name, name) == 0) found = 1;
    if (!found) return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "unbind: unknown input '%s'", name);
    drop_built(s);
    for (i = 0; i < s->n_in; i++)
        if (name == NULL || strcmp(s->in[i].name, name) == 0) free_input_data(s, &s->in[i]);
    return GCUT_OK;
}

GCUT_API gcut_status gcut_spec_bind_view(gcut_spec *s, const char *name, int view,
                                         const gcut_array *image, const double P[12])
{
    int i;
    gcut_status st;
    if (s == NULL) return GCUT_EINVAL;
    if (s->running) return refuse_running(s, "gcut_spec_bind_view");
    if (name == NULL || image == NULL) return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "bind_view: no name or image");
    for (i = 0; i < s->n_in; i++) if (strcmp(s->in[i].name, name) == 0) break;
    if (i == s->n_in) return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "unknown input '%s'", name);
    if (s->in[i].kind != GCUT_SPEC_IN_CAMERAS)
        return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "input '%s' is %s, not a camera set: bind it with gcut_spec_bind",
                              name, kind_name(s->in[i].kind));
    drop_built(s);
    st = gcut__spec_views_bind(s, &s->in[i], view, image, P);
    return st;
}

GCUT_API gcut_status gcut_spec_set_progress(gcut_spec *s, gcut_progress_fn fn, void *ud)
{
    if (s == NULL) return GCUT_EINVAL;
    if (s->running) return refuse_running(s, "gcut_spec_set_progress");
    s->progress = fn; s->progress_ud = ud;
    return GCUT_OK;
}

/* ---- build ---------------------------------------------------------------------------- */
GCUT_API gcut_status gcut_spec_build(gcut_spec *s)
{
    gcut_status st;
    int i, first = -1, offs[3 * 13], k, nd;
    size_t n;
    double t0;
    if (s == NULL) return GCUT_EINVAL;
    if (s->running) return refuse_running(s, "gcut_spec_build");
    t0 = gcut__seconds();
    drop_built(s);
    if (SPEC_MULTIVIEW(s)) {
        st = resolve_params(s, 1);
        if (st == GCUT_OK) st = check_values(s, 0);
        if (st == GCUT_OK) st = gcut__spec_views_build(s);
        if (st != GCUT_OK) { drop_built(s); return st; }
        s->built = 1;
        s->t_build = gcut__seconds() - t0;
        return GCUT_OK;
    }
    for (i = 0; i < s->n_in; i++) {
        if (s->in[i].kind == GCUT_SPEC_IN_CAMERAS) continue;
        if (!s->in[i].bound)
            return gcut__spec_err(s, GCUT_EMISUSE, 0, 0, "input '%s' is not bound", s->in[i].name);
        if (first < 0) first = i;
    }
    s->W = s->in[first].arr.w; s->H = s->in[first].arr.h; s->D = s->in[first].arr.d;
    s->n_sites = (size_t)s->W * (size_t)s->H * (size_t)s->D;
    if ((s->nbh == 4 || s->nbh == 8) && s->D != 1)
        return gcut__spec_err(s, GCUT_EINVAL, s->nbh_line, s->nbh_col,
                              "neighbourhood %d is 2-D but the inputs have depth %ld", s->nbh, (long)s->D);
    st = resolve_params(s, 1);
    if (st != GCUT_OK) return st;
    st = check_values(s, 0);
    if (st != GCUT_OK) return st;
    if (gcut__mul_size(s->n_sites, (size_t)s->L, &n) || gcut__mul_size(n, sizeof(float), &n))
        return gcut__spec_err(s, GCUT_EOVERFLOW, 0, 0, "cost volume too large%s", "");
    nd = gcut__spec_offsets(s->nbh, offs);
    s->n_off = nd;
    memcpy(s->offs, offs, sizeof offs);
    s->costs = (float *)gcut__alloc(&s->mem, n);
    s->n_costs = n / sizeof(float);
    if (gcut__mul_size(s->n_sites, (size_t)nd, &n) || gcut__mul_size(n, sizeof(double), &n))
        return gcut__spec_err(s, GCUT_EOVERFLOW, 0, 0, "weights too large%s", "");
    s->wts = (double *)gcut__alloc(&s->mem, n);
    s->n_wts = n / sizeof(double);
    s->fixlab = (int *)gcut__alloc(&s->mem, s->n_sites * sizeof(int));
    if (s->costs == NULL || s->wts == NULL || s->fixlab == NULL) {
        if (s->costs == NULL) s->n_costs = 0;
        if (s->wts == NULL) s->n_wts = 0;
        drop_built(s);
        return gcut__spec_err(s, GCUT_ENOMEM, 0, 0, "out of memory (cost volume of %lu sites x %d labels)",
                              (unsigned long)s->n_sites, s->L);
    }
    st = gcut__eval_data(s);
    if (st == GCUT_OK) st = gcut__eval_weights(s);
    if (st == GCUT_OK) st = gcut__eval_fixes(s);
    if (st != GCUT_OK) { drop_built(s); return st; }
    if (s->model != MODEL_BINARY) {
        size_t p;
        int L = s->L;
        if (s->costs_big)
            for (p = 0; p < s->n_costs; p++)
                if (s->costs[p] > (float)GCUT_SPEC_HARD_COST) s->costs[p] = (float)GCUT_SPEC_HARD_COST;
        for (p = 0; p < s->n_sites; p++)
            if (s->fixlab[p] >= 0)
                for (k = 0; k < L; k++)
                    if (k != s->fixlab[p]) s->costs[p * L + k] = (float)GCUT_SPEC_HARD_COST;
    }
    s->built = 1;
    s->t_build = gcut__seconds() - t0;
    return GCUT_OK;
}

/* The start labeling against the built sizes; the message names the first
 * offending site. */
static gcut_status check_start(gcut_spec *s, const int *lab, size_t n, size_t sites, int L)
{
    size_t p;
    if (sites > 0 && n != sites)
        return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "start labeling has %lu labels but the spec has %lu sites",
                              (unsigned long)n, (unsigned long)sites);
    for (p = 0; p < n; p++)
        if (lab[p] < 0 || lab[p] >= L) {
            char b[300];
            if (sites > 0 && s->W > 0 && s->H > 0)
                gcut__format(b, sizeof b, "start labeling: label %d at site %lu (x %lu, y %lu, z %lu) is outside 0..%d",
                             lab[p], (unsigned long)p, (unsigned long)(p % (size_t)s->W),
                             (unsigned long)(p / (size_t)s->W % (size_t)s->H),
                             (unsigned long)(p / ((size_t)s->W * (size_t)s->H)), L - 1);
            else
                gcut__format(b, sizeof b, "start labeling: label %d at site %lu is outside 0..%d",
                             lab[p], (unsigned long)p, L - 1);
            return gcut__spec_err(s, GCUT_ERANGE, 0, 0, "%s", b);
        }
    return GCUT_OK;
}

GCUT_API gcut_status gcut_spec_run(gcut_spec *s, double *energy)
{
    gcut_status st;
    int *labels, *start;
    int k;
    double t0;
    size_t n_start;
    if (s == NULL) return GCUT_EINVAL;
    if (s->running) return refuse_running(s, "gcut_spec_run");
    /* the start labeling is used by this run only, whatever its outcome */
    start = s->start; n_start = s->n_start;
    s->start = NULL; s->n_start = 0;
    s->warm = 0; s->stopped = 0; s->moves = 0;
    s->start_energy = GCUT_INF - GCUT_INF;
    if (!s->built) {
        st = gcut_spec_build(s);
        if (st != GCUT_OK) goto out;
    }
    drop_results(s);
    if (start != NULL) {
        st = check_start(s, start, n_start, s->n_sites, s->L);
        if (st != GCUT_OK) goto out;
        s->start_energy = gcut__spec_energy(s, start);
        s->warm = 1;
    }
    labels = (int *)gcut__alloc(&s->mem, s->n_sites * sizeof(int));
    if (labels == NULL) { st = gcut__spec_err(s, GCUT_ENOMEM, 0, 0, "out of memory (labels)"); goto out; }
    t0 = gcut__seconds();
    s->running = 1;
    st = gcut__spec_optimize_ex(s, labels, start);
    s->running = 0;
    s->t_opt = gcut__seconds() - t0;
    if (st != GCUT_OK && st != GCUT_ECANCELLED) {
        gcut__free(&s->mem, labels, s->n_sites * sizeof(int));
        goto out;
    }
    s->res_label = (float *)gcut__alloc(&s->mem, s->n_sites * sizeof(float));
    if (s->res_label == NULL) {
        gcut__free(&s->mem, labels, s->n_sites * sizeof(int));
        st = gcut__spec_err(s, GCUT_ENOMEM, 0, 0, "out of memory (outputs)");
        goto out;
    }
    gcut__eval_output(s, -1, labels, s->res_label);
    for (k = 0; k < s->n_out; k++) {
        gcut_status so;
        s->res_out[k] = (float *)gcut__alloc(&s->mem, s->n_sites * sizeof(float));
        if (s->res_out[k] == NULL) { so = gcut__spec_err(s, GCUT_ENOMEM, 0, 0, "out of memory (outputs)"); }
        else so = gcut__eval_output(s, k, labels, s->res_out[k]);
        if (so != GCUT_OK) {
            gcut__free(&s->mem, labels, s->n_sites * sizeof(int));
            drop_results(s);
            st = so;
            goto out;
        }
    }
    s->last = labels;           /* kept for gcut_spec_get_labels */
    s->n_last = s->n_sites;
    s->has_result = 1;
    if (energy) *energy = s->energy;
out:
    gcut__free(&s->mem, start, n_start * sizeof(int));
    return st;
}

GCUT_API gcut_status gcut_spec_set_labels(gcut_spec *s, const int *labels, size_t n)
{
    gcut_status st;
    size_t sites = 0, bytes;
    int i, L = GCUT_SPEC_MAX_LABELS;
    int *copy;
    if (s == NULL) return GCUT_EINVAL;
    if (s->running) return refuse_running(s, "gcut_spec_set_labels");
    if (labels == NULL) {
        gcut__free(&s->mem, s->start, s->n_start * sizeof(int));
        s->start = NULL; s->n_start = 0;
        return GCUT_OK;
    }
    if (SPEC_MULTIVIEW(s))
        return gcut__spec_err(s, GCUT_EUNSUPPORTED, s->model_line, s->model_col,
                              "set_labels: the multi-view models cannot start from a labeling%s", "");
    if (n == 0) return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "set_labels: empty labeling%s", "");
    /* what is known now: the size of the bound inputs, the label count unless a
     * parameter changed since the last check (the run checks again) */
    if (s->built) sites = s->n_sites;
    else
        for (i = 0; i < s->n_in; i++) {
            const sp_input *in = &s->in[i];
            if (in->kind == GCUT_SPEC_IN_CAMERAS || !in->bound) continue;
            sites = (size_t)in->arr.w * (size_t)in->arr.h * (size_t)in->arr.d;
            break;
        }
    if (s->labels_current && s->labval != NULL) L = s->L;
    if ((st = check_start(s, labels, n, sites, L)) != GCUT_OK) return st;
    if (gcut__mul_size(n, sizeof(int), &bytes))
        return gcut__spec_err(s, GCUT_EOVERFLOW, 0, 0, "set_labels: labeling too large%s", "");
    copy = (int *)gcut__alloc(&s->mem, bytes);
    if (copy == NULL) return gcut__spec_err(s, GCUT_ENOMEM, 0, 0, "out of memory (start labeling)%s", "");
    memcpy(copy, labels, bytes);
    gcut__free(&s->mem, s->start, s->n_start * sizeof(int));
    s->start = copy;
    s->n_start = n;
    return GCUT_OK;
}

GCUT_API gcut_status gcut_spec_get_labels(const gcut_spec *s, int *labels, size_t n)
{
    if (s == NULL) return GCUT_EINVAL;
    if (labels == NULL) return getter_err(s, GCUT_EINVAL, "get_labels", "no labels array");
    if (!s->has_result || s->last == NULL)
        return getter_err(s, GCUT_EMISUSE, "get_labels", "no result yet (call gcut_spec_run first)");
    if (n != s->n_last) {
        char b[160];
        gcut__format(b, sizeof b, "the array holds %lu labels but the result has %lu sites",
                     (unsigned long)n, (unsigned long)s->n_last);
        return getter_err(s, GCUT_EINVAL, "get_labels", b);
    }
    memcpy(labels, s->last, n * sizeof(int));
    return GCUT_OK;
}

GCUT_API gcut_status gcut_spec_set_run_option(gcut_spec *s, int option, double value)
{
    double lo, hi;
    int integer = 1;
    if (s == NULL) return GCUT_EINVAL;
    if (s->running) return refuse_running(s, "gcut_spec_set_run_option");
    switch (option) {
    case GCUT_SPEC_RUN_CYCLES: case GCUT_SPEC_RUN_WARM_CYCLES: lo = -1; hi = 1e6; break;
    case GCUT_SPEC_RUN_MAX_MOVES: lo = 0; hi = 2147483647.0; break;
    case GCUT_SPEC_RUN_TOLERANCE: lo = 0; hi = 1; integer = 0; break;
    case GCUT_SPEC_RUN_SEED: lo = -1; hi = 4294967295.0; break;
    case GCUT_SPEC_RUN_WINDOW: lo = 0; hi = GCUT_SPEC_MAX_LABELS; break;
    default: return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "unknown run option %d", option);
    }
    if (!(value >= lo && value <= hi) || (integer && value != floor(value))) {
        char b[200];
        gcut__format(b, sizeof b, "run option %d = %g must be %s in [%g, %g]", option, value,
                     integer ? "an integer" : "a number", lo, hi);
        return gcut__spec_err(s, GCUT_ERANGE, 0, 0, "%s", b);
    }
    s->runopt[option] = value;
    return GCUT_OK;
}

GCUT_API gcut_status gcut_spec_get_run_option(const gcut_spec *s, int option, double *value)
{
    if (s == NULL) return GCUT_EINVAL;
    if (value == NULL) return getter_err(s, GCUT_EINVAL, "get_run_option", "no value pointer");
    if (option < 1 || option >= SPEC_N_RUNOPT) {
        char b[80];
        gcut__format(b, sizeof b, "unknown run option %d", option);
        return getter_err(s, GCUT_EINVAL, "get_run_option", b);
    }
    *value = s->runopt[option];
    return GCUT_OK;
}

GCUT_API gcut_status gcut_spec_data_costs(const gcut_spec *s, const float **data, size_t *n,
                                          int *n_labels)
{
    if (s == NULL) return GCUT_EINVAL;
    if (!s->built) return getter_err(s, GCUT_EMISUSE, "data_costs", "not built yet (call gcut_spec_build or gcut_spec_run)");
    if (data) *data = s->costs;
    if (n) *n = s->n_costs;
    if (n_labels) *n_labels = s->L;
    return GCUT_OK;
}

GCUT_API gcut_status gcut_spec_weights(const gcut_spec *s, const double **w, size_t *n,
                                       int *n_offsets)
{
    if (s == NULL) return GCUT_EINVAL;
    if (!s->built) return getter_err(s, GCUT_EMISUSE, "weights", "not built yet (call gcut_spec_build or gcut_spec_run)");
    if (w) *w = s->wts;
    if (n) *n = s->n_wts;
    if (n_offsets) *n_offsets = s->n_off;
    return GCUT_OK;
}

GCUT_API gcut_status gcut_spec_label_values(const gcut_spec *s, const double **values,
                                            int *n_labels)
{
    if (s == NULL) return GCUT_EINVAL;
    if (s->labval == NULL)
        return getter_err(s, GCUT_EMISUSE, "label_values", "the labels are not known yet (they depend on the inputs: bind them and build)");
    if (values) *values = s->labval;
    if (n_labels) *n_labels = s->L;
    return GCUT_OK;
}

GCUT_API gcut_status gcut_spec_output(const gcut_spec *s, int i, const char *name,
                                      gcut_array *out)
{
    if (s == NULL) return GCUT_EINVAL;
    if (out == NULL) return getter_err(s, GCUT_EINVAL, "output", "no array to fill");
    if (!s->has_result) return getter_err(s, GCUT_EMISUSE, "output", "no result yet (call gcut_spec_run first)");
    if (name != NULL) {
        int k;
        if (strcmp(name, "label") == 0) i = -1;
        else {
            for (k = 0; k < s->n_out; k++) if (strcmp(s->out[k].name, name) == 0) break;
            if (k == s->n_out) {
                char b[160];
                gcut__format(b, sizeof b, "the spec has no output '%.100s'", name);
                return getter_err(s, GCUT_EINVAL, "output", b);
            }
            i = k;
        }
    }
    if (i < -1 || i >= s->n_out) return index_err(s, "output", i, s->n_out, "-1 is the labeling; the others the spec's outputs");
    out->w = s->W; out->h = s->H; out->d = s->D; out->c = 1;
    out->data = i < 0 ? s->res_label : s->res_out[i];
    return GCUT_OK;
}

GCUT_API gcut_status gcut_spec_stat(const gcut_spec *s, int stat, double *value)
{
    if (s == NULL) return GCUT_EINVAL;
    if (value == NULL) return getter_err(s, GCUT_EINVAL, "stat", "no value pointer");
    switch (stat) {
    case GCUT_SPEC_STAT_BUILD_SECONDS: *value = s->t_build; break;
    case GCUT_SPEC_STAT_OPTIMIZE_SECONDS: *value = s->t_opt; break;
    case GCUT_SPEC_STAT_ENERGY: *value = s->energy; break;
    case GCUT_SPEC_STAT_LABELS: *value = s->L; break;
    case GCUT_SPEC_STAT_SITES: *value = (double)s->n_sites; break;
    case GCUT_SPEC_STAT_CYCLES: *value = s->cycles; break;
    case GCUT_SPEC_STAT_SMOOTH_KIND: *value = s->vkind; break;
    case GCUT_SPEC_STAT_MODEL_K: *value = s->mv_K; break;
    case GCUT_SPEC_STAT_MODEL_LAMBDA: *value = s->mv_lambda; break;
    case GCUT_SPEC_STAT_OCCLUDED: *value = s->mv_occluded; break;
    case GCUT_SPEC_STAT_MOVES: *value = s->moves; break;
    case GCUT_SPEC_STAT_WARM: *value = s->warm; break;
    case GCUT_SPEC_STAT_START_ENERGY: *value = s->start_energy; break;
    case GCUT_SPEC_STAT_STOPPED: *value = s->stopped; break;
    case GCUT_SPEC_STAT_GLOBAL_MIN:
        *value = s->model == MODEL_BINARY || s->model == MODEL_ROY ||
                 (s->optimizer == GCUT_OPT_EXACT && !SPEC_MULTIVIEW(s));
        break;
    default: {
        char b[80];
        gcut__format(b, sizeof b, "unknown statistic %d", stat);
        return getter_err(s, GCUT_EINVAL, "stat", b);
    }
    }
    return GCUT_OK;
}
