/*
 * model_kz2.c -- algorithm II of Kolmogorov's thesis (sec. 4.3.2, energy 4.4;
 * Kolmogorov & Zabih, ICCV 2001) for two rectified views, minimized by the
 * alpha-expansion of sec. 4.4 whose moves are regular binary energies
 * (gcut_energy.h).
 *
 * Configuration: each pixel p of view 0 has at most one active assignment
 * <p, d> (disp[p] = d, or -1 when occluded), matching column x + delta(d) of
 * view 1; each pixel of view 1 is matched at most once (uniqueness).
 *   E = sum_{active a} (D(a) - K)                                 (data + occlusion)
 *     + sum_{neighbouring <p,d>,<p',d>} V * [exactly one active]  (smoothness)
 * with V = 3*lambda if both intensity changes (view 0: p,p'; view 1: q,q') are
 * below the threshold, else lambda.
 *
 * Expansion on alpha (sec. 4.4.1): y_a for every active a with d != alpha
 * (active iff y_a = 0) and for every <p, alpha> (active iff y_a = 1).  Data
 * and smoothness are unary or pairwise [y != y'] terms, uniqueness forbids
 * (y_old = 0, y_alpha = 1) -- all regular.
 */
#include <string.h>
#include "model_internal.h"

#define COST(s, d, p) ((s)->cost[(size_t)(d) * (size_t)(s)->N + (size_t)(p)])

/* p2 is p + 1 or p + W */
double gcut__kz2_V(const gcut_scene *s, long p, long p2, int d)
{
    int bit = p2 == p + 1 ? 1 : 2;
    long q = p + s->delta01[d];
    if ((s->sim[0][p] & bit) && (s->sim[1][q] & bit)) return 3.0 * s->lambda;
    return s->lambda;
}

/* smoothness between neighbours p, p2 for a configuration */
static double smooth_pair(const gcut_scene *s, const int *disp, long p, long p2)
{
    double e = 0.0;
    int d1 = disp[p], d2 = disp[p2];
    if (d1 >= 0 && d1 != d2 && COST(s, d1, p2) >= 0) e += gcut__kz2_V(s, p, p2, d1);
    if (d2 >= 0 && d2 != d1 && COST(s, d2, p) >= 0) e += gcut__kz2_V(s, p, p2, d2);
    return e;
}

double gcut__kz2_energy(const gcut_scene *s, const int *disp)
{
    long p;
    int x, y, W = s->W, H = s->H;
    double e = 0.0;
    for (p = 0; p < s->N; p++) {
        if (disp[p] < 0) continue;
        if (disp[p] >= s->D || COST(s, disp[p], p) < 0) return GCUT_INF;
        e += COST(s, disp[p], p) - s->K;
    }
    /* uniqueness in view 1 */
    for (p = 0; p < s->N; p++) s->rmatch[p] = -1;
    for (p = 0; p < s->N; p++) {
        long q;
        if (disp[p] < 0) continue;
        q = p + s->delta01[disp[p]];
        if (s->rmatch[q] >= 0) return GCUT_INF;
        s->rmatch[q] = (int)p;
    }
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            p = (long)y * W + x;
            if (x + 1 < W) e += smooth_pair(s, disp, p, p + 1);
            if (y + 1 < H) e += smooth_pair(s, disp, p, p + W);
        }
    return e;
}

static gcut_status scratch(gcut_scene *s)
{
    if (s->v0 == NULL) s->v0 = (gcut_index *)gcut__alloc(&s->mem, sizeof(gcut_index) * (size_t)s->N);
    if (s->vA == NULL) s->vA = (gcut_index *)gcut__alloc(&s->mem, sizeof(gcut_index) * (size_t)s->N);
    if (s->rmatch == NULL) s->rmatch = (int *)gcut__alloc(&s->mem, sizeof(int) * (size_t)s->N);
    if (!s->v0 || !s->vA || !s->rmatch) return gcut__fail(s->msg, GCUT_ENOMEM, "kz2: out of memory");
    return GCUT_OK;
}

