"""Lifetime and error plumbing shared by every wrapper of a C handle."""

import ctypes

from . import _ffi
from ._ffi import fn, count_arg
from .errors import Cancelled, InvalidArgument, MisuseError


class Handle(object):
    """Owns one C handle: freed by close(), at `with` exit, or when collected.

    Subclasses set _FREE and _ERRMSG (names of the C free / errmsg calls) and
    _KIND (used in the "... is closed" message)."""

    _FREE = None
    _ERRMSG = None
    _KIND = "object"
    _h = None
    _running = False    # inside a C call that calls back into Python (progress)

    def close(self):
        """Free the C object now (also done when the Python object is collected).
        Not from a progress callback of this object's own run (MisuseError): the
        run still uses it."""
        if self._running:
            raise MisuseError("close: not allowed from the progress callback of a running %s "
                              "(close it after the run returns)" % self._KIND)
        h, self._h = getattr(self, "_h", None), None
        if h:
            fn(self._FREE)(h)

    # One Python object owns one C handle: a shallow copy would free it twice, and
    # the C objects have no copy call.
    def __copy__(self):
        raise TypeError("%s objects cannot be copied (each owns a C handle); build another"
                        % type(self).__name__)

    def __deepcopy__(self, memo):
        return self.__copy__()

    def __reduce_ex__(self, protocol):
        raise TypeError("%s objects cannot be pickled (each owns a C handle)" % type(self).__name__)

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    @staticmethod
    def _create(c_create, cls, names, hints):
        """A new C object from c_create(&h, hint_a, hint_b, NULL): the two size hints
        checked (named names[0], names[1] in errors raised for class name cls)."""
        a = count_arg(hints[0], cls, names[0])
        b = count_arg(hints[1], cls, names[1])
        if a < 0 or b < 0:
            raise InvalidArgument("%s: negative size hint (%s %d, %s %d)"
                                  % (cls, names[0], a, names[1], b))
        h = ctypes.c_void_p()
        st = fn(c_create)(ctypes.byref(h), a, b, None)
        if st:
            _ffi.raise_for(st, prefix=c_create + ": ")
        return h

    def _call_running(self, name, *args):
        """fn(name)(handle, *args), a C call that may call back into Python (progress):
        close() is refused until it returns."""
        self._running = True
        try:
            return fn(name)(self._handle(), *args)
        finally:
            self._running = False

    @staticmethod
    def _cancelled_by(exc, cause):
        """What to raise for the Cancelled exc of a run whose progress callback raised
        cause (None: it asked to stop): exc itself, cause when it is not an Exception
        (KeyboardInterrupt, SystemExit propagate), else a Cancelled chained to it."""
        if cause is None:
            return exc
        if not isinstance(cause, Exception):
            return cause
        err = Cancelled("%s (the progress callback raised %s: %s)"
                        % (exc.message, type(cause).__name__, cause))
        err.__cause__ = cause            # as "raise err from cause"
        err.__suppress_context__ = True
        return err

    def _handle(self):
        if not self._h:
            raise ValueError("%s is closed" % self._KIND)
        return self._h

    def _check(self, st, what):
        if st:
            _ffi.raise_for(st, fn(self._ERRMSG), self._h, what + ": ")

    @property
    def errmsg(self):
        return fn(self._ERRMSG)(self._handle()).decode("utf-8", "replace")
