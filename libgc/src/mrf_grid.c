/*
 * mrf_grid.c -- grid fast path for alpha-expansion: the move graph of a site grid
 * (N4/N8 in 2-D, N6/N18/N26 in 3-D, set by gcut_mrf_set_grid) solved by a
 * Boykov-Kolmogorov max-flow (thesis ch. 5, sec. 5.2: two search trees grown
 * from the terminals, augmentation, adoption of orphans with the TS/DIST
 * distance heuristic) written for implicit grid arcs.
 *
 * Why a separate solver: on a grid every node's neighbours are fixed offsets, so
 * the graph needs no adjacency lists and no per-move finalisation.  The sites
 * live in a grid padded by one node on every side (padding nodes are isolated:
 * no terminal capacity, no arc capacity), so a neighbour index is always valid
 * memory and no bounds test is needed in the inner loops.  Arc residuals are
 * rc[d*np + P] for the arc P -> P + off[d], directions d < K forward (the grid
 * offsets), d >= K their opposites; the sister of (P, d) is (P + off[d], opp(d)).
 * Every move overwrites every in-grid arc, so nothing is reallocated between moves.
 *
 * The binary move energy is the one of mrf_move.c (x = 1: take alpha = sink
 * side; pair terms split symmetrically into C/2 both ways).  Sites already labelled
 * alpha are isolated nodes.  E_new = constant + max-flow value.
 */
#include <string.h>
#include <math.h>
#include "gcut_internal.h"
#include "mrf_internal.h"

/* bytes for the per-label residual graphs (flow recycling); above it, no recycling */
#define GCUT__RECYCLE_BUDGET 2147483648.0

#define NONE_ (-1)
#define TERM_ (-2)
#define ORPH_ (-3)

typedef struct gnode gnode;
struct gnode {
    double tr;           /* residual terminal capacity: > 0 source, < 0 sink */
    gcut_index nxt;      /* active list link: -1 not queued, self = last */
    int ts, dist;        /* BK timestamp / distance to the terminal */
    signed char par;     /* direction to the parent, or NONE_/TERM_/ORPH_ */
    unsigned char tree;  /* 0 source tree, 1 sink tree */
};

typedef struct gstate {
    double *rc;      /* residual arcs after the last solve of this label */
    struct gnode *nd;/* its nodes: residual terminal capacities and search trees */
    int *f;          /* the labeling that solve was built from */
    double F;        /* its flow (cut identity constant) */
    int valid, time;
} gstate;

struct gcut__gridflow {
    gcut_index W, H, Z;    /* site grid */
    gcut_index Wp, Hp, Zp; /* padded */
    int padz;              /* z is padded (3-D connectivity) */
    size_t np;             /* padded nodes */
    int K, K2;             /* offsets, directions */
    long off[26];          /* padded index offset of each direction */
    int goff[39];          /* the grid offsets (dx,dy,dz) */
    gnode *nd;             /* np nodes */
    double *rc;            /* np * K2 arc residuals, node-major: rc[P*K2 + d] */
    gcut_index *orq;       /* orphan FIFO (ring of np entries) */
    double *rc_shared;     /* arcs when not recycling */
    gnode *nd_shared;      /* nodes when not recycling */
    unsigned char *mark;   /* np: node marked changed (recycling) */
    gcut_index *mlist;     /* marked nodes */
    size_t nm;
    double *du0, *du1;     /* n: old minus new unary parts (recycling) */
    double *u0, *u1;       /* n: old unary costs (recycling) */
    int L, recycle;        /* recycle: one residual graph per label (gstate) */
    gstate *lab;
    double *Dt;            /* L*n data costs, label-major (Dt[l*n + s]); NULL if no room */
    double *Dcur;          /* n: D(s, fc[s]) */
    int *fc;               /* n: labels Dcur was taken for */
    int dt_ok;             /* Dt/Dcur match m->D and fc */
};

static size_t P_of(const gcut__gridflow *g, gcut_index x, gcut_index y, gcut_index z)
{
    gcut_index pz = g->padz ? z + 1 : 0;
    return ((size_t)pz * (size_t)g->Hp + (size_t)(y + 1)) * (size_t)g->Wp + (size_t)(x + 1);
}

