/*
 * model_multicam.c -- algorithm I of Kolmogorov's thesis (sec. 4.3.1, energy
 * 4.2; Kolmogorov & Zabih ECCV 2002): multi-camera scene reconstruction with
 * the visibility constraint, minimized by the expansion moves of sec. 4.4,
 * each built as a regular binary energy through gcut_energy.h.
 *
 * f gives a label (disparity plane, larger = closer) to every pixel of every
 * view.  For an interacting pair of views (i, j), i < j, pixel p of view i and
 * q = p + delta_ij(l) of view j interact at label l (sec. 4.2.2).
 *   E(f) = sum_{<p,q,l>} D(p,q,l) [f(p) = f(q) = l]     D = min(cost - K, 0)
 *        + sum_{view, p~p'} U_pp' [f(p) != f(p')]        Potts, U = 3*lambda or lambda
 *        + infinity * #{<p,q,l> : f(p) = l, f(q) < l  or  f(q) = l, f(p) < l}
 * (the last line is I_vis of sec. 4.2.1 over the same interactions).
 * Expansion on alpha: x_p = 1 <=> f(p) = alpha (pixels already at alpha are
 * fixed).  Data and Potts terms are regular (D <= 0, metric); visibility
 * forbids single off-diagonal combinations (sec. 4.4.1, item 4).
 */
#include <string.h>
#include "model_internal.h"

#define MCOST(s, k, l, p) ((s)->cost[((size_t)(k) * (size_t)(s)->D + (size_t)(l)) * (size_t)(s)->N + (size_t)(p)])

static double dterm(const gcut_scene *s, float c)
{
    double d = (double)c - s->K;
    return d < 0 ? d : 0.0;
}

/* Potts weight between p and its right (bit 1) or lower (bit 2) neighbour in view v:
 * 3 lambda where the intensity change is below the threshold (s->sim), else lambda */
static double potts(const gcut_scene *s, double lambda, int v, long p, int bit)
{
    return (s->sim[v][p] & bit) ? 3.0 * lambda : lambda;
}

static long vis_check(const gcut_scene *s, const int *lab)
{
    long bad = 0, p;
    int k, W = s->W;
    for (k = 0; k < s->npairs; k++) {
        int i = s->pv[k][0], j = s->pv[k][1];
        const int *li = lab + (size_t)i * s->N, *lj = lab + (size_t)j * s->N;
        for (p = 0; p < s->N; p++) {
            int x = (int)(p % W), l, xq;
            /* p sees <p,l>: the partner q must not see behind it */
            l = li[p];
            xq = x + gcut__scene_delta(s, i, j, l);
            if (xq >= 0 && xq < W && lj[p - x + xq] < l) bad++;
            /* q = p (as a pixel of view j) sees <q,l>: its partner in view i */
            l = lj[p];
            xq = x - gcut__scene_delta(s, i, j, l);
            if (xq >= 0 && xq < W && li[p - x + xq] < l) bad++;
        }
    }
    return bad;
}

long gcut__mc_violations(const gcut_scene *s, const int *lab)
{
    return vis_check(s, lab);
}

double gcut__mc_energy(const gcut_scene *s, const int *lab)
{
    double e = 0.0;
    long p;
    int k, W = s->W;
    for (p = 0; p < (long)s->nv * s->N; p++)
        if (lab[p] < 0 || lab[p] >= s->D) return GCUT_INF;
    if (vis_check(s, lab) > 0) return GCUT_INF;
    for (k = 0; k < s->npairs; k++) {
        int i = s->pv[k][0], j = s->pv[k][1];
        const int *li = lab + (size_t)i * s->N, *lj = lab + (size_t)j * s->N;
        for (p = 0; p < s->N; p++) {
            int l = li[p], xq = (int)(p % W) + gcut__scene_delta(s, i, j, l);
            float c = MCOST(s, k, l, p);
            if (c < 0 || xq < 0 || xq >= W) continue;
            if (lj[p - (p % W) + xq] == l) e += dterm(s, c);
        }
    }
    return gcut__mc_potts_energy(s, lab, s->lambda, e);
}

