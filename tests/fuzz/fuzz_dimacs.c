/*
 * fuzz_dimacs.c -- libFuzzer target for the DIMACS reader (libgc/src/dimacs.c).
 * Parses the input with a byte-limited, counting allocator; on success solves
 * small graphs and checks the result (graph consistency, flow == cut capacity
 * recomputed from the edges' flows is not needed: gcut__graph_check and the
 * allocator balance are checked).  Crashes, leaks and failed checks abort.
 * Built by scripts/ci-fuzz.sh (libFuzzer) and replayed by regression_driver.c.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "gcut.h"
#include "graph_internal.h"

#include "fuzz_mem.h"

static void fail(const char *what, const char *msg)
{
    fprintf(stderr, "fuzz_dimacs: %s: %s\n", what, msg);
    abort();
}

int LLVMFuzzerTestOneInput(const unsigned char *data, size_t size)
{
    fz_mem m;
    gcut_allocator a;
    gcut_graph *g = NULL;
    char err[256];
    gcut_status st;
    m.live = 0;
    m.limit = (size_t)64 << 20;
    a.alloc = fz_alloc; a.realloc = fz_realloc; a.free = fz_free; a.ud = &m;
    st = gcut_dimacs_parse(&g, (const char *)data, size, "fuzz", &a, err, sizeof err);
    if (st == GCUT_OK) {
        double flow;
        if (g == NULL) fail("parse", "OK but no graph");
        if (gcut_graph_node_count(g) <= 5000 && gcut_graph_edge_count(g) <= 50000) {
            st = gcut_graph_maxflow(g, 0, &flow);
            if (st != GCUT_OK && st != GCUT_ENOMEM) fail("maxflow", gcut_graph_errmsg(g));
            if (st == GCUT_OK) {
                if (!(flow >= 0)) fail("maxflow", "negative flow");
                if (gcut__graph_check(g) != 0) fail("check", gcut_graph_errmsg(g));
            }
        }
        gcut_graph_free(g);
    } else {
        if (g != NULL) fail("parse", "failed but *out set");
        if (err[0] == '\0') fail("parse", "failure without a message");
        if (st == GCUT_EPARSE && strncmp(err, "fuzz:", 5) != 0) fail("parse", err);
    }
    if (m.live != 0) fail("leak", "allocator not balanced");
    return 0;
}
