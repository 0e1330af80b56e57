/*
 * test_preflow.c -- the chain pre-flow before a fresh BK solve
 * (libgc/src/maxflow_preflow.c, GCUT_OPT_PREFLOW) against the Edmonds-Karp
 * oracle (tests/oracle/ek.c) and against BK without it:
 *   - seeded random 2-D grids in scan order (N4 and N8; asymmetric and zero
 *     capacities, missing edges, weak or strong t-links of both signs) in the
 *     node-contiguous form, pre-flow forced: flow == oracle, the cut has
 *     capacity == flow, residuals >= 0, gcut__graph_check, and the same
 *     segmentation as BK without the pre-flow (the sink side of a maximum flow
 *     is unique); the pre-flow must have delivered part of the flow, never
 *     more than all of it;
 *   - random graphs without grid structure (chains only where arcs i -> i+1
 *     happen to exist), same checks;
 *   - a second fresh solve of a solved graph (the pre-flow then starts from a
 *     residual state), and GCUT_REUSE_TREES re-solves after random capacity
 *     changes: the oracle's value every time;
 *   - infinite capacities: the same status and flow as without the pre-flow;
 *     real-valued capacities: no pre-flow (exactness), correct flow;
 *   - the AUTO rule: it runs on a weak-data grid of >= 4096 nodes, not on a
 *     strong-data one, not on a linked (not node-contiguous) graph, not with
 *     GCUT_PREFLOW_NONE; the option's values and errors;
 *   - allocation failure at every k: GCUT_ENOMEM or the right flow, no leak.
 * Usage: test_preflow [n_cases] [seed]   (defaults 3000, 1)
 */
#include "testmodel.h"

/* The model as a gcut graph; csr: in the node-contiguous form (as the DIMACS
 * reader leaves it).  NULL if an allocation failed. */
static gcut_graph *build_with(const model *md, const gcut_allocator *a, int preflow, int csr)
{
    gcut_graph *g;
    int k;
    if (gcut_graph_create(&g, md->n, md->m, a) != GCUT_OK) return NULL;
    if (gcut_graph_add_nodes(g, md->n, NULL) != GCUT_OK) goto fail;
    CHECK(gcut_graph_set_option(g, GCUT_OPT_ALGORITHM, GCUT_ALGO_BK) == GCUT_OK, "algo");
    CHECK(gcut_graph_set_option(g, GCUT_OPT_PREFLOW, preflow) == GCUT_OK, "preflow option");
    CHECK(gcut_graph_set_option(g, GCUT_OPT_ORDER, GCUT_ORDER_NONE) == GCUT_OK, "order option");
    for (k = 0; k < md->n; k++)
        if (gcut_graph_add_tweights(g, k, md->cs[k], md->ct[k]) != GCUT_OK) goto fail;
    for (k = 0; k < md->m; k++)
        if (gcut_graph_add_edge(g, md->e[k].i, md->e[k].j, md->e[k].cap, md->e[k].rev, NULL) != GCUT_OK)
            goto fail;
    if (csr && (gcut__graph_to_csr(g) != GCUT_OK || gcut__graph_solver_buffers(g) != GCUT_OK)) goto fail;
    return g;
fail:
    gcut_graph_free(g);
    return NULL;
}

static gcut_graph *build(const model *md, int preflow, int csr)
{
    gcut_graph *g = build_with(md, NULL, preflow, csr);
    CHECK(g != NULL, "build");
    return g;
}

/* A W x H grid in scan order.  weak: t-links small against the edges (as in
 * alpha-expansion moves), else as strong as them.  n8: diagonals too. */
