"""`gcut maxflow`: flows and cuts against independent oracles (a Dinic written here,
and networkx when installed), errors with file:line:col."""
import os
import random
import re

import collections

import pytest

from conftest import run

try:  # networkx is a benchmark-only package; an own Dinic is the oracle without it
    import networkx as nx
except ImportError:  # pragma: no cover
    nx = None


class Net:
    """A tiny directed graph with capacities (the part of networkx the tests use)."""

    def __init__(self):
        self.cap = collections.defaultdict(float)
        self.nodes = set()

    def add_nodes_from(self, ns):
        self.nodes.update(ns)

    def has_edge(self, u, v):
        return (u, v) in self.cap

    def add_edge(self, u, v, capacity):
        self.nodes.update((u, v))
        self.cap[(u, v)] = capacity

    def number_of_edges(self):
        return len(self.cap)

    def edges(self, data=False):
        return [(u, v, {"capacity": c}) for (u, v), c in self.cap.items()]


def dinic(g, s, t):
    """Max-flow value by Dinic's algorithm (independent of gcut's BK)."""
    res = collections.defaultdict(dict)
    for (u, v), c in g.cap.items():
        res[u][v] = res[u].get(v, 0) + c
        res[v].setdefault(u, 0)
    flow = 0
    while True:
        level = {s: 0}
        q = collections.deque([s])
        while q:
            u = q.popleft()
            for v, c in res[u].items():
                if c > 0 and v not in level:
                    level[v] = level[u] + 1
                    q.append(v)
        if t not in level:
            return flow
        it = {u: list(res[u]) for u in res}

        def dfs(u, f):
            if u == t:
                return f
            while it[u]:
                v = it[u][-1]
                c = res[u][v]
                if c > 0 and level.get(v) == level[u] + 1:
                    d = dfs(v, min(f, c))
                    if d > 0:
                        res[u][v] -= d
                        res[v][u] += d
                        return d
                it[u].pop()
            return 0
        while True:
            f = dfs(s, float("inf"))
            if f == 0:
                break
            flow += f


def max_flow(g, s, t):
    if nx is not None:
        ng = nx.DiGraph()
        for u, v, d in g.edges(data=True):
            ng.add_edge(u, v, capacity=d["capacity"])
        ng.add_nodes_from(g.nodes)
        want = nx.maximum_flow_value(ng, s, t) if ng.number_of_edges() else 0
        assert want == dinic(g, s, t)  # two independent oracles agree
        return want
    return dinic(g, s, t)


def random_dimacs(rng, n, m, cap_hi=20, inf_frac=0.0):
    """A random DIMACS max-flow problem: (text, networkx DiGraph, s, t)."""
    s, t = 1, n
    g = Net()
    g.add_nodes_from(range(1, n + 1))
    lines = ["c random graph", "p max %d %d" % (n, m), "n %d s" % s, "n %d t" % t]
    for _ in range(m):
        u = rng.randint(1, n)
        v = rng.randint(1, n)
        while v == u:
            v = rng.randint(1, n)
        c = rng.randint(0, cap_hi)
        lines.append("a %d %d %d" % (u, v, c))
        g.add_edge(u, v, capacity=g.cap[(u, v)] + c if g.has_edge(u, v) else c)
    return "\n".join(lines) + "\n", g, s, t


def read_cut(path):
    side = {}
    with open(path) as f:
        for line in f:
            p = line.split()
            if p and p[0] == "n":
                side[int(p[1])] = int(p[2])
    return side


def cut_capacity(g, side):
    return sum(d["capacity"] for u, v, d in g.edges(data=True)
               if side[u] == 0 and side[v] == 1)


@pytest.mark.parametrize("seed", range(40))
def test_random_flow_and_cut(gcut, tmp_path, seed):
    rng = random.Random(seed)
    n = rng.randint(2, 40)
    m = rng.randint(0, 4 * n)
    text, g, s, t = random_dimacs(rng, n, m)
    f = tmp_path / "g.max"
    f.write_text(text)
    cut = tmp_path / "g.cut"
    r = gcut("maxflow", f, "--cut", cut)
    assert r.rc == 0, r.err
    want = max_flow(g, s, t)
    got = r.last
    assert float(got["flow"]) == want
    assert got["flow"] == str(want)  # integers printed exactly
    assert float(got["seconds"]) >= 0 and float(got["read_seconds"]) >= 0
    assert int(got["nodes"]) == n and int(got["arcs"]) == m
    side = read_cut(cut)
    assert sorted(side) == list(range(1, n + 1))
    assert side[s] == 0 and side[t] == 1
    assert cut_capacity(g, side) == want


