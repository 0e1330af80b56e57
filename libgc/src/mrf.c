/*
 * mrf.c -- multi-label energies E(f) = sum_p D_p(f_p) + sum_pq w_pq V(f_p, f_q):
 * the handle, its setters, energy evaluation and the condition checks.  The
 * optimizers are in mrf_move.c (expansion, swap) and mrf_exact.c (convex V).
 *
 * References: Y. Boykov, O. Veksler, R. Zabih, "Fast approximate energy
 * minimization via graph cuts", PAMI 2001; V. Kolmogorov, PhD thesis (Cornell
 * 2004) sec. 2.3, 2.4, 3.3.2; S. Roy, IJCV 1999 sec. 4; H. Ishikawa, PAMI 2003.
 */
#include <string.h>
#include <math.h>
#include "gcut_internal.h"
#include "mrf_internal.h"

/* ---- handle ---------------------------------------------------------------- */

/* A progress callback may read the MRF (labels, energy, statistics) but not
 * change it or start another run: the moves in progress hold pointers into it. */
static gcut_status refuse_running(gcut_mrf *m, const char *what)
{
    return gcut__fail(m->err, GCUT_EMISUSE,
                      "%s: not allowed from the progress callback of a running gcut_mrf_optimize "
                      "(read the labels or the energy there; change the MRF after it returns)",
                      what);
}

gcut_status gcut_mrf_create(gcut_mrf **out, gcut_index n_sites, int n_labels,
                            const gcut_allocator *a)
{
    gcut_mrf *m;
    size_t bytes;
    if (out == NULL)
        return GCUT_EINVAL;
    *out = NULL;
    if (n_sites < 1 || n_labels < 1)
        return GCUT_EINVAL;
    if (gcut__mul_size((size_t)n_sites, (size_t)n_labels, &bytes) != 0 ||
        gcut__mul_size(bytes, sizeof(double), &bytes) != 0)
        return GCUT_EOVERFLOW;
    m = (gcut_mrf *)gcut__alloc_raw(a, sizeof(gcut_mrf));
    if (m == NULL)
        return GCUT_ENOMEM;
    memset(m, 0, sizeof(*m));
    gcut__mem_init(&m->mem, a);
    if (a != NULL) {
        m->user_a = *a;
        m->has_user_a = 1;
    }
    m->n = n_sites;
    m->L = n_labels;
    m->f = (int *)gcut__alloc(&m->mem, (size_t)n_sites * sizeof(int));
    if (m->f == NULL) {
        gcut__free_raw(a, m, sizeof(gcut_mrf));
        return GCUT_ENOMEM;
    }
    memset(m->f, 0, (size_t)n_sites * sizeof(int));
    m->err[0] = '\0';
    m->grid_solver = 1;
    m->reuse = 1;
    m->recycle_limit = 0.25;
    *out = m;
    return GCUT_OK;
}

void gcut_mrf_free(gcut_mrf *m)
{
    gcut_allocator a;
    int has;
    if (m == NULL)
        return;
    gcut__free(&m->mem, m->f, (size_t)m->n * sizeof(int));
    gcut__free(&m->mem, m->D, (size_t)m->n * (size_t)m->L * sizeof(double));
    gcut__free(&m->mem, m->V, m->V_len * sizeof(double));
    gcut__free(&m->mem, m->e1, m->m_cap * sizeof(gcut_index));
    gcut__free(&m->mem, m->e2, m->m_cap * sizeof(gcut_index));
    gcut__free(&m->mem, m->ew, m->m_cap * sizeof(double));
    gcut__free(&m->mem, m->gw, m->gw_len * sizeof(double));
    gcut__gridflow_free(m);
    gcut_graph_free(m->g);
    a = m->user_a;
    has = m->has_user_a;
    gcut__free_raw(has ? &a : NULL, m, sizeof(gcut_mrf));
}

const char *gcut_mrf_errmsg(const gcut_mrf *m)
{
    if (m == NULL)
        return "gcut_mrf: NULL handle";
    return m->err;
}

