//! Drives a sphflume co-simulation FMU (FMI 2 or FMI 3) through the `fmi` crate: the second importer of the
//! tests, independent of fmpy (its own archive handling, XML parser and library loader).
//!
//! ```text
//! rust-fmi-drive FMU INPUT_CSV STEP_S STOP_S NAME[,NAME...]
//! ```
//!
//! `INPUT_CSV` has the header `"time","paddle_position","paddle_velocity"` (tests/fmu/sphflume_in.csv). At each
//! communication point t = k·STEP_S the inputs are interpolated linearly in that table, set, and the FMU steps
//! to t + STEP_S, as fmpy's `simulate_fmu` does, so the two importers feed the FMU the same numbers. The named
//! outputs (Real/Float64 or Integer/Int32 variables) are printed as CSV to stdout, one row after initialisation
//! and one after every step, each value in Rust's shortest round-trip form.
//!
//! The arguments are five positional values; a command-line crate would add a second dependency tree to build
//! for a test tool, so they are read by hand.

use std::process::ExitCode;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation as _, Common as _};
use fmi::fmi3::import::Fmi3Import;
use fmi::fmi3::{CoSimulation as _, Common as _, Fmi3Model as _, GetSet as _};
use fmi::schema::traits::FmiModelDescription as _;
use fmi::schema::MajorVersion;
use fmi::traits::FmiImport as _;

/// An output's type, as the model description declares it.
#[derive(Clone, Copy)]
enum Kind {
    Real,
    Integer,
}

struct Args {
    fmu: String,
    table: Table,
    step: f64,
    stop: f64,
    outputs: Vec<String>,
}

/// The input table: time and the two paddle inputs, columns in that order.
struct Table {
    time: Vec<f64>,
    position: Vec<f64>,
    velocity: Vec<f64>,
}

impl Table {
    fn read(path: &str) -> Result<Self, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .ok_or(format!("{path}: empty"))?
            .split(',')
            .map(|h| h.trim().trim_matches('"').to_string())
            .collect();
        if header != ["time", "paddle_position", "paddle_velocity"] {
            return Err(format!(
                "{path}: header {header:?}, expected time,paddle_position,paddle_velocity"
            ));
        }
        let mut t = Table {
            time: Vec::new(),
            position: Vec::new(),
            velocity: Vec::new(),
        };
        for (i, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
            let v: Result<Vec<f64>, _> = line.split(',').map(|x| x.trim().parse::<f64>()).collect();
            match v.as_deref() {
                Ok([a, b, c]) => {
                    t.time.push(*a);
                    t.position.push(*b);
                    t.velocity.push(*c);
                }
                _ => return Err(format!("{path}: line {}: expected three numbers", i + 2)),
            }
        }
        if t.time.len() < 2 || t.time.windows(2).any(|w| w[1] <= w[0]) {
            return Err(format!(
                "{path}: needs two or more rows with increasing time"
            ));
        }
        Ok(t)
    }

    /// Linear interpolation at `time`, held constant outside the table: fmpy's `Input.interpolate`, term
    /// for term (the left insertion index, weights w0 = (t1 − time)/(t1 − t0) and 1 − w0), so that a
    /// communication point a rounding away from a row gives the same bits in both importers.
    fn at(&self, time: f64) -> [f64; 2] {
        let n = self.time.len();
        let i0 = self.time.partition_point(|&t| t < time);
        if i0 == 0 {
            return [self.position[0], self.velocity[0]];
        }
        if i0 == n {
            return [self.position[n - 1], self.velocity[n - 1]];
        }
        let (i, j) = (i0 - 1, i0);
        let w0 = (self.time[j] - time) / (self.time[j] - self.time[i]);
        let w1 = 1.0 - w0;
        let lerp = |c: &[f64]| w0 * c[i] + w1 * c[j];
        [lerp(&self.position), lerp(&self.velocity)]
    }
}

fn parse_args() -> Result<Args, String> {
    let a: Vec<String> = std::env::args().skip(1).collect();
    if a.len() != 5 {
        return Err("usage: rust-fmi-drive FMU INPUT_CSV STEP_S STOP_S NAME[,NAME...]".into());
    }
    let num = |s: &str, what: &str| {
        s.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite() && *v > 0.0)
            .ok_or(format!("{what}: {s:?} is not a positive number"))
    };
    Ok(Args {
        fmu: a[0].clone(),
        table: Table::read(&a[1])?,
        step: num(&a[2], "STEP_S")?,
        stop: num(&a[3], "STOP_S")?,
        outputs: a[4].split(',').map(str::to_string).collect(),
    })
}

/// The steps (t, H) from 0 to `stop`: t = k·STEP and H = (k + 1)·STEP − t, ending when t reaches `stop` within
/// a relative 1e-9, as fmpy's `simulate_fmu` computes them (not summed, so no drift; H varies in its last bits).
/// The third value is the point reached, (k + 1)·STEP.
fn steps(step: f64, stop: f64) -> impl Iterator<Item = (f64, f64, f64)> {
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs());
    (0u64..)
        .map(move |k| (k as f64 * step, (k + 1) as f64 * step))
        .take_while(move |&(t, _)| !(t > stop || close(t, stop)))
        .map(|(t, next)| (t, next - t, next))
}

fn print_header(outputs: &[String]) {
    println!("time,{}", outputs.join(","));
}

fn print_row(t: f64, values: &[String]) {
    println!("{t},{}", values.join(","));
}

