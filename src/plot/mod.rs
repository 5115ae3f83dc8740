//! `sphflume plot`: charts of a run directory against time, one per probe kind (and unit), in SVG and PNG: the
//! gauges' η(t), the loads, run-up, fronts and column heights, each with the published curve the scene names
//! beside its probe (`DIR/reference/NAME.csv`, written by `sphflume run`). It reads only the files a run writes
//! (`summary.json`, `series.csv`), so a run from another machine or version plots the same.

mod draw;

use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Why a run directory could not be plotted: the file and the reason.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("{file}: {reason}")]
    Input { file: PathBuf, reason: String },
    #[error("{file}: {reason}")]
    Output { file: PathBuf, reason: String },
}

/// A probe as `summary.json` lists it.
#[derive(Clone, Debug, Deserialize)]
pub struct ProbeEntry {
    pub name: String,
    pub kind: String,
    pub unit: String,
}

#[derive(Deserialize)]
struct SummaryProbes {
    probes: Vec<ProbeEntry>,
}

/// One curve of a chart.
#[derive(Clone, Debug)]
pub struct Curve {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// A published curve (drawn as points), not the simulation (a line).
    pub reference: bool,
}

/// One chart: every probe of one kind and unit, and their references.
#[derive(Clone, Debug)]
pub struct Chart {
    /// The file stem, e.g. `surface_elevation` (`pressure_Pa_s` for a second unit of a kind).
    pub stem: String,
    pub title: String,
    pub y_desc: String,
    pub curves: Vec<Curve>,
}

fn input(file: &Path, reason: impl ToString) -> PlotError {
    PlotError::Input {
        file: file.to_path_buf(),
        reason: reason.to_string(),
    }
}

/// What a probe kind is called on its chart (a kind not listed here is plotted under its own name).
fn title(kind: &str) -> &str {
    match kind {
        "surface_elevation" => "Surface elevation η at the gauges",
        "runup" => "Run-up above the still level",
        "surge_front" => "Surge front from the back wall",
        "column_height" => "Column height at the back wall",
        "pressure" => "Pressure",
        "wall_force" => "Wall force per metre of width",
        "paddle_force" => "Force on the paddle per metre of width",
        other => other,
    }
}

/// Read a run directory's probes, series and reference curves into charts, in the order the scene names the
/// probes' kinds.
pub fn charts(dir: &Path) -> Result<Vec<Chart>, PlotError> {
    let summary = dir.join("summary.json");
    let text = std::fs::read_to_string(&summary).map_err(|e| {
        input(
            &summary,
            format!("{e} (plot needs a finished run: `sphflume run SCENE --out DIR` writes it)"),
        )
    })?;
    let probes = serde_json::from_str::<SummaryProbes>(&text)
        .map_err(|e| input(&summary, e))?
        .probes;
    let series_path = dir.join("series.csv");
    let (header, rows) = read_csv(&series_path)?;
    if header.first().map(String::as_str) != Some("t") {
        return Err(input(&series_path, "the first column is not `t`"));
    }
    let (mut charts, mut keys): (Vec<Chart>, Vec<(String, String)>) = (vec![], vec![]);
    for p in &probes {
        let col = header.iter().position(|h| *h == p.name).ok_or_else(|| {
            input(
                &series_path,
                format!("no column `{}` (summary.json lists it)", p.name),
            )
        })?;
        let points: Vec<(f64, f64)> = rows
            .iter()
            .map(|r| (r[0], r[col]))
            .filter(|(t, v)| t.is_finite() && v.is_finite())
            .collect();
        let key = (p.kind.clone(), p.unit.clone());
        let i = match keys.iter().position(|k| *k == key) {
            Some(i) => i,
            None => {
                // A second unit of a kind (an impulse beside its mean) gets its own chart, named with the unit.
                let stem = if keys.iter().any(|(k, _)| *k == p.kind) {
                    let unit: String = p
                        .unit
                        .chars()
                        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
                        .collect();
                    format!("{}_{unit}", p.kind)
                } else {
                    p.kind.clone()
                };
                keys.push(key);
                charts.push(Chart {
                    stem,
                    title: title(&p.kind).to_string(),
                    y_desc: format!("{} ({})", p.kind, p.unit),
                    curves: vec![],
                });
                charts.len() - 1
            }
        };
        charts[i].curves.push(Curve {
            label: p.name.clone(),
            points,
            reference: false,
        });
        let reference = dir.join("reference").join(format!("{}.csv", p.name));
        if reference.exists() {
            let (h, rows) = read_csv(&reference)?;
            let label = reference_label(&reference).unwrap_or_else(|| h.join(", "));
            charts[i].curves.push(Curve {
                label,
                points: rows.iter().map(|r| (r[0], r[1])).collect(),
                reference: true,
            });
        }
    }
    Ok(charts)
}