gcut_status gcut_mrf_set_option(gcut_mrf *m, int option, double value)
{
    if (m == NULL)
        return GCUT_EINVAL;
    if (m->running)
        return refuse_running(m, "gcut_mrf_set_option");
    if (value != value)
        return gcut__fail(m->err, GCUT_EINVAL, "gcut_mrf_set_option: value is NaN");
    switch (option) {
    case GCUT_MRF_MAX_CYCLES:
        if (value > 2147483647.0)
            value = 0;
        m->max_cycles = value <= 0 ? 0 : (int)(value + 0.5);
        return GCUT_OK;
    case GCUT_MRF_SEED:
        if (value < 0 || value > 4294967295.0)
            return gcut__fail(m->err, GCUT_ERANGE,
                              "gcut_mrf_set_option: seed %g is outside 0..4294967295", value);
        m->seed = (unsigned long)(value + 0.5);
        return GCUT_OK;
    case GCUT_MRF_FALLBACK:
        if (value != GCUT_FALLBACK_NONE && value != GCUT_FALLBACK_TRUNCATE)
            return gcut__fail(m->err, GCUT_EINVAL,
                              "gcut_mrf_set_option: unknown fallback %g (use GCUT_FALLBACK_NONE "
                              "or GCUT_FALLBACK_TRUNCATE)", value);
        m->fallback = (int)value;
        return GCUT_OK;
    case GCUT_MRF_REUSE_FLOW:
        m->reuse = value != 0;
        gcut__gridflow_free(m); /* rebuilt with the new setting */
        return GCUT_OK;
    case GCUT_MRF_GRID_SOLVER:
        m->grid_solver = value != 0;
        return GCUT_OK;
    case GCUT_MRF_RECYCLE_LIMIT:
        if (value < 0 || value > 1)
            return gcut__fail(m->err, GCUT_ERANGE,
                              "gcut_mrf_set_option: recycle limit %g is outside 0..1", value);
        m->recycle_limit = value;
        return GCUT_OK;
    default:
        return gcut__fail(m->err, GCUT_EINVAL, "gcut_mrf_set_option: unknown option %d", option);
    }
}

/* ---- data costs ------------------------------------------------------------ */

static gcut_status ensure_D(gcut_mrf *m)
{
    if (m->D == NULL) {
        m->D = (double *)gcut__alloc(&m->mem, (size_t)m->n * (size_t)m->L * sizeof(double));
        if (m->D == NULL)
            return gcut__fail(m->err, GCUT_ENOMEM,
                              "gcut_mrf_set_data_costs: out of memory (%lu sites x %d labels)",
                              (unsigned long)m->n, m->L);
    }
    return GCUT_OK;
}

/* |v| <= GCUT_MRF_VALUE_MAX (false for NaN and infinities) */
static int in_range(double v) { return v >= -GCUT_MRF_VALUE_MAX && v <= GCUT_MRF_VALUE_MAX; }

static gcut_status bad_cost(gcut_mrf *m, size_t k, double v)
{
    if (v - v == 0.0) /* finite: too large */
        return gcut__fail(m->err, GCUT_EOVERFLOW,
                          "gcut_mrf_set_data_costs: cost %g of site %lu, label %d exceeds "
                          "GCUT_MRF_VALUE_MAX (1e100) in magnitude",
                          v, (unsigned long)(k / (size_t)m->L), (int)(k % (size_t)m->L));
    return gcut__fail(m->err, GCUT_EINVAL,
                      "gcut_mrf_set_data_costs: cost of site %lu, label %d is not finite "
                      "(use a large finite value for a forbidden label)",
                      (unsigned long)(k / (size_t)m->L), (int)(k % (size_t)m->L));
}

/* A neighbour weight: finite, >= 0 and at most GCUT_MRF_VALUE_MAX. */
static gcut_status bad_weight(gcut_mrf *m, const char *who, double w, const char *where)
{
    if (w >= 0 && w - w == 0.0)
        return gcut__fail(m->err, GCUT_EOVERFLOW, "%s: %s is %g (above GCUT_MRF_VALUE_MAX, 1e100)",
                          who, where, w);
    return gcut__fail(m->err, GCUT_EINVAL, "%s: %s is %g (must be finite and >= 0)", who, where, w);
}

gcut_status gcut_mrf_set_data_costs(gcut_mrf *m, const double *d, size_t n)
{
    size_t k, want;
    gcut_status st;
    if (m == NULL)
        return GCUT_EINVAL;
    if (m->running)
        return refuse_running(m, "gcut_mrf_set_data_costs");
    want = (size_t)m->n * (size_t)m->L;
    if (d == NULL || n != want)
        return gcut__fail(m->err, GCUT_EINVAL,
                          "gcut_mrf_set_data_costs: need %lu costs (sites x labels), got %lu",
                          (unsigned long)want, (unsigned long)n);
    for (k = 0; k < n; k++)
        if (!in_range(d[k]))
            return bad_cost(m, k, d[k]);
    if ((st = ensure_D(m)) != GCUT_OK)
        return st;
    memcpy(m->D, d, n * sizeof(double));
    m->have_data = 1;
    return GCUT_OK;
}

gcut_status gcut_mrf_set_data_costs_f(gcut_mrf *m, const float *d, size_t n)
{
    size_t k, want;
    gcut_status st;
    if (m == NULL)
        return GCUT_EINVAL;
    if (m->running)
        return refuse_running(m, "gcut_mrf_set_data_costs_f");
    want = (size_t)m->n * (size_t)m->L;
    if (d == NULL || n != want)
        return gcut__fail(m->err, GCUT_EINVAL,
                          "gcut_mrf_set_data_costs_f: need %lu costs (sites x labels), got %lu",
                          (unsigned long)want, (unsigned long)n);
    for (k = 0; k < n; k++) {
        double v = d[k];
        if (!(v - v == 0.0)) /* a float is below GCUT_MRF_VALUE_MAX */
            return bad_cost(m, k, v);
    }
    if ((st = ensure_D(m)) != GCUT_OK)
        return st;
    for (k = 0; k < n; k++)
        m->D[k] = d[k];
    m->have_data = 1;
    return GCUT_OK;
}

