"""s-t max-flow / min-cut graphs (libgcut's gcut_graph), with PyMaxflow-style
vectorised builders.

    >>> import numpy as np, gcut
    >>> g = gcut.Graph()
    >>> ids = g.add_grid_nodes((2, 3))
    >>> g.add_grid_edges(ids, weights=1.0, symmetric=True)       # 4-connected
    >>> g.add_grid_tedges(ids, np.array([[5, 5, 0], [5, 0, 0]]), np.array([[0, 0, 5], [0, 5, 5]]))
    >>> g.maxflow()
    3.0
    >>> g.get_grid_segments(ids)                                   # True = sink side
    array([[False, False,  True],
           [False,  True,  True]])

Terminal capacities may be negative (as in PyMaxflow / BK).  Each call goes to
the library at once (no copy is kept on the Python side): a pair (s, t) with
c = min(s, t) < 0 is handed over as (s - c, t - c), which changes every cut by
the same constant c; the sum of these constants is added to the flow.
"""

import ctypes

import numpy as np

from . import _ffi
from ._handle import Handle
from ._ffi import fn, ptr, as_index, index_arg, count_arg, real_arg, as_real, broadcast
from .errors import InvalidArgument, RangeError, InfiniteFlowError, MisuseError, lookup, EINFINITE

__all__ = ["Graph", "SOURCE", "SINK", "vonNeumann_structure", "moore_structure"]

# Calls newer than some libraries in the field: declared here, used when present.
for _name, _res, _args in (
        ("gcut_graph_add_tweights_range", _ffi.st, [_ffi.P, _ffi.c_index, _ffi.sz, _ffi.P, _ffi.P]),
        ("gcut_graph_add_grid_edges_scaled", _ffi.st,
         [_ffi.P, _ffi.c_index, _ffi.I, _ffi.P, _ffi.I, _ffi.P, _ffi.P, _ffi.P, _ffi.P, _ffi.I])):
    _f = getattr(_ffi.lib, _name, None)
    if _f is not None:
        _f.restype = _res
        _f.argtypes = _args

_RUN_CHUNK = 1 << 16


def _run_start(flat):
    """first if the 1-D index array `flat` is first, first+1, ..., else None.
    Checked in chunks, so no temporaries of the array's size."""
    n = flat.size
    if n == 0:
        return None
    first = int(flat[0])
    if int(flat[-1]) != first + n - 1:
        return None
    for s in range(0, n - 1, _RUN_CHUNK):
        seg = flat[s:s + _RUN_CHUNK + 1]
        if not (seg[1:] - seg[:-1] == 1).all():
            return None
    return first

SOURCE = 0
SINK = 1
REUSE_TREES = 1

(OPT_MAX_NODES, OPT_MAX_ARCS, OPT_MEMORY_LIMIT, OPT_ALGORITHM, OPT_ORDER, OPT_THREADS,
 OPT_PREFLOW) = range(1, 8)
PREFLOW_AUTO, PREFLOW_NONE, PREFLOW_CHAINS = 0, 1, 2
_OPTIONS = {"max_nodes": OPT_MAX_NODES, "max_arcs": OPT_MAX_ARCS,
            "memory_limit": OPT_MEMORY_LIMIT, "algorithm": OPT_ALGORITHM,
            "order": OPT_ORDER, "threads": OPT_THREADS, "preflow": OPT_PREFLOW}


def vonNeumann_structure(ndim=2, directed=False):
    """3^ndim array with ones at the 2*ndim axis neighbours (only the forward
    ones if `directed`), as PyMaxflow's function of the same name."""
    s = np.zeros((3,) * ndim)
    for ax in range(ndim):
        idx = [1] * ndim
        idx[ax] = 2
        s[tuple(idx)] = 1
        if not directed:
            idx[ax] = 0
            s[tuple(idx)] = 1
    return s