void gcut__gridflow_free(gcut_mrf *m)
{
    gcut__gridflow *g = m->gf;
    size_t nrc;
    int l;
    if (g == NULL)
        return;
    nrc = g->np * (size_t)g->K2;
    gcut__free(&m->mem, g->nd_shared, g->np * sizeof(gnode));
    gcut__free(&m->mem, g->rc_shared, nrc * sizeof(double));
    gcut__free(&m->mem, g->orq, 2 * g->np * sizeof(gcut_index));
    gcut__free(&m->mem, g->mark, g->np);
    gcut__free(&m->mem, g->mlist, g->np * sizeof(gcut_index));
    gcut__free(&m->mem, g->du0, (size_t)m->n * sizeof(double));
    gcut__free(&m->mem, g->du1, (size_t)m->n * sizeof(double));
    gcut__free(&m->mem, g->Dt, (size_t)m->n * (size_t)m->L * sizeof(double));
    gcut__free(&m->mem, g->Dcur, (size_t)m->n * sizeof(double));
    gcut__free(&m->mem, g->fc, (size_t)m->n * sizeof(int));
    if (g->lab != NULL) {
        for (l = 0; l < g->L; l++) {
            gcut__free(&m->mem, g->lab[l].rc, nrc * sizeof(double));
            gcut__free(&m->mem, g->lab[l].nd, g->np * sizeof(gnode));
            gcut__free(&m->mem, g->lab[l].f, (size_t)m->n * sizeof(int));
        }
        gcut__free(&m->mem, g->lab, (size_t)g->L * sizeof(gstate));
    }
    gcut__free(&m->mem, g, sizeof(*g));
    m->gf = NULL;
}

/* Forget the recycled residual graphs (start of every optimize: costs, labels or
 * options may have changed since). */
void gcut__gridflow_invalidate(gcut_mrf *m)
{
    int l;
    if (m->gf == NULL)
        return;
    m->gf->dt_ok = 0;
    if (m->gf->lab == NULL)
        return;
    for (l = 0; l < m->gf->L; l++)
        m->gf->lab[l].valid = 0;
}

static gcut_status gf_create(gcut_mrf *m)
{
    gcut__gridflow *g;
    int k;
    double npd, per;
    if (m->gf != NULL)
        return GCUT_OK;
    g = (gcut__gridflow *)gcut__alloc(&m->mem, sizeof(*g));
    if (g == NULL)
        return gcut__fail(m->err, GCUT_ENOMEM, "gcut_mrf_optimize: out of memory (grid graph)");
    memset(g, 0, sizeof(*g));
    g->W = m->dims[0];
    g->H = m->dims[1];
    g->Z = m->dims[2];
    g->Wp = g->W + 2;
    g->Hp = g->H + 2;
    g->padz = !(m->conn == 4 || m->conn == 8); /* 3-D offsets: pad z even if Z == 1 */
    g->Zp = g->padz ? g->Z + 2 : 1;
    npd = (double)g->Wp * (double)g->Hp * (double)g->Zp;
    g->K = gcut_grid_offsets(m->conn, g->goff);
    g->K2 = 2 * g->K;
    if (npd > (double)GCUT_INDEX_MAX || npd * g->K2 * 8.0 > 1e18) {
        gcut__free(&m->mem, g, sizeof(*g));
        return gcut__fail(m->err, GCUT_EOVERFLOW, "gcut_mrf_optimize: grid too large");
    }
    g->np = (size_t)npd;
    for (k = 0; k < g->K; k++) {
        long o = (long)g->goff[3 * k] + (long)g->goff[3 * k + 1] * (long)g->Wp +
                 (long)g->goff[3 * k + 2] * (long)g->Wp * (long)g->Hp;
        g->off[k] = o;
        g->off[k + g->K] = -o;
    }
    g->L = m->L;
    /* recycle flows and trees when one residual graph per label fits the budget */
    per = (double)g->np * ((double)g->K2 * 8.0 + (double)sizeof(gnode)) + (double)m->n * 4.0;
    g->recycle = m->reuse && per * (double)m->L <= GCUT__RECYCLE_BUDGET;
    g->orq = (gcut_index *)gcut__alloc(&m->mem, 2 * g->np * sizeof(gcut_index));
    if (g->recycle) {
        g->lab = (gstate *)gcut__alloc(&m->mem, (size_t)m->L * sizeof(gstate));
        if (g->lab != NULL)
            memset(g->lab, 0, (size_t)m->L * sizeof(gstate));
        g->mark = (unsigned char *)gcut__alloc(&m->mem, g->np);
        g->mlist = (gcut_index *)gcut__alloc(&m->mem, g->np * sizeof(gcut_index));
        g->du0 = (double *)gcut__alloc(&m->mem, (size_t)m->n * sizeof(double));
        g->du1 = (double *)gcut__alloc(&m->mem, (size_t)m->n * sizeof(double));
    } else {
        g->nd_shared = (gnode *)gcut__alloc(&m->mem, g->np * sizeof(gnode));
    }
    m->gf = g;
    if (g->orq == NULL ||
        (g->recycle && (g->lab == NULL || g->mark == NULL || g->mlist == NULL || g->du0 == NULL ||
                        g->du1 == NULL)) ||
        (!g->recycle && g->nd_shared == NULL)) {
        gcut__gridflow_free(m);
        return gcut__fail(m->err, GCUT_ENOMEM, "gcut_mrf_optimize: out of memory (grid graph of "
                          "%lu nodes)", (unsigned long)npd);
    }
    if (g->recycle)
        memset(g->mark, 0, g->np);
    else
        memset(g->nd_shared, 0, g->np * sizeof(gnode));
    g->nm = 0;
    /* optional label-major data costs (contiguous reads per move); without them
     * the site-major costs are read directly */
    g->Dt = (double *)gcut__alloc(&m->mem, (size_t)m->n * (size_t)m->L * sizeof(double));
    g->Dcur = (double *)gcut__alloc(&m->mem, (size_t)m->n * sizeof(double));
    g->fc = (int *)gcut__alloc(&m->mem, (size_t)m->n * sizeof(int));
    if (g->Dt == NULL || g->Dcur == NULL || g->fc == NULL) {
        gcut__free(&m->mem, g->Dt, (size_t)m->n * (size_t)m->L * sizeof(double));
        gcut__free(&m->mem, g->Dcur, (size_t)m->n * sizeof(double));
        gcut__free(&m->mem, g->fc, (size_t)m->n * sizeof(int));
        g->Dt = g->Dcur = NULL;
        g->fc = NULL;
    }
    return GCUT_OK;
}