def test_grid_flow(gcut, tmp_path):
    """A 30x30 4-connected grid with random t-links, as vision graphs look."""
    rng = random.Random(7)
    W = H = 30
    s, t = W * H + 1, W * H + 2
    g = Net()
    lines = []
    def arc(u, v, c):
        lines.append("a %d %d %d" % (u, v, c))
        g.add_edge(u, v, capacity=g.cap[(u, v)] + c if g.has_edge(u, v) else c)
    for y in range(H):
        for x in range(W):
            p = y * W + x + 1
            arc(s, p, rng.randint(0, 50))
            arc(p, t, rng.randint(0, 50))
            if x + 1 < W:
                arc(p, p + 1, rng.randint(0, 30)); arc(p + 1, p, rng.randint(0, 30))
            if y + 1 < H:
                arc(p, p + W, rng.randint(0, 30)); arc(p + W, p, rng.randint(0, 30))
    text = "p max %d %d\nn %d s\nn %d t\n" % (W * H + 2, len(lines), s, t) + "\n".join(lines) + "\n"
    f = tmp_path / "grid.max"
    f.write_text(text)
    r = gcut("maxflow", f, "--cut", tmp_path / "c")
    assert r.rc == 0, r.err
    want = max_flow(g, s, t)
    assert float(r.last["flow"]) == want
    assert cut_capacity(g, read_cut(tmp_path / "c")) == want


def test_fractional_capacities(gcut, tmp_path):
    f = tmp_path / "f.max"
    f.write_text("p max 4 4\nn 1 s\nn 4 t\na 1 2 0.5\na 2 4 0.25\na 1 3 1.5\na 3 4 2\n")
    r = gcut("maxflow", f)
    assert r.rc == 0, r.err
    assert float(r.last["flow"]) == 1.75


def test_last_line_format(gcut, tmp_path):
    f = tmp_path / "a.max"
    f.write_text("p max 2 1\nn 1 s\nn 2 t\na 1 2 7\n")
    r = gcut("maxflow", f)
    assert r.rc == 0, r.err
    last = r.out.strip().splitlines()[-1]
    assert re.match(r"^flow=7 seconds=\S+ nodes=2 arcs=1 read_seconds=\S+", last), last


BAD = [
    ("p max 3 1\nn 1 s\nn 3 t\na 1 2 x\n", 4),       # capacity not a number
    ("p max 3 1\nn 1 s\nn 3 t\na 1 9 1\n", 4),       # node out of range
    ("p max 3 1\nn 1 s\nn 3 t\na 1 2 -1\n", 4),      # negative capacity
    ("p max 3 1\nn 1 s\nn 3 t\nq\n", 4),             # unknown line
    ("a 1 2 3\n", 1),                                # arc before the problem line
    ("p max 3 1\np max 3 1\n", 2),                   # second problem line
    ("p max 3 1\nn 1 s\nn 3 s\na 1 2 3\n", 3),       # two sources
]


@pytest.mark.parametrize("text,line", BAD)
def test_bad_file_has_position(gcut, tmp_path, text, line):
    f = tmp_path / "bad.max"
    f.write_text(text)
    r = gcut("maxflow", f)
    assert r.rc != 0
    assert r.out == ""
    msg = r.err.strip()
    assert len(msg.splitlines()) == 1, msg
    assert re.search(re.escape(str(f)) + r":%d:\d+: " % line, msg), msg


def test_missing_file(gcut, tmp_path):
    r = gcut("maxflow", tmp_path / "nope.max")
    assert r.rc == 1
    assert "nope.max" in r.err and "No such file" in r.err


