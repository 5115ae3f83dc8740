//! `modelDescription.xml` for FMI 2.0 and FMI 3.0, generated from the one table of [`crate::vars`].
//!
//! Plain string building with one escaping function rather than an XML crate: the documents are flat (one element
//! per variable, a handful of fixed elements), the FMU crate stays free of dependencies it does not need, and the
//! result is checked against the standard's schemas by `fmpy.validation.validate_fmu` in the Python tests.

use crate::vars::{Causality, Type, Var, Variability, Versions};
use sphflume::scene::Scene;
use sphflume::sph::Unit;

/// Model identifier of the FMI 2.0 FMU: its library is `binaries/linux64/sphflume.so`.
pub const MODEL_IDENTIFIER_FMI2: &str = "sphflume";
/// Model identifier of the FMI 3.0 FMU: `binaries/x86_64-linux/sphflume_fmi3.so`.
pub const MODEL_IDENTIFIER_FMI3: &str = "sphflume_fmi3";

/// Escape text for an XML attribute value.
pub fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\n' | '\r' | '\t' => out.push(' '),
            c if (c as u32) < 0x20 => {}
            c => out.push(c),
        }
    }
    out
}

fn causality(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Independent => "independent",
    }
}

fn variability(v: Variability) -> &'static str {
    match v {
        Variability::Fixed => "fixed",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

/// The units the variables use, each once, in a fixed order.
fn used_units(vars: &[Var]) -> std::collections::BTreeSet<Unit> {
    vars.iter().filter_map(|v| v.unit).collect()
}

fn unit_definitions(vars: &[Var]) -> String {
    let mut s = String::from("  <UnitDefinitions>\n");
    for u in used_units(vars) {
        let mut base = String::new();
        for (sym, e) in ["kg", "m", "s"].into_iter().zip(u.si_exponents()) {
            if e != 0 {
                base.push_str(&format!(" {sym}=\"{e}\""));
            }
        }
        s.push_str(&format!(
            "    <Unit name=\"{}\"><BaseUnit{base}/></Unit>\n",
            xml_escape(u.symbol())
        ));
    }
    s.push_str("  </UnitDefinitions>\n");
    s
}

/// FMI 3: the name of the `Float64Type` that carries unit `u` (the quantity it measures). FMI 3 variables name
/// their unit through `declaredType` (as the Reference FMUs do) rather than a `unit` attribute: both are valid
/// FMI 3, but an importer refused the attribute form, and every importer reads this one.
pub fn type_name(u: Unit) -> &'static str {
    match u {
        Unit::Metre => "Length",
        Unit::MetrePerSecond => "Velocity",
        Unit::Second => "Time",
        Unit::Pascal => "Pressure",
        Unit::NewtonPerMetre => "ForcePerLength",
        Unit::PascalSecond => "PressureImpulse",
        Unit::NewtonSecondPerMetre => "ImpulsePerLength",
    }
}

fn type_definitions(vars: &[Var]) -> String {
    let mut s = String::from("  <TypeDefinitions>\n");
    for u in used_units(vars) {
        let name = type_name(u);
        s.push_str(&format!(
            "    <Float64Type name=\"{name}\" quantity=\"{name}\" unit=\"{}\"/>\n",
            xml_escape(u.symbol())
        ));
    }
    s.push_str("  </TypeDefinitions>\n");
    s
}

/// ` min="…" max="…"` of a variable that declares a range (shortest round-trip decimals; integers as such).
fn range(v: &Var) -> String {
    let mut s = String::new();
    for (name, x) in [("min", v.min), ("max", v.max)] {
        match (x, v.ty) {
            (Some(x), Type::Integer) => s.push_str(&format!(" {name}=\"{}\"", x as i64)),
            (Some(x), _) => s.push_str(&format!(" {name}=\"{x:?}\"")),
            (None, _) => {}
        }
    }
    s
}

/// The author written into both descriptions (the crate's `authors`).
pub const AUTHOR: &str = env!("CARGO_PKG_AUTHORS");
/// The licence written into both descriptions: the crate's, which is the repository's (`Cargo.toml`).
pub const LICENSE: &str = env!("CARGO_PKG_LICENSE");

