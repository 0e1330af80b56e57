"""Robustness of the binding against bad input: every call below raises a Python
exception whose message names the argument -- no wrap-around of out-of-range
integers into valid ids, no silent casts (complex -> real, 1.5 -> 1, 256 -> 0),
no huge allocations before the size is checked -- and the inputs that already
behave (strided / reversed / big-endian arrays, infinite capacities, lifecycle)
keep behaving.  Complements test_errors.py (library messages) and
test_fuzz_api.py (random call sequences)."""
import copy
import os
import pathlib
import pickle
import subprocess
import sys
import warnings

import numpy as np
import pytest

import gcut
from gcut.compat import gco, maxflow

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
RESTORE = os.path.join(ROOT, "energies", "restore-potts.gce")
BIG = [2 ** 32, 2 ** 32 + 1, 2 ** 31 + 5, -2 ** 31 - 5, 2 ** 64, np.int64(2 ** 33)]


def graph(n=4):
    g = gcut.Graph()
    g.add_nodes(n)
    return g


# ---- Graph: scalar ids and counts ------------------------------------------------

@pytest.mark.parametrize("bad", BIG)
def test_scalar_ids_beyond_the_index_range_do_not_wrap(bad):
    # 2**32 + 1 used to reach the C int parameter as node 1 (edge 0 -> 1 added)
    g = graph()
    with pytest.raises(gcut.RangeError, match="add_edge: node j"):
        g.add_edge(0, bad, 1.0, 1.0)
    with pytest.raises(gcut.RangeError, match="add_tedge"):
        g.add_tedge(bad, 1.0, 0.0)
    assert g.get_edge_count() == 0
    e = g.add_edge(0, 1, 1.0, 1.0)
    g.maxflow()
    for call in (lambda: g.get_segment(bad), lambda: g.mark_node(bad),
                 lambda: g.set_edge_capacity(bad, 2.0, 2.0), lambda: g.edge_flow(bad)):
        with pytest.raises(gcut.RangeError, match="does not fit|not in"):
            call()
    assert g.edge_flow(e) == (0.0, 1.0, 1.0)      # edge 0 untouched


@pytest.mark.parametrize("bad", [1.5, "1", None, True, np.nan, np.float64(0.5)])
def test_scalar_ids_must_be_integers(bad):
    g = graph()
    for call in (lambda: g.add_edge(bad, 1, 1, 1), lambda: g.add_tedge(bad, 1, 0),
                 lambda: g.mark_node(bad), lambda: g.set_edge_capacity(bad, 1, 1)):
        with pytest.raises(TypeError, match="must be an integer"):
            call()
    assert g.get_edge_count() == 0
    g.maxflow()
    assert g.get_segments().tolist() == [0, 0, 0, 0]
    # integral floats and numpy integers are ids
    assert g.add_edge(np.float64(0.0), np.int16(1), 1, 1) == 0


def test_add_nodes_counts_checked_before_allocating():
    g = gcut.Graph()
    # used to wrap to 0 nodes in C and then build a 4 TiB id array in numpy
    with pytest.raises(gcut.GcutOverflowError, match="add_nodes: num_nodes 1099511627776"):
        g.add_nodes(2 ** 40)
    with pytest.raises(gcut.GcutOverflowError):
        g.add_grid_nodes((2 ** 20, 2 ** 20))    # product overflowed int32 too
    with pytest.raises(TypeError, match="num_nodes"):
        g.add_nodes(1.5)                        # was 1 node
    with pytest.raises(gcut.InvalidArgument, match="negative dimension"):
        g.add_grid_nodes((-2, -3))              # was: 6 nodes added, then a numpy error
    with pytest.raises(gcut.InvalidArgument):
        g.add_nodes(-1)
    assert g.get_node_count() == 0
    with pytest.raises(gcut.GcutOverflowError, match="node_hint"):
        gcut.Graph(2 ** 32 + 1)
    with pytest.raises(gcut.InvalidArgument, match="negative size hint"):
        gcut.Graph(-1)
    with pytest.raises(gcut.LimitError):
        g.set_option("max_nodes", 5)
        g.add_nodes(6)
    assert g.add_grid_nodes((2, 0)).shape == (2, 0) and g.get_node_count() == 0


def test_option_names():
    g = graph()
    with pytest.raises(gcut.errors.UnknownName, match="'max_nodez'.*'max_nodes'") as ei:
        g.set_option("max_nodez", 5)
    assert isinstance(ei.value, KeyError) and isinstance(ei.value, ValueError)
    with pytest.raises(KeyError):
        g.get_option("threadz")
    with pytest.raises(gcut.InvalidArgument):
        g.set_option("threads", np.nan)
    with pytest.raises(TypeError, match="real number"):
        g.set_option("threads", "2")
    g.set_option("threads", 1)
    from gcut.graph import PREFLOW_AUTO, PREFLOW_CHAINS
    assert g.get_option("preflow") == PREFLOW_AUTO
    g.set_option("preflow", PREFLOW_CHAINS)
    assert g.get_option("preflow") == PREFLOW_CHAINS
    with pytest.raises(gcut.InvalidArgument, match="preflow"):
        g.set_option("preflow", 5)
    assert g.get_option("preflow") == PREFLOW_CHAINS


