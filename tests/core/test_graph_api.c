/*
 * test_graph_api.c -- the gcut_graph API at its edges:
 *   - every bad-input case returns its status, a message naming the call and
 *     the values, leaves the graph unchanged, and leaks nothing (counting
 *     allocator);
 *   - infinite capacities: finite flows stay exact, an infinite s-t path gives
 *     GCUT_EINFINITE (no hang);
 *   - integer exactness: sums reaching 2^53 give GCUT_EOVERFLOW; large exact
 *     integer flows are exact;
 *   - limits: GCUT_OPT_MAX_NODES / MAX_ARCS / MEMORY_LIMIT give GCUT_ELIMIT;
 *   - allocation-failure loop: the k-th allocation fails, for every k, over a
 *     scripted build / solve / change / re-solve sequence; the failing call
 *     returns GCUT_ENOMEM and is retried, the final flow must be right, nothing
 *     leaks;
 *   - reset, memory_used vs estimate_bytes, options, edge flows, segments.
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "testutil.h"
#include "graph_internal.h"

static gcut_graph *mk(count_alloc *ca, int nodes)
{
    gcut_graph *g = NULL;
    CHECK(gcut_graph_create(&g, nodes, 4, ca ? &ca->a : NULL) == GCUT_OK, "create");
    if (g && nodes) gcut_graph_add_nodes(g, nodes, NULL);
    return g;
}

#define EXPECT(call, code, msg)                                                             \
    do {                                                                                    \
        gcut_status st_ = (call);                                                           \
        CHECK(st_ == (code), "%s returned %d (%s), expected %d", #call, st_,                \
              gcut_graph_errmsg(g), code);                                                  \
        const char *m_ = (msg);                                                             \
        if (m_ != NULL)                                                                     \
            CHECK(strcmp(gcut_graph_errmsg(g), m_) == 0, "%s: message\n  got:      %s\n  expected: %s", \
                  #call, gcut_graph_errmsg(g), m_);                                         \
    } while (0)

static void bad_input(void)
{
    count_alloc ca;
    gcut_graph *g;
    gcut_index ii[3] = {0, 1, 9}, jj[3] = {1, 2, 0}, id;
    double c3[3] = {1, 2, 3}, nanv = NAN;
    double flow;
    unsigned char seg[5];
    double v;
    ca_init(&ca, -1);
    g = mk(&ca, 5);

    /* NULL handles */
    CHECK(gcut_graph_create(NULL, 0, 0, NULL) == GCUT_EINVAL, "create(NULL)");
    CHECK(gcut_graph_add_nodes(NULL, 1, NULL) == GCUT_EINVAL, "NULL");
    CHECK(gcut_graph_add_edge(NULL, 0, 1, 1, 1, NULL) == GCUT_EINVAL, "NULL");
    CHECK(gcut_graph_maxflow(NULL, 0, NULL) == GCUT_EINVAL, "NULL");
    CHECK(gcut_graph_segment(NULL, 0) == -1, "NULL");
    CHECK(strlen(gcut_graph_errmsg(NULL)) > 0, "errmsg(NULL)");
    gcut_graph_free(NULL);
    gcut_graph_reset(NULL);
    gcut_graph_free(g);
    CHECK(gcut_graph_create(&g, -1, 0, NULL) == GCUT_EINVAL && g == NULL, "negative hint");
    g = mk(&ca, 5);

    /* ids */
    EXPECT(gcut_graph_add_edge(g, 7, 1, 1, 1, NULL), GCUT_ERANGE, "add_edge: node 7 not in [0,5)");
    EXPECT(gcut_graph_add_edge(g, 0, -1, 1, 1, NULL), GCUT_ERANGE, "add_edge: node -1 not in [0,5)");
    EXPECT(gcut_graph_add_tweights(g, 5, 1, 1), GCUT_ERANGE, "add_tweights: node 5 not in [0,5)");
    EXPECT(gcut_graph_mark_node(g, 5), GCUT_ERANGE, "mark_node: node 5 not in [0,5)");
    EXPECT(gcut_graph_set_edge_capacity(g, 0, 1, 1), GCUT_ERANGE, "set_edge_capacity: edge 0 not in [0,0)");
    EXPECT(gcut_graph_edge_flow(g, 3, &flow, NULL, NULL), GCUT_ERANGE, "edge_flow: edge 3 not in [0,0)");
    EXPECT(gcut_graph_add_nodes(g, -2, NULL), GCUT_EINVAL, "add_nodes: n = -2 < 0");
    /* capacities */
    EXPECT(gcut_graph_add_edge(g, 0, 1, -1, 0, NULL), GCUT_EINVAL, "add_edge(0, 1): capacity -1 is negative or NaN");
    EXPECT(gcut_graph_add_edge(g, 0, 1, 1, nanv, NULL), GCUT_EINVAL, "add_edge(0, 1): capacity nan is negative or NaN");
    EXPECT(gcut_graph_add_edge(g, 0, 1, -GCUT_INF, 0, NULL), GCUT_EINVAL, "add_edge(0, 1): capacity -inf is negative or NaN");
    EXPECT(gcut_graph_add_tweights(g, 2, -3, 0), GCUT_EINVAL, "add_tweights: node 2: negative capacity -3 before the first maxflow");
    EXPECT(gcut_graph_add_tweights(g, 2, 0, nanv), GCUT_EINVAL, "add_tweights: node 2: capacity nan is NaN or -inf");
    EXPECT(gcut_graph_add_tweights(g, 2, -GCUT_INF, 0), GCUT_EINVAL, "add_tweights: node 2: capacity -inf is NaN or -inf");
    /* bulk: all checked before any is added */
    EXPECT(gcut_graph_add_edges(g, 3, ii, jj, c3, c3), GCUT_ERANGE, "add_edges: edge 2: node 9 not in [0,5)");
    CHECK(gcut_graph_edge_count(g) == 0, "bulk partially applied");
    EXPECT(gcut_graph_add_edges(g, 3, NULL, jj, c3, c3), GCUT_EINVAL, "add_edges: NULL array (n = 3)");
    EXPECT(gcut_graph_add_tweights_bulk(g, 3, ii, c3, c3), GCUT_ERANGE, "add_tweights_bulk: node 9 not in [0,5) at entry 2 (node 9)");
    CHECK(gcut_graph_flow(g) == 0, "bulk t-links partially applied");
    /* results before a solve */
    CHECK(gcut_graph_segment(g, 0) == -1, "segment before solve");
    EXPECT(gcut_graph_get_segments(g, seg, 5), GCUT_EMISUSE, "get_segments: no maxflow has run");
    EXPECT(gcut_graph_get_segments(g, seg, 4), GCUT_EINVAL, "get_segments: n = 4 but the graph has 5 nodes");
    /* options */
    EXPECT(gcut_graph_set_option(g, 99, 1), GCUT_EINVAL, "set_option: unknown option 99");
    EXPECT(gcut_graph_set_option(g, GCUT_OPT_MAX_NODES, -1), GCUT_EINVAL, "set_option: option 1: negative limit -1");
    EXPECT(gcut_graph_set_option(g, GCUT_OPT_ALGORITHM, 7), GCUT_EINVAL, "set_option: unknown algorithm 7");
    EXPECT(gcut_graph_set_option(g, GCUT_OPT_THREADS, 0), GCUT_EINVAL, "set_option: threads 0 not in [1,1024]");
    EXPECT(gcut_graph_get_option(g, 99, &v), GCUT_EINVAL, "get_option: unknown option 99");
    EXPECT(gcut_graph_set_option(g, GCUT_OPT_ALGORITHM, GCUT_ALGO_BK), GCUT_OK, NULL);
    CHECK(gcut_graph_get_option(g, GCUT_OPT_ALGORITHM, &v) == GCUT_OK && v == GCUT_ALGO_BK, "algorithm stored");
    EXPECT(gcut_graph_maxflow(g, 8, &flow), GCUT_EINVAL, "maxflow: unknown flags 8");
    /* a loop is a no-op */
    EXPECT(gcut_graph_add_edge(g, 3, 3, 1, 1, &id), GCUT_OK, NULL);
    CHECK(id == -1 && gcut_graph_edge_count(g) == 0, "loop");
    /* still a working graph */
    gcut_graph_add_tweights(g, 0, 4, 0);
    gcut_graph_add_tweights(g, 2, 0, 3);
    gcut_graph_add_edge(g, 0, 1, 2, 0, &id);
    gcut_graph_add_edge(g, 1, 2, 5, 0, NULL);
    EXPECT(gcut_graph_maxflow(g, GCUT_REUSE_TREES, &flow), GCUT_OK, NULL); /* reuse before a first solve: fresh */
    CHECK(flow == 2, "flow %g", flow);
    CHECK(gcut_graph_get_segments(g, seg, 5) == GCUT_OK && seg[0] == GCUT_SOURCE && seg[2] == GCUT_SINK, "segments");
    CHECK(gcut_graph_segment(g, 1) == GCUT_SINK && gcut_graph_segment(g, 5) == -1, "segment");
    {
        double f, rf, rr;
        CHECK(gcut_graph_edge_flow(g, id, &f, &rf, &rr) == GCUT_OK && f == 2 && rf == 0 && rr == 2, "edge flow %g %g %g", f, rf, rr);
    }
    /* a re-solve with nothing changed, and one with only a marked node */
    EXPECT(gcut_graph_maxflow(g, GCUT_REUSE_TREES, &flow), GCUT_OK, NULL);
    CHECK(flow == 2, "flow %g", flow);
    EXPECT(gcut_graph_mark_node(g, 1), GCUT_OK, NULL);
    EXPECT(gcut_graph_maxflow(g, GCUT_REUSE_TREES, &flow), GCUT_OK, NULL);
    CHECK(flow == 2 && gcut__graph_check(g) == 0, "flow %g", flow);
    /* negative t-deltas allowed after a solve */
    EXPECT(gcut_graph_add_tweights(g, 0, -1, 0), GCUT_OK, NULL);
    EXPECT(gcut_graph_set_edge_capacity(g, id, -1, 0), GCUT_EINVAL, "set_edge_capacity(0, 1): capacity -1 is negative or NaN");
    EXPECT(gcut_graph_maxflow(g, GCUT_REUSE_TREES, &flow), GCUT_OK, NULL);
    CHECK(flow == 2, "flow %g", flow);
    EXPECT(gcut_graph_add_tweights(g, 0, -2, 0), GCUT_OK, NULL);
    EXPECT(gcut_graph_maxflow(g, GCUT_REUSE_TREES, &flow), GCUT_OK, NULL);
    CHECK(flow == 1, "flow %g", flow);
    gcut_graph_free(g);
    CHECK(ca.live_bytes == 0 && ca.live_blocks == 0, "leak %ld bytes", ca.live_bytes);
}