fn run_fmi2(args: &Args) -> Result<(), String> {
    let import: Fmi2Import = fmi::import::from_path(&args.fmu).map_err(|e| e.to_string())?;
    let md = import.model_description();
    let vr = |name: &str| -> Result<(u32, Kind), String> {
        let v = md.model_variable_by_name(name).map_err(|e| e.to_string())?;
        let kind = match v.elem {
            fmi::schema::fmi2::ScalarVariableElement::Real { .. } => Kind::Real,
            fmi::schema::fmi2::ScalarVariableElement::Integer { .. } => Kind::Integer,
            _ => return Err(format!("{name}: neither Real nor Integer")),
        };
        Ok((v.value_reference, kind))
    };
    let inputs = [vr("paddle_position")?.0, vr("paddle_velocity")?.0];
    let outs: Vec<(u32, Kind)> = args
        .outputs
        .iter()
        .map(|n| vr(n))
        .collect::<Result<_, _>>()?;
    let mut inst = import
        .instantiate_cs("rust-fmi", false, false)
        .map_err(|e| e.to_string())?;
    let e = |what: &'static str| move |err: fmi::fmi2::Fmi2Error| format!("{what}: {err}");
    inst.setup_experiment(None, 0.0, None)
        .map_err(e("fmi2SetupExperiment"))?;
    inst.enter_initialization_mode()
        .map_err(e("fmi2EnterInitializationMode"))?;
    inst.exit_initialization_mode()
        .map_err(e("fmi2ExitInitializationMode"))?;
    let read = |inst: &mut fmi::fmi2::instance::InstanceCS| -> Result<Vec<String>, String> {
        outs.iter()
            .map(|&(r, kind)| match kind {
                Kind::Real => {
                    let mut v = [0.0];
                    inst.get_real(&[r], &mut v).map_err(e("fmi2GetReal"))?;
                    Ok(v[0].to_string())
                }
                Kind::Integer => {
                    let mut v = [0];
                    inst.get_integer(&[r], &mut v)
                        .map_err(e("fmi2GetInteger"))?;
                    Ok(v[0].to_string())
                }
            })
            .collect()
    };
    print_header(&args.outputs);
    print_row(0.0, &read(&mut inst)?);
    for (t, h, next) in steps(args.step, args.stop) {
        inst.set_real(&inputs, &args.table.at(t))
            .map_err(e("fmi2SetReal"))?;
        inst.do_step(t, h, true).map_err(e("fmi2DoStep"))?;
        print_row(next, &read(&mut inst)?);
    }
    inst.terminate().map_err(e("fmi2Terminate"))?;
    Ok(())
}

fn run_fmi3(args: &Args) -> Result<(), String> {
    let import: Fmi3Import = fmi::import::from_path(&args.fmu).map_err(|e| e.to_string())?;
    let md = import.model_description();
    let vr = |name: &str| -> Result<(u32, Kind), String> {
        use fmi::schema::fmi3::{AbstractVariableTrait as _, Variable};
        md.model_variables
            .variables
            .iter()
            .find_map(|v| match v {
                Variable::Float64(x) if x.name() == name => Some((x.value_reference(), Kind::Real)),
                Variable::Int32(x) if x.name() == name => {
                    Some((x.value_reference(), Kind::Integer))
                }
                _ => None,
            })
            .ok_or(format!("{name}: no Float64 or Int32 variable of that name"))
    };
    let inputs = [vr("paddle_position")?.0, vr("paddle_velocity")?.0];
    let outs: Vec<(u32, Kind)> = args
        .outputs
        .iter()
        .map(|n| vr(n))
        .collect::<Result<_, _>>()?;
    let mut inst = import
        .instantiate_cs("rust-fmi", false, false, false, false, &[])
        .map_err(|e| e.to_string())?;
    let e = |what: &'static str| move |err: fmi::fmi3::Fmi3Error| format!("{what}: {err}");
    inst.enter_initialization_mode(None, 0.0, None)
        .map_err(e("fmi3EnterInitializationMode"))?;
    inst.exit_initialization_mode()
        .map_err(e("fmi3ExitInitializationMode"))?;
    let read = |inst: &mut fmi::fmi3::instance::InstanceCS| -> Result<Vec<String>, String> {
        outs.iter()
            .map(|&(r, kind)| match kind {
                Kind::Real => {
                    let mut v = [0.0];
                    inst.get_float64(&[r], &mut v)
                        .map_err(e("fmi3GetFloat64"))?;
                    Ok(v[0].to_string())
                }
                Kind::Integer => {
                    let mut v = [0];
                    inst.get_int32(&[r], &mut v).map_err(e("fmi3GetInt32"))?;
                    Ok(v[0].to_string())
                }
            })
            .collect()
    };
    print_header(&args.outputs);
    print_row(0.0, &read(&mut inst)?);
    for (t, h, next) in steps(args.step, args.stop) {
        inst.set_float64(&inputs, &args.table.at(t))
            .map_err(e("fmi3SetFloat64"))?;
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
        inst.do_step(
            t,
            h,
            true,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last,
        )
        .map_err(e("fmi3DoStep"))?;
        if terminate || early {
            return Err(format!("fmi3DoStep from {t} s: ended early at {last} s"));
        }
        print_row(next, &read(&mut inst)?);
    }
    inst.terminate().map_err(e("fmi3Terminate"))?;
    Ok(())
}

fn main() -> ExitCode {
    let run = || -> Result<(), String> {
        let args = parse_args()?;
        let md = fmi::import::peek_descr_path(&args.fmu).map_err(|e| e.to_string())?;
        match md.major_version().map_err(|e| e.to_string())? {
            MajorVersion::FMI2 => run_fmi2(&args),
            MajorVersion::FMI3 => run_fmi3(&args),
            v => Err(format!(
                "{}: FMI version {v:?} is not driven here",
                args.fmu
            )),
        }
    };
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("rust-fmi-drive: {msg}");
            ExitCode::FAILURE
        }
    }
}
