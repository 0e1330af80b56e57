/*
 * mrf_move.c -- alpha-expansion and alpha-beta swap (Boykov, Veksler, Zabih,
 * PAMI 2001; thesis sec. 2.4 and 3.3.2).
 *
 * Each move is a binary energy over the sites that may change: a site p gets a
 * binary variable x_p; expansion: x_p = 0 keeps f_p, 1 takes alpha (sites already
 * labelled alpha are fixed and get no node); swap: sites labelled alpha or beta,
 * x_p = 0 -> alpha, 1 -> beta.  A pair term with table E00, E01, E10, E11 is
 * written (thesis sec. 3.7, F2 without auxiliary nodes) as
 *     E00 + a x_p + b x_q + (C/2) [x_p=0, x_q=1] + (C/2) [x_p=1, x_q=0],
 *     C = E01 + E10 - E00 - E11 >= 0 (regularity), a = E10 - E00 - C/2,
 *     b = E01 - E00 - C/2,
 * i.e. one graph edge of capacity C/2 in both directions; the unary parts are
 * summed per node and become one t-link per node.  x = 1 is the sink side.
 * The graph is built with the bulk calls of gcut_graph from arrays filled in
 * one pass over the pairs, and its memory is kept between moves.
 *
 * Speed-ups that keep the result of the plain algorithm: sites labelled alpha get
 * no node; a move is skipped when the labeling has not changed since the same
 * move last ended (failed, or succeeded: then its result is optimal for that
 * move), which removes most of the final confirmation cycle.
 */
#include <string.h>
#include <math.h>
#include "gcut_internal.h"
#include "mrf_internal.h"

gcut_status gcut__mrf_graph(gcut_mrf *m, gcut_index node_hint, gcut_index edge_hint)
{
    gcut_status st;
    if (m->g == NULL) {
        st = gcut_graph_create(&m->g, node_hint, edge_hint, m->has_user_a ? &m->user_a : NULL);
        if (st != GCUT_OK) {
            m->g = NULL;
            return gcut__fail(m->err, st, "cannot create the move graph: %s", gcut_strerror(st));
        }
    } else {
        gcut_graph_reset(m->g);
    }
    return GCUT_OK;
}

/* xorshift32 on unsigned long (C89 has no fixed 32-bit type). */
static unsigned long rng_next(unsigned long *s)
{
    unsigned long x = *s & 0xffffffffUL;
    x ^= (x << 13) & 0xffffffffUL;
    x ^= x >> 17;
    x ^= (x << 5) & 0xffffffffUL;
    *s = x;
    return x;
}

static void shuffle(int *v, int n, unsigned long *s)
{
    int i;
    for (i = n - 1; i > 0; i--) {
        int j = (int)(rng_next(s) % (unsigned long)(i + 1));
        int t = v[i];
        v[i] = v[j];
        v[j] = t;
    }
}

typedef struct ws {
    gcut_index *node_of; /* n: node of a site, -1 if fixed */
    gcut_index *site_of; /* n: site of a node */
    gcut_index *iota;    /* n: 0..n-1 */
    double *t0, *t1;     /* n: unary cost of x=0 / x=1 per node (then t-links) */
    int *oldf;           /* n: label before the move, per node (for undo) */
    unsigned char *seg;  /* n */
    gcut_index *ei, *ej; /* m: pair edges */
    double *ec, *er;     /* m */
    size_t ne;
    double cst;
    double trunc; /* terms truncated in this move */
    size_t *adj_start; /* swap: n+1 */
    size_t *adj;       /* swap: 2m pair ids */
    unsigned long *stamp; /* per move key: version+1 at which it last ended */
    size_t n_stamp;
    int *order;
} ws;

static void *wsalloc(gcut_mrf *m, size_t n, size_t sz, int *bad)
{
    size_t b;
    void *p;
    if (n == 0)
        n = 1;
    if (gcut__mul_size(n, sz, &b) != 0) {
        *bad = 1;
        return NULL;
    }
    p = gcut__alloc(&m->mem, b);
    if (p == NULL)
        *bad = 1;
    return p;
}

