//! `gcut-sys`: the libgcut C ABI from Rust (`extern "C"`), and a thin safe layer.
//!
//! Only `std` is used.  The raw declarations mirror `libgc/include/gcut_graph.h`
//! and `gcut_energy.h`; the safe `Graph` and `Energy` free their handle on drop
//! and turn a non-zero `gcut_status` into `Err(Error)` carrying the library's
//! per-handle message.  Module `spec` runs energy specs (`.gce` files: stereo,
//! restoration, segmentation, multi-view), module `mrf` the multi-label
//! optimizers (expansion, swap, exact convex), both with progress callbacks.
//!
//! ```no_run
//! let mut g = gcut_sys::Graph::new().unwrap();
//! let n0 = g.add_nodes(2).unwrap();
//! g.add_tweights(n0, 3.0, 1.0).unwrap();
//! g.add_tweights(n0 + 1, 0.0, 5.0).unwrap();
//! g.add_edge(n0, n0 + 1, 2.0, 0.0).unwrap();
//! assert_eq!(g.maxflow().unwrap(), 3.0);
//! ```

pub mod mrf;
pub mod progress;
pub mod spec;

use std::ffi::CStr;
use std::fmt;
use std::os::raw::{c_char, c_double, c_int, c_uchar, c_uint, c_void};
use std::ptr;

/// `gcut_index`: a 32-bit int by default, `long` for a library built with
/// `make INDEX64=1` (build this crate with GCUT_INDEX64=1 then).  `Graph::new`
/// and `Energy::new` check the width against `gcut_index_bits()`.
#[cfg(not(gcut_index64))]
pub type GcutIndex = c_int;
#[cfg(gcut_index64)]
pub type GcutIndex = std::os::raw::c_long;
pub type GcutStatus = c_int;

pub const GCUT_OK: GcutStatus = 0;
pub const GCUT_ENOMEM: GcutStatus = 1;
pub const GCUT_EINVAL: GcutStatus = 2;
pub const GCUT_ERANGE: GcutStatus = 3;
pub const GCUT_ENOTREGULAR: GcutStatus = 4;
pub const GCUT_EOVERFLOW: GcutStatus = 5;
pub const GCUT_EMISUSE: GcutStatus = 6;
pub const GCUT_EINFINITE: GcutStatus = 12;
pub const GCUT_SOURCE: c_int = 0;
pub const GCUT_SINK: c_int = 1;
pub const GCUT_REUSE_TREES: c_int = 1;

#[repr(C)]
pub struct gcut_graph {
    _private: [u8; 0],
}
#[repr(C)]
pub struct gcut_energy {
    _private: [u8; 0],
}

extern "C" {
    pub fn gcut_strerror(code: GcutStatus) -> *const c_char;
    pub fn gcut_version_number() -> c_uint;
    pub fn gcut_version_string() -> *const c_char;
    pub fn gcut_index_bits() -> c_int;

    pub fn gcut_graph_create(out: *mut *mut gcut_graph, node_hint: GcutIndex, edge_hint: GcutIndex,
                             a: *const c_void) -> GcutStatus;
    pub fn gcut_graph_free(g: *mut gcut_graph);
    pub fn gcut_graph_errmsg(g: *const gcut_graph) -> *const c_char;
    pub fn gcut_graph_add_nodes(g: *mut gcut_graph, n: GcutIndex, first: *mut GcutIndex) -> GcutStatus;
    pub fn gcut_graph_node_count(g: *const gcut_graph) -> GcutIndex;
    pub fn gcut_graph_edge_count(g: *const gcut_graph) -> GcutIndex;
    pub fn gcut_graph_add_edge(g: *mut gcut_graph, i: GcutIndex, j: GcutIndex, cap: c_double,
                               rev: c_double, edge: *mut GcutIndex) -> GcutStatus;
    pub fn gcut_graph_add_edges(g: *mut gcut_graph, n: usize, i: *const GcutIndex, j: *const GcutIndex,
                                cap: *const c_double, rev: *const c_double) -> GcutStatus;
    pub fn gcut_graph_add_tweights(g: *mut gcut_graph, i: GcutIndex, cap_source: c_double,
                                   cap_sink: c_double) -> GcutStatus;
    pub fn gcut_graph_maxflow(g: *mut gcut_graph, flags: c_int, flow: *mut c_double) -> GcutStatus;
    pub fn gcut_graph_segment(g: *const gcut_graph, i: GcutIndex) -> c_int;
    pub fn gcut_graph_get_segments(g: *const gcut_graph, out: *mut c_uchar, n: usize) -> GcutStatus;

    pub fn gcut_energy_create(out: *mut *mut gcut_energy, var_hint: GcutIndex, term_hint: GcutIndex,
                              a: *const c_void) -> GcutStatus;
    pub fn gcut_energy_free(e: *mut gcut_energy);
    pub fn gcut_energy_errmsg(e: *const gcut_energy) -> *const c_char;
    pub fn gcut_energy_add_vars(e: *mut gcut_energy, n: GcutIndex, first: *mut GcutIndex) -> GcutStatus;
    pub fn gcut_energy_add_constant(e: *mut gcut_energy, c: c_double) -> GcutStatus;
    pub fn gcut_energy_add_term1(e: *mut gcut_energy, x: GcutIndex, e0: c_double, e1: c_double)
                                 -> GcutStatus;
    pub fn gcut_energy_add_term2(e: *mut gcut_energy, x: GcutIndex, y: GcutIndex, t: *const c_double)
                                 -> GcutStatus;
    pub fn gcut_energy_add_term3(e: *mut gcut_energy, x: GcutIndex, y: GcutIndex, z: GcutIndex,
                                 t: *const c_double) -> GcutStatus;
    pub fn gcut_energy_minimize(e: *mut gcut_energy, flags: c_int, value: *mut c_double) -> GcutStatus;
    pub fn gcut_energy_value(e: *const gcut_energy, x: GcutIndex) -> c_int;
}

