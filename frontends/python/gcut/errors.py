"""Exceptions raised by gcut.

Every failing libgcut call returns a status code and keeps a detailed message in
its handle; the binding turns the pair into one of the exceptions below, whose
text is the library's message (for example ``x3,x7: E00+E11 exceeds E01+E10 by
2.5``).  All derive from :class:`GcutError` and from the closest built-in
exception, so ``except ValueError`` or ``except IndexError`` also work.
"""

__all__ = [
    "GcutError", "OutOfMemory", "InvalidArgument", "RangeError", "NotRegularError",
    "GcutOverflowError", "MisuseError", "ParseError", "GcutIOError", "LimitError",
    "Cancelled", "UnsupportedError", "InfiniteFlowError", "LibraryNotFound",
    "UnknownName", "STATUS_NAMES", "error_for_status", "lookup",
]

# Values pinned by libgc/include/gcut.h.
OK, ENOMEM, EINVAL, ERANGE, ENOTREGULAR, EOVERFLOW, EMISUSE, EPARSE, EIO, \
    ELIMIT, ECANCELLED, EUNSUPPORTED, EINFINITE = range(13)

STATUS_NAMES = {
    OK: "GCUT_OK", ENOMEM: "GCUT_ENOMEM", EINVAL: "GCUT_EINVAL", ERANGE: "GCUT_ERANGE",
    ENOTREGULAR: "GCUT_ENOTREGULAR", EOVERFLOW: "GCUT_EOVERFLOW", EMISUSE: "GCUT_EMISUSE",
    EPARSE: "GCUT_EPARSE", EIO: "GCUT_EIO", ELIMIT: "GCUT_ELIMIT",
    ECANCELLED: "GCUT_ECANCELLED", EUNSUPPORTED: "GCUT_EUNSUPPORTED",
    EINFINITE: "GCUT_EINFINITE",
}


class GcutError(Exception):
    """Base class.  ``status`` is the gcut_status code, ``message`` the library's text."""

    status = None

    def __init__(self, message="", status=None):
        Exception.__init__(self, message)
        self.message = message
        if status is not None:
            self.status = status

    @property
    def status_name(self):
        return STATUS_NAMES.get(self.status, "status %r" % (self.status,))

    def __str__(self):
        return self.message or self.status_name


class OutOfMemory(GcutError, MemoryError):
    """GCUT_ENOMEM: an allocation failed; the object is unchanged."""
    status = ENOMEM


class InvalidArgument(GcutError, ValueError):
    """GCUT_EINVAL: NaN, negative capacity, wrong length, bad option..."""
    status = EINVAL


class UnknownName(InvalidArgument, KeyError):
    """A misspelt option / optimizer / kind / statistic name.  Also a KeyError
    (what a dict lookup of the name raised before), its text lists the names."""

    def __str__(self):
        return self.message


def lookup(table, name, what, noun="name"):
    """table[name], or UnknownName naming the argument and listing the choices."""
    try:
        return table[name]
    except (KeyError, TypeError):
        names = ", ".join(repr(k) for k in table if k is not None)
        raise UnknownName("%s: unknown %s %r (one of %s)" % (what, noun, name, names))


class RangeError(GcutError, IndexError, RuntimeError):
    """GCUT_ERANGE: a node / variable / site / label id out of range.  Also a
    RuntimeError, which is what PyMaxflow raises for an unknown node id (so
    `except RuntimeError` keeps working after switching to gcut.compat.maxflow)."""
    status = ERANGE


class NotRegularError(GcutError, ValueError):
    """GCUT_ENOTREGULAR: the energy is not regular (or V not a metric / convex)."""
    status = ENOTREGULAR


class GcutOverflowError(GcutError, OverflowError):
    """GCUT_EOVERFLOW: a size or value would overflow (or lose integer exactness)."""
    status = EOVERFLOW


class MisuseError(GcutError, RuntimeError):
    """GCUT_EMISUSE: a call in the wrong order."""
    status = EMISUSE


class ParseError(GcutError, ValueError):
    """GCUT_EPARSE: malformed text.  ``source``, ``line``, ``col`` when known."""
    status = EPARSE

    def __init__(self, message="", status=None, source=None, line=None, col=None):
        GcutError.__init__(self, message, status)
        self.source, self.line, self.col = source, line, col


class GcutIOError(GcutError, OSError):
    """GCUT_EIO: a file could not be read or written."""
    status = EIO

    def __init__(self, message="", status=None):
        OSError.__init__(self, message)
        self.message = message
        if status is not None:
            self.status = status


class LimitError(GcutError, RuntimeError):
    """GCUT_ELIMIT: a configured limit (memory, size) was exceeded."""
    status = ELIMIT


class Cancelled(GcutError):
    """GCUT_ECANCELLED: a progress callback asked to stop."""
    status = ECANCELLED


class UnsupportedError(GcutError, NotImplementedError):
    """GCUT_EUNSUPPORTED: feature not built into the loaded libgcut."""
    status = EUNSUPPORTED


class InfiniteFlowError(GcutError, ArithmeticError):
    """GCUT_EINFINITE: an infinite-capacity path joins source and sink."""
    status = EINFINITE


class LibraryNotFound(GcutError, ImportError):
    """libgcut.so could not be found or is not a compatible build."""

    def __init__(self, message=""):
        ImportError.__init__(self, message)
        self.message = message


_BY_STATUS = {c.status: c for c in (
    OutOfMemory, InvalidArgument, RangeError, NotRegularError, GcutOverflowError,
    MisuseError, ParseError, GcutIOError, LimitError, Cancelled, UnsupportedError,
    InfiniteFlowError)}


def error_for_status(status, message):
    """The exception instance for a non-zero gcut_status and its message."""
    cls = _BY_STATUS.get(status, GcutError)
    if not message:
        message = STATUS_NAMES.get(status, "gcut status %d" % status)
    return cls(message, status)
