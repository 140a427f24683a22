//! `bearing package`, `bearing run-fmu` and `bearing fmu`: the FMU side, through the crate's
//! packager and its Rust FMI importer.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use bearing_fmu::fmu::MODEL_IDENTIFIER;
use bearing_fmu::fmu::{check_n_max_env, package_spec};
use fmi::grid::Grid;
use fmi::importer::{
    self, simulate_fmu_into, Fmu, ImporterError, ModelDescription, RowSink, RunExtras, RunOptions,
    Value,
};
use fmi::package::{PackageError, PackageOptions, PackageReport, PackageSpec, Platform};

use crate::args::{FmuArgs, OutputArgs, PackageArgs, PackageModel, RunFmuArgs, SetArgs};
use crate::config;
use crate::csv::CsvStream;
use crate::error::{CliError, Result};
use crate::experiment::{self, nominal};
use crate::native;
use crate::output::OutSpec;
use crate::profile;
use crate::select;
use crate::sidecar::{self, Column, Experiment, FmuInfo, Sidecar, StartValue};

/// The directory of the running executable (where cargo also puts the cdylib).
fn exe_dir() -> Result<PathBuf> {
    let exe = std::env::current_exe().map_err(CliError::io("cannot locate", "this executable"))?;
    Ok(exe
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from(".")))
}

/// `PLATFORM=FILE` of `--add-binary`.
fn parse_add_binary(text: &str) -> Result<(Platform, PathBuf)> {
    let (name, file) = text.split_once('=').ok_or_else(|| {
        CliError::Usage(format!(
            "--add-binary {text}: expected PLATFORM=FILE, e.g. \
             win64=target/x86_64-pc-windows-gnu/release/bearing_fmu.dll"
        ))
    })?;
    let platform = Platform::from_name(name.trim()).ok_or_else(|| {
        CliError::Package(PackageError::UnknownPlatform {
            name: name.trim().to_owned(),
        })
    })?;
    Ok((platform, PathBuf::from(file.trim())))
}

/// The FMUs `bearing package` writes, each from its model crate's [`PackageSpec`] and its
/// cdylib.
///
/// Both model crates are linked into this executable for their specs (modelDescription,
/// documentation, GUID), but only the bearing's emits `fmi2*` symbols (its `fmi::export_fmu!`
/// call is in `bearing-fmu`, whose cdylib is this executable's dependency): the rotor's call
/// lives in its own cdylib package, `rotor-fmu-cdylib`, which nothing links, because two
/// `export_fmu!` calls in one program define every `fmi2*` symbol twice. So the rotor's
/// library is not built by building this executable: `cargo build --release` (the workspace)
/// or `-p rotor-fmu-cdylib` builds it, and the GUID check below refuses one built from another
/// interface.
fn package_specs(model: PackageModel) -> Vec<PackageSpec> {
    match model {
        PackageModel::Bearing => vec![package_spec()],
        PackageModel::Rotor => vec![rotor_fmu::package_spec()],
        PackageModel::Flexible => vec![flexrotor_fmu::package_spec()],
        PackageModel::All => vec![
            package_spec(),
            rotor_fmu::package_spec(),
            flexrotor_fmu::package_spec(),
        ],
    }
}