/* ---- smoothness ------------------------------------------------------------ */

gcut_status gcut_mrf_set_smooth(gcut_mrf *m, int kind, double p0, double p1)
{
    if (m == NULL)
        return GCUT_EINVAL;
    if (m->running)
        return refuse_running(m, "gcut_mrf_set_smooth");
    if (kind != GCUT_V_POTTS && kind != GCUT_V_LINEAR && kind != GCUT_V_QUADRATIC)
        return gcut__fail(m->err, GCUT_EINVAL,
                          "gcut_mrf_set_smooth: kind %d is not GCUT_V_POTTS, GCUT_V_LINEAR or "
                          "GCUT_V_QUADRATIC (tables go through gcut_mrf_set_smooth_table)", kind);
    if (!(p0 - p0 == 0.0) || !(p1 - p1 == 0.0))
        return gcut__fail(m->err, GCUT_EINVAL, "gcut_mrf_set_smooth: parameters must be finite");
    if (p0 < 0)
        return gcut__fail(m->err, GCUT_EINVAL,
                          "gcut_mrf_set_smooth: scale p0 = %g must be >= 0", p0);
    if (p0 > GCUT_MRF_VALUE_MAX)
        return gcut__fail(m->err, GCUT_EOVERFLOW,
                          "gcut_mrf_set_smooth: scale p0 = %g exceeds GCUT_MRF_VALUE_MAX (1e100)", p0);
    m->vkind = kind;
    m->p0 = p0;
    m->p1 = p1;
    m->have_smooth = 1;
    return GCUT_OK;
}

gcut_status gcut_mrf_set_smooth_table(gcut_mrf *m, int kind, const double *v, size_t n)
{
    size_t want, k;
    double *t;
    if (m == NULL)
        return GCUT_EINVAL;
    if (m->running)
        return refuse_running(m, "gcut_mrf_set_smooth_table");
    if (kind != GCUT_V_TABLE && kind != GCUT_V_CONVEX)
        return gcut__fail(m->err, GCUT_EINVAL,
                          "gcut_mrf_set_smooth_table: kind %d is not GCUT_V_TABLE or GCUT_V_CONVEX",
                          kind);
    if (kind == GCUT_V_TABLE) {
        if (gcut__mul_size((size_t)m->L, (size_t)m->L, &want) != 0)
            return gcut__fail(m->err, GCUT_EOVERFLOW, "gcut_mrf_set_smooth_table: L*L overflows");
    } else {
        want = (size_t)m->L;
    }
    if (v == NULL || n != want)
        return gcut__fail(m->err, GCUT_EINVAL,
                          "gcut_mrf_set_smooth_table: need %lu values (%s), got %lu",
                          (unsigned long)want, kind == GCUT_V_TABLE ? "L*L" : "L", (unsigned long)n);
    for (k = 0; k < n; k++) {
        if (!(v[k] - v[k] == 0.0))
            return gcut__fail(m->err, GCUT_EINVAL,
                              "gcut_mrf_set_smooth_table: value %lu is not finite", (unsigned long)k);
        if (!in_range(v[k]))
            return gcut__fail(m->err, GCUT_EOVERFLOW,
                              "gcut_mrf_set_smooth_table: value %lu = %g exceeds GCUT_MRF_VALUE_MAX "
                              "(1e100) in magnitude", (unsigned long)k, v[k]);
    }
    t = (double *)gcut__alloc(&m->mem, n * sizeof(double));
    if (t == NULL)
        return gcut__fail(m->err, GCUT_ENOMEM, "gcut_mrf_set_smooth_table: out of memory");
    memcpy(t, v, n * sizeof(double));
    gcut__free(&m->mem, m->V, m->V_len * sizeof(double));
    m->V = t;
    m->V_len = n;
    m->vkind = kind;
    m->have_smooth = 1;
    return GCUT_OK;
}

double gcut__mrf_V(const gcut_mrf *m, int a, int b)
{
    int d = a > b ? a - b : b - a;
    double x;
    switch (m->vkind) {
    case GCUT_V_POTTS:
        return a == b ? 0.0 : m->p0;
    case GCUT_V_LINEAR:
        x = (double)d;
        if (m->p1 >= 0 && x > m->p1)
            x = m->p1;
        return x * m->p0;
    case GCUT_V_QUADRATIC:
        x = (double)d * (double)d;
        if (m->p1 >= 0 && x > m->p1)
            x = m->p1;
        return x * m->p0;
    case GCUT_V_TABLE:
        return m->V[(size_t)a * (size_t)m->L + (size_t)b];
    default: /* GCUT_V_CONVEX */
        return m->V[d];
    }
}

