/*
 * spec_run.c -- optimizing a built spec: the binary model as one s-t min cut
 * (Greig-Porteous-Seheult 1989; Boykov-Jolly 2001, thesis sec. 5.3.4: hard seeds
 * as infinite t-links), labeling models through the gcut_mrf optimizers.
 */
#include <string.h>
#include <math.h>
#include "spec_internal.h"

/* The run options that stop a run early (GCUT_SPEC_RUN_MAX_MOVES, _TOLERANCE)
 * act through the optimizer's progress callback, which is called after every
 * move with the energy; the user's callback (gcut_spec_set_progress) is called
 * first and keeps its meaning (non-zero: cancel, GCUT_ECANCELLED). */
#define STOP_WINDOW GCUT_SPEC_MAX_LABELS
typedef struct stopper {
    gcut_progress_fn fn; void *ud;   /* the user's callback, or NULL        */
    double max_moves, tol;
    int window;                      /* moves per tolerance window (L)      */
    double moves;
    double E0;                       /* energy before the first move        */
    double ring[STOP_WINDOW];        /* energies after the last moves       */
    int user_cancel, stopped;
} stopper;

static int stop_cb(void *ud, int cycle, int label, double energy)
{
    stopper *c = (stopper *)ud;
    long k;
    if (c->fn != NULL && c->fn(c->ud, cycle, label, energy) != 0) {
        c->user_cancel = 1;
        return 1;
    }
    k = (long)c->moves;
    c->moves += 1;
    if (c->tol > 0 && c->window > 0) {
        /* energy one window ago: the start energy for the first window */
        double before = k >= c->window ? c->ring[k % c->window] : c->E0;
        c->ring[k % c->window] = energy;
        if (k + 1 >= c->window && before - energy < c->tol * fabs(energy)) {
            c->stopped = 1;
            return 1;
        }
    }
    if (c->max_moves > 0 && c->moves >= c->max_moves) {
        c->stopped = 1;
        return 1;
    }
    return 0;
}

/* Binary energy E(x) = sum D_p(x_p) + sum w V(x_p, x_q) with V regular.
 * Node on the sink side <=> x_p = 1.  V = A B / C D (rows x_p, cols x_q) is
 * A + (C-A) x_p + (D-C) x_q + (B+C-A-D) (1-x_p) x_q. */
