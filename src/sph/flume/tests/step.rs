//! Stepping: landing on the caller's times, the fixed step, and a step too large to survive.

use super::small_dam_break;

#[test]
fn advance_to_lands_exactly_and_does_not_go_back() {
    let mut f = small_dam_break(&[]);
    for t in [0.0013, 0.002, 0.0100001, 0.03] {
        f.advance_to(t).unwrap();
        assert_eq!(f.time(), t);
    }
    let steps = f.stats().steps;
    f.advance_to(0.01).unwrap();
    assert_eq!((f.time(), f.stats().steps), (0.03, steps));
}

#[test]
fn fixed_step_is_kept_and_the_last_is_shortened() {
    let mut f = small_dam_break(&["sph.time_step={method=\"fixed\",dt_s=1e-4}"]);
    f.advance_to(0.00105).unwrap();
    assert_eq!(f.stats().steps, 11);
    assert_eq!(f.time(), 0.00105);
    assert_eq!(f.stats().max_dt_s, 1e-4);
}

#[test]
fn a_far_too_large_fixed_step_fails_cleanly() {
    let mut f = small_dam_break(&["sph.time_step={method=\"fixed\",dt_s=0.01}"]);
    let e = f.advance_to(0.5).unwrap_err();
    println!("{e}");
    assert!(e.time_s < 0.5);
}