/// A failed call: the status code and the handle's message.
#[derive(Debug, Clone, PartialEq)]
pub struct Error {
    pub status: GcutStatus,
    pub message: String,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} (status {})", self.message, self.status)
    }
}

impl std::error::Error for Error {}

fn text(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// `Ok` for GCUT_OK, else the status with the handle's message (read only then).
pub(crate) fn result(st: GcutStatus, errmsg: impl FnOnce() -> *const c_char) -> Result<(), Error> {
    if st == GCUT_OK {
        Ok(())
    } else {
        Err(Error { status: st, message: text(errmsg()) })
    }
}

/// Static text of a status code.
pub fn strerror(code: GcutStatus) -> String {
    text(unsafe { gcut_strerror(code) })
}

pub fn version() -> String {
    text(unsafe { gcut_version_string() })
}

fn check_index_width() -> Result<(), Error> {
    let bits = unsafe { gcut_index_bits() };
    if bits as usize != 8 * std::mem::size_of::<GcutIndex>() {
        return Err(Error { status: GCUT_EINVAL,
                           message: format!("the libgcut loaded uses {}-bit ids but this crate was built for \
                                            {}-bit ones: build both alike (`make INDEX64=1` with \
                                            GCUT_INDEX64=1 for this crate, or neither)",
                                            bits, 8 * std::mem::size_of::<GcutIndex>()) });
    }
    Ok(())
}

/// An s-t max-flow graph.  `Send` (the library keeps no global state: separate
/// graphs on separate threads are safe), not `Sync`.
pub struct Graph {
    h: *mut gcut_graph,
}

unsafe impl Send for Graph {}

impl Graph {
    pub fn new() -> Result<Graph, Error> {
        check_index_width()?;
        let mut h = ptr::null_mut();
        let st = unsafe { gcut_graph_create(&mut h, 0, 0, ptr::null()) };
        if st != GCUT_OK {
            return Err(Error { status: st, message: strerror(st) });
        }
        Ok(Graph { h })
    }

    fn check(&self, st: GcutStatus) -> Result<(), Error> {
        result(st, || unsafe { gcut_graph_errmsg(self.h) })
    }

    /// Adds n nodes and returns the first id.
    pub fn add_nodes(&mut self, n: GcutIndex) -> Result<GcutIndex, Error> {
        let mut first = 0;
        self.check(unsafe { gcut_graph_add_nodes(self.h, n, &mut first) })?;
        Ok(first)
    }

    pub fn node_count(&self) -> GcutIndex {
        unsafe { gcut_graph_node_count(self.h) }
    }

    pub fn edge_count(&self) -> GcutIndex {
        unsafe { gcut_graph_edge_count(self.h) }
    }

    pub fn add_edge(&mut self, i: GcutIndex, j: GcutIndex, cap: f64, rev: f64) -> Result<GcutIndex, Error> {
        let mut e = -1;
        self.check(unsafe { gcut_graph_add_edge(self.h, i, j, cap, rev, &mut e) })?;
        Ok(e)
    }

    /// Bulk edges: slices of equal length.
    pub fn add_edges(&mut self, i: &[GcutIndex], j: &[GcutIndex], cap: &[f64], rev: &[f64]) -> Result<(), Error> {
        let n = i.len();
        if j.len() != n || cap.len() != n || rev.len() != n {
            return Err(Error { status: GCUT_EINVAL, message: "add_edges: slices of different lengths".into() });
        }
        self.check(unsafe { gcut_graph_add_edges(self.h, n, i.as_ptr(), j.as_ptr(), cap.as_ptr(), rev.as_ptr()) })
    }

    pub fn add_tweights(&mut self, i: GcutIndex, cap_source: f64, cap_sink: f64) -> Result<(), Error> {
        self.check(unsafe { gcut_graph_add_tweights(self.h, i, cap_source, cap_sink) })
    }

    pub fn maxflow(&mut self) -> Result<f64, Error> {
        let mut f = 0.0;
        self.check(unsafe { gcut_graph_maxflow(self.h, 0, &mut f) })?;
        Ok(f)
    }

    /// GCUT_SOURCE (0) or GCUT_SINK (1); None if out of range / not solved.
    pub fn segment(&self, i: GcutIndex) -> Option<c_int> {
        let s = unsafe { gcut_graph_segment(self.h, i) };
        if s < 0 { None } else { Some(s) }
    }

    pub fn segments(&self) -> Result<Vec<u8>, Error> {
        let n = self.node_count() as usize;
        let mut out = vec![0u8; n];
        self.check(unsafe { gcut_graph_get_segments(self.h, out.as_mut_ptr(), n) })?;
        Ok(out)
    }
}

impl Drop for Graph {
    fn drop(&mut self) {
        unsafe { gcut_graph_free(self.h) }
    }
}

/// A binary energy with 1-, 2- and 3-variable terms.  `Send`, not `Sync`.
pub struct Energy {
    h: *mut gcut_energy,
}

unsafe impl Send for Energy {}

impl Energy {
    pub fn new() -> Result<Energy, Error> {
        check_index_width()?;
        let mut h = ptr::null_mut();
        let st = unsafe { gcut_energy_create(&mut h, 0, 0, ptr::null()) };
        if st != GCUT_OK {
            return Err(Error { status: st, message: strerror(st) });
        }
        Ok(Energy { h })
    }

    fn check(&self, st: GcutStatus) -> Result<(), Error> {
        result(st, || unsafe { gcut_energy_errmsg(self.h) })
    }

    pub fn add_vars(&mut self, n: GcutIndex) -> Result<GcutIndex, Error> {
        let mut first = 0;
        self.check(unsafe { gcut_energy_add_vars(self.h, n, &mut first) })?;
        Ok(first)
    }

    pub fn add_constant(&mut self, c: f64) -> Result<(), Error> {
        self.check(unsafe { gcut_energy_add_constant(self.h, c) })
    }

    pub fn add_term1(&mut self, x: GcutIndex, e0: f64, e1: f64) -> Result<(), Error> {
        self.check(unsafe { gcut_energy_add_term1(self.h, x, e0, e1) })
    }

    /// t = [E00, E01, E10, E11] (first index = x).
    pub fn add_term2(&mut self, x: GcutIndex, y: GcutIndex, t: [f64; 4]) -> Result<(), Error> {
        self.check(unsafe { gcut_energy_add_term2(self.h, x, y, t.as_ptr()) })
    }

    /// t[4a + 2b + c] = E(x=a, y=b, z=c).
    pub fn add_term3(&mut self, x: GcutIndex, y: GcutIndex, z: GcutIndex, t: [f64; 8]) -> Result<(), Error> {
        self.check(unsafe { gcut_energy_add_term3(self.h, x, y, z, t.as_ptr()) })
    }

    pub fn minimize(&mut self) -> Result<f64, Error> {
        let mut v = 0.0;
        self.check(unsafe { gcut_energy_minimize(self.h, 0, &mut v) })?;
        Ok(v)
    }

    /// 0 or 1 in the last minimiser; None if out of range / not minimised.
    pub fn value(&self, x: GcutIndex) -> Option<u8> {
        let v = unsafe { gcut_energy_value(self.h, x) };
        if v < 0 { None } else { Some(v as u8) }
    }
}

impl Drop for Energy {
    fn drop(&mut self) {
        unsafe { gcut_energy_free(self.h) }
    }
}
