/*
 * test_alt.c -- the second max-flow algorithm (GCUT_ALGO_EIBFS, maxflow_eibfs.c)
 * against the Edmonds-Karp oracle (tests/oracle/ek.c) and against BK:
 *   - seeded random small graphs (integer and real capacities): flow equal to the
 *     oracle's, the cut of gcut_graph_segment has capacity == flow (a minimum
 *     cut), and the segmentation is the same as BK's (both report the sink side
 *     = the nodes that reach the sink in the residual graph, which is the same
 *     for every maximum flow), residuals >= 0, gcut__graph_check;
 *   - graphs with GCUT_INF edges and t-links: the same status as BK
 *     (GCUT_EINFINITE when an infinite path exists), else as above;
 *   - re-solves after random capacity changes, t-link changes, new nodes and
 *     edges, each round with a random algorithm (BK / EIBFS / AUTO) and a random
 *     GCUT_REUSE_TREES flag: the oracle's value every time;
 *   - grids (2-D N4/N8, 3-D N6/N26) and layered (Ishikawa-style) graphs;
 *   - allocation failure at every k during build + solve (GCUT_ENOMEM, no leak,
 *     the handle still usable and freeable) and the memory limit (GCUT_ELIMIT).
 *   - every kind of case also solved in place on the CSR arc form
 *     (gcut__graph_to_csr, then gcut__maxflow_alt directly);
 *   - graphs built by gcut__graph_set_edges (the models' direct CSR build):
 *     flow, cut, edge ids, re-solves, a refused capacity, allocation failure;
 *   - GCUT_ALGO_AUTO: the rule of maxflow_alt.c on layered, grid and dense
 *     graphs (built with -DGCUT_ALT_MIN_ARCS=50000, so that small graphs count
 *     as large), results equal to BK's.
 * Built with -DGCUT_ALT_STRICT, the solver also checks its final state (the
 * sink forest closed) and fails with an internal error otherwise.
 * Usage: test_alt [n_random_cases] [seed]   (defaults 6000, 1)
 */
#include "testmodel.h"

static gcut_graph *build_with(const model *md, const gcut_allocator *a, int algo)
{
    gcut_graph *g;
    int k;
    if (gcut_graph_create(&g, md->n, md->m, a) != GCUT_OK) return NULL;
    if (gcut_graph_add_nodes(g, md->n, NULL) != GCUT_OK) { gcut_graph_free(g); return NULL; }
    gcut_graph_set_option(g, GCUT_OPT_ALGORITHM, algo);
    for (k = 0; k < md->n; k++)
        if (gcut_graph_add_tweights(g, k, md->cs[k], md->ct[k]) != GCUT_OK) { gcut_graph_free(g); return NULL; }
    for (k = 0; k < md->m; k++)
        if (gcut_graph_add_edge(g, md->e[k].i, md->e[k].j, md->e[k].cap, md->e[k].rev, NULL) != GCUT_OK) {
            gcut_graph_free(g);
            return NULL;
        }
    return g;
}

static gcut_graph *build(const model *md, int algo)
{
    gcut_graph *g = build_with(md, NULL, algo);
    CHECK(g != NULL, "build");
    return g;
}

/* Segments of a BK solve of the same model (fresh graph). */
static void bk_segments(const model *md, unsigned char *seg, double *flow, gcut_status *st)
{
    gcut_graph *b = build(md, GCUT_ALGO_BK);
    *st = gcut_graph_maxflow(b, 0, flow);
    if (*st == GCUT_OK) gcut_graph_get_segments(b, seg, (size_t)md->n);
    gcut_graph_free(b);
}

/* Check a solved g against the oracle; if same_as_bk, also the segmentation. */
static void verify(const model *md, gcut_graph *g, double flow, const char *what, unsigned long seed,
                   int real, int same_as_bk)
{
    verify_flow(md, g, flow, what, seed, real);
    if (same_as_bk && !real) {
        unsigned char *a = malloc((size_t)md->n + 1), *b = malloc((size_t)md->n + 1);
        double fb;
        gcut_status st;
        CHECK(gcut_graph_get_segments(g, a, (size_t)md->n) == GCUT_OK, "get_segments");
        bk_segments(md, b, &fb, &st);
        CHECK(st == GCUT_OK && fb == flow, "%s seed %lu: BK flow %.17g", what, seed, fb);
        CHECK(memcmp(a, b, (size_t)md->n) == 0, "%s seed %lu: segmentation differs from BK's", what, seed);
        free(a);
        free(b);
    }
}

static void random_model(model *md, rng *r, int n, int m, int real)
{
    int k;
    model_init(md, n);
    random_tlinks(md, r, real);
    for (k = 0; k < m && n >= 2; k++) {
        int i = rng_int(r, n), j = rng_int(r, n);
        if (i == j) continue;
        add_medge(md, i, j, rcap(r, real), rng_int(r, 2) ? rcap(r, real) : 0);
    }
}

static int random_algo(rng *r)
{
    int k = rng_int(r, 5);
    return k < 3 ? GCUT_ALGO_EIBFS : (k == 3 ? GCUT_ALGO_BK : GCUT_ALGO_AUTO);
}

