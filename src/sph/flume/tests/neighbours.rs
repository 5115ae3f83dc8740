//! The Verlet list under both integrators, with and without shifting.

use super::small_dam_break;
use crate::sph::nnps::{BruteForce, NeighbourList, NeighbourSearch, Points};

/// At every step's end, where the next force pass reads (the leapfrog's end pass, the symplectic scheme's
/// start pass), the Verlet list holds every pair within the support.
#[test]
fn neighbour_list_holds_every_pair_within_the_support() {
    for (integrator, shifting) in [
        ("symplectic", "off"),
        ("leapfrog", "off"),
        ("symplectic", "lind2012"),
        ("leapfrog", "lind2012"),
    ] {
        let mut f = small_dam_break(&[
            &format!("sph.integrator=\"{integrator}\""),
            &format!("sph.particle_shifting={{method=\"{shifting}\"}}"),
        ]);
        let r = 2.0 * f.params.h_m;
        let mut exact = NeighbourList::new();
        while f.time() < 0.05 {
            f.step().unwrap();
            BruteForce.search(Points::new(&f.ps.x, &f.ps.y), r, &mut exact);
            for i in 0..f.ps.len() {
                let listed: std::collections::HashSet<u32> = f.nl.row(i).iter().copied().collect();
                for j in exact.row(i) {
                    assert!(
                        listed.contains(j),
                        "{integrator}, shifting {shifting}, t = {}: pair ({i}, {j}) within 2h is missing from the Verlet list",
                        f.time()
                    );
                }
            }
        }
        assert!(f.stats().neighbour_rebuilds > 3);
    }
}
