//! The sweep, its table (errors.csv, report.md) and its figure (error_vs_time.png).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters::prelude::*;
use thiserror::Error;

use super::measure::{errors, harmonics, run_setting, Case, Errors, Measured, Setting};

/// What the sweep runs.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyConfig {
    pub cases: Vec<Case>,
    /// RK4 steps, s.
    pub rk4_steps: Vec<f64>,
    /// dopri5 tolerances.
    pub tolerances: Vec<f64>,
    /// The reference: dopri5 at this tolerance.
    pub reference_tolerance: f64,
    /// The reference's check: RK4 at this step (None: no check).
    pub check_step: Option<f64>,
    pub stop: f64,
    /// Output interval, s.
    pub dt: f64,
    /// Start-up time left out of the harmonics, s.
    pub settle: f64,
    /// Timed runs per setting (the median is reported).
    pub repeats: usize,
    pub out: PathBuf,
}

impl StudyConfig {
    /// The study as BENCHMARKS.md records it.
    pub fn standard(out: &Path) -> Self {
        Self {
            cases: vec![Case::OUTER, Case::INNER],
            rk4_steps: vec![0.25e-6, 0.5e-6, 1e-6, 2e-6, 3e-6, 6e-6, 10e-6],
            tolerances: vec![1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10],
            reference_tolerance: 1e-12,
            check_step: Some(0.05e-6),
            stop: 0.5,
            dt: 1e-4,
            settle: 0.1,
            repeats: 5,
            out: out.to_owned(),
        }
    }
}

#[derive(Debug, Error)]
pub enum StudyError {
    #[error("the reference of {case} failed: {message}")]
    Reference { case: &'static str, message: String },
    #[error("cannot write {path}: {source}")]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot draw {path}: {message}")]
    Plot { path: PathBuf, message: String },
}

/// One setting on one case.
#[derive(Debug, Clone, PartialEq)]
pub struct SettingResult {
    pub setting: Setting,
    pub outcome: Result<(Measured, Errors), String>,
}

/// One case's results.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseOutcome {
    pub case: Case,
    pub reference: Measured,
    pub reference_harmonics: [f64; 3],
    /// The reference against RK4 at the check step.
    pub check: Option<(f64, Errors)>,
    pub results: Vec<SettingResult>,
}

