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

/// L1's fresh rates (the first step's, or after a change of drive) are carried at once, so that a re-sort at L2
/// moves them, and their folded shift directions, with their particles.
#[test]
fn the_leapfrogs_fresh_start_rates_follow_their_particles_through_a_re_sort() {
    let mut f = small_dam_break(&[
        "sph.integrator=\"leapfrog\"",
        "sph.particle_shifting={method=\"lind2012\"}",
    ]);
    f.advance_to(0.02).unwrap();
    f.carried = None;
    f.leapfrog_start_rates(&mut ());
    let (nb, n) = (f.ps.n_boundary, f.ps.len());
    assert_eq!(f.rates.shift.len(), n);
    for i in nb..n {
        let id = f.ps.id[i] as f64;
        (f.rates.ax[i], f.rates.ay[i], f.rates.drho[i]) = (id, -id, 0.5 * id);
        f.rates.shift[i] = [2.0 * id, -2.0 * id];
    }
    // As L3's drift might: two particles trade places (across the tank), so that the re-sort must move them.
    f.ps.x.swap(nb, n - 1);
    f.ps.y.swap(nb, n - 1);
    f.rebuild_neighbours();
    assert!(
        f.perm.iter().enumerate().any(|(k, &j)| j as usize != k),
        "the re-sort moved no particle"
    );
    for i in nb..n {
        let id = f.ps.id[i] as f64;
        assert_eq!(
            (
                f.rates.ax[i],
                f.rates.ay[i],
                f.rates.drho[i],
                f.rates.shift[i]
            ),
            (id, -id, 0.5 * id, [2.0 * id, -2.0 * id]),
            "particle {i}"
        );
    }
}
