/*
 * model_m12.c -- algorithm I+II of Kolmogorov's thesis: the full energy 4.1
 * of sec. 4.2 (both smoothness terms) minimized by the generalized expansion
 * moves of sec. 4.4 with a binary variable per pixel (x) and per interaction
 * of I^0 u I^alpha (y), each move a regular binary energy through
 * gcut_energy.h.
 *
 * Configuration: f = a label for every pixel of every view (as algorithm I),
 * g = active interactions.  An active interaction <p,q,l> has f(p) = f(q) = l
 * (consistency), so pixel p of view pv[k][0] has at most one active
 * interaction in pair k, the one at l = f(p): act[k*N + p].
 *   E(f,g) = sum_{active} (cost - K)                      (data, D(0) = K dropped)
 *          + sum_{view, p~p'} U1 [f(p) != f(p')]           (Potts, 3 lambda1 / lambda1)
 *          + sum_{i~i'} U2 [g(i) != g(i')]                 (i = <p,q,l>, i' = <p',q',l>,
 *                                                          p~p' in view pv[k][0]; 3 lambda2
 *                                                          when both intensity changes < 8)
 *          + infinity * (visibility violations of algorithm I + inconsistencies)
 * Move on alpha (sec. 4.4): x_p = 1 <=> f'(p) = alpha (pixels at alpha are
 * fixed); y_i for i in I^0 (active, l != alpha): g'(i) = 1 - y_i; y_i for i in
 * I^alpha: g'(i) = y_i; every other interaction stays inactive.  Terms 1-5 of
 * sec. 4.4.1: unary data, Potts on x, [y != y'] on y (unary where the
 * neighbouring interaction stays inactive), visibility on x (shared with
 * algorithm I), consistency forbidding (x_p, y_i) = (1, 0) on I^0 and (0, 1)
 * on I^alpha.  Interactions at alpha with D(1) - D(0) above the sum of their
 * smoothness weights get no variable (inactive in every minimizer of the move;
 * the tests compare with the enumerated full expansion set).
 */
#include <string.h>
#include "model_internal.h"

#define M12COST(s, k, l, p) ((s)->cost[((size_t)(k) * (size_t)(s)->D + (size_t)(l)) * (size_t)(s)->N + (size_t)(p)])
#define M12_THRESH2 8

/* partner q (pixel of view pv[k][1]) of pixel p of view pv[k][0] at label l, -1 none */
static long partner(const gcut_scene *s, int k, int l, long p)
{
    int x = (int)(p % s->W), xq = x + gcut__scene_delta(s, s->pv[k][0], s->pv[k][1], l);
    if (xq < 0 || xq >= s->W || M12COST(s, k, l, p) < 0) return -1;
    return p - x + xq;
}

static double lam1(const gcut_scene *s) { return 0.5 * s->lambda; }
static double lam2(const gcut_scene *s) { return 0.5 * s->lambda; }

/* weight between the interactions of p and p2 (neighbours in view pv[k][0])
 * at label l; -1 when one of them does not exist */
static double U2(const gcut_scene *s, int k, long p, long p2, int l)
{
    long q = partner(s, k, l, p), q2 = partner(s, k, l, p2);
    int a, b;
    if (q < 0 || q2 < 0) return -1.0;
    a = gcut__scene_dI(s, s->pv[k][0], p, p2);
    b = gcut__scene_dI(s, s->pv[k][1], q, q2);
    return (a > b ? a : b) < M12_THRESH2 ? 3.0 * lam2(s) : lam2(s);
}

double gcut__m12_energy(const gcut_scene *s, const int *lab, const unsigned char *act)
{
    double e = 0.0, U;
    long p, N = s->N;
    int k, x, y, m, W = s->W, H = s->H;
    for (p = 0; p < (long)s->nv * N; p++)
        if (lab[p] < 0 || lab[p] >= s->D) return GCUT_INF;
    /* consistency + data */
    for (k = 0; k < s->npairs; k++) {
        const int *li = lab + (size_t)s->pv[k][0] * N, *lj = lab + (size_t)s->pv[k][1] * N;
        const unsigned char *ak = act + (size_t)k * N;
        for (p = 0; p < N; p++) {
            long q;
            if (!ak[p]) continue;
            q = partner(s, k, li[p], p);
            if (q < 0 || lj[q] != li[p]) return GCUT_INF;
            e += (double)M12COST(s, k, li[p], p) - s->K;
        }
    }
    if (gcut__mc_violations(s, lab) > 0) return GCUT_INF;
    /* smoothness on f (Potts, lambda1) */
    e = gcut__mc_potts_energy(s, lab, lam1(s), e);
    /* smoothness on g: only labels where one of the two is active matter */
    for (k = 0; k < s->npairs; k++) {
        const int *li = lab + (size_t)s->pv[k][0] * N;
        const unsigned char *ak = act + (size_t)k * N;
        for (y = 0; y < H; y++)
            for (x = 0; x < W; x++)
                for (m = 1; m <= 2; m++) {
                    long p2;
                    p = (long)y * W + x;
                    if (m == 1) { if (x + 1 >= W) continue; p2 = p + 1; }
                    else { if (y + 1 >= H) continue; p2 = p + W; }
                    if (ak[p] && ak[p2] && li[p] == li[p2]) continue;
                    if (ak[p] && (U = U2(s, k, p, p2, li[p])) > 0) e += U;
                    if (ak[p2] && (U = U2(s, k, p, p2, li[p2])) > 0) e += U;
                }
    }
    return e;
}

