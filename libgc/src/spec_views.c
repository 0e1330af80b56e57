/*
 * spec_views.c -- the multi-view models of the .gce language (docs/dsl.md,
 * "Multi-view models"):
 *   model kz       -- Kolmogorov-Zabih occlusion stereo, algorithm II (thesis
 *                     sec. 4.3.2) on two rectified images: gcut_scene_kz2;
 *   model multicam -- multi-camera reconstruction with visibility, algorithm I
 *                     (sec. 4.3.1) on a rectified camera set: gcut_scene_multicam;
 *                     parameter algorithm = 12: I+II (sec. 4.2, energy 4.1);
 *   model roy      -- Roy-Cox exact n-camera stereo (Roy 1999): variance cost of
 *                     eq. 3 (gcut_roy_cost_rectified) + one max-flow (gcut_roy_solve),
 *                     on a rectified camera set or a left/right pair.
 * The model parameters are the spec's parameters of reserved names (K, lambda,
 * cycles, seed, truncation, power, contrast, fill, pairs, smoothness, algorithm); a negative
 * value means "unset" (the model's default, e.g. the heuristics of sec. 4.5.2).
 */
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include "spec_internal.h"

static const char *model_name(const gcut_spec *s)
{
    return s->model == MODEL_KZ ? "kz" : s->model == MODEL_MULTICAM ? "multicam" : "roy";
}

static int is_image(int kind) { return kind == GCUT_SPEC_IN_GRAY || kind == GCUT_SPEC_IN_RGB; }

/* ---- camera-set storage ---------------------------------------------------------- */
void gcut__spec_views_free(gcut_spec *s, sp_input *in)
{
    int v;
    size_t n = (size_t)in->vw * (size_t)in->vh * (size_t)in->vc;
    if (in->vimg != NULL) {
        for (v = 0; v < in->n_views; v++) gcut__free(&s->mem, in->vimg[v], n * sizeof(float));
        gcut__free(&s->mem, in->vimg, (size_t)in->v_cap * sizeof(float *));
    }
    gcut__free(&s->mem, in->vP, (size_t)in->v_cap * 12 * sizeof(double));
    in->vimg = NULL; in->vP = NULL;
    in->v_cap = 0; in->n_views = 0; in->vw = in->vh = 0; in->vc = 0;
}

gcut_status gcut__spec_views_bind(gcut_spec *s, sp_input *in, int view, const gcut_array *im,
                                  const double P[12])
{
    size_t n, k;
    float *d;
    int i;
    if (view < 0 || view > in->n_views)
        return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "input '%s': view %d bound before view %d (bind views in order 0, 1, ...)",
                              in->name, view, in->n_views);
    if (view >= SPEC_MAX_VIEWS)
        return gcut__spec_err(s, GCUT_ELIMIT, 0, 0, "input '%s': more than %d views", in->name, SPEC_MAX_VIEWS);
    if (im->w <= 0 || im->h <= 0 || im->d != 1 || im->data == NULL)
        return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "input '%s' view %d: empty or not a 2-D image", in->name, view);
    if (im->c != 1 && im->c != 3)
        return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "input '%s' view %d has %d channels (1 or 3)", in->name, view, im->c);
    if (in->n_views > 0 && !(in->n_views == 1 && view == 0) &&
        (im->w != in->vw || im->h != in->vh || im->c != in->vc)) {
        char b[300];
        gcut__format(b, sizeof b, "input '%s' view %d is %ldx%ld with %d channel(s) but view 0 is %ldx%ld with %d",
                     in->name, view, (long)im->w, (long)im->h, im->c, (long)in->vw, (long)in->vh, in->vc);
        return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "%s", b);
    }
    if (P != NULL)
        for (i = 0; i < 12; i++)
            if (!(P[i] - P[i] == 0))
                return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "input '%s' view %d: P has a non-finite entry", in->name, view);
    if (gcut__mul_size((size_t)im->w, (size_t)im->h, &n) || gcut__mul_size(n, (size_t)im->c, &n) ||
        gcut__mul_size(n, sizeof(float), &k) || n > (size_t)GCUT_INDEX_MAX)
        return gcut__spec_err(s, GCUT_EOVERFLOW, 0, 0, "input '%s' view %d is too large", in->name, view);
    for (k = 0; k < n; k++)
        if (!(im->data[k] - im->data[k] == 0))
            return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "input '%s' view %d has a non-finite sample", in->name, view);
    if (view == 0 && in->n_views > 0) gcut__spec_views_free(s, in); /* a new set */
    if (in->v_cap == 0) {
        in->vimg = (float **)gcut__alloc(&s->mem, SPEC_MAX_VIEWS * sizeof(float *));
        in->vP = (double *)gcut__alloc(&s->mem, SPEC_MAX_VIEWS * 12 * sizeof(double));
        if (in->vimg == NULL || in->vP == NULL) {
            gcut__free(&s->mem, in->vimg, SPEC_MAX_VIEWS * sizeof(float *));
            gcut__free(&s->mem, in->vP, SPEC_MAX_VIEWS * 12 * sizeof(double));
            in->vimg = NULL; in->vP = NULL;
            return gcut__spec_err(s, GCUT_ENOMEM, 0, 0, "out of memory binding '%s'", in->name);
        }
        in->v_cap = SPEC_MAX_VIEWS;
    }
    d = (float *)gcut__alloc(&s->mem, n * sizeof(float));
    if (d == NULL) return gcut__spec_err(s, GCUT_ENOMEM, 0, 0, "out of memory binding '%s' view %d", in->name, view);
    memcpy(d, im->data, n * sizeof(float));
    if (view < in->n_views) gcut__free(&s->mem, in->vimg[view], n * sizeof(float));
    in->vimg[view] = d;
    if (P != NULL) memcpy(in->vP + 12 * view, P, 12 * sizeof(double));
    else {
        static const double I0[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
        memcpy(in->vP + 12 * view, I0, sizeof I0);
    }
    in->vw = im->w; in->vh = im->h; in->vc = im->c;
    if (view == in->n_views) in->n_views++;
    in->bound = 1;
    return GCUT_OK;
}