# ---- Graph: arrays -----------------------------------------------------------------

def test_bulk_id_dtypes():
    g = graph()
    for bad, exc in [(np.array([0, 1], dtype=object), TypeError),
                     (np.array([0, 1], complex), TypeError),
                     (np.array([True, False]), TypeError),
                     (np.array([0, 1.5]), TypeError),
                     (np.array(["0", "1"]), TypeError),
                     (np.array([0, 2 ** 31 + 5], np.int64), gcut.RangeError),
                     (np.array([0, 2 ** 64 - 1], np.uint64), gcut.RangeError),
                     (np.array([0, -1]), gcut.RangeError)]:
        with pytest.raises(exc):
            g.add_edges(bad, [1, 2], 1.0)
        with pytest.raises(exc):
            g.add_tedges(bad, 1.0, 0.0)
    assert g.get_edge_count() == 0
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # float16 ids used to warn (overflow in cast)
        g.add_edges(np.array([0, 1], np.float16), np.array([1, 2], ">i8"),
                    np.array([1, 2], ">f8"))
    assert g.get_edge_count() == 2


def test_capacity_dtypes_and_broadcasting_named():
    g = graph()
    ids = np.arange(4)
    with pytest.raises(TypeError, match="add_edges: capacity"):
        g.add_edges([0], [1], 1j)
    with pytest.raises(TypeError, match="add_tedges: cap_source"):
        g.add_tedges(ids, np.ones(4) + 1j, 0.0)
    with pytest.raises(TypeError, match="cap_sink"):
        g.add_tedges(ids, 1.0, "2")
    with pytest.raises(TypeError, match="add_edge: capacity"):
        g.add_edge(0, 1, 1j, 0)
    with pytest.raises(ValueError, match="add_tedges: cap_source: shape \\(5,\\)"):
        g.add_tedges(ids, np.ones(5), 1.0)
    with pytest.raises(ValueError, match="add_edges: rev_capacity"):
        g.add_edges([0, 1, 2], [1, 2, 3], 1.0, [1.0, 2.0])
    with pytest.raises(ValueError, match="add_edges: i \\(shape"):
        g.add_edges([0, 1, 2], [1, 2], 1.0)
    with pytest.raises(ValueError, match="add_grid_tedges: sinkcaps"):
        g.add_grid_tedges(ids.reshape(2, 2), 1.0, np.ones(3))
    assert g.get_edge_count() == 0
    g.maxflow()
    assert g.flow == 0.0


def test_grid_edges_bad_input():
    g = graph(12)
    ids = np.arange(12).reshape(3, 4)
    with pytest.raises(ValueError, match="nodeids must be an array of at least 1"):
        g.add_grid_edges(np.array(3), 1.0)
    s = np.zeros((3, 3), complex)
    s[1, 2] = 1j
    with pytest.raises(TypeError, match="structure"):
        g.add_grid_edges(ids, 1.0, s)           # was: imaginary part dropped, no edges
    with pytest.raises(TypeError, match="weights"):
        g.add_grid_edges(ids, 1j)
    with pytest.raises(ValueError, match="weights: shape \\(4, 3\\)"):
        g.add_grid_edges(ids, np.ones((4, 3)))
    with pytest.raises(ValueError, match="periodic"):
        g.add_grid_edges(ids, 1.0, periodic=[True, False, True])
    for w in (-1.0, np.nan, -np.inf):
        with pytest.raises(gcut.InvalidArgument, match="weights"):
            g.add_grid_edges(ids, w)
        with pytest.raises(gcut.InvalidArgument, match="weights"):
            g.add_grid_edges(ids[::-1], w)
    with pytest.raises(ValueError, match="odd"):
        g.add_grid_edges(ids, 1.0, np.ones((2, 2)))
    with pytest.raises(gcut.RangeError):
        g.add_grid_edges(ids + 5, 1.0)
    assert g.get_edge_count() == 0


def test_grid_zero_weight_times_infinite_structure_is_zero_on_every_path():
    # the library's rule (gcut_graph.h): a zero factor gives capacity 0, also
    # against an infinite one.  The general path (ids not one run) used to
    # compute 0 * inf = NaN and fail, the one-call path added 58 zero edges.
    counts = []
    for order in (slice(None), slice(None, None, -1)):
        g = graph(12)
        g.add_grid_edges(np.arange(12).reshape(3, 4)[order], 0.0, np.full((3, 3), np.inf))
        counts.append(g.get_edge_count())
        g.add_tedges(np.arange(12), 1.0, 1.0)
        assert g.maxflow() == 12.0
    assert counts == [58, 58]
    g = graph(12)
    g.add_grid_edges(np.arange(12).reshape(3, 4)[::-1], np.zeros((3, 4)), np.full((3, 3), np.inf))
    assert g.get_edge_count() == 58


@pytest.mark.parametrize("layout", [
    lambda a: a[::-1, ::-1], lambda a: np.asfortranarray(a), lambda a: a.T,
    lambda a: a[:, ::2], lambda a: a.astype(">i4"), lambda a: a.astype(np.int64),
    lambda a: a.reshape(2, 3, 2), lambda a: a.reshape(1, 2, 3, 2)])
