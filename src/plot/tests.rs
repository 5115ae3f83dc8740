//! The charts of a run directory: grouped by kind and unit, references beside their probes, both formats
//! written, and a directory that is not a finished run refused naming the file.

use super::*;

fn run_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sphflume-plot-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.join("reference")).unwrap();
    std::fs::write(
        d.join("summary.json"),
        r#"{"particles": 1, "probes": [
            {"name": "eta_1", "kind": "surface_elevation", "unit": "m", "x": 1.0, "y": null},
            {"name": "p1", "kind": "pressure", "unit": "Pa", "x": 3.0, "y": 0.1},
            {"name": "eta_2", "kind": "surface_elevation", "unit": "m", "x": 2.0, "y": null},
            {"name": "I1", "kind": "pressure", "unit": "Pa·s", "x": 3.0, "y": 0.1}]}"#,
    )
    .unwrap();
    let mut series = "t,eta_1,p1,eta_2,I1\n".to_string();
    for i in 0..=50 {
        let t = 0.02 * i as f64;
        series += &format!(
            "{t},{},{},{},{}\n",
            0.01 * t.sin(),
            1000.0 * t,
            -0.01 * t,
            500.0 * t * t
        );
    }
    std::fs::write(d.join("series.csv"), series).unwrap();
    std::fs::write(
        d.join("reference/p1.csv"),
        "# label: Buchner (2002), P1\n# scaled: by H\nt_s,value_Pa\n0.1,50\n0.5,400\n",
    )
    .unwrap();
    d
}

#[test]
fn probes_are_grouped_by_kind_and_unit_with_their_references() {
    let d = run_dir("group");
    let charts = charts(&d).unwrap();
    let stems: Vec<&str> = charts.iter().map(|c| c.stem.as_str()).collect();
    assert_eq!(stems, ["surface_elevation", "pressure", "pressure_Pa_s"]);
    let labels: Vec<&str> = charts[0].curves.iter().map(|c| c.label.as_str()).collect();
    assert_eq!(labels, ["eta_1", "eta_2"]);
    let p = &charts[1];
    assert_eq!(p.y_desc, "pressure (Pa)");
    assert_eq!(p.curves.len(), 2);
    assert!(p.curves[1].reference && p.curves[1].label == "Buchner (2002), P1");
    assert_eq!(p.curves[1].points, vec![(0.1, 50.0), (0.5, 400.0)]);
    assert_eq!(charts[0].curves[1].points[50], (1.0, -0.01));
}

#[test]
fn both_formats_are_written_whole() {
    let d = run_dir("files");
    let files = plot_run_dir(&d, None).unwrap();
    assert_eq!(files.len(), 6);
    let svg = std::fs::read_to_string(d.join("plots/pressure.svg")).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("Buchner (2002), P1"),
        "{}",
        &svg[..200]
    );
    let png = std::fs::read(d.join("plots/surface_elevation.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let left: Vec<_> = std::fs::read_dir(d.join("plots"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("partial"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn what_is_not_a_finished_run_is_refused_naming_the_file() {
    let d = run_dir("bad");
    std::fs::remove_file(d.join("summary.json")).unwrap();
    let e = charts(&d).unwrap_err().to_string();
    assert!(
        e.contains("summary.json") && e.contains("finished run"),
        "{e}"
    );

    let d = run_dir("bad-row");
    std::fs::write(d.join("series.csv"), "t,eta_1,p1,eta_2,I1\n0,1,2\n").unwrap();
    let e = charts(&d).unwrap_err().to_string();
    assert!(e.contains("series.csv") && e.contains("row 2"), "{e}");

    let d = run_dir("bad-col");
    std::fs::write(d.join("series.csv"), "t,eta_1\n0,1\n").unwrap();
    let e = charts(&d).unwrap_err().to_string();
    assert!(e.contains("no column `p1`"), "{e}");
}