/* P = c [I | (ox, oy, 0)] -> ox, oy; 0 if P is not of that form. */
static int rectified_offset(const double *P, double *ox, double *oy)
{
    double c = P[0], tol = 1e-9 * fabs(c);
    int r, k;
    if (c == 0) return 0;
    for (r = 0; r < 3; r++)
        for (k = 0; k < 3; k++)
            if (fabs(P[4 * r + k] - (r == k ? c : 0.0)) > tol) return 0;
    if (fabs(P[11]) > tol) return 0;
    *ox = P[3] / c; *oy = P[7] / c;
    return 1;
}

static const sp_param *param(const gcut_spec *s, const char *name);

/* ---- load-time checks ------------------------------------------------------------- */
gcut_status gcut__spec_views_check(gcut_spec *s)
{
    int i, images = 0, cams = 0;
    const char *m = model_name(s);
    for (i = 0; i < s->n_in; i++) {
        const sp_input *in = &s->in[i];
        if (in->kind == GCUT_SPEC_IN_CAMERAS) {
            if (s->model == MODEL_KZ)
                return gcut__spec_err(s, GCUT_EPARSE, in->line, in->col,
                                      "model kz takes two images (left, right), not a camera set ('%s')", in->name);
            if (++cams > 1)
                return gcut__spec_err(s, GCUT_EPARSE, in->line, in->col,
                                      "model %s takes one camera set; '%s' is a second one", m, in->name);
        } else if (is_image(in->kind)) {
            if (s->model == MODEL_MULTICAM)
                return gcut__spec_err(s, GCUT_EPARSE, in->line, in->col,
                                      "model multicam takes one camera set input (cameras), not an image ('%s')", in->name);
            if (++images > 2)
                return gcut__spec_err(s, GCUT_EPARSE, in->line, in->col,
                                      "model %s takes two images (left, right); '%s' is a third", m, in->name);
        } else {
            return gcut__spec_err(s, GCUT_EPARSE, in->line, in->col,
                                  "model %s takes gray/rgb images or a camera set, not %s input '%s'", m,
                                  in->kind == GCUT_SPEC_IN_VOLUME ? "a volume" : "a seeds", in->name);
        }
    }
    if (s->model == MODEL_KZ && images != 2)
        return gcut__spec_err(s, GCUT_EPARSE, s->model_line, s->model_col,
                              "model kz needs two image inputs (reference first), the spec has %d", images);
    if (s->model == MODEL_MULTICAM && cams != 1)
        return gcut__spec_err(s, GCUT_EPARSE, s->model_line, s->model_col,
                              "model multicam needs a camera set input (input NAME : cameras)%s", "");
    if (s->model == MODEL_ROY && cams == 0 && images != 2)
        return gcut__spec_err(s, GCUT_EPARSE, s->model_line, s->model_col,
                              "model roy needs a camera set input or two image inputs%s", "");
    if (s->model == MODEL_ROY && param(s, "near") != NULL) { /* calibrated (roy-calibrated.gce) */
        const sp_param *pn = param(s, "near");
        if (param(s, "far") == NULL)
            return gcut__spec_err(s, GCUT_EPARSE, pn->line, pn->col,
                                  "model roy: parameter 'near' (calibrated cameras) needs a parameter 'far'%s", "");
        if (cams != 1)
            return gcut__spec_err(s, GCUT_EPARSE, pn->line, pn->col,
                                  "model roy with 'near'/'far' (calibrated cameras) needs a camera set input%s", "");
    }
    if (s->data || s->smooth || s->weight || s->n_fix) {
        const gcut__sx *e = s->data ? s->data : s->smooth ? s->smooth : s->weight ? s->weight : s->fix[0].value;
        return gcut__spec_err(s, GCUT_EPARSE, e->line, e->col,
                              "model %s has its own energy: no data/smooth/weight/fix terms", m);
    }
    if (s->nbh != 0 && s->nbh != 4)
        return gcut__spec_err(s, GCUT_EPARSE, s->nbh_line, s->nbh_col,
                              "model %s uses 4-neighbours%s", m, "");
    return GCUT_OK;
}

/* ---- build --------------------------------------------------------------------------- */
static const sp_param *param(const gcut_spec *s, const char *name)
{
    int i;
    for (i = 0; i < s->n_par; i++) if (strcmp(s->par[i].name, name) == 0) return &s->par[i];
    return NULL;
}

/* The views of the run: n, images, offsets (2 per view), size, channels. */
typedef struct views {
    int n, ref, c;
    const float *img[SPEC_MAX_VIEWS];
    double off[2 * SPEC_MAX_VIEWS];
} views;

