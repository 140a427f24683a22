//! `bearing system run SYSTEM.toml [--out F.csv|-] [--outputs GLOB,...]`: a system file run by
//! the project's co-simulation master ([`fmi::master`]), every component an instance of its FMU
//! through the importer ([`FmuSlave`]), the outputs written as CSV by the CLI's output machinery
//! ([`CsvStream`]: `--out -`, a temporary file renamed at the end, the size stated and limited,
//! SIGINT and SIGTERM).
//!
//! # How it steps
//!
//! As OSP libcosim's fixed-step algorithm steps a system, so that where the algorithm is the
//! same (Jacobi) the results are libcosim's to the bit:
//! - every component is instantiated (instance name = component name), its start values are
//!   set, and [`Master::initialize`] sets up the experiment (start, stop), enters
//!   initialization mode, passes every connected value twice (libcosim passes them once per
//!   component: the same for systems of two) and exits initialization mode;
//! - the inputs of the first step are the producers' outputs after initialization,
//!   transformed (`factor * value + offset`), as in libcosim; fmpy's SSP runner gives every
//!   input 0.0 in the first step instead (and ignores factor and offset), which is no
//!   coupling at all for a component that starts loaded;
//! - the communication points are libcosim's: t_k = start + k h in integer nanoseconds,
//!   passed as `t_k_ns / 1e9`, the step as `t_(k+1) - t_k` of those doubles. fmpy's SSP runner
//!   sums `time += h` (0.1999999999999943 after 2000 steps of 1e-4 s, and a 2001st step
//!   because that is short of 0.2); the nanosecond clock ends at the stop time exactly and is
//!   the one whose arguments a master should pass.
//!
//! The rows are the outputs after initialization (t_0) and after every step (t_1 .. t_n);
//! libcosim's observer samples are rows 1..n. Gauss-Seidel, iterated steps (`passes`, FMU
//! state), rate partners (for components that can interpolate their inputs) and retries by
//! halving (`max_halvings`) are the master's own; no other host here runs them. Under
//! Gauss-Seidel a held input (no rate, or a consumer that does not interpolate) from a
//! component already stepped gets that component's value at the step's end.

use std::path::PathBuf;

use clap::Args;
use fmi::importer::{
    Causality as FmiCausality, Fmu, ImporterError, InstanceOptions, Status, VariableType,
};
use fmi::master::{
    Algorithm as MasterAlgorithm, Connection as MasterConnection, FmuSlave, Iteration, Master,
    MasterError, Settings, Slave, SlaveError,
};
use thiserror::Error;

use super::model::{self, Algorithm, Causality, Resolved, VarType};
use super::{fmu, SystemError};
use crate::csv::CsvStream;
use crate::error::{CliError, Result};
use crate::experiment::nominal;
use crate::interrupt::Interrupt;
use crate::output::OutSpec;
use crate::select;

#[derive(Debug, Args)]
pub struct RunArgs {
    /// The system: components (FMUs and start values), connections, experiment, [master].
    #[arg(value_name = "SYSTEM.toml")]
    pub system: PathBuf,

    /// The CSV file to write, or `-` for standard output (default: fmu-out/<name>.csv). A file
    /// is written to FILE.tmp and renamed at the end (an earlier FILE is never lost).
    #[arg(long, value_name = "FILE.csv")]
    pub out: Option<PathBuf>,

    /// The columns after `time`, as component.variable, `*` matching any text: `B.shaft.*`,
    /// `*.bearing.Fx` (default: every output of every component). Comma-separated or several.
    #[arg(long, value_name = "GLOB", value_delimiter = ',', num_args = 1..)]
    pub outputs: Vec<String>,

    /// Write a file larger than 1 GB, or larger than the free space on its file system.
    #[arg(long)]
    pub allow_large_output: bool,
}