def test_grid_layouts_match_a_contiguous_copy(layout):
    res = []
    for contiguous in (False, True):
        g = graph(12)
        g.add_tedges(np.arange(12), np.arange(12.0) % 3, (np.arange(12.0) + 1) % 4)
        ids = layout(np.arange(12).reshape(3, 4))
        if contiguous:
            ids = np.ascontiguousarray(ids)
        w = np.arange(ids.size, dtype=float).reshape(ids.shape) + 1
        g.add_grid_edges(ids, w, symmetric=True)
        res.append((g.maxflow(), g.get_grid_segments(ids).tolist()))
    assert res[0] == res[1]


def test_strided_and_big_endian_capacities():
    g = graph(12)
    c = np.arange(24.0)[::2]
    g.add_tedges(np.arange(12)[::-1], c.astype(">f8"), c[::-1])
    h = graph(12)
    h.add_tedges(np.arange(12), c[::-1].copy(), c.copy())
    assert g.maxflow() == h.maxflow()
    assert g.get_segments().tolist() == h.get_segments().tolist()


def test_infinite_and_huge_capacities():
    g = graph(2)
    g.add_tedge(0, np.inf, 0)
    g.add_edge(0, 1, np.inf, 0)
    assert g.maxflow() == 0.0
    g.add_tedge(1, 0, 3)
    assert g.maxflow(reuse_trees=True) == 3.0
    for cs, ct in [(-np.inf, 0), (np.inf, -np.inf), (np.nan, 0)]:
        with pytest.raises(gcut.InvalidArgument):
            g.add_tedge(0, cs, ct)
        with pytest.raises(gcut.InvalidArgument):
            g.add_tedges([0], cs, ct)
    with pytest.raises(gcut.InvalidArgument):
        g.add_edge(0, 1, -np.inf, 0)
    with pytest.raises(gcut.GcutOverflowError):
        g.add_edge(0, 1, 2.0 ** 53, 0)
    with pytest.raises(gcut.GcutOverflowError):
        g.add_tedge(0, 1e308, 1e308)
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # the shift constant overflowed with a warning
        with pytest.raises(gcut.GcutOverflowError):
            g.add_tedges([0, 1], -1e308, 5)
    h = graph(1)
    h.add_tedge(0, np.inf, np.inf)
    with pytest.raises(gcut.InfiniteFlowError):
        h.maxflow()
    with pytest.raises(gcut.MisuseError):
        h.get_segment(0)                        # the failed solve left no cut


def test_graph_lifecycle():
    g = graph(2)
    with pytest.raises(gcut.MisuseError, match="no maxflow"):
        g.get_segment(0)                        # a RuntimeError, as before
    with pytest.raises(RuntimeError):
        g.get_segments()
    g.add_tedge(0, -3, 2)
    g.add_tedge(1, 1, -4)
    g.add_edge(0, 1, 1, 1)
    assert g.maxflow() == g.maxflow() == g.maxflow(reuse_trees=True) == -6.0
    g.reset()
    assert g.maxflow() == 0.0 and g.get_segments().size == 0
    g.close()
    for call in (lambda: g.add_nodes(1), g.maxflow, lambda: g.get_segment(0), g.get_segments,
                 lambda: g.add_grid_edges(np.arange(4).reshape(2, 2)), g.reset,
                 lambda: g.add_tedges([0], 1, 1), g.memory_used, lambda: g.errmsg):
        with pytest.raises(ValueError, match="graph is closed"):
            call()
    assert repr(g) == "<gcut.Graph closed>"
    g.close()


def test_mark_grid_nodes_checks_all_ids_first():
    g = graph(3)
    g.add_tedge(0, 1, 0)
    g.maxflow()
    with pytest.raises(gcut.RangeError, match="mark_grid_nodes"):
        g.mark_grid_nodes([0, 99])


# ---- Energy -----------------------------------------------------------------------

@pytest.mark.parametrize("bad", BIG)
def test_energy_scalar_ids_do_not_wrap(bad):
    e = gcut.Energy()
    e.add_vars(4)
    # add_hard1(2**32, 0) used to forbid x0 = 0
    for call in (lambda: e.add_hard1(bad, 0), lambda: e.add_term1(bad, 0, 5),
                 lambda: e.add_term2(0, bad, 0, 1, 1, 0), lambda: e.add_hard2(bad, 1, 0, 1),
                 lambda: e.add_term3(0, 1, bad, *range(8))):
        with pytest.raises(gcut.RangeError, match="variable"):
            call()
    with pytest.raises(gcut.RangeError, match="add_hard1: a"):
        e.add_hard1(0, bad)                    # a = 2**32 used to be a = 0
    assert e.minimize() == 0.0 and e.values().tolist() == [0, 0, 0, 0]
    with pytest.raises(gcut.RangeError):
        e.value(bad)


