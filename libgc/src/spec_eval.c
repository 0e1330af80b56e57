/*
 * spec_eval.c -- compiler and evaluator of .gce expressions.
 *
 * An expression is compiled, per use (data, weight, smooth, ...), into a short
 * program of instructions in post-order.  Each instruction owns a buffer that
 * holds either one value per channel ("narrow": the same for the whole row) or
 * W values per channel ("wide": one per pixel of the row, channels planar).
 * Instructions carry a level: 0 = constant (run once), 1 = depends on the site
 * (run once per row), 2 = depends on the label (run per row and label).  So the
 * data term of a row is evaluated as a few vector loops per label, and the parts
 * that do not depend on the label (image loads, weights of p) are done once per
 * row.  bt(), bilinear(), hist() are fused kernels; avg() and hist() gather their
 * statistics in a pass over the whole grid before the term is evaluated.
 */
#include <math.h>
#include <string.h>
#include "spec_internal.h"

enum {
    I_CONST = 1, I_LOAD, I_LOADQ, I_GATHER, I_BIL, I_BT, I_X, I_Y, I_Z, I_LABEL, I_LABROW, I_OCCROW,
    I_VA, I_VB, I_DIST,
    I_NEG, I_NOT, I_ABS, I_SQ, I_SQRT, I_EXP, I_LOG, I_FLOOR, I_CEIL, I_ROUND,
    I_ADD, I_SUB, I_MUL, I_DIV, I_MOD, I_POW, I_MIN, I_MAX, I_ABSDIFF, I_SQDIFF,
    I_LT, I_LE, I_GT, I_GE, I_EQ, I_NE, I_AND, I_OR,
    I_SEL, I_MEAN, I_SUM, I_MAXC, I_MINC, I_AVG, I_HIST, I_BTMEAN
};

typedef struct ins {
    int op, a, b, c, level, wide, nc, img, img2, nb, bins;
    int fused;              /* I_MIN(I_BTMEAN, constant): one kernel, may store strided */
    int off[3];
    float k;
    size_t boff;
    gcut__prog *sub;
    float *table;           /* hist probabilities (bins^channels)          */
    size_t table_n;
    const gcut__sx *src;
} ins;

struct gcut__prog {
    int n, cap, root, ctx, check_only, uses_input, uses_unknown, uses_label;
    int root_stores;        /* the root writes straight into ectx.dst (data term) */
    ins *ins;
    const gcut__sx **memo_key;
    float *buf;
    size_t nbuf;
    gcut_index W;
    int prepared;
};

typedef struct ectx {
    gcut_spec *s;
    gcut_index y, z, x0, n;   /* row, and the chunk [x0, x0 + n) of it */
    float label, a, b, dist;
    int off[3];
    const float *labrow;
    const float *occrow;    /* model kz outputs: 1 occluded, 0 visible */
    float *dst;             /* data term: cost of label l at chunk pixel 0; stride dstride */
    size_t dstride;
} ectx;

#define CHUNK 64
#define BT_PIECE 512 /* pixels per k_btmean pass (stack buffer) */

/* double -> float without undefined behaviour: out of range gives +-inf. */
static float f32(double v)
{
    if (v > 3.4028234663852886e38) return (float)GCUT_INF;
    if (v < -3.4028234663852886e38) return -(float)GCUT_INF;
    return (float)v;
}

/* ---- compiler -------------------------------------------------------------------- */
typedef struct comp {
    gcut_spec *s;
    gcut__prog *p;
    int ctx, check_only, err, in_global;
    gcut_status code;
} comp;

static int cerr(comp *C, const gcut__sx *e, gcut_status code, const char *fmt, const char *a)
{
    if (C->err) return -1;
    C->err = 1;
    C->code = gcut__spec_err(C->s, code, e->line, e->col, fmt, a);
    return -1;
}

static int emit(comp *C, const gcut__sx *src, int op, int level, int wide, int nc)
{
    gcut__prog *p = C->p;
    ins *I;
    if (C->err) return -1;
    if (p->n >= GCUT_SPEC_MAX_PROGRAM)
        return cerr(C, src, GCUT_ELIMIT, "term too large (limit is 1024 instructions)%s", "");
    if (p->n == p->cap) {
        /* both arrays grow together or not at all, so p->cap stays their size */
        int nc2 = p->cap ? p->cap * 2 : 16;
        ins *ni = (ins *)gcut__alloc(&C->s->mem, (size_t)nc2 * sizeof(ins));
        const gcut__sx **nm = (const gcut__sx **)gcut__alloc(&C->s->mem, (size_t)nc2 * sizeof(*nm));
        if (ni == NULL || nm == NULL) {
            if (ni != NULL) gcut__free(&C->s->mem, ni, (size_t)nc2 * sizeof(ins));
            if (nm != NULL) gcut__free(&C->s->mem, (void *)nm, (size_t)nc2 * sizeof(*nm));
            return cerr(C, src, GCUT_ENOMEM, "out of memory%s", "");
        }
        if (p->n > 0) {
            memcpy(ni, p->ins, (size_t)p->n * sizeof(ins));
            memcpy((void *)nm, (const void *)p->memo_key, (size_t)p->n * sizeof(*nm));
        }
        if (p->ins != NULL) gcut__free(&C->s->mem, p->ins, (size_t)p->cap * sizeof(ins));
        if (p->memo_key != NULL)
            gcut__free(&C->s->mem, (void *)p->memo_key, (size_t)p->cap * sizeof(*nm));
        p->ins = ni;
        p->memo_key = nm;
        p->cap = nc2;
    }
    I = &p->ins[p->n];
    memset(I, 0, sizeof *I);
    I->op = op; I->a = I->b = I->c = -1; I->level = level; I->wide = wide; I->nc = nc;
    I->img = I->img2 = -1;
    I->src = src;
    p->memo_key[p->n] = NULL;
    return p->n++;
}

static int emit_const(comp *C, const gcut__sx *src, double v)
{
    int k = emit(C, src, I_CONST, 0, 0, 1);
    if (k >= 0) C->p->ins[k].k = f32(v);
    return k;
}

static int find_input(gcut_spec *s, const char *nm)
{
    int i;
    for (i = 0; i < s->n_in; i++) if (strcmp(s->in[i].name, nm) == 0) return i;
    return -1;
}

static int in_channels(const sp_input *in)
{
    if (in->kind == GCUT_SPEC_IN_RGB) return 3;
    return 1;
}

static int comp_expr(comp *C, const gcut__sx *e);

static const char *ctx_name(int ctx)
{
    switch (ctx) {
    case CTX_CONST: return "a constant setting";
    case CTX_PARAM: return "a parameter default";
    case CTX_DATA: return "the data term";
    case CTX_SMOOTH: return "the smooth term";
    case CTX_WEIGHT: return "the weight term";
    case CTX_SITE: return "a fix condition";
    default: return "an output";
    }
}

static int site_ctx(int ctx)
{
    return ctx == CTX_DATA || ctx == CTX_WEIGHT || ctx == CTX_SITE || ctx == CTX_OUTPUT;
}

static int input_operand(comp *C, const gcut__sx *e, int *img)
{
    int i;
    if (e->kind != SX_NAME || (i = find_input(C->s, e->name)) < 0) {
        /* name the culprit and the inputs there are (a typo is the usual cause) */
        char b[400], names[240];
        size_t at = 0;
        int k;
        names[0] = '\0';
        for (k = 0; k < C->s->n_in && at + 4 < sizeof names; k++) {
            gcut__format(names + at, sizeof names - at, "%s'%s'", k ? ", " : "", C->s->in[k].name);
            at += strlen(names + at);
        }
        if (e->kind == SX_NAME)
            gcut__format(b, sizeof b, "'%s' is not an input (inputs: %s)", e->name,
                         C->s->n_in ? names : "none declared");
        else
            gcut__format(b, sizeof b, "an input name is expected here (inputs: %s)",
                         C->s->n_in ? names : "none declared");
        return cerr(C, e, GCUT_EPARSE, "%s", b);
    }
    if (C->s->in[i].kind == GCUT_SPEC_IN_CAMERAS)
        return cerr(C, e, GCUT_EUNSUPPORTED,
                    "camera set '%s' cannot be sampled in an expression (multi-view models use it)",
                    e->name);
    if (!site_ctx(C->ctx) && !C->in_global) {
        char b[200];
        gcut__format(b, sizeof b, "input '%s' cannot be used in %s", e->name, ctx_name(C->ctx));
        return cerr(C, e, GCUT_EPARSE, "%s", b);
    }
    *img = i;
    C->p->uses_input = 1;
    return 0;
}

static int maxlev(comp *C, int a, int b)
{
    int la = a >= 0 ? C->p->ins[a].level : 0, lb = b >= 0 ? C->p->ins[b].level : 0;
    return la > lb ? la : lb;
}

/* Result channels of an elementwise op: equal, or 1 broadcast. */
static int join_nc(comp *C, const gcut__sx *e, int a, int b)
{
    int na = C->p->ins[a].nc, nb = C->p->ins[b].nc;
    if (na == nb || nb == 1) return na;
    if (na == 1) return nb;
    {
        char buf[120];
        gcut__format(buf, sizeof buf, "operands have %d and %d channels", na, nb);
        cerr(C, e, GCUT_EPARSE, "%s", buf);
    }
    return -1;
}

static int mk_bin(comp *C, const gcut__sx *e, int op, int a, int b)
{
    int nc, k;
    if (a < 0 || b < 0) return -1;
    nc = join_nc(C, e, a, b);
    if (nc < 0) return -1;
    k = emit(C, e, op, maxlev(C, a, b), C->p->ins[a].wide || C->p->ins[b].wide, nc);
    if (k >= 0) { C->p->ins[k].a = a; C->p->ins[k].b = b; }
    return k;
}