double gcut__mc_potts_energy(const gcut_scene *s, const int *lab, double lambda, double e)
{
    long p;
    int v, x, y, W = s->W, H = s->H;
    for (v = 0; v < s->nv; v++) {
        const int *lv = lab + (size_t)v * s->N;
        for (y = 0; y < H; y++)
            for (x = 0; x < W; x++) {
                p = (long)y * W + x;
                if (x + 1 < W && lv[p] != lv[p + 1]) e += potts(s, lambda, v, p, 1);
                if (y + 1 < H && lv[p] != lv[p + W]) e += potts(s, lambda, v, p, 2);
            }
    }
    return e;
}

#define TRY(call) do { gcut_status rc_ = (call); if (rc_ != GCUT_OK) \
    return gcut__fail(s->msg, rc_, "multicam: move %d: %s", alpha, gcut_energy_errmsg(en)); } while (0)

/* visibility between pixel p (view i) and q (view j) at interaction label l */
static gcut_status vis_pair(gcut_scene *s, int alpha, const int *lab, int i, int j, long p, long q, int l)
{
    gcut_energy *en = s->en;
    gcut_index vp = s->mv[(size_t)i * s->N + p], vq = s->mv[(size_t)j * s->N + q];
    int lp0 = lab[(size_t)i * s->N + p], lq0 = lab[(size_t)j * s->N + q];
    int xp, xq;
    for (xp = 0; xp <= (vp >= 0); xp++)
        for (xq = 0; xq <= (vq >= 0); xq++) {
            int lp = xp ? alpha : lp0, lq = xq ? alpha : lq0;
            if (!((lp == l && lq < l) || (lq == l && lp < l))) continue;
            if (vp >= 0 && vq >= 0) {
                if (xp == xq)
                    return gcut__fail(s->msg, GCUT_EMISUSE, "multicam: internal: visibility forbids (%d,%d)", xp, xq);
                TRY(gcut_energy_add_hard2(en, vp, vq, xp, xq));
            } else if (vp >= 0) {
                TRY(gcut_energy_add_hard1(en, vp, xp));
            } else if (vq >= 0) {
                TRY(gcut_energy_add_hard1(en, vq, xq));
            } else {
                return gcut__fail(s->msg, GCUT_EMISUSE, "multicam: internal: initial configuration violates visibility");
            }
        }
    return GCUT_OK;
}

gcut_status gcut__mc_build(gcut_scene *s, int alpha, const int *lab)
{
    gcut_energy *en = s->en;
    gcut_index nv = 0;
    long p, NT = (long)s->nv * s->N;
    int k, W = s->W;
    double t[4];
    if (s->mv == NULL) {
        s->mv = (gcut_index *)gcut__alloc(&s->mem, sizeof(gcut_index) * (size_t)NT);
        if (s->mv == NULL) return gcut__fail(s->msg, GCUT_ENOMEM, "multicam: out of memory");
    }
    gcut_energy_reset(en);
    for (p = 0; p < NT; p++) s->mv[p] = lab[p] != alpha ? nv++ : -1;
    TRY(gcut_energy_add_vars(en, nv, NULL));
    /* data */
    for (k = 0; k < s->npairs; k++) {
        int i = s->pv[k][0], j = s->pv[k][1];
        const int *li = lab + (size_t)i * s->N, *lj = lab + (size_t)j * s->N;
        const gcut_index *mi = s->mv + (size_t)i * s->N, *mj = s->mv + (size_t)j * s->N;
        int da = gcut__scene_delta(s, i, j, alpha);
        for (p = 0; p < s->N; p++) {
            int xx = (int)(p % W), l = li[p], xq;
            long q;
            double Dv;
            /* l = alpha */
            xq = xx + da;
            if (xq >= 0 && xq < W && MCOST(s, k, alpha, p) >= 0 &&
                (Dv = dterm(s, MCOST(s, k, alpha, p))) != 0.0) {
                q = p - xx + xq;
                if (mi[p] >= 0 && mj[q] >= 0) {
                    t[0] = t[1] = t[2] = 0.0; t[3] = Dv;
                    TRY(gcut_energy_add_term2(en, mi[p], mj[q], t));
                } else if (mi[p] >= 0) TRY(gcut_energy_add_term1(en, mi[p], 0.0, Dv));
                else if (mj[q] >= 0) TRY(gcut_energy_add_term1(en, mj[q], 0.0, Dv));
                else TRY(gcut_energy_add_constant(en, Dv));
            }
            /* l = current label of p (and of its partner), != alpha */
            if (l == alpha) continue;
            xq = xx + gcut__scene_delta(s, i, j, l);
            if (xq < 0 || xq >= W || MCOST(s, k, l, p) < 0) continue;
            q = p - xx + xq;
            if (lj[q] != l || (Dv = dterm(s, MCOST(s, k, l, p))) == 0.0) continue;
            t[0] = Dv; t[1] = t[2] = t[3] = 0.0;
            TRY(gcut_energy_add_term2(en, mi[p], mj[q], t));
        }
    }
    /* Potts smoothness in every view */
    TRY(gcut__mc_add_potts(s, lab, s->lambda));
    return gcut__mc_add_vis(s, alpha, lab);
}