#define TRY(call) do { gcut_status rc_ = (call); if (rc_ != GCUT_OK) \
    return gcut__fail(s->msg, rc_, "kz2: move %d: %s", alpha, gcut_energy_errmsg(en)); } while (0)

gcut_status gcut__kz2_build(gcut_scene *s, int alpha, const int *disp)
{
    gcut_energy *en = s->en;
    gcut_index nv = 0;
    long p, q;
    int x, y, W = s->W, H = s->H, k, da;
    double t2[4];
    gcut_status rc;
    if ((rc = scratch(s)) != GCUT_OK) return rc;
    gcut_energy_reset(en);
    for (p = 0; p < s->N; p++) {
        s->v0[p] = s->vA[p] = -1;
        if (disp[p] >= 0 && disp[p] != alpha) s->v0[p] = nv++;
        if (COST(s, alpha, p) >= 0) s->vA[p] = nv++;
    }
    TRY(gcut_energy_add_vars(en, nv, NULL));
    /* view-1 matches of the current configuration */
    for (q = 0; q < s->N; q++) s->rmatch[q] = -1;
    for (p = 0; p < s->N; p++)
        if (disp[p] >= 0) s->rmatch[p + s->delta01[disp[p]]] = (int)p;
    /* one raster pass, so that the terms of a variable are added close together */
    t2[0] = t2[3] = 0.0;
    da = s->delta01[alpha];
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            long p0, pa;
            int xa;
            p = (long)y * W + x;
            /* data: D - K while active */
            if (s->v0[p] >= 0) TRY(gcut_energy_add_term1(en, s->v0[p], COST(s, disp[p], p) - s->K, 0.0));
            if (s->vA[p] >= 0) TRY(gcut_energy_add_term1(en, s->vA[p], 0.0, COST(s, alpha, p) - s->K));
            /* uniqueness in view 0: the old assignment of p and <p, alpha> */
            if (s->v0[p] >= 0 && s->vA[p] >= 0) TRY(gcut_energy_add_hard2(en, s->v0[p], s->vA[p], 0, 1));
            /* uniqueness in view 1 at pixel q = p: its old match and <q - da, alpha> */
            q = p;
            p0 = s->rmatch[q];
            xa = x - da;
            if (p0 >= 0 && s->v0[p0] >= 0 && xa >= 0 && xa < W) {
                pa = q - da;
                if (pa != p0 && s->vA[pa] >= 0) TRY(gcut_energy_add_hard2(en, s->v0[p0], s->vA[pa], 0, 1));
            }
            /* smoothness with the right and lower neighbours */
            for (k = 0; k < 2; k++) {
                long p2;
                int d1, d2, m, dd[2];
                if (k == 0) { if (x + 1 >= W) continue; p2 = p + 1; }
                else { if (y + 1 >= H) continue; p2 = p + W; }
                if (s->vA[p] >= 0 && s->vA[p2] >= 0) {
                    t2[1] = t2[2] = gcut__kz2_V(s, p, p2, alpha);
                    TRY(gcut_energy_add_term2(en, s->vA[p], s->vA[p2], t2));
                }
                d1 = disp[p]; d2 = disp[p2];
                dd[0] = d1; dd[1] = d2 != d1 ? d2 : -1;
                for (m = 0; m < 2; m++) {
                    int d = dd[m];
                    int a1, a2;
                    double V;
                    if (d < 0 || d == alpha) continue;
                    if (COST(s, d, p) < 0 || COST(s, d, p2) < 0) continue;
                    a1 = d1 == d; a2 = d2 == d;
                    V = gcut__kz2_V(s, p, p2, d);
                    if (a1 && a2) {
                        t2[1] = t2[2] = V;
                        TRY(gcut_energy_add_term2(en, s->v0[p], s->v0[p2], t2));
                    } else if (a1) {
                        TRY(gcut_energy_add_term1(en, s->v0[p], V, 0.0));
                    } else {
                        TRY(gcut_energy_add_term1(en, s->v0[p2], V, 0.0));
                    }
                }
            }
        }
    return GCUT_OK;
}