static int mk_un(comp *C, const gcut__sx *e, int op, int a)
{
    int k;
    if (a < 0) return -1;
    k = emit(C, e, op, C->p->ins[a].level, C->p->ins[a].wide, C->p->ins[a].nc);
    if (k >= 0) C->p->ins[k].a = a;
    return k;
}

static int const_arg(comp *C, const gcut__sx *e, double *v)
{
    if (e->kind == SX_NUM) { *v = e->num; return 0; }
    if (e->kind == SX_UN && e->op == '-' && e->kid[0]->kind == SX_NUM) { *v = -e->kid[0]->num; return 0; }
    if (e->kind == SX_NAME) {
        int i;
        for (i = 0; i < C->s->n_par; i++)
            if (strcmp(C->s->par[i].name, e->name) == 0 && !C->s->par[i].is_auto) {
                *v = C->s->par[i].value; return 0;
            }
    }
    return cerr(C, e, GCUT_EPARSE, "a number (or a parameter with a constant default) is expected here%s", "");
}

static int comp_name(comp *C, const gcut__sx *e)
{
    gcut_spec *s = C->s;
    const char *nm = e->name;
    int i;
    int ctx = C->in_global ? CTX_SITE : C->ctx;
    if (strcmp(nm, "inf") == 0) return emit_const(C, e, GCUT_INF);
    if (strcmp(nm, "pi") == 0) return emit_const(C, e, 3.14159265358979323846);
    if (strcmp(nm, "true") == 0) return emit_const(C, e, 1);
    if (strcmp(nm, "false") == 0) return emit_const(C, e, 0);
    for (i = 0; i < s->n_let; i++) {
        if (strcmp(s->let[i].name, nm) == 0) {
            int k;
            if (s->let[i].busy) return cerr(C, e, GCUT_EPARSE, "'%s' is defined in terms of itself", nm);
            s->let[i].busy = 1;
            k = comp_expr(C, s->let[i].e);
            s->let[i].busy = 0;
            return k;
        }
    }
    for (i = 0; i < s->n_par; i++) {
        if (strcmp(s->par[i].name, nm) == 0) {
            sp_param *pa = &s->par[i];
            double v = pa->value;
            if (C->ctx == CTX_PARAM && i >= s->par_limit) {
                return cerr(C, e, GCUT_EPARSE,
                            "parameter '%s' is used before it is declared (or by itself)", nm);
            }
            if (v != v) {
                if (!C->check_only)
                    return cerr(C, e, GCUT_EMISUSE, "parameter '%s' has no value yet", nm);
                C->p->uses_unknown = 1;
                v = 1;
            }
            if (pa->is_auto) C->p->uses_unknown |= C->check_only;
            return emit_const(C, e, v);
        }
    }
    i = find_input(s, nm);
    if (i >= 0) {
        int img, k;
        if (input_operand(C, e, &img)) return -1;
        k = emit(C, e, I_LOAD, 1, 1, in_channels(&s->in[img]));
        if (k >= 0) C->p->ins[k].img = img;
        return k;
    }
    if (strcmp(nm, "x") == 0 || strcmp(nm, "y") == 0 || strcmp(nm, "z") == 0) {
        if (!site_ctx(ctx)) {
            char b[200];
            gcut__format(b, sizeof b, "'%s' (site coordinate) cannot be used in %s", nm, ctx_name(ctx));
            return cerr(C, e, GCUT_EPARSE, "%s", b);
        }
        if (nm[0] == 'x') return emit(C, e, I_X, 1, 1, 1);
        return emit(C, e, nm[0] == 'y' ? I_Y : I_Z, 1, 0, 1);
    }
    if (strcmp(nm, "label") == 0) {
        if (ctx == CTX_DATA) { C->p->uses_label = 1; return emit(C, e, I_LABEL, 2, 0, 1); }
        if (ctx == CTX_OUTPUT) return emit(C, e, I_LABROW, 1, 1, 1);
        {
            char b[200];
            gcut__format(b, sizeof b, "'label' cannot be used in %s%s", ctx_name(ctx),
                         ctx == CTX_SMOOTH ? " (use a and b, the labels of the two sites)" : "");
            return cerr(C, e, GCUT_EPARSE, "%s", b);
        }
    }
    if (strcmp(nm, "occluded") == 0 && C->s->model == MODEL_KZ) {
        if (ctx == CTX_OUTPUT) return emit(C, e, I_OCCROW, 1, 1, 1);
        return cerr(C, e, GCUT_EPARSE, "'occluded' (model kz) can only be used in an output%s", "");
    }
    if (strcmp(nm, "a") == 0 || strcmp(nm, "b") == 0) {
        if (ctx != CTX_SMOOTH) {
            char b[200];
            gcut__format(b, sizeof b, "'%s' (a label of the smooth term) cannot be used in %s", nm, ctx_name(ctx));
            return cerr(C, e, GCUT_EPARSE, "%s", b);
        }
        return emit(C, e, nm[0] == 'a' ? I_VA : I_VB, 1, 0, 1);
    }
    if (strcmp(nm, "dist") == 0) {
        if (ctx != CTX_WEIGHT) return cerr(C, e, GCUT_EPARSE, "'dist' can only be used in the weight term%s", "");
        return emit(C, e, I_DIST, 1, 0, 1);
    }
    if (strcmp(nm, "p") == 0 || strcmp(nm, "q") == 0)
        return cerr(C, e, GCUT_EPARSE, "'%s' names a site: use it as an index, e.g. image[%s]", nm);
    return cerr(C, e, GCUT_EPARSE, "unknown name '%s'", nm);
}

static int comp_index(comp *C, const gcut__sx *e)
{
    gcut_spec *s = C->s;
    int img = find_input(s, e->name), k, i;
    int crd[3] = {-1, -1, -1};
    if (img < 0) return cerr(C, e, GCUT_EPARSE, "'%s' is not an input (only inputs can be indexed)", e->name);
    {
        gcut__sx fake = *e;
        fake.kind = SX_NAME;
        if (input_operand(C, &fake, &img)) return -1;
    }
    if (e->nkid == 1 && e->kid[0]->kind == SX_NAME &&
        (strcmp(e->kid[0]->name, "p") == 0 || strcmp(e->kid[0]->name, "q") == 0)) {
        int isq = e->kid[0]->name[0] == 'q';
        if (isq && C->ctx != CTX_WEIGHT)
            return cerr(C, e->kid[0], GCUT_EPARSE, "'q' (the neighbour) can only be used in the weight term%s", "");
        k = emit(C, e, isq ? I_LOADQ : I_LOAD, 1, 1, in_channels(&s->in[img]));
        if (k >= 0) C->p->ins[k].img = img;
        return k;
    }
    if (e->nkid < 2) return cerr(C, e, GCUT_EPARSE, "index with [p], [q], [x, y] or [x, y, z]%s", "");
    for (i = 0; i < e->nkid; i++) {
        crd[i] = comp_expr(C, e->kid[i]);
        if (crd[i] < 0) return -1;
        if (C->p->ins[crd[i]].nc != 1)
            return cerr(C, e->kid[i], GCUT_EPARSE, "a coordinate must have one channel%s", "");
    }
    k = emit(C, e, I_GATHER, 1, 1, in_channels(&s->in[img]));
    if (k < 0) return -1;
    {
        ins *I = &C->p->ins[k];
        I->img = img; I->a = crd[0]; I->b = crd[1]; I->c = crd[2];
        I->level = maxlev(C, crd[0], crd[1]);
        if (crd[2] >= 0 && C->p->ins[crd[2]].level > I->level) I->level = C->p->ins[crd[2]].level;
        if (I->level < 1) I->level = 1;
    }
    return k;
}

static int comp_global(comp *C, const gcut__sx *e, int is_hist)
{
    gcut_spec *s = C->s;
    comp sub;
    gcut__prog *sp;
    int k, img = -1, root;
    double bins = 0;
    const gcut__sx *arg = is_hist ? e->kid[1] : e->kid[0];
    if (C->in_global) return cerr(C, e, GCUT_EPARSE, "'%s' cannot be nested inside avg() or hist()", e->name);
    if (C->ctx == CTX_CONST || C->ctx == CTX_SMOOTH) {
        char b[200];
        gcut__format(b, sizeof b, "'%s' depends on the inputs and cannot be used in %s", e->name, ctx_name(C->ctx));
        return cerr(C, e, GCUT_EPARSE, "%s", b);
    }
    if (is_hist) {
        C->in_global = 1;
        if (input_operand(C, e->kid[0], &img)) { C->in_global = 0; return -1; }
        C->in_global = 0;
        if (const_arg(C, e->kid[2], &bins)) return -1;
        if (!(bins >= 2 && bins <= 64) || bins != floor(bins))
            return cerr(C, e->kid[2], GCUT_ERANGE, "hist bins must be an integer in [2, 64]%s", "");
        if (in_channels(&s->in[img]) == 3 && bins > 64)
            return cerr(C, e->kid[2], GCUT_ERANGE, "too many bins%s", "");
    }
    sp = (gcut__prog *)gcut__alloc(&s->mem, sizeof *sp);
    if (sp == NULL) return cerr(C, e, GCUT_ENOMEM, "out of memory%s", "");
    memset(sp, 0, sizeof *sp);
    sp->ctx = CTX_SITE; sp->check_only = C->check_only;
    sub = *C;
    sub.p = sp; sub.ctx = CTX_SITE; sub.in_global = 1;
    root = comp_expr(&sub, arg);
    sp->root = root;
    if (sub.err) {
        C->err = 1; C->code = sub.code;
        gcut__prog_free(s, sp);
        return -1;
    }
    C->p->uses_input = 1;
    if (sp->uses_unknown) C->p->uses_unknown = 1;
    if (is_hist && sp->ins[root].nc != 1) {
        gcut__prog_free(s, sp);
        return cerr(C, arg, GCUT_EPARSE, "the hist mask must have one channel%s", "");
    }
    if (sp->ins[root].level > 1) {
        gcut__prog_free(s, sp);
        return cerr(C, arg, GCUT_EPARSE, "the argument depends on the label%s", "");
    }
    if (is_hist) {
        k = emit(C, e, I_HIST, 1, 1, 1);
        if (k < 0) { gcut__prog_free(s, sp); return -1; }
        C->p->ins[k].img = img; C->p->ins[k].bins = (int)bins;
    } else {
        k = emit(C, e, I_AVG, 0, 0, sp->ins[root].nc);
        if (k < 0) { gcut__prog_free(s, sp); return -1; }
    }
    C->p->ins[k].sub = sp;
    return k;
}

