//! `bearing`: the command-line front end of bearing-fmu.
//!
//! - `bearing simulate --stop-time T --output-interval DT --out FILE.csv [--config FILE.toml]
//!   [--set NAME=VALUE]...`: native run, CSV of every output at every communication point.
//! - `bearing package`: write `fmu-out/DeepGrooveBallBearing.fmu` from the built cdylib.
//! - `bearing run-fmu [FMU] --out FILE.csv`: run a packaged FMU through the crate's importer.
//! - `bearing fmu`: package, then run the FMU's DefaultExperiment into
//!   `fmu-out/DeepGrooveBallBearing_default.csv`.
//! - `bearing variables`: the variable table.
//! - `bearing study paper --out results/paper`: the paper's grid through the packaged FMU
//!   (figures, report.md; see `bearing_fmu::study`).
//!
//! Errors print one line on stderr; exit code 2 for bad input, 1 for a failed run.

mod args;
mod config;
mod error;
mod fmu;
mod native;
mod output;
mod study;
mod variables;

use clap::Parser;

use args::{Cli, Command};
use error::Result;

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Simulate(a) => {
            let s = native::run(&a)?;
            let wall = s.wall.as_secs_f64();
            eprintln!(
                "wrote {} ({} rows, t = {} .. {} s, {} RK4 steps, {:.3} s wall, {:.3} simulated s per wall s)",
                s.path.display(),
                s.rows,
                s.t0,
                s.t_end,
                s.rk4_steps,
                wall,
                (s.t_end - s.t0) / wall.max(1e-9)
            );
        }
        Command::Package(a) => println!("{}", fmu::package(&a)?.display()),
        Command::RunFmu(a) => {
            let (result, path) = fmu::run_fmu(&a)?;
            println!("wrote {}", path.display());
            println!("{}", fmu::describe(&result));
        }
        Command::Fmu(a) => {
            let s = fmu::fmu(&a)?;
            println!("packaged {}", s.fmu.display());
            println!("simulated its DefaultExperiment: wrote {}", s.csv.display());
            println!("{}", fmu::describe(&s.result));
        }
        Command::Variables => variables::print(),
        Command::Study(a) => println!("{}", study::describe(&study::run(&a)?)),
    }
    Ok(())
}

fn main() {
    // No backtrace for the user: an internal error is one line and exit code 101.
    std::panic::set_hook(Box::new(|info| {
        eprintln!("bearing: internal error (please report): {info}");
    }));
    let cli = Cli::parse();
    if let Err(e) = run(cli) {
        eprintln!("bearing: error: {e}");
        std::process::exit(e.exit_code());
    }
}