static gcut_status run_binary(gcut_spec *s, int *labels)
{
    gcut_graph *g = NULL;
    gcut_status st;
    size_t n = s->n_sites, p;
    double *d1 = NULL, *d0 = NULL, A = s->vtab[0], B = s->vtab[1], Cc = s->vtab[2], Dd = s->vtab[3];
    double flow;
    unsigned char *seg = NULL;
    int k;
    gcut_index x, y, z;
    if (n > (size_t)GCUT_INDEX_MAX)
        return gcut__spec_err(s, GCUT_EOVERFLOW, 0, 0, "too many sites for one graph%s", "");
    d0 = (double *)gcut__alloc(&s->mem, n * sizeof(double));
    d1 = (double *)gcut__alloc(&s->mem, n * sizeof(double));
    seg = (unsigned char *)gcut__alloc(&s->mem, n);
    if (d0 == NULL || d1 == NULL || seg == NULL) { st = GCUT_ENOMEM; goto done; }
    for (p = 0; p < n; p++) {
        d0[p] = s->costs[2 * p]; d1[p] = s->costs[2 * p + 1];
        if (s->fixlab[p] == 0) d1[p] = GCUT_INF;
        if (s->fixlab[p] == 1) d0[p] = GCUT_INF;
        if (d0[p] == GCUT_INF && d1[p] == GCUT_INF) {
            st = gcut__spec_err(s, GCUT_EINVAL, 0, 0, "site %lu has infinite cost for both labels",
                                (unsigned long)p);
            goto done;
        }
    }
    st = gcut_graph_create(&g, (gcut_index)n, (gcut_index)(n * (size_t)s->n_off), &s->mem.a);
    if (st != GCUT_OK) goto done;
    st = gcut_graph_add_nodes(g, (gcut_index)n, NULL);
    if (st != GCUT_OK) goto fail;
    for (k = 0; k < s->n_off; k++) {
        int ox = s->offs[3 * k], oy = s->offs[3 * k + 1], oz = s->offs[3 * k + 2];
        const double *wk = s->wts + (size_t)k * n;
        for (z = 0; z < s->D; z++)
            for (y = 0; y < s->H; y++)
                for (x = 0; x < s->W; x++) {
                    size_t pp = ((size_t)z * s->H + y) * (size_t)s->W + x, qq;
                    double w = wk[pp], e;
                    if (w == 0 || x + ox < 0 || x + ox >= s->W || y + oy < 0 || y + oy >= s->H ||
                        z + oz >= s->D) continue;
                    qq = ((size_t)(z + oz) * s->H + (y + oy)) * (size_t)s->W + (x + ox);
                    d1[pp] += w * (Cc - A);
                    d1[qq] += w * (Dd - Cc);
                    e = w * (B + Cc - A - Dd);
                    if (e > 0) {
                        st = gcut_graph_add_edge(g, (gcut_index)pp, (gcut_index)qq, e, 0.0, NULL);
                        if (st != GCUT_OK) goto fail;
                    }
                }
    }
    for (p = 0; p < n; p++) {
        double m = d0[p] < d1[p] ? d0[p] : d1[p];
        double cs = d1[p] - m, ct = d0[p] - m;  /* source edge cut <=> x = 1 */
        if (d1[p] == GCUT_INF) cs = GCUT_INF;
        if (d0[p] == GCUT_INF) ct = GCUT_INF;
        if (cs != 0 || ct != 0) {
            st = gcut_graph_add_tweights(g, (gcut_index)p, cs, ct);
            if (st != GCUT_OK) goto fail;
        }
    }
    st = gcut_graph_maxflow(g, 0, &flow);
    if (st != GCUT_OK) goto fail;
    st = gcut_graph_get_segments(g, seg, n);
    if (st != GCUT_OK) goto fail;
    for (p = 0; p < n; p++) labels[p] = seg[p] == GCUT_SINK ? 1 : 0;
    s->energy = gcut__spec_energy(s, labels);
    s->cycles = 1;
    /* one max-flow: the callback once, when it is done (as roy); non-zero cancels */
    if (s->progress != NULL && s->progress(s->progress_ud, 1, -1, s->energy) != 0)
        st = gcut__spec_err(s, GCUT_ECANCELLED, 0, 0, "run cancelled by the progress callback%s", "");
    goto done;
fail:
    st = gcut__spec_err(s, st, 0, 0, "graph cut: %s", gcut_graph_errmsg(g));
done:
    gcut_graph_free(g);
    gcut__free(&s->mem, d0, n * sizeof(double));
    gcut__free(&s->mem, d1, n * sizeof(double));
    gcut__free(&s->mem, seg, n);
    if (st == GCUT_ENOMEM && s->errmsg[0] == '\0')
        gcut__spec_err(s, st, 0, 0, "out of memory (binary graph)%s", "");
    return st;
}

