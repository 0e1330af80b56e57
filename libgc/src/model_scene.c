/*
 * model_scene.c -- gcut_scene: rectified multi-baseline views, Birchfield-Tomasi
 * costs (thesis sec. 4.5.1), the parameter heuristics of sec. 4.5.2 and the
 * label order.  The models are in model_kz2.c and model_multicam.c.
 */
#include <string.h>
#include <math.h>
#include "model_internal.h"

gcut_status gcut_scene_create(gcut_scene **out, int nviews, int width, int height, int channels,
                              const unsigned char *const *images, const double *offsets,
                              int ndisp, const gcut_allocator *a)
{
    gcut_scene *s;
    size_t nb, nf;
    int v, c;
    long p, N;
    if (out == NULL) return GCUT_EINVAL;
    *out = NULL;
    if (nviews < 2 || nviews > 64 || width < 1 || height < 1 || (channels != 1 && channels != 3) ||
        images == NULL || offsets == NULL || ndisp < 1 || ndisp > GCUT_SCENE_MAX_DISPARITIES)
        return GCUT_EINVAL;
    for (v = 0; v < nviews; v++) {
        if (images[v] == NULL) return GCUT_EINVAL;
        if (!(offsets[v] >= -GCUT_SCENE_MAX_OFFSET && offsets[v] <= GCUT_SCENE_MAX_OFFSET))
            return GCUT_EINVAL;
    }
    if ((double)width * height > 1e9 || (double)width * height * ndisp * 2 > 2e10) return GCUT_EOVERFLOW;
    N = (long)width * height;
    s = (gcut_scene *)gcut__alloc_raw(a, sizeof(gcut_scene));
    if (s == NULL) return GCUT_ENOMEM;
    memset(s, 0, sizeof *s);
    gcut__mem_init(&s->mem, a);
    s->nv = nviews; s->W = width; s->H = height; s->C = channels; s->D = ndisp; s->N = N;
    s->opt_K = s->opt_lambda = s->opt_cycles = s->opt_trunc = s->opt_power = -1;
    s->opt_thresh = s->opt_pairs = s->opt_fill = s->opt_kfactor = s->opt_init = -1;
    s->opt_seed = -1;
    s->opt_lfactor = -1;
    s->opt_move_api = -1;
    s->opt_kviews = -1;
    s->opt_step = -1;
    s->opt_band = -1;
    s->opt_kpair = -1;
    s->opt_algorithm = -1;
    s->pairs_mode = -1;
    nb = (size_t)N * (size_t)channels;
    s->img = (unsigned char **)gcut__alloc(&s->mem, sizeof(unsigned char *) * (size_t)nviews);
    s->imin = (float **)gcut__alloc(&s->mem, sizeof(float *) * (size_t)nviews);
    s->imax = (float **)gcut__alloc(&s->mem, sizeof(float *) * (size_t)nviews);
    s->off = (double *)gcut__alloc(&s->mem, sizeof(double) * (size_t)nviews);
    /* every slot NULL before any failure can reach gcut_scene_free */
    for (v = 0; v < nviews; v++) {
        if (s->img) s->img[v] = NULL;
        if (s->imin) s->imin[v] = NULL;
        if (s->imax) s->imax[v] = NULL;
    }
    if (!s->img || !s->imin || !s->imax || !s->off) goto oom;
    nf = nb * sizeof(float);
    for (v = 0; v < nviews; v++) {
        s->off[v] = offsets[v];
        s->img[v] = (unsigned char *)gcut__alloc(&s->mem, nb);
        s->imin[v] = (float *)gcut__alloc(&s->mem, nf);
        s->imax[v] = (float *)gcut__alloc(&s->mem, nf);
        if (!s->img[v] || !s->imin[v] || !s->imax[v]) goto oom;
        memcpy(s->img[v], images[v], nb);
        /* BT intervals from the four neighbours (half-way values) */
        for (p = 0; p < N; p++) {
            int x = (int)(p % width), y = (int)(p / width);
            for (c = 0; c < channels; c++) {
                const unsigned char *I = s->img[v];
                float me = I[p * channels + c], lo = me, hi = me, h;
                if (x > 0) { h = 0.5f * (me + I[(p - 1) * channels + c]); if (h < lo) lo = h; if (h > hi) hi = h; }
                if (x < width - 1) { h = 0.5f * (me + I[(p + 1) * channels + c]); if (h < lo) lo = h; if (h > hi) hi = h; }
                if (y > 0) { h = 0.5f * (me + I[(p - width) * channels + c]); if (h < lo) lo = h; if (h > hi) hi = h; }
                if (y < height - 1) { h = 0.5f * (me + I[(p + width) * channels + c]); if (h < lo) lo = h; if (h > hi) hi = h; }
                s->imin[v][p * channels + c] = lo;
                s->imax[v][p * channels + c] = hi;
            }
        }
    }
    if (gcut_energy_create(&s->en, 0, 0, &s->mem.a) != GCUT_OK) goto oom;
    *out = s;
    return GCUT_OK;
oom:
    gcut_scene_free(s);
    return GCUT_ENOMEM;
}

