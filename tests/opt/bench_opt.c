/*
 * bench_opt.c -- times one max-flow solve of a DIMACS file with the optional modules,
 * for scripts/bench_maxflow.py (columns gcut_order_*, gcut_t2):
 *
 *   bench_opt FILE.max serial|bfs|amd|metis|auto|threads2
 *
 * Prints "loaded" once the graph is built, then
 *   flow=<v> seconds=<ordering + solve, wall> order_seconds=<ordering part> ...
 *   cpu_seconds=<process CPU time of the call: all threads>
 */
#include <stdio.h>
#include <string.h>
#include <time.h>
#include "gcut.h"
#include "gcut_opt.h"

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv)
{
    gcut_graph *g = NULL;
    char err[512];
    gcut_status st;
    gcut_solve_info info;
    double flow = 0, t0, t1, c0, c1;
    const char *mode;
    if (argc != 3) {
        fprintf(stderr, "usage: bench_opt FILE.max serial|bfs|amd|metis|auto|threads2\n");
        return 2;
    }
    mode = argv[2];
    st = gcut_dimacs_read_file(&g, argv[1], NULL, err, sizeof err);
    if (st != GCUT_OK) {
        fprintf(stderr, "bench_opt: %s\n", g ? gcut_graph_errmsg(g) : err);
        gcut_graph_free(g);
        return 1;
    }
    printf("loaded\n");
    fflush(stdout);
    memset(&info, 0, sizeof info);
    if (strcmp(mode, "threads2") == 0) gcut_graph_set_option(g, GCUT_OPT_THREADS, 2);
    else if (strcmp(mode, "bfs") == 0) gcut_graph_set_option(g, GCUT_OPT_ORDER, GCUT_ORDER_BFS);
    else if (strcmp(mode, "amd") == 0) gcut_graph_set_option(g, GCUT_OPT_ORDER, GCUT_ORDER_AMD);
    else if (strcmp(mode, "metis") == 0) gcut_graph_set_option(g, GCUT_OPT_ORDER, GCUT_ORDER_METIS);
    else if (strcmp(mode, "auto") == 0) gcut_graph_set_option(g, GCUT_OPT_ORDER, GCUT_ORDER_AUTO);
    else if (strcmp(mode, "serial") != 0) {
        fprintf(stderr, "bench_opt: unknown mode %s\n", mode);
        gcut_graph_free(g);
        return 2;
    }
    t0 = now();
    c0 = cpu_now();
    if (strcmp(mode, "serial") == 0) st = gcut_graph_maxflow(g, 0, &flow);
    else st = gcut_graph_maxflow_opt(g, 0, &flow, &info);
    t1 = now();
    c1 = cpu_now();
    if (st != GCUT_OK) {
        fprintf(stderr, "bench_opt: %s\n", gcut_graph_errmsg(g));
        gcut_graph_free(g);
        return 1;
    }
    printf("flow=%.17g seconds=%.6f order_seconds=%.6f threads=%d order=%d cpu_seconds=%.6f\n",
           flow, t1 - t0, info.order_seconds, info.threads_used, info.order_used, c1 - c0);
    gcut_graph_free(g);
    return 0;
}