static int comp_call(comp *C, const gcut__sx *e)
{
    const char *f = e->name;
    int a = -1, b = -1, c = -1, k;
    if (strcmp(f, "bt") == 0) {
        int ia, ib;
        double nb = 4;
        if (C->ctx != CTX_DATA && !C->in_global)
            return cerr(C, e, GCUT_EPARSE, "bt() can only be used in the data term%s", "");
        if (input_operand(C, e->kid[0], &ia) || input_operand(C, e->kid[1], &ib)) return -1;
        if (in_channels(&C->s->in[ia]) != in_channels(&C->s->in[ib]))
            return cerr(C, e, GCUT_EPARSE, "bt() needs two inputs with the same channels%s", "");
        if (e->nkid == 4) {
            if (const_arg(C, e->kid[3], &nb)) return -1;
            if (nb != 2 && nb != 4)
                return cerr(C, e->kid[3], GCUT_ERANGE, "bt() neighbours must be 2 or 4%s", "");
        }
        a = comp_expr(C, e->kid[2]);
        if (a < 0) return -1;
        if (C->p->ins[a].nc != 1) return cerr(C, e->kid[2], GCUT_EPARSE, "the shift must have one channel%s", "");
        k = emit(C, e, I_BT, maxlev(C, a, -1) > 1 ? 2 : 1, 1, in_channels(&C->s->in[ia]));
        if (k >= 0) {
            ins *I = &C->p->ins[k];
            I->img = ia; I->img2 = ib; I->a = a; I->nb = (int)nb;
        }
        return k;
    }
    if (strcmp(f, "bilinear") == 0) {
        int ia;
        if (input_operand(C, e->kid[0], &ia)) return -1;
        a = comp_expr(C, e->kid[1]);
        b = comp_expr(C, e->kid[2]);
        if (a < 0 || b < 0) return -1;
        if (C->p->ins[a].nc != 1 || C->p->ins[b].nc != 1)
            return cerr(C, e, GCUT_EPARSE, "bilinear() coordinates must have one channel%s", "");
        k = emit(C, e, I_BIL, maxlev(C, a, b) > 1 ? 2 : 1, 1, in_channels(&C->s->in[ia]));
        if (k >= 0) { ins *I = &C->p->ins[k]; I->img = ia; I->a = a; I->b = b; }
        return k;
    }
    if (strcmp(f, "avg") == 0) return comp_global(C, e, 0);
    if (strcmp(f, "hist") == 0) return comp_global(C, e, 1);
    a = comp_expr(C, e->kid[0]);
    if (a < 0) return -1;
    if (e->nkid > 1) { b = comp_expr(C, e->kid[1]); if (b < 0) return -1; }
    if (e->nkid > 2) { c = comp_expr(C, e->kid[2]); if (c < 0) return -1; }
    if (strcmp(f, "abs") == 0) return mk_un(C, e, I_ABS, a);
    if (strcmp(f, "sq") == 0) return mk_un(C, e, I_SQ, a);
    if (strcmp(f, "sqrt") == 0) return mk_un(C, e, I_SQRT, a);
    if (strcmp(f, "exp") == 0) return mk_un(C, e, I_EXP, a);
    if (strcmp(f, "log") == 0) return mk_un(C, e, I_LOG, a);
    if (strcmp(f, "floor") == 0) return mk_un(C, e, I_FLOOR, a);
    if (strcmp(f, "ceil") == 0) return mk_un(C, e, I_CEIL, a);
    if (strcmp(f, "round") == 0) return mk_un(C, e, I_ROUND, a);
    if (strcmp(f, "min") == 0 || strcmp(f, "trunc") == 0) return mk_bin(C, e, I_MIN, a, b);
    if (strcmp(f, "max") == 0) return mk_bin(C, e, I_MAX, a, b);
    if (strcmp(f, "absdiff") == 0) return mk_bin(C, e, I_ABSDIFF, a, b);
    if (strcmp(f, "sqdiff") == 0) return mk_bin(C, e, I_SQDIFF, a, b);
    if (strcmp(f, "clamp") == 0) return mk_bin(C, e, I_MIN, mk_bin(C, e, I_MAX, a, b), c);
    if (strcmp(f, "mean") == 0 || strcmp(f, "sum") == 0 || strcmp(f, "maxc") == 0 ||
        strcmp(f, "minc") == 0) {
        int op = f[0] == 's' ? I_SUM : f[1] == 'e' ? I_MEAN : f[1] == 'a' ? I_MAXC : I_MINC;
        if (op == I_MEAN && C->p->ins[a].op == I_BT && !C->p->ins[C->p->ins[a].a].wide)
            op = I_BTMEAN; /* fused kernel; undone in gcut__prog_compile if a is shared */
        k = emit(C, e, op, C->p->ins[a].level, C->p->ins[a].wide, 1);
        if (k >= 0) C->p->ins[k].a = a;
        return k;
    }
    if (strcmp(f, "if") == 0) {
        int nc, lev;
        if (C->p->ins[a].nc != 1) return cerr(C, e->kid[0], GCUT_EPARSE, "the condition must have one channel%s", "");
        nc = join_nc(C, e, b, c);
        if (nc < 0) return -1;
        lev = maxlev(C, a, b);
        if (C->p->ins[c].level > lev) lev = C->p->ins[c].level;
        k = emit(C, e, I_SEL, lev, C->p->ins[a].wide || C->p->ins[b].wide || C->p->ins[c].wide, nc);
        if (k >= 0) { ins *I = &C->p->ins[k]; I->a = a; I->b = b; I->c = c; }
        return k;
    }
    return cerr(C, e, GCUT_EPARSE, "unknown function '%s'", f);
}

static int comp_expr(comp *C, const gcut__sx *e)
{
    gcut__prog *p = C->p;
    int i, k = -1;
    if (C->err) return -1;
    for (i = 0; i < p->n; i++) if (p->memo_key[i] == e) return i;
    switch (e->kind) {
    case SX_NUM: k = emit_const(C, e, e->num); break;
    case SX_NAME: k = comp_name(C, e); break;
    case SX_INDEX: k = comp_index(C, e); break;
    case SX_CALL: k = comp_call(C, e); break;
    case SX_UN: {
        int a = comp_expr(C, e->kid[0]);
        k = mk_un(C, e, e->op == '-' ? I_NEG : I_NOT, a);
        break;
    }
    case SX_BIN: {
        int a = comp_expr(C, e->kid[0]), b, op;
        if (a < 0) return -1;
        if (e->op == '^' && e->kid[1]->kind == SX_NUM && e->kid[1]->num == 2) {
            k = mk_un(C, e, I_SQ, a);
            break;
        }
        b = comp_expr(C, e->kid[1]);
        switch (e->op) {
        case '+': op = I_ADD; break;
        case '-': op = I_SUB; break;
        case '*': op = I_MUL; break;
        case '/': op = I_DIV; break;
        case '%': op = I_MOD; break;
        case '^': op = I_POW; break;
        case '<': op = I_LT; break;
        case '>': op = I_GT; break;
        case OP_LE: op = I_LE; break;
        case OP_GE: op = I_GE; break;
        case OP_EQ: op = I_EQ; break;
        case OP_NE: op = I_NE; break;
        case OP_AND: op = I_AND; break;
        default: op = I_OR; break;
        }
        k = mk_bin(C, e, op, a, b);
        break;
    }
    default: return cerr(C, e, GCUT_EPARSE, "bad expression%s", "");
    }
    if (k >= 0 && k < p->n && p->memo_key[k] == NULL && p->ins[k].src == e) p->memo_key[k] = e;
    return C->err ? -1 : k;
}