impl CaseOutcome {
    /// The cheapest run of `method` whose harmonics are within `bound`: (setting, wall).
    pub fn cheapest_within(&self, method: &str, bound: f64) -> Option<(Setting, f64)> {
        self.results
            .iter()
            .filter(|r| r.setting.method() == method)
            .filter_map(|r| r.outcome.as_ref().ok().map(|(m, e)| (r.setting, m.wall, e)))
            .filter(|(_, _, e)| e.harmonic_max() <= bound && e.acceleration_rms <= bound)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(s, w, _)| (s, w))
    }

    fn run(&self, setting: Setting) -> Option<&(Measured, Errors)> {
        self.results
            .iter()
            .find(|r| r.setting == setting)
            .and_then(|r| r.outcome.as_ref().ok())
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct StudyOutcome {
    pub config: StudyConfig,
    pub cases: Vec<CaseOutcome>,
    pub written: Vec<PathBuf>,
}

/// Runs the sweep and writes its files; `progress` is told each finished run.
pub fn run_study(
    config: &StudyConfig,
    mut progress: impl FnMut(&str),
) -> Result<StudyOutcome, StudyError> {
    let mut cases = Vec::new();
    for &case in &config.cases {
        let fault = case.fault_frequency();
        let reference = run_setting(
            &case,
            Setting::Dopri5(config.reference_tolerance),
            config.stop,
            config.dt,
            1,
        )
        .map_err(|e| StudyError::Reference {
            case: case.name,
            message: e.to_string(),
        })?;
        progress(&format!("{}: reference", case.name));
        let check = match config.check_step {
            Some(h) => {
                let m = run_setting(&case, Setting::Rk4(h), config.stop, config.dt, 1).map_err(
                    |e| StudyError::Reference {
                        case: case.name,
                        message: format!("RK4 check at {h} s: {e}"),
                    },
                )?;
                progress(&format!("{}: RK4 check", case.name));
                Some((h, errors(&m.trace, &reference.trace, fault, config.settle)))
            }
            None => None,
        };
        let settings = config
            .rk4_steps
            .iter()
            .map(|&h| Setting::Rk4(h))
            .chain(config.tolerances.iter().map(|&t| Setting::Dopri5(t)));
        let mut results = Vec::new();
        for setting in settings {
            let outcome = run_setting(&case, setting, config.stop, config.dt, config.repeats)
                .map(|m| {
                    let e = errors(&m.trace, &reference.trace, fault, config.settle);
                    (m, e)
                })
                .map_err(|e| e.to_string());
            progress(&format!("{}: {}", case.name, setting.label()));
            results.push(SettingResult { setting, outcome });
        }
        cases.push(CaseOutcome {
            case,
            reference_harmonics: harmonics(&reference.trace, fault, config.settle),
            reference,
            check,
            results,
        });
    }
    let mut outcome = StudyOutcome {
        config: config.clone(),
        cases,
        written: vec![],
    };
    std::fs::create_dir_all(&config.out).map_err(|source| StudyError::Write {
        path: config.out.clone(),
        source,
    })?;
    let write = |name: &str, text: String| -> Result<PathBuf, StudyError> {
        let path = config.out.join(name);
        std::fs::write(&path, text).map_err(|source| StudyError::Write {
            path: path.clone(),
            source,
        })?;
        Ok(path)
    };
    outcome.written.push(write("errors.csv", csv(&outcome))?);
    let figure = config.out.join("error_vs_time.png");
    plot(&figure, &outcome).map_err(|message| StudyError::Plot {
        path: figure.clone(),
        message,
    })?;
    outcome.written.push(figure);
    outcome
        .written
        .push(write("report.md", markdown(&outcome))?);
    Ok(outcome)
}

/// A step in microseconds for text: 0.05, not 0.049999999999999996.
fn micro(h: f64) -> f64 {
    (h * 1e6 * 1e9).round() / 1e9
}

fn csv(o: &StudyOutcome) -> String {
    let mut s = String::from(
        "case,method,value,wall_s,wall_min_s,wall_max_s,steps,realtime_factor,acceleration_rms_error,h1_error,h2_error,h3_error,failure\n",
    );
    for c in &o.cases {
        for r in &c.results {
            let head = format!(
                "{},{},{:e}",
                c.case.name,
                r.setting.method(),
                r.setting.value()
            );
            match &r.outcome {
                Ok((m, e)) => {
                    let _ = writeln!(
                        s,
                        "{head},{:.6},{:.6},{:.6},{},{:.1},{:.3e},{:.3e},{:.3e},{:.3e},",
                        m.wall,
                        m.wall_range.0,
                        m.wall_range.1,
                        m.trace.steps,
                        o.config.stop / m.wall,
                        e.acceleration_rms,
                        e.harmonics[0],
                        e.harmonics[1],
                        e.harmonics[2]
                    );
                }
                Err(msg) => {
                    let _ = writeln!(s, "{head},,,,,,,,,,\"{}\"", msg.replace('"', "'"));
                }
            }
        }
    }
    s
}

/// The cheapest setting of a method that meets a bound, and its wall time.
type Cheapest = Option<(Setting, f64)>;

/// The verdicts the issue asks for, per case.
struct Verdicts {
    /// (rk4 cheapest at 1 %, dopri5 cheapest at 1 %): setting and wall.
    at_one_percent: (Cheapest, Cheapest),
    /// The largest harmonic change between tolerance 1e-8 and 1e-10.
    tolerance_change: Option<f64>,
}

fn verdicts(c: &CaseOutcome, o: &StudyOutcome) -> Verdicts {
    let fault = c.case.fault_frequency();
    let change = match (c.run(Setting::Dopri5(1e-8)), c.run(Setting::Dopri5(1e-10))) {
        (Some(a), Some(b)) => {
            let (ha, hb) = (
                harmonics(&a.0.trace, fault, o.config.settle),
                harmonics(&b.0.trace, fault, o.config.settle),
            );
            Some(
                (0..3)
                    .map(|k| (ha[k] / hb[k] - 1.0).abs())
                    .fold(0.0, f64::max),
            )
        }
        _ => None,
    };
    Verdicts {
        at_one_percent: (
            c.cheapest_within("rk4", 0.01),
            c.cheapest_within("dopri5", 0.01),
        ),
        tolerance_change: change,
    }
}

fn markdown(o: &StudyOutcome) -> String {
    let cfg = &o.config;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Solver study: error against wall time\n\n\
         Generated by `bearing study solvers` (crates/cli/src/solvers). 6206, 1500 rpm, 1000 N, \
         from rest, {} s; outputs every {} s. Reference: dopri5 at tolerance {:e}. Errors: \
         relative RMS of housing.ax over the run; largest relative error of the first three \
         fault harmonics (2 pi f |V(f)| of housing.vx after {} s). Wall time: median of {} runs \
         of the whole stepping loop with outputs (min-max in errors.csv). The figure is \
         error_vs_time.png.\n",
        cfg.stop, cfg.dt, cfg.reference_tolerance, cfg.settle, cfg.repeats
    );
    for c in &o.cases {
        let _ = writeln!(
            s,
            "## {} ({} = {:.3} Hz)\n\nReference harmonics 1-3 x {}: {:.4e}, {:.4e}, {:.4e} m/s^2 ({} steps).",
            c.case.name,
            c.case.fault_name(),
            c.case.fault_frequency(),
            c.case.fault_name(),
            c.reference_harmonics[0],
            c.reference_harmonics[1],
            c.reference_harmonics[2],
            c.reference.trace.steps
        );
        if let Some((h, e)) = &c.check {
            let _ = writeln!(
                s,
                "Check of the reference: RK4 at {} us differs from it by {:.2e} (RMS of housing.ax) \
                 and {:.2e} (largest harmonic).",
                micro(*h),
                e.acceleration_rms,
                e.harmonic_max()
            );
        }
        let _ = writeln!(
            s,
            "\n| setting | wall (ms) | x real time | steps | housing.ax RMS error | harmonic errors 1, 2, 3 |\n|---|---|---|---|---|---|"
        );
        for r in &c.results {
            match &r.outcome {
                Ok((m, e)) => {
                    let _ = writeln!(
                        s,
                        "| {} | {:.1} | {:.0} | {} | {:.2e} | {:+.2e}, {:+.2e}, {:+.2e} |",
                        r.setting.label(),
                        m.wall * 1e3,
                        cfg.stop / m.wall,
                        m.trace.steps,
                        e.acceleration_rms,
                        e.harmonics[0],
                        e.harmonics[1],
                        e.harmonics[2]
                    );
                }
                Err(msg) => {
                    let _ = writeln!(s, "| {} | failed: {msg} | | | | |", r.setting.label());
                }
            }
        }
        let v = verdicts(c, o);
        let _ = writeln!(s, "\nAt 1 % (harmonics and housing.ax RMS within 1 %):");
        let describe = |x: &Cheapest| match x {
            Some((st, w)) => format!(
                "{} in {:.1} ms ({:.0} x real time)",
                st.label(),
                w * 1e3,
                cfg.stop / w
            ),
            None => "no setting of the sweep".to_owned(),
        };
        let _ = writeln!(s, "- RK4: {}", describe(&v.at_one_percent.0));
        let _ = writeln!(s, "- dopri5: {}", describe(&v.at_one_percent.1));
        if let (Some((_, a)), Some((_, b))) = v.at_one_percent {
            let _ = writeln!(
                s,
                "- dopri5 takes {:.3} of RK4's time for the same 1 % (target: at most 0.1).",
                b / a
            );
        }
        if let Some(ch) = v.tolerance_change {
            let _ = writeln!(
                s,
                "- Harmonics change by {:.2e} between tolerance 1e-8 and 1e-10 (target: below 1e-3).",
                ch
            );
        }
        let _ = writeln!(s);
    }
    s
}

