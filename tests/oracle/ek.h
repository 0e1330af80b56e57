/*
 * ek.h -- an independent reference max-flow for the tests: Edmonds-Karp
 * (shortest augmenting paths found by BFS) on adjacency lists.  Written for
 * clarity, not speed.  Nodes 0..n-1 plus source n and sink n+1.
 */
#ifndef GCUT_TEST_EK_H
#define GCUT_TEST_EK_H

typedef struct ek_graph {
    int n, m, cap_m;   /* nodes (without s, t); arcs used / allocated       */
    int *head, *next;  /* arc a: tail -> head[a]; sister a ^ 1              */
    int *first;        /* n + 2 list heads                                  */
    double *cap;       /* original capacity of each arc                     */
} ek_graph;

int ek_init(ek_graph *g, int n);           /* 0 on success */
void ek_free(ek_graph *g);
int ek_add_edge(ek_graph *g, int i, int j, double cap, double rev);
int ek_add_tweights(ek_graph *g, int i, double cs, double ct);
/* Max-flow value; side[i] (may be NULL) = 0 if i is reachable from the source in
 * the final residual graph (source side of a minimum cut), else 1. */
double ek_maxflow(const ek_graph *g, int *side);
/* Capacity of the cut side[] (0 = source side) under g's capacities. */
double ek_cut_value(const ek_graph *g, const int *side);

#endif
