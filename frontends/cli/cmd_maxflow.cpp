// cmd_maxflow.cpp -- `gcut maxflow FILE.max [--cut OUT] [--order O] [--threads N] [--preflow P]`.
//
// Reads a DIMACS max-flow problem with the core's reader, solves it, and prints
//   flow=<value> seconds=<max-flow only> nodes=<N> arcs=<M> read_seconds=<s> ...
// as the last line.  `seconds` is the wall clock around gcut_graph_maxflow only.
#include "cli_util.hpp"
#include "commands.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <iostream>
#include <memory>

extern "C" {
#include "gcut.h"
#include "gcut_opt.h"
}

namespace gcli {

const char *const MAXFLOW_USAGE =
    "usage: gcut maxflow FILE.max [--cut OUT] [--order auto|none|bfs|amd|metis]\n"
    "                             [--threads N] [--algo auto|bk|eibfs] [--preflow auto|none|chains]\n"
    "  Solves a DIMACS max-flow problem.  Last line printed:\n"
    "    flow=<value> seconds=<max-flow time> nodes=<N> arcs=<M> read_seconds=<s> ...\n"
    "  --cut OUT   write the minimum cut, one line \"n ID 0|1\" per node (0 = source side)\n"
    "  --preflow   flow along the rows/columns before BK (default auto: expansion-like graphs)\n"
    "  --memory-limit BYTES  refuse a graph whose estimate (from the 'p' line and the arc\n"
    "              lines) is larger, before building it; the solve is held to it too\n"
    "              (suffix K, M, G, T: powers of 1024)\n";

namespace {

struct GraphDel {
    void operator()(gcut_graph *g) const { gcut_graph_free(g); }
};
using GraphPtr = std::unique_ptr<gcut_graph, GraphDel>;

int order_code(const std::string &v) {
    if (v == "none") return GCUT_ORDER_NONE;
    if (v == "auto") return GCUT_ORDER_AUTO;
    if (v == "bfs") return GCUT_ORDER_BFS;
    if (v == "amd") return GCUT_ORDER_AMD;
    if (v == "metis") return GCUT_ORDER_METIS;
    throw UsageError("--order: unknown ordering '" + v + "' (auto, none, bfs, amd, metis)");
}

// the ordering a solve applied (AUTO resolved), as --order spells it
std::string order_name(int code) {
    switch (code) {
    case GCUT_ORDER_NONE: return "none";
    case GCUT_ORDER_BFS: return "bfs";
    case GCUT_ORDER_AMD: return "amd";
    case GCUT_ORDER_METIS: return "metis";
    default: return std::to_string(code);
    }
}

int preflow_code(const std::string &v) {
    if (v == "auto") return GCUT_PREFLOW_AUTO;
    if (v == "none") return GCUT_PREFLOW_NONE;
    if (v == "chains") return GCUT_PREFLOW_CHAINS;
    throw UsageError("--preflow: unknown value '" + v + "' (auto, none, chains)");
}

int algo_code(const std::string &v) {
    if (v == "auto") return GCUT_ALGO_AUTO;
    if (v == "bk") return GCUT_ALGO_BK;
    if (v == "eibfs") return GCUT_ALGO_EIBFS;
    throw UsageError("--algo: unknown algorithm '" + v + "' (auto, bk, eibfs)");
}

// DIMACS "p max N M" values and the count of "a" lines, for the report.
void count_dimacs(const std::string &text, long *n_nodes, long *n_arcs) {
    *n_nodes = -1;
    *n_arcs = 0;
    const char *p = text.data(), *end = p + text.size();
    while (p < end) {
        const char *nl = static_cast<const char *>(std::memchr(p, '\n', (size_t)(end - p)));
        if (!nl) nl = end;
        while (p < nl && (*p == ' ' || *p == '\t')) ++p;
        if (p < nl && *p == 'a') {
            ++*n_arcs;
        } else if (p < nl && *p == 'p' && *n_nodes < 0) {
            long n = 0, m = 0;
            char kind[8];
            std::string line(p, (size_t)(nl - p));
            if (std::sscanf(line.c_str(), "p %7s %ld %ld", kind, &n, &m) == 3) *n_nodes = n;
        }
        p = nl + 1;
    }
}

// "2G", "512M", "1e9": bytes, at least 1
double parse_bytes(const std::string &opt, const std::string &v) {
    std::string num = v;
    double mul = 1;
    if (!num.empty()) {
        const char *suf = "KMGT";
        const char *k = std::strchr(suf, std::toupper((unsigned char)num.back()));
        if (k && *k) {
            mul = std::pow(1024.0, (double)(k - suf + 1));
            num.pop_back();
        }
    }
    double x = parse_double(opt, num) * mul;
    if (!(x >= 1) || !std::isfinite(x))
        throw UsageError(opt + ": '" + v + "' is not a byte count >= 1 (e.g. 4G, 512M, 1e9)");
    return x;
}

void set_option(gcut_graph *g, int opt, double v, const char *flag) {
    gcut_status st = gcut_graph_set_option(g, opt, v);
    if (st != GCUT_OK)
        throw Error(std::string(flag) + ": " + gcut_graph_errmsg(g) +
                    (std::strlen(gcut_graph_errmsg(g)) ? "" : gcut_strerror(st)));
}

} // namespace

int cmd_maxflow(const Args &a) {
    std::string file, cut;
    std::string order, algo, preflow;
    long threads = 0;
    double mem_limit = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        const std::string &s = a[i];
        auto value = [&](const char *name) -> std::string {
            if (i + 1 >= a.size()) throw UsageError(std::string(name) + " needs a value");
            return a[++i];
        };
        if (s == "--cut") cut = value("--cut");
        else if (s == "--order") order = value("--order");
        else if (s == "--threads") threads = parse_long("--threads", value("--threads"), 1, 1024);
        else if (s == "--algo") algo = value("--algo");
        else if (s == "--preflow") preflow = value("--preflow");
        else if (s == "--memory-limit") mem_limit = parse_bytes("--memory-limit", value("--memory-limit"));
        else if (s == "-h" || s == "--help") { std::cout << MAXFLOW_USAGE; return 0; }
        else if (!s.empty() && s[0] == '-' && s != "-") throw UsageError("unknown option '" + s + "'");
        else if (file.empty()) file = s;
        else throw UsageError("unexpected argument '" + s + "' (one DIMACS file)");
    }
    if (file.empty()) throw UsageError("missing the DIMACS file\n" + std::string(MAXFLOW_USAGE));
    int order_c = order.empty() ? -1 : order_code(order);
    int algo_c = algo.empty() ? -1 : algo_code(algo);
    int preflow_c = preflow.empty() ? -1 : preflow_code(preflow);