static void random_cases(int ncases, unsigned long seed0)
{
    int c;
    for (c = 0; c < ncases; c++) {
        unsigned long seed = seed0 * 1000003UL + (unsigned long)c;
        rng r;
        model md;
        gcut_graph *g;
        double flow;
        int n, m, real, round, st;
        rng_seed(&r, seed);
        n = 1 + rng_int(&r, c % 10 == 0 ? 60 : 16);
        m = rng_int(&r, (c % 4 == 1 ? 8 : 3) * n + 1);
        real = (c % 7 == 3);
        random_model(&md, &r, n, m, real);
        g = build(&md, GCUT_ALGO_EIBFS);
        if (c & 1) {
            /* in place on the CSR form (what libgc/opt's shadow graphs and the
               runtime CSR form of the default build hold) */
            CHECK(gcut__graph_to_csr(g) == GCUT_OK && gcut__graph_solver_buffers(g) == GCUT_OK, "to_csr");
            st = gcut__maxflow_alt(g, 0, &flow);
        } else {
            st = gcut_graph_maxflow(g, 0, &flow);
        }
        CHECK(st == GCUT_OK, "seed %lu: %s", seed, gcut_graph_errmsg(g));
        verify(&md, g, flow, (c & 1) ? "fresh (CSR form)" : "fresh", seed, real, 1);

        for (round = 0; round < 4 && (c % 2 == 0); round++) {
            int changes = 1 + rng_int(&r, 5), q;
            int reuse = rng_int(&r, 3) != 0;
            for (q = 0; q < changes; q++) {
                int kind = rng_int(&r, 5), i = rng_int(&r, md.n);
                if (change_caps(&md, g, &r, kind, i, real)) {
                    /* t-link or edge capacities */
                } else if (kind == 3) {
                    int j = rng_int(&r, md.n);
                    if (i != j) {
                        double a = rcap(&r, real), b = rcap(&r, real);
                        CHECK(gcut_graph_add_edge(g, i, j, a, b, NULL) == GCUT_OK, "%s", gcut_graph_errmsg(g));
                        add_medge(&md, i, j, a, b);
                    }
                } else {
                    gcut_index nid;
                    double a, b;
                    CHECK(gcut_graph_add_nodes(g, 1, &nid) == GCUT_OK, "add_nodes");
                    md.cs = realloc(md.cs, sizeof(double) * (size_t)(md.n + 1));
                    md.ct = realloc(md.ct, sizeof(double) * (size_t)(md.n + 1));
                    md.cs[md.n] = rcap(&r, real); md.ct[md.n] = rcap(&r, real);
                    gcut_graph_add_tweights(g, nid, md.cs[md.n], md.ct[md.n]);
                    md.n++;
                    a = rcap(&r, real); b = rcap(&r, real);
                    gcut_graph_add_edge(g, (gcut_index)nid, i, a, b, NULL);
                    add_medge(&md, (int)nid, i, a, b);
                }
            }
            gcut_graph_set_option(g, GCUT_OPT_ALGORITHM, random_algo(&r));
            st = gcut_graph_maxflow(g, reuse ? GCUT_REUSE_TREES : 0, &flow);
            CHECK(st == GCUT_OK, "seed %lu: %s", seed, gcut_graph_errmsg(g));
            verify(&md, g, flow, reuse ? "mixed reuse" : "mixed resolve", seed, real, 0);
        }
        gcut_graph_free(g);
        model_free(&md);
    }
}

/* Infinite capacities: some edges and t-links GCUT_INF (never both t-links of
 * one node).  EIBFS must agree with BK on the status, and on flow and cut. */