static void grid_model(model *md, rng *r, int W, int H, int weak, int n8, int inf, int holes)
{
    int x, y, k;
    model_init(md, W * H);
    for (k = 0; k < md->n; k++) {
        int v = weak ? rng_int(r, 7) - 3 : rng_int(r, 41) - 20;
        if (rng_int(r, 5) == 0) { md->cs[k] = rng_int(r, 4); md->ct[k] = rng_int(r, 4); }
        else if (v > 0) md->cs[k] = v;
        else md->ct[k] = -v;
    }
    for (y = 0; y < H; y++)
        for (x = 0; x < W; x++) {
            int p = y * W + x, d;
            for (d = 0; d < (n8 ? 4 : 2); d++) {
                int xx = x + (d == 0 ? 1 : d == 1 ? 0 : d == 2 ? 1 : -1), yy = y + (d == 0 ? 0 : 1);
                double c, rv;
                if (xx < 0 || xx >= W || yy >= H || (holes && rng_int(r, 10) == 0)) continue; /* some missing */
                c = (double)rng_int(r, weak ? 30 : 10);
                rv = rng_int(r, 3) == 0 ? (double)rng_int(r, weak ? 30 : 10) : c; /* asymmetric */
                if (rng_int(r, 8) == 0) c = 0;
                add_medge(md, p, yy * W + xx, c, rv);
            }
        }
    if (inf)
        for (k = 0; k < inf; k++) {
            int i = rng_int(r, md->n);
            if (rng_int(r, 2) && md->m > 0) md->e[rng_int(r, md->m)].cap = GCUT_INF;
            else if (rng_int(r, 2)) md->cs[i] = GCUT_INF;
            else md->ct[i] = GCUT_INF;
        }
}

static void random_model(model *md, rng *r, int n, int m)
{
    int k;
    model_init(md, n);
    random_tlinks(md, r, 0);
    for (k = 0; k < m && n >= 2; k++) {
        int i = rng_int(r, n), j = rng_int(r, 3) ? i + 1 + rng_int(r, 3) : rng_int(r, n);
        if (j >= n || i == j) continue;
        add_medge(md, i, j, rcap(r, 0), rng_int(r, 2) ? rcap(r, 0) : 0);
    }
}

/* Solve md with the pre-flow forced and without; check both. */
static void solve_both(model *md, rng *r, const char *what, unsigned long seed, int expect_pre)
{
    gcut_graph *g = build(md, GCUT_PREFLOW_CHAINS, 1), *b = build(md, GCUT_PREFLOW_NONE, 1);
    unsigned char *sa = malloc((size_t)md->n + 1), *sb = malloc((size_t)md->n + 1);
    double fa, fb;
    int k;
    CHECK(gcut_graph_maxflow(g, 0, &fa) == GCUT_OK, "%s seed %lu: %s", what, seed, gcut_graph_errmsg(g));
    CHECK(gcut_graph_maxflow(b, 0, &fb) == GCUT_OK, "%s seed %lu: %s", what, seed, gcut_graph_errmsg(b));
    CHECK(b->pre_flow == 0, "%s seed %lu: GCUT_PREFLOW_NONE ran the pre-flow", what, seed);
    CHECK(g->pre_flow >= 0 && g->pre_flow <= fa, "%s seed %lu: pre-flow %g of %g", what, seed,
          g->pre_flow, fa);
    if (expect_pre) CHECK(g->pre_flow > 0, "%s seed %lu: no pre-flow", what, seed);
    verify_flow(md, g, fa, what, seed, 0);
    CHECK(fa == fb, "%s seed %lu: %.17g with the pre-flow, %.17g without", what, seed, fa, fb);
    CHECK(gcut_graph_get_segments(g, sa, (size_t)md->n) == GCUT_OK, "segments");
    CHECK(gcut_graph_get_segments(b, sb, (size_t)md->n) == GCUT_OK, "segments");
    CHECK(memcmp(sa, sb, (size_t)md->n) == 0, "%s seed %lu: segmentation differs", what, seed);
    /* a second fresh solve starts the pre-flow from the residual graph */
    CHECK(gcut_graph_maxflow(g, 0, &fa) == GCUT_OK, "%s again", what);
    verify_flow(md, g, fa, "fresh solve of a solved graph", seed, 0);
    if (rng_int(r, 4) == 0) new_seeds(md, g, r);
    /* re-solves after capacity changes, reusing the trees or not */
    for (k = 0; k < 4; k++) {
        int c, flags = rng_int(r, 2) ? GCUT_REUSE_TREES : 0;
        for (c = 0; c < 1 + rng_int(r, 6); c++)
            change_caps(md, g, r, rng_int(r, 3), rng_int(r, md->n), 0);
        CHECK(gcut_graph_maxflow(g, flags, &fa) == GCUT_OK, "%s re-solve: %s", what, gcut_graph_errmsg(g));
        verify_flow(md, g, fa, flags ? "re-solve (trees)" : "re-solve (fresh)", seed, 0);
    }
    gcut_graph_free(g);
    gcut_graph_free(b);
    free(sa);
    free(sb);
}

