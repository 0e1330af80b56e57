//! Energy specs (`.gce` files, docs/dsl.md) from Rust: parse, set parameters,
//! bind images, run, read outputs.  Mirrors `libgc/include/gcut_spec.h`.
//!
//! ```no_run
//! use gcut_sys::spec::{Array, Spec};
//! let mut s = Spec::from_file("energies/stereo-potts.gce").unwrap();
//! s.set_param_str("disparities", "16").unwrap();
//! let (w, h) = (384, 288);
//! let left = Array::image(w, h, 3, vec![0.0; w * h * 3]).unwrap();
//! let right = Array::image(w, h, 3, vec![0.0; w * h * 3]).unwrap();
//! s.bind("left", &left).unwrap();
//! s.bind("right", &right).unwrap();
//! let energy = s.run().unwrap();
//! let disparity = s.output("disparity").unwrap();   // w x h, 1 channel
//! # let _ = (energy, disparity);
//! ```

use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_double, c_float, c_int, c_void};
use std::ptr;

use crate::progress::{self, GcutProgressFn};
use crate::{check_index_width, text, Error, GcutIndex, GcutStatus, GCUT_EINVAL, GCUT_EOVERFLOW, GCUT_OK};

#[repr(C)]
pub struct gcut_spec {
    _private: [u8; 0],
}

/// `gcut_array`: w x h x d sites, c channels, float samples, x fastest.
#[repr(C)]
pub struct gcut_array {
    pub w: GcutIndex,
    pub h: GcutIndex,
    pub d: GcutIndex,
    pub c: c_int,
    pub data: *mut c_float,
}

/// `gcut_diag`: where a parse error was found.
#[repr(C)]
pub struct gcut_diag {
    pub source: [c_char; 256],
    pub line: c_int,
    pub col: c_int,
    pub msg: [c_char; 512],
}

pub const GCUT_SPEC_STAT_SITES: c_int = 5;
pub const GCUT_SPEC_STAT_LABELS: c_int = 4;

extern "C" {
    pub fn gcut_spec_parse(out: *mut *mut gcut_spec, text: *const c_char, len: usize, name: *const c_char,
                           a: *const c_void, diag: *mut gcut_diag) -> GcutStatus;
    pub fn gcut_spec_parse_file(out: *mut *mut gcut_spec, path: *const c_char, a: *const c_void,
                                diag: *mut gcut_diag) -> GcutStatus;
    pub fn gcut_spec_free(s: *mut gcut_spec);
    pub fn gcut_spec_errmsg(s: *const gcut_spec) -> *const c_char;
    pub fn gcut_spec_describe(s: *const gcut_spec, buf: *mut c_char, size: usize, needed: *mut usize)
                              -> GcutStatus;
    pub fn gcut_spec_output_count(s: *const gcut_spec) -> c_int;
    pub fn gcut_spec_output_info(s: *const gcut_spec, i: c_int, name: *mut *const c_char,
                                 doc: *mut *const c_char) -> GcutStatus;
    pub fn gcut_spec_set_param(s: *mut gcut_spec, name: *const c_char, value: c_double) -> GcutStatus;
    pub fn gcut_spec_set_param_str(s: *mut gcut_spec, name: *const c_char, value: *const c_char) -> GcutStatus;
    pub fn gcut_spec_get_param(s: *const gcut_spec, name: *const c_char, value: *mut c_double) -> GcutStatus;
    pub fn gcut_spec_bind(s: *mut gcut_spec, name: *const c_char, a: *const gcut_array) -> GcutStatus;
    pub fn gcut_spec_unbind(s: *mut gcut_spec, name: *const c_char) -> GcutStatus;
    pub fn gcut_spec_bind_view(s: *mut gcut_spec, name: *const c_char, view: c_int, image: *const gcut_array,
                               p: *const c_double) -> GcutStatus;
    pub fn gcut_spec_set_progress(s: *mut gcut_spec, f: GcutProgressFn, ud: *mut c_void) -> GcutStatus;
    pub fn gcut_spec_run(s: *mut gcut_spec, energy: *mut c_double) -> GcutStatus;
    pub fn gcut_spec_output(s: *const gcut_spec, i: c_int, name: *const c_char, out: *mut gcut_array)
                            -> GcutStatus;
    pub fn gcut_spec_stat(s: *const gcut_spec, stat: c_int, value: *mut c_double) -> GcutStatus;
    pub fn gcut_spec_set_labels(s: *mut gcut_spec, labels: *const c_int, n: usize) -> GcutStatus;
    pub fn gcut_spec_get_labels(s: *const gcut_spec, labels: *mut c_int, n: usize) -> GcutStatus;
}