void gcut_scene_free(gcut_scene *s)
{
    int v;
    gcut_allocator a;
    size_t nb;
    if (s == NULL) return;
    nb = (size_t)s->N * (size_t)s->C;
    for (v = 0; v < s->nv; v++) {
        if (s->img) gcut__free(&s->mem, s->img[v], nb);
        if (s->imin) gcut__free(&s->mem, s->imin[v], nb * sizeof(float));
        if (s->imax) gcut__free(&s->mem, s->imax[v], nb * sizeof(float));
    }
    gcut__free(&s->mem, s->img, sizeof(unsigned char *) * (size_t)s->nv);
    gcut__free(&s->mem, s->imin, sizeof(float *) * (size_t)s->nv);
    gcut__free(&s->mem, s->imax, sizeof(float *) * (size_t)s->nv);
    gcut__free(&s->mem, s->off, sizeof(double) * (size_t)s->nv);
    gcut__free(&s->mem, s->pv, sizeof(int[2]) * (size_t)(s->nv * (s->nv - 1) / 2));
    gcut__free(&s->mem, s->cost, s->cost_bytes);
    gcut__free(&s->mem, s->order, sizeof(int) * (size_t)s->D);
    gcut__free(&s->mem, s->delta01, sizeof(int) * (size_t)s->D);
    if (s->sim) for (v = 0; v < s->nv; v++) gcut__free(&s->mem, s->sim[v], (size_t)s->N);
    gcut__free(&s->mem, s->sim, sizeof(unsigned char *) * (size_t)s->nv);
    gcut__free(&s->mem, s->v0, sizeof(gcut_index) * (size_t)s->N);
    gcut__free(&s->mem, s->vA, sizeof(gcut_index) * (size_t)s->N);
    gcut__free(&s->mem, s->rmatch, sizeof(int) * (size_t)s->N);
    gcut__free(&s->mem, s->mv, sizeof(gcut_index) * (size_t)s->N * (size_t)s->nv);
    gcut__free(&s->mem, s->m12_y0, sizeof(gcut_index) * s->m12_cap);
    gcut__free(&s->mem, s->m12_yA, sizeof(gcut_index) * s->m12_cap);
    gcut_energy_free(s->en);
    gcut_graph_free(s->g);
    gcut__free(&s->mem, s->tsrc, sizeof(double) * s->tbuf_cap);
    gcut__free(&s->mem, s->tsnk, sizeof(double) * s->tbuf_cap);
    gcut__free(&s->mem, s->ei, sizeof(gcut_index) * s->ebuf_cap);
    gcut__free(&s->mem, s->ej, sizeof(gcut_index) * s->ebuf_cap);
    gcut__free(&s->mem, s->ec, sizeof(double) * s->ebuf_cap);
    gcut__free(&s->mem, s->er, sizeof(double) * s->ebuf_cap);
    a = s->mem.a;
    gcut__free_raw(&a, s, sizeof *s);
}

