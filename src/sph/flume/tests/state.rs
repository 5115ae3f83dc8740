//! Snapshots: a restored flume continues bit for bit; foreign or damaged snapshots are refused.

use super::{same_bits, small_dam_break, tank_scene};
use crate::sph::paddle::{CommandLimits, PaddleCommand};
use crate::sph::{Stage, StageObserver, StateError};

#[test]
fn a_restored_leapfrog_state_continues_bit_identically_across_re_sorts() {
    // With particle shifting too, whose directions the leapfrog carries with its rates (folded into the pass).
    let shifted = [
        "sph.integrator=\"leapfrog\"",
        "sph.particle_shifting={method=\"lind2012\"}",
    ];
    let mut a = small_dam_break(&shifted);
    assert!(a.shift_folded());
    a.advance_to(0.0123).unwrap();
    let snap = a.save_state();
    a.advance_to(0.05).unwrap();
    let mut b = small_dam_break(&shifted);
    b.restore_state(&snap).unwrap();
    b.advance_to(0.05).unwrap();
    same_bits(&a, &b);

    let lf = ["sph.integrator=\"leapfrog\""];
    let mut a = small_dam_break(&lf);
    a.advance_to(0.0123).unwrap();
    assert!(a.carried.is_some());
    let snap = a.save_state();
    let rebuilds = a.stats().neighbour_rebuilds;
    a.advance_to(0.05).unwrap();
    assert!(
        a.stats().neighbour_rebuilds > rebuilds + 2,
        "no re-sort after the snapshot: {rebuilds} before, {} after",
        a.stats().neighbour_rebuilds
    );
    let mut b = small_dam_break(&lf);
    b.restore_state(&snap).unwrap();
    b.advance_to(0.05).unwrap();
    same_bits(&a, &b);
    // One force evaluation per step, plus the first step's start rates.
    struct Count(usize, usize);
    impl StageObserver for Count {
        fn begin(&mut self, stage: Stage) {
            match stage {
                Stage::Forces => self.0 += 1,
                Stage::ForcesHalf => self.1 += 1,
                _ => {}
            }
        }
    }
    let mut c = small_dam_break(&lf);
    let mut count = Count(0, 0);
    c.advance_to_observed(0.01, &mut count).unwrap();
    assert_eq!((count.0, count.1), (c.stats().steps as usize + 1, 0));
}

#[test]
fn a_restored_state_continues_bit_identically() {
    // Prescribed drive: a solitary-wave paddle, saved mid-stroke (between neighbour rebuilds); with the seed's
    // walls and with Adami's, whose paddle acceleration is recomputed, not saved.
    for walls in [
        "",
        "[sph.boundary]\nmethod = \"mirror_particles\"\nwall_pressure = \"adami2012\"\n",
    ] {
        let s = tank_scene(
            0.1,
            0.1,
            &format!("[paddle]\nx_rest_m = 0.1\nmotion = {{ method = \"solitary_goring1978\", wave_height_m = 0.03 }}\n{walls}"),
        );
        assert_eq!(walls.is_empty(), s.params.boundary.boundary_continuity());
        let mut a = s.flume();
        a.advance_to(0.123).unwrap();
        let snap = a.save_state();
        a.advance_to(0.25).unwrap();
        let mut b = s.flume();
        b.restore_state(&snap).unwrap();
        assert_eq!(b.time(), 0.123);
        b.advance_to(0.25).unwrap();
        same_bits(&a, &b);
    }

    // Commands: the knots travel with the state.
    let limits = CommandLimits {
        max_travel_m: 0.05,
        max_speed_m_s: 0.2,
        brake_s: 0.05,
        horizon_s: crate::sph::paddle::DEFAULT_COMMAND_HORIZON_S,
    };
    let still = tank_scene(0.1, 0.1, "[paddle]\nx_rest_m = 0.1\n");
    let mut a = still.flume();
    a.use_paddle_commands(limits).unwrap();
    for k in 1..=10 {
        let t = 0.02 * k as f64;
        let cmd = PaddleCommand {
            t_s: t,
            x_m: 0.01 * (10.0 * t).sin(),
            u_m_s: 0.1 * (10.0 * t).cos(),
        };
        a.push_paddle_command(cmd).unwrap();
    }
    a.advance_to(0.07).unwrap();
    let snap = a.save_state();
    a.advance_to(0.2).unwrap();
    let mut b = still.flume();
    b.use_paddle_commands(limits).unwrap();
    b.restore_state(&snap).unwrap();
    b.advance_to(0.2).unwrap();
    same_bits(&a, &b);
}

#[test]
fn snapshots_of_another_scene_or_damaged_ones_are_refused() {
    let a = small_dam_break(&[]);
    let snap = a.save_state();
    let mut other = small_dam_break(&["sph.dx_m=0.0125"]);
    assert!(matches!(
        other.restore_state(&snap),
        Err(StateError::Scene { .. })
    ));
    let mut same = small_dam_break(&[]);
    assert!(matches!(
        same.restore_state(&snap[..snap.len() / 2]),
        Err(StateError::Decode(_))
    ));
    assert!(same.restore_state(b"").is_err());
    // Refused snapshots change nothing.
    assert_eq!(same.time(), 0.0);
    same.restore_state(&snap).unwrap();
}
