// Tests of libgcut through the Rust FFI: max-flow against an independent
// Edmonds-Karp written here, binary energies against brute force, and errors
// coming back as statuses with messages (never a crash).
use gcut_sys::*;

mod common;
use common::Rng;

/// Edmonds-Karp on a dense capacity matrix; node n = source, n+1 = sink.
fn edmonds_karp(cap: &mut Vec<Vec<f64>>, s: usize, t: usize) -> f64 {
    let n = cap.len();
    let mut flow = 0.0;
    loop {
        let mut prev = vec![usize::MAX; n];
        prev[s] = s;
        let mut queue = std::collections::VecDeque::new();
        queue.push_back(s);
        while let Some(u) = queue.pop_front() {
            for v in 0..n {
                if prev[v] == usize::MAX && cap[u][v] > 0.0 {
                    prev[v] = u;
                    queue.push_back(v);
                }
            }
        }
        if prev[t] == usize::MAX {
            return flow;
        }
        let mut b = f64::INFINITY;
        let mut v = t;
        while v != s {
            let u = prev[v];
            b = b.min(cap[u][v]);
            v = u;
        }
        let mut v = t;
        while v != s {
            let u = prev[v];
            cap[u][v] -= b;
            cap[v][u] += b;
            v = u;
        }
        flow += b;
    }
}

#[test]
fn maxflow_matches_edmonds_karp_on_random_graphs() {
    let mut rng = Rng(0x9E3779B97F4A7C15);
    for case in 0..200 {
        let n = 2 + rng.below(12) as usize;
        let mut g = Graph::new().unwrap();
        let first = g.add_nodes(n as GcutIndex).unwrap();
        assert_eq!(first, 0);
        let mut cap = vec![vec![0.0f64; n + 2]; n + 2];
        for i in 0..n {
            let (a, b) = (rng.below(10) as f64, rng.below(10) as f64);
            g.add_tweights(i as GcutIndex, a, b).unwrap();
            cap[n][i] += a;
            cap[i][n + 1] += b;
        }
        let m = rng.below(3 * n as u64);
        let (mut ii, mut jj, mut cc, mut rr) = (vec![], vec![], vec![], vec![]);
        for _ in 0..m {
            let i = rng.below(n as u64) as usize;
            let j = rng.below(n as u64) as usize;
            if i == j {
                continue;
            }
            let (c, r) = (rng.below(8) as f64, rng.below(8) as f64);
            ii.push(i as GcutIndex);
            jj.push(j as GcutIndex);
            cc.push(c);
            rr.push(r);
            cap[i][j] += c;
            cap[j][i] += r;
        }
        g.add_edges(&ii, &jj, &cc, &rr).unwrap();
        let orig = cap.clone();
        let want = edmonds_karp(&mut cap, n, n + 1);
        let got = g.maxflow().unwrap();
        assert_eq!(got, want, "case {}: flow", case);
        // the reported cut has the capacity of the flow
        let seg = g.segments().unwrap();
        let side = |v: usize| if v == n { 0 } else if v == n + 1 { 1 } else { seg[v] };
        let mut cut = 0.0;
        for u in 0..n + 2 {
            for v in 0..n + 2 {
                if side(u) == 0 && side(v) == 1 {
                    cut += orig[u][v];
                }
            }
        }
        assert_eq!(cut, want, "case {}: cut capacity", case);
    }
}

#[test]
fn energy_matches_brute_force() {
    let mut rng = Rng(12345);
    for case in 0..200 {
        let n = 1 + rng.below(6) as usize;
        let mut e = Energy::new().unwrap();
        e.add_vars(n as GcutIndex).unwrap();
        let mut terms1 = vec![];
        let mut terms2 = vec![];
        for x in 0..n {
            let (a, b) = (rng.below(20) as f64 - 10.0, rng.below(20) as f64 - 10.0);
            e.add_term1(x as GcutIndex, a, b).unwrap();
            terms1.push((x, a, b));
        }
        for _ in 0..2 * n {
            let x = rng.below(n as u64) as usize;
            let y = rng.below(n as u64) as usize;
            if x == y {
                continue;
            }
            // regular by construction: E01 + E10 >= E00 + E11
            let a = rng.below(10) as f64;
            let d = rng.below(10) as f64;
            let b = rng.below(10) as f64;
            let c = a + d - b + rng.below(5) as f64;
            e.add_term2(x as GcutIndex, y as GcutIndex, [a, b, c, d]).unwrap();
            terms2.push((x, y, [a, b, c, d]));
        }
        e.add_constant(1.5).unwrap();
        let eval = |bits: usize| -> f64 {
            let v = |k: usize| (bits >> k) & 1;
            let mut s = 1.5;
            for &(x, a, b) in &terms1 {
                s += if v(x) == 0 { a } else { b };
            }
            for &(x, y, t) in &terms2 {
                s += t[2 * v(x) + v(y)];
            }
            s
        };
        let best = (0..1usize << n).map(eval).fold(f64::INFINITY, f64::min);
        let got = e.minimize().unwrap();
        assert_eq!(got, best, "case {}", case);
        let mut bits = 0;
        for x in 0..n {
            bits |= (e.value(x as GcutIndex).unwrap() as usize) << x;
        }
        assert_eq!(eval(bits), best, "case {}: minimiser", case);
    }
}

#[test]
fn third_order_term() {
    // E = -1 if x = y = z = 1 else 0, plus unaries: regular (submodular cubic)
    let mut e = Energy::new().unwrap();
    e.add_vars(3).unwrap();
    e.add_term3(0, 1, 2, [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -3.0]).unwrap();
    e.add_term1(0, 0.0, 1.0).unwrap();
    e.add_term1(1, 0.0, 1.0).unwrap();
    assert_eq!(e.minimize().unwrap(), -1.0);
    assert_eq!((e.value(0), e.value(1), e.value(2)), (Some(1), Some(1), Some(1)));
}

#[test]
fn errors_are_statuses_with_messages() {
    let mut g = Graph::new().unwrap();
    g.add_nodes(2).unwrap();
    let err = g.add_edge(0, 7, 1.0, 1.0).unwrap_err();
    assert_eq!(err.status, GCUT_ERANGE);
    assert!(!err.message.is_empty());
    let err = g.add_edge(0, 1, f64::NAN, 1.0).unwrap_err();
    assert_eq!(err.status, GCUT_EINVAL);
    let err = g.add_tweights(-1, 1.0, 1.0).unwrap_err();
    assert_eq!(err.status, GCUT_ERANGE);
    // the graph is still usable
    g.add_tweights(0, 2.0, 0.0).unwrap();
    g.add_tweights(1, 0.0, 2.0).unwrap();
    g.add_edge(0, 1, 1.0, 0.0).unwrap();
    assert_eq!(g.maxflow().unwrap(), 1.0);
    assert_eq!(g.segment(0), Some(GCUT_SOURCE));
    assert_eq!(g.segment(1), Some(GCUT_SINK));
    assert_eq!(g.segment(5), None);

    let mut e = Energy::new().unwrap();
    e.add_vars(2).unwrap();
    e.add_term2(0, 1, [0.0, 0.0, 0.0, 5.0]).unwrap(); // E00+E11 = 5 > E01+E10 = 0
    let err = e.minimize().unwrap_err();
    assert_eq!(err.status, GCUT_ENOTREGULAR);
    assert!(err.message.contains("x0") && err.message.contains("x1"), "message: {}", err.message);
    assert!(!strerror(GCUT_ENOMEM).is_empty());
    assert!(version().starts_with("0."));
}
