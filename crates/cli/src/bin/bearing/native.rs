//! `bearing simulate`: the native run, stepped exactly as an FMI host steps the FMU so that the
//! CSV is bit-identical to the FMU's (`bearing run-fmu` on the same settings writes the same bytes).
//!
//! The host (fmpy, the crate's importer) calls `fmi2DoStep(t_n, h_n)` on the grid of
//! [`fmi::grid`] (t_n = T0 + n DT, h_n = t_(n+1) - t_n), and the FMU sets its time to
//! t_n and integrates to t_n + h_n; here: `sim.set_time(t_n)` then `sim.advance_to(t_n + h_n)`.
//! The outputs are written at each t_n before the step, and once more at t_N after the last step.
//! Input signals (`--input`) are set as fmpy sets them: at the start, and at each t_n after its
//! row is written and before the step (`fmi2SetReal` of every input column, then the prescribed
//! motion taken over as the FMU does it).

use std::time::Instant;

use bearing_fmu::fmu::access::{read_computed, read_settable, write, OutputView, Value};
use bearing_fmu::fmu::variables::{by_name, variables, Causality, Quantity, VarType, Variable};
use bearing_fmu::sim::{Scenario, Simulator};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::args::SimulateArgs;
use crate::config;
use crate::csv::CsvStream;
use crate::error::{from_sim_new, CliError, Result};
use crate::experiment::{self, nominal};
use crate::output::OutSpec;
use crate::profile::{self, Profile};
use crate::select;
use crate::sidecar::{self, Column, Experiment, InputInfo, Sidecar, StartValue};

/// What a finished run reports.
pub struct Summary {
    /// The CSV as written (`standard output` for `-`).
    pub written: String,
    pub sidecar: Option<String>,
    pub rows: usize,
    pub rk4_steps: usize,
    pub wall: std::time::Duration,
    pub t0: f64,
    pub t_end: f64,
}

impl Summary {
    /// The line printed on stderr.
    pub fn line(&self) -> String {
        let wall = self.wall.as_secs_f64();
        format!(
            "wrote {}{} ({} rows, t = {} .. {} s, {} solver steps, {:.3} s wall, {:.3} simulated s \
             per wall s)",
            self.written,
            self.sidecar
                .as_ref()
                .map(|s| format!(" and {s}"))
                .unwrap_or_default(),
            self.rows,
            nominal(self.t0),
            nominal(self.t_end),
            self.rk4_steps,
            wall,
            (self.t_end - self.t0) / wall.max(1e-9)
        )
    }
}

/// Builds the scenario: defaults, then the configuration file, then `--set` in order.
pub fn scenario(args: &crate::args::SetArgs) -> Result<Scenario> {
    let mut s = Scenario::default();
    config::apply(&mut s, &config::assignments(args)?)?;
    Ok(s)
}

/// The output rows of the table, in table order (the CSV columns after `time`).
pub fn output_variables() -> Vec<&'static Variable> {
    variables()
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .collect()
}

/// What a variable is, for messages: "a parameter", "an input", ...
pub fn kind_of(name: &str) -> Option<&'static str> {
    by_name(name).map(|v| match v.causality {
        Causality::Parameter => "a parameter",
        Causality::CalculatedParameter => "a calculated parameter",
        Causality::Input => "an input",
        Causality::Output => "an output",
        Causality::Local => "a local variable",
    })
}

/// The outputs `--outputs` selects, in the order given.
pub fn selected_outputs(requested: &[String]) -> Result<Vec<&'static Variable>> {
    let all: Vec<String> = output_variables()
        .iter()
        .map(|v| v.name.to_string())
        .collect();
    let names = select::select(requested, &all, kind_of)?;
    Ok(names
        .iter()
        .map(|n| by_name(n).expect("selected among the outputs"))
        .collect())
}