def moore_structure(ndim=2, directed=False):
    """3^ndim array of ones (all 3^ndim - 1 neighbours; the centre is ignored by
    add_grid_edges).  `directed`: only the lexicographically forward half."""
    s = np.ones((3,) * ndim)
    if directed:
        flat = s.reshape(-1)
        flat[: flat.size // 2 + 1] = 0
    return s


def _option_key(name, what):
    if isinstance(name, str):
        return lookup(_OPTIONS, name, what, "option")
    return _ffi.int_arg(name, what, "option")


def _scaled(w, sv, out):
    """out = w * sv with the library's rule that a zero factor gives capacity 0,
    also against an infinite one (0 * inf would be NaN)."""
    if sv == 0:
        out[...] = 0.0
        return
    with np.errstate(invalid="ignore"):
        np.multiply(w, sv, out=out)
    if np.isinf(sv):
        out[w == 0] = 0.0


class Graph(Handle):
    """A max-flow graph over libgcut.  Capacities are doubles (GCUT_INF allowed)."""

    _FREE = "gcut_graph_free"
    _ERRMSG = "gcut_graph_errmsg"
    _KIND = "graph"

    def __init__(self, node_hint=0, edge_hint=0):
        self._h = self._create("gcut_graph_create", "Graph", ("node_hint", "edge_hint"), (node_hint, edge_hint))
        self._n = 0
        self._const = 0.0   # sum of the constants c of the shifted t-link pairs
        self._solved = False
        self._flow = 0.0

    # ---- nodes -----------------------------------------------------------------

    def add_nodes(self, num_nodes=1):
        """Add `num_nodes` nodes; returns their ids as an array (like PyMaxflow)."""
        num_nodes = count_arg(num_nodes, "add_nodes", "num_nodes")
        first = _ffi.c_index(0)
        self._check(fn("gcut_graph_add_nodes")(self._handle(), num_nodes, ctypes.byref(first)),
                    "add_nodes(%d)" % num_nodes)
        self._n += num_nodes
        return np.arange(first.value, first.value + num_nodes, dtype=_ffi.index_dtype)

    def add_node(self):
        """Add one node; returns its id as an int."""
        return int(self.add_nodes(1)[0])

    def add_grid_nodes(self, shape):
        """Add prod(shape) nodes; returns their ids in an array of that shape."""
        shape = tuple(_ffi._int_value(s, "add_grid_nodes", "shape entry")
                      for s in np.atleast_1d(shape).tolist())
        n = 1
        for s in shape:         # Python ints: no wrap-around of the product
            if s < 0:
                raise InvalidArgument("add_grid_nodes: negative dimension in shape %r" % (shape,))
            n *= s
        return self.add_nodes(count_arg(n, "add_grid_nodes", "node count")).reshape(shape)

    def get_node_count(self):
        return int(fn("gcut_graph_node_count")(self._handle()))

    def get_edge_count(self):
        return int(fn("gcut_graph_edge_count")(self._handle()))

    get_node_num = get_node_count
    get_edge_num = get_edge_count

    # ---- edges -------------------------------------------------------------------
    def add_edge(self, i, j, capacity, rcapacity):
        """Edge i->j with `capacity` and j->i with `rcapacity`; returns its edge id
        (-1 if i == j, which adds nothing)."""
        e = _ffi.c_index(-1)
        i = index_arg(i, "add_edge", "node i")
        j = index_arg(j, "add_edge", "node j")
        st = fn("gcut_graph_add_edge")(self._handle(), i, j, real_arg(capacity, "add_edge", "capacity"),
                                       real_arg(rcapacity, "add_edge", "rcapacity"), ctypes.byref(e))
        self._check(st, "add_edge(%d, %d)" % (i, j))
        return int(e.value)

    def add_edges(self, i, j, capacity, rev_capacity=0.0):
        """Bulk add_edge: numpy vectors (capacities broadcast against the ids).
        Either all edges are added or none."""
        i, j = np.asarray(i), np.asarray(j)
        try:
            i, j = np.broadcast_arrays(i, j)
        except ValueError:
            raise ValueError("add_edges: i (shape %r) and j (shape %r) do not broadcast together"
                             % (i.shape, j.shape))
        shape = i.shape     # ids of any shape (PyMaxflow flattens them); capacities broadcast to it
        i = np.ascontiguousarray(as_index(i, "add_edges: i")).ravel()
        j = np.ascontiguousarray(as_index(j, "add_edges: j")).ravel()
        cap = np.ascontiguousarray(broadcast(as_real(capacity, "add_edges: capacity"), shape,
                                             "add_edges: capacity")).ravel()
        rev = np.ascontiguousarray(broadcast(as_real(rev_capacity, "add_edges: rev_capacity"), shape,
                                             "add_edges: rev_capacity")).ravel()
        self._add_edges_raw(i, j, cap, rev)

    def _add_edges_raw(self, i, j, cap, rev):
        n = i.size
        if n == 0:
            return
        st = fn("gcut_graph_add_edges")(self._handle(), n, ptr(i), ptr(j), ptr(cap), ptr(rev))
        self._check(st, "add_edges(n=%d)" % n)

    def add_grid_edges(self, nodeids, weights=1, structure=None, symmetric=False, periodic=False):
        """Edges from every node of the grid `nodeids` to the nodes at the offsets
        where `structure` (centred, same ndim as nodeids) is non-zero; the edge
        from p to p+o gets capacity weights[p] * structure[o] and, if `symmetric`,
        the same reverse capacity (else 0).  structure None: 4-connected (2-D)
        / 6-connected (3-D) as in PyMaxflow: vonNeumann_structure(ndim,
        directed=symmetric).  `periodic` (bool or one per axis) wraps borders.
        Edges are added offset by offset (edge ids in that order, row-major
        inside an offset): one gcut_graph_add_grid_edges call when the ids are
        one row-major run and no offset wraps, else one gcut_graph_add_edges."""
        nodeids = np.asarray(nodeids)
        nd = nodeids.ndim
        shape = nodeids.shape
        if nd == 0:
            raise ValueError("add_grid_edges: nodeids must be an array of at least 1 dimension, "
                             "got a scalar")
        if structure is None:
            structure = vonNeumann_structure(nd, directed=bool(symmetric))
        structure = as_real(structure, "add_grid_edges: structure")
        if structure.ndim > nd:
            raise ValueError("add_grid_edges: structure has %d dimensions, nodeids %d"
                             % (structure.ndim, nd))
        if structure.ndim < nd:   # leading axes of size 1, as numpy broadcasting would
            structure = structure.reshape((1,) * (nd - structure.ndim) + structure.shape)
        if any(s % 2 == 0 for s in structure.shape):
            raise ValueError("add_grid_edges: structure dimensions must be odd, got %r"
                             % (structure.shape,))
        per = broadcast(np.asarray(periodic, dtype=bool), (nd,), "add_grid_edges: periodic",
                        "one per axis of nodeids:")
        w = broadcast(as_real(weights, "add_grid_edges: weights"), shape, "add_grid_edges: weights",
                      "nodeids' shape")
        if w.size and all(x == 0 for x in w.strides):
            w0 = float(w.flat[0])      # one weight: named here (the library would say "scale")
            if not w0 >= 0:
                raise InvalidArgument("add_grid_edges: weights = %r is negative or NaN" % w0)
        centre = np.array(structure.shape) // 2
        offs = [(tuple(int(v) for v in np.array(k) - centre), float(structure[k]))
                for k in zip(*np.nonzero(structure))]
        offs = [(o, s) for o, s in offs if any(o)]
        if not offs or nodeids.size == 0:
            return
        ids = as_index(nodeids, "add_grid_edges: nodeids")
        if self._grid_c and self._add_grid_edges_c(ids, shape, w, offs, per, symmetric):
            return
        ids = ids.reshape(shape)
        # general path (periodic axes, ids not one row-major run, old library):
        # sources per offset = the nodes whose p + o is inside the grid (or wraps,
        # on periodic axes); the edges of all offsets go into one set of arrays
        # and one bulk call (one allocation in the library, no regrowth)
        plan = []
        for o, sv in offs:
            src, dst = [], []
            for ax, v in enumerate(o):
                n = shape[ax]
                if per[ax] or v == 0:
                    src.append(slice(None))
                    dst.append(slice(None))
                elif abs(v) >= n:
                    src = None
                    break
                elif v > 0:
                    src.append(slice(0, n - v))
                    dst.append(slice(v, n))
                else:
                    src.append(slice(-v, n))
                    dst.append(slice(0, n + v))
            if src is not None:
                plan.append((o, sv, tuple(src), tuple(dst)))
        total = sum(int(np.prod(ids[p[2]].shape)) for p in plan)
        if total == 0:
            return
        II = np.empty(total, dtype=_ffi.index_dtype)
        JJ = np.empty(total, dtype=_ffi.index_dtype)
        CC = np.empty(total)
        RR = CC if symmetric else np.zeros(total)
        at = 0
        for o, sv, src, dst in plan:
            sub = ids[src].shape
            m = int(np.prod(sub))
            if any(per[ax] and v != 0 for ax, v in enumerate(o)):
                # rolled[x] = ids[(x + o) mod shape]; src keeps non-periodic axes inside
                jj = np.roll(ids, tuple(-v for v in o), axis=tuple(range(nd)))[src]
            else:
                jj = ids[dst]
            np.copyto(II[at:at + m].reshape(sub), ids[src])
            np.copyto(JJ[at:at + m].reshape(sub), jj)
            _scaled(w[src], sv, CC[at:at + m].reshape(sub))
            at += m
        self._add_edges_raw(II, JJ, CC, RR)

    # gcut_graph_add_grid_edges when it applies (tests switch it off to compare)
    _grid_c = True

    def _add_grid_edges_c(self, ids, shape, w, offs, per, symmetric):
        """One gcut_graph_add_grid_edges call: needs 1-3 axes, the ids one run of
        consecutive ids in row-major order, and no wrap-around on an axis an
        offset moves along.  Same edges, capacities and edge ids as the general
        path.  Returns False (nothing done) when it does not apply."""
        nd = len(shape)
        n = ids.size
        if not (1 <= nd <= 3) or not _ffi.has("gcut_graph_add_grid_edges"):
            return False
        if any(per[ax] and o[ax] != 0 for o, _ in offs for ax in range(nd)):
            return False
        first = _run_start(ids)
        if first is None:
            return False
        k = len(offs)
        off = np.ascontiguousarray([o for o, _ in offs], dtype=np.intc).ravel()
        shp = np.ascontiguousarray(shape, dtype=_ffi.index_dtype)
        if _ffi.has("gcut_graph_add_grid_edges_scaled"):
            # capacity weights[p] * structure value, no per-offset array
            sv = np.array([v for _, v in offs], dtype=np.float64)
            if w.size and all(x == 0 for x in w.strides):     # one weight for all
                w0 = float(w.flat[0])
                sv = np.array([0.0 if (w0 == 0 or v == 0) else w0 * v for v in sv])
                wp = None
            else:
                w = np.ascontiguousarray(w, dtype=np.float64)
                wp = ptr(w)
            rs = None if symmetric else np.zeros(k)
            st = fn("gcut_graph_add_grid_edges_scaled")(
                self._handle(), first, nd, ptr(shp), k, ptr(off), wp, ptr(sv),
                None if rs is None else ptr(rs), 0)
            self._check(st, "add_grid_edges(shape=%r)" % (tuple(shape),))
            return True
        cap = np.empty((k, n))
        for t, (_, sv) in enumerate(offs):
            _scaled(w, sv, cap[t].reshape(shape))
        rev = None if symmetric else np.zeros((k, n))
        st = fn("gcut_graph_add_grid_edges")(self._handle(), first, nd, ptr(shp), k, ptr(off),
                                             ptr(cap), None if rev is None else ptr(rev), 0)
        self._check(st, "add_grid_edges(shape=%r)" % (tuple(shape),))
        return True

    def set_edge_capacity(self, edge, capacity, rcapacity):
        """New absolute capacities of edge id `edge` (before or after maxflow)."""
        edge = index_arg(edge, "set_edge_capacity", "edge")
        st = fn("gcut_graph_set_edge_capacity")(
            self._handle(), edge, real_arg(capacity, "set_edge_capacity", "capacity"),
            real_arg(rcapacity, "set_edge_capacity", "rcapacity"))
        self._check(st, "set_edge_capacity(%d)" % edge)

    def edge_flow(self, edge):
        """(flow i->j, residual forward, residual reverse) of edge id `edge`."""
        f, a, b = ctypes.c_double(), ctypes.c_double(), ctypes.c_double()
        edge = index_arg(edge, "edge_flow", "edge")
        st = fn("gcut_graph_edge_flow")(self._handle(), edge, ctypes.byref(f),
                                        ctypes.byref(a), ctypes.byref(b))
        self._check(st, "edge_flow(%d)" % edge)
        return f.value, a.value, b.value

    def get_edge_flows(self):
        """float64 array: the flow i->j of every edge (as edge_flow), in one call."""
        n = self.get_edge_count()
        out = np.empty(n, dtype=np.float64)
        st = fn("gcut_graph_get_edge_flows")(self._handle(), 0, n, ptr(out))
        self._check(st, "get_edge_flows")
        return out

    # ---- terminal edges -----------------------------------------------------------
    def _check_ids(self, ids, what):
        if ids.size:
            lo, hi = int(ids.min()), int(ids.max())
            if lo < 0 or hi >= self._n:
                bad = lo if lo < 0 else hi
                raise RangeError("%s: node %d not in [0,%d)" % (what, bad, self._n))

    @staticmethod
    def _check_caps(c, what):
        if c.size and np.isnan(c).any():
            k = int(np.flatnonzero(np.isnan(c))[0])
            raise InvalidArgument("%s: capacity %d is NaN" % (what, k))

    @staticmethod
    def _shift_pair(cs, ct):
        """(cs - c, ct - c, c) with c = min(cs, ct) if that is < 0 (else c = 0);
        -inf or NaN are passed unchanged for the library to reject."""
        c = min(cs, ct)
        if c < 0 and c != -np.inf:
            return cs - c, ct - c, c
        return cs, ct, 0.0

    def add_tedge(self, i, cap_source, cap_sink):
        """Add cap_source to SOURCE->i and cap_sink to i->SINK (either sign)."""
        if type(i) is not int:
            i = _ffi._int_value(i, "add_tedge", "node i")
        if i < 0 or i >= self._n:
            raise RangeError("add_tedge: node %d not in [0,%d)" % (i, self._n))
        cs = real_arg(cap_source, "add_tedge", "cap_source")
        ct = real_arg(cap_sink, "add_tedge", "cap_sink")
        if cs != cs or ct != ct:
            raise InvalidArgument("add_tedge(%d): capacity is NaN" % i)
        cs, ct, c = self._shift_pair(cs, ct)
        self._check(fn("gcut_graph_add_tweights")(self._handle(), i, cs, ct), "add_tedge(%d)" % i)
        self._const += c

    def add_tedges(self, i, cap_source, cap_sink):
        """Bulk add_tedge (numpy vectors, capacities broadcast; ids may repeat).
        Either all are added or none."""
        ids = np.asarray(i)
        cs = broadcast(as_real(cap_source, "add_tedges: cap_source"), ids.shape,
                       "add_tedges: cap_source").ravel()
        ct = broadcast(as_real(cap_sink, "add_tedges: cap_sink"), ids.shape,
                       "add_tedges: cap_sink").ravel()
        ids = as_index(ids, "add_tedges: i").ravel()
        k = ids.size
        if k == 0:
            return
        const = 0.0
        with np.errstate(invalid="ignore", over="ignore"):   # the library rejects those
            if cs.min() < 0 or ct.min() < 0:
                c = np.minimum(np.minimum(cs, ct), 0.0)
                c[np.isneginf(c)] = 0.0         # -inf: passed on, the library rejects it
                cs = cs - c
                ct = ct - c
                const = float(c.sum())
        cs = np.ascontiguousarray(cs)
        ct = np.ascontiguousarray(ct)
        first = _run_start(ids) if _ffi.has("gcut_graph_add_tweights_range") else None
        if first is not None:       # a run of consecutive ids (grids): no index array
            st = fn("gcut_graph_add_tweights_range")(self._handle(), first, k, ptr(cs), ptr(ct))
        else:
            ids = np.ascontiguousarray(ids)
            st = fn("gcut_graph_add_tweights_bulk")(self._handle(), k, ptr(ids), ptr(cs), ptr(ct))
        self._check(st, "add_tedges")
        self._const += const

    def add_grid_tedges(self, nodeids, sourcecaps, sinkcaps):
        """add_tedges for a grid: arrays of (or broadcastable to) nodeids' shape."""
        nodeids = np.asarray(nodeids)
        if nodeids.size == 0:
            return
        self.add_tedges(nodeids,
                        broadcast(as_real(sourcecaps, "add_grid_tedges: sourcecaps"), nodeids.shape,
                                  "add_grid_tedges: sourcecaps", "nodeids' shape"),
                        broadcast(as_real(sinkcaps, "add_grid_tedges: sinkcaps"), nodeids.shape,
                                  "add_grid_tedges: sinkcaps", "nodeids' shape"))

    # ---- solving --------------------------------------------------------------------
    def flush(self):
        """Kept for compatibility: terminal capacities now reach the library at
        every add_tedge(s) call, so there is nothing left to hand over."""

    def maxflow(self, reuse_trees=False):
        """Compute the maximum flow (= minimum cut capacity) and return it.
        reuse_trees: re-solve from the previous flow (Kohli-Torr), visiting only
        nodes changed (or marked) since."""
        f = ctypes.c_double(0.0)
        flags = REUSE_TREES if (reuse_trees and self._solved) else 0
        st = fn("gcut_graph_maxflow")(self._handle(), flags, ctypes.byref(f))
        self._cut_stale = st == EINFINITE   # no cut until a maxflow succeeds
        self._check(st, "maxflow")
        self._solved = True
        self._flow = f.value + self._const
        return self._flow

    def get_segment(self, i):
        """0 (SOURCE) or 1 (SINK) side of node i in the last minimum cut."""
        i = index_arg(i, "get_segment", "node")
        r = fn("gcut_graph_segment")(self._handle(), i)
        if r < 0:
            if getattr(self, "_cut_stale", False):
                raise MisuseError("get_segment: the last maxflow failed (infinite path): "
                                  "no cut until a maxflow succeeds")
            if not self._solved:
                raise MisuseError("get_segment: no maxflow has run")
            raise RangeError("get_segment: node %d not in [0,%d)" % (i, self._n))
        return int(r)

    def get_segments(self):
        """uint8 array, side (0 source / 1 sink) of every node."""
        n = self._n
        out = np.empty(n, dtype=np.uint8)
        st = fn("gcut_graph_get_segments")(self._handle(), ptr(out), n)
        self._check(st, "get_segments")
        return out

    def get_grid_segments(self, nodeids):
        """Boolean array shaped like nodeids: True where the node is on the SINK side."""
        nodeids = np.asarray(nodeids)
        ids = as_index(nodeids, "get_grid_segments")
        self._check_ids(ids, "get_grid_segments")
        return (self.get_segments()[ids] != 0).reshape(nodeids.shape)

    def mark_node(self, i):
        """Make the next maxflow(reuse_trees=True) revisit node i."""
        i = index_arg(i, "mark_node", "node")
        self._check(fn("gcut_graph_mark_node")(self._handle(), i), "mark_node(%d)" % i)

    def mark_grid_nodes(self, nodeids):
        ids = as_index(nodeids, "mark_grid_nodes")
        self._check_ids(ids, "mark_grid_nodes")       # all or nothing
        for i in ids:
            self.mark_node(int(i))

    @property
    def flow(self):
        return self._flow

    # ---- misc ----------------------------------------------------------------------
    def set_option(self, name, value):
        """name: 'max_nodes', 'max_arcs', 'memory_limit', 'algorithm', 'order', 'threads',
        'preflow' (PREFLOW_AUTO / PREFLOW_NONE / PREFLOW_CHAINS; it acts on graphs in the
        node-contiguous form, e.g. read from DIMACS)."""
        key = _option_key(name, "set_option")
        self._check(fn("gcut_graph_set_option")(self._handle(), key,
                                                real_arg(value, "set_option(%s)" % (name,))),
                    "set_option(%s)" % name)

    def get_option(self, name):
        key = _option_key(name, "get_option")
        v = ctypes.c_double()
        self._check(fn("gcut_graph_get_option")(self._handle(), key, ctypes.byref(v)),
                    "get_option(%s)" % name)
        return v.value

    def memory_used(self):
        """Bytes held by the C graph."""
        return int(fn("gcut_graph_memory_used")(self._handle()))

    def reset(self):
        """Remove all nodes and edges (keeps allocated memory)."""
        fn("gcut_graph_reset")(self._handle())
        self._n = 0
        self._const = 0.0
        self._solved = False
        self._flow = 0.0

    def __repr__(self):
        if not self._h:
            return "<gcut.Graph closed>"
        return "<gcut.Graph nodes=%d edges=%d>" % (self._n, self.get_edge_count())


def estimate_bytes(nodes, edges):
    """Predicted bytes for a graph of that size (no allocation)."""
    b = ctypes.c_double()
    st = fn("gcut_graph_estimate_bytes")(float(nodes), float(edges), ctypes.byref(b))
    if st:
        _ffi.raise_for(st, prefix="estimate_bytes: ")
    return b.value