static gcut_status run_labeling(gcut_spec *s, int *labels, const int *start)
{
    gcut_mrf *m = NULL;
    gcut_status st;
    gcut_index dims[3];
    int offs[3 * 13], n_off, k, j, L = s->L;
    double *w = NULL, v, e;
    size_t n = s->n_sites, nw = 0;
    const double *ro = s->runopt;
    stopper stop;
    int use_stop;
    memset(&stop, 0, sizeof stop);
    dims[0] = s->W; dims[1] = s->H; dims[2] = s->D;
    st = gcut_mrf_create(&m, (gcut_index)n, L, &s->mem.a);
    if (st != GCUT_OK) return gcut__spec_err(s, st, 0, 0, "mrf: %s", gcut_strerror(st));
    st = gcut_mrf_set_data_costs_f(m, s->costs, s->n_costs);
    if (st != GCUT_OK) goto fail;
    if (s->vkind == GCUT_V_POTTS || s->vkind == GCUT_V_LINEAR || s->vkind == GCUT_V_QUADRATIC)
        st = gcut_mrf_set_smooth(m, s->vkind, s->vp0, s->vp1);
    else if (s->vkind == GCUT_V_CONVEX)
        st = gcut_mrf_set_smooth_table(m, GCUT_V_CONVEX, s->vtab, (size_t)L);
    else
        st = gcut_mrf_set_smooth_table(m, GCUT_V_TABLE, s->vtab, (size_t)L * L);
    if (st != GCUT_OK) goto fail;
    /* the mrf's offset order may differ from ours: permute the weight blocks */
    n_off = gcut_grid_offsets(s->nbh, offs);
    if (n_off != s->n_off) {
        st = gcut__spec_err(s, GCUT_EINVAL, 0, 0, "mrf: neighbourhood %d has %d offsets (spec: %d)",
                            s->nbh, n_off, s->n_off);
        gcut_mrf_free(m);
        return st;
    }
    nw = (size_t)n_off * n;
    w = (double *)gcut__alloc(&s->mem, nw * sizeof(double));
    if (w == NULL) { gcut_mrf_free(m); return gcut__spec_err(s, GCUT_ENOMEM, 0, 0, "out of memory (weights)%s", ""); }
    for (k = 0; k < n_off; k++) {
        int found = -1, sign = 1;
        for (j = 0; j < s->n_off; j++) {
            if (offs[3 * k] == s->offs[3 * j] && offs[3 * k + 1] == s->offs[3 * j + 1] &&
                offs[3 * k + 2] == s->offs[3 * j + 2]) { found = j; break; }
            if (offs[3 * k] == -s->offs[3 * j] && offs[3 * k + 1] == -s->offs[3 * j + 1] &&
                offs[3 * k + 2] == -s->offs[3 * j + 2]) { found = j; sign = -1; break; }
        }
        if (found < 0) {
            st = gcut__spec_err(s, GCUT_EINVAL, 0, 0, "mrf: unexpected grid offset%s", "");
            goto out;
        }
        if (sign > 0) memcpy(w + (size_t)k * n, s->wts + (size_t)found * n, n * sizeof(double));
        else {
            /* reversed offset: edge p -> p - o carries the weight of (p - o) -> p */
            int ox = s->offs[3 * found], oy = s->offs[3 * found + 1], oz = s->offs[3 * found + 2];
            gcut_index x, y, z;
            const double *src = s->wts + (size_t)found * n;
            double *dst = w + (size_t)k * n;
            for (z = 0; z < s->D; z++)
                for (y = 0; y < s->H; y++)
                    for (x = 0; x < s->W; x++) {
                        size_t pp = ((size_t)z * s->H + y) * (size_t)s->W + x;
                        gcut_index qx = x - ox, qy = y - oy, qz = z - oz;
                        dst[pp] = (qx < 0 || qx >= s->W || qy < 0 || qy >= s->H || qz < 0 || qz >= s->D) ? 0 :
                                  src[((size_t)qz * s->H + qy) * (size_t)s->W + qx];
                    }
        }
    }
    st = gcut_mrf_set_grid(m, dims, s->nbh, w, nw);
    if (st != GCUT_OK) goto fail;
    /* cycles: the warm-run option, the run option, or the spec's */
    if (start != NULL && ro[GCUT_SPEC_RUN_WARM_CYCLES] >= 0) v = ro[GCUT_SPEC_RUN_WARM_CYCLES];
    else if (ro[GCUT_SPEC_RUN_CYCLES] >= 0) v = ro[GCUT_SPEC_RUN_CYCLES];
    else if (s->opt_cycles) {
        if ((st = gcut__eval_scalar(s, s->opt_cycles, CTX_CONST, &v)) != GCUT_OK) goto out;
    } else v = -1;
    if (v >= 0 && (st = gcut_mrf_set_option(m, GCUT_MRF_MAX_CYCLES, v)) != GCUT_OK) goto fail;
    if (ro[GCUT_SPEC_RUN_SEED] >= 0) v = ro[GCUT_SPEC_RUN_SEED];
    else if (s->opt_seed) {
        if ((st = gcut__eval_scalar(s, s->opt_seed, CTX_CONST, &v)) != GCUT_OK) goto out;
    } else v = -1;
    if (v >= 0 && (st = gcut_mrf_set_option(m, GCUT_MRF_SEED, v)) != GCUT_OK) goto fail;
    if (s->fallback != GCUT_FALLBACK_NONE &&
        (st = gcut_mrf_set_option(m, GCUT_MRF_FALLBACK, s->fallback)) != GCUT_OK) goto fail;
    if (start != NULL && s->optimizer != GCUT_OPT_EXACT &&
        (st = gcut_mrf_set_labels(m, start, n)) != GCUT_OK) goto fail;
    use_stop = s->optimizer != GCUT_OPT_EXACT &&
               (ro[GCUT_SPEC_RUN_MAX_MOVES] > 0 || ro[GCUT_SPEC_RUN_TOLERANCE] > 0);
    if (use_stop) {
        stop.fn = s->progress; stop.ud = s->progress_ud;
        stop.max_moves = ro[GCUT_SPEC_RUN_MAX_MOVES];
        stop.tol = ro[GCUT_SPEC_RUN_TOLERANCE];
        stop.window = ro[GCUT_SPEC_RUN_WINDOW] > 0 ? (int)ro[GCUT_SPEC_RUN_WINDOW] : L;
        if (stop.window > STOP_WINDOW) stop.window = STOP_WINDOW;
        if ((st = gcut_mrf_energy(m, &stop.E0)) != GCUT_OK) goto fail;
        if ((st = gcut_mrf_set_progress(m, stop_cb, &stop)) != GCUT_OK) goto fail;
    } else if (s->progress && (st = gcut_mrf_set_progress(m, s->progress, s->progress_ud)) != GCUT_OK)
        goto fail;
    st = gcut_mrf_optimize(m, s->optimizer, &e);
    if (st != GCUT_OK && st != GCUT_ECANCELLED) goto fail;
    if (st == GCUT_ECANCELLED) {
        if (use_stop && !stop.user_cancel) {
            st = GCUT_OK;          /* stopped by a run option: a normal end */
            s->stopped = 1;
        } else
            gcut__spec_err(s, st, 0, 0, "run cancelled by the progress callback%s", "");
    }
    {
        gcut_status s2 = gcut_mrf_get_labels(m, labels, n);
        if (s2 != GCUT_OK) { st = s2; goto fail; }
    }
    if (gcut_mrf_stat(m, GCUT_STAT_CYCLES, &v) == GCUT_OK) s->cycles = v;
    if (gcut_mrf_stat(m, GCUT_STAT_MOVES, &v) == GCUT_OK) s->moves = v;
    s->energy = gcut__spec_energy(s, labels);
    goto out;
fail:
    st = gcut__spec_err(s, st, s->opt_line, s->opt_col, "optimizer: %s", gcut_mrf_errmsg(m));
out:
    gcut__free(&s->mem, w, nw * sizeof(double));
    gcut_mrf_free(m);
    return st;
}

gcut_status gcut__spec_optimize_ex(gcut_spec *s, int *labels, const int *start)
{
    /* the binary model's cut is the global minimum: a start labeling is not needed */
    if (s->model == MODEL_BINARY) return run_binary(s, labels);
    if (s->model == MODEL_LABELING) return run_labeling(s, labels, start);
    if (SPEC_MULTIVIEW(s) && start != NULL)
        return gcut__spec_err(s, GCUT_EUNSUPPORTED, s->model_line, s->model_col,
                              "the multi-view models cannot start from a labeling%s", "");
    if (SPEC_MULTIVIEW(s)) return gcut__spec_views_optimize(s, labels);
    return gcut__spec_err(s, GCUT_EUNSUPPORTED, s->model_line, s->model_col,
                          "this model is not implemented in this build yet%s", "");
}

gcut_status gcut__spec_optimize(gcut_spec *s, int *labels)
{
    return gcut__spec_optimize_ex(s, labels, NULL);
}