/// A reference file's `# label:` header line, if it has one.
fn reference_label(path: &Path) -> Option<String> {
    std::fs::read_to_string(path)
        .ok()?
        .lines()
        .find_map(|l| l.strip_prefix("# label: ").map(str::to_string))
}

/// A CSV of numbers with one header line (lines starting with `#` skipped): the header and the rows, each as
/// long as the header.
fn read_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>), PlotError> {
    let text = std::fs::read_to_string(path).map_err(|e| input(path, e))?;
    let mut lines = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty());
    let header: Vec<String> = lines
        .next()
        .ok_or_else(|| input(path, "empty"))?
        .split(',')
        .map(|s| s.trim().to_string())
        .collect();
    let mut rows = vec![];
    for (i, l) in lines.enumerate() {
        let row: Result<Vec<f64>, _> = l.split(',').map(|s| s.trim().parse::<f64>()).collect();
        match row {
            Ok(r) if r.len() == header.len() => rows.push(r),
            _ => {
                return Err(input(
                    path,
                    format!("row {}: expected {} numbers", i + 2, header.len()),
                ))
            }
        }
    }
    Ok((header, rows))
}

/// Write every chart of run directory `dir` into `out` (default `DIR/plots`) as SVG and PNG; the files written.
pub fn plot_run_dir(dir: &Path, out: Option<&Path>) -> Result<Vec<PathBuf>, PlotError> {
    let out = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| dir.join("plots"));
    std::fs::create_dir_all(&out).map_err(|e| PlotError::Output {
        file: out.clone(),
        reason: e.to_string(),
    })?;
    let mut written = vec![];
    for c in charts(dir)? {
        for ext in ["svg", "png"] {
            let file = out.join(format!("{}.{ext}", c.stem));
            draw::chart(&c, &file).map_err(|reason| PlotError::Output {
                file: file.clone(),
                reason,
            })?;
            written.push(file);
        }
    }
    Ok(written)
}

/// The reference curves of a scene as `sphflume run` writes them, `DIR/reference/NAME.csv`: `t_s,value` in the
/// probe's unit, with the source and the scaling in `#` lines (`# label:` is the chart's legend).
pub fn write_references(
    dir: &Path,
    curves: &[crate::cases::ScaledCurve],
    units: &BTreeMap<String, String>,
) -> Result<(), PlotError> {
    if curves.is_empty() {
        return Ok(());
    }
    let rdir = dir.join("reference");
    std::fs::create_dir_all(&rdir).map_err(|e| PlotError::Output {
        file: rdir.clone(),
        reason: e.to_string(),
    })?;
    for c in curves {
        let unit = units.get(&c.probe).map(String::as_str).unwrap_or("");
        let mut text = format!(
            "# label: {} (data/reference/{})\n# scaled: {}\nt_s,value_{unit}\n",
            c.curve.source(),
            c.curve.file(),
            c.scaling
        );
        for (t, v) in &c.points {
            text.push_str(&format!("{t},{v}\n"));
        }
        let file = rdir.join(format!("{}.csv", c.probe));
        crate::run::write_atomic(&file, text.as_bytes()).map_err(|e| PlotError::Output {
            file: file.clone(),
            reason: e.to_string(),
        })?;
    }
    Ok(())
}

#[cfg(test)]
mod tests;