    double t0 = now_seconds();
    std::string text = file == "-" ? std::string(std::istreambuf_iterator<char>(std::cin), {})
                                   : read_file(file);
    long n_nodes, n_arcs;
    count_dimacs(text, &n_nodes, &n_arcs);
    if (mem_limit > 0) {
        // before anything is built: the declared nodes and the arc lines present
        // (each at most one edge), as gcut_graph_estimate_bytes counts them
        double est = 0;
        if (n_nodes >= 2 &&
            gcut_graph_estimate_bytes((double)(n_nodes - 2), (double)n_arcs, &est) == GCUT_OK &&
            est > mem_limit)
            throw Error(file + ": a graph of " + std::to_string(n_nodes) + " nodes and " +
                        std::to_string(n_arcs) + " arcs needs about " + fmt_number(est) +
                        " bytes, more than --memory-limit " + fmt_number(mem_limit));
    }
    gcut_graph *raw = nullptr;
    char err[1024] = "";
    gcut_status st = gcut_dimacs_parse(&raw, text.data(), text.size(),
                                       file == "-" ? "<stdin>" : file.c_str(), nullptr, err,
                                       sizeof err);
    GraphPtr g(raw);
    if (st != GCUT_OK) {
        const char *m = g ? gcut_graph_errmsg(g.get()) : err;
        throw Error(m && *m ? m : std::string(file + ": ") + gcut_strerror(st));
    }
    double read_s = now_seconds() - t0;
    text.clear();
    text.shrink_to_fit();

    if (mem_limit > 0) set_option(g.get(), GCUT_OPT_MEMORY_LIMIT, mem_limit, "--memory-limit");
    if (algo_c >= 0) set_option(g.get(), GCUT_OPT_ALGORITHM, algo_c, "--algo");
    if (order_c >= 0) set_option(g.get(), GCUT_OPT_ORDER, order_c, "--order");
    if (threads > 0) set_option(g.get(), GCUT_OPT_THREADS, (double)threads, "--threads");
    if (preflow_c >= 0) set_option(g.get(), GCUT_OPT_PREFLOW, preflow_c, "--preflow");

    // gcut_graph_maxflow_opt is gcut_graph_maxflow (which applies GCUT_OPT_ORDER and
    // GCUT_OPT_THREADS) plus a report of what it did; the ordering time (renumbering,
    // permuted copy, mapping back) is reported apart and is not in `seconds`.
    bool use_opt = order_c >= 0 || threads > 0;
    gcut_solve_info info;
    std::memset(&info, 0, sizeof info);
    double flow = 0.0;
    double t1 = now_seconds();
    st = gcut_graph_maxflow_opt(g.get(), 0, &flow, &info);
    double call_s = now_seconds() - t1;
    double solve_s = std::max(0.0, call_s - info.order_seconds);
    if (st != GCUT_OK) {
        const char *m = gcut_graph_errmsg(g.get());
        throw Error(file + ": max-flow failed: " + (m && *m ? m : gcut_strerror(st)));
    }
    if (!cut.empty()) {
        st = gcut_dimacs_write_cut(g.get(), cut.c_str());
        if (st != GCUT_OK) {
            const char *m = gcut_graph_errmsg(g.get());
            throw Error("cannot write cut '" + cut + "': " + (m && *m ? m : gcut_strerror(st)));
        }
    }
    std::cout << "flow=" << fmt_number(flow) << " seconds=" << fmt_seconds(solve_s)
              << " nodes=" << (n_nodes >= 0 ? n_nodes : (long)gcut_graph_node_count(g.get()) + 2)
              << " arcs=" << n_arcs << " read_seconds=" << fmt_seconds(read_s)
              << " memory_bytes=" << gcut_graph_memory_used(g.get());
    if (use_opt || info.order_used != GCUT_ORDER_NONE || info.threads_used > 1)
        std::cout << " order_seconds=" << fmt_seconds(info.order_seconds)
                  << " order_used=" << order_name(info.order_used)
                  << " threads_used=" << info.threads_used
                  << " extra_bytes=" << fmt_number(info.extra_bytes);
    std::cout << "\n";
    return 0;
}

} // namespace gcli
