//! The writer against what it was given: well-formed XML, the counts, every value read back bit for bit, the
//! series' schedule, rewind and episodes, and refusals that name the option.

use super::*;
use crate::sph::Flume;
use std::collections::BTreeMap;

/// A scratch folder, removed at the end.
struct Scratch(PathBuf);
impl Scratch {
    fn new(name: &str) -> Scratch {
        let d = std::env::temp_dir().join(format!("sphflume-vtk-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        Scratch(d)
    }
}
impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The FMU's flume with a prescribed solitary-wave paddle, coarse: walls, mirrors, paddle and fluid.
fn flume() -> Flume {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/fmu_flume.toml");
    let set = [
        "sph.dx_m=0.02".to_string(),
        r#"paddle.motion={method="solitary_goring1978",wave_height_m=0.03}"#.into(),
    ];
    Scene::load(&path, &set).unwrap().flume()
}

/// An element: its name, attributes and text, and its children, from a strict little parser that fails on
/// anything that is not well-formed (unbalanced or unquoted), so the test does not trust the writer.
#[derive(Debug)]
struct El {
    name: String,
    attrs: BTreeMap<String, String>,
    text: String,
    children: Vec<El>,
}

fn parse(xml: &str) -> El {
    let mut rest = xml.trim_start();
    let mut stack = vec![El {
        name: "#doc".into(),
        attrs: BTreeMap::new(),
        text: String::new(),
        children: vec![],
    }];
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix("<?") {
            rest = &r[r.find("?>").expect("closed declaration") + 2..];
        } else if let Some(r) = rest.strip_prefix("<!--") {
            let end = r.find("-->").expect("closed comment");
            assert!(!r[..end].contains("--"), "-- inside a comment");
            rest = &r[end + 3..];
        } else if let Some(r) = rest.strip_prefix("</") {
            let end = r.find('>').unwrap();
            let el = stack.pop().unwrap();
            assert_eq!(el.name, r[..end].trim(), "closing tag");
            stack.last_mut().unwrap().children.push(el);
            rest = &r[end + 1..];
        } else if let Some(r) = rest.strip_prefix('<') {
            let end = r.find('>').unwrap();
            let (tag, selfclosing) = match r[..end].strip_suffix('/') {
                Some(t) => (t, true),
                None => (&r[..end], false),
            };
            let mut parts = tag.splitn(2, char::is_whitespace);
            let name = parts.next().unwrap().to_string();
            let mut attrs = BTreeMap::new();
            let mut a = parts.next().unwrap_or("").trim();
            while !a.is_empty() {
                let eq = a.find("=\"").expect("attribute=\"value\"");
                let close = a[eq + 2..].find('"').unwrap() + eq + 2;
                let key = a[..eq].trim().to_string();
                assert!(
                    key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'),
                    "{key}"
                );
                assert!(
                    attrs.insert(key, a[eq + 2..close].to_string()).is_none(),
                    "repeated attribute"
                );
                a = a[close + 1..].trim_start();
            }
            let el = El {
                name,
                attrs,
                text: String::new(),
                children: vec![],
            };
            if selfclosing {
                stack.last_mut().unwrap().children.push(el);
            } else {
                stack.push(el);
            }
            rest = &r[end + 1..];
        } else {
            let end = rest.find('<').unwrap_or(rest.len());
            assert!(
                !rest[..end].contains('&') && !rest[..end].contains('>'),
                "raw markup in text"
            );
            stack.last_mut().unwrap().text.push_str(rest[..end].trim());
            rest = &rest[end..];
        }
    }
    assert_eq!(stack.len(), 1, "unclosed elements");
    let mut doc = stack.pop().unwrap();
    assert_eq!(doc.children.len(), 1, "one root element");
    doc.children.pop().unwrap()
}

impl El {
    fn find<'a>(&'a self, path: &[&str]) -> &'a El {
        path.iter().fold(self, |e, n| {
            e.children
                .iter()
                .find(|c| c.name == *n)
                .unwrap_or_else(|| panic!("{n}"))
        })
    }
    /// A DataArray's bytes: the UInt64 header checked against the rest.
    fn bytes(&self) -> Vec<u8> {
        assert_eq!(self.attrs["format"], "binary");
        let b = unbase64(&self.text);
        let n = u64::from_le_bytes(b[..8].try_into().unwrap()) as usize;
        assert_eq!(n, b.len() - 8, "{}: header byte count", self.attrs["Name"]);
        b[8..].to_vec()
    }
    fn f64s(&self) -> Vec<f64> {
        self.bytes()
            .chunks(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect()
    }
    fn array(&self, name: &str) -> &El {
        self.children
            .iter()
            .find(|c| c.attrs.get("Name").map(String::as_str) == Some(name))
            .unwrap()
    }
}