static void grid_cases(int ncases, unsigned long seed0)
{
    int c;
    for (c = 0; c < ncases; c++) {
        unsigned long seed = seed0 * 1000003UL + (unsigned long)c;
        rng r;
        model md;
        int W, H;
        rng_seed(&r, seed);
        W = 2 + rng_int(&r, 30);
        H = 1 + rng_int(&r, 20);
        grid_model(&md, &r, W, H, rng_int(&r, 2), rng_int(&r, 4) == 0, 0, rng_int(&r, 2));
        solve_both(&md, &r, "grid", seed, 0);
        model_free(&md);
    }
}

static void random_cases(int ncases, unsigned long seed0)
{
    int c;
    for (c = 0; c < ncases; c++) {
        unsigned long seed = seed0 * 7919UL + (unsigned long)c;
        rng r;
        model md;
        int n;
        rng_seed(&r, seed);
        n = 2 + rng_int(&r, 40);
        random_model(&md, &r, n, rng_int(&r, 4 * n));
        solve_both(&md, &r, "random", seed, 0);
        model_free(&md);
    }
}

/* A chain where the whole flow goes along the row: the pre-flow delivers it. */
static void chain_case(void)
{
    model md;
    rng r;
    gcut_graph *g;
    double f;
    int k;
    rng_seed(&r, 5);
    model_init(&md, 10);
    md.cs[0] = 7;
    md.ct[9] = 5;
    for (k = 0; k + 1 < 10; k++) add_medge(&md, k, k + 1, 6, 0);
    g = build(&md, GCUT_PREFLOW_CHAINS, 1);
    CHECK(gcut_graph_maxflow(g, 0, &f) == GCUT_OK && f == 5, "chain flow %g", f);
    CHECK(g->pre_flow == 5 && g->n_aug == 0, "chain: pre-flow %g, %ld augmentations", g->pre_flow,
          g->n_aug);
    gcut_graph_free(g);
    solve_both(&md, &r, "chain", 5, 1); /* changes md's capacities: last */
    model_free(&md);
}

static void inf_and_real_cases(int ncases, unsigned long seed0)
{
    int c;
    for (c = 0; c < ncases; c++) {
        unsigned long seed = seed0 * 31337UL + (unsigned long)c;
        rng r;
        model md;
        gcut_graph *g, *b;
        double fa = -1, fb = -2;
        gcut_status sa, sb;
        rng_seed(&r, seed);
        grid_model(&md, &r, 2 + rng_int(&r, 12), 1 + rng_int(&r, 10), rng_int(&r, 2), 0,
                   1 + rng_int(&r, 3), 1);
        g = build(&md, GCUT_PREFLOW_CHAINS, 1);
        b = build(&md, GCUT_PREFLOW_NONE, 1);
        sa = gcut_graph_maxflow(g, 0, &fa);
        sb = gcut_graph_maxflow(b, 0, &fb);
        CHECK(sa == sb, "inf seed %lu: status %d with the pre-flow, %d without", seed, sa, sb);
        if (sa == GCUT_OK) {
            CHECK(fa == fb, "inf seed %lu: flows %g %g", seed, fa, fb);
            verify_flow(&md, g, fa, "inf", seed, 0);
        }
        gcut_graph_free(g);
        gcut_graph_free(b);
        model_free(&md);
    }
    /* real capacities: the pre-flow stays off (its sums are exact only for integers) */
    for (c = 0; c < 50; c++) {
        rng r;
        model md;
        gcut_graph *g;
        double f;
        int k;
        rng_seed(&r, 4242UL + (unsigned long)c);
        grid_model(&md, &r, 3 + rng_int(&r, 10), 2 + rng_int(&r, 8), 1, 0, 0, 1);
        for (k = 0; k < md.n; k++) md.cs[k] += 0.25;
        g = build(&md, GCUT_PREFLOW_CHAINS, 1);
        CHECK(gcut_graph_maxflow(g, 0, &f) == GCUT_OK, "real");
        CHECK(g->pre_flow == 0, "real capacities: pre-flow ran");
        verify_flow(&md, g, f, "real", 4242UL + (unsigned long)c, 1);
        gcut_graph_free(g);
        model_free(&md);
    }
}

