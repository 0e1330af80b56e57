//! Multi-label energies E(f) = sum_p D_p(f_p) + sum_pq w_pq V(f_p, f_q) from Rust:
//! alpha-expansion, alpha-beta swap and the exact convex minimum.  Mirrors
//! `libgc/include/gcut_mrf.h`.
//!
//! ```no_run
//! use gcut_sys::mrf::{Mrf, OPT_EXPANSION, V_POTTS};
//! let (w, h, labels) = (4usize, 3usize, 3usize);
//! let mut m = Mrf::new(w * h, labels).unwrap();
//! m.set_data_costs(&vec![1.0; w * h * labels]).unwrap();   // d[p * L + l]
//! m.set_smooth(V_POTTS, 2.0, 0.0).unwrap();
//! m.set_grid([w, h, 1], 4, None).unwrap();
//! let energy = m.optimize(OPT_EXPANSION).unwrap();
//! let f = m.labels().unwrap();
//! # let _ = (energy, f);
//! ```

use std::os::raw::{c_double, c_float, c_int, c_void};
use std::ptr;

use crate::progress::{self, GcutProgressFn};
use crate::spec::to_index;
use crate::{check_index_width, strerror, Error, GcutIndex, GcutStatus, GCUT_EINVAL, GCUT_OK};

#[repr(C)]
pub struct gcut_mrf {
    _private: [u8; 0],
}

/// V = (a != b) p0
pub const V_POTTS: c_int = 1;
/// V = min(|a - b|, p1) p0 (p1 < 0: no truncation)
pub const V_LINEAR: c_int = 2;
/// V = min((a - b)^2, p1) p0 (p1 < 0: no truncation)
pub const V_QUADRATIC: c_int = 3;
/// V = table[a L + b]
pub const V_TABLE: c_int = 4;
/// V = table[|a - b|], convex
pub const V_CONVEX: c_int = 5;

pub const OPT_EXPANSION: c_int = 1;
pub const OPT_SWAP: c_int = 2;
pub const OPT_EXACT: c_int = 3;

/// Options of `set_option` (see gcut_mrf.h): cycles (<= 0: until convergence),
/// label-order seed (0: in order), fallback for non-metric V.
pub const MRF_MAX_CYCLES: c_int = 1;
pub const MRF_SEED: c_int = 2;
pub const MRF_FALLBACK: c_int = 3;

extern "C" {
    pub fn gcut_mrf_create(out: *mut *mut gcut_mrf, n_sites: GcutIndex, n_labels: c_int, a: *const c_void)
                           -> GcutStatus;
    pub fn gcut_mrf_free(m: *mut gcut_mrf);
    pub fn gcut_mrf_errmsg(m: *const gcut_mrf) -> *const std::os::raw::c_char;
    pub fn gcut_mrf_set_option(m: *mut gcut_mrf, option: c_int, value: c_double) -> GcutStatus;
    pub fn gcut_mrf_set_data_costs(m: *mut gcut_mrf, d: *const c_double, n: usize) -> GcutStatus;
    pub fn gcut_mrf_set_data_costs_f(m: *mut gcut_mrf, d: *const c_float, n: usize) -> GcutStatus;
    pub fn gcut_mrf_set_smooth(m: *mut gcut_mrf, kind: c_int, p0: c_double, p1: c_double) -> GcutStatus;
    pub fn gcut_mrf_set_smooth_table(m: *mut gcut_mrf, kind: c_int, v: *const c_double, n: usize) -> GcutStatus;
    pub fn gcut_mrf_add_neighbors(m: *mut gcut_mrf, n: usize, s1: *const GcutIndex, s2: *const GcutIndex,
                                  w: *const c_double) -> GcutStatus;
    pub fn gcut_mrf_set_grid(m: *mut gcut_mrf, dims: *const GcutIndex, connectivity: c_int, weights: *const c_double,
                             n_weights: usize) -> GcutStatus;
    pub fn gcut_grid_offsets(connectivity: c_int, offsets: *mut c_int) -> c_int;
    pub fn gcut_mrf_set_labels(m: *mut gcut_mrf, labels: *const c_int, n: usize) -> GcutStatus;
    pub fn gcut_mrf_get_labels(m: *const gcut_mrf, labels: *mut c_int, n: usize) -> GcutStatus;
    pub fn gcut_mrf_set_progress(m: *mut gcut_mrf, f: GcutProgressFn, ud: *mut c_void) -> GcutStatus;
    pub fn gcut_mrf_optimize(m: *mut gcut_mrf, optimizer: c_int, energy: *mut c_double) -> GcutStatus;
    pub fn gcut_mrf_energy(m: *const gcut_mrf, energy: *mut c_double) -> GcutStatus;
}

