//! Splashes: fluid thrown out through the open top, or past the end of a flume without a right wall, is removed
//! and counted and the run goes on; past the scene's limit the run fails; crossing a wall or the bed stays a
//! blow-up. The removal does not depend on the thread count and survives a snapshot.

use super::{on_threads, same_bits, small_dam_break};
use crate::sph::pair::RateStats;
use crate::sph::{FailureKind, Flume, Stage, WallId};

/// The small dam break (a 0.1 m × 0.2 m column in a 0.4 m tank) at spacing `dx` in a tank 1.5 dx higher than the
/// column, the column's top two rows thrown upwards at 3 m/s: a jet that leaves through the open top within a
/// few dozen steps, row after row, while the rest of the column collapses as usual.
fn thrown(dx: f64, extra: &[&str]) -> Flume {
    let (dx_set, height) = (
        format!("sph.dx_m={dx}"),
        format!("tank.height_m={}", 0.2 + 1.5 * dx),
    );
    let mut sets = vec![dx_set.as_str(), height.as_str()];
    sets.extend_from_slice(extra);
    let mut f = small_dam_break(&sets);
    let nb = f.ps.n_boundary;
    for i in nb..f.ps.len() {
        if f.ps.y[i] > 0.2 - 2.0 * dx {
            f.ps.vy[i] = 3.0;
        }
    }
    f
}

/// Every remaining fluid particle is inside the tank, the ids are distinct, and the neighbour list holds every
/// pair within 2h (brute force), so nothing of a removed particle is left behind.
fn consistent(f: &Flume) {
    let (nb, n) = (f.ps.n_boundary, f.ps.len());
    assert_eq!(f.ps.n_fluid() + f.lost_particles(), f.initial_fluid);
    assert!((nb..n).all(|i| f.ps.y[i] <= f.geometry.tank.height_m));
    let mut ids = f.ps.id.clone();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), n);
    assert_eq!(f.nl.len(), n);
    let r2 = (2.0 * f.params.h_m).powi(2);
    for i in nb..n {
        let row = f.nl.row(i);
        for j in (0..n).filter(|&j| j != i) {
            let d2 = (f.ps.x[i] - f.ps.x[j]).powi(2) + (f.ps.y[i] - f.ps.y[j]).powi(2);
            assert!(
                d2 > r2 || row.contains(&(j as u32)),
                "pair ({i}, {j}) missing"
            );
        }
    }
}

#[test]
fn fluid_thrown_over_the_top_is_removed_and_counted_and_the_run_goes_on() {
    let mut f = thrown(0.01, &["sph.max_lost_fraction=0.5"]);
    let thrown_ids: Vec<u32> = (f.ps.n_boundary..f.ps.len())
        .filter(|&i| f.ps.vy[i] > 0.0)
        .map(|i| f.ps.id[i])
        .collect();
    assert_eq!((f.initial_fluid, thrown_ids.len()), (200, 20));
    f.advance_to(0.05).unwrap();
    assert_eq!(f.time(), 0.05);
    assert!(f.failure().is_none());
    // The whole jet left (and only some of the water it tore off with it); nothing else did.
    let lost = f.lost_particles();
    assert!((20..40).contains(&lost), "{lost} lost");
    assert!(thrown_ids.iter().all(|id| !f.ps.id.contains(id)));
    consistent(&f);
}

#[test]
fn losing_more_than_the_scenes_fraction_is_a_typed_failure() {
    assert_eq!(thrown(0.01, &[]).max_lost_fraction(), 0.01, "the default");
    let mut f = thrown(0.01, &["sph.max_lost_fraction=0.05"]);
    let e = f.advance_to(0.05).unwrap_err();
    assert_eq!(e.stage, Stage::Check, "{e}");
    let FailureKind::FluidLost {
        lost,
        initial,
        max_fraction,
    } = e.failure
    else {
        panic!("{e}")
    };
    assert_eq!((initial, max_fraction), (200, 0.05), "{e}");
    assert!(lost > 10 && lost == f.lost_particles(), "{e}");
    assert!(e.particle.is_some(), "{e}");
    assert!(
        e.to_string()
            .contains(&format!("{lost} of 200 fluid particles")),
        "{e}"
    );
    assert_eq!(f.advance_to(0.06).unwrap_err(), e);
}

/// A particle placed at (x, y) in a flume of `sets` (a fixed step), after one step: the failure, or none.
fn placed(sets: &[&str], at: &[(f64, f64)]) -> (Flume, Option<FailureKind>) {
    let mut sets = sets.to_vec();
    sets.push("sph.time_step={method=\"fixed\",dt_s=1e-4}");
    let mut f = small_dam_break(&sets);
    for (k, &(x, y)) in at.iter().enumerate() {
        let i = f.ps.n_boundary + 3 + 10 * k;
        (f.ps.x[i], f.ps.y[i]) = (x, y);
    }
    let failure = f.step().err().map(|e| {
        assert_eq!(e.stage, Stage::Check, "{e}");
        e.failure
    });
    (f, failure)
}