/// Packages `<out_dir>/<modelIdentifier>.fmu` of the model(s) asked for from the cdylib in the
/// profile directory (default: beside this executable), after checking that the library matches
/// the modelDescription it will be packaged with, with the libraries for other platforms that
/// were asked for (one model only).
pub fn package(args: &PackageArgs) -> Result<Vec<PackageReport>> {
    if matches!(args.model, PackageModel::Bearing | PackageModel::All) {
        check_n_max_env()?;
    }
    if args.model == PackageModel::All && !(args.add_binary.is_empty() && args.merge.is_empty()) {
        return Err(CliError::Usage(
            "--add-binary and --merge name one model's libraries: give --model \
             DeepGrooveBallBearing, JeffcottRotor or FlexibleRotor with them"
                .to_owned(),
        ));
    }
    let options = PackageOptions {
        add_binaries: args
            .add_binary
            .iter()
            .map(|t| parse_add_binary(t))
            .collect::<Result<_>>()?,
        merge: args.merge.clone(),
    };
    let profile_dir = match &args.profile_dir {
        Some(d) => d.clone(),
        None => exe_dir()?,
    };
    // Every library is found and checked before the first .fmu is written.
    let specs = package_specs(args.model);
    let mut libraries = Vec::with_capacity(specs.len());
    for spec in &specs {
        let cdylib = spec.find_cdylib(&profile_dir)?;
        spec.verify_library(&cdylib)?;
        libraries.push(cdylib);
    }
    let mut reports = Vec::with_capacity(specs.len());
    for (spec, cdylib) in specs.iter().zip(&libraries) {
        reports.push(spec.package_fmu_with(cdylib, &args.out_dir, &options)?);
    }
    Ok(reports)
}

/// A few numbers about a run, gathered while it streams.
#[derive(Default)]
struct Describe {
    names: Vec<String>,
    rows: usize,
    t_first: Option<f64>,
    t_last: f64,
    ax: Option<usize>,
    ax_sum2: f64,
    q_max: Option<usize>,
    q_max_value: f64,
    last: Vec<f64>,
}

impl Describe {
    fn start(&mut self, names: &[String]) {
        self.names = names.to_vec();
        let col = |n: &str| names.iter().position(|x| x == n).map(|j| j + 1);
        self.ax = col("housing.ax");
        self.q_max = col("bearing.Q_max");
        self.q_max_value = f64::NEG_INFINITY;
    }

    fn row(&mut self, row: &[f64]) {
        self.rows += 1;
        self.t_first.get_or_insert(row[0]);
        self.t_last = row[0];
        if let Some(j) = self.ax {
            self.ax_sum2 += row[j] * row[j];
        }
        if let Some(j) = self.q_max {
            self.q_max_value = self.q_max_value.max(row[j]);
        }
        self.last.clear();
        self.last.extend_from_slice(row);
    }

    fn last_of(&self, name: &str) -> Option<f64> {
        let j = self.names.iter().position(|x| x == name)?;
        self.last.get(j + 1).copied()
    }

    fn lines(&self) -> String {
        let mut lines = vec![format!(
            "{} rows, t = {} .. {} s, {} outputs",
            self.rows,
            nominal(self.t_first.unwrap_or(f64::NAN)),
            nominal(self.t_last),
            self.names.len()
        )];
        if self.ax.is_some() && self.rows > 0 {
            let rms = (self.ax_sum2 / self.rows as f64).sqrt();
            lines.push(format!("RMS housing.ax = {rms:.6e} m/s2"));
        }
        if self.q_max.is_some() && self.rows > 0 {
            lines.push(format!("max bearing.Q_max = {:.3} N", self.q_max_value));
        }
        if let Some(v) = self.last_of("bearing.Fx") {
            lines.push(format!("final bearing.Fx = {v:.3} N"));
        }
        let freqs: Vec<String> = ["freq.FTF", "freq.BPFO", "freq.BPFI", "freq.BSF"]
            .iter()
            .filter_map(|n| {
                self.last_of(n)
                    .map(|v| format!("{} = {v:.3} Hz", n.trim_start_matches("freq.")))
            })
            .collect();
        if !freqs.is_empty() {
            lines.push(freqs.join(", "));
        }
        lines.join("\n")
    }
}

/// The importer's rows into the CSV stream; the first error ends the run.
struct CsvSink {
    csv: Option<CsvStream>,
    interrupt: crate::interrupt::Interrupt,
    spec: Option<(OutSpec, bool)>,
    describe: Describe,
    error: Option<CliError>,
}