/// The forward offsets (dx, dy, dz) of a grid connectivity (4, 8, 6, 18, 26), in
/// the order `set_grid`'s weights use; `None` for another connectivity.
pub fn grid_offsets(connectivity: i32) -> Option<Vec<[i32; 3]>> {
    let n = unsafe { gcut_grid_offsets(connectivity, ptr::null_mut()) };
    if n < 0 {
        return None;
    }
    let mut o = vec![0 as c_int; 3 * n as usize];
    unsafe { gcut_grid_offsets(connectivity, o.as_mut_ptr()) };
    Some(o.chunks(3).map(|c| [c[0], c[1], c[2]]).collect())
}

/// A multi-label energy over `n_sites` sites and `n_labels` labels.  `Send`, not `Sync`.
pub struct Mrf {
    h: *mut gcut_mrf,
    n_sites: usize,
}

unsafe impl Send for Mrf {}

impl Mrf {
    pub fn new(n_sites: usize, n_labels: usize) -> Result<Mrf, Error> {
        check_index_width()?;
        let ns = to_index("Mrf::new: sites", n_sites)?;
        let nl = c_int::try_from(n_labels)
            .map_err(|_| Error { status: GCUT_EINVAL, message: format!("Mrf::new: {} labels", n_labels) })?;
        let mut h = ptr::null_mut();
        let st = unsafe { gcut_mrf_create(&mut h, ns, nl, ptr::null()) };
        if st != GCUT_OK {
            return Err(Error { status: st, message: format!("Mrf::new({}, {}): {}", n_sites, n_labels, strerror(st)) });
        }
        Ok(Mrf { h, n_sites })
    }

    fn check(&self, st: GcutStatus) -> Result<(), Error> {
        crate::result(st, || unsafe { gcut_mrf_errmsg(self.h) })
    }

    pub fn set_option(&mut self, option: c_int, value: f64) -> Result<(), Error> {
        self.check(unsafe { gcut_mrf_set_option(self.h, option, value) })
    }

    /// `d[p * n_labels + l]` (the library checks the length).
    pub fn set_data_costs(&mut self, d: &[f64]) -> Result<(), Error> {
        self.check(unsafe { gcut_mrf_set_data_costs(self.h, d.as_ptr(), d.len()) })
    }

    pub fn set_data_costs_f32(&mut self, d: &[f32]) -> Result<(), Error> {
        self.check(unsafe { gcut_mrf_set_data_costs_f(self.h, d.as_ptr(), d.len()) })
    }

    /// `V_POTTS`, `V_LINEAR` or `V_QUADRATIC` with scale p0 and truncation p1.
    pub fn set_smooth(&mut self, kind: c_int, p0: f64, p1: f64) -> Result<(), Error> {
        self.check(unsafe { gcut_mrf_set_smooth(self.h, kind, p0, p1) })
    }

    /// `V_TABLE` (L * L values, `v[a L + b]`) or `V_CONVEX` (L values, `v[|a - b|]`).
    pub fn set_smooth_table(&mut self, kind: c_int, v: &[f64]) -> Result<(), Error> {
        self.check(unsafe { gcut_mrf_set_smooth_table(self.h, kind, v.as_ptr(), v.len()) })
    }