static gcut_status gather(gcut_spec *s, views *V)
{
    int i, cam = -1, im[2], ni = 0, v;
    const char *m = model_name(s);
    memset(V, 0, sizeof *V);
    for (i = 0; i < s->n_in; i++) {
        if (s->in[i].kind == GCUT_SPEC_IN_CAMERAS) cam = i;
        else if (ni < 2) im[ni++] = i;
    }
    if (cam >= 0 && (s->in[cam].n_views > 0 || ni < 2 ||
                     !(s->in[im[0]].bound || s->in[im[1]].bound))) {
        sp_input *in = &s->in[cam];
        if (in->n_views < 2)
            return gcut__spec_err(s, GCUT_EMISUSE, in->line, in->col,
                                  "model %s: camera set '%s' has %d view(s) bound (needs 2 or more)%s", m,
                                  in->name, in->n_views,
                                  s->model == MODEL_ROY && ni == 2 ? "; or bind the two images instead" : "");
        V->n = in->n_views; V->c = in->vc; V->ref = -1;
        s->W = in->vw; s->H = in->vh;
        for (v = 0; v < V->n; v++) {
            double ox, oy;
            char b[300];
            const double *P = in->vP + 12 * v;
            if (!rectified_offset(P, &ox, &oy)) {
                gcut__format(b, sizeof b, "model %s: view %d of '%s' is not a rectified camera c [I | (ox, oy, 0)] "
                             "(P row 1: %g %g %g %g); calibrated cameras: energies/roy-calibrated.gce", m, v, in->name, P[0], P[1], P[2], P[3]);
                return gcut__spec_err(s, GCUT_EUNSUPPORTED, in->line, in->col, "%s", b);
            }
            if (s->model == MODEL_MULTICAM && oy != 0) {
                gcut__format(b, sizeof b, "model multicam: view %d of '%s' has a vertical offset %g (views must share rows)",
                             v, in->name, oy);
                return gcut__spec_err(s, GCUT_EUNSUPPORTED, in->line, in->col, "%s", b);
            }
            if (ox == 0 && oy == 0 && V->ref < 0) V->ref = v;
            V->off[2 * v] = ox; V->off[2 * v + 1] = oy;
            V->img[v] = in->vimg[v];
        }
        if (V->ref < 0)
            return gcut__spec_err(s, GCUT_EINVAL, in->line, in->col,
                                  "model %s: no view of '%s' is the reference (offset 0 0)", m, in->name);
        return GCUT_OK;
    }
    for (i = 0; i < 2; i++)
        if (!s->in[im[i]].bound)
            return gcut__spec_err(s, GCUT_EMISUSE, s->in[im[i]].line, s->in[im[i]].col,
                                  "input '%s' is not bound", s->in[im[i]].name);
    {
        const gcut_array *a = &s->in[im[0]].arr, *b = &s->in[im[1]].arr;
        if (a->w != b->w || a->h != b->h || a->c != b->c)
            return gcut__spec_err(s, GCUT_EINVAL, 0, 0, "inputs '%s' and '%s' differ in size or channels",
                                  s->in[im[0]].name, s->in[im[1]].name);
        V->n = 2; V->ref = 0; V->c = a->c;
        V->img[0] = a->data; V->img[1] = b->data;
        V->off[0] = 0; V->off[1] = 0; V->off[2] = -1; V->off[3] = 0; /* right pixel = x - d */
        s->W = a->w; s->H = a->h;
    }
    return GCUT_OK;
}

/* The first node of e naming `name` (an input), or NULL. */
static const gcut__sx *mentions(const gcut_spec *s, const gcut__sx *e, const char *name, int depth)
{
    int k;
    const gcut__sx *r;
    if (e == NULL || depth > GCUT_SPEC_MAX_LETS + GCUT_SPEC_MAX_DEPTH) return NULL;
    if ((e->kind == SX_NAME || e->kind == SX_INDEX || e->kind == SX_CALL) && e->name != NULL) {
        if (strcmp(e->name, name) == 0) return e;
        for (k = 0; k < s->n_let; k++)      /* a let naming the input: report the use */
            if (strcmp(s->let[k].name, e->name) == 0 && mentions(s, s->let[k].e, name, depth + 1))
                return e;
    }
    for (k = 0; k < e->nkid && k < SX_MAXKID; k++)
        if ((r = mentions(s, e->kid[k], name, depth + 1)) != NULL) return r;
    return NULL;
}

/* ---- Roy-Cox on calibrated (projective) cameras ------------------------------------
 * Spec parameters (reserved names, model roy, declared by energies/roy-calibrated.gce):
 * near, far (depth range along the reference camera's optical axis), reference (view
 * index), neighbours (views used besides the reference: the nearest camera centres),
 * downsample (integer box-filter factor for every image and camera).  The labels
 * 0 .. N-1 are N depths uniform in inverse depth (Roy fig. 2A): label d is the plane
 * of inverse depth 1/near + d/(N-1) (1/far - 1/near).  The matching-space point
 * (x, y, delta = 1/z) of the reference pixel (x, y) at depth z is the world point
 * W_ref^-1 (x, y, 1, delta) (P_ref scaled so that its third row gives the depth);
 * view i sees it at H(P_i W_ref^-1 S (x, y, delta, 1)), S swapping the last two
 * coordinates (docs/cameras.md sec. 4).  Cost = Roy's eq. 3 over the views seeing
 * the point (inside the image, in front of the camera), as `gcut roy`. */

/* 3x3 determinant / inverse (row-major); 0 if singular. */
static double det3(const double *m)
{
    return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
           m[2] * (m[3] * m[7] - m[4] * m[6]);
}

static int inv3(const double *m, double *r)
{
    double d = det3(m);
    if (!(d != 0) || !(d - d == 0)) return 0;
    r[0] = (m[4] * m[8] - m[5] * m[7]) / d; r[1] = (m[2] * m[7] - m[1] * m[8]) / d;
    r[2] = (m[1] * m[5] - m[2] * m[4]) / d; r[3] = (m[5] * m[6] - m[3] * m[8]) / d;
    r[4] = (m[0] * m[8] - m[2] * m[6]) / d; r[5] = (m[2] * m[3] - m[0] * m[5]) / d;
    r[6] = (m[3] * m[7] - m[4] * m[6]) / d; r[7] = (m[1] * m[6] - m[0] * m[7]) / d;
    r[8] = (m[0] * m[4] - m[1] * m[3]) / d;
    return 1;
}