static void inf_cases(int ncases, unsigned long seed0)
{
    int c, n_inf = 0, n_ok = 0;
    for (c = 0; c < ncases; c++) {
        unsigned long seed = seed0 * 31337UL + (unsigned long)c;
        rng r;
        model md;
        gcut_graph *g;
        double flow = 0, fb = 0;
        gcut_status st, sb;
        unsigned char *a, *b;
        int k, n;
        rng_seed(&r, seed);
        n = 2 + rng_int(&r, 20);
        random_model(&md, &r, n, rng_int(&r, 4 * n), 0);
        for (k = 0; k < md.m; k++) {
            if (rng_int(&r, 6) == 0) md.e[k].cap = GCUT_INF;
            if (rng_int(&r, 10) == 0) md.e[k].rev = GCUT_INF;
        }
        for (k = 0; k < md.n; k++) {
            int z = rng_int(&r, 12);
            if (z == 0) { md.cs[k] = GCUT_INF; md.ct[k] = 0; }
            else if (z == 1) { md.ct[k] = GCUT_INF; md.cs[k] = 0; }
            else if (z == 2) { md.cs[k] = GCUT_INF; }
        }
        for (k = 0; k < md.n; k++)
            if (md.cs[k] == GCUT_INF && md.ct[k] == GCUT_INF) md.ct[k] = 0;
        a = malloc((size_t)md.n);
        b = malloc((size_t)md.n);
        g = build(&md, GCUT_ALGO_EIBFS);
        st = gcut_graph_maxflow(g, 0, &flow);
        bk_segments(&md, b, &fb, &sb);
        CHECK(st == sb, "inf seed %lu: status %d, BK %d (%s)", seed, st, sb, gcut_graph_errmsg(g));
        if (st == GCUT_OK && sb == GCUT_OK) {
            n_ok++;
            CHECK(flow == fb, "inf seed %lu: flow %.17g, BK %.17g", seed, flow, fb);
            CHECK(flow == ek_of(&md, NULL), "inf seed %lu: flow %.17g, oracle %.17g", seed, flow, ek_of(&md, NULL));
            CHECK(cut_of(&md, g) == flow, "inf seed %lu: cut %.17g != flow %.17g", seed, cut_of(&md, g), flow);
            gcut_graph_get_segments(g, a, (size_t)md.n);
            CHECK(memcmp(a, b, (size_t)md.n) == 0, "inf seed %lu: segmentation differs from BK's", seed);
            /* a re-solve after a finite change, with the other algorithm */
            if (md.m > 0) {
                int e = rng_int(&r, md.m);
                if (md.e[e].cap != GCUT_INF || md.e[e].rev != GCUT_INF) {
                    double nc = md.e[e].cap == GCUT_INF ? GCUT_INF : (double)rng_int(&r, 9);
                    double nr = md.e[e].cap == GCUT_INF ? (double)rng_int(&r, 9)
                                                        : (md.e[e].rev == GCUT_INF ? GCUT_INF : 3);
                    CHECK(gcut_graph_set_edge_capacity(g, e, nc, nr) == GCUT_OK, "%s", gcut_graph_errmsg(g));
                    md.e[e].cap = nc; md.e[e].rev = nr;
                    gcut_graph_set_option(g, GCUT_OPT_ALGORITHM, (c & 1) ? GCUT_ALGO_BK : GCUT_ALGO_EIBFS);
                    st = gcut_graph_maxflow(g, GCUT_REUSE_TREES, &flow);
                    bk_segments(&md, b, &fb, &sb);
                    CHECK(st == sb, "inf re-solve seed %lu: status %d, BK %d", seed, st, sb);
                    if (st == GCUT_OK && sb == GCUT_OK) {
                        CHECK(flow == fb, "inf re-solve seed %lu: flow %.17g, BK %.17g", seed, flow, fb);
                        CHECK(cut_of(&md, g) == flow, "inf re-solve seed %lu: cut", seed);
                    }
                }
            }
        } else if (st == GCUT_EINFINITE) {
            n_inf++;
        }
        gcut_graph_free(g);
        free(a);
        free(b);
        model_free(&md);
    }
    CHECK(n_inf > ncases / 20 && n_ok > ncases / 4, "inf cases: %d infinite, %d finite of %d", n_inf, n_ok,
          ncases);
}

/* 2-D (N4/N8) and 3-D (N6/N26) grids with data terms and smoothness weights. */
static void grid_cases(unsigned long seed0)
{
    int c;
    for (c = 0; c < 40; c++) {
        unsigned long seed = seed0 * 7919UL + (unsigned long)c;
        rng r;
        model md;
        int three = c % 4 >= 2, big = c % 4 == 1 || c % 4 == 3;
        int X = 4 + (c * 7) % (three ? 9 : 40), Y = 3 + (c * 5) % (three ? 8 : 30), Z = three ? 2 + c % 7 : 1;
        int x, y, z, k, dx, dy, dz;
        gcut_graph *g;
        double flow;
        rng_seed(&r, seed);
        model_init(&md, X * Y * Z);
        for (k = 0; k < md.n; k++) {
            int v = rng_int(&r, 41) - 20;
            if (v > 0) md.cs[k] = v; else md.ct[k] = -v;
        }
        for (z = 0; z < Z; z++)
            for (y = 0; y < Y; y++)
                for (x = 0; x < X; x++)
                    for (dz = 0; dz <= 1; dz++)
                        for (dy = -1; dy <= 1; dy++)
                            for (dx = -1; dx <= 1; dx++) {
                                int l1 = abs(dx) + abs(dy) + abs(dz), xx = x + dx, yy = y + dy, zz = z + dz;
                                double w;
                                /* forward half of the neighbourhood only */
                                if (dz == 0 && (dy < 0 || (dy == 0 && dx <= 0))) continue;
                                if (!big && l1 > 1) continue;
                                if (xx < 0 || xx >= X || yy < 0 || yy >= Y || zz >= Z) continue;
                                w = (double)(1 + rng_int(&r, 8));
                                add_medge(&md, (z * Y + y) * X + x, (zz * Y + yy) * X + xx, w, w);
                            }
        g = build(&md, GCUT_ALGO_EIBFS);
        if (c % 3 == 0) {
            CHECK(gcut__graph_to_csr(g) == GCUT_OK && gcut__graph_solver_buffers(g) == GCUT_OK, "to_csr");
            CHECK(gcut__maxflow_alt(g, 0, &flow) == GCUT_OK, "grid (CSR form): %s", gcut_graph_errmsg(g));
        } else
            CHECK(gcut_graph_maxflow(g, 0, &flow) == GCUT_OK, "grid: %s", gcut_graph_errmsg(g));
        verify(&md, g, flow, "grid", seed, 0, 1);
        new_seeds(&md, g, &r);
        gcut_graph_set_option(g, GCUT_OPT_ALGORITHM, (c & 1) ? GCUT_ALGO_BK : GCUT_ALGO_AUTO);
        CHECK(gcut_graph_maxflow(g, GCUT_REUSE_TREES, &flow) == GCUT_OK, "grid reuse");
        verify(&md, g, flow, "grid re-solve", seed, 0, 1);
        gcut_graph_set_option(g, GCUT_OPT_ALGORITHM, GCUT_ALGO_EIBFS);
        for (k = 0; k < 10 && md.m > 0; k++) {
            int e = rng_int(&r, md.m);
            double w = (double)rng_int(&r, 12);
            gcut_graph_set_edge_capacity(g, e, w, w);
            md.e[e].cap = md.e[e].rev = w;
        }
        CHECK(gcut_graph_maxflow(g, GCUT_REUSE_TREES, &flow) == GCUT_OK, "grid eibfs re-solve");
        verify(&md, g, flow, "grid eibfs re-solve", seed, 0, 1);
        gcut_graph_free(g);
        model_free(&md);
    }
}

