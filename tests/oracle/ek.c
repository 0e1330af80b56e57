/* ek.c -- Edmonds-Karp reference max-flow (see ek.h). */
#include <stdlib.h>
#include <string.h>
#include "ek.h"

int ek_init(ek_graph *g, int n)
{
    int i;
    memset(g, 0, sizeof(*g));
    g->n = n;
    g->first = (int *)malloc((size_t)(n + 2) * sizeof(int));
    if (!g->first) return -1;
    for (i = 0; i < n + 2; i++) g->first[i] = -1;
    return 0;
}

void ek_free(ek_graph *g)
{
    free(g->head); free(g->next); free(g->first); free(g->cap);
    memset(g, 0, sizeof(*g));
}

static int add_arc_pair(ek_graph *g, int i, int j, double cap, double rev)
{
    if (g->m + 2 > g->cap_m) {
        int nc = g->cap_m ? 2 * g->cap_m : 64;
        int *h = (int *)realloc(g->head, (size_t)nc * sizeof(int));
        int *nx;
        double *c;
        if (!h) return -1;
        g->head = h;
        nx = (int *)realloc(g->next, (size_t)nc * sizeof(int));
        if (!nx) return -1;
        g->next = nx;
        c = (double *)realloc(g->cap, (size_t)nc * sizeof(double));
        if (!c) return -1;
        g->cap = c;
        g->cap_m = nc;
    }
    g->head[g->m] = j; g->cap[g->m] = cap; g->next[g->m] = g->first[i]; g->first[i] = g->m; g->m++;
    g->head[g->m] = i; g->cap[g->m] = rev; g->next[g->m] = g->first[j]; g->first[j] = g->m; g->m++;
    return 0;
}

int ek_add_edge(ek_graph *g, int i, int j, double cap, double rev)
{
    return add_arc_pair(g, i, j, cap, rev);
}

int ek_add_tweights(ek_graph *g, int i, double cs, double ct)
{
    if (add_arc_pair(g, g->n, i, cs, 0)) return -1;
    return add_arc_pair(g, i, g->n + 1, ct, 0);
}

double ek_maxflow(const ek_graph *g, int *side)
{
    int N = g->n + 2, s = g->n, t = g->n + 1, i, a, head, tail;
    int *prev_arc = (int *)malloc((size_t)N * sizeof(int));
    int *queue = (int *)malloc((size_t)N * sizeof(int));
    double *r = (double *)malloc((size_t)(g->m ? g->m : 1) * sizeof(double));
    double flow = 0, d;
    if (!prev_arc || !queue || !r) { free(prev_arc); free(queue); free(r); return -1; }
    memcpy(r, g->cap, (size_t)g->m * sizeof(double));
    for (;;) {
        for (i = 0; i < N; i++) prev_arc[i] = -2;
        prev_arc[s] = -1;
        head = tail = 0;
        queue[tail++] = s;
        while (head < tail && prev_arc[t] == -2) {
            i = queue[head++];
            for (a = g->first[i]; a >= 0; a = g->next[a])
                if (r[a] > 0 && prev_arc[g->head[a]] == -2) {
                    prev_arc[g->head[a]] = a;
                    queue[tail++] = g->head[a];
                }
        }
        if (prev_arc[t] == -2) break;
        d = -1;
        for (i = t; i != s; i = g->head[prev_arc[i] ^ 1])
            if (d < 0 || r[prev_arc[i]] < d) d = r[prev_arc[i]];
        if (d == 1.0 / 0.0) { flow = d; break; }
        for (i = t; i != s; i = g->head[prev_arc[i] ^ 1]) {
            r[prev_arc[i]] -= d;
            r[prev_arc[i] ^ 1] += d;
        }
        flow += d;
    }
    if (side != NULL)
        for (i = 0; i < g->n; i++) side[i] = prev_arc[i] == -2 ? 1 : 0;
    free(prev_arc); free(queue); free(r);
    return flow;
}

double ek_cut_value(const ek_graph *g, const int *side)
{
    int i, a, n = g->n;
    double c = 0;
    for (i = 0; i < n + 2; i++) {
        int si = i == n ? 0 : i == n + 1 ? 1 : side[i];
        if (si != 0) continue;
        for (a = g->first[i]; a >= 0; a = g->next[a]) {
            int j = g->head[a];
            int sj = j == n ? 0 : j == n + 1 ? 1 : side[j];
            if (sj == 1) c += g->cap[a];
        }
    }
    return c;
}