const char *gcut_scene_errmsg(const gcut_scene *s)
{
    return s == NULL ? "scene handle is NULL" : s->msg;
}

gcut_status gcut__scene_refuse_running(gcut_scene *s, const char *what)
{
    return gcut__fail(s->msg, GCUT_EMISUSE,
                      "%s: not allowed from the progress callback of a running scene model "
                      "(change the scene after it returns)", what);
}

int gcut__scene_report(gcut_scene *s, int cycle, int label, double energy)
{
    int r;
    if (s->progress == NULL) return 0;
    s->running = 1;
    r = s->progress(s->progress_ud, cycle, label, energy);
    s->running = 0;
    return r != 0;
}

gcut_status gcut_scene_set_progress(gcut_scene *s, gcut_progress_fn fn, void *ud)
{
    if (s == NULL) return GCUT_EINVAL;
    if (s->running) return gcut__scene_refuse_running(s, "gcut_scene_set_progress");
    s->progress = fn;
    s->progress_ud = ud;
    return GCUT_OK;
}

gcut_status gcut_scene_set_option(gcut_scene *s, int option, double v)
{
    if (s == NULL) return GCUT_EINVAL;
    if (s->running) return gcut__scene_refuse_running(s, "gcut_scene_set_option");
    if (v != v || v > 1e12) return gcut__fail(s->msg, GCUT_EINVAL, "set_option: bad value %g", v);
    if (v < 0) v = -1;
    switch (option) {
    case GCUT_SCENE_K: s->opt_K = v; break;
    case GCUT_SCENE_LAMBDA: s->opt_lambda = v; break;
    case GCUT_SCENE_CYCLES: s->opt_cycles = v; break;
    case GCUT_SCENE_SEED: s->opt_seed = v; break;
    case GCUT_SCENE_TRUNC: s->opt_trunc = v; s->pairs_mode = -1; break;
    case GCUT_SCENE_DATA_POWER:
        if (v >= 0 && v != 1 && v != 2) return gcut__fail(s->msg, GCUT_EINVAL, "set_option: data power must be 1 or 2");
        s->opt_power = v; s->pairs_mode = -1; break;
    case GCUT_SCENE_EDGE_THRESH: s->opt_thresh = v; break;
    case GCUT_SCENE_PAIRS:
        if (v >= 0 && v != GCUT_PAIRS_ADJACENT && v != GCUT_PAIRS_ALL && v != GCUT_PAIRS_STAR)
            return gcut__fail(s->msg, GCUT_EINVAL, "set_option: pairs must be GCUT_PAIRS_ADJACENT, _ALL or _STAR");
        s->opt_pairs = v; break;
    case GCUT_SCENE_FILL: s->opt_fill = v; break;
    case GCUT_SCENE_K_FACTOR: s->opt_kfactor = v; break;
    case GCUT_SCENE_LAMBDA_FACTOR: s->opt_lfactor = v; break;
    case GCUT_SCENE_MOVE_API: s->opt_move_api = v; break;
    case GCUT_SCENE_K_VIEWS: s->opt_kviews = v; break;
    case GCUT_SCENE_K_PAIR: s->opt_kpair = v; break;
    case GCUT_SCENE_ALGORITHM:
        if (v >= 0 && v != 1 && v != 12)
            return gcut__fail(s->msg, GCUT_EINVAL, "set_option: algorithm %g: must be 1 (I) or 12 (I+II)", v);
        s->opt_algorithm = v; break;
    case GCUT_SCENE_BAND_MEAN: s->opt_band = v; s->pairs_mode = -1; break;
    case GCUT_SCENE_LABEL_STEP:
        if (v == 0) return gcut__fail(s->msg, GCUT_EINVAL, "set_option: label step must be > 0");
        s->opt_step = v; s->pairs_mode = -1; break;
    case GCUT_SCENE_INIT:
        if (v >= s->D) return gcut__fail(s->msg, GCUT_EINVAL, "set_option: init label %g >= ndisp", v);
        s->opt_init = v; break;
    default: return gcut__fail(s->msg, GCUT_EINVAL, "set_option: unknown option %d", option);
    }
    return GCUT_OK;
}

