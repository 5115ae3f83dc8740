//! `sphflume check`: validate a scene and print what it resolves to, in the scene file's own words (the method
//! names and fields a user writes) and units, numbers to six significant digits.

use super::args::CheckArgs;
use super::error::fail;
use sphflume::scene::Scene;
use std::process::ExitCode;

pub fn check(a: CheckArgs) -> ExitCode {
    match Scene::load(&a.scene, &a.set) {
        Ok(s) => {
            for line in describe(&s) {
                outln!("{line}");
            }
            ExitCode::SUCCESS
        }
        Err(e) => fail(e, 2),
    }
}

/// `v` to six significant digits, without trailing zeros: 0.013000000000000001 → 0.013, 1e-6 → 1e-6.
fn num(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if !(1e-4..1e7).contains(&a) {
        let s = format!("{v:.5e}");
        let (m, e) = s.split_once('e').expect("exponent form");
        let m = m.trim_end_matches('0').trim_end_matches('.');
        return format!("{m}e{e}");
    }
    let decimals = (5 - a.log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A method as its scene field is written: `method = x, key = value, …` (or the bare name of a unit variant).
fn words<T: serde::Serialize>(v: &T) -> String {
    fn value(v: &serde_json::Value) -> String {
        match v {
            serde_json::Value::Number(n) => n.as_f64().map(num).unwrap_or_else(|| n.to_string()),
            serde_json::Value::String(s) => s.clone(),
            serde_json::Value::Null => "default".into(),
            serde_json::Value::Object(m) => {
                let method = m.get("method").map(value);
                let rest = m
                    .iter()
                    .filter(|(k, _)| *k != "method")
                    .map(|(k, v)| format!("{k} = {}", value(v)));
                method
                    .into_iter()
                    .chain(rest)
                    .collect::<Vec<_>>()
                    .join(", ")
            }
            other => other.to_string(),
        }
    }
    value(&serde_json::to_value(v).expect("a method serialises"))
}

fn thousands(n: usize) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// The lines `check` prints.
fn describe(s: &Scene) -> Vec<String> {
    let p = &s.params;
    let flume = s.flume();
    let ps = flume.particles();
    let rows = (s.end_time_s / s.output_interval_s).round() as u64 + 1;
    let mut out = vec![
        format!("{}: valid", s.source.display()),
        format!(
            "  particles: {} ({} fluid, {} in walls, beach and paddle)",
            thousands(ps.len()),
            thousands(ps.n_fluid()),
            thousands(ps.n_boundary)
        ),
        format!(
            "  spacing dx = {} m; smoothing length h = {} m ({} dx); kernel {}",
            num(p.dx_m),
            num(p.h_m),
            num(p.h_m / p.dx_m),
            words(&p.kernel)
        ),
        format!(
            "  sound speed c0 = {} m/s; density ρ0 = {} kg/m³; Tait exponent γ = {}",
            num(p.c0_m_s),
            num(p.rho0_kg_m3),
            num(p.gamma)
        ),
        format!("  pair formulation: {}", words(&p.formulation)),
        format!("  walls: {}", words(&p.boundary)),
        format!("  density diffusion: {}", words(&p.density_diffusion)),
        format!("  free surface: {}", words(&p.free_surface)),
        format!(
            "  viscosity: artificial α = {}, laminar ν = {} m²/s",
            num(p.artificial_viscosity_alpha),
            num(p.kinematic_viscosity_m2_s)
        ),
        format!(
            "  integrator: {}; time step: {}",
            words(&p.integrator),
            words(&p.time_step)
        ),
        format!("  particle shifting: {}", words(&p.shifting)),
        format!(
            "  run: to t = {} s, a row every {} s ({} rows)",
            num(s.end_time_s),
            num(s.output_interval_s),
            thousands(rows as usize)
        ),
    ];
    if s.probes.is_empty() {
        out.push("  probes: none".into());
    }
    for pr in &s.probes {
        out.push(format!(
            "  probe {}: {} ({}), {}",
            pr.name,
            pr.kind_name(),
            pr.unit().symbol(),
            pr.description()
        ));
    }
    for (probe, curve) in &s.references {
        out.push(format!(
            "  reference beside {probe}: {} (data/reference/{})",
            curve.source(),
            curve.file()
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn numbers_print_short() {
        assert_eq!(num(0.013000000000000001), "0.013");
        assert_eq!(num(19.809_090_909), "19.8091");
        assert_eq!(num(1e-6), "1e-6");
        assert_eq!(num(1000.0), "1000");
        assert_eq!(num(0.0), "0");
        assert_eq!(num(-2.5e-9), "-2.5e-9");
    }
}