fn invalid(message: String) -> Error {
    Error { status: GCUT_EINVAL, message }
}

/// A C string for a name or value; a NUL inside is an error, not a truncation.
pub(crate) fn c_string(what: &str, s: &str) -> Result<CString, Error> {
    CString::new(s).map_err(|_| invalid(format!("{}: '{}' contains a NUL byte", what, s.escape_debug())))
}

pub(crate) fn to_index(what: &str, v: usize) -> Result<GcutIndex, Error> {
    GcutIndex::try_from(v).map_err(|_| Error {
        status: GCUT_EOVERFLOW,
        message: format!("{}: {} does not fit the {}-bit gcut_index", what, v, 8 * std::mem::size_of::<GcutIndex>()),
    })
}

/// An image or volume: `w x h x d` sites, `c` channels, samples `data[((z h + y) w + x) c + k]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Array {
    pub w: usize,
    pub h: usize,
    pub d: usize,
    pub c: usize,
    pub data: Vec<f32>,
}

impl Array {
    /// Checks that `data` has `w * h * d * c` samples and that no size is 0.
    pub fn new(w: usize, h: usize, d: usize, c: usize, data: Vec<f32>) -> Result<Array, Error> {
        let n = w.checked_mul(h).and_then(|x| x.checked_mul(d)).and_then(|x| x.checked_mul(c));
        match n {
            _ if w == 0 || h == 0 || d == 0 || c == 0 => {
                Err(invalid(format!("array {}x{}x{} with {} channel(s): empty", w, h, d, c)))
            }
            Some(n) if n == data.len() => Ok(Array { w, h, d, c, data }),
            Some(n) => Err(invalid(format!("array {}x{}x{} with {} channel(s) needs {} samples, got {}",
                                           w, h, d, c, n, data.len()))),
            None => Err(Error { status: GCUT_EOVERFLOW, message: format!("array {}x{}x{}x{}: size overflows", w, h, d, c) }),
        }
    }

    /// A 2-D image (d = 1).
    pub fn image(w: usize, h: usize, c: usize, data: Vec<f32>) -> Result<Array, Error> {
        Array::new(w, h, 1, c, data)
    }

    /// The C view of this array (valid while `self` is borrowed; the library copies it).
    /// The fields are public, so the sizes are checked against `data` again here: the
    /// library reads w * h * d * c samples from the pointer.
    fn as_c(&self) -> Result<gcut_array, Error> {
        let n = self.w.checked_mul(self.h).and_then(|x| x.checked_mul(self.d)).and_then(|x| x.checked_mul(self.c));
        if self.w == 0 || self.h == 0 || self.d == 0 || self.c == 0 || n != Some(self.data.len()) {
            return Err(invalid(format!("array {}x{}x{} with {} channel(s) needs {} samples, got {}",
                                       self.w, self.h, self.d, self.c,
                                       n.map_or("too many".to_string(), |v| v.to_string()), self.data.len())));
        }
        Ok(gcut_array {
            w: to_index("array width", self.w)?,
            h: to_index("array height", self.h)?,
            d: to_index("array depth", self.d)?,
            c: c_int::try_from(self.c).map_err(|_| invalid(format!("array: {} channels", self.c)))?,
            // the library only reads bound arrays (gcut_spec_bind takes a const pointer)
            data: self.data.as_ptr() as *mut c_float,
        })
    }
}

fn diag_error(st: GcutStatus, d: &gcut_diag) -> Error {
    let msg = unsafe { CStr::from_ptr(d.msg.as_ptr()) }.to_string_lossy().into_owned();
    let src = unsafe { CStr::from_ptr(d.source.as_ptr()) }.to_string_lossy().into_owned();
    let message = if d.line > 0 { format!("{}:{}:{}: {}", src, d.line, d.col, msg) }
                  else if src.is_empty() || msg.starts_with(&src) { msg }
                  else { format!("{}: {}", src, msg) };
    Error { status: st, message }
}