static void infinite(void)
{
    count_alloc ca;
    gcut_graph *g;
    double flow;
    ca_init(&ca, -1);
    /* hard constraints with a finite cut */
    g = mk(&ca, 3);
    gcut_graph_add_tweights(g, 0, GCUT_INF, 0);
    gcut_graph_add_tweights(g, 2, 0, GCUT_INF);
    gcut_graph_add_edge(g, 0, 1, GCUT_INF, 0, NULL);
    gcut_graph_add_edge(g, 1, 2, 7, GCUT_INF, NULL);
    EXPECT(gcut_graph_maxflow(g, 0, &flow), GCUT_OK, NULL);
    CHECK(flow == 7, "flow %g", flow);
    CHECK(gcut_graph_segment(g, 1) == GCUT_SOURCE, "seg");
    {
        double f;
        CHECK(gcut_graph_edge_flow(g, 0, &f, NULL, NULL) == GCUT_OK && f == 7, "inf edge flow %g", f);
        CHECK(gcut_graph_edge_flow(g, 1, &f, NULL, NULL) == GCUT_OK && f == 7, "edge flow %g", f);
    }
    {
        double fl[3] = {-1, -1, -1};
        EXPECT(gcut_graph_get_edge_flows(g, 0, 2, fl), GCUT_OK, NULL);
        CHECK(fl[0] == 7 && fl[1] == 7 && fl[2] == -1, "bulk flows %g %g %g", fl[0], fl[1], fl[2]);
        EXPECT(gcut_graph_get_edge_flows(g, 1, 2, fl), GCUT_ERANGE, "get_edge_flows: edges 1 + 2 not in [0,2]");
        EXPECT(gcut_graph_get_edge_flows(g, -1, 1, fl), GCUT_ERANGE, "get_edge_flows: edges -1 + 1 not in [0,2]");
        EXPECT(gcut_graph_get_edge_flows(g, 0, 1, NULL), GCUT_EINVAL, "get_edge_flows: NULL output");
        EXPECT(gcut_graph_get_edge_flows(g, 2, 0, NULL), GCUT_OK, NULL);
        CHECK(fl[2] == -1, "range error wrote %g", fl[2]);
    }
    /* make it infinite: re-solve must report it */
    EXPECT(gcut_graph_set_edge_capacity(g, 1, GCUT_INF, 0), GCUT_OK, NULL);
    EXPECT(gcut_graph_maxflow(g, GCUT_REUSE_TREES, &flow), GCUT_EINFINITE, "maxflow: an infinite-capacity path joins source and sink");
    /* no cut after it (the trees are half-built), until a maxflow succeeds again */
    CHECK(gcut_graph_segment(g, 1) == -1, "segment after EINFINITE: %d", gcut_graph_segment(g, 1));
    {
        unsigned char segs[3];
        EXPECT(gcut_graph_get_segments(g, segs, 3), GCUT_EMISUSE,
               "get_segments: the last maxflow failed (infinite path): no cut until a maxflow succeeds");
        EXPECT(gcut_graph_set_edge_capacity(g, 1, 4, GCUT_INF), GCUT_OK, NULL);
        EXPECT(gcut_graph_maxflow(g, GCUT_REUSE_TREES, &flow), GCUT_OK, NULL);
        CHECK(flow == 4, "flow after making the path finite again: %g", flow);
        EXPECT(gcut_graph_get_segments(g, segs, 3), GCUT_OK, NULL);
        CHECK(segs[0] == GCUT_SOURCE && segs[2] == GCUT_SINK, "segments after recovery");
    }
    /* a failure that changes nothing (bad flags) keeps the last cut */
    EXPECT(gcut_graph_maxflow(g, 0x40, &flow), GCUT_EINVAL, NULL);
    CHECK(gcut_graph_segment(g, 0) == GCUT_SOURCE, "cut kept after a refused maxflow");
    gcut_graph_free(g);
    /* infinite path from the start, long chain: no hang */
    g = mk(&ca, 1000);
    {
        int k;
        gcut_graph_add_tweights(g, 0, GCUT_INF, 0);
        gcut_graph_add_tweights(g, 999, 0, GCUT_INF);
        for (k = 0; k < 999; k++) gcut_graph_add_edge(g, k, k + 1, GCUT_INF, 0, NULL);
        for (k = 0; k < 999; k += 3) gcut_graph_add_tweights(g, k, 0, 1);
    }
    EXPECT(gcut_graph_maxflow(g, 0, &flow), GCUT_EINFINITE, NULL);
    gcut_graph_free(g);
    /* a node with infinite source and sink */
    g = mk(&ca, 2);
    gcut_graph_add_tweights(g, 1, GCUT_INF, GCUT_INF);
    EXPECT(gcut_graph_maxflow(g, 0, &flow), GCUT_EINFINITE, "maxflow: a node has infinite source and sink capacity");
    gcut_graph_free(g);
    /* both directions infinite: cannot be made finite after a solve */
    g = mk(&ca, 2);
    gcut_graph_add_tweights(g, 0, 3, 0);
    gcut_graph_add_tweights(g, 1, 0, 5);
    gcut_graph_add_edge(g, 0, 1, GCUT_INF, GCUT_INF, NULL);
    EXPECT(gcut_graph_maxflow(g, 0, &flow), GCUT_OK, NULL);
    CHECK(flow == 3, "flow %g", flow);
    EXPECT(gcut_graph_set_edge_capacity(g, 0, 1, 1), GCUT_EUNSUPPORTED, NULL);
    gcut_graph_free(g);
    CHECK(ca.live_bytes == 0, "leak");
}