/* ---- direct graph of the move ------------------------------------------------------
 * Node x = 1 <=> sink side.  Unary E(0), E(1) -> t-links (sink cap E(0), source
 * cap E(1), less their minimum); [x != y] V -> edge V both ways; a forbidden
 * (x = 0, y = 1) -> edge x -> y of infinite capacity. */

static gcut_status bufs(gcut_scene *s, size_t nodes, size_t edges)
{
    if (s->g == NULL) {
        gcut_status rc = gcut_graph_create(&s->g, (gcut_index)nodes, (gcut_index)edges, &s->mem.a);
        if (rc != GCUT_OK) { s->g = NULL; return gcut__fail(s->msg, rc, "kz2: cannot create the graph"); }
    }
    if (s->tbuf_cap < nodes) {
        gcut__free(&s->mem, s->tsrc, sizeof(double) * s->tbuf_cap);
        gcut__free(&s->mem, s->tsnk, sizeof(double) * s->tbuf_cap);
        s->tsrc = (double *)gcut__alloc(&s->mem, sizeof(double) * nodes);
        s->tsnk = (double *)gcut__alloc(&s->mem, sizeof(double) * nodes);
        s->tbuf_cap = nodes;
        if (s->tsrc == NULL || s->tsnk == NULL) {
            gcut__free(&s->mem, s->tsrc, sizeof(double) * nodes);
            gcut__free(&s->mem, s->tsnk, sizeof(double) * nodes);
            s->tsrc = s->tsnk = NULL; s->tbuf_cap = 0;
            return gcut__fail(s->msg, GCUT_ENOMEM, "kz2: out of memory");
        }
    }
    if (s->ebuf_cap < edges) {
        gcut__free(&s->mem, s->ei, sizeof(gcut_index) * s->ebuf_cap);
        gcut__free(&s->mem, s->ej, sizeof(gcut_index) * s->ebuf_cap);
        gcut__free(&s->mem, s->ec, sizeof(double) * s->ebuf_cap);
        gcut__free(&s->mem, s->er, sizeof(double) * s->ebuf_cap);
        s->ei = (gcut_index *)gcut__alloc(&s->mem, sizeof(gcut_index) * edges);
        s->ej = (gcut_index *)gcut__alloc(&s->mem, sizeof(gcut_index) * edges);
        s->ec = (double *)gcut__alloc(&s->mem, sizeof(double) * edges);
        s->er = (double *)gcut__alloc(&s->mem, sizeof(double) * edges);
        s->ebuf_cap = edges;
        if (!s->ei || !s->ej || !s->ec || !s->er) {
            gcut__free(&s->mem, s->ei, sizeof(gcut_index) * edges);
            gcut__free(&s->mem, s->ej, sizeof(gcut_index) * edges);
            gcut__free(&s->mem, s->ec, sizeof(double) * edges);
            gcut__free(&s->mem, s->er, sizeof(double) * edges);
            s->ei = s->ej = NULL; s->ec = s->er = NULL; s->ebuf_cap = 0;
            return gcut__fail(s->msg, GCUT_ENOMEM, "kz2: out of memory");
        }
    }
    return GCUT_OK;
}

#define EDGE(a, b, c, r) do { s->ei[ne] = (a); s->ej[ne] = (b); s->ec[ne] = (c); s->er[ne] = (r); ne++; } while (0)

