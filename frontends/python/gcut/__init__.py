"""gcut -- graph cuts for vision (Python binding of libgcut over ctypes).

    gcut.Graph    s-t max-flow / min-cut, PyMaxflow-style vectorised builders
    gcut.Energy   binary energies with 1-, 2-, 3-variable terms (regrouped,
                  regularity-checked)
    gcut.MRF      multi-label energies: alpha-expansion, alpha-beta swap, exact convex
    gcut.compat.gco      drop-in cut_grid_graph / cut_general_graph of gco-wrapper
    gcut.compat.maxflow  drop-in Graph[float] / Graph[int] of PyMaxflow

Errors raise gcut.GcutError subclasses carrying the library's message.
The shared library is found in gcut/_lib/, then $GCUT_LIBRARY, then the source
tree's build/lib/, then the system (see gcut.library_path).
"""

from . import errors
from .errors import (GcutError, OutOfMemory, InvalidArgument, RangeError, NotRegularError,
                     GcutOverflowError, MisuseError, ParseError, GcutIOError, LimitError,
                     Cancelled, UnsupportedError, InfiniteFlowError, LibraryNotFound)
from . import _ffi
from .graph import Graph, SOURCE, SINK, vonNeumann_structure, moore_structure, estimate_bytes
from .energy import Energy
from .mrf import MRF, grid_offsets

__version__ = "0.1.0"
library_path = _ffi.library_path
index_bits = _ffi.index_bits
INF = float("inf")


def library_version():
    """Version string of the loaded libgcut."""
    return _ffi.version_string()


def strerror(status):
    """Static text of a gcut_status code."""
    return _ffi.strerror(status)


def __getattr__(name):   # gcut.Spec appears once the library has the spec API
    if name == "Spec":
        from .spec import Spec
        return Spec
    raise AttributeError("module 'gcut' has no attribute %r" % name)


__all__ = ["Graph", "Energy", "MRF", "SOURCE", "SINK", "INF", "vonNeumann_structure",
           "moore_structure", "grid_offsets", "estimate_bytes", "library_path",
           "library_version", "strerror", "errors", "GcutError", "OutOfMemory",
           "InvalidArgument", "RangeError", "NotRegularError", "GcutOverflowError",
           "MisuseError", "ParseError", "GcutIOError", "LimitError", "Cancelled",
           "UnsupportedError", "InfiniteFlowError", "LibraryNotFound"]