/* ---- neighbourhoods -------------------------------------------------------- */

/* Make room for `extra` more pairs.  Fresh blocks are allocated and filled before
 * the old ones are freed, so a failure leaves the handle as it was. */
static gcut_status grow_edges(gcut_mrf *m, size_t extra, const char *who)
{
    size_t need = m->m + extra, cap, b1, b2;
    gcut_index *n1, *n2;
    double *nw;
    if (need < m->m)
        return gcut__fail(m->err, GCUT_EOVERFLOW, "%s: too many pairs", who);
    if (need <= m->m_cap)
        return GCUT_OK;
    cap = m->m_cap + m->m_cap / 2;
    if (cap < need)
        cap = need;
    if (gcut__mul_size(cap, sizeof(double), &b1) != 0 ||
        gcut__mul_size(cap, sizeof(gcut_index), &b2) != 0)
        return gcut__fail(m->err, GCUT_EOVERFLOW, "%s: too many pairs", who);
    n1 = (gcut_index *)gcut__alloc(&m->mem, b2);
    n2 = (gcut_index *)gcut__alloc(&m->mem, b2);
    nw = (double *)gcut__alloc(&m->mem, b1);
    if (n1 == NULL || n2 == NULL || nw == NULL) {
        gcut__free(&m->mem, n1, b2);
        gcut__free(&m->mem, n2, b2);
        gcut__free(&m->mem, nw, b1);
        return gcut__fail(m->err, GCUT_ENOMEM, "%s: out of memory (%lu pairs)", who,
                          (unsigned long)need);
    }
    if (m->m > 0) {
        memcpy(n1, m->e1, m->m * sizeof(gcut_index));
        memcpy(n2, m->e2, m->m * sizeof(gcut_index));
        memcpy(nw, m->ew, m->m * sizeof(double));
    }
    gcut__free(&m->mem, m->e1, m->m_cap * sizeof(gcut_index));
    gcut__free(&m->mem, m->e2, m->m_cap * sizeof(gcut_index));
    gcut__free(&m->mem, m->ew, m->m_cap * sizeof(double));
    m->e1 = n1;
    m->e2 = n2;
    m->ew = nw;
    m->m_cap = cap;
    return GCUT_OK;
}

gcut_status gcut_mrf_add_neighbors(gcut_mrf *m, size_t n, const gcut_index *s1,
                                   const gcut_index *s2, const double *w)
{
    size_t k, at;
    gcut_status st;
    if (m == NULL)
        return GCUT_EINVAL;
    if (m->running)
        return refuse_running(m, "gcut_mrf_add_neighbors");
    if (n == 0)
        return GCUT_OK;
    if (s1 == NULL || s2 == NULL)
        return gcut__fail(m->err, GCUT_EINVAL, "gcut_mrf_add_neighbors: NULL site array");
    for (k = 0; k < n; k++) {
        if (s1[k] < 0 || s1[k] >= m->n || s2[k] < 0 || s2[k] >= m->n)
            return gcut__fail(m->err, GCUT_ERANGE,
                              "gcut_mrf_add_neighbors: pair %lu (%ld, %ld) has a site outside 0..%ld",
                              (unsigned long)k, (long)s1[k], (long)s2[k], (long)m->n - 1);
        if (s1[k] == s2[k])
            return gcut__fail(m->err, GCUT_EINVAL,
                              "gcut_mrf_add_neighbors: pair %lu joins site %ld to itself",
                              (unsigned long)k, (long)s1[k]);
        if (w != NULL && !(w[k] >= 0 && w[k] <= GCUT_MRF_VALUE_MAX)) {
            char where[48];
            gcut__format(where, sizeof where, "weight %lu", (unsigned long)k);
            return bad_weight(m, "gcut_mrf_add_neighbors", w[k], where);
        }
    }
    if ((st = grow_edges(m, n, "gcut_mrf_add_neighbors")) != GCUT_OK)
        return st;
    at = m->m;
    for (k = 0; k < n; k++) {
        double wk = w == NULL ? 1.0 : w[k];
        if (wk == 0)
            continue;
        m->e1[at] = s1[k];
        m->e2[at] = s2[k];
        m->ew[at] = wk;
        at++;
    }
    m->m = at;
    return GCUT_OK;
}

int gcut_grid_offsets(int connectivity, int *offsets)
{
    static const int o4[] = {1, 0, 0, 0, 1, 0};
    static const int o8[] = {1, 0, 0, 0, 1, 0, 1, 1, 0, -1, 1, 0};
    static const int o26[] = {1, 0, 0, 0, 1, 0, 0, 0, 1,               /* 6  */
                              1, 1, 0, -1, 1, 0, 1, 0, 1, -1, 0, 1,
                              0, 1, 1, 0, -1, 1,                       /* 18 */
                              1, 1, 1, -1, 1, 1, 1, -1, 1, -1, -1, 1}; /* 26 */
    const int *src;
    int cnt, k;
    switch (connectivity) {
    case 4: src = o4; cnt = 2; break;
    case 8: src = o8; cnt = 4; break;
    case 6: src = o26; cnt = 3; break;
    case 18: src = o26; cnt = 9; break;
    case 26: src = o26; cnt = 13; break;
    default: return -1;
    }
    if (offsets != NULL)
        for (k = 0; k < 3 * cnt; k++)
            offsets[k] = src[k];
    return cnt;
}