/* ---- Boykov-Kolmogorov on the implicit grid ------------------------------------ */

typedef struct bk {
    gcut__gridflow *g;
    gnode *nd;
    double *rc;
    const long *off;
    int K, K2;
    gcut_index qh, qt;   /* active list head/tail (-1 empty) */
    size_t oh, ot, on;   /* orphan ring: head, tail, count */
    int time;
    double flow;
} bk;

#define RC(x, d) rc[(size_t)(x) * (size_t)K2 + (size_t)(d)]
#define OPP(d) ((d) < K ? (d) + K : (d) - K)

static void act(bk *b, gcut_index p)
{
    gnode *nd = b->nd;
    if (nd[p].nxt != -1)
        return;
    nd[p].nxt = p;
    if (b->qt >= 0)
        nd[b->qt].nxt = p;
    else
        b->qh = p;
    b->qt = p;
}

static gcut_index pop_active(bk *b)
{
    gnode *nd = b->nd;
    gcut_index p = b->qh;
    if (p < 0)
        return -1;
    b->qh = nd[p].nxt == p ? -1 : nd[p].nxt;
    if (b->qh < 0)
        b->qt = -1;
    nd[p].nxt = -1;
    return p;
}

static void orphan(bk *b, gcut_index p)
{
    b->nd[p].par = ORPH_;
    b->g->orq[b->ot] = p;
    b->ot = b->ot + 1 == 2 * b->g->np ? 0 : b->ot + 1;
    b->on++;
}

/* augment along s-path .. sp -(d)-> tp .. t-path */
static void augment(bk *b, gcut_index sp, gcut_index tp, int d)
{
    gnode *nd = b->nd;
    double *rc = b->rc;
    const long *off = b->off;
    const int K = b->K, K2 = b->K2;
    double cap = RC(sp, d);
    gcut_index x;
    int dd;
    for (x = sp; nd[x].par != TERM_; x += off[dd]) {
        dd = nd[x].par;
        if (RC(x + off[dd], OPP(dd)) < cap)
            cap = RC(x + off[dd], OPP(dd));
    }
    if (nd[x].tr < cap)
        cap = nd[x].tr;
    for (x = tp; nd[x].par != TERM_; x += off[dd]) {
        dd = nd[x].par;
        if (RC(x, dd) < cap)
            cap = RC(x, dd);
    }
    if (-nd[x].tr < cap)
        cap = -nd[x].tr;
    RC(sp, d) -= cap;
    RC(tp, OPP(d)) += cap;
    for (x = sp; nd[x].par != TERM_;) {
        gcut_index pa;
        dd = nd[x].par;
        pa = x + off[dd];
        RC(x, dd) += cap;
        if ((RC(pa, OPP(dd)) -= cap) == 0)
            orphan(b, x);
        x = pa;
    }
    if ((nd[x].tr -= cap) == 0)
        orphan(b, x);
    for (x = tp; nd[x].par != TERM_;) {
        gcut_index pa;
        dd = nd[x].par;
        pa = x + off[dd];
        RC(pa, OPP(dd)) += cap;
        if ((RC(x, dd) -= cap) == 0)
            orphan(b, x);
        x = pa;
    }
    if ((nd[x].tr += cap) == 0)
        orphan(b, x);
    b->flow += cap;
}

#define BIGD 0x3fffffff