gcut_status gcut__kz2_graph_move(gcut_scene *s, int alpha, const int *disp, int *nw, long *pruned)
{
    gcut_index nv = 0, v;
    size_t ne = 0;
    long p, q, np = 0;
    int x, y, W = s->W, H = s->H, k, da;
    double *ts, *tk, l1 = s->lambda, l3 = 3.0 * s->lambda;
    const unsigned char *s0 = s->sim[0], *s1 = s->sim[1];
    const int *dl = s->delta01;
    const float *ca;
    gcut_status rc;
    if ((rc = scratch(s)) != GCUT_OK) return rc;
    /* at most 2 nodes per pixel; edges per pixel: 2 uniqueness, 2 alpha and 2
     * old smoothness */
    if ((rc = bufs(s, (size_t)s->N * 2 + 1, (size_t)s->N * 6 + 1)) != GCUT_OK) return rc;
    da = dl[alpha];
    ca = s->cost + (size_t)alpha * (size_t)s->N;
/* <p, d> exists (partner inside view 1); V of gcut__kz2_V for bit 1 (p, p+1) or 2 (p, p+W) */
#define INB(xx, d) ((unsigned)((xx) + dl[d]) < (unsigned)W)
#define VW(pp, bit, d) (((s0[pp] & (bit)) && (s1[(pp) + dl[d]] & (bit))) ? l3 : l1)
    /* nodes; <p, alpha> only when some configuration of the others makes it
     * worth activating: D - K <= sum of the smoothness weights it can save */
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            p = (long)y * W + x;
            s->v0[p] = s->vA[p] = -1;
            if (disp[p] >= 0 && disp[p] != alpha) s->v0[p] = nv++;
            if (INB(x, alpha)) {
                double b = ca[p] - s->K;
                if (x + 1 < W && INB(x + 1, alpha)) b -= VW(p, 1, alpha);
                if (x > 0 && INB(x - 1, alpha)) b -= VW(p - 1, 1, alpha);
                if (y + 1 < H) b -= VW(p, 2, alpha);
                if (y > 0) b -= VW(p - W, 2, alpha);
                if (b > 0) np++;
                else s->vA[p] = nv++;
            }
        }
    ts = s->tsrc; tk = s->tsnk;
    for (v = 0; v < nv; v++) ts[v] = tk[v] = 0.0;
    for (q = 0; q < s->N; q++) s->rmatch[q] = -1;
    for (p = 0; p < s->N; p++)
        if (disp[p] >= 0) s->rmatch[p + dl[disp[p]]] = (int)p;
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            long p0;
            gcut_index o, a;
            int ea = INB(x, alpha), d1;
            p = (long)y * W + x;
            o = s->v0[p]; a = s->vA[p]; d1 = disp[p];
            if (o >= 0) tk[o] += COST(s, d1, p) - s->K;
            if (a >= 0) {
                ts[a] += ca[p] - s->K;
                if (o >= 0) EDGE(o, a, GCUT_INF, 0.0);
            }
            /* right pixel q = p: its old match p0 and <p - da, alpha> */
            p0 = s->rmatch[p];
            if (p0 >= 0 && s->v0[p0] >= 0 && (unsigned)(x - da) < (unsigned)W) {
                long pa = p - da;
                if (pa != p0 && s->vA[pa] >= 0) EDGE(s->v0[p0], s->vA[pa], GCUT_INF, 0.0);
            }
            for (k = 1; k <= 2; k++) {
                long p2;
                int x2, d2;
                if (k == 1) { if (x + 1 >= W) continue; p2 = p + 1; x2 = x + 1; }
                else { if (y + 1 >= H) continue; p2 = p + W; x2 = x; }
                if (ea && INB(x2, alpha)) {
                    double V = VW(p, k, alpha);
                    gcut_index a2 = s->vA[p2];
                    if (a >= 0 && a2 >= 0) EDGE(a, a2, V, V);
                    else if (a >= 0) ts[a] += V;
                    else if (a2 >= 0) ts[a2] += V;
                }
                /* old assignments (d != alpha) of p and p2 */
                d2 = disp[p2];
                if (d1 >= 0 && d1 != alpha && INB(x2, d1)) {
                    double V = VW(p, k, d1);
                    if (d2 == d1) EDGE(o, s->v0[p2], V, V);
                    else tk[o] += V;
                }
                if (d2 >= 0 && d2 != alpha && d2 != d1 && INB(x, d2))
                    tk[s->v0[p2]] += VW(p, k, d2);
            }
        }