gcut_status gcut_mrf_set_grid(gcut_mrf *m, const gcut_index dims[3], int connectivity,
                              const double *weights, size_t n_weights)
{
    int off[39], no, k;
    size_t total, cnt, want, at, p;
    gcut_index x, y, z, W, H, Z;
    gcut_status st;
    if (m == NULL)
        return GCUT_EINVAL;
    if (m->running)
        return refuse_running(m, "gcut_mrf_set_grid");
    if (dims == NULL)
        return gcut__fail(m->err, GCUT_EINVAL, "gcut_mrf_set_grid: NULL dims");
    W = dims[0];
    H = dims[1];
    Z = dims[2];
    if (W < 1 || H < 1 || Z < 1 ||
        (double)W * (double)H * (double)Z != (double)m->n)
        return gcut__fail(m->err, GCUT_EINVAL,
                          "gcut_mrf_set_grid: dims %ld x %ld x %ld do not match %ld sites",
                          (long)W, (long)H, (long)Z, (long)m->n);
    no = gcut_grid_offsets(connectivity, off);
    if (no < 0)
        return gcut__fail(m->err, GCUT_EINVAL,
                          "gcut_mrf_set_grid: connectivity %d is not 4, 8 (2-D) or 6, 18, 26 (3-D)",
                          connectivity);
    if ((connectivity == 4 || connectivity == 8) && Z != 1)
        return gcut__fail(m->err, GCUT_EINVAL,
                          "gcut_mrf_set_grid: connectivity %d needs dims[2] == 1", connectivity);
    total = (size_t)m->n;
    if (gcut__mul_size(total, (size_t)no, &want) != 0)
        return gcut__fail(m->err, GCUT_EOVERFLOW, "gcut_mrf_set_grid: too many pairs");
    if (weights != NULL) {
        if (n_weights != want)
            return gcut__fail(m->err, GCUT_EINVAL,
                              "gcut_mrf_set_grid: need %lu weights (%d offsets x %lu sites), got %lu",
                              (unsigned long)want, no, (unsigned long)total,
                              (unsigned long)n_weights);
        for (p = 0; p < want; p++)
            if (!(weights[p] >= 0 && weights[p] <= GCUT_MRF_VALUE_MAX)) {
                char where[80];
                gcut__format(where, sizeof where, "weight %lu (offset %d, site %lu)",
                             (unsigned long)p, (int)(p / total), (unsigned long)(p % total));
                return bad_weight(m, "gcut_mrf_set_grid", weights[p], where);
            }
    }
    /* count the pairs inside the grid */
    cnt = 0;
    for (k = 0; k < no; k++) {
        gcut_index dx = off[3 * k], dy = off[3 * k + 1], dz = off[3 * k + 2];
        size_t nx = (size_t)(W - (dx < 0 ? -dx : dx));
        size_t ny = (size_t)(H - (dy < 0 ? -dy : dy));
        size_t nz = (size_t)(Z - dz);
        if (W - (dx < 0 ? -dx : dx) <= 0 || H - (dy < 0 ? -dy : dy) <= 0 || Z - dz <= 0)
            continue;
        cnt += nx * ny * nz;
    }
    {
        /* per-offset weights for the grid fast path: gw[k*n + p], 0 outside */
        double *gw = NULL;
        if (weights != NULL) {
            size_t b;
            if (gcut__mul_size(want, sizeof(double), &b) != 0)
                return gcut__fail(m->err, GCUT_EOVERFLOW, "gcut_mrf_set_grid: too many weights");
            gw = (double *)gcut__alloc(&m->mem, b);
            if (gw == NULL)
                return gcut__fail(m->err, GCUT_ENOMEM, "gcut_mrf_set_grid: out of memory");
            memcpy(gw, weights, b);
        }
        if (cnt > m->m_cap) {
            size_t keep = m->m;
            m->m = 0;
            st = grow_edges(m, cnt, "gcut_mrf_set_grid");
            if (st != GCUT_OK) {
                m->m = keep;
                gcut__free(&m->mem, gw, want * sizeof(double));
                return st;
            }
        }
        gcut__free(&m->mem, m->gw, m->gw_len * sizeof(double));
        m->gw = gw;
        m->gw_len = gw == NULL ? 0 : want;
        gcut__gridflow_free(m);
    }
    /* Site-major order: all forward pairs of site p together, which keeps the
     * move graphs' edges in node order (good locality for the max-flow). */
    at = 0;
    p = 0;
    for (z = 0; z < Z; z++)
        for (y = 0; y < H; y++)
            for (x = 0; x < W; x++, p++)
                for (k = 0; k < no; k++) {
                    gcut_index dx = off[3 * k], dy = off[3 * k + 1], dz = off[3 * k + 2];
                    gcut_index qx = x + dx, qy = y + dy, qz = z + dz;
                    double w;
                    if (qx < 0 || qx >= W || qy < 0 || qy >= H || qz >= Z)
                        continue;
                    w = weights == NULL ? 1.0 : weights[(size_t)k * total + p];
                    if (w == 0)
                        continue;
                    m->e1[at] = (gcut_index)p;
                    m->e2[at] = (gcut_index)((size_t)((qz * H + qy) * W + qx));
                    m->ew[at] = w;
                    at++;
                }
    m->m = at;
    m->grid_m = at;
    m->grid = 1;
    m->dims[0] = W;
    m->dims[1] = H;
    m->dims[2] = Z;
    m->conn = connectivity;
    return GCUT_OK;
}