    /// Pairs (s1[k], s2[k]) with weights w[k] (`None`: 1), appended to those set before.
    pub fn add_neighbors(&mut self, s1: &[GcutIndex], s2: &[GcutIndex], w: Option<&[f64]>) -> Result<(), Error> {
        let n = s1.len();
        if s2.len() != n || w.map_or(false, |w| w.len() != n) {
            return Err(Error { status: GCUT_EINVAL,
                               message: format!("add_neighbors: {} first sites, {} second sites, {} weights",
                                                n, s2.len(), w.map_or(n, |w| w.len())) });
        }
        self.check(unsafe {
            gcut_mrf_add_neighbors(self.h, n, s1.as_ptr(), s2.as_ptr(), w.map_or(ptr::null(), |w| w.as_ptr()))
        })
    }

    /// Sites are a `dims[0] x dims[1] x dims[2]` grid, x fastest; connectivity 4/8
    /// (2-D) or 6/18/26 (3-D); weights `None` (all 1) or one block of n_sites per
    /// offset of `grid_offsets(connectivity)`.  Replaces the pairs set before.
    pub fn set_grid(&mut self, dims: [usize; 3], connectivity: i32, weights: Option<&[f64]>) -> Result<(), Error> {
        let d = [to_index("set_grid: dims[0]", dims[0])?, to_index("set_grid: dims[1]", dims[1])?,
                 to_index("set_grid: dims[2]", dims[2])?];
        let (wp, wn) = weights.map_or((ptr::null(), 0), |w| (w.as_ptr(), w.len()));
        self.check(unsafe { gcut_mrf_set_grid(self.h, d.as_ptr(), connectivity, wp, wn) })
    }

    /// Warm start: one label per site.
    pub fn set_labels(&mut self, labels: &[i32]) -> Result<(), Error> {
        self.check(unsafe { gcut_mrf_set_labels(self.h, labels.as_ptr(), labels.len()) })
    }

    pub fn labels(&self) -> Result<Vec<i32>, Error> {
        let mut out = vec![0 as c_int; self.n_sites];
        self.check(unsafe { gcut_mrf_get_labels(self.h, out.as_mut_ptr(), out.len()) })?;
        Ok(out)
    }

    /// Runs `OPT_EXPANSION`, `OPT_SWAP` or `OPT_EXACT` from the current labeling;
    /// returns E(f).  A V that does not suit the optimizer is `Err` (GCUT_ENOTREGULAR)
    /// naming the labels.
    pub fn optimize(&mut self, optimizer: c_int) -> Result<f64, Error> {
        let mut e = 0.0;
        self.check(unsafe { gcut_mrf_optimize(self.h, optimizer, &mut e) })?;
        Ok(e)
    }

    /// `optimize` with `f(cycle, label, energy)` after every move: `false` stops
    /// (Err GCUT_ECANCELLED; the labeling is the last accepted one).  A panic in
    /// `f` stops the run and is resumed after it.
    pub fn optimize_with_progress<F: FnMut(i32, i32, f64) -> bool>(&mut self, optimizer: c_int, f: F)
                                                                  -> Result<f64, Error> {
        let h = self.h;
        let mut e = 0.0;
        let st = progress::with_callback(
            f,
            |cb, ud| unsafe { gcut_mrf_set_progress(h, cb, ud) },
            || unsafe { gcut_mrf_optimize(h, optimizer, &mut e) },
        );
        self.check(st)?;
        Ok(e)
    }

    /// E(f) of the current labeling.
    pub fn energy(&self) -> Result<f64, Error> {
        let mut e = 0.0;
        self.check(unsafe { gcut_mrf_energy(self.h, &mut e) })?;
        Ok(e)
    }
}

impl Drop for Mrf {
    fn drop(&mut self) {
        unsafe { gcut_mrf_free(self.h) }
    }
}