/* P (3x4) -> its left 3x3 block */
static void left3(const double *P, double *M)
{
    int r, c;
    for (r = 0; r < 3; r++)
        for (c = 0; c < 3; c++) M[3 * r + c] = P[4 * r + c];
}

/* Bilinear sample of all channels at (u, v); 0 if outside [0, w-1] x [0, h-1]. */
static int roy_sample(const float *img, gcut_index w, gcut_index h, int C, double u, double v,
                      float *out)
{
    gcut_index x0, y0, x1, y1;
    float fx, fy;
    const float *p00, *p01, *p10, *p11;
    int c;
    if (!(u >= 0.0 && v >= 0.0 && u <= (double)(w - 1) && v <= (double)(h - 1))) return 0;
    x0 = (gcut_index)u; y0 = (gcut_index)v;
    x1 = x0 + 1 < w ? x0 + 1 : w - 1;
    y1 = y0 + 1 < h ? y0 + 1 : h - 1;
    fx = (float)(u - (double)x0); fy = (float)(v - (double)y0);
    p00 = img + ((size_t)y0 * (size_t)w + (size_t)x0) * (size_t)C;
    p01 = img + ((size_t)y0 * (size_t)w + (size_t)x1) * (size_t)C;
    p10 = img + ((size_t)y1 * (size_t)w + (size_t)x0) * (size_t)C;
    p11 = img + ((size_t)y1 * (size_t)w + (size_t)x1) * (size_t)C;
    for (c = 0; c < C; c++) {
        float top = p00[c] + fx * (p01[c] - p00[c]);
        float bot = p10[c] + fx * (p11[c] - p10[c]);
        out[c] = top + fy * (bot - top);
    }
    return 1;
}

static double par_or(const gcut_spec *s, const char *name, double dflt)
{
    const sp_param *p = param(s, name);
    return p != NULL ? p->value : dflt;
}