static void adopt(bk *b, gcut_index x)
{
    gnode *nd = b->nd;
    double *rc = b->rc;
    const long *off = b->off;
    const int K = b->K, K2 = b->K2, t = nd[x].tree, T = b->time;
    int d, best = -1, bestd = BIGD;
    if (nd[x].par != ORPH_)
        return; /* re-rooted after it was queued (bk_resume) */
    for (d = 0; d < K2; d++) {
        gcut_index q = x + off[d], j;
        int steps;
        if (nd[q].par == NONE_ || nd[q].tree != t)
            continue;
        if (t == 0 ? !(RC(q, OPP(d)) > 0) : !(RC(x, d) > 0))
            continue;
        steps = 0;
        j = q;
        for (;;) {
            int a;
            if (nd[j].ts == T) {
                steps += nd[j].dist;
                break;
            }
            a = nd[j].par;
            steps++;
            if (a == TERM_) {
                nd[j].ts = T;
                nd[j].dist = 1;
                break;
            }
            if (a == ORPH_) {
                steps = BIGD;
                break;
            }
            j += off[a];
        }
        if (steps < BIGD) {
            int s2 = steps;
            if (steps < bestd) {
                bestd = steps;
                best = d;
            }
            for (j = q; nd[j].ts != T; j += off[nd[j].par]) {
                nd[j].ts = T;
                nd[j].dist = s2--;
            }
        }
    }
    if (best >= 0) {
        nd[x].par = (signed char)best;
        nd[x].ts = T;
        nd[x].dist = bestd + 1;
        return;
    }
    /* no parent: x becomes free; its neighbours may grow into it again.  With
     * reused trees (bk_resume) a neighbour of the other tree may also have a
     * residual arc towards x that nobody has scanned yet: activate it too. */
    for (d = 0; d < K2; d++) {
        gcut_index q = x + off[d];
        int od = OPP(d), a = nd[q].par;
        if (a == NONE_)
            continue;
        if (nd[q].tree == 0 ? RC(q, od) > 0 : RC(x, d) > 0)
            act(b, q);
        if (a == od && nd[q].tree == t)
            orphan(b, q);
    }
    nd[x].par = NONE_;
}

/* Reuse the search trees of the previous solve (Kohli & Torr 2005): only the
 * marked nodes (end points of changed arcs, nodes with a changed terminal
 * capacity) are re-rooted, orphaned or switched to the other tree, and made
 * active; everything else keeps its tree. */
static void bk_resume(bk *b, const gcut_index *mlist, size_t nm, unsigned char *mark)
{
    gnode *nd = b->nd;
    double *rc = b->rc;
    const long *off = b->off;
    const int K = b->K, K2 = b->K2;
    size_t i;
    for (i = 0; i < nm; i++) {
        gcut_index x = mlist[i];
        gnode *v = nd + x;
        int want = v->tr > 0 ? 0 : v->tr < 0 ? 1 : -1;
        mark[x] = 0;
        if (v->par == NONE_) {
            if (want >= 0) {
                v->tree = (unsigned char)want;
                v->par = TERM_;
                v->ts = b->time;
                v->dist = 1;
                act(b, x);
            }
            continue;
        }
        if (v->par == ORPH_ && want < 0) { /* queued orphan: adoption decides */
            act(b, x);
            continue;
        }
        if (want == v->tree) {
            v->par = TERM_;
            v->ts = b->time;
            v->dist = 1;
        } else if (want < 0) {
            int d = v->par;
            if (d == TERM_ ||
                (v->tree == 0 ? !(RC(x + off[d], OPP(d)) > 0) : !(RC(x, d) > 0))) {
                act(b, x);
                orphan(b, x);
                continue;
            }
        } else {
            int d;
            for (d = 0; d < K2; d++) {
                gcut_index q = x + off[d];
                if (nd[q].par == OPP(d) && nd[q].tree == v->tree)
                    orphan(b, q);
            }
            v->tree = (unsigned char)want;
            v->par = TERM_;
            v->ts = b->time;
            v->dist = 1;
        }
        act(b, x);
    }
}