/* Layered (Ishikawa / Roy-Cox) graphs: a column of L nodes per pixel, data
 * costs on the column arcs, infinite reverse arcs, linear prior between
 * neighbouring columns on every level. */
static void layered_cases(unsigned long seed0)
{
    int c;
    for (c = 0; c < 30; c++) {
        unsigned long seed = seed0 * 104729UL + (unsigned long)c;
        rng r;
        model md;
        int W = 3 + c % 9, H = 2 + c % 7, L = 2 + c % 11, x, y, l;
        gcut_graph *g;
        double flow;
        rng_seed(&r, seed);
        model_init(&md, W * H * L);
#define NID(xx, yy, ll) ((((yy) * W + (xx)) * L) + (ll))
        for (y = 0; y < H; y++)
            for (x = 0; x < W; x++) {
                md.cs[NID(x, y, 0)] = 1 + rng_int(&r, 30);
                md.ct[NID(x, y, L - 1)] = 1 + rng_int(&r, 30);
                for (l = 0; l + 1 < L; l++)
                    add_medge(&md, NID(x, y, l), NID(x, y, l + 1), 1 + rng_int(&r, 30), GCUT_INF);
                for (l = 0; l < L; l++) {
                    double w = (double)(1 + rng_int(&r, 4));
                    if (x + 1 < W) add_medge(&md, NID(x, y, l), NID(x + 1, y, l), w, w);
                    if (y + 1 < H) add_medge(&md, NID(x, y, l), NID(x, y + 1, l), w, w);
                }
            }
#undef NID
        g = build(&md, GCUT_ALGO_EIBFS);
        if (c & 1) {
            CHECK(gcut__graph_to_csr(g) == GCUT_OK && gcut__graph_solver_buffers(g) == GCUT_OK, "to_csr");
            CHECK(gcut__maxflow_alt(g, 0, &flow) == GCUT_OK, "layered (CSR form): %s", gcut_graph_errmsg(g));
        } else
            CHECK(gcut_graph_maxflow(g, 0, &flow) == GCUT_OK, "layered: %s", gcut_graph_errmsg(g));
        verify(&md, g, flow, "layered", seed, 0, 1);
        gcut_graph_free(g);
        model_free(&md);
    }
}

/* GCUT_ALGO_AUTO on graphs large enough for the rule of maxflow_alt.c: a
 * layered graph (t-links on two layers only) and one with GCUT_INF column
 * arcs and t-links everywhere pick EIBFS, a 2-D N4 grid with data terms picks BK,
 * the same grid made N8 and a dense graph (>= 5 arcs per node) EIBFS, a
 * tree-reusing re-solve BK; each
 * AUTO solve equals a BK solve (flow, segments). */
static void build_layered(model *md, rng *r, int W, int H, int L, int inf_col, int all_t)
{
    int x, y, l;
    model_init(md, W * H * L);
#define LID(xx, yy, ll) ((ll) * W * H + (yy) * W + (xx))
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            md->cs[LID(x, y, 0)] = 1 + rng_int(r, 30);
            md->ct[LID(x, y, L - 1)] = 1 + rng_int(r, 30);
            for (l = 0; l + 1 < L; l++)
                add_medge(md, LID(x, y, l), LID(x, y, l + 1), 1 + rng_int(r, 30), inf_col ? GCUT_INF : 2000);
            for (l = 0; l < L; l++) {
                if (all_t && l > 0 && l < L - 1) md->ct[LID(x, y, l)] = rng_int(r, 2);
                if (x + 1 < W) add_medge(md, LID(x, y, l), LID(x + 1, y, l), 3, 3);
                if (y + 1 < H) add_medge(md, LID(x, y, l), LID(x, y + 1, l), 3, 3);
            }
        }
#undef LID
}

static gcut_graph *auto_graph(const model *md, int algo, int inplace, const char *what)
{
    gcut_graph *g = build(md, algo);
    /* node-contiguous: the runtime CSR form, or the CSR form of -DGCUT_ARCS_CSR builds */
    if (inplace) CHECK(gcut__graph_to_csr(g) == GCUT_OK && (g->rt_csr || g->csr), "%s: to_csr", what);
    return g;
}