static void ws_free(gcut_mrf *m, ws *w)
{
    size_t n = (size_t)m->n, mm = m->m ? m->m : 1;
    gcut__free(&m->mem, w->node_of, n * sizeof(gcut_index));
    gcut__free(&m->mem, w->site_of, n * sizeof(gcut_index));
    gcut__free(&m->mem, w->iota, n * sizeof(gcut_index));
    gcut__free(&m->mem, w->t0, n * sizeof(double));
    gcut__free(&m->mem, w->t1, n * sizeof(double));
    gcut__free(&m->mem, w->oldf, n * sizeof(int));
    gcut__free(&m->mem, w->seg, n);
    gcut__free(&m->mem, w->ei, mm * sizeof(gcut_index));
    gcut__free(&m->mem, w->ej, mm * sizeof(gcut_index));
    gcut__free(&m->mem, w->ec, mm * sizeof(double));
    gcut__free(&m->mem, w->er, mm * sizeof(double));
    gcut__free(&m->mem, w->adj_start, (n + 1) * sizeof(size_t));
    gcut__free(&m->mem, w->adj, 2 * mm * sizeof(size_t));
    gcut__free(&m->mem, w->stamp, (w->n_stamp ? w->n_stamp : 1) * sizeof(unsigned long));
    gcut__free(&m->mem, w->order, (size_t)m->L * sizeof(int));
}

static gcut_status ws_init(gcut_mrf *m, ws *w, int swap)
{
    size_t n = (size_t)m->n, mm = m->m ? m->m : 1, k;
    int bad = 0;
    memset(w, 0, sizeof(*w));
    w->n_stamp = (size_t)m->L;
    if (swap)
        w->n_stamp = (size_t)m->L <= 4096 ? (size_t)m->L * (size_t)m->L : 0;
    w->node_of = (gcut_index *)wsalloc(m, n, sizeof(gcut_index), &bad);
    w->site_of = (gcut_index *)wsalloc(m, n, sizeof(gcut_index), &bad);
    w->iota = (gcut_index *)wsalloc(m, n, sizeof(gcut_index), &bad);
    w->t0 = (double *)wsalloc(m, n, sizeof(double), &bad);
    w->t1 = (double *)wsalloc(m, n, sizeof(double), &bad);
    w->oldf = (int *)wsalloc(m, n, sizeof(int), &bad);
    w->seg = (unsigned char *)wsalloc(m, n, 1, &bad);
    w->ei = (gcut_index *)wsalloc(m, mm, sizeof(gcut_index), &bad);
    w->ej = (gcut_index *)wsalloc(m, mm, sizeof(gcut_index), &bad);
    w->ec = (double *)wsalloc(m, mm, sizeof(double), &bad);
    w->er = (double *)wsalloc(m, mm, sizeof(double), &bad);
    if (swap) {
        w->adj_start = (size_t *)wsalloc(m, n + 1, sizeof(size_t), &bad);
        w->adj = (size_t *)wsalloc(m, 2 * mm, sizeof(size_t), &bad);
    }
    w->stamp = (unsigned long *)wsalloc(m, w->n_stamp ? w->n_stamp : 1, sizeof(unsigned long), &bad);
    w->order = (int *)wsalloc(m, (size_t)m->L, sizeof(int), &bad);
    if (bad) {
        ws_free(m, w);
        return gcut__fail(m->err, GCUT_ENOMEM, "gcut_mrf_optimize: out of memory for the move "
                          "workspace (%lu sites, %lu pairs)", (unsigned long)n,
                          (unsigned long)m->m);
    }
    for (k = 0; k < n; k++)
        w->iota[k] = (gcut_index)k;
    if (w->n_stamp)
        memset(w->stamp, 0, w->n_stamp * sizeof(unsigned long));
    if (swap) {
        /* CSR adjacency: pairs incident to each site */
        memset(w->adj_start, 0, (n + 1) * sizeof(size_t));
        for (k = 0; k < m->m; k++) {
            w->adj_start[m->e1[k] + 1]++;
            w->adj_start[m->e2[k] + 1]++;
        }
        for (k = 0; k < n; k++)
            w->adj_start[k + 1] += w->adj_start[k];
        for (k = 0; k < m->m; k++) {
            w->adj[w->adj_start[m->e1[k]]++] = k;
            w->adj[w->adj_start[m->e2[k]]++] = k;
        }
        for (k = n; k > 0; k--)
            w->adj_start[k] = w->adj_start[k - 1];
        w->adj_start[0] = 0;
    }
    return GCUT_OK;
}