static void auto_cases(void)
{
    rng r;
    model md;
    gcut_graph *g;
    double f, v;
    rng_seed(&r, 77);
    /* weak data, 80 x 60 = 4800 nodes, all edges (3.96 arcs per node): AUTO runs it,
     * on the node-contiguous form only, and with 32-bit ids only (with 64-bit ids
     * the graph plus the pre-flow's arrays would need more memory than
     * Kolmogorov's maxflow 3.0x) */
    grid_model(&md, &r, 80, 60, 1, 0, 0, 0);
    g = build(&md, GCUT_PREFLOW_AUTO, 1);
    CHECK(gcut_graph_get_option(g, GCUT_OPT_PREFLOW, &v) == GCUT_OK && v == GCUT_PREFLOW_AUTO, "default");
    CHECK(gcut_graph_maxflow(g, 0, &f) == GCUT_OK, "auto weak");
#ifdef GCUT_INDEX64
    CHECK(g->pre_flow == 0, "AUTO ran the pre-flow with 64-bit ids");
    verify_flow(&md, g, f, "auto weak", 77, 0);
    gcut_graph_free(g);
#else
    CHECK(g->pre_flow > 0, "AUTO did not run the pre-flow on a weak-data grid");
    verify_flow(&md, g, f, "auto weak", 77, 0);
    gcut_graph_free(g);
    {   /* the pre-flow's temporary memory, measured: 6 doubles per node */
        count_alloc ca;
        long before, extra;
        ca_init(&ca, -1);
        g = build_with(&md, &ca.a, GCUT_PREFLOW_AUTO, 1);
        CHECK(g != NULL, "build (counted)");
        before = ca.live_bytes;
        ca.max_live = before;
        CHECK(gcut_graph_maxflow(g, 0, &f) == GCUT_OK && g->pre_flow > 0, "auto weak (counted)");
        extra = ca.max_live - before;
        printf("pre-flow temporary memory: %ld bytes for %d nodes (%.1f per node), graph %ld bytes\n",
               extra, md.n, (double)extra / md.n, before);
        CHECK(extra == (long)(6 * sizeof(double)) * md.n, "pre-flow took %ld bytes, not 48 per node", extra);
        CHECK(ca.live_bytes == before, "pre-flow left %ld bytes allocated", ca.live_bytes - before);
        gcut_graph_free(g);
    }
#endif
    g = build(&md, GCUT_PREFLOW_AUTO, 0);
    CHECK(gcut_graph_maxflow(g, 0, &f) == GCUT_OK, "auto weak linked");
#ifndef GCUT_ARCS_CSR /* there every graph is node-contiguous from its first solve on */
    CHECK(g->pre_flow == 0, "pre-flow ran on a linked graph");
#endif
    verify_flow(&md, g, f, "auto weak linked", 77, 0);
    gcut_graph_free(g);
    g = build(&md, GCUT_PREFLOW_NONE, 1);
    CHECK(gcut_graph_maxflow(g, 0, &f) == GCUT_OK && g->pre_flow == 0, "NONE");
    gcut_graph_free(g);
    model_free(&md);
    /* weak data with a tenth of the edges missing (3.6 arcs per node): the memory
     * bound keeps AUTO off */
    grid_model(&md, &r, 80, 60, 1, 0, 0, 1);
    g = build(&md, GCUT_PREFLOW_AUTO, 1);
    CHECK(gcut_graph_maxflow(g, 0, &f) == GCUT_OK, "auto sparse");
    CHECK(g->pre_flow == 0, "AUTO ran the pre-flow on a sparse grid");
    gcut_graph_free(g);
    model_free(&md);
    /* strong data: not run */
    grid_model(&md, &r, 80, 60, 0, 0, 0, 0);
    g = build(&md, GCUT_PREFLOW_AUTO, 1);
    CHECK(gcut_graph_maxflow(g, 0, &f) == GCUT_OK, "auto strong");
    CHECK(g->pre_flow == 0, "AUTO ran the pre-flow on a strong-data grid (%g)", g->pre_flow);
    verify_flow(&md, g, f, "auto strong", 78, 0);
    /* option errors leave the value */
    CHECK(gcut_graph_set_option(g, GCUT_OPT_PREFLOW, 3) == GCUT_EINVAL, "bad value accepted");
    CHECK(gcut_graph_set_option(g, GCUT_OPT_PREFLOW, -1) == GCUT_EINVAL, "bad value accepted");
    CHECK(strstr(gcut_graph_errmsg(g), "preflow") != NULL, "message: %s", gcut_graph_errmsg(g));
    CHECK(gcut_graph_get_option(g, GCUT_OPT_PREFLOW, &v) == GCUT_OK && v == GCUT_PREFLOW_AUTO, "kept");
    gcut_graph_free(g);
    model_free(&md);
}