/* auto_graph under a memory limit that leaves room for BK's buffers only */
static gcut_graph *limited_graph(const model *md, int algo, int inplace, const char *what)
{
    gcut_graph *g = auto_graph(md, algo, inplace, what);
    CHECK(gcut__graph_solver_buffers(g) == GCUT_OK, "%s: buffers", what);
    gcut_graph_set_option(g, GCUT_OPT_MEMORY_LIMIT, (double)gcut_graph_memory_used(g) + 64.0);
    return g;
}

/* AUTO on md, in the linked form or (inplace) the node-contiguous one the DIMACS
 * reader leaves: the choice; a solve equal to BK's (flow, segments); with EIBFS
 * chosen in place, once more under a memory limit that leaves room for BK's
 * buffers but not for EIBFS's (AUTO falls back to BK, same result) while EIBFS
 * forced reports the limit; BK kept for a tree-reusing re-solve; the same
 * choice and flow for a re-solve without reuse. */
static void auto_one(const model *md, int want, const char *what, int inplace)
{
    gcut_graph *g = auto_graph(md, GCUT_ALGO_AUTO, inplace, what), *b = build(md, GCUT_ALGO_BK);
    double f = 0, fb = 0;
    unsigned char *sa = malloc((size_t)md->n), *sb = malloc((size_t)md->n);
    int lim, limited = inplace && want == GCUT_ALGO_EIBFS;
    CHECK(gcut__maxflow_choose(g, 0) == want, "%s: AUTO chose %d, want %d", what, gcut__maxflow_choose(g, 0),
          want);
    CHECK(gcut_graph_maxflow(b, 0, &fb) == GCUT_OK, "%s: BK solve", what);
    gcut_graph_get_segments(b, sb, (size_t)md->n);
    for (lim = 0; lim <= limited; lim++) {
        if (lim) {
            gcut_graph_free(g);
            g = limited_graph(md, GCUT_ALGO_AUTO, inplace, what);
        }
        CHECK(gcut_graph_maxflow(g, 0, &f) == GCUT_OK, "%s%s: %s", what, lim ? ", memory limit" : "",
              gcut_graph_errmsg(g));
        CHECK(f == fb, "%s: AUTO flow %.17g, BK %.17g", what, f, fb);
        gcut_graph_get_segments(g, sa, (size_t)md->n);
        CHECK(memcmp(sa, sb, (size_t)md->n) == 0, "%s: AUTO segmentation differs from BK's", what);
    }
    if (limited) {
        gcut_graph *e = limited_graph(md, GCUT_ALGO_EIBFS, inplace, what);
        CHECK(gcut_graph_maxflow(e, 0, &f) == GCUT_ELIMIT, "%s: forced EIBFS over the limit: %s", what,
              gcut_graph_errmsg(e));
        gcut_graph_free(e);
    }
    CHECK(gcut__maxflow_choose(b, GCUT_REUSE_TREES) == GCUT_ALGO_BK, "%s: reuse after BK must stay BK", what);
    /* the residual t-links of a solved graph are mostly 0, which must not read
       as many-layer */
    CHECK(gcut__maxflow_choose(g, 0) == want, "%s: after the solve AUTO chose %d, want %d", what,
          gcut__maxflow_choose(g, 0), want);
    CHECK(gcut_graph_maxflow(g, 0, &f) == GCUT_OK && f == fb, "%s: re-solve flow %.17g, BK %.17g", what, f, fb);
    gcut_graph_free(g);
    gcut_graph_free(b);
    free(sa);
    free(sb);
}

static void auto_cases(void)
{
    model md;
    rng r;
    int k, x, y, W = 150, H = 150;
    rng_seed(&r, 77);
    build_layered(&md, &r, 30, 25, 40, 0, 0); /* 30k nodes, 87k edges (the test build lowers
                                                  GCUT_ALT_MIN_ARCS to 50000) */
    auto_one(&md, GCUT_ALGO_EIBFS, "layered", 0);
    model_free(&md);
    build_layered(&md, &r, 30, 25, 40, 1, 1);
    auto_one(&md, GCUT_ALGO_EIBFS, "layered, GCUT_INF columns", 0);
    model_free(&md);
    model_init(&md, W * H);
    for (k = 0; k < md.n; k++) {
        int v = rng_int(&r, 41) - 20;
        if (v > 0) md.cs[k] = v; else md.ct[k] = -v + 1;
    }
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            if (x + 1 < W) add_medge(&md, y * W + x, y * W + x + 1, 5, 5);
            if (y + 1 < H) add_medge(&md, y * W + x, (y + 1) * W + x, 5, 5);
        }
    auto_one(&md, GCUT_ALGO_BK, "2-D N4 grid", 0);
    auto_one(&md, GCUT_ALGO_BK, "2-D N4 grid, in place", 1);
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            if (x + 1 < W && y + 1 < H) add_medge(&md, y * W + x, (y + 1) * W + x + 1, 3, 3);
            if (x > 0 && y + 1 < H) add_medge(&md, y * W + x, (y + 1) * W + x - 1, 3, 3);
        }
