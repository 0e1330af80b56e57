#!/usr/bin/env python3
"""Python peer runner for scripts/bench_maxflow.py.

  py_maxflow.py pymaxflow|ortools|pseudoflow GRAPH.npz

GRAPH.npz is written by scripts/gen_graphs.py next to GRAPH.max from the same arrays.  The graph
is built from arrays (bulk calls) before the clock starts; "loaded" is printed then, and the
last line is "flow=<v> seconds=<max-flow wall time> cpu_seconds=<its CPU time>".
"""
import ctypes
import os
import sys
import time

import numpy as np


def load(path):
    z = np.load(path)
    return (int(z["n"]), z["ts"], z["tt"], z["eu"].astype(np.int64), z["ev"].astype(np.int64),
            z["ec"], z["er"])


def run_pymaxflow(g):
    import maxflow
    n, ts, tt, eu, ev, ec, er = g
    gr = maxflow.Graph[int](n, eu.size)
    ids = gr.add_nodes(n)
    gr.add_edges(eu, ev, ec, er)
    gr.add_grid_tedges(np.asarray(ids), ts, tt)
    print("loaded", flush=True)
    c0, t0 = time.process_time(), time.perf_counter()
    flow = gr.maxflow()
    return flow, time.perf_counter() - t0, time.process_time() - c0


def _arc_list(g):
    """All arcs with s = n, t = n + 1 (terminal arcs first), zero capacities dropped."""
    n, ts, tt, eu, ev, ec, er = g
    nodes = np.arange(n, dtype=np.int64)
    tails = np.concatenate([np.full(n, n, np.int64), nodes, eu, ev])
    heads = np.concatenate([nodes, np.full(n, n + 1, np.int64), ev, eu])
    caps = np.concatenate([ts, tt, ec, er]).astype(np.int64)
    k = caps > 0
    return tails[k], heads[k], caps[k]


def run_ortools(g):
    from ortools.graph.python import max_flow
    n = g[0]
    tails, heads, caps = _arc_list(g)
    smf = max_flow.SimpleMaxFlow()
    smf.add_arcs_with_capacity(tails, heads, caps)
    print("loaded", flush=True)
    c0, t0 = time.process_time(), time.perf_counter()
    st = smf.solve(n, n + 1)
    dt, dc = time.perf_counter() - t0, time.process_time() - c0
    if st != smf.OPTIMAL:
        raise SystemExit("ortools: status %d" % st)
    return smf.optimal_flow(), dt, dc


def run_pseudoflow(g):
    """Hochbaum's pseudoflow (PyPI pseudoflow, its compiled libhpf) called on an arc matrix
    directly through ctypes: its Python wrapper only accepts networkx graphs, which would
    need tens of GB for these sizes.  lambda range [0, 0] = one plain max-flow."""
    import pseudoflow
    lib = ctypes.cdll.LoadLibrary(os.path.join(os.path.dirname(pseudoflow.__file__), "libhpf.so"))
    n = g[0]
    tails, heads, caps = _arc_list(g)
    # hpf node numbering: source 0, nodes 1..n, sink n+1
    src, snk = 0, n + 1
    t2 = np.where(tails == n, 0, np.where(tails == n + 1, n + 1, tails + 1))
    h2 = np.where(heads == n, 0, np.where(heads == n + 1, n + 1, heads + 1))
    m = np.empty((tails.size, 4), np.float64)
    m[:, 0], m[:, 1], m[:, 2], m[:, 3] = t2, h2, caps, 0.0
    m = np.ascontiguousarray(m)
    lam = (ctypes.c_double * 2)(0.0, 0.0)
    nbp = ctypes.c_int(0)
    cuts = ctypes.POINTER(ctypes.c_int)()
    bps = ctypes.POINTER(ctypes.c_double)()
    stats = (ctypes.c_int * 5)()
    times = (ctypes.c_double * 3)()
    lib.hpf_solve.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_int,
                              ctypes.POINTER(ctypes.c_double), ctypes.c_double * 2, ctypes.c_int,
                              ctypes.POINTER(ctypes.c_int), ctypes.POINTER(ctypes.POINTER(ctypes.c_int)),
                              ctypes.POINTER(ctypes.POINTER(ctypes.c_double)), ctypes.c_int * 5,
                              ctypes.c_double * 3]
    print("loaded", flush=True)
    c0, t0 = time.process_time(), time.perf_counter()
    lib.hpf_solve(n + 2, tails.size, src, snk, m.ctypes.data_as(ctypes.POINTER(ctypes.c_double)),
                  lam, 0, ctypes.byref(nbp), ctypes.byref(cuts), ctypes.byref(bps), stats, times)
    dt, dc = time.perf_counter() - t0, time.process_time() - c0
    # cuts[k] = 1 if node k is on the source side (for the single breakpoint)
    side = np.ctypeslib.as_array(cuts, shape=(n + 2,)).copy()
    lib.libfree(bps)
    lib.libfree(cuts)
    flow = int(caps[(side[t2] == 1) & (side[h2] == 0)].sum())
    return flow, dt, dc


def main():
    which, path = sys.argv[1], sys.argv[2]
    g = load(path)
    fn = {"pymaxflow": run_pymaxflow, "ortools": run_ortools, "pseudoflow": run_pseudoflow}[which]
    flow, dt, dc = fn(g)
    print("flow=%d seconds=%.6f cpu_seconds=%.6f" % (int(round(flow)), dt, dc), flush=True)


if __name__ == "__main__":
    main()
