//! The generated `modelDescription.xml` headers and FMI 3's units: provenance present and well formed, units
//! through `TypeDefinitions` / `declaredType` only. (fmpy validates both documents against the standard's
//! schemas in the Python tests.)

use super::resources;
use crate::description::{self, iso8601_utc, type_name};
use crate::model::{Model, RESOURCE_SCENE};
use sphflume::scene::Scene;

/// The value of attribute `name` in the first element whose tag is `tag`.
fn attr<'a>(xml: &'a str, tag: &str, name: &str) -> Option<&'a str> {
    let start = xml.find(&format!("<{tag} "))?;
    let elem = &xml[start..start + xml[start..].find('>')?];
    let key = format!(" {name}=\"");
    let at = elem.find(&key)? + key.len();
    Some(&elem[at..at + elem[at..].find('"')?])
}

fn descriptions(tag: &str, generated: &str) -> (String, String) {
    let dir = resources(tag, "");
    let m = Model::new(&dir).unwrap();
    let scene = Scene::load(&dir.join(RESOURCE_SCENE), &[]).unwrap();
    (
        description::fmi2(&scene, &m.vars, &m.token, generated),
        description::fmi3(&scene, &m.vars, &m.token, generated),
    )
}

#[test]
fn both_headers_name_version_author_license_tool_and_date() {
    let when = description::generation_date_time().unwrap();
    let (d2, d3) = descriptions("description-header", &when);
    let v = env!("CARGO_PKG_VERSION");
    for d in [&d2, &d3] {
        let get = |n| attr(d, "fmiModelDescription", n).unwrap_or_else(|| panic!("no {n}"));
        assert_eq!(get("version"), v);
        assert_eq!(get("author"), "The sphflume developers");
        // The repository's licence (the workspace root's Cargo.toml says the same).
        assert_eq!(get("license"), "MIT OR Apache-2.0");
        assert_eq!(get("generationTool"), format!("sphflume package-fmu {v}"));
        let t = get("generationDateAndTime");
        assert_eq!(t, when);
        let b = t.as_bytes();
        assert!(
            t.len() == 20
                && t.ends_with('Z')
                && [4, 7].iter().all(|&i| b[i] == b'-')
                && b[10] == b'T'
                && [13, 16].iter().all(|&i| b[i] == b':')
                && t.chars().filter(char::is_ascii_digit).count() == 14,
            "{t}"
        );
    }
}

#[test]
fn dates_are_utc_calendar_dates() {
    assert_eq!(iso8601_utc(0), "1970-01-01T00:00:00Z");
    // A leap day, the last second of a century leap year, a 2026 time.
    assert_eq!(iso8601_utc(951_782_400), "2000-02-29T00:00:00Z");
    assert_eq!(iso8601_utc(978_307_199), "2000-12-31T23:59:59Z");
    assert_eq!(iso8601_utc(1_797_751_746), "2026-12-20T07:29:06Z");
    // SOURCE_DATE_EPOCH fixes the date (reproducible packaging); a bad one is refused by name.
    assert_eq!(
        description::date_time_from(Some("1797751746")).unwrap(),
        "2026-12-20T07:29:06Z"
    );
    let e = description::date_time_from(Some("yesterday")).unwrap_err();
    assert!(e.contains("SOURCE_DATE_EPOCH"), "{e}");
    assert!(description::date_time_from(None).unwrap().as_str() >= "2026-01-01T00:00:00Z");
}