gcut__prog *gcut__prog_compile(gcut_spec *s, const gcut__sx *e, int ctx, int check_only,
                               gcut_status *st)
{
    comp C;
    gcut__prog *p = (gcut__prog *)gcut__alloc(&s->mem, sizeof *p);
    *st = GCUT_OK;
    if (p == NULL) { *st = gcut__spec_err(s, GCUT_ENOMEM, e->line, e->col, "out of memory"); return NULL; }
    memset(p, 0, sizeof *p);
    p->ctx = ctx; p->check_only = check_only;
    memset(&C, 0, sizeof C);
    C.s = s; C.p = p; C.ctx = ctx; C.check_only = check_only;
    p->root = comp_expr(&C, e);
    if (!C.err) {
        ins *R = &p->ins[p->root];
        const char *what = ctx_name(ctx);
        if (R->nc != 1 && ctx != CTX_PARAM) {
            char b[200];
            gcut__format(b, sizeof b, "%s has %d channels: reduce them with mean(), sum() or maxc()",
                         what, R->nc);
            cerr(&C, e, GCUT_EPARSE, "%s", b);
        } else if (R->nc != 1) {
            cerr(&C, e, GCUT_EPARSE, "a parameter default must have one channel%s", "");
        } else if ((ctx == CTX_CONST || ctx == CTX_PARAM) && R->level > 0) {
            char b[200];
            gcut__format(b, sizeof b, "%s must not depend on the site or the label", what);
            cerr(&C, e, GCUT_EPARSE, "%s", b);
        }
    }
    if (C.err) {
        *st = C.code;
        gcut__prog_free(s, p);
        return NULL;
    }
    {
        /* keep a fused mean(bt()) only when nothing else reads the bt() */
        int i, j, uses;
        for (i = 0; i < p->n; i++) {
            if (p->ins[i].op != I_BTMEAN) continue;
            uses = 0;
            for (j = 0; j < p->n; j++)
                uses += (p->ins[j].a == p->ins[i].a) + (p->ins[j].b == p->ins[i].a) +
                        (p->ins[j].c == p->ins[i].a);
            if (uses > 1 || p->root == p->ins[i].a) p->ins[i].op = I_MEAN;
            else p->ins[p->ins[i].a].level = -1; /* never run on its own */
        }
        /* data = min(mean(bt(...)), constant): one kernel writing the cost volume */
        if (ctx == CTX_DATA && p->ins[p->root].op == I_MIN) {
            ins *R = &p->ins[p->root];
            int f = p->ins[R->a].op == I_BTMEAN ? R->a : p->ins[R->b].op == I_BTMEAN ? R->b : -1;
            int k = f == R->a ? R->b : R->a;
            if (f >= 0 && p->ins[k].level == 0 && !p->ins[k].wide && p->ins[k].nc == 1) {
                uses = 0;
                for (j = 0; j < p->n; j++)
                    uses += (p->ins[j].a == f) + (p->ins[j].b == f) + (p->ins[j].c == f);
                if (uses == 1) {
                    R->fused = 1;
                    if (f != R->a) { R->b = R->a; R->a = f; } /* a: the BTMEAN, b: the bound */
                    p->ins[f].level = -1;
                    p->root_stores = 1;
                }
            }
        }
    }
    return p;
}

int gcut__prog_uses_unknown(const gcut__prog *p) { return p->uses_unknown; }

void gcut__prog_free(gcut_spec *s, gcut__prog *p)
{
    int i;
    if (p == NULL) return;
    for (i = 0; i < p->n; i++) {
        if (p->ins[i].sub) gcut__prog_free(s, p->ins[i].sub);
        if (p->ins[i].table) gcut__free(&s->mem, p->ins[i].table, p->ins[i].table_n * sizeof(float));
    }
    gcut__free(&s->mem, p->ins, (size_t)p->cap * sizeof(ins));
    gcut__free(&s->mem, (void *)p->memo_key, (size_t)p->cap * sizeof(*p->memo_key));
    gcut__free(&s->mem, p->buf, p->nbuf * sizeof(float));
    gcut__free(&s->mem, p, sizeof *p);
}

/* ---- kernels ------------------------------------------------------------------------ */
#define BUF(p, i) ((p)->buf + (p)->ins[i].boff)

static gcut_index clampi(gcut_index v, gcut_index hi)
{
    return v < 0 ? 0 : v > hi ? hi : v;
}

static gcut_index to_index(float v, gcut_index n)
{
    double f = floor((double)v + 0.5);
    if (!(f >= 0)) return 0;
    if (f > (double)(n - 1)) return n - 1;
    return (gcut_index)f;
}

/* elementwise binary op on n values, strides sx/sy in {0,1} */
static void binop(int op, float *o, const float *x, int sx, const float *y, int sy, gcut_index n)
{
    gcut_index i;
#define BL(EXPR) \
    if (sx && sy) { for (i = 0; i < n; i++) { float u = x[i], v = y[i]; o[i] = (EXPR); } } \
    else if (sx) { float v = y[0]; for (i = 0; i < n; i++) { float u = x[i]; o[i] = (EXPR); } } \
    else if (sy) { float u = x[0]; for (i = 0; i < n; i++) { float v = y[i]; o[i] = (EXPR); } } \
    else { float u = x[0], v = y[0]; for (i = 0; i < n; i++) o[i] = (EXPR); } \
    break;
    switch (op) {
    case I_ADD: BL(u + v)
    case I_SUB: BL(u - v)
    case I_MUL: BL(u * v)
    case I_DIV: BL(u / v)
    case I_MOD: BL(v != 0 ? (float)fmod(u, v) : u)
    case I_POW: BL(f32(pow(u, v)))
    case I_MIN: BL(u < v ? u : v)
    case I_MAX: BL(u > v ? u : v)
    case I_ABSDIFF: BL(u > v ? u - v : v - u)
    case I_SQDIFF: BL((u - v) * (u - v))
    case I_LT: BL((float)(u < v))
    case I_LE: BL((float)(u <= v))
    case I_GT: BL((float)(u > v))
    case I_GE: BL((float)(u >= v))
    case I_EQ: BL((float)(u == v))
    case I_NE: BL((float)(u != v))
    case I_AND: BL((float)(u != 0 && v != 0))
    default: BL((float)(u != 0 || v != 0))
    }
#undef BL
}

static void unop(int op, float *o, const float *x, gcut_index n)
{
    gcut_index i;
#define UL(EXPR) for (i = 0; i < n; i++) { float u = x[i]; o[i] = (EXPR); } break;
    switch (op) {
    case I_NEG: UL(-u)
    case I_NOT: UL((float)(u == 0))
    case I_ABS: UL(u < 0 ? -u : u)
    case I_SQ: UL(u * u)
    case I_SQRT: UL((float)sqrt(u))
    case I_EXP: UL(f32(exp(u)))
    case I_LOG: UL((float)log(u))
    case I_FLOOR: UL((float)floor(u))
    case I_CEIL: UL((float)ceil(u))
    default: UL((float)floor(u + 0.5))
    }
#undef UL
}

/* BT intervals: lo/hi of I(p) and the half-way values towards 2 or 4 neighbours.
 * Stored row-planar ([row][channel][x], row = z*H + y) with a planar copy of the
 * samples, so the kernels read contiguous runs for a fixed shift. */
gcut_status gcut__bt_prepare(gcut_spec *s, sp_input *in, int nb)
{
    int k = nb == 4, c, C = in->arr.c;
    gcut_index W = in->arr.w, H = in->arr.h * in->arr.d, x, y;
    float *lo, *hi, *pv = in->bt_val;
    const float *I = in->arr.data;
    if (in->bt_lo[k] != NULL) return GCUT_OK;
    lo = (float *)gcut__alloc(&s->mem, in->n * sizeof(float));
    hi = (float *)gcut__alloc(&s->mem, in->n * sizeof(float));
    if (pv == NULL) pv = (float *)gcut__alloc(&s->mem, in->n * sizeof(float));
    if (lo == NULL || hi == NULL || pv == NULL) {
        gcut__free(&s->mem, lo, in->n * sizeof(float));
        gcut__free(&s->mem, hi, in->n * sizeof(float));
        if (in->bt_val == NULL) gcut__free(&s->mem, pv, in->n * sizeof(float));
        return gcut__fail(s->errmsg, GCUT_ENOMEM, "out of memory (bt intervals)");
    }
    for (y = 0; y < H; y++) {
        gcut_index yy = y % in->arr.h;
        for (c = 0; c < C; c++) {
            size_t o = ((size_t)y * C + c) * (size_t)W;
            for (x = 0; x < W; x++) {
                size_t p = ((size_t)y * W + x) * C + c;
                float v = I[p], m, mn = v, mx = v;
                if (x > 0) { m = 0.5f * (v + I[p - C]); if (m < mn) mn = m; if (m > mx) mx = m; }
                if (x + 1 < W) { m = 0.5f * (v + I[p + C]); if (m < mn) mn = m; if (m > mx) mx = m; }
                if (k) {
                    if (yy > 0) { m = 0.5f * (v + I[p - (size_t)W * C]); if (m < mn) mn = m; if (m > mx) mx = m; }
                    if (yy + 1 < in->arr.h) { m = 0.5f * (v + I[p + (size_t)W * C]); if (m < mn) mn = m; if (m > mx) mx = m; }
                }
                lo[o + x] = mn; hi[o + x] = mx; pv[o + x] = v;
            }
        }
    }
    in->bt_lo[k] = lo; in->bt_hi[k] = hi; in->bt_val = pv;
    return GCUT_OK;
}

/* A shift for bt(): rounded, NaN -> 0, clamped to +-(W + 1) (beyond that every
 * pixel uses the border sample anyway). */
static long to_shift(float v, gcut_index W)
{
    double f = floor((double)v + 0.5), lim = (double)W + 1;
    if (f != f) return 0;
    if (f > lim) f = lim;
    if (f < -lim) f = -lim;
    return (long)f;
}

/* One channel of BT for n pixels: A at a[i], B at b[i] (already shifted). */
static void bt_run(float *o, const float *a, const float *alo, const float *ahi,
                   const float *b, const float *blo, const float *bhi, gcut_index n, int add)
{
    gcut_index i;
    for (i = 0; i < n; i++) {
        float av = a[i], bv = b[i], d1, d2, t;
        d1 = av - bhi[i];
        t = blo[i] - av; d1 = t > d1 ? t : d1;
        d2 = bv - ahi[i];
        t = alo[i] - bv; d2 = t > d2 ? t : d2;
        d1 = d2 < d1 ? d2 : d1;
        d1 = d1 > 0 ? d1 : 0;
        o[i] = add ? o[i] + d1 : d1;
    }
}

/* BT of chunk [x0, x0 + nx) for a constant shift sh, channel c, into o[0..nx)
 * (added to o when add): the interior runs contiguously, the clamped ends use the
 * border sample. */
