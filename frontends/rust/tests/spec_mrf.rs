// The multi-label optimizers and the energy specs through the Rust FFI: brute
// force on small energies, a synthetic random-dot stereo pair through
// energies/stereo-potts.gce, and errors, cancellation and panics in callbacks
// coming back as values (never a crash).
use gcut_sys::mrf::*;
use gcut_sys::spec::{Array, Spec};
use gcut_sys::GCUT_EINVAL;

const GCUT_ENOTREGULAR: i32 = 4;
const GCUT_EPARSE: i32 = 7;
const GCUT_ERANGE: i32 = 3;
const GCUT_ECANCELLED: i32 = 10;

mod common;
use common::Rng;

/// E(f) on a w x h 4-connected grid with unit weights.
fn energy(w: usize, h: usize, l: usize, d: &[f64], v: &dyn Fn(usize, usize) -> f64, f: &[usize]) -> f64 {
    let mut e: f64 = (0..w * h).map(|p| d[p * l + f[p]]).sum();
    for y in 0..h {
        for x in 0..w {
            let p = y * w + x;
            if x + 1 < w { e += v(f[p], f[p + 1]); }
            if y + 1 < h { e += v(f[p], f[p + w]); }
        }
    }
    e
}

fn brute_min(w: usize, h: usize, l: usize, d: &[f64], v: &dyn Fn(usize, usize) -> f64) -> f64 {
    let n = w * h;
    let mut f = vec![0usize; n];
    let mut best = f64::INFINITY;
    loop {
        best = best.min(energy(w, h, l, d, v, &f));
        let mut k = 0;
        while k < n && f[k] == l - 1 { f[k] = 0; k += 1; }
        if k == n { return best; }
        f[k] += 1;
    }
}

fn grid_mrf(w: usize, h: usize, l: usize, d: &[f64]) -> Mrf {
    let mut m = Mrf::new(w * h, l).unwrap();
    m.set_data_costs(d).unwrap();
    m.set_grid([w, h, 1], 4, None).unwrap();
    m
}

#[test]
fn optimizers_against_brute_force() {
    let mut rng = Rng(0x9E3779B97F4A7C15);
    let (w, h, l) = (3usize, 2usize, 3usize);
    for _ in 0..60 {
        let d: Vec<f64> = (0..w * h * l).map(|_| rng.below(20) as f64).collect();
        let s = 1.0 + rng.below(6) as f64;
        // exact: V = s |a - b| (convex) -> the global minimum
        let mut m = grid_mrf(w, h, l, &d);
        m.set_smooth(V_LINEAR, s, -1.0).unwrap();
        let e = m.optimize(OPT_EXACT).unwrap();
        let lin = |a: usize, b: usize| s * (a as f64 - b as f64).abs();
        let best = brute_min(w, h, l, &d, &lin);
        assert!((e - best).abs() < 1e-9, "exact {} brute force {}", e, best);
        let f: Vec<usize> = m.labels().unwrap().iter().map(|&x| x as usize).collect();
        assert!((energy(w, h, l, &d, &lin, &f) - e).abs() < 1e-9);
        // expansion on Potts: within 2x of the optimum, energy as reported
        let mut m = grid_mrf(w, h, l, &d);
        m.set_smooth(V_POTTS, s, 0.0).unwrap();
        let e = m.optimize(OPT_EXPANSION).unwrap();
        let potts = |a: usize, b: usize| if a != b { s } else { 0.0 };
        let best = brute_min(w, h, l, &d, &potts);
        assert!(e <= 2.0 * best + 1e-9 && e >= best - 1e-9, "expansion {} optimum {}", e, best);
        let f: Vec<usize> = m.labels().unwrap().iter().map(|&x| x as usize).collect();
        assert!((energy(w, h, l, &d, &potts, &f) - e).abs() < 1e-9);
        assert!((m.energy().unwrap() - e).abs() < 1e-9);
        // swap on truncated quadratic from a random start: never above the start
        let start: Vec<i32> = (0..w * h).map(|_| rng.below(l as u64) as i32).collect();
        let mut m = grid_mrf(w, h, l, &d);
        m.set_smooth(V_QUADRATIC, s, 2.0).unwrap();
        m.set_labels(&start).unwrap();
        let e0 = m.energy().unwrap();
        let e = m.optimize(OPT_SWAP).unwrap();
        assert!(e <= e0 + 1e-9, "swap raised the energy {} -> {}", e0, e);
    }
}