#[test]
fn crossing_a_wall_or_the_bed_is_a_blow_up_not_a_splash() {
    // The tank is 0.4 m long and 0.3 m high; its walls' and bed's band is 3 dx = 0.03 m thick.
    for (at, wall) in [
        ((0.05, -0.1), WallId::Bed),
        ((-0.1, 0.05), WallId::Left),
        ((-0.1, -0.1), WallId::Bed),
        ((0.5, 0.05), WallId::Right),
    ] {
        let (_, failure) = placed(&[], &[at]);
        assert!(
            matches!(failure, Some(FailureKind::LeftDomain { wall: w, .. }) if w == wall),
            "{at:?}: {failure:?}"
        );
    }
    // Above the walls it is a splash.
    let (f, failure) = placed(&[], &[(0.2, 0.35)]);
    assert_eq!((failure, f.lost_particles()), (None, 1));
}

#[test]
fn past_an_open_end_fluid_is_removed_but_through_the_bed_it_is_a_blow_up() {
    let open = ["tank.right_wall=false", "sph.max_lost_fraction=0.5"];
    // Beyond the end, and fallen below the bed's level past its end.
    let (f, failure) = placed(&open, &[(0.5, 0.05), (0.41, -0.1)]);
    assert_eq!((failure, f.lost_particles()), (None, 2));
    consistent(&f);
    let (_, failure) = placed(&open, &[(0.2, -0.1)]);
    assert!(
        matches!(
            failure,
            Some(FailureKind::LeftDomain {
                wall: WallId::Bed,
                ..
            })
        ),
        "{failure:?}"
    );
}

#[test]
fn removal_is_the_same_on_one_and_two_threads() {
    // Fine enough (over 8,192 fluid particles) that the checks' pass is split between the threads.
    let run = |threads| {
        on_threads(threads, || {
            let wide = "fluid=[{width_m=0.2,height_m=0.2}]";
            let mut f = thrown(0.002, &[wide, "sph.max_lost_fraction=0.5"]);
            assert!(f.initial_fluid > 8192);
            f.advance_to(0.003).unwrap();
            f
        })
    };
    let (a, b) = (run(1), run(2));
    assert!(a.lost_particles() > 100, "{} lost", a.lost_particles());
    same_bits(&a, &b);
    assert_eq!(a.save_state(), b.save_state());
}

#[test]
fn a_state_saved_after_a_removal_continues_bit_identically() {
    for integrator in ["symplectic", "leapfrog"] {
        let set = format!("sph.integrator=\"{integrator}\"");
        let sets = [set.as_str(), "sph.max_lost_fraction=0.5"];
        let mut a = thrown(0.01, &sets);
        a.advance_to(0.008).unwrap();
        let lost = a.lost_particles();
        let snap = a.save_state();
        a.advance_to(0.05).unwrap();
        assert!(
            lost > 0 && a.lost_particles() > lost,
            "{integrator}: {lost} lost at the snapshot, {} at the end",
            a.lost_particles()
        );
        // A flume of the same scene (the thrown velocities are state, which the snapshot replaces).
        let mut b = thrown(0.01, &sets);
        b.restore_state(&snap).unwrap();
        assert_eq!(b.lost_particles(), lost);
        b.advance_to(0.05).unwrap();
        same_bits(&a, &b);
        assert_eq!(a.lost_particles(), b.lost_particles());
    }
}

#[test]
fn the_leapfrogs_carried_rates_follow_their_particles_through_a_removal() {
    let mut f = small_dam_break(&["sph.integrator=\"leapfrog\"", "sph.max_lost_fraction=0.5"]);
    let (nb, n) = (f.ps.n_boundary, f.ps.len());
    // Rates that name their particle, and extremes at a particle that stays and at one that goes.
    for i in nb..n {
        let id = f.ps.id[i] as f64;
        (f.rates.ax[i], f.rates.ay[i], f.rates.drho[i]) = (id, -id, 0.5 * id);
    }
    let (stays, goes) = (nb + 50, [nb + 3, nb + 20]);
    let stays_id = f.ps.id[stays];
    for i in goes {
        f.ps.y[i] = 0.35;
    }
    f.carried = Some(RateStats {
        max_accel_sq: (1.0, stays),
        max_visc: (1.0, goes[0]),
        held: 0,
    });
    f.check().unwrap();
    assert_eq!(f.lost_particles(), 2);
    for i in nb..f.ps.len() {
        let id = f.ps.id[i] as f64;
        assert_eq!(
            (f.rates.ax[i], f.rates.ay[i], f.rates.drho[i]),
            (id, -id, 0.5 * id)
        );
    }
    let st = f.carried.unwrap();
    assert_eq!(f.ps.id[st.max_accel_sq.1], stays_id);
    assert_eq!(st.max_visc.1, usize::MAX);
    consistent(&f);
}