/* Add the term (E00, E01, E10, E11) of nodes np, nq. */
static void add_pair(gcut_mrf *m, ws *w, gcut_index np, gcut_index nq, double e00, double e01,
                     double e10, double e11)
{
    double c = e01 + e10 - e00 - e11;
    if (c < 0) {
        /* Only reachable with GCUT_FALLBACK_TRUNCATE (the checks ran otherwise,
         * up to rounding).  Truncate as Rother et al. 2005: raise E01 so that the
         * term becomes regular with C = 0; the move's result is then verified on
         * the true energy before it is accepted. */
        if (c < -1e-12 * (fabs(e00) + fabs(e11) + 1))
            w->trunc += 1;
        e01 -= c;
        c = 0;
    }
    (void)m;
    w->cst += e00;
    w->t1[np] += e10 - e00 - 0.5 * c;
    w->t1[nq] += e01 - e00 - 0.5 * c;
    if (c > 0) {
        w->ei[w->ne] = np;
        w->ej[w->ne] = nq;
        w->ec[w->ne] = 0.5 * c;
        w->ne++;
    }
}

/* Build the graph from w (nodes 0..na-1) and solve; *e_new = constant + flow. */
static gcut_status solve(gcut_mrf *m, ws *w, gcut_index na, double *e_new)
{
    gcut_index k;
    gcut_status st;
    double flow = 0, t;
    gcut_graph *g;
    /* t-links: one per node, the smaller side moved into the constant */
    for (k = 0; k < na; k++) {
        double a0 = w->t0[k], a1 = w->t1[k];
        if (a1 > a0) {
            w->cst += a0;
            w->t1[k] = a1 - a0; /* cap_source: paid when on the sink side (x=1) */
            w->t0[k] = 0;
        } else {
            w->cst += a1;
            w->t0[k] = a0 - a1; /* cap_sink: paid when on the source side (x=0) */
            w->t1[k] = 0;
        }
    }
    if ((st = gcut__mrf_graph(m, na, (gcut_index)w->ne)) != GCUT_OK)
        return st;
    g = m->g;
    if ((st = gcut_graph_add_nodes(g, na, NULL)) != GCUT_OK ||
        (st = gcut_graph_add_tweights_bulk(g, (size_t)na, w->iota, w->t1, w->t0)) != GCUT_OK ||
        (w->ne > 0 &&
         (st = gcut__graph_set_edges(g, w->ne, w->ei, w->ej, w->ec, w->ec)) != GCUT_OK))
        return gcut__fail(m->err, st, "gcut_mrf_optimize: building the move graph failed: %s",
                          gcut_graph_errmsg(g));
    t = gcut__seconds();
    st = gcut_graph_maxflow(g, 0, &flow);
    m->st_mfsec += gcut__seconds() - t;
    if (st != GCUT_OK)
        return gcut__fail(m->err, st, "gcut_mrf_optimize: max-flow failed: %s",
                          gcut_graph_errmsg(g));
    if ((st = gcut_graph_get_segments(g, w->seg, (size_t)na)) != GCUT_OK)
        return gcut__fail(m->err, st, "gcut_mrf_optimize: reading the cut failed: %s",
                          gcut_graph_errmsg(g));
    *e_new = w->cst + flow;
    return GCUT_OK;
}