fn empty_diag() -> gcut_diag {
    gcut_diag { source: [0; 256], line: 0, col: 0, msg: [0; 512] }
}

/// A parsed energy spec.  Not `Sync` (calls change it); `Send`: the library keeps no
/// global state, so a spec may move to another thread.
pub struct Spec {
    h: *mut gcut_spec,
}

unsafe impl Send for Spec {}

impl Spec {
    /// Parses a `.gce` file; a syntax error is `Err` with `file:line:col: message`.
    pub fn from_file(path: &str) -> Result<Spec, Error> {
        check_index_width()?;
        let p = c_string("spec path", path)?;
        let mut h = ptr::null_mut();
        let mut d = empty_diag();
        let st = unsafe { gcut_spec_parse_file(&mut h, p.as_ptr(), ptr::null(), &mut d) };
        if st != GCUT_OK {
            return Err(diag_error(st, &d));
        }
        Ok(Spec { h })
    }

    /// Parses spec text; `name` is used in messages (`name:line:col: ...`; "" gives
    /// "<spec>").
    pub fn parse(spec_text: &str, name: &str) -> Result<Spec, Error> {
        check_index_width()?;
        let n = c_string("spec name", if name.is_empty() { "<spec>" } else { name })?;
        let mut h = ptr::null_mut();
        let mut d = empty_diag();
        let st = unsafe {
            gcut_spec_parse(&mut h, spec_text.as_ptr() as *const c_char, spec_text.len(), n.as_ptr(),
                            ptr::null(), &mut d)
        };
        if st != GCUT_OK {
            return Err(diag_error(st, &d));
        }
        Ok(Spec { h })
    }

    fn check(&self, st: GcutStatus) -> Result<(), Error> {
        crate::result(st, || unsafe { gcut_spec_errmsg(self.h) })
    }

    /// What `gcut describe` prints: inputs, parameters with ranges, outputs.
    pub fn describe(&self) -> String {
        let mut need = 0usize;
        unsafe { gcut_spec_describe(self.h, ptr::null_mut(), 0, &mut need) };
        let mut buf = vec![0u8; need.max(1)];
        unsafe { gcut_spec_describe(self.h, buf.as_mut_ptr() as *mut c_char, buf.len(), ptr::null_mut()) };
        text(buf.as_ptr() as *const c_char)
    }

    /// Names of the declared outputs, in order (`output("label")` also gives the label map).
    pub fn output_names(&self) -> Vec<String> {
        let n = unsafe { gcut_spec_output_count(self.h) };
        (0..n.max(0))
            .map(|i| {
                let mut name: *const c_char = ptr::null();
                unsafe { gcut_spec_output_info(self.h, i, &mut name, ptr::null_mut()) };
                text(name)
            })
            .collect()
    }

    pub fn set_param(&mut self, name: &str, value: f64) -> Result<(), Error> {
        let n = c_string("set_param", name)?;
        self.check(unsafe { gcut_spec_set_param(self.h, n.as_ptr(), value) })
    }

    /// A value as text, as `gcut run --set` takes it: a decimal number, true/false
    /// (on/off, yes/no) for a boolean, or a choice name.
    pub fn set_param_str(&mut self, name: &str, value: &str) -> Result<(), Error> {
        let n = c_string("set_param", name)?;
        let v = c_string("set_param", value)?;
        self.check(unsafe { gcut_spec_set_param_str(self.h, n.as_ptr(), v.as_ptr()) })
    }

    pub fn get_param(&self, name: &str) -> Result<f64, Error> {
        let n = c_string("get_param", name)?;
        let mut v = 0.0;
        self.check(unsafe { gcut_spec_get_param(self.h, n.as_ptr(), &mut v) })?;
        Ok(v)
    }

    /// Binds (copies) an array to a declared input; sizes and channels are checked.
    pub fn bind(&mut self, name: &str, a: &Array) -> Result<(), Error> {
        let n = c_string("bind", name)?;
        let c = a.as_c()?;
        self.check(unsafe { gcut_spec_bind(self.h, n.as_ptr(), &c) })
    }