/// `generationDateAndTime`: ISO 8601 UTC, seconds. `SOURCE_DATE_EPOCH` (seconds since 1970, as reproducible
/// builds set it) gives the time when set, so that packaging the same tree twice gives the same bytes; the
/// clock otherwise.
pub fn generation_date_time() -> Result<String, String> {
    date_time_from(std::env::var("SOURCE_DATE_EPOCH").ok().as_deref())
}

/// [`generation_date_time`] for a `SOURCE_DATE_EPOCH` of `epoch` (`None`: unset, the clock).
pub fn date_time_from(epoch: Option<&str>) -> Result<String, String> {
    let secs = match epoch {
        Some(v) => v.trim().parse::<u64>().map_err(|_| {
            format!("SOURCE_DATE_EPOCH = {v:?}: not a whole number of seconds since 1970-01-01")
        })?,
        None => std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_err(|e| format!("the system clock is before 1970: {e}"))?
            .as_secs(),
    };
    Ok(iso8601_utc(secs))
}

/// Seconds since 1970 as `YYYY-MM-DDThh:mm:ssZ` (proleptic Gregorian; H. Hinnant's days-to-civil).
pub fn iso8601_utc(secs: u64) -> String {
    let (days, rem) = ((secs / 86_400) as i64, secs % 86_400);
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    )
}

/// The header attributes both versions share after the token: what made the FMU, when, and under which terms.
fn provenance(description: &str, generated: &str) -> String {
    let v = env!("CARGO_PKG_VERSION");
    format!(
        "description=\"{description}\" version=\"{v}\" author=\"{}\" license=\"{}\" \
         generationTool=\"sphflume package-fmu {v}\" generationDateAndTime=\"{}\" \
         variableNamingConvention=\"flat\"",
        xml_escape(AUTHOR),
        xml_escape(LICENSE),
        xml_escape(generated)
    )
}

/// The categories [`crate::layer::Instance::log`] uses. Warnings and worse are always logged (as the Reference
/// FMUs do); `logAll` (progress) only with logging on.
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    (
        "logStatusWarning",
        "Warnings: rejected paddle commands, ignored inputs",
    ),
    (
        "logStatusDiscard",
        "A step that could not be completed (the flume blew up)",
    ),
    (
        "logStatusError",
        "Refused calls and failures, with the reason",
    ),
    ("logStatusFatal", "Unrecoverable errors"),
    ("logAll", "Everything, including progress"),
];

fn log_categories() -> String {
    let mut s = String::from("  <LogCategories>\n");
    for (name, description) in LOG_CATEGORIES {
        s.push_str(&format!(
            "    <Category name=\"{name}\" description=\"{}\"/>\n",
            xml_escape(description)
        ));
    }
    s.push_str("  </LogCategories>\n");
    s
}

fn header(scene: &Scene) -> (String, String) {
    let description = format!(
        "2D weakly-compressible SPH numerical wave flume (sphflume, after Zheng et al. 2012). Scene: {}",
        scene.description.trim()
    );
    let experiment = format!(
        "  <DefaultExperiment startTime=\"0\" stopTime=\"{}\" stepSize=\"{}\"/>\n",
        scene.end_time_s, scene.output_interval_s
    );
    (xml_escape(&description), experiment)
}