static double bk_maxflow(gcut__gridflow *g, double F0, int reuse, int *time)
{
    bk b;
    const size_t np = g->np;
    const int K = g->K, K2 = g->K2;
    const long *off = g->off;
    double *rc = g->rc;
    gnode *nd = g->nd;
    size_t p;
    b.g = g;
    b.nd = nd;
    b.rc = rc;
    b.off = off;
    b.K = K;
    b.K2 = K2;
    b.qh = b.qt = -1;
    b.oh = b.ot = b.on = 0;
    b.time = 0;
    b.flow = F0;
    if (reuse) {
        b.time = *time + 1;
        bk_resume(&b, g->mlist, g->nm, g->mark);
        g->nm = 0;
        while (b.on > 0) {
            gcut_index o = g->orq[b.oh];
            b.oh = b.oh + 1 == 2 * np ? 0 : b.oh + 1;
            b.on--;
            adopt(&b, o);
        }
        goto main_loop;
    }
    /* Greedy pre-push of the paths source -> p -> q -> sink of length two over
     * every arc (a valid preflow step: flow conservation holds at p and q).  It
     * removes most trivial augmentations and the orphan cascades they cause. */
    for (p = 0; p < np; p++) {
        int d;
        if (!(nd[p].tr > 0))
            continue;
        for (d = 0; d < K2; d++) {
            gcut_index q = (gcut_index)p + off[d];
            double c = nd[p].tr, a = -nd[q].tr;
            if (!(a > 0) || !(RC(p, d) > 0))
                continue;
            if (a < c)
                c = a;
            if (RC(p, d) < c)
                c = RC(p, d);
            nd[p].tr -= c;
            nd[q].tr += c;
            RC(p, d) -= c;
            RC(q, OPP(d)) += c;
            b.flow += c;
            if (!(nd[p].tr > 0))
                break;
        }
    }
    for (p = 0; p < np; p++) {
        gnode *v = nd + p;
        v->nxt = -1;
        v->ts = 0;
        v->dist = 1;
        if (v->tr > 0) {
            v->tree = 0;
            v->par = TERM_;
            act(&b, (gcut_index)p);
        } else if (v->tr < 0) {
            v->tree = 1;
            v->par = TERM_;
            act(&b, (gcut_index)p);
        } else {
            v->par = NONE_;
        }
    }
main_loop:
    for (;;) {
        gcut_index x = pop_active(&b), meet_s = -1, meet_t = -1;
        int d, meet_d = -1;
        if (x < 0)
            break;
        if (nd[x].par == NONE_)
            continue;
        if (nd[x].tree == 0) {
            for (d = 0; d < K2; d++) {
                gcut_index q;
                if (!(RC(x, d) > 0))
                    continue;
                q = x + off[d];
                if (nd[q].par == NONE_) {
                    nd[q].tree = 0;
                    nd[q].par = (signed char)OPP(d);
                    nd[q].ts = nd[x].ts;
                    nd[q].dist = nd[x].dist + 1;
                    act(&b, q);
                } else if (nd[q].tree == 1) {
                    meet_s = x;
                    meet_t = q;
                    meet_d = d;
                    break;
                } else if (nd[q].ts <= nd[x].ts && nd[q].dist > nd[x].dist) {
                    nd[q].par = (signed char)OPP(d);
                    nd[q].ts = nd[x].ts;
                    nd[q].dist = nd[x].dist + 1;
                }
            }
        } else {
            for (d = 0; d < K2; d++) {
                gcut_index q = x + off[d];
                int od = OPP(d);
                if (!(RC(q, od) > 0))
                    continue;
                if (nd[q].par == NONE_) {
                    nd[q].tree = 1;
                    nd[q].par = (signed char)od;
                    nd[q].ts = nd[x].ts;
                    nd[q].dist = nd[x].dist + 1;
                    act(&b, q);
                } else if (nd[q].tree == 0) {
                    meet_s = q;
                    meet_t = x;
                    meet_d = od;
                    break;
                } else if (nd[q].ts <= nd[x].ts && nd[q].dist > nd[x].dist) {
                    nd[q].par = (signed char)od;
                    nd[q].ts = nd[x].ts;
                    nd[q].dist = nd[x].dist + 1;
                }
            }
        }
        if (meet_d < 0)
            continue;
        b.time++;
        augment(&b, meet_s, meet_t, meet_d);
        while (b.on > 0) {
            gcut_index o = g->orq[b.oh];
            b.oh = b.oh + 1 == 2 * np ? 0 : b.oh + 1;
            b.on--;
            adopt(&b, o);
        }
        /* x may still have paths: process it again first */
        if (nd[x].par != NONE_ && nd[x].nxt == -1) {
            nd[x].nxt = b.qh >= 0 ? b.qh : x;
            b.qh = x;
            if (b.qt < 0)
                b.qt = x;
        }
    }
    *time = b.time;
    return b.flow;
}

/* ---- the expansion move on the grid --------------------------------------------- */

/* Pair term of sites s -> q (labels fp, fq) in the alpha-expansion: arc
 * capacities *c01 (s -> q, cut when s keeps and q takes alpha) and *c10, unary
 * parts added to t0/t1 of both sites, constant to *cst.  Same algebra as
 * mrf_move.c. */
