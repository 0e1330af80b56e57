//! Progress callbacks (`GcutProgressFn`) from Rust closures, shared by
//! `Spec::run_with_progress` and `Mrf::optimize_with_progress`.
//!
//! The closure lives on the caller's stack only for the one run: it is registered,
//! the run is made, and it is unregistered before returning, so the library never
//! holds a pointer to a closure that is gone.  A panic must not unwind through the
//! C frames (undefined behaviour): it is caught in the trampoline, the run is
//! cancelled (non-zero return), and the panic is resumed after the C call returns.

use std::any::Any;
use std::os::raw::{c_double, c_int, c_void};
use std::panic::{self, AssertUnwindSafe};
use std::ptr;

use crate::GcutStatus;

/// `int (*)(void *ud, int cycle, int label, double energy)`; non-zero cancels.
pub type GcutProgressFn = Option<unsafe extern "C" fn(*mut c_void, c_int, c_int, c_double) -> c_int>;

struct Trampoline<'a> {
    f: &'a mut dyn FnMut(i32, i32, f64) -> bool,
    panic: Option<Box<dyn Any + Send + 'static>>,
}

unsafe extern "C" fn call(ud: *mut c_void, cycle: c_int, label: c_int, energy: c_double) -> c_int {
    let t = &mut *(ud as *mut Trampoline);
    if t.panic.is_some() {
        return 1;
    }
    match panic::catch_unwind(AssertUnwindSafe(|| (t.f)(cycle, label, energy))) {
        Ok(true) => 0,
        Ok(false) => 1,
        Err(p) => {
            t.panic = Some(p);
            1
        }
    }
}

/// Registers `f` with `set(fn, ud)`, makes the call `run()`, unregisters with
/// `set(None, NULL)` and returns run's status (or the registration's failure).
pub(crate) fn with_callback<F, S, R>(mut f: F, set: S, run: R) -> GcutStatus
where
    F: FnMut(i32, i32, f64) -> bool,
    S: Fn(GcutProgressFn, *mut c_void) -> GcutStatus,
    R: FnOnce() -> GcutStatus,
{
    let mut t = Trampoline { f: &mut f, panic: None };
    let st = set(Some(call), &mut t as *mut Trampoline as *mut c_void);
    if st != 0 {
        return st;
    }
    let st = run();
    set(None, ptr::null_mut());
    if let Some(p) = t.panic.take() {
        panic::resume_unwind(p);
    }
    st
}