#[test]
fn mrf_errors_are_values() {
    let mut m = Mrf::new(4, 3).unwrap();
    let e = m.set_data_costs(&[0.0; 5]).unwrap_err();
    assert_eq!(e.status, GCUT_EINVAL);
    assert!(!e.message.is_empty());
    m.set_data_costs(&[0.0; 12]).unwrap();
    // not a metric: V(0,2) = 5 > V(0,1) + V(1,2) = 2
    let t = [0.0, 1.0, 5.0, 1.0, 0.0, 1.0, 5.0, 1.0, 0.0];
    m.set_smooth_table(V_TABLE, &t).unwrap();
    m.set_grid([2, 2, 1], 4, None).unwrap();
    let e = m.optimize(OPT_EXPANSION).unwrap_err();
    assert_eq!(e.status, GCUT_ENOTREGULAR, "{}", e.message);
    assert!(e.message.contains("V(0,2)=5 > V(0,1)+V(1,2)=2"), "{}", e.message);
    // the object stays usable: swap accepts this semimetric
    m.optimize(OPT_SWAP).unwrap();
    let e = m.add_neighbors(&[0, 1], &[1], None).unwrap_err();
    assert_eq!(e.status, GCUT_EINVAL);
    assert!(Mrf::new(4, 0).is_err());
    assert_eq!(grid_offsets(4).unwrap(), vec![[1, 0, 0], [0, 1, 0]]);
    assert!(grid_offsets(5).is_none());
}

#[test]
fn mrf_progress_cancel_and_panic() {
    let (w, h, l) = (6usize, 5usize, 4usize);
    let mut rng = Rng(7);
    let d: Vec<f64> = (0..w * h * l).map(|_| rng.below(30) as f64).collect();
    let mut m = grid_mrf(w, h, l, &d);
    m.set_smooth(V_POTTS, 3.0, 0.0).unwrap();
    let mut calls = 0;
    let e = m.optimize_with_progress(OPT_EXPANSION, |_c, _l, _e| { calls += 1; false }).unwrap_err();
    assert_eq!(e.status, GCUT_ECANCELLED, "{}", e.message);
    assert_eq!(calls, 1);
    assert_eq!(m.labels().unwrap().len(), w * h);
    // a panic in the callback is resumed here, after the library has returned
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        m.optimize_with_progress(OPT_EXPANSION, |_c, _l, _e| panic!("stop from Rust"))
    }));
    let p = r.unwrap_err();
    assert_eq!(p.downcast_ref::<&str>().copied(), Some("stop from Rust"));
    // and the object still works, without the callback
    let e1 = m.optimize(OPT_EXPANSION).unwrap();
    let mut energies = Vec::new();
    let e2 = m.optimize_with_progress(OPT_EXPANSION, |_c, _l, e| { energies.push(e); true }).unwrap();
    assert!(e2 <= e1 + 1e-9 && !energies.is_empty());
    assert!(energies.windows(2).all(|x| x[1] <= x[0] + 1e-9), "{:?}", energies);
}

fn spec_path(name: &str) -> String {
    format!("{}/../../energies/{}", env!("CARGO_MANIFEST_DIR"), name)
}

/// A random-dot pair for stereo-potts' convention (left (x, y) is right (x - d, y)):
/// background at disparity 2, a square at 5.  Returns (left, right, truth).
fn random_dot(w: usize, h: usize) -> (Array, Array, Vec<i32>) {
    let mut rng = Rng(12345);
    let mut right = vec![0f32; w * h * 3];
    for v in right.iter_mut() { *v = rng.below(256) as f32; }
    let mut truth = vec![2i32; w * h];
    for y in h / 4..3 * h / 4 {
        for x in w / 4..3 * w / 4 { truth[y * w + x] = 5; }
    }
    let mut left = vec![0f32; w * h * 3];
    for y in 0..h {
        for x in 0..w {
            let d = truth[y * w + x] as usize;
            for c in 0..3 {
                left[(y * w + x) * 3 + c] = if x >= d { right[(y * w + x - d) * 3 + c] } else { rng.below(256) as f32 };
            }
        }
    }
    (Array::image(w, h, 3, left).unwrap(), Array::image(w, h, 3, right).unwrap(), truth)
}

