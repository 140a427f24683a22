//! `bearing package`, `bearing run-fmu` and `bearing fmu`: the FMU side, through the crate's
//! packager and its Rust FMI importer.

use std::path::{Path, PathBuf};

use bearing_fmu::fmi::access::Value;
use bearing_fmu::fmi::importer::{simulate, RunOptions, SimResult, Value as ImpValue};
use bearing_fmu::fmi::package::{find_cdylib, package_fmu};
use bearing_fmu::fmi::MODEL_IDENTIFIER;

use crate::args::{FmuArgs, PackageArgs, RunFmuArgs};
use crate::config;
use crate::error::{CliError, Result};
use crate::output::write_atomically;

/// Packages `<out_dir>/DeepGrooveBallBearing.fmu` from the cdylib in `profile_dir`.
pub fn package(args: &PackageArgs) -> Result<PathBuf> {
    let cdylib = find_cdylib(&args.profile_dir)?;
    Ok(package_fmu(&cdylib, &args.out_dir)?)
}

fn importer_value(v: Value) -> ImpValue {
    match v {
        Value::Real(x) => ImpValue::Real(x),
        Value::Integer(n) => ImpValue::Integer(n),
        Value::Boolean(b) => ImpValue::Boolean(b),
    }
}

/// Writes an importer result as CSV through a temporary file.
fn write_result(result: &SimResult, out: &Path) -> Result<PathBuf> {
    write_atomically(out, |w| result.write_csv_to(w))
}

/// Runs a packaged FMU and writes its CSV.
pub fn run_fmu(args: &RunFmuArgs) -> Result<(SimResult, PathBuf)> {
    if !args.fmu.is_file() {
        return Err(CliError::Usage(format!(
            "{}: no such FMU (build and package it first: `bearing package`, or `bearing fmu`)",
            args.fmu.display()
        )));
    }
    let start_values = config::typed_values(&config::parse_sets(&args.set.set)?)?
        .into_iter()
        .map(|(name, v)| (name, importer_value(v)))
        .collect();
    let options = RunOptions {
        start_values,
        start_time: args.start_time,
        stop_time: args.stop_time,
        output_interval: args.output_interval,
        outputs: Vec::new(),
        logging_on: args.log,
        echo_log: args.log,
    };
    let result = simulate(&args.fmu, &options)?;
    let path = write_result(&result, &args.out)?;
    Ok((result, path))
}

/// The directory of the running executable (where cargo also puts the cdylib).
fn exe_dir() -> Result<PathBuf> {
    let exe = std::env::current_exe().map_err(CliError::io("cannot locate", "this executable"))?;
    Ok(exe
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from(".")))
}

/// What `bearing fmu` did.
pub struct FmuSummary {
    pub fmu: PathBuf,
    pub csv: PathBuf,
    pub result: SimResult,
}

/// Packages the FMU and runs its DefaultExperiment.
pub fn fmu(args: &FmuArgs) -> Result<FmuSummary> {
    let profile_dir = match &args.profile_dir {
        Some(d) => d.clone(),
        None => exe_dir()?,
    };
    let fmu = package(&PackageArgs {
        profile_dir,
        out_dir: args.out_dir.clone(),
    })?;
    let result = simulate(&fmu, &RunOptions::default())?;
    let csv = write_result(
        &result,
        &args.out_dir.join(format!("{MODEL_IDENTIFIER}_default.csv")),
    )?;
    Ok(FmuSummary { fmu, csv, result })
}

/// A few lines describing a result: rows, time span, and some signals.
pub fn describe(result: &SimResult) -> String {
    let times = result.times();
    let mut lines = vec![format!(
        "{} rows, t = {} .. {} s, {} outputs",
        result.rows.len(),
        times.first().copied().unwrap_or(f64::NAN),
        times.last().copied().unwrap_or(f64::NAN),
        result.names.len()
    )];
    let rms = |name: &str| {
        result.column(name).map(|c| {
            let n = c.len().max(1) as f64;
            (c.iter().map(|x| x * x).sum::<f64>() / n).sqrt()
        })
    };
    let max = |name: &str| {
        result
            .column(name)
            .map(|c| c.iter().copied().fold(f64::NEG_INFINITY, f64::max))
    };
    let last = |name: &str| result.column(name).and_then(|c| c.last().copied());
    if let Some(v) = rms("housing.ax") {
        lines.push(format!("RMS housing.ax = {v:.6e} m/s2"));
    }
    if let Some(v) = max("bearing.Q_max") {
        lines.push(format!("max bearing.Q_max = {v:.3} N"));
    }
    if let Some(v) = last("bearing.Fx") {
        lines.push(format!("final bearing.Fx = {v:.3} N"));
    }
    let freqs: Vec<String> = ["freq.FTF", "freq.BPFO", "freq.BPFI", "freq.BSF"]
        .iter()
        .filter_map(|n| last(n).map(|v| format!("{} = {v:.3} Hz", n.trim_start_matches("freq."))))
        .collect();
    if !freqs.is_empty() {
        lines.push(freqs.join(", "));
    }
    lines.join("\n")
}