/* A failing gcut_energy call's status is returned as it is: the caller's TRY words
 * the message (the model's name and the move). */
gcut_status gcut__mc_add_potts(gcut_scene *s, const int *lab, double lambda)
{
    gcut_energy *en = s->en;
    long p;
    int v, x, y, m, W = s->W, H = s->H;
    double t[4];
    gcut_status rc;
    for (v = 0; v < s->nv; v++) {
        const int *lv = lab + (size_t)v * s->N;
        const gcut_index *mvv = s->mv + (size_t)v * s->N;
        for (y = 0; y < H; y++)
            for (x = 0; x < W; x++) {
                p = (long)y * W + x;
                for (m = 1; m <= 2; m++) {
                    long p2;
                    double U;
                    if (m == 1) { if (x + 1 >= W) continue; p2 = p + 1; }
                    else { if (y + 1 >= H) continue; p2 = p + W; }
                    U = potts(s, lambda, v, p, m);
                    rc = GCUT_OK;
                    if (mvv[p] >= 0 && mvv[p2] >= 0) {
                        t[0] = lv[p] != lv[p2] ? U : 0.0; t[1] = t[2] = U; t[3] = 0.0;
                        rc = gcut_energy_add_term2(en, mvv[p], mvv[p2], t);
                    } else if (mvv[p] >= 0) {
                        rc = gcut_energy_add_term1(en, mvv[p], U, 0.0);
                    } else if (mvv[p2] >= 0) {
                        rc = gcut_energy_add_term1(en, mvv[p2], U, 0.0);
                    }
                    if (rc != GCUT_OK) return rc;
                }
            }
    }
    return GCUT_OK;
}

/* visibility on the interactions with a label p or q can take in this move */
gcut_status gcut__mc_add_vis(gcut_scene *s, int alpha, const int *lab)
{
    long p;
    int k, W = s->W;
    gcut_status rc;
    for (k = 0; k < s->npairs; k++) {
        int i = s->pv[k][0], j = s->pv[k][1];
        const int *li = lab + (size_t)i * s->N, *lj = lab + (size_t)j * s->N;
        for (p = 0; p < s->N; p++) {
            int xx = (int)(p % W), ls[2], a;
            ls[0] = li[p]; ls[1] = alpha;
            for (a = 0; a < 2; a++) {
                int xq;
                if (a == 1 && ls[1] == ls[0]) continue;
                xq = xx + gcut__scene_delta(s, i, j, ls[a]);
                if (xq < 0 || xq >= W) continue;
                if ((rc = vis_pair(s, alpha, lab, i, j, p, p - xx + xq, ls[a])) != GCUT_OK) return rc;
            }
            /* p as a pixel q of view j */
            ls[0] = lj[p];
            for (a = 0; a < 2; a++) {
                int xp;
                if (a == 1 && ls[1] == ls[0]) continue;
                xp = xx - gcut__scene_delta(s, i, j, ls[a]);
                if (xp < 0 || xp >= W) continue;
                if ((rc = vis_pair(s, alpha, lab, i, j, p - xx + xp, p, ls[a])) != GCUT_OK) return rc;
            }
        }
    }
    return GCUT_OK;
}