impl RowSink for CsvSink {
    fn start(&mut self, names: &[String], grid: &Grid) -> ControlFlow<()> {
        let (spec, allow_large) = self.spec.take().expect("started once");
        self.csv = Some(CsvStream::new(
            spec,
            allow_large,
            grid.steps + 1,
            names,
            false,
            self.interrupt.clone(),
        ));
        self.describe.start(names);
        ControlFlow::Continue(())
    }

    fn row(&mut self, row: &[f64]) -> ControlFlow<()> {
        self.describe.row(row);
        let csv = self.csv.as_mut().expect("start comes first");
        let result = csv.values(row);
        match result {
            Ok(()) => ControlFlow::Continue(()),
            Err(e) => {
                self.error = Some(e);
                ControlFlow::Break(())
            }
        }
    }
}

/// What `run-fmu` did.
pub struct RunSummary {
    pub written: String,
    pub sidecar: Option<String>,
    pub description: String,
    pub to_stdout: bool,
}

/// The start values the FMU reported, with units and item names from its modelDescription.
fn fmu_start_values(md: &ModelDescription, values: &[(String, Value)]) -> Vec<StartValue> {
    values
        .iter()
        .map(|(name, value)| {
            let var = md.variable_by_name(name);
            StartValue {
                name: name.clone(),
                causality: match var.map(|v| v.causality()) {
                    Some(importer::Causality::Input) => "input",
                    _ => "parameter",
                },
                value: native::json_value(value),
                item: match (var, value) {
                    (Some(v), Value::Integer(n)) => md
                        .items(v)
                        .iter()
                        .find(|i| i.value == *n)
                        .map(|i| i.name.clone()),
                    _ => None,
                },
                unit: var.and_then(|v| v.unit()).map(str::to_owned),
            }
        })
        .collect()
}

/// The grid of a run-fmu: the options, else the FMU's DefaultExperiment, checked as for
/// `simulate`.
fn fmu_grid(md: &ModelDescription, args: &RunFmuArgs) -> Result<Grid> {
    let de = md.default_experiment.unwrap_or_default();
    let start = args
        .start_time
        .or(de.start_time.map(|x| x.0))
        .unwrap_or(0.0);
    let stop = args
        .stop_time
        .or(de.stop_time.map(|x| x.0))
        .ok_or_else(|| {
            CliError::Usage(
                "--stop-time is needed: the FMU's DefaultExperiment has no stopTime".to_owned(),
            )
        })?;
    let dt = args
        .output_interval
        .or(de.step_size.map(|x| x.0))
        .ok_or_else(|| {
            CliError::Usage(
                "--output-interval is needed: the FMU's DefaultExperiment has no stepSize"
                    .to_owned(),
            )
        })?;
    experiment::grid(start, stop, dt)
}

/// The importer says a bare shared library must be packaged first; here that is `bearing
/// package`.
fn with_package_hint(e: ImporterError) -> ImporterError {
    match e {
        ImporterError::NotAnFmu { path, reason } => ImporterError::NotAnFmu {
            path,
            reason: reason.replace("(package it first)", "(package it with `bearing package`)"),
        },
        e => e,
    }
}