/* ---- labels, energy, stats ---------------------------------------------------- */

gcut_status gcut_mrf_set_labels(gcut_mrf *m, const int *labels, size_t n)
{
    size_t k;
    if (m == NULL)
        return GCUT_EINVAL;
    if (m->running)
        return refuse_running(m, "gcut_mrf_set_labels");
    if (labels == NULL || n != (size_t)m->n)
        return gcut__fail(m->err, GCUT_EINVAL, "gcut_mrf_set_labels: need %lu labels, got %lu",
                          (unsigned long)m->n, (unsigned long)n);
    for (k = 0; k < n; k++)
        if (labels[k] < 0 || labels[k] >= m->L)
            return gcut__fail(m->err, GCUT_ERANGE,
                              "gcut_mrf_set_labels: label %d of site %lu is outside 0..%d",
                              labels[k], (unsigned long)k, m->L - 1);
    memcpy(m->f, labels, n * sizeof(int));
    return GCUT_OK;
}

gcut_status gcut_mrf_get_labels(const gcut_mrf *m, int *labels, size_t n)
{
    if (m == NULL)
        return GCUT_EINVAL;
    if (labels == NULL || n != (size_t)m->n) /* only the message is written */
        return gcut__fail(((gcut_mrf *)m)->err, GCUT_EINVAL,
                          "gcut_mrf_get_labels: need %lu labels, got %lu%s", (unsigned long)m->n,
                          (unsigned long)n, labels == NULL ? " (NULL array)" : "");
    memcpy(labels, m->f, n * sizeof(int));
    return GCUT_OK;
}

gcut_status gcut_mrf_set_progress(gcut_mrf *m, gcut_progress_fn fn, void *ud)
{
    if (m == NULL)
        return GCUT_EINVAL;
    if (m->running)
        return refuse_running(m, "gcut_mrf_set_progress");
    m->cb = fn;
    m->cb_ud = ud;
    return GCUT_OK;
}

double gcut__mrf_energy_of(const gcut_mrf *m, const int *f)
{
    double e = 0;
    size_t p, k;
    const size_t L = (size_t)m->L;
    if (m->have_data)
        for (p = 0; p < (size_t)m->n; p++)
            e += m->D[p * L + (size_t)f[p]];
    if (m->have_smooth) {
        if (m->vkind == GCUT_V_POTTS) {
            double s = 0;
            for (k = 0; k < m->m; k++)
                if (f[m->e1[k]] != f[m->e2[k]])
                    s += m->ew[k];
            e += s * m->p0;
        } else {
            for (k = 0; k < m->m; k++)
                e += m->ew[k] * gcut__mrf_V(m, f[m->e1[k]], f[m->e2[k]]);
        }
    }
    return e;
}

gcut_status gcut_mrf_energy(const gcut_mrf *m, double *energy)
{
    if (m == NULL)
        return GCUT_EINVAL;
    if (energy == NULL)
        return gcut__fail(((gcut_mrf *)m)->err, GCUT_EINVAL, "gcut_mrf_energy: NULL energy");
    *energy = gcut__mrf_energy_of(m, m->f);
    return GCUT_OK;
}

gcut_status gcut_mrf_stat(const gcut_mrf *m, int stat, double *value)
{
    if (m == NULL)
        return GCUT_EINVAL;
    if (value == NULL)
        return gcut__fail(((gcut_mrf *)m)->err, GCUT_EINVAL, "gcut_mrf_stat: NULL value");
    switch (stat) {
    case GCUT_STAT_CYCLES: *value = m->st_cycles; break;
    case GCUT_STAT_MOVES: *value = m->st_moves; break;
    case GCUT_STAT_TRUNCATED: *value = m->st_trunc; break;
    case GCUT_STAT_MAXFLOW_SECONDS: *value = m->st_mfsec; break;
    case GCUT_STAT_ENERGY: *value = m->st_energy; break;
    case GCUT_STAT_SKIPPED: *value = m->st_skipped; break;
    case GCUT_STAT_FOLDS: *value = m->st_folds; break;
    case GCUT_STAT_SECONDS: *value = m->st_seconds; break;
    default:
        return gcut__fail(((gcut_mrf *)m)->err, GCUT_EINVAL, "gcut_mrf_stat: unknown statistic %d",
                          stat);
    }
    return GCUT_OK;
}