/// What the master cannot run.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Refusal {
    #[error(
        "{connection}: an FMI {ty} connection; `bearing system run` (fmi::master) exchanges Real \
         values only (libcosim runs it: `bearing system export`)"
    )]
    NotReal { connection: String, ty: VarType },

    #[error(
        "{connection}: connects a calculated parameter to a parameter; `bearing system run` \
         (fmi::master) sets connected values at every step, and a parameter is fixed after \
         initialization"
    )]
    Parameter { connection: String },

    /// What `fmi::master` refuses when it is built (its own words).
    #[error("{0}")]
    Master(MasterError),
}

/// Why a run did not complete.
#[derive(Debug, Error)]
pub enum RunError {
    /// The system is one the master cannot run: bad input.
    #[error("{}: {reason}", path.display())]
    Refused { path: PathBuf, reason: Refusal },

    /// A component's FMU could not be opened or instantiated.
    #[error("component {component}: {}: {source}", fmu.display())]
    Open {
        component: String,
        fmu: PathBuf,
        #[source]
        source: ImporterError,
    },

    /// An FMU refused a start value, the experiment or its initialization: bad input (as in
    /// `run-fmu`).
    #[error("{what}: {source}")]
    Setup {
        what: &'static str,
        #[source]
        source: MasterError,
    },

    /// A step failed (discarded, not converged, an FMU error) or the outputs could not be read:
    /// a failed run.
    #[error("the co-simulation failed: {source}{reason}; {rows}")]
    Step {
        #[source]
        source: MasterError,
        /// `: <what the FMU logged>`, or empty.
        reason: String,
        /// What became of the rows before the failure.
        rows: String,
    },
}

impl RunError {
    /// Whether this is the user's input (exit code 2) rather than a failed run (1).
    pub fn is_bad_input(&self) -> bool {
        match self {
            RunError::Refused { .. } | RunError::Setup { .. } => true,
            RunError::Open { source, .. } => matches!(
                source,
                ImporterError::NotAnFmu { .. } | ImporterError::NoBinary { .. }
            ),
            RunError::Step { .. } => false,
        }
    }
}

impl From<RunError> for CliError {
    fn from(e: RunError) -> Self {
        SystemError::Run(Box::new(e)).into()
    }
}

/// What a run did.
pub struct RunSummary {
    /// The CSV as written (`standard output` for `-`).
    pub written: String,
    pub to_stdout: bool,
    pub rows: usize,
    pub t0: f64,
    pub t_end: f64,
    pub components: usize,
    pub algorithm: String,
    pub passes: usize,
    pub substeps: usize,
    pub steps: usize,
}

impl RunSummary {
    /// The line printed after the run.
    pub fn line(&self) -> String {
        let mut text = format!(
            "wrote {} ({} rows, t = {} .. {} s, {} components, {}",
            self.written,
            self.rows,
            nominal(self.t0),
            nominal(self.t_end),
            self.components,
            self.algorithm,
        );
        if self.passes != self.steps || self.substeps != self.steps {
            text += &format!(
                ": {} passes in {} sub-steps of {} steps",
                self.passes, self.substeps, self.steps
            );
        }
        text.push(')');
        text
    }
}

/// One CSV column: a component's output.
#[derive(Debug, Clone)]
struct Column {
    slave: usize,
    vr: u32,
    kind: VariableType,
}

/// The `factor * value + offset` connections of the master are Real; so must the system's be,
/// and none may set a parameter after initialization.
fn check_runnable(resolved: &Resolved) -> std::result::Result<(), Refusal> {
    for c in &resolved.connections {
        let connector = |end: &model::Endpoint| {
            resolved
                .components
                .iter()
                .find(|r| r.name == end.component)
                .and_then(|r| r.connectors.iter().find(|k| k.name == end.variable))
                .expect("resolve makes a connector of every end of a connection")
        };
        let (from, to) = (connector(&c.from), connector(&c.to));
        if from.ty != VarType::Real {
            return Err(Refusal::NotReal {
                connection: c.to_string(),
                ty: from.ty,
            });
        }
        if to.kind == Causality::Parameter {
            return Err(Refusal::Parameter {
                connection: c.to_string(),
            });
        }
    }
    Ok(())
}

