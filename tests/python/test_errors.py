"""Bad input gives gcut exceptions carrying the library's message, never a crash;
the object stays usable afterwards."""
import math

import numpy as np
import pytest

import gcut
from gcut import errors


def test_status_mapping_and_hierarchy():
    assert issubclass(gcut.RangeError, IndexError)
    assert issubclass(gcut.NotRegularError, ValueError)
    assert issubclass(gcut.OutOfMemory, MemoryError)
    assert issubclass(gcut.GcutIOError, OSError)
    for code, cls in [(1, gcut.OutOfMemory), (2, gcut.InvalidArgument), (3, gcut.RangeError),
                      (4, gcut.NotRegularError), (5, gcut.GcutOverflowError),
                      (6, gcut.MisuseError), (7, gcut.ParseError), (8, gcut.GcutIOError),
                      (9, gcut.LimitError), (10, gcut.Cancelled), (11, gcut.UnsupportedError),
                      (12, gcut.InfiniteFlowError)]:
        exc = errors.error_for_status(code, "msg %d" % code)
        assert type(exc) is cls and exc.status == code and str(exc) == "msg %d" % code
        assert isinstance(exc, gcut.GcutError)
        # the library has a static text for every code
        assert gcut.strerror(code) and "unknown" not in gcut.strerror(code).lower()


def test_graph_bad_ids_and_values():
    g = gcut.Graph()
    g.add_nodes(3)
    with pytest.raises(gcut.RangeError) as ei:
        g.add_edge(0, 7, 1.0, 1.0)
    assert "7" in str(ei.value)
    with pytest.raises(gcut.RangeError):
        g.add_edge(-1, 1, 1.0, 1.0)
    with pytest.raises(gcut.InvalidArgument) as ei:
        g.add_edge(0, 1, float("nan"), 1.0)
    assert str(ei.value)
    with pytest.raises(gcut.InvalidArgument):
        g.add_edge(0, 1, -1.0, 0.0)
    # bulk: all checked before any is added
    with pytest.raises(gcut.RangeError):
        g.add_edges([0, 1, 2], [1, 2, 3], [1, 1, 1], [0, 0, 0])
    with pytest.raises(gcut.InvalidArgument):
        g.add_edges([0, 1], [1, 2], [1, np.nan], [0, 0])
    assert g.get_edge_count() == 0
    with pytest.raises(gcut.RangeError):
        g.add_tedge(3, 1, 0)
    with pytest.raises(gcut.RangeError):
        g.add_tedges(np.array([0, 5]), 1.0, 0.0)
    with pytest.raises(gcut.InvalidArgument):
        g.add_tedge(0, math.nan, 0)
    with pytest.raises(TypeError):
        g.add_edges(np.array([0.5]), np.array([1]), 1.0, 1.0)
    # still usable
    g.add_tedge(0, 4, 0)
    g.add_tedge(2, 0, 4)
    g.add_edges([0, 1], [1, 2], [2, 3], [0, 0])
    assert g.maxflow() == 2.0
    with pytest.raises(gcut.RangeError):
        g.get_segment(9)
    with pytest.raises(gcut.RangeError):
        g.get_grid_segments(np.array([0, 3]))


def test_infinite_flow():
    g = gcut.Graph()
    g.add_nodes(2)
    g.add_tedge(0, gcut.INF, 0)
    g.add_tedge(1, 0, gcut.INF)
    g.add_edge(0, 1, gcut.INF, 0)
    with pytest.raises(gcut.InfiniteFlowError):
        g.maxflow()
    h = gcut.Graph()
    h.add_nodes(1)
    h.add_tedge(0, gcut.INF, gcut.INF)
    with pytest.raises(gcut.InfiniteFlowError):
        h.maxflow()


def test_energy_not_regular_message_and_recovery():
    e = gcut.Energy()
    v = e.add_vars(8)
    e.add_term2(v[3], v[7], 0, 0, 0, 2.5)     # E00+E11 - (E01+E10) = 2.5
    with pytest.raises(gcut.NotRegularError) as ei:
        e.minimize()
    msg = str(ei.value)
    assert "x3" in msg and "x7" in msg and "2.5" in msg, msg
    assert ei.value.status == errors.ENOTREGULAR
    assert not e.is_regular()
    # adding a term that makes the sum regular makes it solvable: same object
    e.add_term2(v[3], v[7], 0, 2, 2, 0)
    assert e.is_regular()
    val = e.minimize()
    assert val == pytest.approx(0.0)


def test_energy_bad_args():
    e = gcut.Energy()
    e.add_vars(3)
    with pytest.raises(gcut.RangeError):
        e.add_term1(3, 0, 1)
    with pytest.raises(gcut.RangeError):
        e.add_term2(0, -2, 0, 0, 0, 0)
    with pytest.raises(gcut.GcutError):
        e.add_term2(1, 1, 0, 1, 1, 0)      # x == y
    with pytest.raises(gcut.GcutError):
        e.add_term3(0, 1, 1, *range(8))    # not distinct
    with pytest.raises(gcut.InvalidArgument):
        e.add_term1(0, float("nan"), 1)
    with pytest.raises(gcut.RangeError):
        e.add_terms2([0, 1], [1, 5], np.zeros((2, 4)))
    with pytest.raises(gcut.GcutError):
        e.add_terms3([0], [1], [9], np.zeros((1, 8)))
    with pytest.raises(gcut.GcutError):
        e.add_terms1([0, 1], [0, np.nan], [1, 1])
    with pytest.raises(RuntimeError):
        e.value(0)                          # not minimised yet
    e.add_term1(0, 0, 1)
    assert e.minimize() == 0.0
    with pytest.raises(gcut.RangeError):
        e.value(3)


def test_mrf_bad_args():
    with pytest.raises(gcut.GcutError):
        gcut.MRF(-1, 3)
    m = gcut.MRF(4, 3)
    with pytest.raises(gcut.InvalidArgument):
        m.set_data_costs(np.zeros(5))                 # wrong length
    with pytest.raises(gcut.InvalidArgument):
        m.set_data_costs(np.full((4, 3), np.nan))
    with pytest.raises(gcut.RangeError):
        m.add_neighbors([0, 1], [1, 4])
    with pytest.raises(gcut.InvalidArgument):
        m.add_neighbors([0], [1], [-1.0])
    with pytest.raises(gcut.GcutError):
        m.set_labels([0, 1, 2, 3])                    # label 3 out of range
    m.set_data_costs(np.arange(12.0).reshape(4, 3))
    m.set_smooth_table(np.array([[0, 1, 5], [1, 0, 1], [5, 1, 0]], float))   # not a metric
    m.add_neighbors([0, 1, 2], [1, 2, 3])
    with pytest.raises(gcut.NotRegularError) as ei:
        m.optimize("expansion")
    assert str(ei.value)
    # swap needs only a semimetric: fine
    m.optimize("swap")
    assert m.get_labels().shape == (4,)


def test_closed_handles():
    g = gcut.Graph()
    g.close()
    with pytest.raises(ValueError):
        g.add_nodes(1)
    g.close()     # twice is fine
    with gcut.Energy() as e:
        e.add_var()
    with pytest.raises(ValueError):
        e.add_var()