#define TRY(call) do { gcut_status rc_ = (call); if (rc_ != GCUT_OK) \
    return gcut__fail(s->msg, rc_, "multicam I+II: move %d: %s", alpha, gcut_energy_errmsg(en)); } while (0)

gcut_status gcut__m12_build(gcut_scene *s, int alpha, const int *lab, const unsigned char *act)
{
    gcut_energy *en = s->en;
    gcut_index nvar = 0, *y0, *yA;
    long p, N = s->N, NT = (long)s->nv * s->N;
    size_t need = (size_t)s->npairs * (size_t)s->N;
    int k, x, y, m, W = s->W, H = s->H;
    double t[4], U;
    if (s->mv == NULL) {
        s->mv = (gcut_index *)gcut__alloc(&s->mem, sizeof(gcut_index) * (size_t)NT);
        if (s->mv == NULL) return gcut__fail(s->msg, GCUT_ENOMEM, "multicam I+II: out of memory");
    }
    if (s->m12_cap < need) {
        gcut__free(&s->mem, s->m12_y0, sizeof(gcut_index) * s->m12_cap);
        gcut__free(&s->mem, s->m12_yA, sizeof(gcut_index) * s->m12_cap);
        s->m12_cap = 0;
        s->m12_y0 = (gcut_index *)gcut__alloc(&s->mem, sizeof(gcut_index) * need);
        s->m12_yA = (gcut_index *)gcut__alloc(&s->mem, sizeof(gcut_index) * need);
        if (s->m12_y0 == NULL || s->m12_yA == NULL) {
            gcut__free(&s->mem, s->m12_y0, sizeof(gcut_index) * need);
            gcut__free(&s->mem, s->m12_yA, sizeof(gcut_index) * need);
            s->m12_y0 = s->m12_yA = NULL;
            return gcut__fail(s->msg, GCUT_ENOMEM, "multicam I+II: out of memory");
        }
        s->m12_cap = need;
    }
    y0 = s->m12_y0; yA = s->m12_yA;
    gcut_energy_reset(en);
    for (p = 0; p < NT; p++) s->mv[p] = lab[p] != alpha ? nvar++ : -1;
    for (k = 0; k < s->npairs; k++) {
        const int *li = lab + (size_t)s->pv[k][0] * N;
        for (p = 0; p < N; p++) {
            size_t kp = (size_t)k * N + (size_t)p;
            y0[kp] = (act[kp] && li[p] != alpha) ? nvar++ : -1;
            yA[kp] = -1;
            if (partner(s, k, alpha, p) >= 0) {
                /* an interaction whose D(1) - D(0) exceeds the sum of its smoothness
                 * weights is inactive in every minimizer of the move (switching it off
                 * is always feasible and lowers the energy): fixed at 0, no variable */
                double Dv = (double)M12COST(s, k, alpha, p) - s->K, sw = 0.0, U;
                int xx = (int)(p % W), yy = (int)(p / W);
                if (Dv > 0) {
                    if (xx + 1 < W && (U = U2(s, k, p, p + 1, alpha)) > 0) sw += U;
                    if (xx > 0 && (U = U2(s, k, p - 1, p, alpha)) > 0) sw += U;
                    if (yy + 1 < H && (U = U2(s, k, p, p + W, alpha)) > 0) sw += U;
                    if (yy > 0 && (U = U2(s, k, p - W, p, alpha)) > 0) sw += U;
                }
                if (Dv <= sw) yA[kp] = nvar++;
                else s->st_pruned++;
            }
        }
    }
    TRY(gcut_energy_add_vars(en, nvar, NULL));
    for (k = 0; k < s->npairs; k++) {
        int i = s->pv[k][0], j = s->pv[k][1];
        const int *li = lab + (size_t)i * N;
        const gcut_index *mi = s->mv + (size_t)i * N, *mj = s->mv + (size_t)j * N;
        const gcut_index *y0k = y0 + (size_t)k * N, *yAk = yA + (size_t)k * N;
        /* 1. data and 5. consistency */
        for (p = 0; p < N; p++) {
            long q;
            if (y0k[p] >= 0) {
                q = partner(s, k, li[p], p);
                TRY(gcut_energy_add_term1(en, y0k[p], (double)M12COST(s, k, li[p], p) - s->K, 0.0));
                TRY(gcut_energy_add_hard2(en, mi[p], y0k[p], 1, 0));
                TRY(gcut_energy_add_hard2(en, mj[q], y0k[p], 1, 0));
            }
            if (yAk[p] >= 0) {
                q = partner(s, k, alpha, p);
                TRY(gcut_energy_add_term1(en, yAk[p], 0.0, (double)M12COST(s, k, alpha, p) - s->K));
                if (mi[p] >= 0) TRY(gcut_energy_add_hard2(en, mi[p], yAk[p], 0, 1));
                if (mj[q] >= 0) TRY(gcut_energy_add_hard2(en, mj[q], yAk[p], 0, 1));
            }
        }
        /* 3. smoothness on g */
        for (y = 0; y < H; y++)
            for (x = 0; x < W; x++)
                for (m = 1; m <= 2; m++) {
                    long p2;
                    int la, lb;
                    p = (long)y * W + x;
                    if (m == 1) { if (x + 1 >= W) continue; p2 = p + 1; }
                    else { if (y + 1 >= H) continue; p2 = p + W; }
                    if ((yAk[p] >= 0 || yAk[p2] >= 0) && (U = U2(s, k, p, p2, alpha)) > 0) {
                        t[0] = t[3] = 0.0; t[1] = t[2] = U;
                        if (yAk[p] >= 0 && yAk[p2] >= 0) TRY(gcut_energy_add_term2(en, yAk[p], yAk[p2], t));
                        else if (yAk[p] >= 0) TRY(gcut_energy_add_term1(en, yAk[p], 0.0, U));  /* p2's fixed at 0 */
                        else TRY(gcut_energy_add_term1(en, yAk[p2], 0.0, U));
                    }
                    la = y0k[p] >= 0 ? li[p] : -1;
                    lb = y0k[p2] >= 0 ? li[p2] : -1;
                    if (la >= 0 && la == lb) {
                        if ((U = U2(s, k, p, p2, la)) > 0) {
                            t[0] = t[3] = 0.0; t[1] = t[2] = U;
                            TRY(gcut_energy_add_term2(en, y0k[p], y0k[p2], t));
                        }
                        continue;
                    }
                    /* the neighbour's interaction at that label stays inactive */
                    if (la >= 0 && (U = U2(s, k, p, p2, la)) > 0) TRY(gcut_energy_add_term1(en, y0k[p], U, 0.0));
                    if (lb >= 0 && (U = U2(s, k, p, p2, lb)) > 0) TRY(gcut_energy_add_term1(en, y0k[p2], U, 0.0));
                }
    }
    /* 2. Potts smoothness on f (lambda1) */
    TRY(gcut__mc_add_potts(s, lab, lam1(s)));
    /* 4. visibility on f (the same as algorithm I) */
    return gcut__mc_add_vis(s, alpha, lab);
}

