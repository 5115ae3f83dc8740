//! Every search method against the brute-force oracle, on the shared test layouts and on a few more.

use super::test_sets::{layouts, SplitMix};
use super::*;

type Layout = (&'static str, Vec<f64>, Vec<f64>, f64);

/// A dam break after release: a dense column (spacing `s`) plus a thin jet along the bed, with radius 2s, so
/// lattice pairs sit exactly at the cut-off.
fn dam_break(s: f64) -> Layout {
    let (mut x, mut y) = (vec![], vec![]);
    for j in 0..40 {
        for i in 0..20 {
            x.push(i as f64 * s);
            y.push(j as f64 * s);
        }
    }
    for j in 0..3 {
        for i in 20..200 {
            x.push(i as f64 * s);
            y.push(j as f64 * s);
        }
    }
    ("dam-break", x, y, 2.0 * s)
}

/// Lattices whose spacing divides the radius, one far from the origin, and a jittered one.
fn more_layouts() -> Vec<Layout> {
    let mut out = vec![dam_break(0.005), dam_break(0.125)];
    let lattice = |nx: usize, ny: usize, s: f64, x0: f64, y0: f64| {
        let (mut x, mut y) = (vec![], vec![]);
        for j in 0..ny {
            for i in 0..nx {
                x.push(x0 + i as f64 * s);
                y.push(y0 + j as f64 * s);
            }
        }
        (x, y)
    };
    let (x, y) = lattice(40, 25, 0.1, 0.0, 0.0);
    out.push(("lattice-0.1-r0.3", x, y, 0.3));
    let (x, y) = lattice(30, 30, 0.01, 1000.0, -500.0);
    out.push(("lattice-far", x, y, 0.02));
    let mut rng = SplitMix(11);
    let (mut x, mut y) = lattice(35, 35, 0.02, 0.0, 0.0);
    for (a, b) in x.iter_mut().zip(y.iter_mut()) {
        *a += (rng.next_f64() - 0.5) * 0.002;
        *b += (rng.next_f64() - 0.5) * 0.002;
    }
    out.push(("jittered", x, y, 2.0 * 1.3 * 0.02));
    out
}

/// Degenerate sets: they must not panic and must still match the oracle.
fn degenerate_layouts() -> Vec<Layout> {
    let mut line_x: Vec<f64> = (0..50).map(|i| i as f64 * 0.1).collect();
    let line_y = vec![2.0; 50];
    line_x.push(f64::NAN);
    let mut bad_y = line_y.clone();
    bad_y.push(1.0);
    vec![
        ("empty", vec![], vec![], 0.1),
        ("single", vec![0.5], vec![0.5], 0.1),
        ("coincident", vec![1.0; 30], vec![-1.0; 30], 0.1),
        ("coincident-zero-radius", vec![1.0; 5], vec![-1.0; 5], 0.0),
        ("horizontal-line-with-nan", line_x, bad_y, 0.25),
        (
            "infinities",
            vec![
                0.0,
                0.05,
                f64::INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                0.1,
            ],
            vec![0.0, 0.0, 0.0, 0.0, 0.0, f64::INFINITY],
            0.1,
        ),
        (
            "huge-radius",
            (0..40).map(|i| (i * i) as f64 * 0.01).collect(),
            (0..40).map(|i| (i % 7) as f64).collect(),
            1e3,
        ),
    ]
}

fn oracle(x: &[f64], y: &[f64], r: f64) -> Vec<Vec<u32>> {
    let mut nl = NeighbourList::new();
    BruteForce.search(Points::new(x, y), r, &mut nl);
    nl.sorted_rows()
}

fn check_all(sets: &[Layout], require_pairs: bool) {
    for (name, x, y, r) in sets {
        let want = oracle(x, y, *r);
        if require_pairs {
            assert!(want.iter().any(|r| !r.is_empty()), "{name}: no pairs");
        }
        for &m in METHODS {
            let mut method = by_name(m).expect("listed method exists");
            let mut nl = NeighbourList::new();
            method.search(Points::new(x, y), *r, &mut nl);
            assert_eq!(nl.len(), x.len(), "{m} on {name}: wrong row count");
            assert_eq!(
                nl.sorted_rows(),
                want,
                "{m} differs from brute force on {name}"
            );
        }
    }
}

#[test]
fn every_method_matches_brute_force_on_the_shared_layouts() {
    check_all(&layouts(), true);
}

#[test]
fn every_method_matches_brute_force_on_dam_break_and_lattices() {
    let sets = more_layouts();
    // The lattices really do have pairs exactly at the cut-off, so the test exercises the `<=`.
    for (name, x, y, r) in &sets[..3] {
        let pts = Points::new(x, y);
        let r2 = r * r;
        let at_cut = (0..x.len())
            .flat_map(|i| (0..x.len()).map(move |j| (i, j)))
            .filter(|&(i, j)| {
                let (dx, dy) = (x[i] - x[j], y[i] - y[j]);
                i != j && dx * dx + dy * dy == r2 && pts.within(i, j, r2)
            })
            .count();
        assert!(at_cut > 0, "{name}: no pair exactly at the cut-off");
    }
    check_all(&sets, true);
}

#[test]
fn every_method_matches_brute_force_on_degenerate_sets() {
    check_all(&degenerate_layouts(), false);
}

#[test]
fn methods_reuse_their_buffers_across_differing_searches() {
    let mut sets = more_layouts();
    sets.extend(layouts());
    sets.extend(degenerate_layouts());
    for &m in METHODS {
        let mut method = by_name(m).unwrap();
        let mut nl = NeighbourList::new();
        // Large, small, large again: stale cells, grids or rows must not leak into the next search.
        for (name, x, y, r) in sets.iter().rev().chain(sets.iter()) {
            method.search(Points::new(x, y), *r, &mut nl);
            assert_eq!(nl.sorted_rows(), oracle(x, y, *r), "{m} (reused) on {name}");
        }
    }
}

#[test]
fn names_round_trip_and_unknown_names_are_rejected() {
    for &m in METHODS {
        assert_eq!(by_name(m).unwrap().name(), m);
    }
    assert!(METHODS.contains(&"cell-list") && METHODS.contains(&"brute-force"));
    assert!(by_name("mihai").is_none());
    assert!(by_name("").is_none());
}

#[test]
fn iops_and_iops_direct_mark_the_same_grids() {
    let (_, x, y, r) = more_layouts().remove(4);
    let pts = Points::new(&x, &y);
    let (mut a, mut b) = (Iops::default(), IopsDirect::default());
    let (mut na, mut nb) = (NeighbourList::new(), NeighbourList::new());
    a.search(pts, r, &mut na);
    b.search(pts, r, &mut nb);
    // m ≈ √(N/2) inner grids (N = 1225: about 25), within the rounding of a square-ish tiling.
    let m = a.grid_count();
    assert!((20..=30).contains(&m), "grid count {m}");
    assert_eq!(m, b.grid_count());
    for i in 0..x.len() {
        assert_eq!(na.row(i), nb.row(i), "row {i} differs (order included)");
    }
}

#[test]
fn row_width_follows_the_last_search_instead_of_sticking_at_its_widest() {
    let sets = layouts();
    let (_, cx, cy, cr) = &sets[2]; // clustered: rows of about 500
    let (_, lx, ly, lr) = &sets[0]; // lattice: rows of at most 12
    for m in ["direct", "link-list", "iops", "iops-direct", "tree"] {
        let mut method = by_name(m).unwrap();
        let mut nl = NeighbourList::new();
        method.search(Points::new(cx, cy), *cr, &mut nl);
        assert!(nl.width() >= 499, "{m}: {}", nl.width());
        // The first lattice search still starts from the wide rows; the next one narrows to the lattice's.
        method.search(Points::new(lx, ly), *lr, &mut nl);
        method.search(Points::new(lx, ly), *lr, &mut nl);
        assert!(nl.width() <= 16, "{m}: width {} stuck", nl.width());
        assert_eq!(nl.sorted_rows(), oracle(lx, ly, *lr));
    }
}