    /// Forgets the array bound to `name`, or to every input with `None`.
    pub fn unbind(&mut self, name: Option<&str>) -> Result<(), Error> {
        let n = match name {
            Some(s) => Some(c_string("unbind", s)?),
            None => None,
        };
        self.check(unsafe { gcut_spec_unbind(self.h, n.as_ref().map_or(ptr::null(), |c| c.as_ptr())) })
    }

    /// View `view` of a camera-set input: image and row-major 3x4 projection
    /// matrix (`None`: [I | 0]).  Views are bound in order 0, 1, 2, ...
    pub fn bind_view(&mut self, name: &str, view: usize, image: &Array, p: Option<&[f64; 12]>) -> Result<(), Error> {
        let n = c_string("bind_view", name)?;
        let c = image.as_c()?;
        let v = c_int::try_from(view).map_err(|_| invalid(format!("bind_view: view {}", view)))?;
        self.check(unsafe { gcut_spec_bind_view(self.h, n.as_ptr(), v, &c, p.map_or(ptr::null(), |m| m.as_ptr())) })
    }

    /// Builds the costs (if needed), optimizes and computes the outputs; returns the energy.
    pub fn run(&mut self) -> Result<f64, Error> {
        let mut e = 0.0;
        self.check(unsafe { gcut_spec_run(self.h, &mut e) })?;
        Ok(e)
    }

    /// `run` with a callback after every move: `f(cycle, label, energy)` returns
    /// `true` to go on, `false` to stop (then `Err` with GCUT_ECANCELLED; the best
    /// result so far can be read).  The binary and Roy-Cox models make one max-flow
    /// and call it once, after it (label -1).  A panic in `f` stops the run and is resumed
    /// here once the library has returned (the spec stays usable).
    pub fn run_with_progress<F: FnMut(i32, i32, f64) -> bool>(&mut self, f: F) -> Result<f64, Error> {
        let h = self.h;
        let mut e = 0.0;
        let st = progress::with_callback(
            f,
            |cb, ud| unsafe { gcut_spec_set_progress(h, cb, ud) },
            || unsafe { gcut_spec_run(h, &mut e) },
        );
        self.check(st)?;
        Ok(e)
    }

    /// A result of the last run: a declared output by name, or `"label"` (the label values).
    pub fn output(&self, name: &str) -> Result<Array, Error> {
        let n = c_string("output", name)?;
        let mut a = gcut_array { w: 0, h: 0, d: 0, c: 0, data: ptr::null_mut() };
        self.check(unsafe { gcut_spec_output(self.h, 0, n.as_ptr(), &mut a) })?;
        let len = (a.w as usize) * (a.h as usize) * (a.d as usize) * (a.c as usize);
        // copied out: the library's buffer changes at the next bind/run
        let data = if len == 0 || a.data.is_null() { Vec::new() }
                   else { unsafe { std::slice::from_raw_parts(a.data, len) }.to_vec() };
        Ok(Array { w: a.w as usize, h: a.h as usize, d: a.d as usize, c: a.c as usize, data })
    }

    fn stat(&self, what: c_int) -> Result<f64, Error> {
        let mut v = 0.0;
        self.check(unsafe { gcut_spec_stat(self.h, what, &mut v) })?;
        Ok(v)
    }

    /// Label indices of the last run, one per site (x fastest).
    pub fn labels(&self) -> Result<Vec<i32>, Error> {
        let n = self.stat(GCUT_SPEC_STAT_SITES)?;
        let n = if n >= 0.0 && n <= usize::MAX as f64 { n as usize } else { 0 };
        let mut out = vec![0 as c_int; n];
        self.check(unsafe { gcut_spec_get_labels(self.h, out.as_mut_ptr(), n) })?;
        Ok(out)
    }

    /// The labeling the next run starts from (warm start), one label index per site.
    pub fn set_labels(&mut self, labels: &[i32]) -> Result<(), Error> {
        self.check(unsafe { gcut_spec_set_labels(self.h, labels.as_ptr(), labels.len()) })
    }

    /// Forgets a labeling given by `set_labels` (the next run starts cold).
    pub fn clear_labels(&mut self) -> Result<(), Error> {
        self.check(unsafe { gcut_spec_set_labels(self.h, ptr::null(), 0) })
    }
}

impl Drop for Spec {
    fn drop(&mut self) {
        unsafe { gcut_spec_free(self.h) }
    }
}