def test_energy_values_and_counts():
    e = gcut.Energy()
    with pytest.raises(gcut.GcutOverflowError, match="add_vars"):
        e.add_vars(2 ** 40)
    with pytest.raises(TypeError):
        e.add_vars(2.5)
    with pytest.raises(gcut.GcutOverflowError, match="var_hint"):
        gcut.Energy(2 ** 32 + 1)
    assert e.var_count == 0
    e.add_vars(3)
    for bad in (1j, "3", None, np.complex128(1)):
        with pytest.raises(TypeError, match="e0"):
            e.add_term1(0, bad, 0)
        with pytest.raises(TypeError, match="add_term2: e01"):
            e.add_term2(0, 1, 0, bad, 0, 0)
    with pytest.raises(TypeError, match="add_terms1: e0"):
        e.add_terms1([0, 1], [1j, 0], 0)
    with pytest.raises(ValueError, match="add_terms1: e1: shape \\(3,\\)"):
        e.add_terms1([0, 1], 0, [1, 2, 3])
    with pytest.raises(ValueError, match="add_terms2: table"):
        e.add_terms2([0, 1], [1, 2], np.zeros((2, 3)))
    with pytest.raises(ValueError, match="add_terms3: x \\(shape"):
        e.add_terms3([0, 1], [1], [2, 0, 1], np.zeros(8))
    for v in (np.nan, np.inf, -np.inf):
        with pytest.raises(gcut.InvalidArgument):
            e.add_term1(0, v, 0)
    with pytest.raises(gcut.GcutOverflowError):
        e.add_constant(1e308)
    # accepted: numpy scalars, big-endian / strided / Fortran arrays
    e.add_term1(np.int32(0), np.float32(0), np.float64(4))
    e.add_terms1(np.array([1, 2], ">i8")[::-1], np.array([3.0, 1.0], ">f8"), 0)
    e.add_terms2([0], [1], np.asfortranarray(np.array([[0, 2, 2, 0]], float)))
    assert e.minimize() == 1.0                 # x2 = 1 (0 vs 3), x1 = 0 (1 vs 0 + 2)
    assert e.values().tolist() == [0, 0, 1]


def test_energy_evaluate_checks_the_assignment():
    e = gcut.Energy()
    e.add_vars(4)
    e.add_term1(0, 0, 5)
    assert e.evaluate([1, 0, 0, 0]) == 5.0
    assert e.evaluate(np.array([True, False, False, False])) == 5.0
    assert e.evaluate(np.array([[1.0, 0], [0, 0]])) == 5.0
    # 256 used to become 0 (uint8 cast), 1.7 became 1, -1 became 255
    for bad in ([256, 0, 0, 0], [1.7, 0, 0, 0], [-1, 0, 0, 0], [2, 0, 0, 0],
                [np.nan, 0, 0, 0]):
        with pytest.raises(gcut.InvalidArgument, match="evaluate: x\\[0\\]"):
            e.evaluate(bad)
    with pytest.raises(gcut.InvalidArgument, match="has 2 values, the energy 4"):
        e.evaluate([0, 1])
    with pytest.raises(TypeError):
        e.evaluate(np.array([1, 0, 0, None]))


def test_energy_lifecycle():
    e = gcut.Energy()
    x = e.add_var()
    with pytest.raises(gcut.MisuseError):
        e.value(x)
    with pytest.raises(gcut.MisuseError):
        e.values()
    e.add_term1(x, 0, 5)
    assert e.minimize() == e.minimize() == e.minimize(reuse=True) == 0.0
    e.reset()
    with pytest.raises(RuntimeError):
        e.value(0)
    e.close()
    with pytest.raises(ValueError, match="energy is closed"):
        len(e)


# ---- MRF -----------------------------------------------------------------------------

def mrf():
    m = gcut.MRF(6, 3)
    m.set_data_costs(np.arange(18.0).reshape(6, 3) % 4)
    m.set_smooth("potts", 1.0)
    return m


def test_mrf_sizes_do_not_wrap():
    # MRF(2**32 + 2, 3) used to make a 2-site MRF (and get_labels a 16 GiB array)
    with pytest.raises(gcut.GcutOverflowError, match="n_sites"):
        gcut.MRF(2 ** 32 + 2, 3)
    with pytest.raises(gcut.RangeError, match="n_labels"):
        gcut.MRF(4, 2 ** 32 + 2)               # was 2 labels
    with pytest.raises(TypeError):
        gcut.MRF(4.5, 3)
    for n, L in ((0, 3), (4, 0), (-1, 3)):
        with pytest.raises(gcut.InvalidArgument):
            gcut.MRF(n, L)


def test_mrf_labels_checked():
    m = mrf()
    for bad, exc in [([0, 1, 2, 0, 1, 2 ** 32], gcut.RangeError),        # was label 0
                     ([0, 1, 2, 0, 1, 1.5], TypeError),                 # was 1
                     (np.ones(6, bool), TypeError),
                     (np.array(list("012012")), TypeError),
                     ([0, 1, 2, 0, 1, np.nan], TypeError),
                     ([0, 1, 2, 0, 1, 3], gcut.RangeError),
                     ([0, 1, 2], gcut.InvalidArgument)]:
        with pytest.raises(exc, match="set_labels"):
            m.set_labels(bad)
    m.set_labels(np.array([2, 1, 0, 2, 1, 0], ">i8")[::-1])
    assert m.get_labels().tolist() == [0, 1, 2, 0, 1, 2]
    m.set_labels(np.array([[0.0, 1, 2], [0, 1, 2]]))
    assert m.get_labels().tolist() == [0, 1, 2, 0, 1, 2]


