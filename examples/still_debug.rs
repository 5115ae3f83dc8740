use sphflume::scene::Scene;
use sphflume::sph::Flume;
use std::path::Path;
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let text = r#"
        [run]
        end_time_s = 4.0
        [sph]
        dx_m = 0.005
        [tank]
        length_m = 0.2
        height_m = 0.3
        [[fluid]]
        width_m = 0.2
        height_m = 0.2
    "#;
    let scene = Scene::from_text(Path::new("s.toml"), text, &args).unwrap();
    let mut f = Flume::new(scene.params.clone(), scene.geometry.clone());
    let pos = |f: &Flume| {
        let ps = f.particles();
        let mut v: Vec<(u32, f64, f64)> = (ps.n_boundary..ps.len())
            .map(|i| (ps.id[i], ps.x[i], ps.y[i]))
            .collect();
        v.sort_by_key(|p| p.0);
        v
    };
    let p0 = pos(&f);
    for t in [0.25, 0.5, 1.0] {
        let b = pos(&f);
        f.advance_to(t).unwrap();
        let a = pos(&f);
        let mut d: Vec<(f64, f64, f64)> = b
            .iter()
            .zip(&a)
            .map(|(p, q)| ((p.1 - q.1).hypot(p.2 - q.2) / 0.005, q.1, q.2))
            .collect();
        d.sort_by(|x, y| y.0.total_cmp(&x.0));
        let tot: f64 = p0
            .iter()
            .zip(&a)
            .map(|(p, q)| (p.1 - q.1).hypot(p.2 - q.2) / 0.005)
            .fold(0.0, f64::max);
        let ps = f.particles();
        let vmax = (ps.n_boundary..ps.len())
            .map(|i| ps.vx[i].hypot(ps.vy[i]))
            .fold(0.0, f64::max);
        println!("t={t} max drift this interval {:.3} dx at ({:.4},{:.4}); p50 {:.4} p90 {:.4}; since 0: {:.3}; vmax {:.4}", d[0].0, d[0].1, d[0].2, d[d.len()/2].0, d[d.len()/10].0, tot, vmax);
        for k in 1..5 {
            print!(" ({:.3} @ {:.3},{:.3})", d[k].0, d[k].1, d[k].2);
        }
        println!();
    }
}