def test_usage_errors(gcut, tmp_path):
    assert gcut("maxflow").rc == 2
    f = tmp_path / "a.max"
    f.write_text("p max 2 1\nn 1 s\nn 2 t\na 1 2 7\n")
    r = gcut("maxflow", f, "--bogus")
    assert r.rc == 2 and "--bogus" in r.err
    r = gcut("maxflow", f, "--order", "sideways")
    assert r.rc == 2 and "sideways" in r.err
    r = gcut("maxflow", f, "--threads", "zero")
    assert r.rc == 2 and "--threads" in r.err


@pytest.mark.parametrize("args", [["--order", "none"], ["--order", "auto"], ["--order", "bfs"],
                                  ["--order", "amd"], ["--order", "metis"], ["--threads", "2"]])
def test_order_and_threads(gcut, tmp_path, args):
    """--order/--threads go through the optional module: same flow, valid cut, the
    ordering time reported apart; an ordering not built in is explained."""
    rng = random.Random(99)
    text, g, s, t = random_dimacs(rng, 300, 1500)
    f = tmp_path / "g.max"
    f.write_text(text)
    r = gcut("maxflow", f, "--cut", tmp_path / "c", *args)
    if r.rc != 0 and args[1] in ("amd", "metis"):
        assert r.rc == 1 and "order" in r.err.lower(), r.err  # SuiteSparse not built in
        return
    assert r.rc == 0, r.err
    want = max_flow(g, s, t)
    assert float(r.last["flow"]) == want
    assert cut_capacity(g, read_cut(tmp_path / "c")) == want
    assert float(r.last["order_seconds"]) >= 0 and int(r.last["threads_used"]) >= 1
    assert int(r.last["extra_bytes"]) >= 0
    if args[0] == "--order" and args[1] != "auto":
        assert r.last["order_used"] == args[1]      # named as --order spells it
    else:
        assert r.last["order_used"] in ("none", "bfs")


def test_version_and_help(gcut):
    r = gcut("--version")
    assert r.rc == 0 and re.match(r"gcut \d+\.\d+\.\d+", r.out)
    r = gcut("help")
    assert r.rc == 0 and "maxflow" in r.out
    assert gcut("help", "maxflow").rc == 0
    assert gcut("frobnicate").rc == 2


def test_memory_limit(gcut, tmp_path):
    # 2e8 declared nodes in three lines: refused from the estimate, before ~7 GB are built
    huge = tmp_path / "huge.max"
    huge.write_text("p max 200000000 0\nn 1 s\nn 2 t\n")
    r = gcut("maxflow", huge, "--memory-limit", "1G", timeout=20)
    assert r.rc == 1 and "200000000 nodes" in r.err and "more than --memory-limit 1073741824" in r.err, r.err
    small = tmp_path / "small.max"
    small.write_text("p max 4 3\nn 1 s\nn 4 t\na 1 2 3\na 2 3 2\na 3 4 5\n")
    r = gcut("maxflow", small, "--memory-limit", "64M", check=True)
    assert r.last["flow"] == "2"
    r = gcut("maxflow", small, "--memory-limit", "100")
    assert r.rc == 1 and "more than --memory-limit 100" in r.err, r.err
    for bad in ["0", "-1", "1X", "", "nanG"]:
        r = gcut("maxflow", small, "--memory-limit", bad)
        assert r.rc == 2 and "--memory-limit" in r.err, (bad, r.err)


def test_cut_file_whole_or_none(gcut, tmp_path):
    small = tmp_path / "small.max"
    small.write_text("p max 4 3\nn 1 s\nn 4 t\na 1 2 3\na 2 3 2\na 3 4 5\n")
    cut = tmp_path / "cut.txt"
    cut.write_text("earlier\n")
    (tmp_path / "cut.txt.partial").mkdir()      # the temporary file cannot be made
    r = gcut("maxflow", small, "--cut", cut)
    assert r.rc == 1 and "cannot write cut" in r.err, r.err
    assert cut.read_text() == "earlier\n"
    (tmp_path / "cut.txt.partial").rmdir()
    gcut("maxflow", small, "--cut", cut, check=True)
    assert cut.read_text() == "n 1 0\nn 2 0\nn 3 1\nn 4 1\n"
    assert not (tmp_path / "cut.txt.partial").exists()
