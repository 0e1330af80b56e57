"""Energy specs (.gce text, docs/dsl.md) run from Python (libgcut's gcut_spec).

    >>> spec = gcut.Spec("energies/stereo-potts.gce")
    >>> out = spec.run(inputs={"left": L, "right": R}, params={"disparities": 16})
    >>> out["disparity"]            # float32 array, (h, w) for one-channel images
    >>> spec.energy, spec.stats     # energy of the result, timings and counts

Warm start (video): start the next run from the last one's labeling, with a
budget of moves if wanted (the energy is never above the start labeling's):

    >>> prev = spec.get_labels()                  # int32 label indices, (h, w)
    >>> spec.set_run_option("max_moves", 4)       # or cycles, warm_cycles, tolerance, seed
    >>> out = spec.run(inputs=next_frame, start=prev)
    >>> spec.stats["start_energy"], spec.stats["moves"]

Camera sets (inputs of kind cameras: energies/multicam.gce, roy.gce): a list of
images, or of (image, P) pairs with P the 3x4 projection matrix, bound as views
0, 1, ... (P None: [I | 0]); rectified views have P = [I | (ox, oy, 0)]:

    >>> P = lambda ox: np.hstack([np.eye(3), [[ox], [0], [0]]])
    >>> out = spec.run(inputs={"views": [(v0, P(1)), (v1, P(0)), (v2, P(-1))]})
    >>> spec.bind_view("views", 0, v0, P(1))      # or one view at a time, in order

Arrays: 2-D images are (h, w) or (h, w, c) numpy arrays; volumes (d, h, w).
Values are passed as float32 samples (x fastest, channels interleaved -- numpy's
C order), outputs come back the same way.  Malformed specs raise ParseError with
``source``, ``line``, ``col`` set and the message "file:line:col: ...".
"""

import ctypes
import os

import numpy as np

from . import _ffi
from ._handle import Handle
from ._ffi import fn, c_index
from .errors import error_for_status, ParseError, InvalidArgument, Cancelled, lookup

__all__ = ["Spec"]

IN_GRAY, IN_RGB, IN_VOLUME, IN_SEEDS, IN_CAMERAS = 1, 2, 3, 4, 5
_KIND = {1: "gray", 2: "rgb", 3: "volume", 4: "seeds", 5: "cameras"}
_PTYPE = {1: "int", 2: "real", 3: "bool", 4: "choice"}
_STATS = {"build_seconds": 1, "optimize_seconds": 2, "energy": 3, "labels": 4, "sites": 5,
          "cycles": 6, "smooth_kind": 7, "moves": 12, "warm": 13, "start_energy": 14,
          "stopped": 15}
# gcut_spec_set_run_option (GCUT_SPEC_RUN_*); -1 / 0 mean "as the spec says"
RUN_OPTIONS = {"cycles": 1, "warm_cycles": 2, "max_moves": 3, "tolerance": 4, "seed": 5,
               "window": 6}


class _Diag(ctypes.Structure):
    _fields_ = [("source", ctypes.c_char * 256), ("line", ctypes.c_int), ("col", ctypes.c_int),
                ("msg", ctypes.c_char * 512)]


class _Array(ctypes.Structure):
    _fields_ = [("w", c_index), ("h", c_index), ("d", c_index), ("c", ctypes.c_int),
                ("data", ctypes.POINTER(ctypes.c_float))]


