//! The blow-up checks: each failure a typed error naming its particle.

use super::{fluid_index_of_id, small_dam_break};
use crate::sph::{FailureKind, Stage};

#[test]
fn non_finite_velocity_is_a_typed_error_naming_the_particle() {
    let mut f = small_dam_break(&[]);
    let id = f.ps.id[f.ps.n_boundary + 5];
    let i = fluid_index_of_id(&f, id);
    f.ps.vx[i] = f64::NAN;
    // Within one step the NaN reaches the particle's neighbours: the report names it or one of them.
    let near: Vec<u32> = std::iter::once(i)
        .chain(f.nl.row(i).iter().map(|&j| j as usize))
        .map(|j| f.ps.id[j])
        .collect();
    let e = f.advance_to(0.01).unwrap_err();
    assert!(near.contains(&e.particle.unwrap()), "{e}");
    assert_eq!(e.step, 1, "{e}");
    assert!(matches!(e.failure, FailureKind::NonFinite { .. }), "{e}");
    // The flume stays failed: the same error again, nothing advanced.
    assert_eq!(f.advance_to(0.02).unwrap_err(), e);
}

#[test]
fn leaving_the_domain_is_a_typed_error() {
    let mut f = small_dam_break(&["sph.time_step={method=\"fixed\",dt_s=1e-4}"]);
    let i = f.ps.n_boundary + 3;
    let id = f.ps.id[i];
    f.ps.y[i] = f.geometry.tank.height_m - 1e-6;
    f.ps.vy[i] = 5.0;
    let e = f.advance_to(0.01).unwrap_err();
    assert_eq!(e.stage, Stage::Check);
    assert_eq!(e.particle, Some(id), "{e}");
    assert!(matches!(e.failure, FailureKind::LeftDomain { .. }), "{e}");
}

#[test]
fn density_out_of_bounds_is_a_typed_error() {
    let mut f = small_dam_break(&[]);
    let i = f.ps.n_boundary + 40;
    let id = f.ps.id[i];
    f.ps.rho[i] = 1.5 * f.params.rho0_kg_m3;
    let e = f.step().unwrap_err();
    assert_eq!(e.particle, Some(id), "{e}");
    assert!(
        matches!(e.failure, FailureKind::DensityOutOfBounds { .. }),
        "{e}"
    );
}

#[test]
fn time_step_collapse_is_a_typed_error() {
    let mut f = small_dam_break(&[]);
    let i = f.ps.n_boundary + 7;
    // Two fluid particles almost on top of each other with a huge closing speed: dt → 0.
    let j =
        f.nl.row(i)
            .iter()
            .map(|&j| j as usize)
            .find(|&j| j >= f.ps.n_boundary)
            .unwrap();
    f.ps.vx[i] = 1e7;
    f.ps.vx[j] = -1e7;
    let e = f.step().unwrap_err();
    assert_eq!(e.stage, Stage::Forces, "{e}");
    assert!(
        matches!(e.failure, FailureKind::TimeStepCollapse { .. }),
        "{e}"
    );
    assert!(e.particle.is_some());
}