/// The FMI 2.0 Co-Simulation model description; `generated` is its `generationDateAndTime`.
pub fn fmi2(scene: &Scene, vars: &[Var], token: &str, generated: &str) -> String {
    let (description, experiment) = header(scene);
    let vars: Vec<&Var> = vars
        .iter()
        .filter(|v| v.versions == Versions::Both)
        .collect();
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    s.push_str(&format!(
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"sphflume\" guid=\"{token}\" {} \
         numberOfEventIndicators=\"0\">\n",
        provenance(&description, generated)
    ));
    s.push_str(&format!(
        "  <CoSimulation modelIdentifier=\"{MODEL_IDENTIFIER_FMI2}\" needsExecutionTool=\"false\" \
         canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"true\" \
         maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" \
         canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\" \
         canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" \
         providesDirectionalDerivative=\"false\"/>\n"
    ));
    s.push_str(&unit_definitions(
        &vars.iter().map(|v| (*v).clone()).collect::<Vec<_>>(),
    ));
    s.push_str(&log_categories());
    s.push_str(&experiment);
    s.push_str("  <ModelVariables>\n");
    let mut outputs = Vec::new();
    for (i, v) in vars.iter().enumerate() {
        if v.causality == Causality::Output {
            outputs.push(i + 1);
        }
        s.push_str(&format!(
            "    <ScalarVariable name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" \
             variability=\"{}\">\n",
            xml_escape(&v.name),
            v.vr,
            xml_escape(&v.description),
            causality(v.causality),
            variability(v.variability)
        ));
        let elem = match v.ty {
            Type::Real => "Real",
            Type::Integer => "Integer",
            Type::String => "String",
        };
        let mut attrs = String::new();
        if let Some(start) = &v.start {
            attrs.push_str(&format!(" start=\"{}\"", xml_escape(start)));
        }
        if let Some(u) = v.unit {
            attrs.push_str(&format!(" unit=\"{}\"", xml_escape(u.symbol())));
        }
        attrs.push_str(&range(v));
        s.push_str(&format!("      <{elem}{attrs}/>\n"));
        s.push_str("    </ScalarVariable>\n");
    }
    s.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    for i in &outputs {
        s.push_str(&format!("      <Unknown index=\"{i}\"/>\n"));
    }
    s.push_str("    </Outputs>\n    <InitialUnknowns>\n");
    for i in &outputs {
        s.push_str(&format!("      <Unknown index=\"{i}\"/>\n"));
    }
    s.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    s
}

/// The FMI 3.0 Co-Simulation model description; `generated` is its `generationDateAndTime`.
pub fn fmi3(scene: &Scene, vars: &[Var], token: &str, generated: &str) -> String {
    let (description, experiment) = header(scene);
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    s.push_str(&format!(
        "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"sphflume\" instantiationToken=\"{token}\" {}>\n",
        provenance(&description, generated)
    ));
    s.push_str(&format!(
        "  <CoSimulation modelIdentifier=\"{MODEL_IDENTIFIER_FMI3}\" needsExecutionTool=\"false\" \
         canBeInstantiatedOnlyOncePerProcess=\"false\" canGetAndSetFMUState=\"true\" \
         canSerializeFMUState=\"true\" providesDirectionalDerivatives=\"false\" \
         providesAdjointDerivatives=\"false\" canHandleVariableCommunicationStepSize=\"true\" \
         maxOutputDerivativeOrder=\"0\" providesIntermediateUpdate=\"false\" \
         mightReturnEarlyFromDoStep=\"true\" canReturnEarlyAfterIntermediateUpdate=\"false\" \
         hasEventMode=\"false\"/>\n"
    ));
    s.push_str(&unit_definitions(vars));
    s.push_str(&type_definitions(vars));
    s.push_str(&log_categories());
    s.push_str(&experiment);
    s.push_str("  <ModelVariables>\n");
    for v in vars {
        let elem = match v.ty {
            Type::Real => "Float64",
            Type::Integer => "Int32",
            Type::String => "String",
        };
        let mut attrs = format!(
            " name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"",
            xml_escape(&v.name),
            v.vr,
            xml_escape(&v.description),
            causality(v.causality),
            variability(v.variability)
        );
        if let Some(u) = v.unit {
            attrs.push_str(&format!(" declaredType=\"{}\"", type_name(u)));
        }
        attrs.push_str(&range(v));
        let mut children = String::new();
        match (&v.start, v.ty) {
            (Some(start), Type::String) => {
                children.push_str(&format!("      <Start value=\"{}\"/>\n", xml_escape(start)))
            }
            (Some(start), _) => attrs.push_str(&format!(" start=\"{}\"", xml_escape(start))),
            (None, _) => {}
        }
        if let Some(n) = v.dimension {
            children.push_str(&format!("      <Dimension start=\"{n}\"/>\n"));
        }
        if children.is_empty() {
            s.push_str(&format!("    <{elem}{attrs}/>\n"));
        } else {
            s.push_str(&format!("    <{elem}{attrs}>\n{children}    </{elem}>\n"));
        }
    }
    s.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    let outputs: Vec<&Var> = vars
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .collect();
    for v in &outputs {
        s.push_str(&format!("    <Output valueReference=\"{}\"/>\n", v.vr));
    }
    for v in &outputs {
        s.push_str(&format!(
            "    <InitialUnknown valueReference=\"{}\"/>\n",
            v.vr
        ));
    }
    s.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    s
}