fn unbase64(s: &str) -> Vec<u8> {
    const A: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let v: Vec<u32> = s
        .bytes()
        .filter(|&c| c != b'=')
        .map(|c| A.iter().position(|&a| a == c).unwrap() as u32)
        .collect();
    let mut out = Vec::new();
    for c in v.chunks(4) {
        let n = c
            .iter()
            .enumerate()
            .fold(0, |n, (k, x)| n | x << (18 - 6 * k));
        out.extend_from_slice(&n.to_be_bytes()[1..c.len()]);
    }
    out
}

#[test]
fn a_snapshot_reads_back_every_value_of_the_moving_particles() {
    let mut f = flume();
    f.advance_to(0.3).unwrap();
    let ps = f.particles();
    let moving: Vec<usize> = (0..ps.len())
        .filter(|&i| matches!(ps.kind(i), ParticleKind::Fluid | ParticleKind::Paddle))
        .collect();
    assert!(moving.iter().any(|&i| ps.kind(i) == ParticleKind::Paddle));
    let root = parse(&vtu(ps, &moving, 0.3, Fields::All));
    assert_eq!(root.attrs["type"], "UnstructuredGrid");
    assert_eq!(
        root.find(&["UnstructuredGrid", "FieldData"])
            .array("TimeValue")
            .text,
        "0.3"
    );
    let piece = root.find(&["UnstructuredGrid", "Piece"]);
    assert_eq!(piece.attrs["NumberOfPoints"], moving.len().to_string());
    assert_eq!(piece.attrs["NumberOfCells"], moving.len().to_string());
    let points = piece.find(&["Points"]).array("Points").f64s();
    let pd = piece.find(&["PointData"]);
    let vel = pd.array("velocity").f64s();
    let (p, rho) = (pd.array("pressure").f64s(), pd.array("density").f64s());
    let id: Vec<u32> = pd
        .array("id")
        .bytes()
        .chunks(4)
        .map(|c| u32::from_le_bytes(c.try_into().unwrap()))
        .collect();
    let (kind, wall) = (pd.array("kind").bytes(), pd.array("wall").bytes());
    for (k, &i) in moving.iter().enumerate() {
        // Bit for bit, with the flume's vertical as z.
        assert_eq!(points[3 * k..3 * k + 3], [ps.x[i], 0.0, ps.y[i]]);
        assert_eq!(vel[3 * k..3 * k + 3], [ps.vx[i], 0.0, ps.vy[i]]);
        assert_eq!((p[k], rho[k], id[k]), (ps.p[i], ps.rho[i], ps.id[i]));
        assert_eq!(kind[k], kind_code(ps.kind(i)));
        let expected = if i < ps.n_boundary {
            wall_code(ps.boundary_wall[i])
        } else {
            -1
        };
        assert_eq!(wall[k] as i8, expected);
    }
    let cells = piece.find(&["Cells"]);
    let ints = |n: &str| -> Vec<i64> {
        cells
            .array(n)
            .bytes()
            .chunks(8)
            .map(|c| i64::from_le_bytes(c.try_into().unwrap()))
            .collect()
    };
    assert_eq!(
        ints("connectivity"),
        (0..moving.len() as i64).collect::<Vec<_>>()
    );
    assert_eq!(
        ints("offsets"),
        (1..=moving.len() as i64).collect::<Vec<_>>()
    );
    assert!(cells.array("types").bytes().iter().all(|&t| t == 1));
}