#ifndef GCUT_ARCS_CSR /* -DGCUT_ARCS_CSR builds have no linked form to solve in */
    auto_one(&md, GCUT_ALGO_BK, "2-D N8 grid, linked", 0);
#endif
    auto_one(&md, GCUT_ALGO_EIBFS, "2-D N8 grid, in place", 1);
    model_free(&md);
    /* dense: each node joined to 10 others (20 arcs per node) */
    model_init(&md, 10000);
    for (k = 0; k < md.n; k++) {
        int j;
        int v = rng_int(&r, 41) - 20;
        if (v > 0) md.cs[k] = v; else md.ct[k] = -v + 1;
        for (j = 1; j <= 10; j++) add_medge(&md, k, (k + j * 37) % md.n, 1 + rng_int(&r, 5), 1 + rng_int(&r, 5));
    }
    auto_one(&md, GCUT_ALGO_EIBFS, "dense", 0);
    model_free(&md);
}

/* Hubs: a few nodes joined to most others, so that a relabelled or freed node
 * can have more children than adopt_one remembers (IB_KIDS). */
static void hub_cases(int ncases, unsigned long seed0)
{
    int c;
    for (c = 0; c < ncases; c++) {
        unsigned long seed = seed0 * 65537UL + (unsigned long)c;
        rng r;
        model md;
        gcut_graph *g;
        double flow;
        int n, h, k, hubs;
        rng_seed(&r, seed);
        n = 40 + rng_int(&r, 100);
        random_model(&md, &r, n, n, 0);
        hubs = 1 + rng_int(&r, 3);
        for (h = 0; h < hubs; h++)
            for (k = 0; k < n; k++)
                if (k != h && rng_int(&r, 8) != 0)
                    add_medge(&md, h, k, (double)rng_int(&r, 6), (double)rng_int(&r, 6));
        g = build(&md, GCUT_ALGO_EIBFS);
        CHECK(gcut_graph_maxflow(g, 0, &flow) == GCUT_OK, "hub: %s", gcut_graph_errmsg(g));
        verify(&md, g, flow, "hub", seed, 0, 1);
        gcut_graph_free(g);
        model_free(&md);
    }
}

/* gcut__graph_set_edges (the models' direct build into the runtime CSR form):
 * the model's edges handed over in one call, with self-loops mixed in (which
 * add nothing and take no edge id); the flow and cut as the oracle's, each
 * edge's residuals those of its own capacities (so edge ids match
 * gcut_graph_add_edges'), then re-solves after capacity changes and new edges
 * (the linked form again), an invalid capacity (the graph left without edges,
 * usable), and allocation failure at every k of the call. */
static gcut_status set_edges_of(gcut_graph *g, const model *md, rng *r, int bad_at)
{
    size_t n = 0;
    gcut_index *ei = malloc(sizeof(gcut_index) * (size_t)(2 * md->m + 1));
    gcut_index *ej = malloc(sizeof(gcut_index) * (size_t)(2 * md->m + 1));
    double *ec = malloc(sizeof(double) * (size_t)(2 * md->m + 1));
    double *er = malloc(sizeof(double) * (size_t)(2 * md->m + 1));
    gcut_status st;
    int e;
    for (e = 0; e < md->m; e++) {
        if (rng_int(r, 4) == 0) { /* a self-loop first */
            ei[n] = ej[n] = md->e[e].i; ec[n] = 1; er[n] = 2; n++;
        }
        ei[n] = md->e[e].i; ej[n] = md->e[e].j; ec[n] = md->e[e].cap; er[n] = md->e[e].rev;
        if (e == bad_at) ec[n] = -1;
        n++;
    }
    st = gcut__graph_set_edges(g, n, ei, ej, ec, er);
    free(ei); free(ej); free(ec); free(er);
    return st;
}