/* One alpha-expansion.  *accepted set when the labeling changed. */
static gcut_status expand(gcut_mrf *m, ws *w, int alpha, double *E, int *accepted)
{
    const size_t L = (size_t)m->L;
    const gcut_index n = m->n;
    const int potts = m->vkind == GCUT_V_POTTS;
    const double p0 = m->p0;
    int *f = m->f;
    gcut_index p, na = 0;
    size_t k;
    double e_new;
    gcut_status st;

    *accepted = 0;
    w->ne = 0;
    w->cst = 0;
    w->trunc = 0;
    if (m->grid && m->grid_solver && m->m == m->grid_m) {
        size_t s;
        m->st_trunc_move = 0;
        if ((st = gcut__mrf_grid_expand(m, alpha, w->t0, w->t1, E, accepted)) != GCUT_OK)
            return st;
        e_new = m->grid_e_new;
        m->st_trunc += m->st_trunc_move;
        if (m->st_trunc_move > 0) {
            size_t changed = gcut__mrf_grid_take(m, alpha, w->oldf, w->seg);
            if (changed == 0)
                return GCUT_OK;
            e_new = gcut__mrf_energy_of(m, f);
            if (e_new < *E - 1e-10 * (fabs(*E) > 1 ? fabs(*E) : 1)) {
                *E = e_new;
                *accepted = 1;
            } else {
                for (s = 0; s < (size_t)n; s++)
                    if (w->seg[s])
                        f[s] = w->oldf[s];
            }
            return GCUT_OK;
        }
        if (e_new < *E - 1e-10 * (fabs(*E) > 1 ? fabs(*E) : 1)) {
            size_t changed = gcut__mrf_grid_take(m, alpha, NULL, NULL);
            if (changed > 0) {
                *E = e_new;
                *accepted = 1;
            }
        }
        return GCUT_OK;
    }
    for (p = 0; p < n; p++) {
        const double *Dp = m->D + (size_t)p * L;
        if (f[p] == alpha) {
            w->node_of[p] = -1;
            w->cst += Dp[alpha];
        } else {
            w->node_of[p] = na;
            w->site_of[na] = p;
            w->t0[na] = Dp[f[p]];
            w->t1[na] = Dp[alpha];
            na++;
        }
    }
    if (na == 0)
        return GCUT_OK;
    if (potts) {
        for (k = 0; k < m->m; k++) {
            gcut_index np = w->node_of[m->e1[k]], nq = w->node_of[m->e2[k]];
            double v = m->ew[k] * p0;
            if (np >= 0 && nq >= 0) {
                if (f[m->e1[k]] == f[m->e2[k]]) {
                    /* E00 = 0, E01 = E10 = v, E11 = 0: edge v both ways */
                    if (v > 0) {
                        w->ei[w->ne] = np;
                        w->ej[w->ne] = nq;
                        w->ec[w->ne] = v;
                        w->ne++;
                    }
                } else {
                    /* E00 = E01 = E10 = v, E11 = 0: C = v */
                    w->cst += v;
                    w->t1[np] -= 0.5 * v;
                    w->t1[nq] -= 0.5 * v;
                    if (v > 0) {
                        w->ei[w->ne] = np;
                        w->ej[w->ne] = nq;
                        w->ec[w->ne] = 0.5 * v;
                        w->ne++;
                    }
                }
            } else if (np >= 0) {
                w->t0[np] += v; /* q is alpha: V(f_p, alpha) if kept, 0 if alpha */
            } else if (nq >= 0) {
                w->t0[nq] += v;
            }
        }
    } else {
        for (k = 0; k < m->m; k++) {
            gcut_index sp = m->e1[k], sq = m->e2[k];
            gcut_index np = w->node_of[sp], nq = w->node_of[sq];
            double wk = m->ew[k];
            int fp = f[sp], fq = f[sq];
            if (np >= 0 && nq >= 0) {
                add_pair(m, w, np, nq, wk * gcut__mrf_V(m, fp, fq), wk * gcut__mrf_V(m, fp, alpha),
                         wk * gcut__mrf_V(m, alpha, fq), wk * gcut__mrf_V(m, alpha, alpha));
            } else if (np >= 0) {
                w->t0[np] += wk * gcut__mrf_V(m, fp, alpha);
                w->t1[np] += wk * gcut__mrf_V(m, alpha, alpha);
            } else if (nq >= 0) {
                w->t0[nq] += wk * gcut__mrf_V(m, alpha, fq);
                w->t1[nq] += wk * gcut__mrf_V(m, alpha, alpha);
            } else {
                w->cst += wk * gcut__mrf_V(m, alpha, alpha);
            }
        }
    }
    if ((st = solve(m, w, na, &e_new)) != GCUT_OK)
        return st;
    m->st_trunc += w->trunc;
    if (w->trunc > 0) {
        /* truncated terms: the cut's value is not the energy; evaluate exactly */
        gcut_index i, changed = 0;
        for (i = 0; i < na; i++)
            if (w->seg[i] == GCUT_SINK) {
                w->oldf[i] = f[w->site_of[i]];
                f[w->site_of[i]] = alpha;
                changed++;
            }
        if (changed == 0)
            return GCUT_OK;
        e_new = gcut__mrf_energy_of(m, f);
        if (e_new < *E - 1e-10 * (fabs(*E) > 1 ? fabs(*E) : 1)) {
            *E = e_new;
            *accepted = 1;
        } else {
            for (i = 0; i < na; i++)
                if (w->seg[i] == GCUT_SINK)
                    f[w->site_of[i]] = w->oldf[i];
        }
        return GCUT_OK;
    }
    if (e_new < *E - 1e-10 * (fabs(*E) > 1 ? fabs(*E) : 1)) {
        gcut_index i, changed = 0;
        for (i = 0; i < na; i++)
            if (w->seg[i] == GCUT_SINK) {
                f[w->site_of[i]] = alpha;
                changed++;
            }
        if (changed > 0) {
            *E = e_new;
            *accepted = 1;
        }
    }
    return GCUT_OK;
}