#[test]
fn a_series_takes_snapshots_on_schedule_and_leaves_a_valid_pvd_after_each() {
    let dir = Scratch::new("series");
    // A stale snapshot of an earlier series is removed; other files stay.
    std::fs::create_dir_all(dir.0.join(PARTICLES_DIR)).unwrap();
    std::fs::write(dir.0.join("particles/000007.vtu"), "old").unwrap();
    std::fs::write(dir.0.join("particles/notes.txt"), "mine").unwrap();
    let mut s = ParticleSeries::create(&dir.0, 0.05, CLI_OPTIONS).unwrap();
    assert!(
        !dir.0.join("particles/000007.vtu").exists() && dir.0.join("particles/notes.txt").exists()
    );
    assert!(parse_pvd(&std::fs::read_to_string(s.pvd_path()).unwrap()).is_empty());
    let mut f = flume();
    let mut written = vec![];
    for k in 0..=10 {
        f.advance_to(k as f64 * 0.02).unwrap();
        if s.if_due(&f).unwrap() {
            written.push(k);
            let pvd = parse(&std::fs::read_to_string(s.pvd_path()).unwrap());
            assert_eq!(
                pvd.find(&["Collection"]).children.len(),
                2 * s.times().len()
            );
        }
    }
    // Rows every 0.02 s, snapshots every 0.05 s: the first row at or after 0, 0.05, 0.1, 0.15, 0.2.
    assert_eq!(written, [0, 3, 5, 8, 10]);
    let pvd = std::fs::read_to_string(s.pvd_path()).unwrap();
    assert_eq!(parse_pvd(&pvd), s.times());
    let sets = parse(&pvd);
    for (k, d) in sets.find(&["Collection"]).children.chunks(2).enumerate() {
        assert_eq!(d[0].attrs["file"], format!("particles/{k:06}.vtu"));
        assert_eq!(d[1].attrs["file"], "particles/boundary.vtu");
        assert_eq!(d[0].attrs["timestep"], d[1].attrs["timestep"]);
        assert!(dir.0.join(&d[0].attrs["file"]).exists());
    }
    // The boundary file: the fixed walls and mirrors only, each once.
    let b = parse(&std::fs::read_to_string(dir.0.join("particles/boundary.vtu")).unwrap());
    let piece = b.find(&["UnstructuredGrid", "Piece"]);
    let ps = f.particles();
    let fixed = (0..ps.n_boundary)
        .filter(|&i| ps.kind(i) != ParticleKind::Paddle)
        .count();
    assert_eq!(piece.attrs["NumberOfPoints"], fixed.to_string());
    assert!(piece
        .find(&["PointData"])
        .children
        .iter()
        .all(|a| a.attrs["Name"] != "pressure"));
    assert!(!std::fs::read_dir(dir.0.join(PARTICLES_DIR))
        .unwrap()
        .any(|e| { e.unwrap().file_name().to_string_lossy().ends_with(".tmp") }));

    // A rewind drops the later snapshots; the schedule goes on from the last one kept.
    s.rewind(0.1);
    assert_eq!(s.times().len(), 3);
    assert_eq!(
        parse_pvd(&std::fs::read_to_string(s.pvd_path()).unwrap()).len(),
        3
    );
    // A new episode: its t = 0 at the next time due (0.15), so the pvd's time never goes back.
    s.new_episode();
    let mut g = flume();
    assert!(s.if_due(&g).unwrap());
    g.advance_to(0.02).unwrap();
    assert!(!s.if_due(&g).unwrap());
    let t = s.times();
    assert_eq!(t.len(), 4);
    assert!((t[3] - 0.15).abs() < 1e-12 && t[3] > t[2], "{t:?}");
    // A resumed series (checkpoint at the row at 0.1 s, resumed at the next row, 0.12 s) keeps the snapshots
    // before that row, drops the later ones (0.15 s) and numbers on.
    let mut r = ParticleSeries::resume(&dir.0, 0.05, CLI_OPTIONS).unwrap();
    let mut h = flume();
    h.advance_to(0.12).unwrap();
    assert!(!r.if_due(&h).unwrap());
    assert_eq!(r.times().len(), 3, "{:?}", r.times());
    h.advance_to(0.16).unwrap();
    assert!(r.if_due(&h).unwrap());
    assert_eq!(r.times().len(), 4);
    let read = parse_pvd(&std::fs::read_to_string(r.pvd_path()).unwrap());
    assert_eq!(read, r.times());
    for (a, b) in read.iter().zip([0.0, 0.06, 0.1, 0.16]) {
        assert!((a - b).abs() < 1e-12, "{read:?}");
    }
}

#[test]
fn a_bad_interval_or_an_unwritable_folder_is_refused_naming_the_option() {
    let dir = Scratch::new("bad");
    for every in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        let e = ParticleSeries::create(&dir.0, every, CLI_OPTIONS).unwrap_err();
        assert!(
            e.starts_with("--snapshots: ") && e.contains("not a time > 0"),
            "{e}"
        );
    }
    // A folder under a plain file cannot be made, whoever runs the test (root included).
    let file = dir.0.join("a-file");
    std::fs::write(&file, "").unwrap();
    let names = OptionNames {
        interval: "snapshots_interval_s",
        dir: "snapshots_dir",
    };
    let e = ParticleSeries::create(&file.join("out"), 0.1, names).unwrap_err();
    assert!(
        e.starts_with("snapshots_dir ") && e.contains("cannot create"),
        "{e}"
    );
}