def test_mrf_costs_shape_and_dtype():
    m = mrf()
    with pytest.raises(gcut.InvalidArgument, match="D has shape \\(3, 6\\)"):
        m.set_data_costs(np.zeros((3, 6)))     # same size, transposed: was accepted
    with pytest.raises(TypeError, match="set_data_costs: D"):
        m.set_data_costs(np.zeros((6, 3)) + 1j)
    with pytest.raises(gcut.InvalidArgument):
        m.set_data_costs(np.zeros(17))
    d = np.zeros((6, 3))
    d[0, 0] = np.inf
    with pytest.raises(gcut.InvalidArgument, match="not finite"):
        m.set_data_costs(d)
    with pytest.raises(gcut.InvalidArgument, match="V has shape \\(2, 2\\)"):
        m.set_smooth_table(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="add_neighbors: w"):
        m.add_neighbors([0, 1], [1, 2], [1, 2, 3])
    # accepted: flat, (sites..., labels), float32 Fortran / big-endian
    D = np.arange(18.0).reshape(6, 3) % 4
    ref = mrf()
    ref.set_grid((3, 2))
    e0 = ref.optimize()
    for DD in (D.ravel(), D.reshape(2, 3, 3), np.asfortranarray(D.astype(np.float32)),
               D.astype(">f4"), np.repeat(D, 2, axis=1)[:, ::2]):
        m = mrf()
        m.set_data_costs(DD)
        m.set_grid((3, 2))
        assert m.optimize() == e0


def test_mrf_grid_dims():
    m = mrf()
    with pytest.raises(gcut.InvalidArgument, match="dims must be"):
        m.set_grid((3, 2, 1, 5))               # the 4th value used to be ignored
    with pytest.raises(gcut.InvalidArgument, match="dims must be"):
        m.set_grid(())
    with pytest.raises(TypeError, match="dims entry"):
        m.set_grid((3.5, 2))                   # was 3
    with pytest.raises(gcut.RangeError, match="connectivity"):
        m.set_grid((3, 2), 2 ** 32 + 4)        # was 4
    with pytest.raises(gcut.GcutOverflowError):
        m.set_grid((2 ** 32 + 3, 2))
    with pytest.raises(gcut.InvalidArgument, match="do not match 6 sites"):
        m.set_grid((4, 2))
    with pytest.raises(gcut.RangeError):
        gcut.grid_offsets(2 ** 32 + 4)
    m.set_grid((3, 2), 4, np.ones((2, 6)))
    assert m.optimize() == mrf_energy_on_grid()


def mrf_energy_on_grid():
    m = mrf()
    m.set_grid((3, 2))
    return m.optimize()


def test_mrf_names_and_progress():
    m = mrf()
    m.set_grid((3, 2))
    for call, pat in [(lambda: m.optimize("expanson"), "'expanson'.*'expansion'"),
                      (lambda: m.set_smooth("pots", 1.0), "'pots'.*'potts'"),
                      (lambda: m.optimize(fallback="truncat"), "'truncat'"),
                      (lambda: m.stat("cycle"), "'cycle'.*'cycles'")]:
        with pytest.raises(KeyError, match=pat):         # gcut.errors.UnknownName
            call()
    with pytest.raises(TypeError, match="progress must be callable"):
        m.optimize(progress=5)                 # was reported as Cancelled
    with pytest.raises(gcut.Cancelled, match="raised KeyError") as ei:
        m.optimize(progress=lambda c, l, e: {}["x"])
    assert isinstance(ei.value.__cause__, KeyError)
    with pytest.raises(TypeError):
        m.optimize(max_cycles="x")
    assert m.optimize() == m.optimize() == mrf_energy_on_grid()
    m.close()
    with pytest.raises(ValueError, match="MRF is closed"):
        m.get_labels()


# ---- Spec -----------------------------------------------------------------------------

needs_spec = pytest.mark.skipif(not gcut._ffi.has("gcut_spec_parse") or not os.path.exists(RESTORE),
                                reason="no spec API or energies/restore-potts.gce")


@needs_spec
def test_spec_names_and_sources():
    with pytest.raises(TypeError, match="source must be"):
        gcut.Spec(5)                           # bytes(5): five NUL bytes were parsed
    with pytest.raises(TypeError, match="source must be"):
        gcut.Spec(None)
    s = gcut.Spec(RESTORE)
    img = (np.arange(48).reshape(6, 8) * 5 % 256).astype(np.uint8)
    with pytest.raises(TypeError, match="bind: name must be a str"):
        s.bind(5, img)
    with pytest.raises(ValueError, match="NUL"):
        s.set_param("levels\0junk", 4)         # C used to read "levels" and set it
    assert s.get_param("levels") == 64
    with pytest.raises(gcut.InvalidArgument, match="unknown parameter 'x'.*levels"):
        s.get_param("x")
    with pytest.raises(TypeError, match="set_param\\(levels\\): value"):
        s.set_param("levels", 1j)
    with pytest.raises(KeyError, match="'cycle'"):
        s.set_run_option("cycle", 1)
    with pytest.raises(gcut.ParseError):
        gcut.Spec("labels 0 .. 1\0garbage")
    # a missing file is reported as one, not parsed as spec text ("unknown statement" at 1:1)
    for missing in ("no/such/dir/stereo.gce", "missing.gce", "/no/such/file",
                    pathlib.Path("no_such.gce")):
        with pytest.raises(FileNotFoundError, match="no such file"):
            gcut.Spec(missing)
    assert gcut.Spec(pathlib.Path(RESTORE)).get_param("levels") == 64
    with pytest.raises(gcut.ParseError, match="1:1"):     # one-line text is still text
        gcut.Spec("frobnicate 3")