void gcut__m12_decode(const gcut_scene *s, int alpha, const int *lab, const unsigned char *act,
                      const unsigned char *val, int *nlab, unsigned char *nact)
{
    long p, N = s->N, NT = (long)s->nv * s->N;
    int k;
    for (p = 0; p < NT; p++) nlab[p] = (s->mv[p] >= 0 && val[s->mv[p]]) ? alpha : lab[p];
    for (k = 0; k < s->npairs; k++) {
        const int *ni = nlab + (size_t)s->pv[k][0] * N;
        for (p = 0; p < N; p++) {
            size_t kp = (size_t)k * N + (size_t)p;
            if (ni[p] == alpha)
                nact[kp] = (unsigned char)(s->m12_yA[kp] >= 0 && val[s->m12_yA[kp]]);
            else
                nact[kp] = (unsigned char)(act[kp] && s->m12_y0[kp] >= 0 && !val[s->m12_y0[kp]]);
        }
    }
}

gcut_status gcut_scene_multicam12(gcut_scene *s, int *labels, unsigned char *active, double *energy)
{
    double t0, E, Enew, tm;
    int cyc, maxcyc, i, changed, *nw = NULL, init, cancelled = 0;
    long p, NT, move = 0, last_change = -1, *done_at = NULL;
    size_t NA = 0, nvar;
    unsigned char *act = NULL, *nact = NULL, *val = NULL;
    size_t val_cap = 0;
    gcut_status rc;
    if (s == NULL) return GCUT_EINVAL;
    if (s->running) return gcut__scene_refuse_running(s, "gcut_scene_multicam12");
    if (labels == NULL) return gcut__fail(s->msg, GCUT_EINVAL, "multicam I+II: labels is NULL");
    t0 = gcut__seconds();
    NT = (long)s->nv * s->N;
    s->st_moves = s->st_maxflow = 0;
    s->st_pruned = 0;
    rc = gcut__scene_prepare(s, s->opt_pairs < 0 ? GCUT_PAIRS_ADJACENT : (int)s->opt_pairs, 30.0, 5.0);
    if (rc != GCUT_OK) return rc;
    NA = (size_t)s->npairs * (size_t)s->N;
    nw = (int *)gcut__alloc(&s->mem, sizeof(int) * (size_t)NT);
    done_at = (long *)gcut__alloc(&s->mem, sizeof(long) * (size_t)s->D);
    act = (unsigned char *)gcut__alloc(&s->mem, NA);
    nact = (unsigned char *)gcut__alloc(&s->mem, NA);
    if (nw == NULL || done_at == NULL || act == NULL || nact == NULL) {
        rc = gcut__fail(s->msg, GCUT_ENOMEM, "multicam I+II: out of memory");
        goto out;
    }
    for (i = 0; i < s->D; i++) done_at[i] = -1;
    init = s->opt_init < 0 ? 0 : (int)s->opt_init;
    for (p = 0; p < NT; p++) labels[p] = init;
    memset(act, 0, NA);
    E = gcut__m12_energy(s, labels, act);
    maxcyc = s->opt_cycles < 0 ? 3 : (int)s->opt_cycles;
    for (cyc = 0; maxcyc == 0 || cyc < maxcyc; cyc++) {
        changed = 0;
        for (i = 0; i < s->D; i++) {
            int alpha = s->order[i];
            if (done_at[alpha] >= 0 && last_change <= done_at[alpha]) continue;
            done_at[alpha] = move++;
            if ((rc = gcut__m12_build(s, alpha, labels, act)) != GCUT_OK) goto out;
            tm = gcut__seconds();
            rc = gcut_energy_minimize(s->en, 0, NULL);
            s->st_maxflow += gcut__seconds() - tm;
            s->st_moves++;
            if (rc != GCUT_OK) {
                rc = gcut__fail(s->msg, rc, "multicam I+II: move %d: %s", alpha, gcut_energy_errmsg(s->en));
                goto out;
            }
            nvar = (size_t)gcut_energy_var_count(s->en);
            if (nvar > val_cap) {
                gcut__free(&s->mem, val, val_cap);
                val_cap = 0;
                val = (unsigned char *)gcut__alloc(&s->mem, nvar);
                if (val == NULL) { rc = gcut__fail(s->msg, GCUT_ENOMEM, "multicam I+II: out of memory"); goto out; }
                val_cap = nvar;
            }
            if (nvar > 0 && (rc = gcut_energy_get_values(s->en, val, nvar)) != GCUT_OK) {
                rc = gcut__fail(s->msg, rc, "multicam I+II: move %d: %s", alpha, gcut_energy_errmsg(s->en));
                goto out;
            }
            gcut__m12_decode(s, alpha, labels, act, val, nw, nact);
            Enew = gcut__m12_energy(s, nw, nact);
            if (Enew < E - 1e-9 * (E < 0 ? -E : E)) {
                memcpy(labels, nw, sizeof(int) * (size_t)NT);
                memcpy(act, nact, NA);
                E = Enew;
                changed = 1;
                last_change = done_at[alpha];
            }
            if (gcut__scene_report(s, cyc + 1, alpha, E)) { cancelled = 1; break; }
        }
        s->st_cycles = cyc + 1;
        if (cancelled || !changed || cyc > 100) break;
    }
    if (active) memcpy(active, act, NA);
    s->st_energy = E;
    if (energy) *energy = E;
    rc = cancelled ? gcut__fail(s->msg, GCUT_ECANCELLED, "multicam I+II: cancelled by the progress callback")
                   : GCUT_OK;
out:
    gcut__free(&s->mem, nw, sizeof(int) * (size_t)NT);
    gcut__free(&s->mem, done_at, sizeof(long) * (size_t)s->D);
    gcut__free(&s->mem, act, NA);
    gcut__free(&s->mem, nact, NA);
    gcut__free(&s->mem, val, val_cap);
    s->st_seconds = gcut__seconds() - t0;
    return rc;
}