/// A two-view spec with 8 disparities and a random-dot pair of w x h bound.
fn bound_pair(spec: &str, w: usize, h: usize) -> Spec {
    let (left, right, _) = random_dot(w, h);
    let mut s = Spec::from_file(&spec_path(spec)).unwrap();
    s.set_param("disparities", 8.0).unwrap();
    s.bind("left", &left).unwrap();
    s.bind("right", &right).unwrap();
    s
}

#[test]
fn stereo_spec_on_random_dots() {
    let (w, h) = (64usize, 48usize);
    let (left, right, truth) = random_dot(w, h);
    let mut s = Spec::from_file(&spec_path("stereo-potts.gce")).unwrap();
    assert!(s.describe().contains("disparities"));
    assert_eq!(s.output_names(), vec!["disparity".to_string()]);
    s.set_param_str("disparities", "8").unwrap();
    s.set_param("scale", 1.0).unwrap();
    assert_eq!(s.get_param("disparities").unwrap(), 8.0);
    s.bind("left", &left).unwrap();
    s.bind("right", &right).unwrap();
    let e = s.run().unwrap();
    assert!(e.is_finite() && e > 0.0);
    let disp = s.output("disparity").unwrap();
    assert_eq!((disp.w, disp.h, disp.d, disp.c), (w, h, 1, 1));
    let labels = s.labels().unwrap();
    assert_eq!(labels.len(), w * h);
    // away from the left border (no match there) and from the square's edges
    let (mut n, mut ok) = (0, 0);
    for y in 0..h {
        for x in 8..w {
            let near = |a: usize, b: usize| (a as i64 - b as i64).abs() <= 2;
            if near(x, w / 4) || near(x, 3 * w / 4) || near(y, h / 4) || near(y, 3 * h / 4) { continue; }
            n += 1;
            let p = y * w + x;
            assert_eq!(disp.data[p], labels[p] as f32);
            if labels[p] == truth[p] { ok += 1; }
        }
    }
    assert!(ok as f64 >= 0.97 * n as f64, "{} of {} pixels right", ok, n);
    // warm start from the result: the energy does not rise
    s.set_labels(&labels).unwrap();
    let e2 = s.run().unwrap();
    assert!(e2 <= e + 1e-6, "{} -> {}", e, e2);
    // cancelled at the first move; the spec still runs afterwards
    let err = s.run_with_progress(|_c, _l, _e| false).unwrap_err();
    assert_eq!(err.status, GCUT_ECANCELLED, "{}", err.message);
    let mut moves = 0;
    let e3 = s.run_with_progress(|_c, _l, _e| { moves += 1; true }).unwrap();
    assert!(moves >= 8 && (e3 - e).abs() <= 1e-6 * e, "{} moves, {} vs {}", moves, e3, e);
    // a new size after unbind
    let (l2, r2, _) = random_dot(32, 24);
    assert!(s.bind("left", &l2).is_err());           // 'right' is still 64x48
    s.unbind(None).unwrap();
    s.bind("left", &l2).unwrap();
    s.bind("right", &r2).unwrap();
    s.run().unwrap();
    assert_eq!(s.output("disparity").unwrap().w, 32);
}

#[test]
fn spec_errors_are_values() {
    let e = Spec::parse("input img : gray\nlabels 0 .. 3\ndata = nope\n", "t.gce").err().unwrap();
    assert_eq!(e.status, GCUT_EPARSE);
    assert!(e.message.starts_with("t.gce:3:8: ") && e.message.contains("nope"), "{}", e.message);
    let e = Spec::from_file("/nonexistent/x.gce").err().unwrap();
    assert!(e.message.contains("/nonexistent/x.gce"), "{}", e.message);
    let mut s = Spec::from_file(&spec_path("stereo-potts.gce")).unwrap();
    let e = s.set_param_str("disparities", "0x10").unwrap_err();
    assert_eq!(e.status, GCUT_ERANGE);
    assert!(e.message.contains("is not a number"), "{}", e.message);
    let e = s.set_param("lambada", 1.0).unwrap_err();
    assert!(e.message.contains("unknown parameter 'lambada'"), "{}", e.message);
    let e = s.set_param("bad\0name", 1.0).unwrap_err();
    assert_eq!(e.status, GCUT_EINVAL);
    let gray = Array::image(4, 4, 1, vec![0.0; 16]).unwrap();
    let e = s.bind("left", &gray).unwrap_err();     // left is rgb
    assert!(e.message.contains("left"), "{}", e.message);
    assert!(s.run().is_err());                       // nothing bound
    assert!(s.output("disparity").is_err());         // no run yet
    assert!(Array::image(4, 4, 3, vec![0.0; 47]).is_err());
    assert!(Array::image(0, 4, 3, vec![]).is_err());
}