gcut_status gcut_scene_multicam(gcut_scene *s, int *labels, double *energy)
{
    double t0, E, Enew, tm;
    int cyc, maxcyc, i, changed, *nw = NULL, init, cancelled = 0;
    long p, NT, move = 0, last_change = -1, *done_at = NULL;
    gcut_status rc;
    if (s == NULL) return GCUT_EINVAL;
    if (s->running) return gcut__scene_refuse_running(s, "gcut_scene_multicam");
    if (labels == NULL) return gcut__fail(s->msg, GCUT_EINVAL, "multicam: labels is NULL");
    if (s->opt_algorithm == 12) return gcut_scene_multicam12(s, labels, NULL, energy);
    t0 = gcut__seconds();
    NT = (long)s->nv * s->N;
    s->st_moves = s->st_maxflow = 0;
    rc = gcut__scene_prepare(s, s->opt_pairs < 0 ? GCUT_PAIRS_ADJACENT : (int)s->opt_pairs, 30.0, 5.0);
    if (rc != GCUT_OK) return rc;
    nw = (int *)gcut__alloc(&s->mem, sizeof(int) * (size_t)NT);
    done_at = (long *)gcut__alloc(&s->mem, sizeof(long) * (size_t)s->D);
    if (nw == NULL || done_at == NULL) { rc = gcut__fail(s->msg, GCUT_ENOMEM, "multicam: out of memory"); goto out; }
    for (i = 0; i < s->D; i++) done_at[i] = -1;
    init = s->opt_init < 0 ? 0 : (int)s->opt_init;
    for (p = 0; p < NT; p++) labels[p] = init;
    E = gcut__mc_energy(s, labels);
    maxcyc = s->opt_cycles < 0 ? 3 : (int)s->opt_cycles;
    for (cyc = 0; maxcyc == 0 || cyc < maxcyc; cyc++) {
        changed = 0;
        for (i = 0; i < s->D; i++) {
            int alpha = s->order[i];
            if (done_at[alpha] >= 0 && last_change <= done_at[alpha]) continue;
            done_at[alpha] = move++;
            if ((rc = gcut__mc_build(s, alpha, labels)) != GCUT_OK) goto out;
            tm = gcut__seconds();
            rc = gcut_energy_minimize(s->en, 0, NULL);
            s->st_maxflow += gcut__seconds() - tm;
            s->st_moves++;
            if (rc != GCUT_OK) { rc = gcut__fail(s->msg, rc, "multicam: move %d: %s", alpha, gcut_energy_errmsg(s->en)); goto out; }
            for (p = 0; p < NT; p++)
                nw[p] = (s->mv[p] >= 0 && gcut_energy_value(s->en, s->mv[p]) == 1) ? alpha : labels[p];
            Enew = gcut__mc_energy(s, nw);
            if (Enew < E - 1e-9 * (E < 0 ? -E : E)) {
                memcpy(labels, nw, sizeof(int) * (size_t)NT);
                E = Enew;
                changed = 1;
                last_change = done_at[alpha];
            }
            if (gcut__scene_report(s, cyc + 1, alpha, E)) { cancelled = 1; break; }
        }
        s->st_cycles = cyc + 1;
        if (cancelled || !changed || cyc > 100) break;
    }
    s->st_energy = E;
    if (energy) *energy = E;
    rc = cancelled ? gcut__fail(s->msg, GCUT_ECANCELLED, "multicam: cancelled by the progress callback")
                   : GCUT_OK;
out:
    gcut__free(&s->mem, nw, sizeof(int) * (size_t)NT);
    gcut__free(&s->mem, done_at, sizeof(long) * (size_t)s->D);
    s->st_seconds = gcut__seconds() - t0;
    return rc;
}
