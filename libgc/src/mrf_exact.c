/*
 * mrf_exact.c -- exact global minimum for V with V(a,b) + V(a+1,b+1) <=
 * V(a+1,b) + V(a,b+1) (V convex in a-b), on the layered graph of Roy & Cox
 * (Roy, IJCV 1999, sec. 4) and Ishikawa (PAMI 2003); thesis sec. 2.3.
 *
 * Site p has a column of L-1 nodes p_1..p_{L-1}; label a means p_1..p_a on the
 * source side and p_{a+1}..p_{L-1} on the sink side.  Label edges
 * p_k -> p_{k+1} carry U_p(k) (source -> p_1 carries U_p(0), p_{L-1} -> sink
 * U_p(L-1)); the reverse label edges are infinite (Roy sec. 4.2, Ishikawa-Geiger),
 * so each column is cut exactly once.  (Roy's front and back faces, tied to the
 * terminals by infinite edges, are the terminals themselves here.)
 *
 * Pair terms: with F(a,b) = w V(a,b) and, for i, j >= 1,
 *     Delta(i,j) = F(i,j) - F(i-1,j) - F(i,j-1) + F(i-1,j-1)  (<= 0 by the check),
 * F(a,b) = F(a,0) + F(0,b) - F(0,0) + sum_{i<=a} S_i + sum_{i<=a, j>b} -Delta(i,j)
 * with S_i = sum_j Delta(i,j); the last sum is edges p_i -> q_j of capacity
 * -Delta(i,j) (cut iff p_i source, q_j sink), the rest are unary terms.
 * Fast path, Roy's eq. 4: V(a,b) = V(0,0) + Kf max(a-b,0) + Kb max(b-a,0) gives
 * the penalty edges p_i <-> q_i (capacities w Kf forward, w Kb backward) alone.
 */
#include <string.h>
#include <math.h>
#include "gcut_internal.h"
#include "mrf_internal.h"

#define EBUF 4096

typedef struct ebuf {
    gcut_index i[EBUF], j[EBUF];
    double c[EBUF], r[EBUF];
    size_t n;
} ebuf;

static gcut_status flush(gcut_mrf *m, ebuf *b)
{
    gcut_status st;
    if (b->n == 0)
        return GCUT_OK;
    st = gcut_graph_add_edges(m->g, b->n, b->i, b->j, b->c, b->r);
    b->n = 0;
    if (st != GCUT_OK)
        return gcut__fail(m->err, st, "exact optimizer: building the layered graph failed: %s",
                          gcut_graph_errmsg(m->g));
    return GCUT_OK;
}

static gcut_status push(gcut_mrf *m, ebuf *b, gcut_index i, gcut_index j, double c, double r)
{
    b->i[b->n] = i;
    b->j[b->n] = j;
    b->c[b->n] = c;
    b->r[b->n] = r;
    b->n++;
    return b->n == EBUF ? flush(m, b) : GCUT_OK;
}

static int is_linear(const gcut_mrf *m, double *v00, double *kf, double *kb)
{
    int a, b, L = m->L;
    double z = gcut__mrf_V(m, 0, 0);
    double f1 = L > 1 ? gcut__mrf_V(m, 1, 0) - z : 0;
    double b1 = L > 1 ? gcut__mrf_V(m, 0, 1) - z : 0;
    if (m->vkind == GCUT_V_LINEAR && (m->p1 < 0 || m->p1 >= L - 1)) {
        *v00 = 0;
        *kf = *kb = m->p0;
        return 1;
    }
    for (a = 0; a < L; a++)
        for (b = 0; b < L; b++) {
            double want = z + (a > b ? f1 * (a - b) : b1 * (b - a));
            double got = gcut__mrf_V(m, a, b);
            if (fabs(want - got) > 1e-12 * (fabs(want) + fabs(got) + 1))
                return 0;
        }
    *v00 = z;
    *kf = f1;
    *kb = b1;
    return 1;
}