#[test]
fn handles_move_to_threads() {
    // one graph, energy, MRF and spec per thread, built here and solved there
    let mut g = gcut_sys::Graph::new().unwrap();
    let n0 = g.add_nodes(2).unwrap();
    g.add_tweights(n0, 3.0, 1.0).unwrap();
    g.add_tweights(n0 + 1, 0.0, 5.0).unwrap();
    g.add_edge(n0, n0 + 1, 2.0, 0.0).unwrap();
    let mut en = gcut_sys::Energy::new().unwrap();
    let x = en.add_vars(1).unwrap();
    en.add_term1(x, 2.0, 1.0).unwrap();
    let mut s = bound_pair("stereo-potts.gce", 32, 24);
    let mut m = grid_mrf(2, 1, 2, &[0.0, 1.0, 1.0, 0.0]);
    m.set_smooth(V_POTTS, 5.0, 0.0).unwrap();
    let t = std::thread::spawn(move || {
        (g.maxflow().unwrap(), en.minimize().unwrap(), s.run().unwrap(), m.optimize(OPT_EXPANSION).unwrap())
    });
    let (f, e, se, me) = t.join().unwrap();
    assert_eq!(f, 3.0);
    assert_eq!(e, 1.0);
    assert!(se.is_finite());
    assert_eq!(me, 1.0);
}

#[test]
fn arrays_are_checked_when_bound() {
    // the fields are public: sizes changed after Array::new are checked again, so the
    // library never reads past the samples (it read 16M floats from an empty Vec)
    let mut s = Spec::from_file(&spec_path("restore-potts.gce")).unwrap();
    let mut a = Array::image(4, 4, 1, vec![0.0; 16]).unwrap();
    a.w = 4096;
    a.h = 4096;
    let e = s.bind("image", &a).unwrap_err();
    assert_eq!(e.status, GCUT_EINVAL);
    assert!(e.message.contains("needs 16777216 samples, got 16"), "{}", e.message);
    let b = Array { w: 64, h: 64, d: 1, c: 3, data: Vec::new() };
    let mut m = Spec::from_file(&spec_path("multicam.gce")).unwrap();
    assert!(m.bind_view("views", 0, &b, None).unwrap_err().message.contains("needs 12288 samples, got 0"));
    let c = Array { w: usize::MAX, h: 2, d: 1, c: 1, data: Vec::new() };
    assert!(s.bind("image", &c).is_err());
}

#[test]
fn one_maxflow_models_report_and_cancel() {
    // roy: one max-flow, the callback once after it; false is a cancel with the result kept
    let (w, h) = (32usize, 24usize);
    let mut s = bound_pair("roy.gce", w, h);
    let mut calls = 0;
    let e = s.run_with_progress(|_c, l, _e| { calls += 1; assert_eq!(l, -1); true }).unwrap();
    assert_eq!(calls, 1);
    let err = s.run_with_progress(|_c, _l, _e| false).unwrap_err();
    assert_eq!(err.status, GCUT_ECANCELLED, "{}", err.message);
    assert_eq!(s.output("label").unwrap().data.len(), w * h);
    assert!(e.is_finite());
    // warm start cleared
    let mut k = bound_pair("stereo-potts.gce", w, h);
    k.set_labels(&vec![0; w * h]).unwrap();
    k.clear_labels().unwrap();
    k.run().unwrap();
    let e = Spec::parse("nonsense", "").err().unwrap();
    assert!(e.message.starts_with("<spec>:1:"), "{}", e.message);
}