static void set_edges_cases(int ncases, unsigned long seed0)
{
    int c, k;
    for (c = 0; c < ncases; c++) {
        unsigned long seed = seed0 * 7919UL + (unsigned long)c;
        rng r;
        model md;
        gcut_graph *g;
        double flow;
        int n, m, real, round;
        rng_seed(&r, seed);
        n = 2 + rng_int(&r, c % 10 == 0 ? 60 : 16);
        m = 1 + rng_int(&r, 4 * n);
        real = (c % 5 == 2);
        random_model(&md, &r, n, m, real);
        CHECK(gcut_graph_create(&g, 0, 0, NULL) == GCUT_OK && gcut_graph_add_nodes(g, md.n, NULL) == GCUT_OK,
              "create");
        for (k = 0; k < md.n; k++) gcut_graph_add_tweights(g, k, md.cs[k], md.ct[k]);
        if (md.m > 0 && c % 3 == 0) { /* a negative capacity: refused, nothing added */
            int bad = rng_int(&r, md.m);
            CHECK(set_edges_of(g, &md, &r, bad) == GCUT_EINVAL, "seed %lu: negative capacity accepted", seed);
            CHECK(gcut_graph_edge_count(g) == 0 && strstr(gcut_graph_errmsg(g), "negative") != NULL,
                  "seed %lu: after EINVAL: %ld edges, '%s'", seed, (long)gcut_graph_edge_count(g),
                  gcut_graph_errmsg(g));
        }
        CHECK(set_edges_of(g, &md, &r, -1) == GCUT_OK, "seed %lu: %s", seed, gcut_graph_errmsg(g));
        CHECK(gcut_graph_edge_count(g) == md.m, "seed %lu: %ld edges, want %d", seed,
              (long)gcut_graph_edge_count(g), md.m);
        gcut_graph_set_option(g, GCUT_OPT_ALGORITHM, random_algo(&r));
        CHECK(gcut_graph_maxflow(g, 0, &flow) == GCUT_OK, "seed %lu: %s", seed, gcut_graph_errmsg(g));
        verify(&md, g, flow, "set_edges", seed, real, 1);
        {
            /* the bulk read of a random range equals the per-edge one */
            double bulk[64];
            int lo = md.m ? rng_int(&r, md.m) : 0, cnt = md.m - lo < 64 ? md.m - lo : 64;
            CHECK(gcut_graph_get_edge_flows(g, lo, (size_t)cnt, bulk) == GCUT_OK, "seed %lu: %s", seed,
                  gcut_graph_errmsg(g));
            for (k = 0; k < md.m; k++) {
                double f, rf, rr;
                gcut_graph_edge_flow(g, k, &f, &rf, &rr);
                CHECK(close_enough(rf, md.e[k].cap - f, real) && close_enough(rr, md.e[k].rev + f, real),
                      "seed %lu: edge %d: residuals %g %g, flow %g, capacities %g %g", seed, k, rf, rr, f,
                      md.e[k].cap, md.e[k].rev);
                CHECK(k < lo || k >= lo + cnt || bulk[k - lo] == f, "seed %lu: edge %d: bulk flow %g, edge_flow %g",
                      seed, k, k >= lo && k < lo + cnt ? bulk[k - lo] : 0.0, f);
            }
        }
        for (round = 0; round < 3; round++) {
            int q, reuse = rng_int(&r, 2);
            for (q = 0; q < 3; q++) {
                int kind = rng_int(&r, 4), i = rng_int(&r, md.n), j = rng_int(&r, md.n);
                if (!change_caps(&md, g, &r, kind, i, real) && i != j) {
                    double a = rcap(&r, real), b = rcap(&r, real);
                    CHECK(gcut_graph_add_edge(g, i, j, a, b, NULL) == GCUT_OK, "%s", gcut_graph_errmsg(g));
                    add_medge(&md, i, j, a, b);
                }
            }
            gcut_graph_set_option(g, GCUT_OPT_ALGORITHM, random_algo(&r));
            CHECK(gcut_graph_maxflow(g, reuse ? GCUT_REUSE_TREES : 0, &flow) == GCUT_OK, "seed %lu: %s",
                  seed, gcut_graph_errmsg(g));
            verify(&md, g, flow, "set_edges, re-solve", seed, real, 0);
        }
        /* reset and build again in the same arrays */
        gcut_graph_reset(g);
        CHECK(gcut_graph_add_nodes(g, md.n, NULL) == GCUT_OK, "add_nodes after reset");
        for (k = 0; k < md.n; k++) gcut_graph_add_tweights(g, k, md.cs[k], md.ct[k]);
        CHECK(set_edges_of(g, &md, &r, -1) == GCUT_OK, "seed %lu: again: %s", seed, gcut_graph_errmsg(g));
        CHECK(gcut_graph_maxflow(g, 0, &flow) == GCUT_OK, "seed %lu: %s", seed, gcut_graph_errmsg(g));
        verify(&md, g, flow, "set_edges after reset", seed, real, 1);
        gcut_graph_free(g);
        model_free(&md);
    }
}

static void set_edges_oom(void)
{
    model md;
    rng r, r2;
    long k, total = 0;
    double ref = -1, f;
    count_alloc ca;
    gcut_graph *g;
    gcut_status st;
    rng_seed(&r, 31);
    random_model(&md, &r, 40, 150, 0);
    for (k = -1;; k++) {
        ca_init(&ca, k);
        CHECK(gcut_graph_create(&g, 0, 0, &ca.a) == GCUT_OK || k >= 0, "create");
        if (g == NULL) continue;
        if (gcut_graph_add_nodes(g, md.n, NULL) != GCUT_OK) { gcut_graph_free(g); continue; }
        rng_seed(&r2, 5);
        st = set_edges_of(g, &md, &r2, -1);
        if (st == GCUT_OK) st = gcut_graph_maxflow(g, 0, &f);
        if (k < 0) { ref = f; total = ca.count; CHECK(st == GCUT_OK, "oom reference"); }
        else if (st != GCUT_OK) {
            CHECK(st == GCUT_ENOMEM, "k=%ld: status %d", k, (int)st);
            ca.fail_at = -1; /* the handle is still usable */
            st = gcut_graph_edge_count(g) == md.m ? GCUT_OK : set_edges_of(g, &md, &r2, -1);
            if (st == GCUT_OK) st = gcut_graph_maxflow(g, 0, &f);
            CHECK(st == GCUT_OK && f == ref, "k=%ld: after ENOMEM: %s", k, gcut_graph_errmsg(g));
        } else CHECK(f == ref, "k=%ld: flow %g, want %g", k, f, ref);
        gcut_graph_free(g);
        CHECK(ca.live_bytes == 0, "k=%ld: leaked %ld bytes", k, ca.live_bytes);
        if (k >= total) break;
    }
    model_free(&md);
}