gcut_status gcut_scene_stat(const gcut_scene *s, int stat, double *value)
{
    if (s == NULL || value == NULL) return GCUT_EINVAL;
    switch (stat) {
    case GCUT_SCENE_STAT_K: *value = s->K; break;
    case GCUT_SCENE_STAT_LAMBDA: *value = s->lambda; break;
    case GCUT_SCENE_STAT_MOVES: *value = s->st_moves; break;
    case GCUT_SCENE_STAT_SECONDS: *value = s->st_seconds; break;
    case GCUT_SCENE_STAT_MAXFLOW_SECONDS: *value = s->st_maxflow; break;
    case GCUT_SCENE_STAT_ENERGY: *value = s->st_energy; break;
    case GCUT_SCENE_STAT_CYCLES: *value = s->st_cycles; break;
    case GCUT_SCENE_STAT_OCCLUDED: *value = s->st_occluded; break;
    default: return GCUT_EINVAL;
    }
    return GCUT_OK;
}

int gcut__scene_delta(const gcut_scene *s, int i, int j, int l)
{
    double st = s->opt_step > 0 ? s->opt_step : 1.0;
    return (int)floor((s->off[j] - s->off[i]) * st * (double)l + 0.5);
}

int gcut__scene_dI(const gcut_scene *s, int v, long a, long b)
{
    int c, m = 0, d;
    const unsigned char *I = s->img[v];
    for (c = 0; c < s->C; c++) {
        d = (int)I[a * s->C + c] - (int)I[b * s->C + c];
        if (d < 0) d = -d;
        if (d > m) m = d;
    }
    return m;
}

/* BT cost between pixel p of view i and pixel q of view j: per band the
 * Birchfield-Tomasi dissimilarity; per_band = 0: the mean over the bands,
 * truncated, then the power; 1: the mean over the bands of the truncated
 * per-band penalties (power per band) */
static float bt(const gcut_scene *s, int i, long p, int j, long q, double power, double trunc, int per_band)
{
    int c, C = s->C;
    double sum = 0.0, v;
    for (c = 0; c < C; c++) {
        float Ip = s->img[i][p * C + c], Iq = s->img[j][q * C + c];
        float a = 0.0f, b = 0.0f;
        double m;
        if (Ip > s->imax[j][q * C + c]) a = Ip - s->imax[j][q * C + c];
        else if (Ip < s->imin[j][q * C + c]) a = s->imin[j][q * C + c] - Ip;
        if (Iq > s->imax[i][p * C + c]) b = Iq - s->imax[i][p * C + c];
        else if (Iq < s->imin[i][p * C + c]) b = s->imin[i][p * C + c] - Iq;
        m = a < b ? a : b;
        if (per_band) {
            if (m > trunc) m = trunc;
            if (power == 2) m = m * m;
        }
        sum += m;
    }
    v = sum / C;
    if (!per_band) {
        if (v > trunc) v = trunc;
        if (power == 2) v = v * v;
    }
    return (float)v;
}