static void pair_term(const gcut_mrf *m, int potts, int alpha, int fp, int fq, double w,
                      double *t0s, double *t1s, double *t0q, double *t1q, double *cst,
                      double *c01, double *c10, double *trunc)
{
    *c01 = *c10 = 0;
    if (w == 0)
        return;
    if (potts) {
        double v = w * m->p0;
        if (fp == alpha) {
            if (fq != alpha)
                *t0q += v;
        } else if (fq == alpha) {
            *t0s += v;
        } else if (fp == fq) {
            *c01 = *c10 = v;
        } else {
            *cst += v;
            *t1s -= 0.5 * v;
            *t1q -= 0.5 * v;
            *c01 = *c10 = 0.5 * v;
        }
    } else {
        double e00, e01, e10, e11, c;
        if (fp == alpha && fq == alpha) {
            *cst += w * gcut__mrf_V(m, alpha, alpha);
        } else if (fp == alpha) {
            *t0q += w * gcut__mrf_V(m, alpha, fq);
            *t1q += w * gcut__mrf_V(m, alpha, alpha);
        } else if (fq == alpha) {
            *t0s += w * gcut__mrf_V(m, fp, alpha);
            *t1s += w * gcut__mrf_V(m, alpha, alpha);
        } else {
            e00 = w * gcut__mrf_V(m, fp, fq);
            e01 = w * gcut__mrf_V(m, fp, alpha);
            e10 = w * gcut__mrf_V(m, alpha, fq);
            e11 = w * gcut__mrf_V(m, alpha, alpha);
            c = e01 + e10 - e00 - e11;
            if (c < 0) {
                if (c < -1e-12 * (fabs(e00) + fabs(e11) + 1))
                    *trunc += 1;
                e01 -= c;
                c = 0;
            }
            *cst += e00;
            *t1s += e10 - e00 - 0.5 * c;
            *t1q += e01 - e00 - 0.5 * c;
            *c01 = *c10 = 0.5 * c;
        }
    }
}

/* Add ds / dt (either sign) to the source / sink capacity of a node whose
 * residual terminal capacity is *tr, keeping the cut identity
 *     cut_of_current_capacities(X) == *F + residual_cut(X)    for every cut X
 * (Kohli & Torr 2005: a capacity that would go below the flow it carries is
 * compensated by adding the same amount to both terminal arcs, a constant). */
static void t_update(double *tr, double ds, double dt, double *F)
{
    double a = (*tr > 0 ? *tr : 0) + ds, b = (*tr < 0 ? -*tr : 0) + dt;
    if (a < 0) {
        b -= a;
        *F += a;
        a = 0;
    }
    if (b < 0) {
        a -= b;
        *F += b;
        b = 0;
    }
    *F += a < b ? a : b;
    *tr = a - b;
}

/* Change the capacities of the arc pair P -> Q (residual *r1) and Q -> P
 * (*r2) by d1, d2, keeping the cut identity: where the flow exceeds the new
 * capacity, the excess is cancelled and re-routed through the terminals. */
static void e_update(double *r1, double *r2, double d1, double d2, double *trP, double *trQ,
                     double *F)
{
    *r1 += d1;
    *r2 += d2;
    if (*r1 < 0) {
        double eps = -*r1;
        *r1 = 0;
        *r2 -= eps;
        *F -= eps;
        t_update(trP, eps, 0, F);
        t_update(trQ, 0, eps, F);
    } else if (*r2 < 0) {
        double eps = -*r2;
        *r2 = 0;
        *r1 -= eps;
        *F -= eps;
        t_update(trQ, eps, 0, F);
        t_update(trP, 0, eps, F);
    }
}

/* Per-label residual graphs and search trees for recycling between cycles. */
static gcut_status lab_state(gcut_mrf *m, gcut__gridflow *g, int alpha, int *fresh)
{
    gstate *S;
    size_t nrc = g->np * (size_t)g->K2;
    *fresh = 1;
    if (!g->recycle) {
        if (g->rc_shared == NULL) {
            g->rc_shared = (double *)gcut__alloc(&m->mem, nrc * sizeof(double));
            if (g->rc_shared == NULL)
                return gcut__fail(m->err, GCUT_ENOMEM, "gcut_mrf_optimize: out of memory (grid arcs)");
            memset(g->rc_shared, 0, nrc * sizeof(double));
        }
        g->rc = g->rc_shared;
        g->nd = g->nd_shared;
        return GCUT_OK;
    }
    S = &g->lab[alpha];
    if (S->rc == NULL) {
        S->rc = (double *)gcut__alloc(&m->mem, nrc * sizeof(double));
        S->nd = (gnode *)gcut__alloc(&m->mem, g->np * sizeof(gnode));
        S->f = (int *)gcut__alloc(&m->mem, (size_t)m->n * sizeof(int));
        if (S->rc == NULL || S->nd == NULL || S->f == NULL) {
            gcut__free(&m->mem, S->rc, nrc * sizeof(double));
            gcut__free(&m->mem, S->nd, g->np * sizeof(gnode));
            gcut__free(&m->mem, S->f, (size_t)m->n * sizeof(int));
            S->rc = NULL;
            S->nd = NULL;
            S->f = NULL;
            return gcut__fail(m->err, GCUT_ENOMEM, "gcut_mrf_optimize: out of memory (recycled "
                              "grid graph of label %d; set GCUT_MRF_REUSE_FLOW to 0)", alpha);
        }
        memset(S->rc, 0, nrc * sizeof(double));
        memset(S->nd, 0, g->np * sizeof(gnode));
        S->valid = 0;
    }
    if (S->time > 0x3fffffff)
        S->valid = 0; /* timestamps near overflow: start afresh */
    g->rc = S->rc;
    g->nd = S->nd;
    *fresh = !S->valid;
    return GCUT_OK;
}

