// Boost Graph max-flow runner for scripts/bench_maxflow.py.
//   boost_maxflow bk|pr FILE.max
// Reads a DIMACS max-flow file; an arc u->v directly followed by its reverse v->u becomes one
// pair of mutually reverse arcs (as a Boost user builds an undirected vision graph); any other
// arc gets a zero-capacity reverse.  Prints "loaded" after building, then
// "flow=<v> seconds=<max-flow time only>".
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/boykov_kolmogorov_max_flow.hpp>
#include <boost/graph/push_relabel_max_flow.hpp>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

using namespace boost;
typedef adjacency_list_traits<vecS, vecS, directedS> Traits;
typedef Traits::edge_descriptor Edge;
struct VProp {
    default_color_type color;
    long dist;
    Edge pred;
};
struct EProp {
    long cap;
    long res;
    Edge rev;
};
typedef adjacency_list<vecS, vecS, directedS, VProp, EProp> Graph;

static bool read_num(const char *&p, long &v) {
    while (*p == ' ' || *p == '\t') ++p;
    if (*p < '0' || *p > '9') return false;
    long x = 0;
    while (*p >= '0' && *p <= '9') x = x * 10 + (*p++ - '0');
    v = x;
    return true;
}

int main(int argc, char **argv) {
    if (argc != 3) { std::fprintf(stderr, "usage: boost_maxflow bk|pr FILE.max\n"); return 2; }
    bool bk = std::strcmp(argv[1], "bk") == 0;
    FILE *f = std::fopen(argv[2], "rb");
    if (!f) { std::perror(argv[2]); return 2; }
    std::fseek(f, 0, SEEK_END);
    long sz = std::ftell(f);
    std::fseek(f, 0, SEEK_SET);
    std::vector<char> buf(sz + 1);
    if (std::fread(buf.data(), 1, sz, f) != (size_t)sz) { std::perror("read"); return 2; }
    buf[sz] = 0;
    std::fclose(f);
    long n = 0, m = 0, s = -1, t = -1;
    std::vector<long> au, av, ac;
    const char *p = buf.data();
    while (*p) {
        const char *line = p;
        while (*p && *p != '\n') ++p;
        if (*p) ++p;
        if (line[0] == 'p') {
            const char *q = line + 1;
            while (*q == ' ') ++q;
            q += 3;  // "max"
            read_num(q, n); read_num(q, m);
            au.reserve(m); av.reserve(m); ac.reserve(m);
        } else if (line[0] == 'n') {
            const char *q = line + 1; long id;
            read_num(q, id);
            while (*q == ' ') ++q;
            if (*q == 's') s = id - 1; else t = id - 1;
        } else if (line[0] == 'a') {
            const char *q = line + 1; long u, v, c;
            if (!read_num(q, u) || !read_num(q, v) || !read_num(q, c)) { std::fprintf(stderr, "bad arc\n"); return 2; }
            au.push_back(u - 1); av.push_back(v - 1); ac.push_back(c);
        }
    }
    std::vector<char>().swap(buf);
    Graph g(n);
    for (size_t k = 0; k < au.size(); ++k) {
        long u = au[k], v = av[k], c = ac[k], r = 0;
        if (k + 1 < au.size() && au[k + 1] == v && av[k + 1] == u) { r = ac[k + 1]; ++k; }
        Edge e1 = add_edge(u, v, g).first;
        Edge e2 = add_edge(v, u, g).first;
        g[e1].cap = c; g[e1].rev = e2;
        g[e2].cap = r; g[e2].rev = e1;
    }
    std::vector<long>().swap(au); std::vector<long>().swap(av); std::vector<long>().swap(ac);
    std::printf("loaded\n"); std::fflush(stdout);
    auto t0 = std::chrono::steady_clock::now();
    std::clock_t c0 = std::clock();
    long flow;
    if (bk)
        flow = boykov_kolmogorov_max_flow(g, get(&EProp::cap, g), get(&EProp::res, g),
                                          get(&EProp::rev, g), get(&VProp::pred, g),
                                          get(&VProp::color, g), get(&VProp::dist, g),
                                          get(vertex_index, g), s, t);
    else
        flow = push_relabel_max_flow(g, s, t, get(&EProp::cap, g), get(&EProp::res, g),
                                     get(&EProp::rev, g), get(vertex_index, g));
    double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
    std::printf("flow=%ld seconds=%.6f cpu_seconds=%.6f\n", flow, sec, cpu);
    return 0;
}