static gcut_status roy_projective(gcut_spec *s)
{
    const sp_param *pn = param(s, "near"), *pf = param(s, "far");
    const sp_param *pr = param(s, "reference");
    const sp_param *pd = param(s, "downsample");
    sp_input *in = NULL;
    double znear, zfar, Pn[SPEC_MAX_VIEWS * 12], Mv[SPEC_MAX_VIEWS * 12], Winv[16], dist[SPEC_MAX_VIEWS];
    double cen[3 * SPEC_MAX_VIEWS], *delta = NULL;
    float *small[SPEC_MAX_VIEWS], buf[3 * SPEC_MAX_VIEWS];
    const float *img[SPEC_MAX_VIEWS];
    int use[SPEC_MAX_VIEWS], nu = 0, ref, kn, f, i, j, k, C, N = s->L;
    gcut_index W, H, x, y;
    size_t n, nimg = 0;
    gcut_status st = GCUT_OK;
    char b[300];
    for (i = 0; i < s->n_in; i++)
        if (s->in[i].kind == GCUT_SPEC_IN_CAMERAS) in = &s->in[i];
    if (in == NULL || in->n_views < 2)
        return gcut__spec_err(s, GCUT_EMISUSE, in ? in->line : s->model_line, in ? in->col : s->model_col,
                              "model roy with near/far (calibrated cameras) needs a camera set with 2 or more views "
                              "bound (has %d)", in ? in->n_views : 0);
    znear = pn->value; zfar = pf != NULL ? pf->value : -1;
    if (pf == NULL)
        return gcut__spec_err(s, GCUT_EPARSE, pn->line, pn->col, "model roy: parameter 'near' needs 'far'%s", "");
    if (!(znear > 0 && zfar > znear)) {
        gcut__format(b, sizeof b, "model roy: needs 0 < near < far (depths in front of the reference camera; "
                     "set them, e.g. --set near=Z0 --set far=Z1), got near = %g, far = %g", znear, zfar);
        return gcut__spec_err(s, GCUT_ERANGE, pn->line, pn->col, "%s", b);
    }
    if (N < 2)
        return gcut__spec_err(s, GCUT_EINVAL, s->lab_line, s->lab_col, "model roy: needs 2 or more depth labels%s", "");
    ref = (int)par_or(s, "reference", 0);
    if (ref < 0 || ref >= in->n_views)
        return gcut__spec_err(s, GCUT_ERANGE, pr ? pr->line : s->model_line, pr ? pr->col : s->model_col,
                              "model roy: reference view %d, but '%s' has %d views", ref, in->name, in->n_views);
    kn = (int)par_or(s, "neighbours", 0);
    if (kn <= 0 || kn > in->n_views - 1) kn = in->n_views - 1;
    f = (int)par_or(s, "downsample", 1);
    if (f < 1 || in->vw / f < 1 || in->vh / f < 1)
        return gcut__spec_err(s, GCUT_ERANGE, pd ? pd->line : s->model_line, pd ? pd->col : s->model_col,
                              "model roy: downsample %d does not fit a %ldx%ld image", f, (long)in->vw, (long)in->vh);
    W = in->vw / f; H = in->vh / f; C = in->vc;
    /* Cameras: scale each P (downsampling: x' = (x + 0.5) / f - 0.5) and normalise it so
     * that its third row gives the depth (unit norm over the 3x3 block, det > 0). */
    for (i = 0; i < in->n_views; i++) {
        const double *P = in->vP + 12 * i;
        double *Q = Pn + 12 * i, M[9], Mi[9], nrm, sc = 1.0 / f, sh = 0.5 / f - 0.5, dt;
        for (k = 0; k < 4; k++) {
            Q[k] = sc * P[k] + sh * P[8 + k];
            Q[4 + k] = sc * P[4 + k] + sh * P[8 + k];
            Q[8 + k] = P[8 + k];
        }
        left3(Q, M);
        dt = det3(M);
        nrm = sqrt(M[6] * M[6] + M[7] * M[7] + M[8] * M[8]);
        if (!(dt != 0) || !(nrm > 0) || !inv3(M, Mi)) {
            gcut__format(b, sizeof b, "model roy: view %d of '%s' is a camera at infinity (its 3x3 block is singular)",
                         i, in->name);
            return gcut__spec_err(s, GCUT_EINVAL, in->line, in->col, "%s", b);
        }
        for (k = 0; k < 3; k++) /* centre = -M^-1 p4 (of the scaled P, the same point) */
            cen[3 * i + k] = -(Mi[3 * k] * Q[3] + Mi[3 * k + 1] * Q[7] + Mi[3 * k + 2] * Q[11]);
        if (dt < 0) nrm = -nrm;
        for (k = 0; k < 12; k++) Q[k] /= nrm;
    }
    /* the views used: the reference, then the kn nearest camera centres (ties: lower index) */
    for (i = 0; i < in->n_views; i++) {
        double dx = cen[3 * i] - cen[3 * ref], dy = cen[3 * i + 1] - cen[3 * ref + 1], dz = cen[3 * i + 2] - cen[3 * ref + 2];
        dist[i] = sqrt(dx * dx + dy * dy + dz * dz);
    }
    {   /* a view whose centre is the reference's (no baseline, e.g. the temple ring's
         * 11th view) sees no parallax: left out */
        double dmax = 0;
        for (i = 0; i < in->n_views; i++) dmax = dist[i] > dmax ? dist[i] : dmax;
        use[nu++] = ref;
        for (i = 0; i < in->n_views; i++)
            if (i != ref && !(dist[i] > 1e-9 * dmax)) dist[i] = -1;
    }
    while (nu < kn + 1) {
        int best = -1;
        for (i = 0; i < in->n_views; i++) {
            for (j = 0; j < nu && use[j] != i; j++) {}
            if (j < nu || dist[i] < 0) continue;
            if (best < 0 || dist[i] < dist[best]) best = i;
        }
        if (best < 0) break;
        use[nu++] = best;
    }
    if (nu < 2) {
        st = gcut__spec_err(s, GCUT_EINVAL, in->line, in->col, "model roy: no view of '%s' has a baseline to the reference view %d",
                            in->name, ref);
        return st;
    }
    {   /* W_ref^-1 of the 4x4 [P_ref ; 0 0 0 1]: [M^-1, -M^-1 p ; 0 0 0 1] */
        const double *P = Pn + 12 * ref;
        double M[9], Mi[9];
        left3(P, M);
        inv3(M, Mi);
        for (i = 0; i < 3; i++) {
            for (k = 0; k < 3; k++) Winv[4 * i + k] = Mi[3 * i + k];
            Winv[4 * i + 3] = -(Mi[3 * i] * P[3] + Mi[3 * i + 1] * P[7] + Mi[3 * i + 2] * P[11]);
        }
        Winv[12] = Winv[13] = Winv[14] = 0; Winv[15] = 1;
    }
    for (j = 0; j < nu; j++) { /* Mv_j = P_j Winv S, S = columns (e1, e2, e4, e3) */
        const double *P = Pn + 12 * use[j];
        double *R = Mv + 12 * j, T[12];
        int r, c;
        for (r = 0; r < 3; r++)
            for (c = 0; c < 4; c++)
                T[4 * r + c] = P[4 * r] * Winv[c] + P[4 * r + 1] * Winv[4 + c] + P[4 * r + 2] * Winv[8 + c] +
                               P[4 * r + 3] * Winv[12 + c];
        for (r = 0; r < 3; r++) {
            R[4 * r] = T[4 * r]; R[4 * r + 1] = T[4 * r + 1];
            R[4 * r + 2] = T[4 * r + 3]; R[4 * r + 3] = T[4 * r + 2];
        }
    }
    /* images (box-filtered by f) */
    memset(small, 0, sizeof small);
    nimg = (size_t)W * (size_t)H * (size_t)C;
    for (j = 0; j < nu; j++) {
        const float *src = in->vimg[use[j]];
        int c, a, e;
        if (f == 1) { img[j] = src; continue; }
        small[j] = (float *)gcut__alloc(&s->mem, nimg * sizeof(float));
        if (small[j] == NULL) { st = gcut__spec_err(s, GCUT_ENOMEM, 0, 0, "out of memory (downsampled views)%s", ""); goto out; }
        for (y = 0; y < H; y++)
            for (x = 0; x < W; x++)
                for (c = 0; c < C; c++) {
                    double t = 0;
                    for (a = 0; a < f; a++)
                        for (e = 0; e < f; e++)
                            t += src[(((size_t)y * f + (size_t)a) * (size_t)in->vw + (size_t)x * f + (size_t)e) * (size_t)C + (size_t)c];
                    small[j][((size_t)y * (size_t)W + (size_t)x) * (size_t)C + (size_t)c] = (float)(t / ((double)f * f));
                }
        img[j] = small[j];
    }
    s->W = W; s->H = H; s->D = 1;
    s->n_sites = (size_t)W * (size_t)H;
    if (gcut__mul_size(s->n_sites, (size_t)N, &n) || gcut__mul_size(n, sizeof(float), &n)) {
        st = gcut__spec_err(s, GCUT_EOVERFLOW, 0, 0, "cost volume too large%s", "");
        goto out;
    }
    delta = (double *)gcut__alloc(&s->mem, (size_t)N * sizeof(double));
    s->costs = (float *)gcut__alloc(&s->mem, n);
    if (s->costs == NULL || delta == NULL) {
        gcut__free(&s->mem, s->costs, n);
        s->costs = NULL;
        st = gcut__spec_err(s, GCUT_ENOMEM, 0, 0, "out of memory (cost volume of %lu sites x %d labels)",
                            (unsigned long)s->n_sites, N);
        goto out;
    }
    s->n_costs = n / sizeof(float);
    for (k = 0; k < N; k++) delta[k] = 1.0 / znear + (double)k / (N - 1) * (1.0 / zfar - 1.0 / znear);
    {
        const float unseen = (float)(C * 128.0 * 128.0); /* fewer than two views see it */
        for (y = 0; y < H; y++)
            for (x = 0; x < W; x++) {
                float *cp = s->costs + ((size_t)y * (size_t)W + (size_t)x) * (size_t)N;
                for (k = 0; k < N; k++) {
                    int m = 0, c;
                    double var = 0;
                    for (j = 0; j < nu; j++) {
                        const double *R = Mv + 12 * j;
                        double p0 = R[0] * x + R[1] * y + R[2] * delta[k] + R[3];
                        double p1 = R[4] * x + R[5] * y + R[6] * delta[k] + R[7];
                        double p2 = R[8] * x + R[9] * y + R[10] * delta[k] + R[11];
                        if (j == 0) { /* the reference sees its own pixel (exactly, also at the border) */
                            roy_sample(img[0], W, H, C, (double)x, (double)y, buf);
                            m++;
                            continue;
                        }
                        if (!(p2 > 0)) continue;
                        if (roy_sample(img[j], W, H, C, p0 / p2, p1 / p2, buf + (size_t)m * C)) m++;
                    }
                    if (m < 2) { cp[k] = unseen; continue; }
                    for (c = 0; c < C; c++) {
                        double sm = 0, s2 = 0, mean;
                        for (i = 0; i < m; i++) {
                            double v = buf[(size_t)i * C + c];
                            sm += v; s2 += v * v;
                        }
                        mean = sm / m;
                        var += s2 / m - mean * mean > 0 ? s2 / m - mean * mean : 0.0;
                    }
                    cp[k] = (float)var;
                }
            }
    }
out:
    for (j = 0; j < nu; j++) gcut__free(&s->mem, small[j], nimg * sizeof(float));
    gcut__free(&s->mem, delta, (size_t)N * sizeof(double));
    return st;
}

