//! The rates and the integrators: held still water, Antuono's δ-SPH, and both schemes' order in time.

use super::{fluid_index_of_id, small_dam_break, tank_scene};

#[test]
fn still_water_ahead_of_the_front_is_held_exactly_and_the_rest_runs() {
    let paddle = "[paddle]\nx_rest_m = 0.1\nmotion = { method = \"regular_biesel\", wave_height_m = 0.02, period_s = 0.8, ramp_s = 0.05 }\n\
         [[probes]]\nname = \"eta\"\nkind = \"surface_elevation\"\nx_m = 0.3\n";
    let full = tank_scene(0.1, 0.15, paddle);
    let held = tank_scene(
        0.1,
        0.15,
        &format!("{paddle}[sph.activity]\nmethod = \"held_ahead_of_wave_front\"\ncelerity_m_s = 1.0\nmargin_m = 0.2\n"),
    );
    let (mut a, mut b) = (full.flume(), held.flume());
    let start = b.clone();
    let t = 0.3;
    let (mut worst, mut peak) = (0.0f64, 0.0f64);
    while b.time() < t {
        let next = (b.time() + 0.01).min(t);
        a.advance_to(next).unwrap();
        b.advance_to(next).unwrap();
        let (ea, eb) = (
            a.observe(&full.probes).values[0],
            b.observe(&held.probes).values[0],
        );
        worst = worst.max((ea - eb).abs());
        peak = peak.max(ea.abs());
    }
    // The front, 0.3 m from the wall at t = 0 and 1 m/s fast, is at 0.6 m when the step to t began.
    let front = 0.3 + 1.0 * (t - b.stats().last_dt_s);
    let mut still = 0;
    for i in b.ps.n_boundary..b.ps.len() {
        let j = fluid_index_of_id(&start, b.ps.id[i]);
        if start.ps.x[j] > front + 0.01 {
            still += 1;
            assert_eq!(
                (b.ps.x[i], b.ps.y[i], b.ps.vx[i], b.ps.vy[i], b.ps.rho[i]),
                (start.ps.x[j], start.ps.y[j], 0.0, 0.0, start.ps.rho[j])
            );
        }
    }
    assert!(still > 500, "{still} particles ahead of the front");
    assert!(b.stats().held_particle_steps > 0 && a.stats().held_particle_steps == 0);
    // Behind the front the water moves as in the full run: the gauge 0.2 m from the paddle agrees within
    // 5 % of the wave height H = 0.02 m (measured: 0.49 mm, one step of the gauge's 0.5-fraction search).
    println!(
        "gauge 0.2 m from the paddle: largest difference {worst:.2e} m, largest |η| {peak:.2e} m"
    );
    assert!(peak > 2e-3 && worst < 0.05 * 0.02, "{worst} vs {peak}");
}

/// Antuono's δ-SPH on a linear density field: the renormalised gradient is the field's own, at the free
/// surface and walls as inside, and the diffusion it subtracts leaves no density rate (Molteni &
/// Colagrossi's does, so the check can fail).
#[test]
fn renormalised_density_gradient_is_exact_on_a_linear_field_and_cancels_diffusion() {
    let (gx, gy) = (3.0, -20.0);
    let rates_of = |method: &str| {
        let s = tank_scene(
            0.0,
            0.1,
            &format!("[sph.density_diffusion]\nmethod = \"{method}\"\n"),
        );
        let mut f = s.flume();
        for i in f.ps.n_boundary..f.ps.len() {
            f.ps.rho[i] = 1000.0 + gx * f.ps.x[i] + gy * f.ps.y[i];
            f.ps.vx[i] = 0.0;
            f.ps.vy[i] = 0.0;
        }
        f.rates();
        f
    };
    let f = rates_of("antuono2010");
    let (nb, n) = (f.ps.n_boundary, f.ps.len());
    let grad = &f.density_gradients;
    // Corrected where L is well conditioned: the exact gradient to rounding (f32).
    let exact =
        |i: usize| (grad[i][0] as f64 - gx).abs() < 1e-5 && (grad[i][1] as f64 - gy).abs() < 1e-5;
    let corrected = (nb..n).filter(|&i| exact(i)).count();
    assert!(
        corrected == n - nb,
        "{} of {} fluid particles without the exact gradient",
        n - nb - corrected,
        n - nb
    );
    let max_drho = (nb..n).map(|i| f.rates.drho[i].abs()).fold(0.0, f64::max);
    let mc = rates_of("molteni_colagrossi2009");
    let max_drho_mc = (nb..n).map(|i| mc.rates.drho[i].abs()).fold(0.0, f64::max);
    assert!(
        max_drho < 1e-6 * max_drho_mc && max_drho_mc > 1.0,
        "Antuono {max_drho} kg/m³/s against Molteni & Colagrossi {max_drho_mc}"
    );
}