static void bt_chunk(const sp_input *A, const sp_input *B, int k, size_t row, int c, long sh,
                     gcut_index x0, gcut_index nx, float *o, int add)
{
    int C = A->arr.c;
    gcut_index W = A->arr.w, lo = x0, hi = x0 + nx, a0, a1, x;
    size_t ro = (row * (size_t)C + (size_t)c) * (size_t)W;
    const float *av = A->bt_val + ro, *al = A->bt_lo[k] + ro, *ah = A->bt_hi[k] + ro;
    const float *bv = B->bt_val + ro, *bl = B->bt_lo[k] + ro, *bh = B->bt_hi[k] + ro;
    /* interior: 0 <= x + sh <= W - 1 */
    a0 = -(gcut_index)sh > lo ? -(gcut_index)sh : lo;
    a1 = W - (gcut_index)sh < hi ? W - (gcut_index)sh : hi;
    if (a1 < a0) a1 = a0 = hi;
    for (x = lo; x < a0 && x < hi; x++) {
        gcut_index xs = x + (gcut_index)sh < 0 ? 0 : W - 1;
        bt_run(o + (x - x0), av + x, al + x, ah + x, bv + xs, bl + xs, bh + xs, 1, add);
    }
    if (a1 > a0)
        bt_run(o + (a0 - x0), av + a0, al + a0, ah + a0, bv + a0 + sh, bl + a0 + sh, bh + a0 + sh,
               a1 - a0, add);
    for (x = a1 > a0 ? a1 : a0; x < hi; x++) {
        gcut_index xs = x + (gcut_index)sh < 0 ? 0 : W - 1;
        bt_run(o + (x - x0), av + x, al + x, ah + x, bv + xs, bl + xs, bh + xs, 1, add);
    }
}

/* bt(A, B, dx): per channel into o (planar, stride `stride`). */
static void k_bt(gcut_spec *s, const ins *I, float *o, const float *dx, int wide_dx,
                 gcut_index stride, gcut_index nx, gcut_index x0, size_t row)
{
    const sp_input *A = &s->in[I->img], *B = &s->in[I->img2];
    int k = I->nb == 4, C = A->arr.c, c;
    gcut_index x;
    if (!wide_dx) {
        long sh = to_shift(dx[0], A->arr.w);
        for (c = 0; c < C; c++) bt_chunk(A, B, k, row, c, sh, x0, nx, o + (size_t)c * stride, 0);
        return;
    }
    for (x = 0; x < nx; x++) {
        long sh = to_shift(dx[x], A->arr.w);
        for (c = 0; c < C; c++) bt_chunk(A, B, k, row, c, sh, x0 + x, 1, o + (size_t)c * stride + x, 0);
    }
}

/* Fused mean(bt(A, B, dx)) (and min(., T)) for a shift that is constant along the
 * chunk, written to o with stride os (the cost volume when os == L). */
static void k_btmean(gcut_spec *s, const ins *I, float *o, size_t os, float T, long sh,
                     gcut_index nx, gcut_index x0, size_t row)
{
    const sp_input *A = &s->in[I->img], *B = &s->in[I->img2];
    int k = I->nb == 4, C = A->arr.c, c;
    float tmp[BT_PIECE], inv = 1.0f / (float)C;
    gcut_index x, done, m;
    for (done = 0; done < nx; done += m) {
        m = nx - done < BT_PIECE ? nx - done : BT_PIECE;
        for (c = 0; c < C; c++) bt_chunk(A, B, k, row, c, sh, x0 + done, m, tmp, c > 0);
        if (os == 1) {
            float *oo = o + done;
            for (x = 0; x < m; x++) { float t = tmp[x] * inv; oo[x] = t < T ? t : T; }
        } else {
            float *oo = o + (size_t)done * os;
            for (x = 0; x < m; x++) { float t = tmp[x] * inv; oo[(size_t)x * os] = t < T ? t : T; }
        }
    }
}

static void run_sub_rows(gcut_spec *s, gcut__prog *p, ectx *c);

static gcut_status run_global(gcut_spec *s, gcut__prog *p, ins *I)
{
    gcut__prog *sp = I->sub;
    ectx c;
    gcut_index y, z, x, W = s->W;
    int ch, nc = sp->ins[sp->root].nc;
    double acc[GCUT_SPEC_MAX_CHANNELS];
    memset(&c, 0, sizeof c);
    c.s = s;
    for (ch = 0; ch < GCUT_SPEC_MAX_CHANNELS; ch++) acc[ch] = 0;
    if (I->op == I_HIST) {
        const sp_input *in = &s->in[I->img];
        int C = in->arr.c;
        size_t nb = 1, total = 0, j;
        float range = in->bits == 16 ? 65536.0f : 256.0f;
        unsigned long *cnt;
        for (ch = 0; ch < C; ch++) nb *= (size_t)I->bins;
        cnt = (unsigned long *)gcut__alloc(&s->mem, nb * sizeof(unsigned long));
        I->table = (float *)gcut__alloc(&s->mem, nb * sizeof(float));
        if (cnt == NULL || I->table == NULL) {
            gcut__free(&s->mem, cnt, nb * sizeof(unsigned long));
            gcut__free(&s->mem, I->table, nb * sizeof(float)); /* table_n is not set yet */
            I->table = NULL;
            return gcut__fail(s->errmsg, GCUT_ENOMEM, "out of memory (hist)");
        }
        I->table_n = nb;
        memset(cnt, 0, nb * sizeof(unsigned long));
        for (z = 0; z < s->D; z++)
            for (y = 0; y < s->H; y++) {
                const float *m, *row;
                c.y = y; c.z = z; c.x0 = 0; c.n = W;
                run_sub_rows(s, sp, &c);
                m = BUF(sp, sp->root);
                row = in->arr.data + ((size_t)z * s->H + y) * W * C;
                for (x = 0; x < W; x++) {
                    if (m[sp->ins[sp->root].wide ? x : 0] != 0) {
                        size_t bi = 0;
                        for (ch = 0; ch < C; ch++) {
                            int b = (int)(row[(size_t)x * C + ch] * I->bins / range);
                            b = b < 0 ? 0 : b >= I->bins ? I->bins - 1 : b;
                            bi = bi * (size_t)I->bins + (size_t)b;
                        }
                        cnt[bi]++;
                        total++;
                    }
                }
            }
        for (j = 0; j < nb; j++)
            I->table[j] = (float)((cnt[j] + 1.0) / ((double)total + (double)nb));
        gcut__free(&s->mem, cnt, nb * sizeof(unsigned long));
        return GCUT_OK;
    }
    for (z = 0; z < s->D; z++)
        for (y = 0; y < s->H; y++) {
            const float *r;
            int w;
            c.y = y; c.z = z; c.x0 = 0; c.n = W;
            run_sub_rows(s, sp, &c);
            r = BUF(sp, sp->root);
            w = sp->ins[sp->root].wide;
            for (ch = 0; ch < nc; ch++) {
                double t = 0;
                if (w) for (x = 0; x < W; x++) t += r[(size_t)ch * W + x];
                else t = (double)r[ch] * (double)W;
                acc[ch] += t;
            }
        }
    for (ch = 0; ch < nc; ch++)
        BUF(p, (int)(I - p->ins))[ch] = f32(acc[ch] / (double)s->n_sites);
    return GCUT_OK;
}

static void exec(gcut_spec *s, gcut__prog *p, ectx *cx, int level);

/* Allocate buffers for width W and run the constant instructions. */
static gcut_status prepare(gcut_spec *s, gcut__prog *p, gcut_index W)
{
    int i;
    size_t tot = 0;
    gcut_status st;
    ectx c;
    if (p->prepared && p->W == W) return GCUT_OK;
    for (i = 0; i < p->n; i++) {
        size_t n = (size_t)p->ins[i].nc * (p->ins[i].wide ? (size_t)W : 1);
        p->ins[i].boff = tot;
        tot += n;
    }
    gcut__free(&s->mem, p->buf, p->nbuf * sizeof(float));
    p->nbuf = 0;
    p->buf = (float *)gcut__alloc(&s->mem, (tot ? tot : 1) * sizeof(float));
    if (p->buf == NULL) return gcut__fail(s->errmsg, GCUT_ENOMEM, "out of memory (program buffers)");
    p->nbuf = tot ? tot : 1;
    p->W = W;
    for (i = 0; i < p->n; i++) {
        ins *I = &p->ins[i];
        if (I->sub) {
            st = prepare(s, I->sub, s->W);
            if (st != GCUT_OK) return st;
            if (I->op == I_AVG || I->table == NULL) {
                st = run_global(s, p, I);
                if (st != GCUT_OK) return st;
            }
        }
        if (I->op == I_BT) {
            st = gcut__bt_prepare(s, &s->in[I->img], I->nb);
            if (st == GCUT_OK) st = gcut__bt_prepare(s, &s->in[I->img2], I->nb);
            if (st != GCUT_OK) return st;
        }
    }
    memset(&c, 0, sizeof c);
    c.s = s;
    exec(s, p, &c, 0);
    p->prepared = 1;
    return GCUT_OK;
}

static void run_sub_rows(gcut_spec *s, gcut__prog *p, ectx *c)
{
    exec(s, p, c, 1);
    exec(s, p, c, 2);
}