static void exactness(void)
{
    gcut_graph *g;
    double flow, big = 4503599627370496.0; /* 2^52 */
    g = mk(NULL, 3);
    EXPECT(gcut_graph_add_edge(g, 0, 1, big, big, NULL), GCUT_EOVERFLOW,
           "add_edge(0, 1): integer capacities 4503599627370496 + 4503599627370496 reach 2^53: results would not be exact");
    CHECK(gcut_graph_edge_count(g) == 0, "unchanged");
    EXPECT(gcut_graph_add_tweights(g, 0, big, 0), GCUT_OK, NULL);
    EXPECT(gcut_graph_add_tweights(g, 1, 0, big), GCUT_EOVERFLOW,
           "add_tweights: node 1: integer terminal capacities sum to 9007199254740992 >= 2^53: results would not be exact");
    EXPECT(gcut_graph_add_tweights(g, 1, 0, big - 3), GCUT_OK, NULL);
    EXPECT(gcut_graph_add_edge(g, 0, 2, 1, 0, NULL), GCUT_OK, NULL);
    EXPECT(gcut_graph_add_edge(g, 2, 1, big - 1, 0, NULL), GCUT_OK, NULL);
    EXPECT(gcut_graph_add_edge(g, 0, 1, big - 7, 0, NULL), GCUT_OK, NULL);
    EXPECT(gcut_graph_maxflow(g, 0, &flow), GCUT_OK, NULL);
    CHECK(flow == big - 6, "exact big flow %.17g", flow);  /* min(2^52-3, 1 + 2^52-7) */
    gcut_graph_free(g);
    /* non-integer values: no exactness promise, no overflow check */
    g = mk(NULL, 2);
    EXPECT(gcut_graph_add_tweights(g, 0, 1e300, 0.5), GCUT_OK, NULL);
    EXPECT(gcut_graph_add_tweights(g, 1, 0, 1e300), GCUT_OK, NULL);
    EXPECT(gcut_graph_add_edge(g, 0, 1, 1e300, 0, NULL), GCUT_OK, NULL);
    EXPECT(gcut_graph_maxflow(g, 0, &flow), GCUT_OK, NULL);
    gcut_graph_free(g);
}