/// `[master]` as `fmi::master::Settings` (the order as indices of the components).
fn settings(resolved: &Resolved) -> Settings {
    let m = &resolved.master;
    let algorithm = match &m.algorithm {
        Algorithm::Jacobi => MasterAlgorithm::Jacobi,
        Algorithm::GaussSeidel { order } => MasterAlgorithm::GaussSeidel(
            order
                .iter()
                .map(|name| {
                    resolved
                        .components
                        .iter()
                        .position(|c| &c.name == name)
                        .expect("the order is checked against the components")
                })
                .collect(),
        ),
    };
    Settings {
        algorithm,
        iteration: (m.passes > 1).then_some(Iteration {
            max_passes: m.passes as usize,
            rtol: m.rtol,
            atol: m.atol,
            quasi_newton: m.quasi_newton,
        }),
        max_halvings: m.max_halvings as usize,
    }
}

fn algorithm_text(m: &model::Master) -> String {
    match (&m.algorithm, m.passes) {
        (Algorithm::Jacobi, _) => "Jacobi".to_owned(),
        (Algorithm::GaussSeidel { order }, 1) => format!("Gauss-Seidel {}", order.join(", ")),
        (Algorithm::GaussSeidel { order }, p) => {
            format!(
                "Gauss-Seidel {} iterated (up to {p} passes)",
                order.join(", ")
            )
        }
    }
}

/// The start value for the importer.
fn fmi_value(v: &model::Value) -> fmi::Value {
    match v {
        model::Value::Real(x) => fmi::Value::Real(*x),
        model::Value::Integer(i) => fmi::Value::Integer(*i),
        model::Value::Boolean(b) => fmi::Value::Boolean(*b),
        model::Value::String(s) => fmi::Value::String(s.clone()),
    }
}

/// The columns `--outputs` selects among every numeric output of every component
/// (`component.variable`, components in file order, outputs in modelDescription order).
fn select_columns(
    requested: &[String],
    resolved: &Resolved,
    fmus: &[Fmu],
) -> Result<(Vec<String>, Vec<Column>)> {
    let names: Vec<&str> = resolved
        .components
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    let md = |i: usize| {
        fmus[i]
            .model_description()
            .expect("an archive has a model description")
    };
    let mut available = Vec::new();
    let mut columns = Vec::new();
    for (i, name) in names.iter().enumerate() {
        for v in md(i).outputs() {
            if v.kind() == VariableType::String {
                continue;
            }
            available.push(format!("{name}.{}", v.name));
            columns.push(Column {
                slave: i,
                vr: v.value_reference,
                kind: v.kind(),
            });
        }
    }
    for item in requested.iter().map(|s| s.trim()) {
        if item.contains('*') || item.is_empty() || item == "time" {
            continue;
        }
        let Some((component, _)) = item.split_once('.') else {
            return Err(CliError::Usage(format!(
                "--outputs {item} is not component.variable (e.g. {}.{})",
                names[0],
                available
                    .first()
                    .and_then(|a| a.split_once('.'))
                    .map_or("housing.x", |(_, v)| v)
            )));
        };
        if !names.contains(&component) {
            return Err(CliError::Usage(format!(
                "--outputs {item}: no component {component} (the components are {})",
                names.join(", ")
            )));
        }
    }
    let known = |full: &str| -> Option<&'static str> {
        let (component, variable) = full.split_once('.')?;
        let i = names.iter().position(|n| *n == component)?;
        md(i)
            .variable_by_name(variable)
            .map(|v| match v.causality() {
                FmiCausality::Parameter => "a parameter",
                FmiCausality::CalculatedParameter => "a calculated parameter",
                FmiCausality::Input => "an input",
                FmiCausality::Output => "a String output",
                _ => "a local variable",
            })
    };
    let chosen = select::select_listed(
        requested,
        &available,
        known,
        select::Help {
            listing: "the columns are component.variable, an output of the component's FMU",
            non_output: "",
        },
    )?;
    let picked = chosen
        .iter()
        .map(|n| {
            let j = available.iter().position(|a| a == n).expect("selected");
            columns[j].clone()
        })
        .collect();
    Ok((chosen, picked))
}