static void exec(gcut_spec *s, gcut__prog *p, ectx *cx, int level)
{
    int i, ch;
    gcut_index W = p->W, x, n, nx = cx->n, x0 = cx->x0, GW = s->W;
    for (i = 0; i < p->n; i++) {
        ins *I = &p->ins[i];
        float *o;
        if (I->level != level) continue;
        o = p->buf + I->boff;
        n = I->wide ? nx : 1;
        switch (I->op) {
        case I_CONST: o[0] = I->k; break;
        case I_AVG: break; /* filled by run_global */
        case I_X: for (x = 0; x < nx; x++) o[x] = (float)(x0 + x); break;
        case I_Y: o[0] = (float)cx->y; break;
        case I_Z: o[0] = (float)cx->z; break;
        case I_LABEL: o[0] = cx->label; break;
        case I_LABROW: memcpy(o, cx->labrow + x0, (size_t)nx * sizeof(float)); break;
        case I_OCCROW:
            for (x = 0; x < nx; x++) o[x] = cx->occrow ? cx->occrow[x0 + x] : 0.0f;
            break;
        case I_VA: o[0] = cx->a; break;
        case I_VB: o[0] = cx->b; break;
        case I_DIST: o[0] = cx->dist; break;
        case I_LOAD: case I_LOADQ: {
            const sp_input *in = &s->in[I->img];
            int C = in->arr.c;
            gcut_index yy = cx->y, zz = cx->z, dxo = 0;
            const float *row;
            if (I->op == I_LOADQ) {
                yy = clampi(yy + cx->off[1], s->H - 1);
                zz = clampi(zz + cx->off[2], s->D - 1);
                dxo = cx->off[0];
            }
            row = in->arr.data + ((size_t)zz * s->H + yy) * (size_t)GW * C;
            if (C == 1 && dxo == 0) { memcpy(o, row + x0, (size_t)nx * sizeof(float)); break; }
            for (ch = 0; ch < C; ch++)
                for (x = 0; x < nx; x++)
                    o[(size_t)ch * W + x] = row[(size_t)clampi(x0 + x + dxo, GW - 1) * C + ch];
            break;
        }
        case I_GATHER: {
            const sp_input *in = &s->in[I->img];
            int C = in->arr.c;
            const float *xa = BUF(p, I->a), *ya = BUF(p, I->b), *za = I->c >= 0 ? BUF(p, I->c) : NULL;
            int wx = p->ins[I->a].wide, wy = p->ins[I->b].wide, wz = I->c >= 0 && p->ins[I->c].wide;
            for (x = 0; x < nx; x++) {
                gcut_index xi = to_index(xa[wx ? x : 0], GW), yi = to_index(ya[wy ? x : 0], s->H);
                gcut_index zi = za ? to_index(za[wz ? x : 0], s->D) : cx->z;
                const float *px = in->arr.data + (((size_t)zi * s->H + yi) * GW + xi) * C;
                for (ch = 0; ch < C; ch++) o[(size_t)ch * W + x] = px[ch];
            }
            break;
        }
        case I_BIL: {
            const sp_input *in = &s->in[I->img];
            int C = in->arr.c;
            const float *xa = BUF(p, I->a), *ya = BUF(p, I->b);
            int wx = p->ins[I->a].wide, wy = p->ins[I->b].wide;
            const float *base = in->arr.data + (size_t)cx->z * s->H * GW * C;
            for (x = 0; x < nx; x++) {
                double fx = xa[wx ? x : 0], fy = ya[wy ? x : 0], x0f, y0f, ax, ay;
                gcut_index xa0, y0, x1, y1;
                if (!(fx >= 0)) fx = 0;
                if (!(fy >= 0)) fy = 0;
                if (fx > (double)(GW - 1)) fx = (double)(GW - 1);
                if (fy > (double)(s->H - 1)) fy = (double)(s->H - 1);
                x0f = floor(fx); y0f = floor(fy);
                ax = fx - x0f; ay = fy - y0f;
                xa0 = (gcut_index)x0f; y0 = (gcut_index)y0f;
                x1 = xa0 + 1 < GW ? xa0 + 1 : xa0; y1 = y0 + 1 < s->H ? y0 + 1 : y0;
                for (ch = 0; ch < C; ch++) {
                    double v00 = base[((size_t)y0 * GW + xa0) * C + ch], v01 = base[((size_t)y0 * GW + x1) * C + ch];
                    double v10 = base[((size_t)y1 * GW + xa0) * C + ch], v11 = base[((size_t)y1 * GW + x1) * C + ch];
                    o[(size_t)ch * W + x] = (float)((1 - ay) * ((1 - ax) * v00 + ax * v01) +
                                                    ay * ((1 - ax) * v10 + ax * v11));
                }
            }
            break;
        }
        case I_BT: {
            size_t rowbase = (size_t)cx->z * s->H + cx->y;
            k_bt(s, I, o, BUF(p, I->a), p->ins[I->a].wide, W, nx, x0, rowbase);
            break;
        }
        case I_BTMEAN: {
            size_t rowbase = (size_t)cx->z * s->H + cx->y;
            const ins *BI = &p->ins[I->a];
            k_btmean(s, BI, o, 1, (float)GCUT_INF, to_shift(BUF(p, BI->a)[0], GW), nx, x0, rowbase);
            break;
        }
        case I_HIST: {
            const sp_input *in = &s->in[I->img];
            int C = in->arr.c, b;
            float range = in->bits == 16 ? 65536.0f : 256.0f, sc = (float)I->bins / range;
            const float *row = in->arr.data + ((size_t)cx->z * s->H + cx->y) * (size_t)GW * C;
            for (x = 0; x < nx; x++) {
                size_t bi = 0;
                for (ch = 0; ch < C; ch++) {
                    b = (int)(row[(size_t)(x0 + x) * C + ch] * sc);
                    b = b < 0 ? 0 : b >= I->bins ? I->bins - 1 : b;
                    bi = bi * (size_t)I->bins + (size_t)b;
                }
                o[x] = I->table[bi];
            }
            break;
        }
        case I_MEAN: case I_SUM: case I_MAXC: case I_MINC: {
            const ins *A = &p->ins[I->a];
            const float *a = BUF(p, I->a);
            gcut_index m = A->wide ? nx : 1;
            memcpy(o, a, (size_t)m * sizeof(float));
            for (ch = 1; ch < A->nc; ch++) {
                const float *r = a + (size_t)ch * (A->wide ? W : 1);
                if (I->op == I_MAXC) { for (x = 0; x < m; x++) if (r[x] > o[x]) o[x] = r[x]; }
                else if (I->op == I_MINC) { for (x = 0; x < m; x++) if (r[x] < o[x]) o[x] = r[x]; }
                else for (x = 0; x < m; x++) o[x] += r[x];
            }
            if (I->op == I_MEAN && A->nc > 1) {
                float inv = 1.0f / (float)A->nc;
                for (x = 0; x < m; x++) o[x] *= inv;
            }
            break;
        }
        case I_SEL: {
            const ins *A = &p->ins[I->a], *B = &p->ins[I->b], *Cc = &p->ins[I->c];
            for (ch = 0; ch < I->nc; ch++) {
                const float *a = BUF(p, I->a);
                const float *b = BUF(p, I->b) + (B->nc > 1 ? (size_t)ch * (B->wide ? W : 1) : 0);
                const float *c = BUF(p, I->c) + (Cc->nc > 1 ? (size_t)ch * (Cc->wide ? W : 1) : 0);
                float *oc = o + (size_t)ch * (I->wide ? W : 1);
                gcut_index sa = A->wide, sb = B->wide, sc = Cc->wide;
                for (x = 0; x < n; x++) oc[x] = a[x * sa] != 0 ? b[x * sb] : c[x * sc];
            }
            break;
        }
        default:
            if (I->fused) {
                /* min(mean(bt()), T): the BTMEAN's operands, stored at dst if given */
                const ins *BM = &p->ins[I->a], *BI = &p->ins[BM->a];
                size_t rowbase = (size_t)cx->z * s->H + cx->y;
                long sh = to_shift(BUF(p, BI->a)[0], GW);
                float T = BUF(p, I->b)[0];
                if (cx->dst != NULL && i == p->root)
                    k_btmean(s, BI, cx->dst, cx->dstride, T, sh, nx, x0, rowbase);
                else
                    k_btmean(s, BI, o, 1, T, sh, nx, x0, rowbase);
                break;
            }
            if (I->b >= 0) {
                const ins *A = &p->ins[I->a], *B = &p->ins[I->b];
                for (ch = 0; ch < I->nc; ch++) {
                    const float *a = BUF(p, I->a) + (A->nc > 1 ? (size_t)ch * (A->wide ? W : 1) : 0);
                    const float *b = BUF(p, I->b) + (B->nc > 1 ? (size_t)ch * (B->wide ? W : 1) : 0);
                    binop(I->op, o + (size_t)ch * (I->wide ? W : 1), a, A->wide, b, B->wide, n);
                }
            } else {
                for (ch = 0; ch < I->nc; ch++)
                    unop(I->op, o + (size_t)ch * (I->wide ? W : 1),
                         BUF(p, I->a) + (size_t)ch * (I->wide ? W : 1), n);
            }
            break;
        }
    }
}

/* ---- exact (double) evaluation of scalar expressions ------------------------------------
 * Constants, label sets and the smooth table are evaluated in double by walking the
 * tree (the row engine works in float).  Returns 0 and *v, or -1 when e holds
 * something only the row engine handles (inputs, avg, ...).  Names are already
 * checked by the compiler. */