gcut_status gcut__scene_costs(gcut_scene *s, int mode, double default_trunc)
{
    int k, i, j, l, np;
    long p;
    size_t nb;
    double power = s->opt_power < 0 ? 2 : s->opt_power;
    double trunc = s->opt_trunc < 0 ? default_trunc : s->opt_trunc;
    if (s->pairs_mode == mode && s->cost != NULL && s->cost_trunc == trunc) return GCUT_OK;
    if (s->pv == NULL) {
        s->pv = (int (*)[2])gcut__alloc(&s->mem, sizeof(int[2]) * (size_t)(s->nv * (s->nv - 1) / 2));
        if (s->pv == NULL) return gcut__fail(s->msg, GCUT_ENOMEM, "scene: out of memory");
    }
    np = 0;
    if (mode == GCUT_PAIRS_ALL) {
        for (i = 0; i < s->nv; i++) for (j = i + 1; j < s->nv; j++) { s->pv[np][0] = i; s->pv[np][1] = j; np++; }
    } else if (mode == GCUT_PAIRS_STAR) {
        for (j = 1; j < s->nv; j++) { s->pv[np][0] = 0; s->pv[np][1] = j; np++; }
    } else {
        for (i = 0; i + 1 < s->nv; i++) { s->pv[np][0] = i; s->pv[np][1] = i + 1; np++; }
    }
    gcut__free(&s->mem, s->cost, s->cost_bytes);
    s->cost = NULL; s->cost_bytes = 0; s->pairs_mode = -1;
    if (gcut__mul_size((size_t)np * (size_t)s->D * (size_t)s->N, sizeof(float), &nb) != 0)
        return gcut__fail(s->msg, GCUT_EOVERFLOW, "scene: cost table too large");
    s->cost = (float *)gcut__alloc(&s->mem, nb);
    if (s->cost == NULL) return gcut__fail(s->msg, GCUT_ENOMEM, "scene: out of memory (%lu bytes of costs)", (unsigned long)nb);
    s->cost_bytes = nb;
    s->npairs = np;
    for (k = 0; k < np; k++) {
        i = s->pv[k][0]; j = s->pv[k][1];
        for (l = 0; l < s->D; l++) {
            int dl = gcut__scene_delta(s, i, j, l);
            float *row = s->cost + ((size_t)k * s->D + l) * (size_t)s->N;
            for (p = 0; p < s->N; p++) {
                int x = (int)(p % s->W) + dl;
                if (x < 0 || x >= s->W) row[p] = -1.0f;
                else row[p] = bt(s, i, p, j, p + dl, power, trunc, s->opt_band > 0);
            }
        }
    }
    s->pairs_mode = mode;
    s->cost_trunc = trunc;
    return GCUT_OK;
}

/* k-th smallest of buf[0..n) (partial selection sort; n <= 4096) */
static double kth(double *buf, int n, int k)
{
    int a, b;
    double t;
    for (a = 0; a < k; a++)
        for (b = a + 1; b < n; b++)
            if (buf[b] < buf[a]) { t = buf[a]; buf[a] = buf[b]; buf[b] = t; }
    return buf[k - 1];
}

void gcut__scene_params(gcut_scene *s, double default_thresh)
{
    int k = s->D / 4, l, n, v, i, j, W = s->W;
    long p, cnt = 0;
    double sum = 0.0, buf[4096];
    if (k < 3) k = 3;
    if (k > s->D) k = s->D; /* 1 or 2 labels: the largest of the costs (k = 3 has none) */
    if (s->opt_K >= 0) {
        s->K = s->opt_K;
    } else {
        /* sec. 4.5.2: D(p) = k-th smallest cost of the interactions of p with
         * one fixed interacting pair of views, for every pixel p of both views
         * of that pair (pixels with fewer than k interactions are skipped);
         * K = the mean of D(p).  GCUT_SCENE_K_VIEWS = 1: view i's pixels only. */
        /* the fixed pair: the first interacting pair (views 0 and 1 for
         * pairs = star or adjacent), or with GCUT_SCENE_K_PAIR = 1 the pair
         * with the smallest baseline */
        int kp = 0, m;
        if (s->opt_kpair == 1)
            for (m = 1; m < s->npairs; m++) {
                double bm = s->off[s->pv[m][1]] - s->off[s->pv[m][0]], b0 = s->off[s->pv[kp][1]] - s->off[s->pv[kp][0]];
                if ((bm < 0 ? -bm : bm) < (b0 < 0 ? -b0 : b0)) kp = m;
            }
        i = s->pv[kp][0]; j = s->pv[kp][1];
        for (v = 0; v < (s->opt_kviews == 1 ? 1 : 2); v++)
            for (p = 0; p < s->N; p++) {
                n = 0;
                for (l = 0; l < s->D; l++) {
                    float c;
                    if (v == 0) {
                        c = s->cost[((size_t)kp * s->D + l) * s->N + p];
                    } else {
                        /* pixel p of view j: its partner in view i */
                        int x = (int)(p % W) - gcut__scene_delta(s, i, j, l);
                        if (x < 0 || x >= W) continue;
                        c = s->cost[((size_t)kp * s->D + l) * s->N + (p - p % W + x)];
                    }
                    if (c >= 0) buf[n++] = c;
                }
                if (n < k) continue;
                sum += kth(buf, n, k);
                cnt++;
            }
        s->K = cnt ? sum / (double)cnt : 1.0; /* 1.0: no pixel has a valid interaction */
        if (s->opt_kfactor >= 0) s->K *= s->opt_kfactor;
    }
    s->lambda = s->opt_lambda >= 0 ? s->opt_lambda : s->K * (s->opt_lfactor >= 0 ? s->opt_lfactor : 0.2);
    s->thresh = s->opt_thresh >= 0 ? s->opt_thresh : default_thresh;
}

