"""Loading libgcut.so and declaring its C ABI for ctypes (internal).

Search order: a copy shipped inside the package (gcut/_lib/, put there by
`make`), then the file named by $GCUT_LIBRARY, then build/lib/ of a source tree
that holds this package (frontends/python/gcut -> ../../../build/lib), then the
system's loader (ctypes.util.find_library("gcut")).  The first library that loads
and has a compatible version and index width wins.
"""

import ctypes
import ctypes.util
import os

import numpy as np

from .errors import LibraryNotFound, UnsupportedError, error_for_status

_HERE = os.path.dirname(os.path.abspath(__file__))
_NAMES = ("libgcut.so", "libgcut.so.0", "libgcut.dylib", "gcut.dll")
SUPPORTED_MAJOR = 0


def _candidates():
    out = []
    for n in _NAMES:
        out.append(("package", os.path.join(_HERE, "_lib", n)))
    env = os.environ.get("GCUT_LIBRARY")
    if env:
        out.append(("GCUT_LIBRARY", env))
    tree = os.path.normpath(os.path.join(_HERE, "..", "..", "..", "build", "lib"))
    for n in _NAMES:
        out.append(("build/lib", os.path.join(tree, n)))
    sysname = ctypes.util.find_library("gcut")
    if sysname:
        out.append(("system", sysname))
    return out


def _load():
    tried = []
    for origin, path in _candidates():
        if origin != "system" and not os.path.exists(path):
            continue
        try:
            lib = ctypes.CDLL(path)
        except OSError as exc:
            tried.append("%s (%s): %s" % (path, origin, exc))
            continue
        try:
            lib.gcut_version_number.restype = ctypes.c_uint
            lib.gcut_version_number.argtypes = []
            lib.gcut_index_bits.restype = ctypes.c_int
            lib.gcut_index_bits.argtypes = []
            ver = lib.gcut_version_number()
            bits = lib.gcut_index_bits()
        except AttributeError as exc:
            tried.append("%s (%s): not libgcut (%s)" % (path, origin, exc))
            continue
        if ver // 10000 != SUPPORTED_MAJOR or bits not in (32, 64):
            tried.append("%s (%s): version %d / index bits %d not supported"
                         % (path, origin, ver, bits))
            continue
        return lib, path, origin, ver, bits
    raise LibraryNotFound(
        "libgcut shared library not found; build it with `make` (build/lib/libgcut.so) "
        "or set GCUT_LIBRARY=/path/to/libgcut.so" + ("; tried: " + "; ".join(tried) if tried else ""))


lib, library_path, library_origin, _version, index_bits = _load()

c_index = ctypes.c_int if index_bits == 32 else ctypes.c_long
index_dtype = np.dtype(np.intc) if index_bits == 32 else np.dtype(np.int64)
INDEX_MAX = 2 ** (index_bits - 1) - 1

P = ctypes.c_void_p         # every array argument: pass arr.ctypes.data
PP = ctypes.POINTER(ctypes.c_void_p)
d = ctypes.c_double
dp = ctypes.POINTER(ctypes.c_double)
ip = ctypes.POINTER(ctypes.c_int)
xp = ctypes.POINTER(c_index)
sz = ctypes.c_size_t
st = ctypes.c_int            # gcut_status
I = ctypes.c_int
cs = ctypes.c_char_p

PROGRESS_FN = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_int, ctypes.c_int,
                               ctypes.c_double)