gcut_status gcut__spec_views_build(gcut_spec *s)
{
    views V;
    gcut_status st;
    int l;
    size_t n;
    char eb[GCUT_ERRMSG_SIZE];
    for (l = 0; l < s->L; l++)
        if (s->labval[l] != l)
            return gcut__spec_err(s, GCUT_EINVAL, s->lab_line, s->lab_col,
                                  "model %s needs the labels 0 .. N-1 in steps of 1 (disparities)", model_name(s));
    if (s->model == MODEL_ROY && param(s, "near") != NULL) {
        st = roy_projective(s);
        if (st != GCUT_OK) return st;
    } else {
        st = gather(s, &V);
        if (st != GCUT_OK) return st;
    }
    {   /* outputs may read image inputs only when they are bound (not a camera set) */
        int i, k;
        for (i = 0; i < s->n_in; i++) {
            const sp_input *in = &s->in[i];
            for (k = 0; k < s->n_out; k++) {
                const gcut__sx *e = mentions(s, s->out[k].e, in->name, 0);
                if (e != NULL && (in->kind == GCUT_SPEC_IN_CAMERAS || !in->bound ||
                                  in->arr.w != s->W || in->arr.h != s->H))
                    return gcut__spec_err(s, GCUT_EINVAL, e->line, e->col,
                                          "output '%s' reads input '%s', which is %s", s->out[k].name, in->name,
                                          in->kind == GCUT_SPEC_IN_CAMERAS ? "a camera set" :
                                          !in->bound ? "not bound" : "not of the reference view's size");
            }
        }
    }
    if (s->model == MODEL_ROY && s->costs != NULL) return GCUT_OK; /* calibrated: built above */
    s->D = 1;
    s->n_sites = (size_t)s->W * (size_t)s->H;
    if (s->model != MODEL_ROY) return GCUT_OK;
    if (gcut__mul_size(s->n_sites, (size_t)s->L, &n) || gcut__mul_size(n, sizeof(float), &n))
        return gcut__spec_err(s, GCUT_EOVERFLOW, 0, 0, "cost volume too large%s", "");
    s->costs = (float *)gcut__alloc(&s->mem, n);
    if (s->costs == NULL)
        return gcut__spec_err(s, GCUT_ENOMEM, 0, 0, "out of memory (cost volume of %lu sites x %d labels)",
                              (unsigned long)s->n_sites, s->L);
    s->n_costs = n / sizeof(float);
    eb[0] = '\0';
    st = gcut_roy_cost_rectified(V.n, V.img, s->W, s->H, V.c, V.off, s->L, NULL, s->costs, s->n_costs,
                                 eb, sizeof eb);
    if (st != GCUT_OK) return gcut__spec_err(s, st, s->model_line, s->model_col, "roy cost: %s", eb);
    return GCUT_OK;
}

/* ---- optimize ------------------------------------------------------------------------- */
static gcut_status scene_option(gcut_spec *s, gcut_scene *sc, const char *name, int option)
{
    const sp_param *p = param(s, name);
    gcut_status st;
    if (p == NULL || p->value < 0) return GCUT_OK;
    st = gcut_scene_set_option(sc, option, p->value);
    if (st != GCUT_OK)
        return gcut__spec_err(s, st, p->line, p->col, "parameter '%s' = %g: %s", name, p->value,
                              gcut_scene_errmsg(sc));
    return GCUT_OK;
}