_P = ctypes.c_void_p
_cs = ctypes.c_char_p
_pcs = ctypes.POINTER(ctypes.c_char_p)
_pi = ctypes.POINTER(ctypes.c_int)
_pd = ctypes.POINTER(ctypes.c_double)
_DECLS = {
    "gcut_spec_parse": (ctypes.c_int, [ctypes.POINTER(_P), _cs, ctypes.c_size_t, _cs, _P,
                                       ctypes.POINTER(_Diag)]),
    "gcut_spec_parse_file": (ctypes.c_int, [ctypes.POINTER(_P), _cs, _P, ctypes.POINTER(_Diag)]),
    "gcut_spec_free": (None, [_P]),
    "gcut_spec_errmsg": (_cs, [_P]),
    "gcut_spec_last_diag": (ctypes.POINTER(_Diag), [_P]),
    "gcut_spec_description": (_cs, [_P]),
    "gcut_spec_input_count": (ctypes.c_int, [_P]),
    "gcut_spec_input_info": (ctypes.c_int, [_P, ctypes.c_int, _pcs, _pi, _pi, _pcs]),
    "gcut_spec_param_count": (ctypes.c_int, [_P]),
    "gcut_spec_param_info": (ctypes.c_int, [_P, ctypes.c_int, _pcs, _pi, _pd, _pd, _pd, _pcs,
                                            _pcs, _pcs]),
    "gcut_spec_output_count": (ctypes.c_int, [_P]),
    "gcut_spec_output_info": (ctypes.c_int, [_P, ctypes.c_int, _pcs, _pcs]),
    "gcut_spec_describe": (ctypes.c_int, [_P, ctypes.c_char_p, ctypes.c_size_t,
                                          ctypes.POINTER(ctypes.c_size_t)]),
    "gcut_spec_set_param": (ctypes.c_int, [_P, _cs, ctypes.c_double]),
    "gcut_spec_set_param_str": (ctypes.c_int, [_P, _cs, _cs]),
    "gcut_spec_get_param": (ctypes.c_int, [_P, _cs, _pd]),
    "gcut_spec_check": (ctypes.c_int, [_P]),
    "gcut_spec_bind": (ctypes.c_int, [_P, _cs, ctypes.POINTER(_Array)]),
    "gcut_spec_unbind": (ctypes.c_int, [_P, _cs]),
    "gcut_spec_bind_view": (ctypes.c_int, [_P, _cs, ctypes.c_int, ctypes.POINTER(_Array), _pd]),
    "gcut_spec_build": (ctypes.c_int, [_P]),
    "gcut_spec_run": (ctypes.c_int, [_P, _pd]),
    "gcut_spec_output": (ctypes.c_int, [_P, ctypes.c_int, _cs, ctypes.POINTER(_Array)]),
    "gcut_spec_stat": (ctypes.c_int, [_P, ctypes.c_int, _pd]),
    "gcut_spec_set_progress": (ctypes.c_int, [_P, _ffi.PROGRESS_FN, _P]),
    "gcut_spec_data_costs": (ctypes.c_int, [_P, ctypes.POINTER(ctypes.POINTER(ctypes.c_float)),
                                            ctypes.POINTER(ctypes.c_size_t), _pi]),
    "gcut_spec_weights": (ctypes.c_int, [_P, ctypes.POINTER(ctypes.POINTER(ctypes.c_double)),
                                         ctypes.POINTER(ctypes.c_size_t), _pi]),
    "gcut_spec_label_values": (ctypes.c_int, [_P, ctypes.POINTER(ctypes.POINTER(ctypes.c_double)),
                                              _pi]),
    "gcut_spec_set_labels": (ctypes.c_int, [_P, _pi, ctypes.c_size_t]),
    "gcut_spec_get_labels": (ctypes.c_int, [_P, _pi, ctypes.c_size_t]),
    "gcut_spec_set_run_option": (ctypes.c_int, [_P, ctypes.c_int, ctypes.c_double]),
    "gcut_spec_get_run_option": (ctypes.c_int, [_P, ctypes.c_int, _pd]),
}
for _name, (_res, _args) in _DECLS.items():
    _f = getattr(_ffi.lib, _name, None)
    if _f is not None:
        _f.restype, _f.argtypes = _res, _args


def _s(b):
    return b.decode("utf-8", "replace") if b else ""


def _enc(s, what="name"):
    """UTF-8 bytes of a str (bytes as they are) for a C string argument: other
    types are a TypeError (bytes(5) would be five NUL bytes), an embedded NUL a
    ValueError (C would read only the text before it)."""
    if isinstance(s, str):
        b = s.encode("utf-8")
    elif isinstance(s, (bytes, bytearray)):
        b = bytes(s)
    else:
        raise TypeError("%s must be a str, not %s" % (what, type(s).__name__))
    if b"\0" in b:
        raise ValueError("%s %r contains a NUL character" % (what, s))
    return b