#undef INB
#undef VW
    gcut_graph_reset(s->g);
    if (nv > 0) {
        for (v = 0; v < nv; v++) {
            double m = ts[v] < tk[v] ? ts[v] : tk[v];
            ts[v] -= m; tk[v] -= m;
        }
        {
            /* push along s -> i -> j -> t over each edge before the solve (one
             * greedy pass): the graph handed to the solver is the residual
             * graph of that flow, so its minimum cuts are the same, and the
             * solver has fewer short paths to augment and fewer orphans */
            size_t e;
            for (e = 0; e < ne; e++) {
                gcut_index i = s->ei[e], j = s->ej[e];
                double f = ts[i] < tk[j] ? ts[i] : tk[j];
                if (f > s->ec[e]) f = s->ec[e];
                if (f > 0) {
                    ts[i] -= f; tk[j] -= f;
                    if (s->ec[e] != GCUT_INF) s->ec[e] -= f;
                    s->er[e] += f;
                }
                f = ts[j] < tk[i] ? ts[j] : tk[i];
                if (f > s->er[e]) f = s->er[e];
                if (f > 0) {
                    ts[j] -= f; tk[i] -= f;
                    s->er[e] -= f;
                    if (s->ec[e] != GCUT_INF) s->ec[e] += f;
                }
            }
        }
        if ((rc = gcut_graph_add_nodes(s->g, nv, NULL)) != GCUT_OK)
            return gcut__fail(s->msg, rc, "kz2: move %d: %s", alpha, gcut_graph_errmsg(s->g));
        if ((rc = gcut_graph_add_tweights_range(s->g, 0, (size_t)nv, ts, tk)) != GCUT_OK)
            return gcut__fail(s->msg, rc, "kz2: move %d: %s", alpha, gcut_graph_errmsg(s->g));
        if ((ne > 0 && (rc = gcut__graph_set_edges(s->g, ne, s->ei, s->ej, s->ec, s->er)) != GCUT_OK) ||
            (rc = gcut_graph_maxflow(s->g, 0, NULL)) != GCUT_OK)
            return gcut__fail(s->msg, rc, "kz2: move %d: %s", alpha, gcut_graph_errmsg(s->g));
    }
    for (p = 0; p < s->N; p++) {
        int d = disp[p];
        if (s->v0[p] >= 0 && gcut_graph_segment(s->g, s->v0[p]) == GCUT_SINK) d = -1;
        if (s->vA[p] >= 0 && gcut_graph_segment(s->g, s->vA[p]) == GCUT_SINK) d = alpha;
        else if (d == alpha) d = -1;
        nw[p] = d;
    }
    if (pruned) *pruned = np;
    return GCUT_OK;
}