static int eval_d(gcut_spec *s, const gcut__sx *e, double a, double b, int depth, double *v)
{
    double x[SX_MAXKID];
    int i;
    if (depth > GCUT_SPEC_MAX_DEPTH + GCUT_SPEC_MAX_LETS) return -1;
    switch (e->kind) {
    case SX_NUM: *v = e->num; return 0;
    case SX_NAME:
        if (strcmp(e->name, "inf") == 0) { *v = GCUT_INF; return 0; }
        if (strcmp(e->name, "pi") == 0) { *v = 3.14159265358979323846; return 0; }
        if (strcmp(e->name, "true") == 0) { *v = 1; return 0; }
        if (strcmp(e->name, "false") == 0) { *v = 0; return 0; }
        if (strcmp(e->name, "a") == 0) { *v = a; return 0; }
        if (strcmp(e->name, "b") == 0) { *v = b; return 0; }
        for (i = 0; i < s->n_let; i++)
            if (strcmp(s->let[i].name, e->name) == 0) return eval_d(s, s->let[i].e, a, b, depth + 1, v);
        for (i = 0; i < s->n_par; i++)
            if (strcmp(s->par[i].name, e->name) == 0) {
                if (s->par[i].value != s->par[i].value) return -1;
                *v = s->par[i].value;
                return 0;
            }
        return -1;
    case SX_UN:
        if (eval_d(s, e->kid[0], a, b, depth + 1, &x[0])) return -1;
        *v = e->op == '-' ? -x[0] : (double)(x[0] == 0);
        return 0;
    case SX_BIN:
        if (eval_d(s, e->kid[0], a, b, depth + 1, &x[0]) || eval_d(s, e->kid[1], a, b, depth + 1, &x[1]))
            return -1;
        switch (e->op) {
        case '+': *v = x[0] + x[1]; break;
        case '-': *v = x[0] - x[1]; break;
        case '*': *v = x[0] * x[1]; break;
        case '/': *v = x[0] / x[1]; break;
        case '%': *v = x[1] != 0 ? fmod(x[0], x[1]) : x[0]; break;
        case '^': *v = pow(x[0], x[1]); break;
        case '<': *v = x[0] < x[1]; break;
        case '>': *v = x[0] > x[1]; break;
        case OP_LE: *v = x[0] <= x[1]; break;
        case OP_GE: *v = x[0] >= x[1]; break;
        case OP_EQ: *v = x[0] == x[1]; break;
        case OP_NE: *v = x[0] != x[1]; break;
        case OP_AND: *v = x[0] != 0 && x[1] != 0; break;
        default: *v = x[0] != 0 || x[1] != 0; break;
        }
        return 0;
    case SX_CALL: {
        const char *f = e->name;
        if (strcmp(f, "bt") == 0 || strcmp(f, "bilinear") == 0 || strcmp(f, "avg") == 0 ||
            strcmp(f, "hist") == 0)
            return -1;
        for (i = 0; i < e->nkid; i++)
            if (eval_d(s, e->kid[i], a, b, depth + 1, &x[i])) return -1;
        if (strcmp(f, "abs") == 0) *v = fabs(x[0]);
        else if (strcmp(f, "sq") == 0) *v = x[0] * x[0];
        else if (strcmp(f, "sqrt") == 0) *v = sqrt(x[0]);
        else if (strcmp(f, "exp") == 0) *v = exp(x[0]);
        else if (strcmp(f, "log") == 0) *v = log(x[0]);
        else if (strcmp(f, "floor") == 0) *v = floor(x[0]);
        else if (strcmp(f, "ceil") == 0) *v = ceil(x[0]);
        else if (strcmp(f, "round") == 0) *v = floor(x[0] + 0.5);
        else if (strcmp(f, "min") == 0 || strcmp(f, "trunc") == 0) *v = x[0] < x[1] ? x[0] : x[1];
        else if (strcmp(f, "max") == 0) *v = x[0] > x[1] ? x[0] : x[1];
        else if (strcmp(f, "absdiff") == 0) *v = fabs(x[0] - x[1]);
        else if (strcmp(f, "sqdiff") == 0) *v = (x[0] - x[1]) * (x[0] - x[1]);
        else if (strcmp(f, "clamp") == 0) *v = x[0] < x[1] ? x[1] : x[0] > x[2] ? x[2] : x[0];
        else if (strcmp(f, "if") == 0) *v = x[0] != 0 ? x[1] : x[2];
        else if (strcmp(f, "mean") == 0 || strcmp(f, "sum") == 0 || strcmp(f, "maxc") == 0 ||
                 strcmp(f, "minc") == 0) *v = x[0];
        else return -1;
        return 0;
    }
    default: return -1;
    }
}

/* ---- entry points ---------------------------------------------------------------------- */
gcut_status gcut__eval_scalar(gcut_spec *s, const gcut__sx *e, int ctx, double *v)
{
    gcut_status st;
    gcut__prog *p = gcut__prog_compile(s, e, ctx, 0, &st);
    if (p == NULL) return st;
    if (!p->uses_input && eval_d(s, e, 0, 0, 0, v) == 0) { gcut__prog_free(s, p); return GCUT_OK; }
    st = prepare(s, p, 1);
    if (st == GCUT_OK) *v = BUF(p, p->root)[0];
    gcut__prog_free(s, p);
    return st;
}

int gcut__sx_is_const(gcut_spec *s, const gcut__sx *e, gcut_status *status)
{
    gcut_status st;
    char save[GCUT_ERRMSG_SIZE];
    gcut_diag dsave = s->diag;
    gcut__prog *p;
    int r;
    *status = GCUT_OK;
    memcpy(save, s->errmsg, sizeof save);
    p = gcut__prog_compile(s, e, CTX_PARAM, 1, &st);
    if (p == NULL && st == GCUT_ENOMEM) {
        *status = st; /* keep the out-of-memory message: not a property of e */
        return 0;
    }
    memcpy(s->errmsg, save, sizeof save);
    s->diag = dsave;
    if (p == NULL) return 0;
    r = !p->uses_input && !p->uses_unknown;
    gcut__prog_free(s, p);
    return r;
}

gcut_status gcut__eval_smooth(gcut_spec *s)
{
    gcut_status st;
    gcut__prog *p;
    int i, j, L = s->L;
    ectx c;
    if (s->smooth == NULL) {
        for (i = 0; i < L; i++) for (j = 0; j < L; j++) s->vtab[i * L + j] = i != j;
        return GCUT_OK;
    }
    p = gcut__prog_compile(s, s->smooth, CTX_SMOOTH, 0, &st);
    if (p == NULL) return st;
    st = prepare(s, p, 1);
    if (st != GCUT_OK) { gcut__prog_free(s, p); return st; }
    memset(&c, 0, sizeof c);
    c.s = s;
    c.n = 1;
    for (i = 0; i < L; i++)
        for (j = 0; j < L; j++) {
            double v;
            if (eval_d(s, s->smooth, s->labval[i], s->labval[j], 0, &v)) {
                c.a = (float)s->labval[i]; c.b = (float)s->labval[j];
                exec(s, p, &c, 1);
                v = BUF(p, p->root)[0];
            }
            if (!(v >= 0) || v == GCUT_INF) {
                char b[160];
                gcut__format(b, sizeof b, "smooth term V(%g, %g) = %g: must be finite and >= 0",
                             s->labval[i], s->labval[j], v);
                gcut__prog_free(s, p);
                return gcut__spec_err(s, GCUT_ERANGE, s->smooth->line, s->smooth->col, "%s", b);
            }
            s->vtab[i * L + j] = v;
        }
    gcut__prog_free(s, p);
    return GCUT_OK;
}

gcut_status gcut__eval_data(gcut_spec *s)
{
    gcut_status st;
    gcut__prog *p;
    gcut_index y, z, x, W = s->W, cw;
    int l, L = s->L, big = 0;
    ectx c;
    float *root;
    if (s->data == NULL) {
        memset(s->costs, 0, s->n_costs * sizeof(float));
        return GCUT_OK;
    }
    p = gcut__prog_compile(s, s->data, CTX_DATA, 0, &st);
    if (p == NULL) return st;
    /* chunks of cw pixels keep the chunk's cost block (cw x L floats, <= 32 KiB
     * unless L > 128) in cache while it is written label by label */
    cw = 4096 / L;
    if (cw < CHUNK) cw = CHUNK;
    if (cw > W) cw = W;
    st = prepare(s, p, cw);
    if (st != GCUT_OK) { gcut__prog_free(s, p); return st; }
    memset(&c, 0, sizeof c);
    c.s = s;
    root = BUF(p, p->root);
    for (z = 0; z < s->D; z++)
        for (y = 0; y < s->H; y++) {
            size_t base = ((size_t)z * s->H + y) * (size_t)W;
            float *dst = s->costs + base * (size_t)L;
            int bad = 0;
            gcut_index x0;
            c.y = y; c.z = z;
            for (x0 = 0; x0 < W; x0 += cw) {
                gcut_index nx = W - x0 < cw ? W - x0 : cw;
                float *dc = dst + (size_t)x0 * L;
                c.x0 = x0; c.n = nx;
                exec(s, p, &c, 1);
                for (l = 0; l < L; l++) {
                    c.label = (float)s->labval[l];
                    if (p->root_stores) {
                        /* fused kernel writes the costs; finite inputs give finite costs */
                        c.dst = dc + l; c.dstride = (size_t)L;
                        exec(s, p, &c, 2);
                        continue;
                    }
                    exec(s, p, &c, 2);
                    if (p->ins[p->root].wide) {
                        float *d = dc + l;
                        for (x = 0; x < nx; x++) {
                            d[(size_t)x * L] = root[x];
                            bad |= root[x] != root[x];
                            big |= root[x] > (float)GCUT_SPEC_HARD_COST;
                        }
                    } else {
                        for (x = 0; x < nx; x++) dc[(size_t)x * L + l] = root[0];
                        bad |= root[0] != root[0];
                        big |= root[0] > (float)GCUT_SPEC_HARD_COST;
                    }
                }
            }
            if (bad) {
                for (x = 0; x < W * L; x++)
                    if (dst[x] != dst[x]) {
                        char b[200];
                        gcut__format(b, sizeof b, "data term is NaN at site (%ld, %ld, %ld) for label %g",
                                     (long)(x / L), (long)y, (long)z, s->labval[x % L]);
                        gcut__prog_free(s, p);
                        return gcut__spec_err(s, GCUT_ERANGE, s->data->line, s->data->col, "%s", b);
                    }
            }
        }
    s->costs_big = big;
    gcut__prog_free(s, p);
    return GCUT_OK;
}