/* ---- condition checks ---------------------------------------------------------- */

/* Rounding allowed when comparing the sums a and b of two V values each: none
 * when both are integers below 2^52 in magnitude (their sums are then exact, so
 * an integer table that breaks the condition by 1 breaks it), else relative. */
static double tol_of(double a, double b)
{
    double s = fabs(a) + fabs(b);
    if (a == floor(a) && b == floor(b) && fabs(a) < GCUT_EXACT_LIMIT / 2 &&
        fabs(b) < GCUT_EXACT_LIMIT / 2)
        return 0.0;
    return 1e-12 * (s > 1 ? s : 1);
}

static gcut_status not_metric(gcut_mrf *m, int a, int b, int c, double lhs, double rhs)
{
    if (gcut__mrf_V(m, a, a) == 0)
        return gcut__fail(m->err, GCUT_ENOTREGULAR,
                          "smooth costs must be a metric for expansion: "
                          "V(%d,%d)=%g > V(%d,%d)+V(%d,%d)=%g (use swap, or "
                          "GCUT_MRF_FALLBACK = GCUT_FALLBACK_TRUNCATE)",
                          b, c, lhs, b, a, a, c, rhs);
    return gcut__fail(m->err, GCUT_ENOTREGULAR,
                      "smooth costs must be a metric for expansion: "
                      "V(%d,%d)+V(%d,%d)=%g > V(%d,%d)+V(%d,%d)=%g (use swap, or "
                      "GCUT_MRF_FALLBACK = GCUT_FALLBACK_TRUNCATE)",
                      b, c, a, a, lhs, b, a, a, c, rhs);
}

/* V(a,b) depends only on a - b (a table can be so too: checked in O(L^2)). */
static int difference_only(const gcut_mrf *m)
{
    int a, b, L = m->L;
    if (m->vkind == GCUT_V_QUADRATIC || m->vkind == GCUT_V_CONVEX)
        return 1;
    for (a = 1; a < L; a++)
        for (b = 1; b < L; b++)
            if (gcut__mrf_V(m, a, b) != gcut__mrf_V(m, a - 1, b - 1))
                return 0;
    return 1;
}

/* Every expansion move regular: V(b,c) + V(a,a) <= V(b,a) + V(a,c)  (BVZ 2001).
 * In general O(L^3).  When V(a,b) = h(a - b) it reads, with x = b - a and
 * y = a - c, h(x + y) + h(0) <= h(x) + h(y) over the (x, y) some label triple
 * realises: O(L^2) (L = 2000 took 29 s with the triple loop). */
gcut_status gcut__mrf_check_metric(gcut_mrf *m)
{
    int a, b, c, L = m->L;
    if (m->vkind == GCUT_V_POTTS)
        return GCUT_OK; /* p0 >= 0 */
    if (m->vkind == GCUT_V_LINEAR)
        return GCUT_OK; /* min(|a-b|, T) * p0 is a metric for p0 >= 0 (T < 0: none) */
    if (difference_only(m)) {
        int x, y;
        for (x = -(L - 1); x <= L - 1; x++)
            for (y = -(L - 1); y <= L - 1; y++) {
                /* a with a, a + x, a - y all in 0..L-1 */
                int lo = 0, hi = L - 1;
                double lhs, rhs;
                if (-x > lo) lo = -x;
                if (y > lo) lo = y;
                if (L - 1 - x < hi) hi = L - 1 - x;
                if (L - 1 + y < hi) hi = L - 1 + y;
                if (lo > hi)
                    continue;
                a = lo; b = a + x; c = a - y;
                lhs = gcut__mrf_V(m, b, c) + gcut__mrf_V(m, a, a);
                rhs = gcut__mrf_V(m, b, a) + gcut__mrf_V(m, a, c);
                if (lhs > rhs + tol_of(lhs, rhs))
                    return not_metric(m, a, b, c, lhs, rhs);
            }
        return GCUT_OK;
    }
    for (a = 0; a < L; a++) {
        double vaa = gcut__mrf_V(m, a, a);
        for (b = 0; b < L; b++) {
            double vba = gcut__mrf_V(m, b, a);
            for (c = 0; c < L; c++) {
                double lhs = gcut__mrf_V(m, b, c) + vaa;
                double rhs = vba + gcut__mrf_V(m, a, c);
                if (lhs > rhs + tol_of(lhs, rhs))
                    return not_metric(m, a, b, c, lhs, rhs);
            }
        }
    }
    return GCUT_OK;
}

