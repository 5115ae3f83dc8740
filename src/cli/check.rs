//! `sphflume check`: validate a scene and print what it resolves to.

use super::args::CheckArgs;
use super::error::fail;
use sphflume::scene::Scene;
use std::process::ExitCode;

pub fn check(a: CheckArgs) -> ExitCode {
    match Scene::load(&a.scene, &a.set) {
        Ok(s) => {
            let p = &s.params;
            outln!("{}: valid", s.source.display());
            outln!(
                "  dx = {} m, h = {} m, kernel {:?}, c0 = {:.4} m/s",
                p.dx_m,
                p.h_m,
                p.kernel,
                p.c0_m_s
            );
            outln!("  boundary {:?}", p.boundary);
            outln!(
                "  density diffusion {:?}, free surface {:?}, artificial viscosity α = {}, viscosity ν = {} m²/s",
                p.density_diffusion,
                p.free_surface,
                p.artificial_viscosity_alpha,
                p.kinematic_viscosity_m2_s
            );
            outln!(
                "  time step {:?}, end {} s, output every {} s",
                p.time_step,
                s.end_time_s,
                s.output_interval_s
            );
            for pr in &s.probes {
                outln!("  probe {}: {:?}", pr.name, pr.kind);
            }
            ExitCode::SUCCESS
        }
        Err(e) => fail(e, 2),
    }
}