gcut_status gcut__mrf_exact(gcut_mrf *m)
{
    const int L = m->L;
    const size_t n = (size_t)m->n;
    const size_t Lm1 = (size_t)(L - 1);
    double v00 = 0, kf = 0, kb = 0, cst = 0, flow = 0, t;
    double *U = NULL, *uq = NULL, *up = NULL, *dl = NULL;
    int *di = NULL, *dj = NULL;
    size_t nz = 0, p, k, ubytes = 0, tbytes = 0;
    int linear, a, b;
    unsigned char *seg = NULL;
    ebuf *eb = NULL;
    gcut_status st = GCUT_OK;
    gcut_index nodes;

    if (L == 1) {
        memset(m->f, 0, n * sizeof(int));
        return GCUT_OK;
    }
    if ((double)n * (double)Lm1 > (double)GCUT_INDEX_MAX)
        return gcut__fail(m->err, GCUT_EOVERFLOW,
                          "exact optimizer: %lu sites x %d layers exceed the node index "
                          "(build with INDEX64=1)", (unsigned long)n, L - 1);
    nodes = (gcut_index)(n * Lm1);
    linear = is_linear(m, &v00, &kf, &kb);

    /* column capacities U[p*L + a] = D_p(a) + unary parts of the pair terms */
    if (gcut__mul_size(n, (size_t)L * sizeof(double), &ubytes) != 0)
        return gcut__fail(m->err, GCUT_EOVERFLOW, "exact optimizer: cost volume too large");
    U = (double *)gcut__alloc(&m->mem, ubytes);
    eb = (ebuf *)gcut__alloc(&m->mem, sizeof(ebuf));
    seg = (unsigned char *)gcut__alloc(&m->mem, (size_t)nodes);
    if (!linear) {
        tbytes = Lm1 * Lm1;
        up = (double *)gcut__alloc(&m->mem, (size_t)L * sizeof(double));
        uq = (double *)gcut__alloc(&m->mem, (size_t)L * sizeof(double));
        dl = (double *)gcut__alloc(&m->mem, tbytes * sizeof(double));
        di = (int *)gcut__alloc(&m->mem, tbytes * sizeof(int));
        dj = (int *)gcut__alloc(&m->mem, tbytes * sizeof(int));
    }
    if (U == NULL || eb == NULL || seg == NULL ||
        (!linear && (up == NULL || uq == NULL || dl == NULL || di == NULL || dj == NULL))) {
        st = gcut__fail(m->err, GCUT_ENOMEM, "exact optimizer: out of memory (%lu sites x %d "
                        "labels)", (unsigned long)n, L);
        goto done;
    }
    memcpy(U, m->D, ubytes);
    eb->n = 0;
    if (!linear) {
        /* unit-weight decomposition, scaled by w per pair:
         * up[a] = F(a,0) + sum_{i<=a} S_i, uq[b] = F(0,b), edges (di, dj, dl) */
        double run = 0;
        for (a = 0; a < L; a++) {
            up[a] = gcut__mrf_V(m, a, 0);
            uq[a] = gcut__mrf_V(m, 0, a);
        }
        for (a = 1; a < L; a++) {
            for (b = 1; b < L; b++) {
                double d = gcut__mrf_V(m, a, b) - gcut__mrf_V(m, a - 1, b) -
                           gcut__mrf_V(m, a, b - 1) + gcut__mrf_V(m, a - 1, b - 1);
                if (d > 0)
                    d = 0; /* rounding only: the check passed */
                run += d;
                if (d < 0) {
                    dl[nz] = -d;
                    di[nz] = a;
                    dj[nz] = b;
                    nz++;
                }
            }
            up[a] += run;
        }
        for (k = 0; k < m->m; k++) {
            double w = m->ew[k];
            double *Up = U + (size_t)m->e1[k] * (size_t)L, *Uq = U + (size_t)m->e2[k] * (size_t)L;
            for (a = 0; a < L; a++) {
                Up[a] += w * up[a];
                Uq[a] += w * uq[a];
            }
            cst -= w * gcut__mrf_V(m, 0, 0);
        }
    } else {
        /* a negative slope is moved into unary terms:
         * kf max(a-b,0) = kf (a-b) + kf max(b-a,0), likewise for kb */
        double uf = kf < 0 ? kf : (kb < 0 ? -kb : 0);
        if (kf < 0) {
            kb += kf;
            kf = 0;
        } else if (kb < 0) {
            kf += kb;
            kb = 0;
        }
        for (k = 0; k < m->m; k++) {
            cst += m->ew[k] * v00;
            if (uf != 0) {
                double w = m->ew[k] * uf;
                double *Up = U + (size_t)m->e1[k] * (size_t)L, *Uq = U + (size_t)m->e2[k] * (size_t)L;
                for (a = 1; a < L; a++) {
                    Up[a] += w * a;
                    Uq[a] -= w * a;
                }
            }
        }
    }

    {
        /* arcs: a column edge per layer plus the pair edges (Ishikawa 2003) */
        double arcs = (double)n * (double)Lm1 + (double)m->m * (double)(linear ? Lm1 : nz);
        if (arcs > (double)GCUT_INDEX_MAX) {
            st = gcut__fail(m->err, GCUT_EOVERFLOW,
                            "exact optimizer: the layered graph needs %.0f edges, more than the "
                            "edge index holds (%.0f; build with INDEX64=1, or use expansion/swap)",
                            arcs, (double)GCUT_INDEX_MAX);
            goto done;
        }
        if ((st = gcut__mrf_graph(m, nodes, (gcut_index)arcs)) != GCUT_OK)
            goto done;
    }
    if ((st = gcut_graph_add_nodes(m->g, nodes, NULL)) != GCUT_OK) {
        st = gcut__fail(m->err, st, "exact optimizer: %s", gcut_graph_errmsg(m->g));
        goto done;
    }
    /* columns */
    for (p = 0; p < n && st == GCUT_OK; p++) {
        double *Up = U + p * (size_t)L, mn = Up[0];
        gcut_index base = (gcut_index)(p * Lm1);
        for (a = 1; a < L; a++)
            if (Up[a] < mn)
                mn = Up[a];
        cst += mn;
        if ((st = gcut_graph_add_tweights(m->g, base, Up[0] - mn, 0)) != GCUT_OK ||
            (st = gcut_graph_add_tweights(m->g, base + (gcut_index)(L - 2), 0, Up[L - 1] - mn)) !=
                GCUT_OK) {
            st = gcut__fail(m->err, st, "exact optimizer: %s", gcut_graph_errmsg(m->g));
            break;
        }
        for (a = 1; a + 1 < L && st == GCUT_OK; a++)
            st = push(m, eb, base + a - 1, base + a, Up[a] - mn, GCUT_INF);
    }
    /* pairs */
    for (k = 0; k < m->m && st == GCUT_OK; k++) {
        double w = m->ew[k];
        gcut_index bp = (gcut_index)((size_t)m->e1[k] * Lm1), bq = (gcut_index)((size_t)m->e2[k] * Lm1);
        if (linear) {
            double cf = w * kf, cb = w * kb;
            if (cf <= 0 && cb <= 0)
                continue;
            for (a = 0; a < L - 1 && st == GCUT_OK; a++)
                st = push(m, eb, bp + a, bq + a, cf, cb);
        } else {
            size_t z;
            for (z = 0; z < nz && st == GCUT_OK; z++)
                st = push(m, eb, bp + di[z] - 1, bq + dj[z] - 1, w * dl[z], 0);
        }
    }
    if (st == GCUT_OK)
        st = flush(m, eb);
    if (st != GCUT_OK)
        goto done;
    t = gcut__seconds();
    st = gcut_graph_maxflow(m->g, 0, &flow);
    m->st_mfsec += gcut__seconds() - t;
    if (st != GCUT_OK) {
        st = gcut__fail(m->err, st, "exact optimizer: max-flow failed: %s", gcut_graph_errmsg(m->g));
        goto done;
    }
    if ((st = gcut_graph_get_segments(m->g, seg, (size_t)nodes)) != GCUT_OK) {
        st = gcut__fail(m->err, st, "exact optimizer: %s", gcut_graph_errmsg(m->g));
        goto done;
    }
    for (p = 0; p < n; p++) {
        const unsigned char *s = seg + p * Lm1;
        size_t c = 0;
        while (c < Lm1 && s[c] == GCUT_SOURCE)
            c++;
        m->f[p] = (int)c;
        for (; c < Lm1; c++)
            if (s[c] == GCUT_SOURCE) {
                m->st_folds += 1;
                break;
            }
    }
    m->st_moves = 1;
    m->st_cycles = 1;
    if (m->cb != NULL && m->cb(m->cb_ud, 1, -1, gcut__mrf_energy_of(m, m->f)) != 0)
        st = gcut__fail(m->err, GCUT_ECANCELLED,
                        "gcut_mrf_optimize: cancelled by the progress callback (exact: after "
                        "its one max-flow; the optimal labeling is kept)");
done:
    gcut__free(&m->mem, U, ubytes);
    gcut__free(&m->mem, eb, sizeof(ebuf));
    gcut__free(&m->mem, seg, (size_t)nodes);
    if (!linear) {
        gcut__free(&m->mem, up, (size_t)L * sizeof(double));
        gcut__free(&m->mem, uq, (size_t)L * sizeof(double));
        gcut__free(&m->mem, dl, tbytes * sizeof(double));
        gcut__free(&m->mem, di, tbytes * sizeof(int));
        gcut__free(&m->mem, dj, tbytes * sizeof(int));
    }
    (void)cst;
    return st;
}