static void limits(void)
{
    count_alloc ca;
    gcut_graph *g;
    double v;
    int k;
    ca_init(&ca, -1);
    g = mk(&ca, 0);
    EXPECT(gcut_graph_set_option(g, GCUT_OPT_MAX_NODES, 10), GCUT_OK, NULL);
    EXPECT(gcut_graph_add_nodes(g, 8, NULL), GCUT_OK, NULL);
    EXPECT(gcut_graph_add_nodes(g, 3, NULL), GCUT_ELIMIT, "add_nodes: 8 + 3 nodes exceed the node limit 10");
    CHECK(gcut_graph_node_count(g) == 8, "unchanged");
    EXPECT(gcut_graph_set_option(g, GCUT_OPT_MAX_ARCS, 6), GCUT_OK, NULL);
    for (k = 0; k < 3; k++) EXPECT(gcut_graph_add_edge(g, k, k + 1, 1, 1, NULL), GCUT_OK, NULL);
    EXPECT(gcut_graph_add_edge(g, 5, 6, 1, 1, NULL), GCUT_ELIMIT, "add_edge: 3 + 1 edges (8 arcs) exceed the arc limit 6");
    {
        gcut_index ii[2] = {0, 1}, jj[2] = {1, 2};
        double c[2] = {1, 1};
        EXPECT(gcut_graph_add_edges(g, 2, ii, jj, c, c), GCUT_ELIMIT, "add_edges: 3 + 2 edges (10 arcs) exceed the arc limit 6");
    }
    CHECK(gcut_graph_edge_count(g) == 3, "unchanged");
    CHECK(gcut_graph_get_option(g, GCUT_OPT_MAX_ARCS, &v) == GCUT_OK && v == 6, "get");
    /* past 2^31 arcs only with 64-bit ids; 32-bit builds clamp to the index limit */
    EXPECT(gcut_graph_set_option(g, GCUT_OPT_MAX_ARCS, 3e9), GCUT_OK, NULL);
    CHECK(gcut_graph_get_option(g, GCUT_OPT_MAX_ARCS, &v) == GCUT_OK &&
          v == (sizeof(gcut_index) == 8 ? 3e9 : (double)(GCUT_INDEX_MAX - 1)), "max arcs %.17g", v);
    CHECK(gcut_index_bits() == (int)(8 * sizeof(gcut_index)), "index bits");
    EXPECT(gcut_graph_set_option(g, GCUT_OPT_MAX_ARCS, 6), GCUT_OK, NULL);
    /* memory limit */
    EXPECT(gcut_graph_set_option(g, GCUT_OPT_MEMORY_LIMIT, (double)gcut_graph_memory_used(g) + 4096), GCUT_OK, NULL);
    EXPECT(gcut_graph_add_nodes(g, 1000, NULL), GCUT_ELIMIT, NULL);
    EXPECT(gcut_graph_set_option(g, GCUT_OPT_MAX_NODES, 1e12), GCUT_OK, NULL);
    EXPECT(gcut_graph_add_nodes(g, 100000, NULL), GCUT_ELIMIT, NULL);
    CHECK(strncmp(gcut_graph_errmsg(g), "add_nodes: memory limit of ", 27) == 0, "%s", gcut_graph_errmsg(g));
    CHECK(gcut_graph_node_count(g) == 8, "unchanged");
    /* a fraction of a byte is a limit (rounded up), not 0 = none; NaN is refused */
    EXPECT(gcut_graph_set_option(g, GCUT_OPT_MEMORY_LIMIT, 0.4), GCUT_OK, NULL);
    CHECK(gcut_graph_get_option(g, GCUT_OPT_MEMORY_LIMIT, &v) == GCUT_OK && v == 1, "limit 0.4 -> %g", v);
    EXPECT(gcut_graph_add_nodes(g, 100000, NULL), GCUT_ELIMIT, NULL);
    EXPECT(gcut_graph_set_option(g, GCUT_OPT_MEMORY_LIMIT, NAN), GCUT_EINVAL, NULL);
    CHECK(gcut_graph_get_option(g, GCUT_OPT_MEMORY_LIMIT, &v) == GCUT_OK && v == 1, "NaN left the limit at %g", v);
    CHECK(gcut_graph_get_option(g, GCUT_OPT_MEMORY_LIMIT, NULL) == GCUT_EINVAL &&
          strstr(gcut_graph_errmsg(g), "no value pointer") != NULL, "get_option(NULL): %s", gcut_graph_errmsg(g));
    EXPECT(gcut_graph_set_option(g, GCUT_OPT_MEMORY_LIMIT, 0), GCUT_OK, NULL);
    EXPECT(gcut_graph_add_nodes(g, 100000, NULL), GCUT_OK, NULL);
    /* index range */
    EXPECT(gcut_graph_add_nodes(g, GCUT_INDEX_MAX - 5, NULL), GCUT_EOVERFLOW, NULL);
    gcut_graph_free(g);
    CHECK(ca.live_bytes == 0, "leak");
}