/// Reads the columns into `values` (one `fmi2Get*` per component and type).
fn read_columns(
    slaves: &mut [FmuSlave],
    columns: &[Column],
    values: &mut [f64],
) -> std::result::Result<(), SlaveError> {
    for (s, slave) in slaves.iter_mut().enumerate() {
        for kind in [
            VariableType::Real,
            VariableType::Integer,
            VariableType::Boolean,
        ] {
            let slots: Vec<usize> = (0..columns.len())
                .filter(|&j| {
                    columns[j].slave == s
                        && (columns[j].kind == kind
                            || (kind == VariableType::Integer
                                && columns[j].kind == VariableType::Enumeration))
                })
                .collect();
            if slots.is_empty() {
                continue;
            }
            let vrs: Vec<u32> = slots.iter().map(|&j| columns[j].vr).collect();
            let name = slave.name().to_owned();
            let error = |e: ImporterError| SlaveError {
                slave: name.clone(),
                message: e.to_string(),
            };
            let instance = slave.instance();
            match kind {
                VariableType::Real => {
                    let mut v = vec![0.0; vrs.len()];
                    let status = instance.get_real(&vrs, &mut v).map_err(error)?;
                    instance.check("fmi2GetReal", status).map_err(error)?;
                    for (&j, x) in slots.iter().zip(v) {
                        values[j] = x;
                    }
                }
                VariableType::Boolean => {
                    let mut v = vec![false; vrs.len()];
                    let status = instance.get_boolean(&vrs, &mut v).map_err(error)?;
                    instance.check("fmi2GetBoolean", status).map_err(error)?;
                    for (&j, b) in slots.iter().zip(v) {
                        values[j] = if b { 1.0 } else { 0.0 };
                    }
                }
                _ => {
                    let mut v = vec![0; vrs.len()];
                    let status = instance.get_integer(&vrs, &mut v).map_err(error)?;
                    instance.check("fmi2GetInteger", status).map_err(error)?;
                    for (&j, n) in slots.iter().zip(v) {
                        values[j] = f64::from(n);
                    }
                }
            }
        }
    }
    Ok(())
}

/// What the FMU of the slave named in a step failure logged about it (the discard's reason).
fn logged_reason(master: &mut Master<FmuSlave>, error: &MasterError) -> String {
    let MasterError::Discarded { slave, .. } = error else {
        return String::new();
    };
    let Some(s) = master.slaves_mut().iter_mut().find(|s| s.name() == slave) else {
        return String::new();
    };
    let log = s.instance().take_log();
    match log.iter().rev().find(|r| r.status != Status::Ok) {
        Some(r) => {
            let text = r.message.replace(['\n', '\r'], " ");
            let text = text.strip_prefix("fmi2DoStep: ").unwrap_or(&text);
            format!(": {}", text.trim_end_matches('.'))
        }
        None => String::new(),
    }
}

/// The communication points: libcosim's clock (see the module documentation).
struct Clock {
    start_ns: i64,
    step_ns: i64,
}

impl Clock {
    fn new(e: &model::Experiment) -> Self {
        Clock {
            start_ns: (e.start * 1e9).round() as i64,
            step_ns: (e.step * 1e9).round() as i64,
        }
    }

    fn point(&self, k: usize) -> f64 {
        (self.start_ns + k as i64 * self.step_ns) as f64 / 1e9
    }
}