# name: (restype, argtypes).  A symbol missing from the loaded library is left
# undeclared; calling it raises UnsupportedError (see `fn`).
_DECLS = {
    "gcut_strerror": (cs, [st]),
    "gcut_version_string": (cs, []),
    # graph
    "gcut_graph_create": (st, [PP, c_index, c_index, P]),
    "gcut_graph_free": (None, [P]),
    "gcut_graph_errmsg": (cs, [P]),
    "gcut_graph_set_option": (st, [P, I, d]),
    "gcut_graph_get_option": (st, [P, I, dp]),
    "gcut_graph_add_nodes": (st, [P, c_index, xp]),
    "gcut_graph_node_count": (c_index, [P]),
    "gcut_graph_edge_count": (c_index, [P]),
    "gcut_graph_add_edge": (st, [P, c_index, c_index, d, d, xp]),
    "gcut_graph_add_edges": (st, [P, sz, P, P, P, P]),
    "gcut_graph_add_grid_edges": (st, [P, c_index, I, P, I, P, P, P, I]),
    "gcut_graph_reserve": (st, [P, c_index, c_index]),
    "gcut_graph_add_tweights": (st, [P, c_index, d, d]),
    "gcut_graph_add_tweights_bulk": (st, [P, sz, P, P, P]),
    "gcut_graph_set_edge_capacity": (st, [P, c_index, d, d]),
    "gcut_graph_mark_node": (st, [P, c_index]),
    "gcut_graph_maxflow": (st, [P, I, dp]),
    "gcut_graph_segment": (I, [P, c_index]),
    "gcut_graph_get_segments": (st, [P, P, sz]),
    "gcut_graph_edge_flow": (st, [P, c_index, dp, dp, dp]),
    "gcut_graph_get_edge_flows": (st, [P, c_index, sz, P]),
    "gcut_graph_flow": (d, [P]),
    "gcut_graph_memory_used": (sz, [P]),
    "gcut_graph_estimate_bytes": (st, [d, d, dp]),
    "gcut_graph_reset": (None, [P]),
    "gcut_dimacs_parse": (st, [PP, cs, sz, cs, P, P, sz]),
    "gcut_dimacs_read_file": (st, [PP, cs, P, P, sz]),
    # energy
    "gcut_energy_create": (st, [PP, c_index, c_index, P]),
    "gcut_energy_free": (None, [P]),
    "gcut_energy_errmsg": (cs, [P]),
    "gcut_energy_add_vars": (st, [P, c_index, xp]),
    "gcut_energy_var_count": (c_index, [P]),
    "gcut_energy_add_constant": (st, [P, d]),
    "gcut_energy_add_term1": (st, [P, c_index, d, d]),
    "gcut_energy_add_term2": (st, [P, c_index, c_index, P]),
    "gcut_energy_add_term3": (st, [P, c_index, c_index, c_index, P]),
    "gcut_energy_set_option": (st, [P, I, d]),
    "gcut_energy_get_option": (st, [P, I, dp]),
    "gcut_energy_reset": (None, [P]),
    "gcut_energy_add_terms1": (st, [P, sz, P, P]),
    "gcut_energy_add_terms2": (st, [P, sz, P, P, P]),
    "gcut_energy_add_terms3": (st, [P, sz, P, P, P, P]),
    "gcut_energy_add_hard1": (st, [P, c_index, I]),
    "gcut_energy_add_hard2": (st, [P, c_index, c_index, I, I]),
    "gcut_energy_check_excess": (st, [P, dp, xp, xp]),
    "gcut_energy_check": (st, [P]),
    "gcut_energy_minimize": (st, [P, I, dp]),
    "gcut_energy_value": (I, [P, c_index]),
    "gcut_energy_get_values": (st, [P, P, sz]),
    "gcut_energy_evaluate": (st, [P, P, sz, dp]),
    "gcut_energy_graph_size": (st, [P, xp, xp]),
    # multi-label
    "gcut_mrf_create": (st, [PP, c_index, I, P]),
    "gcut_mrf_free": (None, [P]),
    "gcut_mrf_errmsg": (cs, [P]),
    "gcut_mrf_set_option": (st, [P, I, d]),
    "gcut_mrf_set_data_costs": (st, [P, P, sz]),
    "gcut_mrf_set_data_costs_f": (st, [P, P, sz]),
    "gcut_mrf_set_smooth": (st, [P, I, d, d]),
    "gcut_mrf_set_smooth_table": (st, [P, I, P, sz]),
    "gcut_mrf_add_neighbors": (st, [P, sz, P, P, P]),
    "gcut_mrf_set_grid": (st, [P, P, I, P, sz]),
    "gcut_grid_offsets": (I, [I, P]),
    "gcut_mrf_set_labels": (st, [P, P, sz]),
    "gcut_mrf_get_labels": (st, [P, P, sz]),
    "gcut_mrf_set_progress": (st, [P, PROGRESS_FN, P]),
    "gcut_mrf_optimize": (st, [P, I, dp]),
    "gcut_mrf_energy": (st, [P, dp]),
    "gcut_mrf_stat": (st, [P, I, dp]),
    "gcut_roy_solve": (st, [P, I, P, sz, d, P, sz, P, sz, dp, P, sz]),
}

for _name, (_res, _args) in _DECLS.items():
    _f = getattr(lib, _name, None)
    if _f is not None:
        _f.restype = _res
        _f.argtypes = _args


def has(name):
    """True if the loaded libgcut exports `name`."""
    return getattr(lib, name, None) is not None


