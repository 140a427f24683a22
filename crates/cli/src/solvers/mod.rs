//! The solver study: accuracy against cost of each integration method and setting on the
//! paper's large defects, so that the FMU's default method is chosen by measurement.
//!
//! Cases: the 6206 at 1500 rpm under 1000 N with the paper's large (2 mm) outer defect and
//! the same inner defect, 0.5 s from rest. Each method and setting (RK4 at several fixed steps,
//! dopri5 at several tolerances) is compared with a reference (dopri5 at tolerance 1e-12,
//! itself checked against RK4 at 0.05 us) on two measures: the relative RMS error of the
//! housing acceleration over the run at 10 kHz, and the largest relative error of the first
//! three fault harmonics (BPFO or BPFI) of the housing acceleration after 0.1 s. Wall time is
//! the median of several runs of the whole stepping loop, outputs included.
//!
//! Unlike the other studies it runs the model's simulator directly, not the packaged FMU: it
//! times the solver, which is the same code in both, without the importer around it.

mod measure;
mod report;

pub use measure::{run_setting, Case, Errors, Measured, Setting, Trace};
pub use report::{run_study, StudyConfig, StudyError, StudyOutcome};
