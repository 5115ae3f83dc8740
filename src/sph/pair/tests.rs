//! The Riemann pairs' arithmetic (Zhang, Hu & Adams 2017): the interface state, and what one pair gives each of
//! its particles.

use super::row::{riemann_interface, Interface};
use super::{PairModel, PairState};
use crate::scene::Scene;
use std::path::Path;

#[test]
fn the_interface_state_of_a_known_pair_and_its_limiter() {
    // p_a = 2 kPa, p_b = 1 kPa, ρ̄ = 1000 kg/m³, approaching at 0.5 m/s, c̄ = 30 m/s, η = 3: β = 1.5 m/s.
    let s = riemann_interface(2000.0, 1000.0, 1000.0, 0.5, 30.0, 3.0);
    assert!((s.dissipation - 375.0).abs() < 1e-9, "{s:?}");
    assert!((s.p_star - 1875.0).abs() < 1e-9, "{s:?}");
    assert!((s.u_star - 1.0 / 60.0).abs() < 1e-15, "{s:?}");
    // Swapping the states: P* is symmetric, U* − Ū antisymmetric.
    let t = riemann_interface(1000.0, 2000.0, 1000.0, 0.5, 30.0, 3.0);
    assert_eq!(t.p_star, s.p_star);
    assert_eq!(t.u_star, -s.u_star);
    // A separating pair is not dissipated: P* is the mean.
    let sep = riemann_interface(2000.0, 1000.0, 1000.0, -0.5, 30.0, 3.0);
    assert_eq!(
        sep,
        Interface {
            p_star: 1500.0,
            dissipation: 0.0,
            u_star: s.u_star
        }
    );
    // Fast approach: β is capped at c̄, the acoustic solver's ½ ρ̄ c̄ ΔU.
    let fast = riemann_interface(0.0, 0.0, 1000.0, 20.0, 30.0, 3.0);
    assert_eq!(fast.dissipation, 0.5 * 30.0 * 1000.0 * 20.0);
    // η = 0: no dissipation at all.
    assert_eq!(
        riemann_interface(0.0, 0.0, 1000.0, 20.0, 30.0, 0.0).p_star,
        0.0
    );
}

/// The pair loop's model of a small scene (no viscosity terms) with the given formulation.
fn model(formulation: &str) -> PairModel {
    let text = format!(
        "[run]\nend_time_s = 0.1\n[sph]\ndx_m = 0.01\nartificial_viscosity_alpha = 0.0\n\
         kinematic_viscosity_m2_s = 0.0\nformulation = {formulation}\n[tank]\nlength_m = 0.4\n\
         height_m = 0.3\n[[fluid]]\nwidth_m = 0.1\nheight_m = 0.2\n"
    );
    let scene = Scene::from_text(Path::new("t.toml"), &text, &[]).unwrap_or_else(|e| panic!("{e}"));
    PairModel::new(&scene.params, 0)
}

fn state(x: f64, y: f64, vx: f64, vy: f64, rho: f64, p: f64) -> PairState {
    PairState {
        x,
        y,
        vx,
        vy,
        rho,
        p_over_rho2: p / (rho * rho),
        inv_rho: 1.0 / rho,
        grad_rho: [0.0; 2],
    }
}

/// What particle `i` of `st` receives from particle `j` (both fluid: no boundary particles).
fn from(m: &PairModel, st: &[PairState], i: usize, j: usize) -> super::PairTerms {
    m.fluid_row(&st[i], &[j as u32], st, 0)
}

#[test]
fn a_riemann_pair_is_antisymmetric_and_at_rest_gives_the_mean_pressure() {
    let riemann = model("{method = \"zhang_hu_adams2017\"}");
    let monaghan = model("{method = \"monaghan1992\"}");
    // Approaching along a slant, different densities and pressures.
    let st = [
        state(0.100, 0.050, 0.3, -0.1, 1002.0, 900.0),
        state(0.112, 0.057, -0.2, 0.05, 998.0, 300.0),
    ];
    let (ab, ba) = (from(&riemann, &st, 0, 1), from(&riemann, &st, 1, 0));
    // Equal masses: equal and opposite accelerations (momentum conserved pair by pair).
    assert!((ab.ax + ba.ax).abs() < 1e-12 * ab.ax.abs(), "{ab:?} {ba:?}");
    assert!((ab.ay + ba.ay).abs() < 1e-12 * ab.ay.abs(), "{ab:?} {ba:?}");
    // Compressing pair: more repulsion than the non-dissipative mean 2 P̄/(ρ_a ρ_b) alone would give.
    let mut still = st;
    for s in &mut still {
        (s.vx, s.vy) = (0.0, 0.0);
    }
    let at_rest = from(&riemann, &still, 0, 1);
    assert!(ab.ax.abs() > at_rest.ax.abs() && ab.ax * at_rest.ax > 0.0);
    // No velocity jump: the pressure term is (p_a + p_b)/(ρ_a ρ_b), which for equal densities is Monaghan's.
    let mut equal = still;
    equal[1].rho = equal[0].rho;
    equal[1].p_over_rho2 = 300.0 / (equal[0].rho * equal[0].rho);
    equal[1].inv_rho = equal[0].inv_rho;
    let (r, m) = (from(&riemann, &equal, 0, 1), from(&monaghan, &equal, 0, 1));
    assert!((r.ax - m.ax).abs() < 1e-12 * m.ax.abs(), "{r:?} {m:?}");
    assert!((r.ay - m.ay).abs() < 1e-12 * m.ay.abs(), "{r:?} {m:?}");
    // ... and with unequal densities the ratio is (p_a + p_b)/(ρ_a ρ_b) over p_a/ρ_a² + p_b/ρ_b².
    let (r, m) = (from(&riemann, &still, 0, 1), from(&monaghan, &still, 0, 1));
    let (a, b) = (&still[0], &still[1]);
    let ratio =
        (900.0 + 300.0) / (a.rho * b.rho) / (900.0 / (a.rho * a.rho) + 300.0 / (b.rho * b.rho));
    assert!(
        (r.ax / m.ax - ratio).abs() < 1e-12,
        "{} against {ratio}",
        r.ax / m.ax
    );
    // Continuity at rest: only the pressure term of U*, which takes mass from the higher-pressure particle.
    assert!(r.drho < 0.0 && from(&riemann, &still, 1, 0).drho > 0.0);
}

#[test]
fn water_sliding_along_a_wall_is_not_braked_but_water_hitting_it_is_pushed_back() {
    let m = model("{method = \"zhang_hu_adams2017\"}");
    // A bed particle (index 0, the only boundary particle) with its normal (0, −1) where the flume puts it, and a
    // fluid particle above it and a little ahead.
    let mut wall = state(0.100, -0.005, 0.0, 0.0, 1000.0, 0.0);
    wall.grad_rho = [0.0, -1.0];
    let at = |vx: f64, vy: f64| {
        let st = [wall, state(0.094, 0.006, vx, vy, 1000.0, 0.0)];
        m.fluid_row(&st[1], &[0], &st, 1)
    };
    let rest = at(0.0, 0.0);
    let sliding = at(2.0, 0.0);
    assert_eq!(
        (sliding.ax, sliding.ay),
        (rest.ax, rest.ay),
        "sliding is braked"
    );
    let hitting = at(0.0, -1.0);
    assert!(hitting.ay > rest.ay && hitting.ay > 0.0, "{hitting:?}");
    assert_eq!(
        hitting.ax, rest.ax,
        "the wall's dissipation is along its normal"
    );
    // Leaving the wall: no dissipation.
    assert_eq!(at(0.0, 1.0).ay, rest.ay);
}