def fn(name):
    """The ctypes function `name`, or UnsupportedError if the library lacks it."""
    f = getattr(lib, name, None)
    if f is None:
        raise UnsupportedError("%s is not exported by %s (a libgcut built before this "
                               "API existed?)" % (name, library_path))
    return f


def strerror(status):
    try:
        return fn("gcut_strerror")(status).decode("utf-8", "replace")
    except UnsupportedError:
        return "gcut status %d" % status


def raise_for(status, errmsg_fn=None, handle=None, prefix=""):
    """Raise the exception for a non-zero status, with the handle's message."""
    if status == 0:
        return
    msg = ""
    if errmsg_fn is not None and handle:
        raw = errmsg_fn(handle)
        if raw:
            msg = raw.decode("utf-8", "replace")
    if not msg:
        msg = strerror(status)
    # the library's messages usually start with the call's name already
    # ("add_edge(0, 1): capacity -2 ..."): no second copy of it in front
    name = prefix.split("(")[0].split(":")[0].strip()
    if name and msg.startswith(name):
        prefix = ""
    raise error_for_status(status, prefix + msg)


def version_string():
    try:
        return fn("gcut_version_string")().decode()
    except UnsupportedError:
        v = _version
        return "%d.%d.%d" % (v // 10000, v // 100 % 100, v % 100)


# ---- numpy helpers ------------------------------------------------------------

INT_MIN, INT_MAX = -2 ** 31, 2 ** 31 - 1      # C int (label counts, codes, flags)
_INDEX_MIN = -INDEX_MAX - 1


def _int_value(v, what, noun):
    """v as a Python int: ints and integer numpy scalars, integral floats (1.0);
    TypeError for bool, non-integral or non-finite floats, strings, None..."""
    t = type(v)
    if t is int:
        return v
    if isinstance(v, np.integer):
        return int(v)
    if t is bool or isinstance(v, (np.bool_, str, bytes)):
        raise TypeError("%s: %s must be an integer, not %s" % (what, noun, t.__name__))
    if isinstance(v, np.ndarray) and v.ndim == 0:
        return _int_value(v[()], what, noun)
    if isinstance(v, (float, np.floating)):
        f = float(v)
        if f != f or f in (float("inf"), float("-inf")) or f != int(f):
            raise TypeError("%s: %s must be an integer, got %r" % (what, noun, v))
        return int(f)
    try:
        return int(v.__index__())
    except (AttributeError, TypeError):
        raise TypeError("%s: %s must be an integer, not %s" % (what, noun, t.__name__))


def index_arg(v, what, noun="id"):
    """A scalar id (node, edge, variable, site) for a gcut_index parameter:
    checked, so that 2**32 + 1 is an error instead of wrapping to id 1."""
    if type(v) is int and _INDEX_MIN <= v <= INDEX_MAX:     # the common case, fast
        return v
    v = _int_value(v, what, noun)
    if v < -INDEX_MAX - 1 or v > INDEX_MAX:
        from .errors import RangeError
        raise RangeError("%s: %s %d does not fit the %d-bit gcut_index"
                         % (what, noun, v, index_bits))
    return v


def count_arg(v, what, noun="count"):
    """A count (nodes, variables, sites, a size hint) for a gcut_index parameter:
    above the index range is GcutOverflowError (before any allocation);
    negative counts are left to the library (GCUT_EINVAL)."""
    v = _int_value(v, what, noun)
    if v > INDEX_MAX or v < -INDEX_MAX - 1:
        from .errors import GcutOverflowError
        raise GcutOverflowError("%s: %s %d exceeds the index range (%d-bit ids; make INDEX64=1 "
                                "builds 64-bit ids)" % (what, noun, v, index_bits))
    return v


def int_arg(v, what, noun="value"):
    """A scalar for a C int parameter (label count, connectivity, code, flag)."""
    v = _int_value(v, what, noun)
    if v < INT_MIN or v > INT_MAX:
        from .errors import RangeError
        raise RangeError("%s: %s %d does not fit a C int" % (what, noun, v))
    return v


def real_arg(v, what, noun="value"):
    """A scalar for a double parameter: real numbers only (TypeError naming the
    argument for strings, None, complex -- numpy's complex would drop the
    imaginary part silently)."""
    t = type(v)
    if t is float:
        return v
    if t is int or isinstance(v, float):     # np.float64 is a float
        return float(v)
    if isinstance(v, (str, bytes, complex, np.complexfloating)) or v is None:
        raise TypeError("%s: %s must be a real number, not %s" % (what, noun, t.__name__))
    if isinstance(v, np.ndarray) and (v.ndim != 0 or v.dtype.kind not in "biuf"):
        raise TypeError("%s: %s must be a real number, not an array of shape %r dtype %s"
                        % (what, noun, v.shape, v.dtype))
    try:
        return float(v)
    except (TypeError, ValueError):
        raise TypeError("%s: %s must be a real number, not %s" % (what, noun, t.__name__))


def as_real(a, what):
    """np.float64 array from real-valued input (numbers, bools, object arrays of
    numbers); TypeError naming the argument for complex, strings, None."""
    arr = np.asarray(a)
    k = arr.dtype.kind
    if k in "fiub":
        return arr if arr.dtype == np.float64 else arr.astype(np.float64)
    if k == "O":
        try:
            out = arr.astype(np.float64)
        except (TypeError, ValueError):
            out = None
        if out is not None and not any(isinstance(x, (complex, np.complexfloating))
                                       for x in arr.flat):
            return out
    raise TypeError("%s: expected real numbers, got dtype %s" % (what, arr.dtype))


def broadcast(a, shape, what, to_what="the ids' shape"):
    """np.broadcast_to with a message naming the argument."""
    try:
        return np.broadcast_to(a, shape)
    except ValueError:
        raise ValueError("%s: shape %r does not broadcast to %s %r"
                         % (what, np.shape(a), to_what, tuple(shape)))


def as_labels(a, what="labels"):
    """A C-contiguous 1-D np.intc array of label indices from integer-valued
    input: TypeError for bool, complex, strings, non-integral floats; RangeError
    for values outside the C int range (which would wrap into valid labels)."""
    arr = np.asarray(a)
    k = arr.dtype.kind
    if k == "b":
        raise TypeError("%s: boolean array given where label indices are expected" % what)
    if k not in "iuf":
        raise TypeError("%s: label indices must be integers, not %s" % (what, arr.dtype))
    if arr.size:
        if k == "f" and (not np.all(np.isfinite(arr)) or np.any(arr != np.floor(arr))):
            raise TypeError("%s: label indices must be integers" % what)
        lo, hi = arr.min(), arr.max()
        if float(lo) < INT_MIN or float(hi) > INT_MAX:
            from .errors import RangeError
            bad = hi if float(hi) > INT_MAX else lo
            raise RangeError("%s: label %d does not fit a C int" % (what, int(bad)))
    return np.ascontiguousarray(arr, dtype=np.intc).ravel()


def as_index(a, what="ids"):
    """A C-contiguous array of gcut_index from integer-valued input (checked)."""
    arr = np.asarray(a)
    if arr.dtype == index_dtype:
        return np.ascontiguousarray(arr).ravel()
    if arr.dtype.kind == "b":
        raise TypeError("%s: boolean array given where ids are expected" % what)
    if arr.dtype.kind not in "iu":
        if arr.size and arr.dtype.kind == "f":
            if not np.all(np.isfinite(arr)) or np.any(arr != np.floor(arr)):
                raise TypeError("%s: ids must be integers" % what)
        elif arr.size:
            raise TypeError("%s: ids must be integers, not %s" % (what, arr.dtype))
    if arr.size:
        # compared as Python numbers: a float16 array cannot hold INDEX_MAX
        lo, hi = arr.min(), arr.max()
        lo = int(lo) if arr.dtype.kind in "iu" else float(lo)
        hi = int(hi) if arr.dtype.kind in "iu" else float(hi)
        if lo < -INDEX_MAX - 1 or hi > INDEX_MAX:
            from .errors import RangeError
            raise RangeError("%s: id %d does not fit the %d-bit gcut_index"
                             % (what, int(hi if hi > INDEX_MAX else lo), index_bits))
    return np.ascontiguousarray(arr, dtype=index_dtype).ravel()


def as_double(a, n=None, what="values"):
    arr = np.ascontiguousarray(np.asarray(a, dtype=np.float64)).ravel()
    if n is not None and arr.size != n:
        if arr.size == 1:
            arr = np.full(n, arr[0])
        else:
            raise ValueError("%s: expected %d values, got %d" % (what, n, arr.size))
    return arr


def ptr(arr):
    """Address of a contiguous ndarray (the caller keeps `arr` alive)."""
    return arr.ctypes.data if arr.size else None