def _looks_like_path(source):
    """A path-like object, or a one-line string naming a file: ending in .gce, or
    a path with a separator and no white space (spec text has statements
    separated by white space)."""
    if isinstance(source, os.PathLike):
        return True
    if not isinstance(source, str) or "\n" in source:
        return False
    t = source.strip()
    return t.endswith(".gce") or (("/" in t or os.sep in t) and not any(c.isspace() for c in t))


def _diag_error(status, dg):
    src, line, col, msg = _s(dg.source), dg.line, dg.col, _s(dg.msg)
    if line > 0:
        text = "%s:%d:%d: %s" % (src or "<spec>", line, col, msg)
    else:
        text = ("%s: %s" % (src, msg)) if src else msg
    exc = error_for_status(status, text or _ffi.strerror(status))
    if isinstance(exc, ParseError) or line > 0:
        exc.source, exc.line, exc.col = src or None, line or None, col or None
    return exc


def _check_dims(what, **dims):
    """Array sizes go to gcut_index / int fields: one beyond their range would
    wrap into a small valid size (checked before the float32 copy is made)."""
    for k, v in sorted(dims.items()):
        lim = _ffi.INT_MAX if k == "c" else _ffi.INDEX_MAX
        if v > lim:
            from .errors import GcutOverflowError
            raise GcutOverflowError("%s: array dimension %s = %d exceeds the library's range"
                                    % (what, k, v))


def _is_view_pair(item):
    """(image, P) -- as opposed to an image given as nested lists."""
    if isinstance(item, np.ndarray) or not isinstance(item, (tuple, list)) or len(item) != 2:
        return False
    if isinstance(item, tuple):
        return True
    return item[1] is None or np.ndim(item[0]) >= 2 and np.shape(item[1]) != np.shape(item[0])


