#define _POSIX_C_SOURCE 199309L
/*
 * bench_core.c -- timing driver for the max-flow core (not a test; used by
 * tests/core/bench_vs_pymaxflow.py).  Reads a graph in a simple binary format
 * written by that script and prints "flow=<v> seconds=<maxflow only>".
 *
 * FILE may also be a DIMACS max-flow file (*.max), read with gcut_dimacs_read_file.
 * Format (little-endian): int32 kind, then
 *   kind 1 (grid):  int32 H, W, ndir; int32 dy[ndir], dx[ndir];
 *                   double src[H*W], snk[H*W], w[ndir][H*W]  (edge p -> p+(dy,dx), symmetric)
 *   kind 2 (edges): int32 n, m; double src[n], snk[n]; int32 i[m], j[m]; double cap[m], rev[m]
 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include <string.h>
#include "gcut.h"
#include "graph_internal.h"

/* CPU time of this process (robust when other jobs share the machine). */
static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void rd(void *p, size_t sz, size_t n, FILE *f)
{
    if (fread(p, sz, n, f) != n) { fprintf(stderr, "bench_core: short read\n"); exit(2); }
}

int main(int argc, char **argv)
{
    FILE *f;
    int kind, reps = argc > 2 ? atoi(argv[2]) : 1, rep;
    gcut_graph *g = NULL;
    double flow = 0, best = 1e30, t0, t1;
    if (argc < 2) { fprintf(stderr, "usage: bench_core FILE [reps]\n"); return 2; }
    for (rep = 0; rep < reps; rep++) {
        size_t L = strlen(argv[1]);
        if (L > 4 && strcmp(argv[1] + L - 4, ".max") == 0) {
            char err[512];
            gcut_graph_free(g);
            g = NULL;
            if (gcut_dimacs_read_file(&g, argv[1], NULL, err, sizeof err) != GCUT_OK) {
                fprintf(stderr, "%s\n", err);
                return 1;
            }
            goto solve;
        }
        f = fopen(argv[1], "rb");
        if (!f) { perror(argv[1]); return 2; }
        rd(&kind, 4, 1, f);
        if (kind == 1) {
            int H, W, nd, d, y, x, dy[16], dx[16];
            double *src, *snk, *w;
            gcut_index *ii, *jj, *tid;
            double *cc;
            size_t m = 0, n;
            rd(&H, 4, 1, f); rd(&W, 4, 1, f); rd(&nd, 4, 1, f);
            rd(dy, 4, (size_t)nd, f); rd(dx, 4, (size_t)nd, f);
            n = (size_t)H * (size_t)W;
            src = malloc(n * sizeof(double)); snk = malloc(n * sizeof(double));
            w = malloc(n * (size_t)nd * sizeof(double));
            rd(src, 8, n, f); rd(snk, 8, n, f); rd(w, 8, n * (size_t)nd, f);
            ii = malloc(n * (size_t)nd * sizeof(gcut_index)); jj = malloc(n * (size_t)nd * sizeof(gcut_index));
            cc = malloc(n * (size_t)nd * sizeof(double)); tid = malloc(n * sizeof(gcut_index));
            /* node by node, as a user filling a grid would */
            for (y = 0; y < H; y++)
                for (x = 0; x < W; x++)
                    for (d = 0; d < nd; d++) {
                        int yy = y + dy[d], xx = x + dx[d];
                        size_t p = (size_t)y * W + x;
                        if (yy < 0 || yy >= H || xx < 0 || xx >= W) continue;
                        ii[m] = (gcut_index)p; jj[m] = (gcut_index)((size_t)yy * W + xx);
                        cc[m] = w[(size_t)d * n + p];
                        m++;
                    }
            for (y = 0; y < (int)n; y++) tid[y] = y;
            gcut_graph_free(g);
            gcut_graph_create(&g, (gcut_index)n, (gcut_index)m, NULL);
            gcut_graph_add_nodes(g, (gcut_index)n, NULL);
            gcut_graph_add_tweights_bulk(g, n, tid, src, snk);
            if (gcut_graph_add_edges(g, m, ii, jj, cc, cc) != GCUT_OK) { fprintf(stderr, "%s\n", gcut_graph_errmsg(g)); return 1; }
            free(src); free(snk); free(w); free(ii); free(jj); free(cc); free(tid);
        } else {
            int n, m;
            double *src, *snk, *cap, *rev;
            int *i32, *j32;
            gcut_index *ii, *jj, *tid;
            int k;
            rd(&n, 4, 1, f); rd(&m, 4, 1, f);
            src = malloc(n * 8); snk = malloc(n * 8); cap = malloc((size_t)m * 8); rev = malloc((size_t)m * 8);
            i32 = malloc((size_t)m * 4); j32 = malloc((size_t)m * 4);
            rd(src, 8, n, f); rd(snk, 8, n, f); rd(i32, 4, m, f); rd(j32, 4, m, f); rd(cap, 8, m, f); rd(rev, 8, m, f);
            ii = malloc((size_t)m * sizeof(gcut_index)); jj = malloc((size_t)m * sizeof(gcut_index)); tid = malloc(n * sizeof(gcut_index));
            for (k = 0; k < m; k++) { ii[k] = i32[k]; jj[k] = j32[k]; }
            for (k = 0; k < n; k++) tid[k] = k;
            gcut_graph_free(g);
            gcut_graph_create(&g, n, m, NULL);
            gcut_graph_add_nodes(g, n, NULL);
            gcut_graph_add_tweights_bulk(g, n, tid, src, snk);
            if (gcut_graph_add_edges(g, m, ii, jj, cap, rev) != GCUT_OK) { fprintf(stderr, "%s\n", gcut_graph_errmsg(g)); return 1; }
            free(src); free(snk); free(cap); free(rev); free(i32); free(j32); free(ii); free(jj); free(tid);
        }
        fclose(f);
    solve:
        if (getenv("SPLIT")) { double a = now(); gcut__graph_finalize(g); fprintf(stderr, "finalize %.4f\n", now() - a); }
        t0 = now();
        if (gcut_graph_maxflow(g, 0, &flow) != GCUT_OK) { fprintf(stderr, "%s\n", gcut_graph_errmsg(g)); return 1; }
        t1 = now();
        if (t1 - t0 < best) best = t1 - t0;
    }
    printf("flow=%.17g seconds=%.6f bytes=%lu aug=%ld orphans=%ld\n", flow, best, (unsigned long)gcut_graph_memory_used(g), g->n_aug, g->n_orphans);
    gcut_graph_free(g);
    return 0;
}