/// Runs the system and writes the CSV.
pub fn run(a: &RunArgs) -> Result<RunSummary> {
    let system = model::System::from_toml_file(&a.system)?;
    let resolved = system
        .resolve(fmu::interface)
        .map_err(|source| SystemError::Invalid {
            path: a.system.clone(),
            source: Box::new(source),
        })?;
    let refused = |reason| RunError::Refused {
        path: a.system.clone(),
        reason,
    };
    check_runnable(&resolved).map_err(refused)?;
    let e = resolved.experiment;
    let steps = ((e.stop - e.start) / e.step).round() as usize;
    let clock = Clock::new(&e);

    let mut fmus = Vec::new();
    for c in &resolved.components {
        let fmu = Fmu::open_archive(&c.fmu).map_err(|source| RunError::Open {
            component: c.name.clone(),
            fmu: c.fmu.clone(),
            source,
        })?;
        fmus.push(fmu);
    }
    let (names, columns) = select_columns(&a.outputs, &resolved, &fmus)?;
    let out_path = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("fmu-out").join(format!("{}.csv", resolved.name)));
    if a.out.is_none() {
        std::fs::create_dir_all("fmu-out").map_err(CliError::io("cannot create", "fmu-out"))?;
    }
    let out = OutSpec::parse(&out_path)?;
    let to_stdout = out.is_stdout();

    let options = InstanceOptions {
        logging_on: false,
        echo_log: false,
        visible: false,
    };
    let mut slaves = Vec::new();
    for (c, fmu) in resolved.components.iter().zip(fmus) {
        let mut slave = FmuSlave::new(fmu, &c.name, &options).map_err(|source| RunError::Open {
            component: c.name.clone(),
            fmu: c.fmu.clone(),
            source,
        })?;
        for (name, value) in &c.parameters {
            slave
                .set_value(name, &fmi_value(value))
                .map_err(|e| RunError::Setup {
                    what: "setting the start values",
                    source: e.into(),
                })?;
        }
        slaves.push(slave);
    }
    let mut connections = Vec::new();
    for c in &resolved.connections {
        let mut conn = MasterConnection::named(&slaves, &c.from.to_string(), &c.to.to_string())
            .map_err(|e| refused(Refusal::Master(e)))?;
        if let Some(rate) = &c.rate {
            conn = conn
                .with_rate(&slaves, &rate.to_string())
                .map_err(|e| refused(Refusal::Master(e)))?;
        }
        conn.factor = c.factor;
        conn.offset = c.offset;
        connections.push(conn);
    }
    let mut master = Master::new(slaves, connections, settings(&resolved))
        .map_err(|e| refused(Refusal::Master(e)))?;
    master
        .initialize(clock.point(0), Some(clock.point(steps)))
        .map_err(|source| RunError::Setup {
            what: "initializing the system",
            source,
        })?;

    let mut csv = CsvStream::new(
        out,
        a.allow_large_output,
        steps + 1,
        &names,
        false,
        Interrupt::install(),
    );
    let mut values = vec![0.0; columns.len()];
    let mut row = Vec::with_capacity(columns.len() + 1);
    let mut write_row = |csv: &mut CsvStream, t: f64, values: &[f64]| {
        row.clear();
        row.push(t);
        row.extend_from_slice(values);
        csv.values(&row)
    };
    let (mut passes, mut substeps) = (0, 0);
    for k in 0..=steps {
        if k > 0 {
            let (t, t_next) = (clock.point(k - 1), clock.point(k));
            match master.step(t, t_next - t) {
                Ok(report) => {
                    passes += report.passes;
                    substeps += report.substeps;
                    // A discard that a retry got past leaves its message; keep the record short.
                    for s in master.slaves_mut() {
                        s.instance().take_log();
                    }
                }
                Err(source) => {
                    let reason = logged_reason(&mut master, &source);
                    return Err(step_failed(csv, source, reason));
                }
            }
        }
        if let Err(e) = read_columns(master.slaves_mut(), &columns, &mut values) {
            return Err(step_failed(csv, e.into(), String::new()));
        }
        write_row(&mut csv, clock.point(k), &values)?;
    }
    let rows = csv.rows();
    let written = csv.finish()?;
    Ok(RunSummary {
        written,
        to_stdout,
        rows,
        t0: clock.point(0),
        t_end: clock.point(steps),
        components: resolved.components.len(),
        algorithm: algorithm_text(&resolved.master),
        passes,
        substeps,
        steps,
    })
}