gcut_status gcut__scene_order(gcut_scene *s)
{
    int l, r, t;
    unsigned long st;
    if (s->order == NULL) {
        s->order = (int *)gcut__alloc(&s->mem, sizeof(int) * (size_t)s->D);
        if (s->order == NULL) return gcut__fail(s->msg, GCUT_ENOMEM, "scene: out of memory");
    }
    for (l = 0; l < s->D; l++) s->order[l] = l;
    st = s->opt_seed < 0 ? 1UL : (unsigned long)s->opt_seed;
    if (st != 0) {
        for (l = s->D - 1; l > 0; l--) {
            st = (st * 1103515245UL + 12345UL) & 0x7fffffffUL;
            r = (int)((st >> 8) % (unsigned long)(l + 1));
            t = s->order[l]; s->order[l] = s->order[r]; s->order[r] = t;
        }
    }
    return GCUT_OK;
}

gcut_status gcut__scene_sim(gcut_scene *s)
{
    int v, x, y;
    long p;
    if (s->sim == NULL) {
        s->sim = (unsigned char **)gcut__alloc(&s->mem, sizeof(unsigned char *) * (size_t)s->nv);
        if (s->sim == NULL) return gcut__fail(s->msg, GCUT_ENOMEM, "scene: out of memory");
        for (v = 0; v < s->nv; v++) s->sim[v] = NULL;
        for (v = 0; v < s->nv; v++) {
            s->sim[v] = (unsigned char *)gcut__alloc(&s->mem, (size_t)s->N);
            if (s->sim[v] == NULL) return gcut__fail(s->msg, GCUT_ENOMEM, "scene: out of memory");
        }
    }
    for (v = 0; v < s->nv; v++)
        for (y = 0; y < s->H; y++)
            for (x = 0; x < s->W; x++) {
                unsigned char b = 0;
                p = (long)y * s->W + x;
                if (x + 1 < s->W && gcut__scene_dI(s, v, p, p + 1) < s->thresh) b |= 1;
                if (y + 1 < s->H && gcut__scene_dI(s, v, p, p + s->W) < s->thresh) b |= 2;
                s->sim[v][p] = b;
            }
    if (s->delta01 == NULL) {
        s->delta01 = (int *)gcut__alloc(&s->mem, sizeof(int) * (size_t)s->D);
        if (s->delta01 == NULL) return gcut__fail(s->msg, GCUT_ENOMEM, "scene: out of memory");
    }
    for (v = 0; v < s->D; v++) s->delta01[v] = gcut__scene_delta(s, 0, 1, v);
    return GCUT_OK;
}

gcut_status gcut__scene_prepare(gcut_scene *s, int pairs_mode, double default_trunc,
                                double default_thresh)
{
    gcut_status rc;
    if ((rc = gcut__scene_costs(s, pairs_mode, default_trunc)) != GCUT_OK) return rc;
    gcut__scene_params(s, default_thresh);
    if ((rc = gcut__scene_order(s)) != GCUT_OK) return rc;
    return gcut__scene_sim(s);
}