class Spec(Handle):
    """A parsed and checked .gce spec.  `source` is a file path or the spec text."""

    _FREE = "gcut_spec_free"
    _ERRMSG = "gcut_spec_errmsg"
    _KIND = "spec"

    def __init__(self, source, name=None):
        h = _P()
        dg = _Diag()
        if not isinstance(source, (str, bytes, bytearray, os.PathLike)):
            raise TypeError("Spec: source must be a file path or the spec text (str), not %s"
                            % type(source).__name__)
        is_file = isinstance(source, (str, os.PathLike)) and "\n" not in str(source) \
            and os.path.exists(str(source))
        if not is_file and _looks_like_path(source):
            # a missing file is not spec text: say so instead of a parse error at 1:1
            raise FileNotFoundError(
                "Spec: no such file: %r (a relative path is taken from the current "
                "directory; to parse spec text, pass the text itself)" % os.fspath(source))
        if is_file:
            st = fn("gcut_spec_parse_file")(ctypes.byref(h), _enc(os.fspath(source), "Spec: path"), None,
                                            ctypes.byref(dg))
        else:
            # the text goes with its length: a NUL in it is the parser's to report
            text = source.encode("utf-8") if isinstance(source, str) else bytes(source)
            st = fn("gcut_spec_parse")(ctypes.byref(h), text, len(text),
                                       _enc(name, "Spec: name") if name else None, None,
                                       ctypes.byref(dg))
        if st:
            raise _diag_error(st, dg)
        self._h = h
        self.energy = None
        self.stats = {}

    def _check(self, st, what):
        if not st:
            return
        dgp = fn("gcut_spec_last_diag")(self._h) if _ffi.has("gcut_spec_last_diag") else None
        if dgp and dgp.contents.line > 0:
            raise _diag_error(st, dgp.contents)
        _ffi.raise_for(st, fn("gcut_spec_errmsg"), self._h, what + ": ")

    # ---- description -------------------------------------------------------------
    @property
    def description(self):
        return _s(fn("gcut_spec_description")(self._handle()))

    @property
    def inputs(self):
        """[{name, kind, bits, doc}] in declaration order."""
        out = []
        for i in range(fn("gcut_spec_input_count")(self._handle())):
            n, d = _cs(), _cs()
            k, b = ctypes.c_int(), ctypes.c_int()
            self._check(fn("gcut_spec_input_info")(self._h, i, ctypes.byref(n), ctypes.byref(k),
                                                   ctypes.byref(b), ctypes.byref(d)), "input_info")
            out.append({"name": _s(n.value), "kind": _KIND.get(k.value, k.value),
                        "bits": b.value, "doc": _s(d.value)})
        return out

    @property
    def params(self):
        """{name: {type, value, lo, hi, default, choices, doc}}."""
        out = {}
        for i in range(fn("gcut_spec_param_count")(self._handle())):
            n, df, ch, doc = _cs(), _cs(), _cs(), _cs()
            t = ctypes.c_int()
            v, lo, hi = ctypes.c_double(), ctypes.c_double(), ctypes.c_double()
            self._check(fn("gcut_spec_param_info")(self._h, i, ctypes.byref(n), ctypes.byref(t),
                                                   ctypes.byref(v), ctypes.byref(lo),
                                                   ctypes.byref(hi), ctypes.byref(df),
                                                   ctypes.byref(ch), ctypes.byref(doc)),
                        "param_info")
            out[_s(n.value)] = {"type": _PTYPE.get(t.value, t.value), "value": v.value,
                                "lo": lo.value, "hi": hi.value, "default": _s(df.value),
                                "choices": [c for c in _s(ch.value).split("|") if c],
                                "doc": _s(doc.value)}
        return out

    @property
    def outputs(self):
        out = []
        for i in range(fn("gcut_spec_output_count")(self._handle())):
            n, d = _cs(), _cs()
            self._check(fn("gcut_spec_output_info")(self._h, i, ctypes.byref(n), ctypes.byref(d)),
                        "output_info")
            out.append(_s(n.value))
        return out

    def describe(self):
        """The text `gcut describe` prints."""
        need = ctypes.c_size_t(0)
        fn("gcut_spec_describe")(self._handle(), None, 0, ctypes.byref(need))
        buf = ctypes.create_string_buffer(max(1, need.value))
        self._check(fn("gcut_spec_describe")(self._h, buf, len(buf), ctypes.byref(need)),
                    "describe")
        return _s(buf.value)

    # ---- parameters / inputs ---------------------------------------------------------
    def set_param(self, name, value):
        if isinstance(value, bool):
            value = "true" if value else "false"
        what = "set_param(%s)" % (name,)
        if isinstance(value, str):
            st = fn("gcut_spec_set_param_str")(self._handle(), _enc(name, what + ": name"),
                                               _enc(value, what + ": value"))
        else:
            st = fn("gcut_spec_set_param")(self._handle(), _enc(name, what + ": name"),
                                           _ffi.real_arg(value, what))
        self._check(st, "set_param(%s)" % name)

    def get_param(self, name):
        v = ctypes.c_double()
        what = "get_param(%s)" % (name,)
        st = fn("gcut_spec_get_param")(self._handle(), _enc(name, what + ": name"), ctypes.byref(v))
        if st and name not in self.params:
            raise error_for_status(st, "%s: unknown parameter %r (the spec has %s)"
                                   % (what, name, ", ".join(sorted(self.params)) or "none"))
        self._check(st, what)
        return v.value

    def check(self):
        self._check(fn("gcut_spec_check")(self._handle()), "check")

    def bind(self, name, array):
        """Bind a numpy array to input `name`: (h, w), (h, w, c) or (d, h, w[, c]).
        A camera-set input takes a list of images or of (image, P) pairs instead:
        views 0 .. n-1 in order (see bind_view)."""
        kind = None
        for inp in self.inputs:
            if inp["name"] == name:
                kind = inp["kind"]
        if kind == "cameras":
            self._bind_views(name, array)
            return
        a = np.asarray(array)
        if a.dtype.kind not in "biuf":
            raise InvalidArgument("bind(%s): samples must be real numbers, got dtype %s"
                                  % (name, a.dtype))
        # a 3-D seeds array is a volume in a spec with a volume input, else an
        # image with a channel axis (h, w, 1): the shape alone cannot tell (d, h, 1)
        # from (h, w, 1)
        volume_spec = any(i["kind"] == "volume" for i in self.inputs)
        if a.ndim == 2:
            h, w, d, c = a.shape[0], a.shape[1], 1, 1
        elif a.ndim == 3 and (kind == "volume" or (kind == "seeds" and volume_spec)):
            d, h, w, c = a.shape[0], a.shape[1], a.shape[2], 1
        elif a.ndim == 3:
            h, w, c, d = a.shape[0], a.shape[1], a.shape[2], 1
        elif a.ndim == 4:
            d, h, w, c = a.shape
        else:
            raise ValueError("bind(%s): expected a 2-, 3- or 4-D array, got shape %r"
                             % (name, a.shape))
        _check_dims("bind(%s)" % name, w=w, h=h, d=d, c=c)
        buf = np.ascontiguousarray(a, dtype=np.float32)
        arr = _Array(w, h, d, c, buf.ctypes.data_as(ctypes.POINTER(ctypes.c_float)))
        self._check(fn("gcut_spec_bind")(self._handle(), _enc(name, "bind: name"), ctypes.byref(arr)),
                    "bind(%s)" % name)

    def unbind(self, name=None):
        """Forget what is bound to input `name` (None: every input), so that inputs of
        another size can be bound one by one.  run(inputs=...) does this itself."""
        self._check(fn("gcut_spec_unbind")(self._handle(),
                                           None if name is None else _enc(name, "unbind: name")),
                    "unbind(%s)" % ("all" if name is None else name))

    def bind_view(self, name, view, image, P=None):
        """Bind view number `view` of the camera-set input `name`: an image (h, w)
        or (h, w, 3), samples 0..255, and its 3x4 projection matrix P (array-like,
        row-major; None: [I | 0]).  Views go in order 0, 1, 2, ... (binding view
        0 again starts a new set; view i < count replaces it); all views have the
        same size and channels.  Rectified sets (models kz, multicam, roy) have
        P = c [I | (ox, oy, 0)]: at disparity d the reference pixel (x, y) is
        seen at (x + ox d, y + oy d); the reference view has (ox, oy) = (0, 0)."""
        what = "bind_view(%s, %s)" % (name, view)
        if isinstance(view, bool) or not isinstance(view, (int, np.integer)):
            raise InvalidArgument("%s: the view number must be an integer" % what)
        if int(view) < 0 or int(view) > np.iinfo(np.int32).max:
            raise InvalidArgument("%s: view numbers are 0, 1, 2, ..." % what)
        a = np.asarray(image)
        if a.ndim == 2:
            h, w, c = a.shape[0], a.shape[1], 1
        elif a.ndim == 3:
            h, w, c = a.shape
        else:
            raise InvalidArgument("%s: expected an image of shape (h, w) or (h, w, 3), got shape %r"
                                  % (what, a.shape))
        if a.dtype.kind not in "biuf":
            raise InvalidArgument("%s: image samples must be numbers, got dtype %s" % (what, a.dtype))
        pp = None
        if P is not None:
            try:
                pm = np.asarray(P, dtype=np.float64)
            except (TypeError, ValueError):
                raise InvalidArgument("%s: P must be a 3x4 array of numbers" % what)
            if pm.shape != (3, 4):
                raise InvalidArgument("%s: P must be a 3x4 matrix, got shape %r" % (what, pm.shape))
            pbuf = np.ascontiguousarray(pm).ravel()
            pp = pbuf.ctypes.data_as(_pd)
        _check_dims(what, w=w, h=h, c=c)
        buf = np.ascontiguousarray(a, dtype=np.float32)
        arr = _Array(w, h, 1, c, buf.ctypes.data_as(ctypes.POINTER(ctypes.c_float)))
        self._check(fn("gcut_spec_bind_view")(self._handle(), _enc(name, what + ": name"), int(view),
                                              ctypes.byref(arr), pp), what)

    def _bind_views(self, name, views):
        if isinstance(views, np.ndarray) or not isinstance(views, (list, tuple)):
            raise InvalidArgument("bind(%s): '%s' is a camera set: give a list of images or of "
                                  "(image, P) pairs (or use bind_view)" % (name, name))
        if not views:
            raise InvalidArgument("bind(%s): empty camera set" % name)
        for i, item in enumerate(views):
            if _is_view_pair(item):
                self.bind_view(name, i, item[0], item[1])
            else:
                self.bind_view(name, i, item)

    def _bind_all(self, inputs):
        """Bind {name: array}: the new inputs replace the old ones together, so they
        may have another size than the last ones (bind checks each against the
        others)."""
        if inputs and _ffi.has("gcut_spec_unbind"):
            for k in inputs:
                self.unbind(k)
        for k, v in (inputs or {}).items():
            self.bind(k, v)

    # ---- built costs --------------------------------------------------------------------
    def build(self, inputs=None, params=None):
        """Evaluate data costs, weights and fixed sites without optimising."""
        for k, v in (params or {}).items():
            self.set_param(k, v)
        self._bind_all(inputs)
        self._check(fn("gcut_spec_build")(self._handle()), "build")

    def data_costs(self):
        """float32 copy of the built data costs, shape (n_sites, n_labels)."""
        p = ctypes.POINTER(ctypes.c_float)()
        n, L = ctypes.c_size_t(), ctypes.c_int()
        self._check(fn("gcut_spec_data_costs")(self._handle(), ctypes.byref(p), ctypes.byref(n),
                                               ctypes.byref(L)), "data_costs")
        if not n.value:
            return np.zeros((0, max(L.value, 0)), dtype=np.float32)
        return np.ctypeslib.as_array(p, shape=(n.value,)).copy().reshape(-1, L.value)

    def weights(self):
        """float64 copy of the built edge weights, shape (n_offsets, n_sites), in
        the order of gcut.grid_offsets (weight of p -> p + offset)."""
        p = ctypes.POINTER(ctypes.c_double)()
        n, k = ctypes.c_size_t(), ctypes.c_int()
        self._check(fn("gcut_spec_weights")(self._handle(), ctypes.byref(p), ctypes.byref(n),
                                            ctypes.byref(k)), "weights")
        if not n.value:
            return np.zeros((max(k.value, 0), 0))
        return np.ctypeslib.as_array(p, shape=(n.value,)).copy().reshape(k.value, -1)

    def label_values(self):
        p = ctypes.POINTER(ctypes.c_double)()
        L = ctypes.c_int()
        self._check(fn("gcut_spec_label_values")(self._handle(), ctypes.byref(p), ctypes.byref(L)),
                    "label_values")
        return np.ctypeslib.as_array(p, shape=(L.value,)).copy() if L.value > 0 else np.zeros(0)

    # ---- warm start and run options ---------------------------------------------------
    def set_labels(self, labels):
        """The labeling the next run starts from: integer label indices 0..L-1, one
        per site (any shape with sites many elements, C order: e.g. (h, w) as
        returned by get_labels); None clears it.  Used by one run.  The count and
        the range are checked: a gcut error naming the offending site."""
        if labels is None:
            self._check(fn("gcut_spec_set_labels")(self._handle(), None, 0), "set_labels")
            return
        try:
            buf = _ffi.as_labels(labels, "set_labels")
        except (TypeError, IndexError) as exc:   # ValueError, as this call always raised
            raise InvalidArgument(str(exc)) from None
        self._check(fn("gcut_spec_set_labels")(self._handle(),
                                               buf.ctypes.data_as(ctypes.POINTER(ctypes.c_int)),
                                               buf.size), "set_labels")

    def get_labels(self):
        """int32 label indices of the last run, shaped like its label map."""
        arr = _Array()
        st = fn("gcut_spec_output")(self._handle(), -1, None, ctypes.byref(arr))
        self._check(st, "get_labels")
        w, h, d = int(arr.w), int(arr.h), int(arr.d)
        out = np.zeros(w * h * d, dtype=np.int32)
        self._check(fn("gcut_spec_get_labels")(self._h, out.ctypes.data_as(ctypes.POINTER(ctypes.c_int)),
                                               out.size), "get_labels")
        return out.reshape(((d,) if d > 1 else ()) + (h, w))

    def set_run_option(self, name, value):
        """name in RUN_OPTIONS: cycles / warm_cycles (-1: the spec's; 0: until
        convergence), max_moves (0: no limit), tolerance (0: off; stop when the
        last `window` moves gained less than this fraction of E), window (0: the
        label count), seed (-1: the spec's).  Kept until changed."""
        if name not in RUN_OPTIONS:
            lookup(RUN_OPTIONS, name, "set_run_option", "run option")
        self._check(fn("gcut_spec_set_run_option")(self._handle(), RUN_OPTIONS[name],
                                                   _ffi.real_arg(value, "set_run_option(%s)" % name)),
                    "set_run_option(%s)" % name)

    def get_run_option(self, name):
        if name not in RUN_OPTIONS:
            lookup(RUN_OPTIONS, name, "get_run_option", "run option")
        v = ctypes.c_double()
        self._check(fn("gcut_spec_get_run_option")(self._handle(), RUN_OPTIONS[name], ctypes.byref(v)),
                    "get_run_option(%s)" % name)
        return v.value

    # ---- running ----------------------------------------------------------------------
    def _output(self, i, name=None):
        arr = _Array()
        self._check(fn("gcut_spec_output")(self._h, i, _enc(name) if name else None,
                                           ctypes.byref(arr)), "output")
        w, h, d, c = int(arr.w), int(arr.h), int(arr.d), int(arr.c)
        n = w * h * d * c
        if n == 0 or not arr.data:
            return np.zeros((h, w), dtype=np.float32)
        flat = np.ctypeslib.as_array(arr.data, shape=(n,)).copy()
        shape = ((d,) if d > 1 else ()) + (h, w) + ((c,) if c > 1 else ())
        return flat.reshape(shape)

    def run(self, inputs=None, params=None, progress=None, start=None):
        """Bind inputs, set params, optimise; returns {output name: array} plus
        "label" (the label map as label values).  Energy in self.energy.
        start: label indices to start from (see set_labels), e.g. the previous
        frame's get_labels()."""
        for k, v in (params or {}).items():
            self.set_param(k, v)
        self._bind_all(inputs)
        if start is not None:
            self.set_labels(start)
        cb = None
        raised = []
        if progress is not None:
            if not callable(progress):
                raise TypeError("run: progress must be callable or None, not %s"
                                % type(progress).__name__)

            def tramp(ud, cycle, label, energy):
                try:
                    return 1 if progress(cycle, label, energy) else 0
                except BaseException as exc:   # cancels; re-raised or chained below
                    raised.append(exc)
                    return 1
            cb = _ffi.PROGRESS_FN(tramp)
            self._check(fn("gcut_spec_set_progress")(self._handle(), cb, None), "set_progress")
        e = ctypes.c_double()
        try:
            try:
                st = self._call_running("gcut_spec_run", ctypes.byref(e))
                self._check(st, "run")
            except Cancelled as exc:
                raise self._cancelled_by(exc, raised[0] if raised else None)
        finally:
            if cb is not None:
                fn("gcut_spec_set_progress")(self._h, _ffi.PROGRESS_FN(), None)
        self.energy = e.value
        out = {}
        for i, name in enumerate(self.outputs):
            out[name] = self._output(i)
        out["label"] = self._output(-1)
        self.stats = {}
        for k, code in _STATS.items():
            v = ctypes.c_double()
            if fn("gcut_spec_stat")(self._h, code, ctypes.byref(v)) == 0:
                self.stats[k] = v.value
        return out