static gcut_status pairs_option(gcut_spec *s, gcut_scene *sc)
{
    const sp_param *p = param(s, "pairs");
    const char *c;
    int idx, k = 0, code;
    size_t len;
    if (p == NULL) return GCUT_OK;
    if (p->type != GCUT_SPEC_P_CHOICE)
        return gcut__spec_err(s, GCUT_EPARSE, p->line, p->col, "parameter 'pairs' must be a choice (adjacent|all|star)%s", "");
    idx = (int)p->value;
    c = p->choices;
    while (k < idx && c != NULL) { c = strchr(c, '|'); if (c) c++; k++; }
    if (c == NULL) return gcut__spec_err(s, GCUT_ERANGE, p->line, p->col, "parameter 'pairs': bad choice%s", "");
    len = strcspn(c, "|");
    if (len == 8 && strncmp(c, "adjacent", 8) == 0) code = GCUT_PAIRS_ADJACENT;
    else if (len == 3 && strncmp(c, "all", 3) == 0) code = GCUT_PAIRS_ALL;
    else if (len == 4 && strncmp(c, "star", 4) == 0) code = GCUT_PAIRS_STAR;
    else return gcut__spec_err(s, GCUT_EPARSE, p->line, p->col,
                               "parameter 'pairs': choices are adjacent, all, star%s", "");
    if (gcut_scene_set_option(sc, GCUT_SCENE_PAIRS, code) != GCUT_OK)
        return gcut__spec_err(s, GCUT_EINVAL, p->line, p->col, "pairs: %s", gcut_scene_errmsg(sc));
    return GCUT_OK;
}

static gcut_status run_scene(gcut_spec *s, const views *V, int *labels)
{
    gcut_scene *sc = NULL;
    gcut_status st = GCUT_OK;
    unsigned char *bytes[SPEC_MAX_VIEWS];
    const unsigned char *cb[SPEC_MAX_VIEWS];
    double soff[SPEC_MAX_VIEWS], e = 0, v;
    size_t n = s->n_sites, nb = n * (size_t)V->c, k;
    int i, *all = NULL;
    unsigned char *occ = NULL;
    memset(bytes, 0, sizeof bytes);
    for (i = 0; i < V->n; i++) {
        bytes[i] = (unsigned char *)gcut__alloc(&s->mem, nb);
        if (bytes[i] == NULL) { st = gcut__spec_err(s, GCUT_ENOMEM, 0, 0, "out of memory (views)%s", ""); goto out; }
        for (k = 0; k < nb; k++) {
            double x = floor(V->img[i][k] + 0.5);
            bytes[i][k] = (unsigned char)(x < 0 ? 0 : x > 255 ? 255 : x);
        }
        cb[i] = bytes[i];
        soff[i] = V->off[2 * i];
    }
    /* gcut_scene_create has no handle for a message before it exists: its limits
     * (the same constants) are named here */
    for (i = 0; i < V->n; i++)
        if (!(soff[i] >= -GCUT_SCENE_MAX_OFFSET && soff[i] <= GCUT_SCENE_MAX_OFFSET)) {
            st = gcut__spec_err(s, GCUT_EINVAL, s->model_line, s->model_col,
                                "view %d: offset %g is outside [-%g, %g]", i, soff[i],
                                GCUT_SCENE_MAX_OFFSET, GCUT_SCENE_MAX_OFFSET);
            goto out;
        }
    if (s->L > GCUT_SCENE_MAX_DISPARITIES) {
        st = gcut__spec_err(s, GCUT_EINVAL, s->model_line, s->model_col,
                            "%d disparities: the occlusion and multi-camera models take at most %d",
                            s->L, GCUT_SCENE_MAX_DISPARITIES);
        goto out;
    }
    st = gcut_scene_create(&sc, V->n, (int)s->W, (int)s->H, V->c, cb, soff, s->L, &s->mem.a);
    if (st != GCUT_OK) {
        st = gcut__spec_err(s, st, s->model_line, s->model_col, "scene: %s",
                            sc ? gcut_scene_errmsg(sc) : gcut_strerror(st));
        goto out;
    }
    if (s->progress != NULL && (st = gcut_scene_set_progress(sc, s->progress, s->progress_ud)) != GCUT_OK) {
        st = gcut__spec_err(s, st, 0, 0, "scene: %s", gcut_scene_errmsg(sc));
        goto out;
    }
    if ((st = scene_option(s, sc, "K", GCUT_SCENE_K)) != GCUT_OK) goto out;
    if ((st = scene_option(s, sc, "lambda", GCUT_SCENE_LAMBDA)) != GCUT_OK) goto out;
    if ((st = scene_option(s, sc, "cycles", GCUT_SCENE_CYCLES)) != GCUT_OK) goto out;
    if ((st = scene_option(s, sc, "seed", GCUT_SCENE_SEED)) != GCUT_OK) goto out;
    if ((st = scene_option(s, sc, "truncation", GCUT_SCENE_TRUNC)) != GCUT_OK) goto out;
    if ((st = scene_option(s, sc, "power", GCUT_SCENE_DATA_POWER)) != GCUT_OK) goto out;
    if ((st = scene_option(s, sc, "contrast", GCUT_SCENE_EDGE_THRESH)) != GCUT_OK) goto out;
    if (s->model == MODEL_KZ) {
        if ((st = scene_option(s, sc, "fill", GCUT_SCENE_FILL)) != GCUT_OK) goto out;
        occ = (unsigned char *)gcut__alloc(&s->mem, n);
        s->occ = (float *)gcut__alloc(&s->mem, n * sizeof(float));
        if (occ == NULL || s->occ == NULL) { st = gcut__spec_err(s, GCUT_ENOMEM, 0, 0, "out of memory%s", ""); goto out; }
        st = gcut_scene_kz2(sc, labels, occ, &e);
        if (st != GCUT_OK && st != GCUT_ECANCELLED) {
            st = gcut__spec_err(s, st, s->model_line, s->model_col, "kz: %s", gcut_scene_errmsg(sc));
            goto out;
        }
        for (k = 0; k < n; k++) s->occ[k] = occ[k] ? 1.0f : 0.0f;
    } else {
        if ((st = pairs_option(s, sc)) != GCUT_OK) goto out;
        if ((st = scene_option(s, sc, "algorithm", GCUT_SCENE_ALGORITHM)) != GCUT_OK) goto out;
        all = (int *)gcut__alloc(&s->mem, n * (size_t)V->n * sizeof(int));
        if (all == NULL) { st = gcut__spec_err(s, GCUT_ENOMEM, 0, 0, "out of memory%s", ""); goto out; }
        st = gcut_scene_multicam(sc, all, &e);
        if (st != GCUT_OK && st != GCUT_ECANCELLED) {
            st = gcut__spec_err(s, st, s->model_line, s->model_col, "multicam: %s", gcut_scene_errmsg(sc));
            goto out;
        }
        memcpy(labels, all + (size_t)V->ref * n, n * sizeof(int));
    }
    if (st == GCUT_ECANCELLED) /* the best labeling so far is the result */
        gcut__spec_err(s, st, 0, 0, "run cancelled by the progress callback (%s)", gcut_scene_errmsg(sc));
    s->energy = e;
    if (gcut_scene_stat(sc, GCUT_SCENE_STAT_CYCLES, &v) == GCUT_OK) s->cycles = v;
    if (gcut_scene_stat(sc, GCUT_SCENE_STAT_K, &v) == GCUT_OK) s->mv_K = v;
    if (gcut_scene_stat(sc, GCUT_SCENE_STAT_LAMBDA, &v) == GCUT_OK) s->mv_lambda = v;
    if (s->model == MODEL_KZ && gcut_scene_stat(sc, GCUT_SCENE_STAT_OCCLUDED, &v) == GCUT_OK)
        s->mv_occluded = v;
out:
    if (st != GCUT_OK && st != GCUT_ECANCELLED && s->occ != NULL) {
        gcut__free(&s->mem, s->occ, n * sizeof(float));
        s->occ = NULL;
    }
    gcut__free(&s->mem, occ, n);
    gcut__free(&s->mem, all, n * (size_t)V->n * sizeof(int));
    for (i = 0; i < V->n; i++) gcut__free(&s->mem, bytes[i], nb);
    gcut_scene_free(sc);
    return st;
}