@needs_spec
def test_spec_arrays():
    s = gcut.Spec(RESTORE)
    s.set_param("levels", 4)
    img = (np.arange(48).reshape(6, 8) * 5 % 256).astype(np.uint8)
    for bad in (img + 1j, img.astype(object), np.array("abc")):
        with pytest.raises(gcut.InvalidArgument, match="samples must be real"):
            s.bind("image", bad)               # complex used to lose its imaginary part
    for bad in (np.full((6, 8), np.nan), np.zeros((0, 8))):
        with pytest.raises(gcut.InvalidArgument):
            s.bind("image", bad)
    # a height beyond gcut_index would wrap in the C struct (checked before the copy)
    with pytest.raises(gcut.GcutOverflowError, match="dimension h"):
        s.bind("image", np.broadcast_to(np.zeros((1, 1), np.uint8), (2 ** 32 + 1, 1)))
    ref = s.run(inputs={"image": img})["image"]
    for layout in (np.asfortranarray(img), img.astype(">f8"), img[::-1][::-1]):
        assert (s.run(inputs={"image": layout})["image"] == ref).all()
    lab = s.get_labels()
    for bad in (lab + 0j, lab.astype(bool), lab.astype(np.int64) + 2 ** 32, lab + 0.5):
        with pytest.raises(ValueError, match="set_labels"):
            s.set_labels(bad)
    with pytest.raises(TypeError, match="progress must be callable"):
        s.run(progress=5)
    with pytest.raises(gcut.Cancelled, match="ZeroDivisionError"):
        s.run(progress=lambda c, l, e: 1 / 0)
    s.close()
    with pytest.raises(ValueError, match="spec is closed"):
        s.run()


# ---- compat.gco / compat.maxflow --------------------------------------------------------

def grid_args(dtype=np.int32):
    rng = np.random.default_rng(0)
    U = rng.integers(0, 10, (4, 5, 3)).astype(dtype)
    return U, (1 - np.eye(3)).astype(dtype), np.ones((3, 5), dtype), np.ones((4, 4), dtype)


def test_gco_costs_that_do_not_fit_int32_raise():
    U, P, cv, ch = grid_args(np.float64)
    ref = gco.cut_grid_graph(U, P, cv, ch)
    # float costs are scaled by 100000 then cast to int32: 8e6 used to wrap
    # silently, NaN / inf became INT_MIN; all gave some labeling
    for bad in (8e6, np.nan, np.inf):
        u = U.copy()
        u[0, 0, 0] = bad
        with pytest.raises(gcut.GcutOverflowError, match="unary_cost"):
            gco.cut_grid_graph(u, P, cv, ch)
    with pytest.raises(gcut.GcutOverflowError, match="unary_cost"):
        gco.cut_grid_graph(U.astype(np.int64) * 2 ** 33, P.astype(np.int64), cv.astype(np.int64),
                           ch.astype(np.int64))
    with pytest.raises(gco.ShapeMismatchError, match="unary_cost"):
        gco.cut_grid_graph(U[0], P, cv, ch)
    assert (gco.cut_grid_graph(U, P, cv, ch) == ref).all()


def test_gco_general_graph_edge_cases():
    E = np.array([[0, 1], [1, 2], [2, 3]])
    U = np.array([[0, 5], [5, 0], [0, 5], [5, 0]], float)
    assert gco.cut_general_graph(E, np.ones(3), U).tolist() == [0, 1, 0, 1]
    # no edges with float costs used to fail in numpy (max of an empty array)
    assert gco.cut_general_graph(np.zeros((0, 2), int), np.zeros(0), U).tolist() == [0, 1, 0, 1]
    for dwf in (0, np.nan, -1):
        with pytest.raises(ValueError, match="down_weight_factor"):
            gco.cut_general_graph(E, np.ones(3), U, down_weight_factor=dwf)
    with pytest.raises(TypeError, match="set_labels"):
        gco.cut_general_graph(E, np.ones(3), U, init_labels=[0, 1, 0.5, 1])
    with pytest.raises(gco.ShapeMismatchError, match="edges"):
        gco.cut_general_graph(np.array([0, 1]), np.ones(1), U)