/* Energy of the terms that involve an active site (swap): data of the active
 * sites and every pair with at least one active end, each once. */
static double local_energy(const gcut_mrf *m, const ws *w, gcut_index na)
{
    const size_t L = (size_t)m->L;
    const int *f = m->f;
    double e = 0;
    gcut_index i;
    for (i = 0; i < na; i++) {
        size_t a, sp = (size_t)w->site_of[i];
        e += m->D[sp * L + (size_t)f[sp]];
        for (a = w->adj_start[sp]; a < w->adj_start[sp + 1]; a++) {
            size_t k = w->adj[a];
            gcut_index s1 = m->e1[k], s2 = m->e2[k];
            if ((size_t)s1 == sp || w->node_of[s1] < 0)
                e += m->ew[k] * gcut__mrf_V(m, f[s1], f[s2]);
        }
    }
    return e;
}

/* One alpha-beta swap (alpha != beta). */
static gcut_status swapmove(gcut_mrf *m, ws *w, int alpha, int beta, double *E, int *accepted)
{
    const size_t L = (size_t)m->L;
    const gcut_index n = m->n;
    int *f = m->f;
    gcut_index p, na = 0, i;
    double e_new, e_old;
    gcut_status st;
    double vaa = gcut__mrf_V(m, alpha, alpha), vab = gcut__mrf_V(m, alpha, beta);
    double vba = gcut__mrf_V(m, beta, alpha), vbb = gcut__mrf_V(m, beta, beta);

    *accepted = 0;
    w->ne = 0;
    w->cst = 0;
    w->trunc = 0;
    for (p = 0; p < n; p++) {
        if (f[p] == alpha || f[p] == beta) {
            const double *Dp = m->D + (size_t)p * L;
            w->node_of[p] = na;
            w->site_of[na] = p;
            w->t0[na] = Dp[alpha];
            w->t1[na] = Dp[beta];
            na++;
        } else {
            w->node_of[p] = -1;
        }
    }
    if (na == 0)
        return GCUT_OK;
    for (i = 0; i < na; i++) {
        size_t a, sp = (size_t)w->site_of[i];
        for (a = w->adj_start[sp]; a < w->adj_start[sp + 1]; a++) {
            size_t k = w->adj[a];
            gcut_index s1 = m->e1[k], s2 = m->e2[k];
            double wk = m->ew[k];
            if ((size_t)s1 == sp) {
                gcut_index nq = w->node_of[s2];
                if (nq >= 0) {
                    add_pair(m, w, i, nq, wk * vaa, wk * vab, wk * vba, wk * vbb);
                } else {
                    int g2 = f[s2];
                    w->t0[i] += wk * gcut__mrf_V(m, alpha, g2);
                    w->t1[i] += wk * gcut__mrf_V(m, beta, g2);
                }
            } else if (w->node_of[s1] < 0) {
                int g1 = f[s1];
                w->t0[i] += wk * gcut__mrf_V(m, g1, alpha);
                w->t1[i] += wk * gcut__mrf_V(m, g1, beta);
            } /* else: both active, added from s1's side */
        }
    }
    e_old = local_energy(m, w, na);
    if ((st = solve(m, w, na, &e_new)) != GCUT_OK)
        return st;
    m->st_trunc += w->trunc;
    {
        gcut_index changed = 0;
        for (i = 0; i < na; i++) {
            int nl = w->seg[i] == GCUT_SINK ? beta : alpha;
            gcut_index s = w->site_of[i];
            w->oldf[i] = f[s];
            if (f[s] != nl) {
                f[s] = nl;
                changed++;
            }
        }
        if (changed == 0)
            return GCUT_OK;
        /* the cut's value covers the active terms only: E - old + new */
        if (w->trunc > 0)
            e_new = local_energy(m, w, na);
        e_new = *E - e_old + e_new;
        if (e_new < *E - 1e-10 * (fabs(*E) > 1 ? fabs(*E) : 1)) {
            *E = e_new;
            *accepted = 1;
        } else {
            for (i = 0; i < na; i++)
                f[w->site_of[i]] = w->oldf[i];
        }
    }
    return GCUT_OK;
}