/// Runs a packaged FMU and streams its CSV (and writes the sidecar).
pub fn run_fmu(args: &RunFmuArgs) -> Result<RunSummary> {
    if !args.fmu.exists() {
        return Err(CliError::Usage(format!(
            "{}: no such FMU (build and package it first: `bearing package`, or `bearing fmu`)",
            args.fmu.display()
        )));
    }
    let fmu = Fmu::open_archive(&args.fmu).map_err(with_package_hint)?;
    let md = fmu
        .model_description()
        .expect("an archive has a model description");
    let grid = fmu_grid(md, args)?;
    let start_values = config::typed_values(&config::assignments(&args.set)?)?;
    let profile = args.set.input.as_deref().map(profile::read).transpose()?;
    let available: Vec<String> = md.outputs().map(|v| v.name.clone()).collect();
    let outputs = select::select(&args.output.outputs, &available, |name| {
        md.variable_by_name(name).map(|v| match v.causality() {
            importer::Causality::Parameter => "a parameter",
            importer::Causality::Input => "an input",
            _ => "not an output",
        })
    })?;
    let out = OutSpec::parse(&args.output.out)?;
    let to_stdout = out.is_stdout();
    let sidecar_path =
        sidecar::path_for(&out, args.output.sidecar.as_deref(), args.output.no_sidecar);
    let log = args.log || !args.log_categories.is_empty();
    let options = RunOptions {
        start_values,
        start_time: Some(grid.start),
        stop_time: Some(grid.stop),
        output_interval: Some(grid.interval),
        outputs,
        logging_on: log,
        echo_log: log,
    };
    let extras = RunExtras {
        input: profile.as_ref().map(|p| p.signals.clone()),
        log_categories: args.log_categories.clone(),
    };
    let mut sink = CsvSink {
        csv: None,
        interrupt: crate::interrupt::Interrupt::install(),
        spec: Some((out, args.output.allow_large_output)),
        describe: Describe::default(),
        error: None,
    };
    let info = simulate_fmu_into(&fmu, &options, &extras, &mut sink)?;
    if let Some(e) = sink.error {
        return Err(e);
    }
    let csv = sink.csv.expect("the run started");
    let sidecar_out = match &sidecar_path {
        Some(path) => {
            let doc = Sidecar {
                format: sidecar::FORMAT,
                csv: csv.spec().describe(),
                crate_version: env!("CARGO_PKG_VERSION"),
                guid: bearing_fmu::fmu::model_description::guid(),
                fmu: Some(FmuInfo {
                    path: args.fmu.display().to_string(),
                    guid: md.guid.clone(),
                }),
                command_line: sidecar::command_line(),
                experiment: Experiment {
                    start_time: grid.start,
                    stop_time: grid.stop,
                    output_interval: grid.interval,
                    rows: info.rows,
                },
                input: profile.as_ref().map(native::input_info),
                start_values: fmu_start_values(md, &info.start_values),
                columns: {
                    let mut cols = vec![Column {
                        name: "time".to_owned(),
                        unit: Some("s".to_owned()),
                    }];
                    cols.extend(info.names.iter().map(|n| {
                        Column {
                            name: n.clone(),
                            unit: md
                                .variable_by_name(n)
                                .and_then(|v| v.unit())
                                .map(str::to_owned),
                        }
                    }));
                    cols
                },
            };
            Some(sidecar::prepare(path, &doc)?)
        }
        None => None,
    };
    let written = csv.finish()?;
    let sidecar_written = sidecar_out.map(|o| o.commit()).transpose()?;
    Ok(RunSummary {
        written,
        sidecar: sidecar_written,
        description: sink.describe.lines(),
        to_stdout,
    })
}

/// What `bearing fmu` did.
pub struct FmuSummary {
    pub fmu: PathBuf,
    pub run: RunSummary,
}

/// Packages the FMU and runs its DefaultExperiment.
pub fn fmu(args: &FmuArgs) -> Result<FmuSummary> {
    let report = package(&PackageArgs {
        model: PackageModel::Bearing,
        profile_dir: args.profile_dir.clone(),
        out_dir: args.out_dir.clone(),
        add_binary: Vec::new(),
        merge: Vec::new(),
    })?
    .remove(0);
    let run = run_fmu(&RunFmuArgs {
        fmu: report.fmu.clone(),
        set: SetArgs {
            config: None,
            bearing: None,
            set: Vec::new(),
            input: None,
        },
        start_time: None,
        stop_time: None,
        output_interval: None,
        output: OutputArgs {
            out: args.out_dir.join(format!("{MODEL_IDENTIFIER}_default.csv")),
            outputs: Vec::new(),
            sidecar: None,
            no_sidecar: false,
            allow_large_output: false,
        },
        log: false,
        log_categories: Vec::new(),
    })?;
    Ok(FmuSummary {
        fmu: report.fmu,
        run,
    })
}