def test_gco_sizecheck_survives_python_O():
    code = ("import numpy as np\nfrom gcut.compat import gco\n"
            "U = np.zeros((4, 5, 3), np.int32); P = (1 - np.eye(3)).astype(np.int32)\n"
            "try:\n    gco.cut_grid_graph(U, P, np.ones((2, 5), np.int32), np.ones((4, 4), np.int32))\n"
            "except AssertionError as e:\n    print('AssertionError', e)\n")
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p)
    r = subprocess.run([sys.executable, "-O", "-c", code], env=env, capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert "different sizes of edges 15 and weights 10" in r.stdout


def test_maxflow_int_graph_infinite_capacities():
    # add_edge(inf) used to fail in int(inf) while add_edges(inf) worked
    g = maxflow.Graph[int]()
    g.add_nodes(2)
    g.add_edge(0, 1, np.inf, 0)
    g.add_tedge(0, np.inf, 0)
    g.add_tedge(1, 0, 7.9)
    assert g.maxflow() == 7
    with pytest.raises(gcut.InvalidArgument):
        g.add_edge(0, 1, np.nan, 0)
    with pytest.raises(TypeError, match="capacity"):
        g.add_edge(0, 1, "3", 0)


def test_fastmin_labels_checked():
    u = np.random.default_rng(0).random((4, 5, 3))
    b = 1 - np.eye(3)
    with pytest.raises(TypeError, match="numpy array"):
        maxflow.fastmin.aexpansion_grid(u, b, labels=[[0] * 5] * 4)
    lab = np.zeros((4, 5), np.int64)
    lab[0, 0] = 2 ** 32 + 1                   # used to wrap to label 1
    with pytest.raises(gcut.RangeError):
        maxflow.fastmin.aexpansion_grid(u, b, labels=lab)
    with pytest.raises(ValueError):
        maxflow.fastmin.aexpansion_grid(u, b, labels=np.zeros((5, 4), int))
    out = maxflow.fastmin.abswap_grid(u, b)
    assert out.shape == (4, 5) and out.min() >= 0 and out.max() <= 2


def test_segments_refused_after_an_infinite_path_until_a_solve_succeeds():
    # after GCUT_EINFINITE the search trees are half-built: no cut to report
    g = gcut.Graph()
    g.add_nodes(3)
    g.add_tedge(0, float("inf"), 0)
    g.add_tedge(2, 0, float("inf"))
    g.add_edge(0, 1, float("inf"), 0)
    e = g.add_edge(1, 2, 7, float("inf"))
    assert g.maxflow() == 7
    assert g.get_segment(1) == 0
    g.set_edge_capacity(e, float("inf"), 0)
    with pytest.raises(gcut.errors.InfiniteFlowError):
        g.maxflow(reuse_trees=True)
    with pytest.raises(gcut.errors.MisuseError, match="infinite path"):
        g.get_segment(1)
    with pytest.raises(gcut.errors.MisuseError, match="infinite path"):
        g.get_segments()
    g.set_edge_capacity(e, 4, float("inf"))
    assert g.maxflow(reuse_trees=True) == 4
    assert list(g.get_segments()) == [0, 0, 1]
    # a FIRST solve that fails names that failure too (it said 'no maxflow has run')
    h = gcut.Graph()
    h.add_nodes(2)
    h.add_tedge(0, float("inf"), 0)
    h.add_tedge(1, 0, float("inf"))
    h.add_edge(0, 1, float("inf"), 0)
    with pytest.raises(gcut.errors.InfiniteFlowError):
        h.maxflow()
    with pytest.raises(gcut.errors.MisuseError, match="infinite path"):
        h.get_segment(0)


# ---- from an adversarial review of the binding (each crashed or misled before) ----------
_ENERGIES = os.path.join(ROOT, "energies")


def _small_mrf(n=100, L=4, seed=0):
    rng = np.random.default_rng(seed)
    m = gcut.MRF(n, L)
    m.set_data_costs(rng.random((n, L)) * 10)
    m.set_smooth("potts", 2.0)
    side = int(round(n ** 0.5))
    m.set_grid((side, side))
    return m


@pytest.mark.parametrize("make", [lambda: gcut.Graph(), lambda: gcut.Energy(), lambda: _small_mrf()])
def test_handles_cannot_be_copied_or_pickled(make):
    """copy.copy shared the C handle: the second free crashed (double free)."""
    obj = make()
    with pytest.raises(TypeError, match="cannot be copied"):
        copy.copy(obj)
    with pytest.raises(TypeError, match="cannot be copied"):
        copy.deepcopy(obj)
    with pytest.raises(TypeError, match="cannot be pickled"):
        pickle.dumps(obj)


_CLOSE_IN_CALLBACK = r"""
import sys, numpy as np, gcut
rng = np.random.default_rng(0)
if sys.argv[1] == "mrf":
    m = gcut.MRF(400, 5); m.set_data_costs(rng.random((400, 5)) * 10)
    m.set_smooth("potts", 2.0); m.set_grid((20, 20))
    try:
        m.optimize(progress=lambda c, l, e: m.close())
    except gcut.Cancelled as ex:
        assert isinstance(ex.__cause__, gcut.MisuseError), ex
    m.optimize()                               # the MRF is still whole
else:
    s = gcut.Spec(sys.argv[2]); s.set_param("levels", 8)
    img = (np.arange(48 * 64).reshape(48, 64) * 7 % 256).astype(np.uint8)
    try:
        s.run(inputs={"image": img}, progress=lambda c, l, e: s.close())
    except gcut.Cancelled as ex:
        assert isinstance(ex.__cause__, gcut.MisuseError), ex
    s.run()
print("ok")
"""


@pytest.mark.parametrize("what", ["mrf", "spec"])
def test_close_from_progress_callback_is_refused(what):
    """close() inside the callback freed the object under the running optimizer
    (segfault); it is a MisuseError and the object stays usable.  In a child
    process, so a regression crashes the child, not the test run."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    r = subprocess.run([sys.executable, "-c", _CLOSE_IN_CALLBACK, what,
                         os.path.join(_ENERGIES, "restore-potts.gce")],
                        capture_output=True, text=True, timeout=120, env=env)
    assert r.returncode == 0 and r.stdout.strip() == "ok", (r.returncode, r.stderr[-2000:])


def test_set_progress_refused_in_callback_keeps_the_old_callback_alive():
    """set_progress() from inside the callback is refused by the library, but the
    binding had already dropped its reference: the next optimize called freed
    memory.  Now the old callback stays set (and referenced)."""
    m = _small_mrf()
    calls = []

    def cb(c, l, e):
        calls.append(e)
        m.set_progress(None)      # refused: MisuseError, the run is cancelled

    m.set_progress(cb)
    with pytest.raises(gcut.Cancelled):
        m.optimize()
    n = len(calls)
    with pytest.raises(gcut.Cancelled):
        m.optimize()              # the same callback, still alive, runs again
    assert len(calls) == n + 1


@pytest.mark.parametrize("exc", [KeyboardInterrupt, SystemExit])
def test_interrupt_in_callback_propagates(exc):
    """Ctrl-C (or sys.exit) in a progress callback came out as gcut.Cancelled."""
    m = _small_mrf()

    def cb(c, l, e):
        raise exc()

    with pytest.raises(exc):
        m.optimize(progress=cb)
    s = gcut.Spec(os.path.join(_ENERGIES, "restore-potts.gce"))
    s.set_param("levels", 8)
    img = (np.arange(24 * 32).reshape(24, 32) * 7 % 256).astype(np.uint8)
    with pytest.raises(exc):
        s.run(inputs={"image": img}, progress=cb)


def test_one_off_progress_restores_the_persistent_callback():
    """optimize(progress=f) ended with set_progress(None), dropping a callback set
    with set_progress() for every later run."""
    m = _small_mrf()
    log = []
    m.set_progress(lambda c, l, e: log.append(e) and False)
    m.optimize()
    n1 = len(log)
    m.set_labels(np.zeros(100, int))
    m.optimize(progress=lambda c, l, e: False)
    assert len(log) == n1                      # the one-off replaced it for that run
    m.set_labels(np.zeros(100, int))
    m.optimize()
    assert len(log) > n1


def test_spec_inputs_of_a_new_size():
    """run(inputs=...) with two inputs of another size than the last run's failed
    ('image' checked against the old 'seeds'); Spec.unbind exists."""
    def data(h, w):
        img = np.repeat((np.arange(h * w).reshape(h, w) * 37 % 256).astype(np.uint8)[..., None], 3, -1)
        seeds = np.full((h, w), 128, np.uint8)
        seeds[0, 0] = 0
        seeds[-1, -1] = 255
        return {"image": img, "seeds": seeds}
    s = gcut.Spec(os.path.join(_ENERGIES, "segment.gce"))
    assert s.run(inputs=data(6, 8))["mask"].shape == (6, 8)
    assert s.run(inputs=data(10, 12))["mask"].shape == (10, 12)
    s.unbind()
    with pytest.raises(gcut.MisuseError):
        s.run()
    with pytest.raises(gcut.InvalidArgument, match="unknown input"):
        s.unbind("nope")


def test_seeds_volume_of_width_one():
    """In a 3-D spec a (d, h, 1) seeds array is a volume (it was read as an
    (h, w, 1) image and refused against the volume)."""
    rng = np.random.default_rng(1)
    vol = rng.integers(0, 255, size=(4, 5, 1)).astype(np.uint8)
    seeds = np.full((4, 5, 1), 128, np.uint8)
    seeds[0, 0, 0] = 0
    seeds[-1, -1, 0] = 255
    s = gcut.Spec(os.path.join(_ENERGIES, "segment3d.gce"))
    names = [i["name"] for i in s.inputs]
    vname = [i["name"] for i in s.inputs if i["kind"] == "volume"][0]
    sname = [i["name"] for i in s.inputs if i["kind"] == "seeds"][0]
    out = s.run(inputs={vname: vol, sname: seeds})
    assert out["label"].shape == (4, 5, 1), (names, out["label"].shape)


def test_set_grid_weights_shape_is_checked():
    """A transposed (n_sites, n_offsets) weights array was silently misread."""
    m = gcut.MRF(6, 2)
    m.set_data_costs(np.zeros((6, 2)))
    m.set_smooth("potts", 1.0)
    w = np.ones((2, 6))
    m.set_grid((3, 2), 4, w)                  # (n_offsets, n_sites): fine
    m.set_grid((3, 2), 4, w.ravel())          # flat: fine
    with pytest.raises(ValueError, match="expected \\(n_offsets, n_sites\\) = \\(2, 6\\)"):
        m.set_grid((3, 2), 4, w.T)
    with pytest.raises(ValueError):
        m.set_grid((3, 2), 4, np.ones((3, 4)))


def test_energy_value_of_a_variable_added_after_minimize():
    """value(x) for a variable added after minimize() said 'x not in [0, n)' with
    x < n; it is a MisuseError, as values() says."""
    e = gcut.Energy()
    for _ in range(3):
        e.add_var()
    e.add_term1(0, 0, 1)
    e.minimize()
    e.add_var()
    with pytest.raises(gcut.MisuseError, match="added after the last minimize"):
        e.value(3)
    with pytest.raises(gcut.RangeError):
        e.value(7)