/// Harmonic error (%) against wall time (ms), log-log: one colour per method, one panel per
/// case side by side, the 1 % line dashed.
fn plot(path: &Path, o: &StudyOutcome) -> Result<(), String> {
    crate::study::plots::register_fonts();
    let root = BitMapBackend::new(path, (1200, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let panels = root.split_evenly((1, o.cases.len().max(1)));
    for (area, c) in panels.iter().zip(&o.cases) {
        let pts = |method: &str, rms: bool| -> Vec<(f64, f64)> {
            c.results
                .iter()
                .filter(|r| r.setting.method() == method)
                .filter_map(|r| r.outcome.as_ref().ok())
                .map(|(m, e)| {
                    let err = if rms {
                        e.acceleration_rms
                    } else {
                        e.harmonic_max()
                    };
                    (m.wall * 1e3, (100.0 * err).clamp(1e-7, 1e3))
                })
                .collect()
        };
        let all: Vec<f64> = c
            .results
            .iter()
            .filter_map(|r| r.outcome.as_ref().ok().map(|(m, _)| m.wall * 1e3))
            .collect();
        let (lo, hi) = all
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &w| (a.min(w), b.max(w)));
        let (lo, hi) = if lo.is_finite() {
            (lo, hi)
        } else {
            (1.0, 10.0)
        };
        let mut chart = ChartBuilder::on(area)
            .caption(
                format!("{}: error against wall time", c.case.name),
                ("sans-serif", 22),
            )
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d((lo / 1.5..hi * 1.5).log_scale(), (1e-7..1e3).log_scale())
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("wall time for 0.5 s simulated (ms)")
            .y_desc("error (%)")
            .y_label_formatter(&|y| format!("{y:.0e}"))
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(|e| e.to_string())?;
        let series = [
            ("rk4", false, RGBColor(214, 39, 40), "RK4, harmonics"),
            ("rk4", true, RGBColor(240, 150, 150), "RK4, housing.ax RMS"),
            ("dopri5", false, RGBColor(31, 119, 180), "dopri5, harmonics"),
            (
                "dopri5",
                true,
                RGBColor(140, 190, 230),
                "dopri5, housing.ax RMS",
            ),
        ];
        for (method, rms, color, label) in series {
            let p = pts(method, rms);
            let style = color.stroke_width(if rms { 1 } else { 3 });
            chart
                .draw_series(LineSeries::new(p.clone(), style))
                .map_err(|e| e.to_string())?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
            chart
                .draw_series(p.iter().map(|&q| Circle::new(q, 4, color.filled())))
                .map_err(|e| e.to_string())?;
        }
        chart
            .draw_series(LineSeries::new(
                vec![(lo / 1.5, 1.0), (hi * 1.5, 1.0)],
                BLACK.mix(0.4).stroke_width(1),
            ))
            .map_err(|e| e.to_string())?
            .label("1 %")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.4)));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .label_font(("sans-serif", 14))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())
}