/* A scripted life of a graph; each call that fails with ENOMEM is retried with
 * allocation failures switched off, so the result must still be right. */
static int run_script(count_alloc *ca, long *n_enomem, double *flows)
{
    gcut_graph *g = NULL;
    gcut_status st;
    double flow = -1;
    int k, ok = 1;
    gcut_index ii[40], jj[40];
    double c[40], r[40];
#define TRY(call)                                                             \
    do {                                                                      \
        st = (call);                                                          \
        if (st == GCUT_ENOMEM) { (*n_enomem)++; ca->fail_at = -1; st = (call); } \
        if (st != GCUT_OK) { ok = 0; fprintf(stderr, "%s: %d %s\n", #call, st, gcut_graph_errmsg(g)); } \
    } while (0)
    st = gcut_graph_create(&g, 2, 2, &ca->a);
    if (st == GCUT_ENOMEM) { (*n_enomem)++; ca->fail_at = -1; st = gcut_graph_create(&g, 2, 2, &ca->a); }
    if (st != GCUT_OK) return 0;
    TRY(gcut_graph_add_nodes(g, 20, NULL));
    for (k = 0; k < 19; k++) { ii[k] = k; jj[k] = k + 1; c[k] = 1 + k % 3; r[k] = k % 2; }
    TRY(gcut_graph_add_edges(g, 19, ii, jj, c, r));
    for (k = 0; k < 30; k++) TRY(gcut_graph_add_edge(g, (k * 7) % 20, (k * 11 + 3) % 20, k % 4, 1, NULL));
    for (k = 0; k < 20; k++) { ii[k] = k; c[k] = k % 5; r[k] = (k * 3) % 4; }
    TRY(gcut_graph_add_tweights_bulk(g, 20, ii, c, r));
    TRY(gcut_graph_maxflow(g, 0, &flow));
    flows[0] = flow;
    TRY(gcut_graph_add_nodes(g, 5, NULL));
    for (k = 20; k < 25; k++) TRY(gcut_graph_add_edge(g, k, k - 20, 2, 2, NULL));
    TRY(gcut_graph_add_tweights(g, 22, 6, 0));
    TRY(gcut_graph_set_edge_capacity(g, 3, 0, 0));
    TRY(gcut_graph_maxflow(g, GCUT_REUSE_TREES, &flow));
    flows[1] = flow;
    gcut_graph_reset(g);
    TRY(gcut_graph_add_nodes(g, 2, NULL));
    TRY(gcut_graph_add_tweights(g, 0, 3, 0));
    TRY(gcut_graph_add_edge(g, 0, 1, 2, 0, NULL));
    TRY(gcut_graph_add_tweights(g, 1, 0, 9));
    TRY(gcut_graph_maxflow(g, 0, &flow));
    flows[2] = flow;
    ok = ok && flow == 2;
    gcut_graph_free(g);
    return ok;
#undef TRY
}

static void oom_loop(void)
{
    long k, total = 0, n_enomem = 0;
    double ref[3], fl[3];
    count_alloc ca;
    ca_init(&ca, -1);
    CHECK(run_script(&ca, &n_enomem, ref), "script without failures");
    CHECK(ref[0] > 0 && ref[1] > 0, "script flows %g %g", ref[0], ref[1]);
    total = ca.count;
    CHECK(ca.live_bytes == 0, "leak");
    for (k = 0; k <= total; k++) {
        long e = 0;
        ca_init(&ca, k);
        CHECK(run_script(&ca, &e, fl) && fl[0] == ref[0] && fl[1] == ref[1] && fl[2] == ref[2],
              "k=%ld: wrong result after an allocation failure", k);
        CHECK(ca.live_bytes == 0 && ca.live_blocks == 0, "k=%ld: leaked %ld bytes", k, ca.live_bytes);
        n_enomem += e;
    }
    /* a failed 1.5x growth is retried at the exact size, so not every failure
       surfaces; the others must have */
    CHECK(n_enomem >= total / 4 && n_enomem > 0, "only %ld of %ld allocation failures reported ENOMEM", n_enomem, total);
}

static void memory(void)
{
    count_alloc ca;
    gcut_graph *g;
    double est, flow;
    int n = 3000, k;
    size_t used;
    ca_init(&ca, -1);
    CHECK(gcut_graph_estimate_bytes(-1, 0, &est) == GCUT_EINVAL, "estimate bad");
    CHECK(gcut_graph_estimate_bytes(n, 2 * n, &est) == GCUT_OK, "estimate");
    CHECK(gcut_graph_create(&g, n, 2 * n, &ca.a) == GCUT_OK, "create");
    gcut_graph_add_nodes(g, n, NULL);
    for (k = 0; k < n; k++) {
        gcut_graph_add_edge(g, k, (k + 1) % n, 1, 1, NULL);
        gcut_graph_add_edge(g, k, (k + 7) % n, 1, 1, NULL);
        gcut_graph_add_tweights(g, k, k % 3, k % 5);
    }
    gcut_graph_maxflow(g, 0, &flow);
    used = gcut_graph_memory_used(g);
    CHECK((double)ca.max_live <= est * 1.001 && (double)ca.max_live >= 0.9 * est,
          "peak %ld vs estimate %.0f", ca.max_live, est);
    CHECK(used == (size_t)ca.live_bytes, "memory_used %lu vs live %ld", (unsigned long)used, ca.live_bytes);
    printf("bytes: node %lu, arc %lu; estimate for %d nodes / %d edges: %.0f, peak %ld, after solve %lu\n",
           (unsigned long)sizeof(gcut__node), (unsigned long)sizeof(gcut__arc), n, 2 * n, est, ca.max_live,
           (unsigned long)used);
    /* reset keeps memory, graph is empty and usable */
    gcut_graph_reset(g);
    CHECK(gcut_graph_node_count(g) == 0 && gcut_graph_edge_count(g) == 0 && gcut_graph_flow(g) == 0, "reset");
    CHECK(gcut_graph_memory_used(g) == used, "reset frees nothing");
    gcut_graph_add_nodes(g, 2, NULL);
    gcut_graph_add_tweights(g, 0, 5, 0);
    gcut_graph_add_tweights(g, 1, 0, 5);
    gcut_graph_add_edge(g, 0, 1, 4, 0, NULL);
    CHECK(gcut_graph_maxflow(g, 0, &flow) == GCUT_OK && flow == 4, "after reset %g", flow);
    gcut_graph_free(g);
    CHECK(ca.live_bytes == 0, "leak");
}

/* Found by an adversarial API review: each of these returned the wrong status
 * or had undefined behaviour. */
static void review_cases(void)
{
    gcut_graph *g = NULL;
    double flow = 0, c = 1;
    int off[3] = {1, 0, 0};
    gcut_index shape[3] = {65536, 65536, 0};
    const char *dimacs = "p max 4 3\nn 1 s\nn 4 t\na 1 2 5\na 2 3 1\na 3 4 5\n";
    char path[64];
    FILE *f;
    int k;
    /* an empty axis with a huge product of the others: no edges, no signed overflow (UBSan) */
    CHECK(gcut_graph_create(&g, 4, 0, NULL) == GCUT_OK, "create");
    gcut_graph_add_nodes(g, 4, NULL);
    EXPECT(gcut_graph_add_grid_edges(g, 0, 3, shape, 1, off, &c, NULL, 0), GCUT_OK, NULL);
    CHECK(gcut_graph_edge_count(g) == 0, "empty grid added edges");
    /* finite capacities near DBL_MAX whose sum is infinite: not OK */
    gcut_graph_add_tweights(g, 0, 0.5, 0);
    gcut_graph_add_tweights(g, 0, DBL_MAX, DBL_MAX);
    gcut_graph_add_tweights(g, 1, DBL_MAX, DBL_MAX);
    CHECK(gcut_graph_maxflow(g, 0, &flow) == GCUT_EOVERFLOW &&
          strstr(gcut_graph_errmsg(g), "left the range of doubles") != NULL,
          "infinite flow from finite capacities: %s", gcut_graph_errmsg(g));
    gcut_graph_free(g);
    /* a re-solve that fails with an infinite path: the cut is not written */
    g = NULL;
    CHECK(gcut_dimacs_parse(&g, dimacs, strlen(dimacs), "review", NULL, NULL, 0) == GCUT_OK, "parse");
    if (g == NULL) return;
    CHECK(gcut_graph_maxflow(g, 0, &flow) == GCUT_OK && flow == 1, "first solve %g", flow);
    gcut_graph_add_tweights(g, 0, GCUT_INF, 0);
    gcut_graph_add_tweights(g, 1, 0, GCUT_INF);
    gcut_graph_set_edge_capacity(g, 0, GCUT_INF, 0);
    CHECK(gcut_graph_maxflow(g, GCUT_REUSE_TREES, &flow) == GCUT_EINFINITE, "infinite re-solve");
    for (k = 0; k < 2; k++) {
        gcut__format(path, sizeof path, "test_graph_api_cut_%d.txt", k);
        CHECK(gcut_dimacs_write_cut(g, path) == GCUT_EMISUSE &&
              strstr(gcut_graph_errmsg(g), "last maxflow failed") != NULL,
              "write_cut after a failed solve: %s", gcut_graph_errmsg(g));
        f = fopen(path, "r");
        CHECK(f == NULL, "a cut file was written after a failed solve");
        if (f) { fclose(f); remove(path); }
    }
    gcut_graph_free(g);
    /* a first solve that fails: get_segments names the failure, not 'no maxflow has run' */
    g = NULL;
    CHECK(gcut_graph_create(&g, 2, 1, NULL) == GCUT_OK, "create 2");
    gcut_graph_add_nodes(g, 2, NULL);
    gcut_graph_add_tweights(g, 0, GCUT_INF, 0);
    gcut_graph_add_tweights(g, 1, 0, GCUT_INF);
    gcut_graph_add_edge(g, 0, 1, GCUT_INF, 0, NULL);
    CHECK(gcut_graph_maxflow(g, 0, &flow) == GCUT_EINFINITE, "infinite first solve");
    {
        unsigned char seg[2];
        CHECK(gcut_graph_get_segments(g, seg, 2) == GCUT_EMISUSE &&
              strstr(gcut_graph_errmsg(g), "last maxflow failed") != NULL,
              "segments after a failed first solve: %s", gcut_graph_errmsg(g));
    }
    gcut_graph_free(g);
}

/* From the differential solver review: (1) a solve that fails with GCUT_EINFINITE
 * has pushed flow, so an edge infinite both ways (whose flow is not tracked)
 * cannot be made finite afterwards -- it was, and the next solve gave 7 instead
 * of 3; negative t-link deltas are allowed after it as after any solve.  (2)
 * integer capacities with infinite t-links on both sides: a flow of 2^53 or more
 * is reported as GCUT_EOVERFLOW (it was OK with 13510798882111492 for the exact
 * 3 (2^52 + 1)).  Both for BK and EIBFS. */
/* k node pairs (source INF -> edge of capacity c -> sink INF) solved by algo */
static gcut_graph *inf_pairs(int algo, int k, double c)
{
    gcut_graph *g = NULL;
    gcut_index i;
    gcut_graph_create(&g, 0, 0, NULL);
    gcut_graph_set_option(g, GCUT_OPT_ALGORITHM, algo);
    gcut_graph_add_nodes(g, 2 * k, NULL);
    for (i = 0; i < k; i++) {
        gcut_graph_add_tweights(g, 2 * i, GCUT_INF, 0);
        gcut_graph_add_tweights(g, 2 * i + 1, 0, GCUT_INF);
        CHECK(gcut_graph_add_edge(g, 2 * i, 2 * i + 1, c, 0, NULL) == GCUT_OK, "edge %.17g", c);
    }
    return g;
}

static void solver_review_cases(void)
{
    int algo;
    for (algo = GCUT_ALGO_BK; algo <= GCUT_ALGO_EIBFS; algo++) {
        gcut_graph *g = NULL;
        gcut_index e01, e21;
        double flow = 0, c = 4503599627370497.0; /* 2^52 + 1 */
        CHECK(gcut_graph_create(&g, 0, 0, NULL) == GCUT_OK, "create");
        gcut_graph_set_option(g, GCUT_OPT_ALGORITHM, algo);
        gcut_graph_add_nodes(g, 3, NULL);
        gcut_graph_add_tweights(g, 0, 5, 0);
        gcut_graph_add_tweights(g, 1, 0, GCUT_INF);
        gcut_graph_add_tweights(g, 2, GCUT_INF, 0);
        gcut_graph_add_edge(g, 0, 1, GCUT_INF, GCUT_INF, &e01);
        gcut_graph_add_edge(g, 2, 1, GCUT_INF, 0, &e21);
        CHECK(gcut_graph_maxflow(g, 0, &flow) == GCUT_EINFINITE, "algo %d: infinite path", algo);
        CHECK(gcut_graph_set_edge_capacity(g, e21, 2, 0) == GCUT_OK, "algo %d: e21 finite: %s", algo,
              gcut_graph_errmsg(g));
        CHECK(gcut_graph_set_edge_capacity(g, e01, 1, 0) == GCUT_EUNSUPPORTED,
              "algo %d: an edge infinite both ways made finite after a failed solve", algo);
        CHECK(gcut_graph_add_tweights(g, 0, -1, 0) == GCUT_OK,
              "algo %d: negative delta after a failed solve: %s", algo, gcut_graph_errmsg(g));
        CHECK(gcut_graph_maxflow(g, 0, &flow) == GCUT_OK && flow == 6,
              "algo %d: re-solve flow %g (4 over the infinite edge + 2)", algo, flow);
        gcut_graph_free(g);

        g = inf_pairs(algo, 3, c);
        CHECK(gcut_graph_maxflow(g, 0, &flow) == GCUT_EOVERFLOW &&
                  strstr(gcut_graph_errmsg(g), "2^53") != NULL,
              "algo %d: integer flow past 2^53: %s", algo, gcut_graph_errmsg(g));
        gcut_graph_free(g);
        /* just below: exact and OK */
        g = inf_pairs(algo, 2, c - 2);
        CHECK(gcut_graph_maxflow(g, 0, &flow) == GCUT_OK && flow == 2 * (c - 2),
              "algo %d: integer flow below 2^53: %.17g", algo, flow);
        gcut_graph_free(g);
    }
}

int main(void)
{
    review_cases();
    solver_review_cases();
    bad_input();
    infinite();
    exactness();
    limits();
    oom_loop();
    memory();
    return t_report("test_graph_api");
}