static int cmp_float(const void *a, const void *b)
{
    float u = *(const float *)a, v = *(const float *)b;
    return u < v ? -1 : u > v;
}

/* Default K of eq. 5 (smoothness < 0 = unset; as `gcut roy`): 0.2 x the mean over the
 * pixels of (k-th smallest cost - smallest cost), k = max(2, N/4) (thesis sec. 4.5.2
 * with Roy's linear smoothness); -1 if out of memory. */
static double roy_default_smoothness(gcut_spec *s)
{
    int N = s->L, kk = N / 4 > 2 ? N / 4 : 2;
    float *tmp = (float *)gcut__alloc(&s->mem, (size_t)N * sizeof(float));
    double sum = 0;
    size_t p;
    if (tmp == NULL) return -1;
    if (s->n_sites == 0) { gcut__free(&s->mem, tmp, (size_t)N * sizeof(float)); return 0; }
    if (kk > N) kk = N;
    for (p = 0; p < s->n_sites; p++) {
        memcpy(tmp, s->costs + p * (size_t)N, (size_t)N * sizeof(float));
        qsort(tmp, (size_t)N, sizeof(float), cmp_float);
        sum += tmp[kk - 1] - tmp[0];
    }
    gcut__free(&s->mem, tmp, (size_t)N * sizeof(float));
    return 0.2 * sum / (double)s->n_sites;
}

static gcut_status run_roy(gcut_spec *s, int *labels)
{
    const sp_param *p = param(s, "smoothness");
    double K = p ? p->value : 0, e = 0;
    gcut_index dims[2];
    gcut_status st;
    char eb[GCUT_ERRMSG_SIZE];
    if (K < 0 && K - K == 0) {
        K = roy_default_smoothness(s);
        if (K < 0) return gcut__spec_err(s, GCUT_ENOMEM, p->line, p->col, "out of memory (default smoothness)%s", "");
    }
    if (!(K >= 0))
        return gcut__spec_err(s, GCUT_ERANGE, p->line, p->col, "parameter 'smoothness' = %g must be >= 0", K);
    s->mv_K = K;
    dims[0] = s->W; dims[1] = s->H;
    eb[0] = '\0';
    st = gcut_roy_solve(dims, s->L, s->costs, s->n_costs, K, NULL, 0, labels, s->n_sites, &e, eb, sizeof eb);
    if (st != GCUT_OK) return gcut__spec_err(s, st, s->model_line, s->model_col, "roy: %s", eb);
    s->energy = e;
    s->cycles = 1;
    /* one max-flow: reported once when it is done; non-zero is a cancel as for the
       other models (GCUT_ECANCELLED, the result -- here the whole one -- readable) */
    if (s->progress != NULL && s->progress(s->progress_ud, 1, -1, e) != 0)
        return gcut__spec_err(s, GCUT_ECANCELLED, 0, 0, "run cancelled by the progress callback%s", "");
    return GCUT_OK;
}

gcut_status gcut__spec_views_optimize(gcut_spec *s, int *labels)
{
    views V;
    gcut_status st;
    s->mv_K = s->mv_lambda = s->mv_occluded = 0;
    if (s->model == MODEL_ROY) return run_roy(s, labels);
    st = gather(s, &V);
    if (st != GCUT_OK) return st;
    return run_scene(s, &V, labels);
}
