//! The command line: what each subcommand takes. Parsing only; the work is in the other modules.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(
    name = "bearing",
    version,
    about = "Deep-groove ball bearing with clearance and local race defects \
             (Rehab et al. 2015): native simulation and FMI 2.0 Co-Simulation FMU",
    long_about = None
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate natively (no FMI) and write the outputs at every communication point as CSV.
    Simulate(SimulateArgs),
    /// Package the FMU from a built cdylib: <out-dir>/DeepGrooveBallBearing.fmu.
    Package(PackageArgs),
    /// Run a packaged FMU through the crate's FMI importer and write its outputs as CSV.
    RunFmu(RunFmuArgs),
    /// Package the FMU (from the cdylib next to this executable) and run its
    /// DefaultExperiment: writes <out-dir>/DeepGrooveBallBearing_default.csv.
    Fmu(FmuArgs),
    /// List the variables: name, causality, type, unit, start value, range, description.
    Variables,
    /// Reproduce a study through the packaged FMU: `bearing study paper --out results/paper`.
    Study(crate::study::StudyArgs),
}

/// `NAME=VALUE` pairs, in command-line order (later ones win).
#[derive(Debug, Args)]
pub struct SetArgs {
    /// Set a parameter or input by its FMI name, e.g. `bearing.Pd=30e-6`, `defect.kind=outer`,
    /// `shaft.speed=157.08`. Repeatable; overrides the configuration file.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
}

#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// A TOML file of variable values: `"defect.kind" = "outer"` or `[defect]` / `kind = "outer"`.
    #[arg(long, value_name = "FILE.toml")]
    pub config: Option<PathBuf>,

    #[command(flatten)]
    pub set: SetArgs,

    /// Start time T0, s.
    #[arg(
        long,
        value_name = "T0",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    pub start_time: f64,

    /// Stop time T, s (the last row is at T).
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub stop_time: f64,

    /// Communication interval DT, s: rows at T0 + n DT.
    #[arg(long, value_name = "DT", allow_negative_numbers = true)]
    pub output_interval: f64,

    /// The CSV file to write (written to FILE.tmp first, then renamed).
    #[arg(long, value_name = "FILE.csv")]
    pub out: PathBuf,

    /// Do not show a progress bar.
    #[arg(long)]
    pub no_progress: bool,
}

#[derive(Debug, Args)]
pub struct PackageArgs {
    /// The cargo profile directory holding libbearing_fmu.so.
    #[arg(long, value_name = "DIR", default_value = "target/release")]
    pub profile_dir: PathBuf,

    /// Where to write DeepGrooveBallBearing.fmu.
    #[arg(long, value_name = "DIR", default_value = "fmu-out")]
    pub out_dir: PathBuf,
}

#[derive(Debug, Args)]
pub struct RunFmuArgs {
    /// The FMU to run.
    #[arg(
        value_name = "FMU",
        default_value = "fmu-out/DeepGrooveBallBearing.fmu"
    )]
    pub fmu: PathBuf,

    #[command(flatten)]
    pub set: SetArgs,

    /// Start time, s (default: the FMU's DefaultExperiment).
    #[arg(long, value_name = "T0", allow_negative_numbers = true)]
    pub start_time: Option<f64>,

    /// Stop time, s (default: the FMU's DefaultExperiment).
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub stop_time: Option<f64>,

    /// Communication interval, s (default: the FMU's DefaultExperiment step size).
    #[arg(long, value_name = "DT", allow_negative_numbers = true)]
    pub output_interval: Option<f64>,

    /// The CSV file to write (written to FILE.tmp first, then renamed).
    #[arg(long, value_name = "FILE.csv")]
    pub out: PathBuf,

    /// Echo the FMU's log messages to stderr.
    #[arg(long)]
    pub log: bool,
}

#[derive(Debug, Args)]
pub struct FmuArgs {
    /// The cargo profile directory holding libbearing_fmu.so (default: the directory of this
    /// executable, where cargo puts the cdylib next to `bearing`).
    #[arg(long, value_name = "DIR")]
    pub profile_dir: Option<PathBuf>,

    /// Where to write the FMU and the CSV.
    #[arg(long, value_name = "DIR", default_value = "fmu-out")]
    pub out_dir: PathBuf,
}
