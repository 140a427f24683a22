//! The CLI's errors. Each one prints as one line naming what was wrong, and maps to an exit
//! code: 2 for bad input (a usage error: unknown variable, bad value, inconsistent parameters,
//! unreadable configuration), 1 for a run that failed (the solution blew up, a file could not be
//! written, the FMU reported an error).

use std::path::PathBuf;

use bearing_fmu::fmi::access::AccessError;
use bearing_fmu::fmi::importer::ImporterError;
use bearing_fmu::fmi::package::PackageError;
use bearing_fmu::sim::SimError;
use thiserror::Error;

/// Exit code of a usage error (bad input).
pub const EXIT_USAGE: i32 = 2;
/// Exit code of a failed run.
pub const EXIT_FAILURE: i32 = 1;

#[derive(Debug, Error)]
pub enum CliError {
    /// A command-line argument that clap accepted but that makes no sense (`--set` without `=`,
    /// a negative output interval, ...).
    #[error("{0}")]
    Usage(String),

    /// A variable name that is not in the table.
    #[error("{origin}: unknown variable name \"{name}\"{hint} (`bearing variables` lists them)")]
    UnknownVariable {
        origin: String,
        name: String,
        hint: String,
    },

    /// A value the variable table refuses (parse error, out of range, not settable, ...).
    #[error("{origin}: {source}{hint}")]
    Value {
        origin: String,
        #[source]
        source: Box<AccessError>,
        hint: String,
    },

    /// The configuration file could not be read or parsed.
    #[error("{}: {message}", path.display())]
    Config { path: PathBuf, message: String },

    /// The scenario was rejected when the model was built (inconsistent geometry, ...).
    #[error("invalid parameters: {0}")]
    Scenario(#[source] SimError),

    /// The simulation failed while running.
    #[error("simulation failed: {source}{hint}")]
    Run {
        #[source]
        source: SimError,
        hint: String,
    },

    /// A file could not be created, written or renamed.
    #[error("{action} {}: {source}", path.display())]
    Io {
        action: &'static str,
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    #[error("packaging failed: {0}")]
    Package(#[from] PackageError),

    #[error("running the FMU failed: {0}")]
    Importer(#[from] ImporterError),

    /// A run or step of `bearing study` failed (its message names which).
    #[error("{0}")]
    Failed(String),
}

impl CliError {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Usage(_)
            | CliError::UnknownVariable { .. }
            | CliError::Value { .. }
            | CliError::Config { .. }
            | CliError::Scenario(_) => EXIT_USAGE,
            // The FMU refusing a start value or the experiment is bad input too.
            CliError::Importer(
                ImporterError::UnknownVariable(_)
                | ImporterError::TypeMismatch { .. }
                | ImporterError::Experiment(_),
            ) => EXIT_USAGE,
            CliError::Importer(ImporterError::Call { function, .. })
                if function.starts_with("fmi2Set") =>
            {
                EXIT_USAGE
            }
            CliError::Run { .. }
            | CliError::Io { .. }
            | CliError::Package(_)
            | CliError::Importer(_)
            | CliError::Failed(_) => EXIT_FAILURE,
        }
    }

    /// Wraps an I/O error with what was being done to which file.
    pub fn io(
        action: &'static str,
        path: impl Into<PathBuf>,
    ) -> impl FnOnce(std::io::Error) -> Self {
        let path = path.into();
        move |source| CliError::Io {
            action,
            path,
            source,
        }
    }
}

/// The error of building a simulator: bad input, except a failed equilibrium or solver, which
/// are failures of the run.
pub fn from_sim_new(e: SimError) -> CliError {
    match e {
        SimError::Equilibrium(_) | SimError::Solver(_) => CliError::Run {
            source: e,
            hint: String::new(),
        },
        _ => CliError::Scenario(e),
    }
}

pub type Result<T, E = CliError> = std::result::Result<T, E>;