gcut_status gcut_scene_kz2(gcut_scene *s, int *disp, unsigned char *occluded, double *energy)
{
    double t0, E, Enew, tm;
    int cyc, maxcyc, i, changed, *cur = disp, *nw = NULL, cancelled = 0;
    long move = 0, last_change = -1, *done_at = NULL; /* move index of alpha's last expansion */
    long p;
    gcut_status rc;
    if (s == NULL) return GCUT_EINVAL;
    if (s->running) return gcut__scene_refuse_running(s, "gcut_scene_kz2");
    if (disp == NULL) return gcut__fail(s->msg, GCUT_EINVAL, "kz2: disp is NULL");
    if (s->nv != 2) return gcut__fail(s->msg, GCUT_EINVAL, "kz2: algorithm II needs exactly 2 views (have %d)", s->nv);
    if (s->opt_step > 0 && s->opt_step != 1.0) return gcut__fail(s->msg, GCUT_EINVAL, "kz2: the label step must be 1 (disparities)");
    t0 = gcut__seconds();
    s->st_moves = s->st_maxflow = 0;
    s->st_pruned = 0;
    if ((rc = gcut__scene_prepare(s, GCUT_PAIRS_ADJACENT, 10.0, 8.0)) != GCUT_OK) return rc;
    if ((rc = scratch(s)) != GCUT_OK) return rc;
    nw = (int *)gcut__alloc(&s->mem, sizeof(int) * (size_t)s->N);
    done_at = (long *)gcut__alloc(&s->mem, sizeof(long) * (size_t)s->D);
    if (nw == NULL || done_at == NULL) {
        gcut__free(&s->mem, nw, sizeof(int) * (size_t)s->N);
        gcut__free(&s->mem, done_at, sizeof(long) * (size_t)s->D);
        return gcut__fail(s->msg, GCUT_ENOMEM, "kz2: out of memory");
    }
    for (i = 0; i < s->D; i++) done_at[i] = -1;
    /* start: all occluded, or (GCUT_SCENE_INIT = d) every pixel matched at d */
    for (p = 0; p < s->N; p++)
        cur[p] = (s->opt_init >= 0 && COST(s, (int)s->opt_init, p) >= 0) ? (int)s->opt_init : -1;
    E = gcut__kz2_energy(s, cur);
    maxcyc = s->opt_cycles < 0 ? 3 : (int)s->opt_cycles;
    for (cyc = 0; maxcyc == 0 || cyc < maxcyc; cyc++) {
        changed = 0;
        for (i = 0; i < s->D; i++) {
            int alpha = s->order[i];
            /* nothing changed since this alpha's last expansion: it would find
             * the same (no better) configuration */
            if (done_at[alpha] >= 0 && last_change <= done_at[alpha]) continue;
            done_at[alpha] = move++;
            tm = gcut__seconds();
            if (s->opt_move_api > 0) {
                if ((rc = gcut__kz2_build(s, alpha, cur)) != GCUT_OK) goto out;
                rc = gcut_energy_minimize(s->en, 0, NULL);
                if (rc != GCUT_OK) { rc = gcut__fail(s->msg, rc, "kz2: move %d: %s", alpha, gcut_energy_errmsg(s->en)); goto out; }
                for (p = 0; p < s->N; p++) {
                    int d = cur[p];
                    if (s->v0[p] >= 0 && gcut_energy_value(s->en, s->v0[p]) == 1) d = -1;
                    if (s->vA[p] >= 0) {
                        if (gcut_energy_value(s->en, s->vA[p]) == 1) d = alpha;
                        else if (d == alpha) d = -1;
                    }
                    nw[p] = d;
                }
            } else {
                long np = 0;
                if ((rc = gcut__kz2_graph_move(s, alpha, cur, nw, &np)) != GCUT_OK) goto out;
                s->st_pruned += np;
            }
            s->st_maxflow += gcut__seconds() - tm;
            s->st_moves++;
            if (memcmp(nw, cur, sizeof(int) * (size_t)s->N) != 0) { /* something moved */
                Enew = gcut__kz2_energy(s, nw);
                if (Enew < E - 1e-9 * (E < 0 ? -E : E)) {
                    memcpy(cur, nw, sizeof(int) * (size_t)s->N);
                    E = Enew;
                    changed = 1;
                    last_change = done_at[alpha];
                }
            }
            if (gcut__scene_report(s, cyc + 1, alpha, E)) { cancelled = 1; break; }
        }
        s->st_cycles = cyc + 1;
        if (cancelled || !changed || cyc > 100) break;
    }
    s->st_occluded = 0;
    for (p = 0; p < s->N; p++) {
        if (cur[p] < 0) s->st_occluded++;
        if (occluded) occluded[p] = (unsigned char)(cur[p] < 0);
    }
    if (s->opt_fill > 0) {
        int x, y, W = s->W;
        for (y = 0; y < s->H; y++) {
            int last = -1;
            for (x = 0; x < W; x++) {
                p = (long)y * W + x;
                if (cur[p] >= 0) last = cur[p];
                else if (last >= 0) cur[p] = last;
            }
            /* leading occluded pixels: nearest non-occluded on the right */
            last = -1;
            for (x = W - 1; x >= 0; x--) {
                p = (long)y * W + x;
                if (cur[p] >= 0) last = cur[p]; else cur[p] = last >= 0 ? last : 0;
            }
        }
    }
    s->st_energy = E;
    if (energy) *energy = E;
    rc = cancelled ? gcut__fail(s->msg, GCUT_ECANCELLED, "kz2: cancelled by the progress callback")
                   : GCUT_OK;
out:
    gcut__free(&s->mem, nw, sizeof(int) * (size_t)s->N);
    gcut__free(&s->mem, done_at, sizeof(long) * (size_t)s->D);
    s->st_seconds = gcut__seconds() - t0;
    return rc;
}