static void mark_node(gcut__gridflow *g, size_t P)
{
    if (!g->mark[P]) {
        g->mark[P] = 1;
        g->mlist[g->nm++] = (gcut_index)P;
    }
}

gcut_status gcut__mrf_grid_expand(gcut_mrf *m, int alpha, double *t0, double *t1, double *E,
                                  int *accepted)
{
    gcut__gridflow *g;
    const size_t L = (size_t)m->L, n = (size_t)m->n;
    const int potts = m->vkind == GCUT_V_POTTS;
    const int *f = m->f, *fo;
    double *du0, *du1, *rc, F = 0, cst = 0, flow, t, dummy = 0, trunc_old = 0;
    gcut_status st;
    gcut_index x, y, z;
    size_t s, K2;
    int k, K, fresh;
    gstate *S;

    (void)E;
    *accepted = 0;
    if ((st = gf_create(m)) != GCUT_OK)
        return st;
    g = m->gf;
    if ((st = lab_state(m, g, alpha, &fresh)) != GCUT_OK)
        return st;
    K = g->K;
    K2 = (size_t)g->K2;
    rc = g->rc;
    du0 = g->du0;
    du1 = g->du1;
    S = g->recycle ? &g->lab[alpha] : NULL;
    fo = fresh ? NULL : S->f;
    if (fo != NULL) {
        F = S->F;
        memset(du0, 0, n * sizeof(double));
        memset(du1, 0, n * sizeof(double));
    }
    /* own data terms: new into t0/t1; (old - new) into du0/du1 */
    if (g->Dt != NULL && !g->dt_ok) {
        size_t l;
        for (s = 0; s < n; s++)
            for (l = 0; l < L; l++)
                g->Dt[l * n + s] = m->D[s * L + l];
        for (s = 0; s < n; s++) {
            g->fc[s] = f[s];
            g->Dcur[s] = m->D[s * L + (size_t)f[s]];
        }
        g->dt_ok = 1;
    }
    for (s = 0; s < n; s++) {
        double da, dcur;
        if (g->Dt != NULL) {
            if (g->fc[s] != f[s]) {
                g->fc[s] = f[s];
                g->Dcur[s] = g->Dt[(size_t)f[s] * n + s];
            }
            da = g->Dt[(size_t)alpha * n + s];
            dcur = g->Dcur[s];
        } else {
            da = m->D[s * L + (size_t)alpha];
            dcur = m->D[s * L + (size_t)f[s]];
        }
        if (f[s] == alpha) {
            cst += da;
            t0[s] = t1[s] = 0;
        } else {
            t0[s] = dcur;
            t1[s] = da;
        }
        if (fo != NULL && fo[s] != f[s]) {
            double o0 = 0, o1 = 0;
            if (fo[s] != alpha) {
                o0 = g->Dt != NULL ? g->Dt[(size_t)fo[s] * n + s] : m->D[s * L + (size_t)fo[s]];
                o1 = da;
            }
            du0[s] = o0 - t0[s];
            du1[s] = o1 - t1[s];
        }
    }
    for (k = 0; k < K; k++) {
        const int dx = g->goff[3 * k], dy = g->goff[3 * k + 1], dz = g->goff[3 * k + 2];
        const long so = (long)dx + (long)dy * (long)g->W + (long)dz * (long)g->W * (long)g->H;
        const long po = g->off[k];
        const double *wk = m->gw == NULL ? NULL : m->gw + (size_t)k * n;
        for (z = 0; z < g->Z; z++)
            for (y = 0; y < g->H; y++) {
                gcut_index x0 = dx < 0 ? -dx : 0, x1 = dx > 0 ? g->W - dx : g->W;
                size_t P;
                if (y + dy < 0 || y + dy >= g->H || z + dz >= g->Z)
                    continue;
                s = ((size_t)z * (size_t)g->H + (size_t)y) * (size_t)g->W + (size_t)x0;
                P = P_of(g, x0, y, z);
                for (x = x0; x < x1; x++, s++, P++) {
                    size_t q = (size_t)((long)s + so), Q = (size_t)((long)P + po);
                    double w = wk == NULL ? 1.0 : wk[s], c01, c10;
                    if (fo == NULL) {
                        pair_term(m, potts, alpha, f[s], f[q], w, t0 + s, t1 + s, t0 + q, t1 + q,
                                  &cst, &c01, &c10, &m->st_trunc_move);
                        rc[P * K2 + (size_t)k] = c01;
                        rc[Q * K2 + (size_t)(k + K)] = c10;
                    } else if (fo[s] == f[s] && fo[q] == f[q]) {
                        /* unchanged pair: same term as in the recycled graph */
                        pair_term(m, potts, alpha, f[s], f[q], w, t0 + s, t1 + s, t0 + q, t1 + q,
                                  &cst, &c01, &c10, &m->st_trunc_move);
                    } else {
                        double a0s = 0, a1s = 0, a0q = 0, a1q = 0, o01, o10;
                        pair_term(m, potts, alpha, f[s], f[q], w, &a0s, &a1s, &a0q, &a1q, &cst,
                                  &c01, &c10, &m->st_trunc_move);
                        t0[s] += a0s;
                        t1[s] += a1s;
                        t0[q] += a0q;
                        t1[q] += a1q;
                        du0[s] -= a0s;
                        du1[s] -= a1s;
                        du0[q] -= a0q;
                        du1[q] -= a1q;
                        pair_term(m, potts, alpha, fo[s], fo[q], w, du0 + s, du1 + s, du0 + q,
                                  du1 + q, &dummy, &o01, &o10, &trunc_old);
                        if (o01 != c01 || o10 != c10) {
                            e_update(&rc[P * K2 + (size_t)k], &rc[Q * K2 + (size_t)(k + K)],
                                     c01 - o01, c10 - o10, &g->nd[P].tr, &g->nd[Q].tr, &F);
                            mark_node(g, P);
                            mark_node(g, Q);
                        }
                    }
                }
            }
    }
    /* terminal capacities: net c = cost(alpha) - cost(keep); constant min of both */
    for (z = 0; z < g->Z; z++)
        for (y = 0; y < g->H; y++) {
            size_t P = P_of(g, 0, y, z);
            s = ((size_t)z * (size_t)g->H + (size_t)y) * (size_t)g->W;
            for (x = 0; x < g->W; x++, s++, P++) {
                double c = 0;
                if (f[s] != alpha) {
                    c = t1[s] - t0[s];
                    cst += c > 0 ? t0[s] : t1[s];
                }
                if (fo == NULL) {
                    g->nd[P].tr = c;
                } else if (du0[s] != 0 || du1[s] != 0 || fo[s] != f[s]) {
                    double co = fo[s] != alpha ? (t1[s] + du1[s]) - (t0[s] + du0[s]) : 0;
                    if (co != c) {
                        t_update(&g->nd[P].tr, (c > 0 ? c : 0) - (co > 0 ? co : 0),
                                 (c < 0 ? -c : 0) - (co < 0 ? -co : 0), &F);
                        mark_node(g, P);
                    }
                }
            }
        }
    t = gcut__seconds();
    if (fo == NULL) {
        int tm = 0;
        flow = bk_maxflow(g, 0, 0, &tm);
        if (S != NULL)
            S->time = tm;
    } else {
        flow = bk_maxflow(g, F, 1, &S->time);
    }
    m->st_mfsec += gcut__seconds() - t;
    m->grid_e_new = cst + flow;
    if (S != NULL) {
        memcpy(S->f, f, n * sizeof(int));
        S->F = flow;
        S->valid = 1;
    }
    return GCUT_OK;
}

/* After gcut__mrf_grid_expand: does site s take alpha?  Of the minimum cuts the
 * one with the largest sink side is used (every node the source cannot reach
 * in the residual graph takes alpha): ties go to the expansion.  On the six
 * Middlebury benchmark energies this gave lower final energies than the
 * smallest sink side in 4 of 6 cases. */
int gcut__mrf_grid_sink(const gcut_mrf *m, size_t s)
{
    const gcut__gridflow *g = m->gf;
    size_t W = (size_t)g->W, H = (size_t)g->H;
    gcut_index x = (gcut_index)(s % W), y = (gcut_index)((s / W) % H), z = (gcut_index)(s / (W * H));
    size_t P = P_of(g, x, y, z);
    return !(g->nd[P].par != NONE_ && g->nd[P].tree == 0);
}