/// Writes one row: the time and each output, Reals by `{}` (shortest round-trip text),
/// Integers as integers and Booleans as 0/1 (the same text the importer writes for them).
/// The row at `t`: time, then each output as a number (Integers and Booleans as whole values,
/// which the CSV prints without a fraction).
fn fill_row(row: &mut Vec<f64>, t: f64, sim: &Simulator, outputs: &[&Variable]) {
    let view = OutputView::of(sim);
    row.clear();
    row.push(t);
    for v in outputs {
        row.push(match read_computed(&view, v.key) {
            Some(Value::Real(x)) => x,
            Some(Value::Integer(n)) => f64::from(n),
            Some(Value::Boolean(b)) => f64::from(u8::from(b)),
            Some(Value::String(_)) | None => {
                unreachable!("every output row is a readable number: {}", v.name)
            }
        });
    }
}

fn progress_bar(steps: usize, enabled: bool) -> ProgressBar {
    if !enabled || steps == 0 {
        return ProgressBar::hidden();
    }
    // indicatif draws nothing when stderr is not a terminal.
    let bar = ProgressBar::with_draw_target(Some(steps as u64), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {wide_bar} {percent:>3}% t = {msg} s (eta {eta})",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

/// The start values of a scenario for the sidecar: every parameter and input.
pub fn start_values(scenario: &Scenario) -> Vec<StartValue> {
    variables()
        .iter()
        .filter(|v| v.is_settable())
        .filter_map(|v| {
            let value = read_settable(scenario, v)?;
            Some(StartValue {
                name: v.name.to_string(),
                causality: if v.causality == Causality::Input {
                    "input"
                } else {
                    "parameter"
                },
                value: json_value(&value),
                item: match (v.ty, &value) {
                    (VarType::Choice(c), Value::Integer(n)) => c.item(*n).map(str::to_owned),
                    _ => None,
                },
                unit: v.unit.map(str::to_owned),
            })
        })
        .collect()
}

/// A value as JSON (a String as a string).
pub fn json_value(v: &Value) -> serde_json::Value {
    match v {
        Value::Real(x) => serde_json::json!(x),
        Value::Integer(n) => serde_json::json!(n),
        Value::Boolean(b) => serde_json::json!(b),
        Value::String(s) => serde_json::json!(s),
    }
}

/// The columns of the CSV with their units (from the variable table).
pub fn columns(names: impl IntoIterator<Item = String>) -> Vec<Column> {
    let mut out = vec![Column {
        name: "time".to_owned(),
        unit: Some("s".to_owned()),
    }];
    out.extend(names.into_iter().map(|name| {
        let unit = by_name(&name).and_then(|v| v.unit).map(str::to_owned);
        Column { name, unit }
    }));
    out
}

/// The input columns for the sidecar.
pub fn input_info(p: &Profile) -> InputInfo {
    InputInfo {
        file: p.path.clone(),
        columns: columns(p.variables.iter().map(|v| v.name.to_string()))
            .into_iter()
            .skip(1)
            .collect(),
    }
}

const SHAFT_MOTION: [Quantity; 4] = [
    Quantity::ShaftXIn,
    Quantity::ShaftYIn,
    Quantity::ShaftVxIn,
    Quantity::ShaftVyIn,
];
const HOUSING_MOTION: [Quantity; 4] = [
    Quantity::HousingXIn,
    Quantity::HousingYIn,
    Quantity::HousingVxIn,
    Quantity::HousingVyIn,
];

/// Sets every input column to its value at `t` in the scenario (checked by the table).
fn apply_inputs(scenario: &mut Scenario, p: &Profile, t: f64) -> Result<()> {
    for (j, var) in p.variables.iter().enumerate() {
        write(scenario, var, &Value::Real(p.signals.value(j, t))).map_err(|source| {
            CliError::Value {
                origin: format!("{} at t = {}", p.path, nominal(t)),
                source: Box::new(source),
                hint: String::new(),
            }
        })?;
    }
    Ok(())
}

/// Runs the simulation and writes the CSV (and its sidecar).
pub fn run(args: &SimulateArgs) -> Result<Summary> {
    let grid = experiment::grid(args.start_time, args.stop_time, args.output_interval)?;
    let mut scenario = scenario(&args.set)?;
    let profile = args.set.input.as_deref().map(profile::read).transpose()?;
    let outputs = selected_outputs(&args.output.outputs)?;
    let out = OutSpec::parse(&args.output.out)?;
    let sidecar_path =
        sidecar::path_for(&out, args.output.sidecar.as_deref(), args.output.no_sidecar);
    if let Some(p) = &profile {
        // fmpy sets the inputs once in initialization mode, at the start time.
        apply_inputs(&mut scenario, p, grid.start)?;
    }
    let (shaft_given, housing_given) = match &profile {
        Some(p) => (
            p.variables.iter().any(|v| SHAFT_MOTION.contains(&v.key)),
            p.variables.iter().any(|v| HOUSING_MOTION.contains(&v.key)),
        ),
        None => (false, false),
    };
    let initial = scenario;
    let mut sim = Simulator::new(&scenario, grid.start).map_err(from_sim_new)?;

    let names: Vec<String> = outputs.iter().map(|v| v.name.to_string()).collect();
    let mut csv = CsvStream::new(
        out,
        args.output.allow_large_output,
        grid.steps + 1,
        &names,
        false,
        crate::interrupt::Interrupt::install(),
    );

    let mut row = Vec::with_capacity(outputs.len() + 1);
    let started = Instant::now();
    let bar = progress_bar(grid.steps, !args.no_progress);
    let mut rk4_steps = 0;
    // Redraw at most ~200 times: cheap for fast runs, smooth for long ones.
    let tick = (grid.steps / 200).max(1);
    for n in 0..grid.steps {
        let (t, h) = (grid.point(n), grid.step(n));
        fill_row(&mut row, t, &sim, &outputs);
        csv.values(&row).inspect_err(|_| bar.abandon())?;
        if let Some(p) = &profile {
            apply_inputs(&mut scenario, p, t)?;
            sim.set_inputs(scenario.inputs).map_err(from_sim_new)?;
            sim.prescribe(shaft_given, housing_given);
        }
        sim.set_time(t);
        rk4_steps += sim.advance_to(t + h).map_err(|source| {
            bar.abandon();
            CliError::Run {
                hint: format!(
                    " (the internal step solver.step = {} s may be too large for this \
                     stiffness; try a smaller one)",
                    scenario.settings.step
                ),
                source,
            }
        })?;
        if (n + 1) % tick == 0 {
            bar.set_position((n + 1) as u64);
            bar.set_message(nominal(t + h));
        }
    }
    let t_end = grid.point(grid.steps);
    fill_row(&mut row, t_end, &sim, &outputs);
    csv.values(&row)?;
    bar.finish_and_clear();
    let rows = csv.rows();
    let given = csv.spec().describe();
    // The sidecar is written only for a complete CSV; both appear together at the end.
    let sidecar_out = match &sidecar_path {
        Some(path) => {
            let doc = Sidecar {
                format: sidecar::FORMAT,
                csv: given,
                crate_version: env!("CARGO_PKG_VERSION"),
                guid: bearing_fmu::fmu::model_description::guid(),
                fmu: None,
                command_line: sidecar::command_line(),
                experiment: Experiment {
                    start_time: grid.start,
                    stop_time: grid.stop,
                    output_interval: grid.interval,
                    rows,
                },
                input: profile.as_ref().map(input_info),
                start_values: start_values(&initial),
                columns: columns(names),
            };
            Some(sidecar::prepare(path, &doc)?)
        }
        None => None,
    };
    let written = csv.finish()?;
    let sidecar_written = sidecar_out.map(|o| o.commit()).transpose()?;
    Ok(Summary {
        written,
        sidecar: sidecar_written,
        rows,
        rk4_steps,
        wall: started.elapsed(),
        t0: grid.start,
        t_end,
    })
}