#[test]
fn still_water_stays_still_with_antuonos_diffusion() {
    let s = tank_scene(
        0.0,
        0.1,
        "[sph.density_diffusion]\nmethod = \"antuono2010\"\n",
    );
    let mut f = s.flume();
    f.advance_to(0.3).unwrap();
    assert!(
        f.max_speed < 0.05,
        "still water moving at {} m/s",
        f.max_speed
    );
}

/// Positions by particle id after a dam break run to `t_s` at the fixed step `dt_s` (smooth terms only:
/// no free-surface rule, no artificial viscosity, whose switches would hide the integrator's order).
fn dam_break_positions(integrator: &str, dt_s: f64, t_s: f64) -> Vec<(f64, f64)> {
    let mut f = small_dam_break(&[
        &format!("sph.integrator=\"{integrator}\""),
        &format!("sph.time_step={{method=\"fixed\",dt_s={dt_s:e}}}"),
        "sph.free_surface={method=\"off\"}",
        "sph.artificial_viscosity_alpha=0",
    ]);
    f.advance_to(t_s).unwrap();
    assert!(
        f.stats().neighbour_rebuilds > 3,
        "the run must re-sort the fluid"
    );
    let mut xy = vec![(0.0, 0.0); f.ps.len()];
    for i in 0..f.ps.len() {
        xy[f.ps.id[i] as usize] = (f.ps.x[i], f.ps.y[i]);
    }
    xy
}

fn largest_distance(a: &[(f64, f64)], b: &[(f64, f64)]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p.0 - q.0).hypot(p.1 - q.1))
        .fold(0.0, f64::max)
}

#[test]
fn both_integrators_are_second_order_in_time_and_agree() {
    // Halving the step divides a second-order scheme's error by 4: against a reference at dt/4, the error
    // at dt is 5× the error at dt/2 (3× for first order). A leapfrog whose carried rates lost their particles
    // at a re-sort, or were taken from the wrong state, would be first order or worse.
    let (dt, t) = (1e-4, 0.04);
    let mut finest = Vec::new();
    for integrator in ["symplectic", "leapfrog"] {
        let coarse = dam_break_positions(integrator, dt, t);
        let half = dam_break_positions(integrator, dt / 2.0, t);
        let fine = dam_break_positions(integrator, dt / 4.0, t);
        let (e1, e2) = (
            largest_distance(&coarse, &fine),
            largest_distance(&half, &fine),
        );
        println!(
            "{integrator}: error at dt {e1:.3e} m, at dt/2 {e2:.3e} m, ratio {:.2}",
            e1 / e2
        );
        assert!(
            e1 / e2 > 4.0,
            "{integrator} is not second order: ratio {}",
            e1 / e2
        );
        finest.push(fine);
    }
    // Two second-order schemes converge to the same motion: at dt/4 they differ by far less than dx.
    let d = largest_distance(&finest[0], &finest[1]);
    println!("symplectic against leapfrog at dt/4: {d:.3e} m");
    assert!(d < 1e-4, "the integrators disagree by {d} m");
}