/* Every swap move regular: V(a,a) + V(b,b) <= V(a,b) + V(b,a). */
gcut_status gcut__mrf_check_semimetric(gcut_mrf *m)
{
    int a, b, L = m->L;
    if (m->vkind == GCUT_V_POTTS || m->vkind == GCUT_V_LINEAR || m->vkind == GCUT_V_QUADRATIC ||
        m->vkind == GCUT_V_CONVEX) {
        /* V(a,a) = 0 <= 2 V(a,b) needs only V >= 0 off the diagonal; for the
         * difference kinds check the table generally (CONVEX may be negative). */
        if (m->vkind != GCUT_V_CONVEX)
            return GCUT_OK;
    }
    for (a = 0; a < L; a++)
        for (b = a + 1; b < L; b++) {
            double lhs = gcut__mrf_V(m, a, a) + gcut__mrf_V(m, b, b);
            double rhs = gcut__mrf_V(m, a, b) + gcut__mrf_V(m, b, a);
            if (lhs > rhs + tol_of(lhs, rhs))
                return gcut__fail(m->err, GCUT_ENOTREGULAR,
                                  "smooth costs must be a semimetric for swap: "
                                  "V(%d,%d)+V(%d,%d)=%g > V(%d,%d)+V(%d,%d)=%g (or set "
                                  "GCUT_MRF_FALLBACK = GCUT_FALLBACK_TRUNCATE)",
                                  a, a, b, b, lhs, a, b, b, a, rhs);
        }
    return GCUT_OK;
}

/* Exact layered graph: V(a,b) + V(a+1,b+1) <= V(a+1,b) + V(a,b+1). */
gcut_status gcut__mrf_check_convex(gcut_mrf *m)
{
    int a, b, L = m->L;
    for (a = 0; a + 1 < L; a++)
        for (b = 0; b + 1 < L; b++) {
            double lhs = gcut__mrf_V(m, a, b) + gcut__mrf_V(m, a + 1, b + 1);
            double rhs = gcut__mrf_V(m, a + 1, b) + gcut__mrf_V(m, a, b + 1);
            if (lhs > rhs + tol_of(lhs, rhs))
                return gcut__fail(m->err, GCUT_ENOTREGULAR,
                                  "smooth costs must be convex in (a-b) for the exact optimizer: "
                                  "V(%d,%d)+V(%d,%d)=%g > V(%d,%d)+V(%d,%d)=%g (use expansion "
                                  "or swap)", a, b, a + 1, b + 1, lhs, a + 1, b, a, b + 1, rhs);
        }
    return GCUT_OK;
}

/* ---- the driver -------------------------------------------------------------- */

gcut_status gcut_mrf_optimize(gcut_mrf *m, int optimizer, double *energy)
{
    gcut_status st;
    double t0;
    if (m == NULL)
        return GCUT_EINVAL;
    if (m->running)
        return refuse_running(m, "gcut_mrf_optimize");
    if (optimizer != GCUT_OPT_EXPANSION && optimizer != GCUT_OPT_SWAP &&
        optimizer != GCUT_OPT_EXACT)
        return gcut__fail(m->err, GCUT_EINVAL,
                          "gcut_mrf_optimize: unknown optimizer %d (GCUT_OPT_EXPANSION, "
                          "GCUT_OPT_SWAP or GCUT_OPT_EXACT)", optimizer);
    if (!m->have_data)
        return gcut__fail(m->err, GCUT_EMISUSE,
                          "gcut_mrf_optimize: no data costs (call gcut_mrf_set_data_costs first)");
    if (!m->have_smooth)
        return gcut__fail(m->err, GCUT_EMISUSE,
                          "gcut_mrf_optimize: no smoothness (call gcut_mrf_set_smooth first)");
    /* the condition check first: a refused run changes nothing (not the statistics
       of the last run either) */
    if (optimizer == GCUT_OPT_EXACT)
        st = gcut__mrf_check_convex(m);
    else if (m->fallback != GCUT_FALLBACK_NONE)
        st = GCUT_OK;
    else if (optimizer == GCUT_OPT_EXPANSION)
        st = gcut__mrf_check_metric(m);
    else
        st = gcut__mrf_check_semimetric(m);
    if (st != GCUT_OK)
        return st;
    m->st_cycles = m->st_moves = m->st_trunc = m->st_mfsec = 0;
    m->st_skipped = m->st_folds = m->st_seconds = 0;
    t0 = gcut__seconds();
    m->running = 1;
    if (optimizer == GCUT_OPT_EXACT)
        st = gcut__mrf_exact(m);
    else
        st = gcut__mrf_moves(m, optimizer == GCUT_OPT_SWAP);
    m->running = 0;
    m->st_energy = gcut__mrf_energy_of(m, m->f);
    m->st_seconds = gcut__seconds() - t0;
    if (energy != NULL)
        *energy = m->st_energy;
    if (st == GCUT_OK)
        m->err[0] = '\0';
    return st;
}