gcut_status gcut__mrf_moves(gcut_mrf *m, int swap)
{
    ws w;
    gcut_status st;
    double E, E_cycle;
    unsigned long ver = 0, rng;
    int cycle, i, j, L = m->L;

    if ((st = ws_init(m, &w, swap)) != GCUT_OK)
        return st;
    gcut__gridflow_invalidate(m);
    rng = m->seed & 0xffffffffUL;
    if (rng != 0) { /* decorrelate small seeds */
        rng ^= 0x9e3779b9UL;
        if (rng == 0)
            rng = 1;
        for (i = 0; i < 8; i++)
            rng_next(&rng);
    }
    for (i = 0; i < L; i++)
        w.order[i] = i;
    E = gcut__mrf_energy_of(m, m->f);
    E_cycle = E;
    st = GCUT_OK;
    for (cycle = 1; m->max_cycles <= 0 || cycle <= m->max_cycles; cycle++) {
        int any = 0;
        if (m->seed != 0)
            shuffle(w.order, L, &rng);
        for (i = 0; i < L && st == GCUT_OK; i++) {
            int alpha = w.order[i];
            for (j = swap ? i + 1 : L - 1; j < L && st == GCUT_OK; j++) {
                int beta = swap ? w.order[j] : -1, acc = 0, label;
                size_t key = swap ? (size_t)(alpha < beta ? alpha : beta) * (size_t)L +
                                        (size_t)(alpha < beta ? beta : alpha)
                                  : (size_t)alpha;
                if (w.n_stamp && w.stamp[key] == ver + 1) {
                    m->st_skipped += 1;
                    continue;
                }
                if (swap)
                    st = swapmove(m, &w, alpha, beta, &E, &acc);
                else
                    st = expand(m, &w, alpha, &E, &acc);
                if (st != GCUT_OK)
                    break;
                m->st_moves += 1;
                if (acc) {
                    ver++;
                    any = 1;
                }
                if (w.n_stamp)
                    w.stamp[key] = ver + 1;
                label = swap ? alpha * L + beta : alpha;
                if (m->cb != NULL && m->cb(m->cb_ud, cycle, label, E) != 0) {
                    st = gcut__fail(m->err, GCUT_ECANCELLED,
                                    "gcut_mrf_optimize: cancelled by the progress callback "
                                    "(cycle %d, energy %g)", cycle, E);
                    break;
                }
            }
        }
        m->st_cycles = cycle;
        if (st != GCUT_OK)
            break;
        E = gcut__mrf_energy_of(m, m->f); /* no drift from summed flows */
        if (!any)
            break;
        /* termination guard: a cycle must lower the exact energy */
        if (cycle > 1 && !(E < E_cycle))
            break;
        E_cycle = E;
    }
    ws_free(m, &w);
    return st;
}
