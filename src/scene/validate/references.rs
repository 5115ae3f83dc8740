//! The `[[references]]` section: each names a probe of the scene and a published curve the flume knows how to
//! scale to it ([`ReferenceCurve`], the one list), of the probe's kind.

use super::field::FieldCheck;
use crate::scene::error::SceneError;
use crate::scene::schema::ReferenceSpec;
use crate::sph::{Probe, ProbeKind};

/// A curve of `data/reference/` that a run can draw beside a probe. `cases::reference_curve` scales each.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReferenceCurve {
    /// Buchner (2002), sensor P1: p/(ρgH) against t√(g/H).
    BuchnerP1,
    /// Buchner (2002), sensor P2.
    BuchnerP2,
    /// Martin & Moyce (1952), square column: z/a against t√(g/a).
    MartinMoyceN1Front,
    /// Martin & Moyce (1952) Table 2, n² = 2: z/a against t√(2g/a).
    MartinMoyceN2Front,
}

impl ReferenceCurve {
    pub const ALL: [ReferenceCurve; 4] = [
        ReferenceCurve::BuchnerP1,
        ReferenceCurve::BuchnerP2,
        ReferenceCurve::MartinMoyceN1Front,
        ReferenceCurve::MartinMoyceN2Front,
    ];

    /// Its file under `data/reference/`.
    pub fn file(self) -> &'static str {
        match self {
            ReferenceCurve::BuchnerP1 => "wall_pressure/buchner2002_P1.csv",
            ReferenceCurve::BuchnerP2 => "wall_pressure/buchner2002_P2.csv",
            ReferenceCurve::MartinMoyceN1Front => "dam_break/martin_moyce_1952_n1_front.csv",
            ReferenceCurve::MartinMoyceN2Front => "dam_break/martin_moyce_1952_n2_front.csv",
        }
    }

    /// Who measured or derived it, for a legend.
    pub fn source(self) -> &'static str {
        match self {
            ReferenceCurve::BuchnerP1 => "Buchner (2002), P1",
            ReferenceCurve::BuchnerP2 => "Buchner (2002), P2",
            ReferenceCurve::MartinMoyceN1Front => "Martin & Moyce (1952), n² = 1",
            ReferenceCurve::MartinMoyceN2Front => "Martin & Moyce (1952), n² = 2",
        }
    }

    /// The probe kind (its name) it is drawn beside.
    pub fn probe_kind(self) -> &'static str {
        match self {
            ReferenceCurve::BuchnerP1 | ReferenceCurve::BuchnerP2 => "pressure",
            ReferenceCurve::MartinMoyceN1Front | ReferenceCurve::MartinMoyceN2Front => {
                "surge_front"
            }
        }
    }
}

/// The references, in the order written: (probe name, curve).
pub(super) fn references(
    chk: FieldCheck,
    specs: &[ReferenceSpec],
    probes: &[Probe],
) -> Result<Vec<(String, ReferenceCurve)>, SceneError> {
    let mut out = vec![];
    for (i, r) in specs.iter().enumerate() {
        let probe = probes.iter().find(|p| p.name == r.probe).ok_or_else(|| {
            chk.bad(
                &format!("references[{i}].probe"),
                format!(
                    "no probe is named `{}` (a scene whose probes are replaced needs its references too: \
                     `--set references=[]` drops them)",
                    r.probe
                ),
            )
        })?;
        let curve = ReferenceCurve::ALL
            .into_iter()
            .find(|c| c.file() == r.file)
            .ok_or_else(|| {
                let known: Vec<&str> = ReferenceCurve::ALL.iter().map(|c| c.file()).collect();
                chk.bad(
                    &format!("references[{i}].file"),
                    format!(
                        "`{}` is not a curve sphflume scales; it knows {}",
                        r.file,
                        known.join(", ")
                    ),
                )
            })?;
        let kind: &ProbeKind = &probe.kind;
        if kind.name() != curve.probe_kind() {
            return Err(chk.bad(
                &format!("references[{i}].file"),
                format!(
                    "{} is drawn beside a `{}` probe; `{}` is `{}`",
                    r.file,
                    curve.probe_kind(),
                    r.probe,
                    kind.name()
                ),
            ));
        }
        out.push((r.probe.clone(), curve));
    }
    Ok(out)
}