static int oom_script(count_alloc *ca, const model *md, double *fl, long *n_enomem)
{
    gcut_graph *g = build_with(md, &ca->a, GCUT_PREFLOW_CHAINS, 1);
    gcut_status st;
    if (g == NULL) { fl[0] = -1; return 1; }
    st = gcut_graph_maxflow(g, 0, &fl[0]);
    if (st == GCUT_ENOMEM) {
        (*n_enomem)++;
        ca->fail_at = -1;
        st = gcut_graph_maxflow(g, 0, &fl[0]);
    }
    gcut_graph_free(g);
    return st == GCUT_OK;
}

static void oom_loop(void)
{
    model md;
    rng r;
    count_alloc ca;
    long k, total, e = 0;
    double ref, fl;
    rng_seed(&r, 11);
    grid_model(&md, &r, 12, 9, 1, 0, 0, 1);
    ca_init(&ca, -1);
    CHECK(oom_script(&ca, &md, &ref, &e), "script without failures");
    CHECK(ref == ek_of(&md, NULL), "oom reference flow");
    total = ca.count;
    for (k = 0; k <= total; k++) {
        ca_init(&ca, k);
        CHECK(oom_script(&ca, &md, &fl, &e), "k=%ld: script failed", k);
        CHECK(fl == -1 || fl == ref, "k=%ld: flow %g, want %g", k, fl, ref);
        CHECK(ca.live_bytes == 0 && ca.live_blocks == 0, "k=%ld: leaked %ld bytes", k, ca.live_bytes);
    }
    model_free(&md);
}

int main(int argc, char **argv)
{
    int n = argc > 1 ? atoi(argv[1]) : 3000;
    unsigned long seed = argc > 2 ? strtoul(argv[2], NULL, 10) : 1;
    chain_case();
    grid_cases(n, seed);
    random_cases(n / 3, seed);
    inf_and_real_cases(n / 10, seed);
    auto_cases();
    oom_loop();
    if (t_failures) {
        fprintf(stderr, "test_preflow: %d failures\n", t_failures);
        return 1;
    }
    printf("test_preflow: OK\n");
    return 0;
}