/// The error of a failed step, after keeping the rows before it where the other verbs keep
/// them: written to standard output or a device, not into a file (whose temporary file is
/// removed, an earlier file left as it was).
fn step_failed(csv: CsvStream, source: MasterError, reason: String) -> CliError {
    let target = csv.spec().describe();
    let earlier = csv.spec().replaces_a_file();
    let rows = match csv.abandon() {
        Ok(Some(1)) => format!("the row before it is on {target}"),
        Ok(Some(n)) => format!("the {n} rows before it are on {target}"),
        Ok(None) if earlier => format!("{target} not written (the earlier {target} is unchanged)"),
        Ok(None) => format!("{target} not written"),
        Err(e) => return e,
    };
    RunError::Step {
        source,
        reason,
        rows,
    }
    .into()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::model::tests::resolved;

    #[test]
    fn the_master_table_becomes_the_masters_settings() {
        let text = |master: &str| {
            format!(
                "name = \"s\"\n[experiment]\nstop = 1.0\nstep = 0.5\n[[components]]\nname = \
                 \"A\"\nfmu = \"x.fmu\"\n[[components]]\nname = \"B\"\nfmu = \"x.fmu\"\n\
                 [master]\n{master}"
            )
        };
        let r = resolved(&text("")).unwrap();
        assert_eq!(settings(&r), Settings::default());
        let r = resolved(&text(
            "algorithm = \"gauss-seidel\"\norder = [\"B\", \"A\"]\npasses = 8\nrtol = 1e-6\n\
             atol = 1e-12\nquasi_newton = false\nmax_halvings = 3",
        ))
        .unwrap();
        assert_eq!(
            settings(&r),
            Settings {
                algorithm: MasterAlgorithm::GaussSeidel(vec![1, 0]),
                iteration: Some(Iteration {
                    max_passes: 8,
                    rtol: 1e-6,
                    atol: 1e-12,
                    quasi_newton: false,
                }),
                max_halvings: 3,
            }
        );
        assert_eq!(
            algorithm_text(&r.master),
            "Gauss-Seidel B, A iterated (up to 8 passes)"
        );
        // One pass: no iteration.
        let r = resolved(&text("algorithm = \"gauss-seidel\"")).unwrap();
        assert_eq!(settings(&r).iteration, None);
    }

    #[test]
    fn what_the_master_cannot_run_is_refused() {
        // The test system's Integer connection A.bearing.n_loaded -> B.n.in.
        let r = resolved(crate::system::model::tests::TWO).unwrap();
        assert_eq!(
            check_runnable(&r).unwrap_err().to_string(),
            "connection A.bearing.n_loaded -> B.n.in: an FMI Integer connection; `bearing \
             system run` (fmi::master) exchanges Real values only (libcosim runs it: `bearing \
             system export`)"
        );
    }

    #[test]
    fn the_clock_is_libcosims_nanoseconds() {
        let c = Clock::new(&model::Experiment {
            start: 0.0,
            stop: 0.2,
            step: 1e-4,
        });
        assert_eq!(c.point(2000), 0.2);
        assert_eq!(c.point(3), 0.0003);
        // A running sum is not.
        let sum = (0..2000).fold(0.0, |t: f64, _| t + 1e-4);
        assert_ne!(sum, 0.2);
    }
}
