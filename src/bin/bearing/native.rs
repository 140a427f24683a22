//! `bearing simulate`: the native run, stepped exactly as an FMI host steps the FMU so that the
//! CSV is bit-identical to the FMU's (`bearing run-fmu` on the same settings writes the same bytes).
//!
//! The host (fmpy, the crate's importer) calls `fmi2DoStep(t_n, h_n)` on the grid of
//! [`bearing_fmu::grid`] (t_n = T0 + n DT, h_n = t_(n+1) - t_n), and the FMU sets its time to
//! t_n and integrates to t_n + h_n; here: `sim.set_time(t_n)` then `sim.advance_to(t_n + h_n)`.
//! The outputs are written at each t_n before the step, and once more at t_N after the last step.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use bearing_fmu::fmi::access::{read_computed, OutputView, Value};
use bearing_fmu::fmi::variables::{variables, Causality, Variable};
use bearing_fmu::sim::{Scenario, Simulator};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::args::SimulateArgs;
use crate::config;
use crate::error::{from_sim_new, CliError, Result};
use crate::output::AtomicFile;
use bearing_fmu::grid::{Grid, GridError};

/// What a finished run reports.
pub struct Summary {
    pub path: PathBuf,
    pub rows: usize,
    pub rk4_steps: usize,
    pub wall: std::time::Duration,
    pub t0: f64,
    pub t_end: f64,
}

/// Builds the scenario: defaults, then the configuration file, then `--set` in order.
pub fn scenario(args: &SimulateArgs) -> Result<Scenario> {
    let mut assignments = match &args.config {
        Some(path) => config::read_config(path)?,
        None => Vec::new(),
    };
    assignments.extend(config::parse_sets(&args.set.set)?);
    let mut s = Scenario::default();
    config::apply(&mut s, &assignments)?;
    Ok(s)
}

/// The output rows of the table, in table order (the CSV columns after `time`).
pub fn output_variables() -> Vec<&'static Variable> {
    variables()
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .collect()
}

/// Writes `time,<output names>`.
fn write_header(w: &mut impl Write, outputs: &[&Variable]) -> std::io::Result<()> {
    w.write_all(b"time")?;
    for v in outputs {
        write!(w, ",{}", v.name)?;
    }
    w.write_all(b"\n")
}

/// Writes one row: the time and each output, Reals by `{}` (shortest round-trip text),
/// Integers as integers and Booleans as 0/1 (the same text the importer writes for them).
fn write_row(
    w: &mut impl Write,
    t: f64,
    sim: &Simulator,
    outputs: &[&Variable],
) -> std::io::Result<()> {
    let view = OutputView::of(sim);
    write!(w, "{t}")?;
    for v in outputs {
        match read_computed(&view, v.quantity) {
            Some(Value::Real(x)) => write!(w, ",{x}")?,
            Some(Value::Integer(n)) => write!(w, ",{n}")?,
            Some(Value::Boolean(b)) => write!(w, ",{}", u8::from(b))?,
            None => unreachable!("every output row is readable: {}", v.name),
        }
    }
    w.write_all(b"\n")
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

/// Runs the simulation and writes the CSV.
pub fn run(args: &SimulateArgs) -> Result<Summary> {
    let grid = Grid::new(args.start_time, args.stop_time, args.output_interval).map_err(|e| {
        let flag = match e {
            GridError::Start(_) => "--start-time",
            GridError::Stop { .. } => "--stop-time",
            GridError::Interval(_) | GridError::TooMany { .. } => "--output-interval",
        };
        CliError::Usage(format!("{flag}: {e}"))
    })?;
    let scenario = scenario(args)?;
    let mut sim = Simulator::new(&scenario, grid.start).map_err(from_sim_new)?;
    let outputs = output_variables();

    // Create the temporary file before the run, so an unwritable --out fails at once.
    let mut file = AtomicFile::create(&args.out)?;
    write_header(file.writer(), &outputs).map_err(|e| file.write_error(e))?;

    let started = Instant::now();
    let bar = progress_bar(grid.steps, !args.no_progress);
    let mut rk4_steps = 0;
    // Redraw at most ~200 times: cheap for fast runs, smooth for long ones.
    let tick = (grid.steps / 200).max(1);
    for n in 0..grid.steps {
        let (t, h) = (grid.point(n), grid.step(n));
        write_row(file.writer(), t, &sim, &outputs).map_err(|e| file.write_error(e))?;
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
            bar.set_message(format!("{:.4}", t + h));
        }
    }
    let t_end = grid.point(grid.steps);
    write_row(file.writer(), t_end, &sim, &outputs).map_err(|e| file.write_error(e))?;
    bar.finish_and_clear();
    let path = file.commit()?;
    Ok(Summary {
        path,
        rows: grid.steps + 1,
        rk4_steps,
        wall: started.elapsed(),
        t0: grid.start,
        t_end,
    })
}