/* Allocation failure at every k of build + EIBFS solve + re-solve. */
static int oom_script(count_alloc *ca, double *fl, long *n_enomem)
{
    model md;
    rng r;
    gcut_graph *g;
    gcut_status st;
    int ok = 1;
    rng_seed(&r, 99);
    random_model(&md, &r, 30, 90, 0);
    g = build_with(&md, &ca->a, GCUT_ALGO_EIBFS);
    if (g == NULL) { model_free(&md); fl[0] = fl[1] = -1; return 1; }
    st = gcut_graph_maxflow(g, 0, &fl[0]);
    if (st == GCUT_ENOMEM) {
        (*n_enomem)++;
        ok &= gcut_graph_errmsg(g)[0] != '\0';
        ca->fail_at = -1;
        st = gcut_graph_maxflow(g, 0, &fl[0]);
    }
    ok &= st == GCUT_OK;
    gcut_graph_add_tweights(g, 3, 7, 0);
    gcut_graph_add_tweights(g, 4, 0, 9);
    st = gcut_graph_maxflow(g, GCUT_REUSE_TREES, &fl[1]);
    if (st == GCUT_ENOMEM) {
        (*n_enomem)++;
        ca->fail_at = -1;
        st = gcut_graph_maxflow(g, GCUT_REUSE_TREES, &fl[1]);
    }
    ok &= st == GCUT_OK;
    gcut_graph_free(g);
    model_free(&md);
    return ok;
}

static void oom_loop(void)
{
    long k, total, n_enomem = 0, e;
    double ref[2], fl[2];
    count_alloc ca;
    ca_init(&ca, -1);
    CHECK(oom_script(&ca, ref, &n_enomem), "script without failures");
    CHECK(ref[0] > 0 && ref[1] > ref[0], "script flows %g %g", ref[0], ref[1]);
    CHECK(ca.live_bytes == 0, "leak");
    total = ca.count;
    for (k = 0; k <= total; k++) {
        e = 0;
        ca_init(&ca, k);
        CHECK(oom_script(&ca, fl, &e), "k=%ld: script failed", k);
        CHECK(fl[0] == -1 || (fl[0] == ref[0] && fl[1] == ref[1]), "k=%ld: flows %g %g, want %g %g", k, fl[0],
              fl[1], ref[0], ref[1]);
        CHECK(ca.live_bytes == 0 && ca.live_blocks == 0, "k=%ld: leaked %ld bytes", k, ca.live_bytes);
        n_enomem += e;
    }
    CHECK(n_enomem >= 2, "only %ld solve allocation failures reported ENOMEM", n_enomem);
}

/* A memory limit just above the graph: the EIBFS solve's temporary arrays do
 * not fit -> GCUT_ELIMIT with a message, graph unchanged; BK still solves. */
static void limit_case(void)
{
    model md;
    rng r;
    gcut_graph *g;
    double f = -1, fb;
    size_t used;
    rng_seed(&r, 5);
    random_model(&md, &r, 200, 800, 0);
    g = build(&md, GCUT_ALGO_BK);
    CHECK(gcut_graph_maxflow(g, 0, &f) == GCUT_OK, "limit: first solve");
    used = gcut_graph_memory_used(g);
    gcut_graph_set_option(g, GCUT_OPT_MEMORY_LIMIT, (double)used + 64);
    gcut_graph_set_option(g, GCUT_OPT_ALGORITHM, GCUT_ALGO_EIBFS);
    CHECK(gcut_graph_maxflow(g, 0, &fb) == GCUT_ELIMIT, "limit: want GCUT_ELIMIT");
    CHECK(strstr(gcut_graph_errmsg(g), "limit") != NULL, "limit message: %s", gcut_graph_errmsg(g));
    gcut_graph_set_option(g, GCUT_OPT_ALGORITHM, GCUT_ALGO_BK);
    CHECK(gcut_graph_maxflow(g, 0, &fb) == GCUT_OK && fb == f, "limit: BK after ELIMIT: %g vs %g", fb, f);
    gcut_graph_free(g);
    model_free(&md);
}

int main(int argc, char **argv)
{
    int n = argc > 1 ? atoi(argv[1]) : 6000;
    unsigned long seed = argc > 2 ? strtoul(argv[2], NULL, 10) : 1;
    random_cases(n, seed);
    inf_cases(n / 3 + 10, seed);
    grid_cases(seed);
    layered_cases(seed);
    hub_cases(n / 20 + 5, seed);
    set_edges_cases(n / 6 + 10, seed);
    set_edges_oom();
    if (n >= 2000) auto_cases(); /* larger graphs: not in the reduced runs */
    oom_loop();
    limit_case();
    return t_report("test_alt");
}