#[test]
fn fmi3_declares_units_through_types_only() {
    let (d2, d3) = descriptions("description-units", "2026-01-01T00:00:00Z");
    let dir = resources("description-units", "");
    let m = Model::new(&dir).unwrap();
    let variables = d3.split("<ModelVariables>").nth(1).unwrap();
    assert!(
        !variables.contains(" unit="),
        "FMI 3 variables carry no unit attribute"
    );
    for v in m.vars.iter().filter(|v| v.unit.is_some()) {
        let u = v.unit.unwrap();
        let decl = format!("name=\"{}\" valueReference=\"{}\"", v.name, v.vr);
        let line = variables.lines().find(|l| l.contains(&decl)).unwrap();
        assert!(
            line.contains(&format!(" declaredType=\"{}\"", type_name(u))),
            "{line}"
        );
        // The type exists, with the unit, and the unit is defined.
        let ty = format!(
            "<Float64Type name=\"{}\" quantity=\"{0}\" unit=\"{}\"/>",
            type_name(u),
            u.symbol()
        );
        assert!(d3.contains(&ty), "{ty}");
        assert!(d3.contains(&format!("<Unit name=\"{}\">", u.symbol())));
        // FMI 2 keeps the unit on the variable, which its importers read.
        if v.versions == crate::vars::Versions::Both {
            assert!(d2.contains(&format!(" unit=\"{}\"", u.symbol())));
        }
    }
    assert!(!d2.contains("declaredType") && !d2.contains("TypeDefinitions"));
}

#[test]
fn inputs_declare_the_packaged_scenes_command_limits() {
    let (d2, d3) = descriptions("description-ranges", "2026-01-01T00:00:00Z");
    // examples/scenes/fmu_flume.toml: max_travel_m = 0.15, max_speed_m_s = 0.6.
    for (d, tag) in [(&d2, "Real"), (&d3, "Float64")] {
        let x = d.split("name=\"paddle_position\"").nth(1).unwrap();
        let u = d.split("name=\"paddle_velocity\"").nth(1).unwrap();
        let first = |s: &str| s[..s.find("/>").unwrap()].to_string();
        let has = |e: &str, attrs: &[&str]| attrs.iter().all(|a| e.contains(&format!(" {a}")));
        assert!(
            has(&first(x), &["min=\"-0.15\"", "max=\"0.15\""]),
            "{tag}: {}",
            first(x)
        );
        assert!(
            has(&first(u), &["min=\"-0.6\"", "max=\"0.6\""]),
            "{tag}: {}",
            first(u)
        );
        let t = first(d.split("name=\"threads\"").nth(1).unwrap());
        assert!(
            has(&t, &["start=\"0\"", "min=\"0\"", "max=\"1024\""]),
            "{tag}: {t}"
        );
    }
    // A scene whose paddle is prescribed takes no commands: no range.
    let dir = resources("description-prescribed", "");
    let scene = Scene::load(
        &dir.join(RESOURCE_SCENE),
        &["paddle.motion={method=\"solitary_goring1978\",wave_height_m=0.03}".into()],
    )
    .unwrap();
    let vars = crate::vars::variables(&scene).unwrap();
    let x = vars.iter().find(|v| v.name == "paddle_position").unwrap();
    assert_eq!((x.min, x.max), (None, None));
}

#[test]
fn threads_is_a_parameter_checked_when_set() {
    use crate::layer::Status;
    use crate::vars::VR_THREADS;
    let dir = resources("threads", "");
    for version in [2, 3] {
        let mut i = super::instance(version, &dir);
        assert_eq!(i.set_integers("set", &[VR_THREADS], &[-1]), Status::Error);
        assert_eq!(i.set_integers("set", &[VR_THREADS], &[1025]), Status::Error);
        let m = super::messages(&i);
        assert!(
            m.iter()
                .any(|m| m.contains("threads = -1: must be 0 (all cores) to 1024")),
            "{m:?}"
        );
        assert_eq!(i.set_integers("set", &[VR_THREADS], &[2]), Status::Ok);
        super::initialise(&mut i);
        assert_eq!(i.get_integers("get", &[VR_THREADS]), (Status::Ok, vec![2]));
        assert_eq!(i.do_step("step", 0.0, 0.02).0, Status::Ok);
        // Fixed: refused after initialisation.
        assert_eq!(i.set_integers("set", &[VR_THREADS], &[1]), Status::Error);
    }
}