gcut_status gcut__eval_weights(gcut_spec *s)
{
    gcut_status st;
    gcut__prog *p = NULL;
    gcut_index y, z, x, W = s->W;
    int k;
    ectx c;
    if (s->weight != NULL) {
        p = gcut__prog_compile(s, s->weight, CTX_WEIGHT, 0, &st);
        if (p == NULL) return st;
        st = prepare(s, p, W);
        if (st != GCUT_OK) { gcut__prog_free(s, p); return st; }
    }
    memset(&c, 0, sizeof c);
    c.s = s;
    for (k = 0; k < s->n_off; k++) {
        int ox = s->offs[3 * k], oy = s->offs[3 * k + 1], oz = s->offs[3 * k + 2];
        double *wk = s->wts + (size_t)k * s->n_sites;
        c.off[0] = ox; c.off[1] = oy; c.off[2] = oz;
        c.dist = (float)sqrt((double)(ox * ox + oy * oy + oz * oz));
        for (z = 0; z < s->D; z++)
            for (y = 0; y < s->H; y++) {
                double *wr = wk + ((size_t)z * s->H + y) * (size_t)W;
                int inside = y + oy >= 0 && y + oy < s->H && z + oz >= 0 && z + oz < s->D;
                const float *r = NULL;
                int wide = 0;
                c.y = y; c.z = z; c.x0 = 0; c.n = W;
                if (p != NULL && inside) {
                    exec(s, p, &c, 1);
                    r = BUF(p, p->root);
                    wide = p->ins[p->root].wide;
                }
                for (x = 0; x < W; x++) {
                    double v;
                    if (!inside || x + ox < 0 || x + ox >= W) { wr[x] = 0; continue; }
                    v = r == NULL ? 1.0 : r[wide ? x : 0];
                    if (!(v >= 0) || v == GCUT_INF) {
                        char b[200];
                        gcut__format(b, sizeof b, "weight is %g at site (%ld, %ld, %ld) towards offset (%d, %d, %d): must be finite and >= 0",
                                     v, (long)x, (long)y, (long)z, ox, oy, oz);
                        gcut__prog_free(s, p);
                        return gcut__spec_err(s, GCUT_ERANGE, s->weight->line, s->weight->col, "%s", b);
                    }
                    wr[x] = v;
                }
            }
    }
    gcut__prog_free(s, p);
    return GCUT_OK;
}

static int label_index(gcut_spec *s, double v)
{
    double lo = s->labval[0], st = s->L > 1 ? s->labval[1] - s->labval[0] : 1;
    double f = floor((v - lo) / st + 0.5);
    int i;
    if (!(f >= 0) || f >= s->L) return -1;
    i = (int)f;
    if (fabs(s->labval[i] - v) > 1e-6 * (1 + fabs(v))) return -1;
    return i;
}

gcut_status gcut__eval_fixes(gcut_spec *s)
{
    int f;
    size_t i;
    gcut_status st;
    for (i = 0; i < s->n_sites; i++) s->fixlab[i] = -1;
    for (f = 0; f < s->n_fix; f++) {
        gcut__prog *pv, *pc;
        gcut_index y, z, x, W = s->W;
        ectx c;
        pv = gcut__prog_compile(s, s->fix[f].value, CTX_SITE, 0, &st);
        if (pv == NULL) return st;
        pc = gcut__prog_compile(s, s->fix[f].cond, CTX_SITE, 0, &st);
        if (pc == NULL) { gcut__prog_free(s, pv); return st; }
        st = prepare(s, pv, W);
        if (st == GCUT_OK) st = prepare(s, pc, W);
        memset(&c, 0, sizeof c);
        c.s = s;
        for (z = 0; z < s->D && st == GCUT_OK; z++)
            for (y = 0; y < s->H && st == GCUT_OK; y++) {
                const float *rv, *rc;
                int wv, wc;
                c.y = y; c.z = z; c.x0 = 0; c.n = W;
                exec(s, pv, &c, 1);
                exec(s, pc, &c, 1);
                rv = BUF(pv, pv->root); rc = BUF(pc, pc->root);
                wv = pv->ins[pv->root].wide; wc = pc->ins[pc->root].wide;
                for (x = 0; x < W; x++) {
                    if (rc[wc ? x : 0] != 0) {
                        double v = rv[wv ? x : 0];
                        int li = label_index(s, v);
                        if (li < 0) {
                            char b[160];
                            gcut__format(b, sizeof b, "fix value %g at site (%ld, %ld, %ld) is not a label",
                                         v, (long)x, (long)y, (long)z);
                            st = gcut__spec_err(s, GCUT_ERANGE, s->fix[f].value->line,
                                                s->fix[f].value->col, "%s", b);
                            break;
                        }
                        s->fixlab[((size_t)z * s->H + y) * (size_t)W + x] = li;
                    }
                }
            }
        gcut__prog_free(s, pv);
        gcut__prog_free(s, pc);
        if (st != GCUT_OK) return st;
    }
    return GCUT_OK;
}

gcut_status gcut__eval_output(gcut_spec *s, int k, const int *labels, float *dst)
{
    gcut_status st;
    gcut__prog *p;
    gcut_index y, z, x, W = s->W;
    float *lab;
    ectx c;
    size_t i;
    /* multi-view models: label index -1 = occluded / undetermined (value -1) */
    if (k < 0) {
        for (i = 0; i < s->n_sites; i++) dst[i] = labels[i] < 0 ? -1.0f : (float)s->labval[labels[i]];
        return GCUT_OK;
    }
    p = gcut__prog_compile(s, s->out[k].e, CTX_OUTPUT, 0, &st);
    if (p == NULL) return st;
    st = prepare(s, p, W);
    lab = (float *)gcut__alloc(&s->mem, (size_t)W * sizeof(float));
    if (st != GCUT_OK || lab == NULL) {
        if (lab != NULL) gcut__free(&s->mem, lab, (size_t)W * sizeof(float));
        gcut__prog_free(s, p);
        return st != GCUT_OK ? st : gcut__fail(s->errmsg, GCUT_ENOMEM, "out of memory");
    }
    memset(&c, 0, sizeof c);
    c.s = s;
    c.labrow = lab;
    c.occrow = NULL;
    for (z = 0; z < s->D; z++)
        for (y = 0; y < s->H; y++) {
            size_t base = ((size_t)z * s->H + y) * (size_t)W;
            const float *r;
            for (x = 0; x < W; x++)
                lab[x] = labels[base + x] < 0 ? -1.0f : (float)s->labval[labels[base + x]];
            c.occrow = s->occ ? s->occ + base : NULL;
            c.y = y; c.z = z; c.x0 = 0; c.n = W;
            exec(s, p, &c, 1);
            r = BUF(p, p->root);
            for (x = 0; x < W; x++) dst[base + x] = r[p->ins[p->root].wide ? x : 0];
        }
    gcut__free(&s->mem, lab, (size_t)W * sizeof(float));
    gcut__prog_free(s, p);
    return GCUT_OK;
}

gcut_status gcut__check_term(gcut_spec *s, const gcut__sx *e, int ctx)
{
    gcut_status st;
    gcut__prog *p = gcut__prog_compile(s, e, ctx, 1, &st);
    if (p == NULL) return st;
    gcut__prog_free(s, p);
    return GCUT_OK;
}

int gcut__spec_offsets(int connectivity, int *offs)
{
    /* the order documented for gcut_grid_offsets (gcut_mrf.h) */
    static const int o[] = {1, 0, 0, 0, 1, 0, 1, 1, 0, -1, 1, 0};
    static const int o3[] = {1, 0, 0, 0, 1, 0, 0, 0, 1,
                             1, 1, 0, -1, 1, 0, 1, 0, 1, -1, 0, 1, 0, 1, 1, 0, -1, 1,
                             1, 1, 1, -1, 1, 1, 1, -1, 1, -1, -1, 1};
    int n = connectivity == 4 ? 2 : connectivity == 8 ? 4 : connectivity == 6 ? 3 :
            connectivity == 18 ? 9 : connectivity == 26 ? 13 : 0;
    if (offs && n) memcpy(offs, connectivity == 4 || connectivity == 8 ? o : o3, (size_t)n * 3 * sizeof(int));
    return n;
}

double gcut__spec_energy(const gcut_spec *s, const int *labels)
{
    double e = 0;
    size_t p;
    int k, L = s->L;
    gcut_index x, y, z;
    for (p = 0; p < s->n_sites; p++) {
        double d = s->costs[p * (size_t)L + (size_t)labels[p]];
        if (s->fixlab[p] >= 0 && labels[p] != s->fixlab[p]) d = GCUT_INF;
        e += d;
    }
    for (k = 0; k < s->n_off; k++) {
        int ox = s->offs[3 * k], oy = s->offs[3 * k + 1], oz = s->offs[3 * k + 2];
        const double *wk = s->wts + (size_t)k * s->n_sites;
        for (z = 0; z < s->D; z++)
            for (y = 0; y < s->H; y++)
                for (x = 0; x < s->W; x++) {
                    size_t pp = ((size_t)z * s->H + y) * (size_t)s->W + x, qq;
                    if (x + ox < 0 || x + ox >= s->W || y + oy < 0 || y + oy >= s->H ||
                        z + oz < 0 || z + oz >= s->D || wk[pp] == 0) continue;
                    qq = ((size_t)(z + oz) * s->H + (y + oy)) * (size_t)s->W + (x + ox);
                    e += wk[pp] * s->vtab[labels[pp] * L + labels[qq]];
                }
    }
    return e;
}
