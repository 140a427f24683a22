//! The study's figures (PNG, plotters' bitmap backend), in the style of the paper's Figs. 7-15:
//! housing X displacement and velocity waveforms of the paper-length runs (one panel per
//! clearance: baseline, small and large defect), acceleration amplitude spectra to 600 Hz with
//! the fault frequencies marked, bar charts of the first three fault harmonics against
//! clearance, and envelope spectra.
//!
//! The text is drawn with DejaVu Sans, embedded in the binary by the `dejavu` crate (the crate is
//! MIT/Apache-2.0; the font is under the Bitstream Vera / DejaVu licence, which allows embedding
//! and redistribution), so no system font is needed.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::analysis::CaseAnalysis;
use super::grid::{DefectCase, DefectSite, Group};
use super::{StudyError, StudyOutcome};
use crate::analysis::Spectrum;

/// The font family every text uses.
const FONT: &str = "sans-serif";

static REGISTER: Once = Once::new();

/// Registers the embedded DejaVu Sans as "sans-serif" (once per process).
pub fn register_fonts() {
    REGISTER.call_once(|| {
        // The embedded file is a valid TrueType font; failure would be a packaging bug.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold());
    });
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// A labelled, coloured series that owns its points.
type Owned = (String, RGBColor, Vec<(f64, f64)>);

trait Msg<T> {
    fn msg(self) -> Result<T, String>;
}

impl<T, E: std::fmt::Display> Msg<T> for Result<T, E> {
    fn msg(self) -> Result<T, String> {
        self.map_err(|e| e.to_string())
    }
}

const BASELINE_COLOR: RGBColor = RGBColor(90, 90, 90);
const SMALL_COLOR: RGBColor = RGBColor(31, 119, 180);
const LARGE_COLOR: RGBColor = RGBColor(214, 39, 40);
const FAULT_COLOR: RGBColor = RGBColor(200, 0, 0);
const SIDEBAND_COLOR: RGBColor = RGBColor(0, 140, 60);
const SHAFT_COLOR: RGBColor = RGBColor(150, 100, 0);

/// A curve of a panel.
struct Curve<'a> {
    label: String,
    color: RGBColor,
    points: &'a [(f64, f64)],
}

/// A family of vertical marker lines.
struct Markers {
    label: String,
    color: RGBColor,
    at: Vec<f64>,
}

/// One panel with curves and vertical markers.
#[allow(clippy::too_many_arguments)]
fn line_panel(
    area: &Area,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    x_range: (f64, f64),
    curves: &[Curve],
    markers: &[Markers],
    legend: bool,
) -> Result<(), String> {
    let (mut y_lo, mut y_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for c in curves {
        for &(x, y) in c.points {
            if x >= x_range.0 && x <= x_range.1 && y.is_finite() {
                y_lo = y_lo.min(y);
                y_hi = y_hi.max(y);
            }
        }
    }
    if !y_lo.is_finite() {
        (y_lo, y_hi) = (0.0, 1.0);
    }
    if !markers.is_empty() {
        y_lo = y_lo.min(0.0);
    }
    let pad = ((y_hi - y_lo) * 0.08).max(1e-12 * y_hi.abs().max(1.0));
    // Room above the curves for the legend box.
    let top = if legend { 3.5 * pad } else { pad };
    let (y_lo, y_hi) = (if y_lo == 0.0 { 0.0 } else { y_lo - pad }, y_hi + top);
    let span = x_range.1 - x_range.0;
    let x_fmt = move |x: &f64| {
        if span >= 50.0 {
            format!("{x:.0}")
        } else {
            format!("{x:.2}")
        }
    };
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 17))
        .margin(8)
        .margin_right(24)
        .x_label_area_size(42)
        .y_label_area_size(72)
        .build_cartesian_2d(x_range.0..x_range.1, y_lo..y_hi)
        .msg()?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&x_fmt)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .x_labels(7)
        .y_labels(6)
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .msg()?;
    for m in markers {
        let color = m.color;
        let mut first = true;
        for &f in &m.at {
            if f < x_range.0 || f > x_range.1 {
                continue;
            }
            let series = chart
                .draw_series(DashedLineSeries::new(
                    vec![(f, y_lo), (f, y_hi)],
                    6,
                    4,
                    color.mix(0.7).stroke_width(1),
                ))
                .msg()?;
            if first && legend {
                series.label(m.label.clone()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                });
            }
            first = false;
        }
    }
    for c in curves {
        let color = c.color;
        let series = chart
            .draw_series(LineSeries::new(
                c.points
                    .iter()
                    .copied()
                    .filter(|(x, _)| *x >= x_range.0 && *x <= x_range.1),
                color.stroke_width(1),
            ))
            .msg()?;
        if legend {
            series.label(c.label.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(3))
            });
        }
    }
    if legend {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .label_font((FONT, 13))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .msg()?;
    }
    Ok(())
}

/// A figure: a title strip and a grid of panels.
fn figure(
    path: &Path,
    size: (u32, u32),
    title: &str,
    grid: (usize, usize),
    mut draw: impl FnMut(usize, &Area) -> Result<(), String>,
) -> Result<PathBuf, StudyError> {
    register_fonts();
    let fail = |message: String| StudyError::Plot {
        path: path.to_path_buf(),
        message,
    };
    let tmp = path.with_extension("tmp.png");
    {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        root.fill(&WHITE).msg().map_err(fail)?;
        let root = root
            .titled(title, (FONT, 22).into_font().style(FontStyle::Bold))
            .msg()
            .map_err(fail)?;
        for (i, area) in root.split_evenly(grid).iter().enumerate() {
            draw(i, area).map_err(fail)?;
        }
        root.present().msg().map_err(fail)?;
    }
    std::fs::rename(&tmp, path).map_err(|source| StudyError::Io {
        action: "renaming into",
        path: path.to_path_buf(),
        source,
    })?;
    Ok(path.to_path_buf())
}

/// The analyses of the paper's grid for one defect case (and the baseline), by clearance.
struct Table<'a> {
    clearances: Vec<f64>,
    widths: Vec<f64>,
    baseline: Vec<Option<&'a CaseAnalysis>>,
    /// `[clearance][width]`
    defect: Vec<Vec<Option<&'a CaseAnalysis>>>,
}

fn table<'a>(o: &'a StudyOutcome, group: &Group, d: &DefectCase) -> Table<'a> {
    let clearances = o.config.clearances.clone();
    let widths = o.config.widths.clone();
    let find = |pd: f64, defect: &DefectCase, w: Option<f64>| {
        o.cases.iter().find(|c| {
            &c.case.group == group
                && c.case.clearance == pd
                && c.case.defect == *defect
                && c.case.width == w
        })
    };
    Table {
        baseline: clearances
            .iter()
            .map(|&pd| find(pd, &DefectCase::BASELINE, None))
            .collect(),
        defect: clearances
            .iter()
            .map(|&pd| widths.iter().map(|&w| find(pd, d, Some(w))).collect())
            .collect(),
        clearances,
        widths,
    }
}

fn width_color(i: usize, n: usize) -> RGBColor {
    if n <= 1 || i + 1 == n {
        LARGE_COLOR
    } else if i == 0 {
        SMALL_COLOR
    } else {
        RGBColor(255, 127, 14)
    }
}

/// A paler shade of a colour (halfway to white).
fn lighter(c: RGBColor) -> RGBColor {
    let mix = |x: u8| ((u16::from(x) + 255) / 2) as u8;
    RGBColor(mix(c.0), mix(c.1), mix(c.2))
}

fn width_name(w: f64) -> String {
    format!(
        "{} mm defect",
        super::grid::trim_float(super::grid::round_to(w * 1e3, 6))
    )
}

/// Fig. 7/8/12/13 style: one panel per clearance, baseline + each width.
fn waveform_figure(
    o: &StudyOutcome,
    dir: &Path,
    d: &DefectCase,
    velocity: bool,
    file: &str,
    title: &str,
) -> Result<Option<PathBuf>, StudyError> {
    let t = table(o, &Group::Paper, d);
    let has_any = t
        .defect
        .iter()
        .flatten()
        .chain(t.baseline.iter())
        .any(|c| c.is_some_and(|c| c.waveform.is_some()));
    if !has_any {
        return Ok(None);
    }
    let points = |c: Option<&CaseAnalysis>| -> Vec<(f64, f64)> {
        c.and_then(|c| c.waveform.as_ref())
            .map(|w| {
                let y = if velocity { &w.vx } else { &w.x };
                let scale = if velocity { 1e3 } else { 1e6 };
                w.t.iter().zip(y).map(|(&t, &y)| (t, y * scale)).collect()
            })
            .unwrap_or_default()
    };
    let n = t.clearances.len();
    let grid = if n == 4 { (2, 2) } else { (n, 1) };
    let stop = o.config.waveform.map_or(0.36, |w| w.stop_time);
    let path = dir.join(file);
    figure(&path, (1400, 900), title, grid, |i, area| {
        let base = points(t.baseline[i]);
        let defects: Vec<Vec<(f64, f64)>> = t.defect[i].iter().map(|c| points(*c)).collect();
        let mut curves = Vec::new();
        // Largest first so the smaller signals stay visible on top.
        for (j, pts) in defects.iter().enumerate().rev() {
            if !pts.is_empty() {
                curves.push(Curve {
                    label: width_name(t.widths[j]),
                    color: width_color(j, t.widths.len()),
                    points: pts,
                });
            }
        }
        if !base.is_empty() {
            curves.push(Curve {
                label: "baseline".into(),
                color: BASELINE_COLOR,
                points: &base,
            });
        }
        line_panel(
            area,
            &format!("clearance Pd = {} µm", fmt_um(t.clearances[i])),
            "time (s)",
            if velocity {
                "housing X velocity (mm/s)"
            } else {
                "housing X displacement (µm)"
            },
            (0.0, stop),
            &curves,
            &[],
            i == 0,
        )
    })
    .map(Some)
}

fn fmt_um(pd: f64) -> String {
    super::grid::trim_float(super::grid::round_to(pd * 1e6, 6))
}

fn spectrum_points(s: &Spectrum, f_max: f64) -> Vec<(f64, f64)> {
    s.amplitude
        .iter()
        .enumerate()
        .map(|(k, a)| (s.frequency(k), *a))
        .take_while(|(f, _)| *f <= f_max)
        .collect()
}

fn fault_markers(c: &CaseAnalysis, f_max: f64, envelope: bool) -> Vec<Markers> {
    let f = c.frequencies;
    let harmonics = |f0: f64| -> Vec<f64> {
        (1..)
            .map(|h| h as f64 * f0)
            .take_while(|x| *x <= f_max)
            .collect()
    };
    match c.case.defect.site {
        DefectSite::None => vec![Markers {
            label: format!("Nb·FTF = {:.2} Hz and harmonics", f.loading),
            color: FAULT_COLOR,
            at: harmonics(f.loading),
        }],
        DefectSite::Outer => vec![Markers {
            label: format!("BPFO = {:.2} Hz and harmonics", f.bpfo),
            color: FAULT_COLOR,
            at: harmonics(f.bpfo),
        }],
        DefectSite::Inner => {
            let mut m = vec![Markers {
                label: format!("BPFI = {:.2} Hz and harmonics", f.bpfi),
                color: FAULT_COLOR,
                at: harmonics(f.bpfi),
            }];
            m.push(Markers {
                label: format!("k·BPFI ± f_s (f_s = {:.1} Hz)", f.fs),
                color: SIDEBAND_COLOR,
                at: harmonics(f.bpfi)
                    .iter()
                    .flat_map(|&x| [x - f.fs, x + f.fs])
                    .collect(),
            });
            if envelope {
                m.push(Markers {
                    label: "f_s".into(),
                    color: SHAFT_COLOR,
                    at: vec![f.fs],
                });
            }
            m
        }
    }
}

/// Fig. 9/14 style: rows of clearances, columns baseline / widths; amplitude spectra to 600 Hz.
fn spectrum_figure(
    o: &StudyOutcome,
    dir: &Path,
    d: &DefectCase,
    with_baseline: bool,
    envelope: bool,
    file: &str,
    title: &str,
) -> Result<Option<PathBuf>, StudyError> {
    let t = table(o, &Group::Paper, d);
    let mut columns: Vec<(String, RGBColor, Vec<Option<&CaseAnalysis>>)> = Vec::new();
    if with_baseline && t.baseline.iter().any(Option::is_some) {
        columns.push(("baseline".into(), BASELINE_COLOR, t.baseline.clone()));
    }
    for (j, &w) in t.widths.iter().enumerate() {
        columns.push((
            width_name(w),
            width_color(j, t.widths.len()),
            t.defect.iter().map(|row| row[j]).collect(),
        ));
    }
    if columns.iter().all(|c| c.2.iter().all(Option::is_none)) {
        return Ok(None);
    }
    let rows = t.clearances.len();
    let cols = columns.len();
    let f_max = 600.0;
    let path = dir.join(file);
    let height = (260 * rows as u32 + 60).max(600);
    figure(
        &path,
        (560 * cols as u32, height),
        title,
        (rows, cols),
        |i, area| {
            let (r, c) = (i / cols, i % cols);
            let Some(case) = columns[c].2[r] else {
                return Ok(());
            };
            let s = if envelope {
                &case.envelope_spectrum
            } else {
                &case.spectrum
            };
            let pts = spectrum_points(s, f_max);
            let curves = [Curve {
                label: columns[c].0.clone(),
                color: columns[c].1,
                points: &pts,
            }];
            let markers = fault_markers(case, f_max, envelope);
            line_panel(
                area,
                &format!("{}, Pd = {} µm", columns[c].0, fmt_um(case.case.clearance)),
                "frequency (Hz)",
                if envelope {
                    "envelope amplitude (m/s²)"
                } else {
                    "acceleration amplitude (m/s²)"
                },
                (0.0, f_max),
                &curves,
                &markers,
                r == 0,
            )
        },
    )
    .map(Some)
}

/// A grouped bar chart: categories on x, one bar per series in each.
fn bar_panel(
    area: &Area,
    title: &str,
    y_desc: &str,
    categories: &[String],
    series: &[(String, RGBColor, Vec<f64>)],
) -> Result<(), String> {
    let y_max = series
        .iter()
        .flat_map(|s| s.2.iter().copied())
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
        .max(1e-12)
        * 1.15;
    let n = categories.len();
    let cats = categories.to_vec();
    let formatter = move |x: &f64| -> String {
        let i = x.round();
        if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < cats.len() {
            cats[i as usize].clone()
        } else {
            String::new()
        }
    };
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 17))
        .margin(8)
        .margin_right(24)
        .x_label_area_size(46)
        .y_label_area_size(72)
        .build_cartesian_2d(-0.5..(n as f64 - 0.5), 0.0..y_max)
        .msg()?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(n + 1)
        .x_label_formatter(&formatter)
        .x_desc("diametral clearance Pd")
        .y_desc(y_desc)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .msg()?;
    let m = series.len().max(1) as f64;
    let bar = 0.8 / m;
    for (j, (label, color, values)) in series.iter().enumerate() {
        let color = *color;
        let x0 = -0.4 + j as f64 * bar;
        chart
            .draw_series(
                values
                    .iter()
                    .enumerate()
                    .filter(|(_, v)| v.is_finite())
                    .map(|(i, &v)| {
                        let x = i as f64 + x0;
                        Rectangle::new([(x + 0.02 * bar, 0.0), (x + 0.98 * bar, v)], color.filled())
                    }),
            )
            .msg()?
            .label(label.clone())
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], color.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .label_font((FONT, 13))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .msg()?;
    Ok(())
}

/// Fig. 10/11/15 style: one panel per harmonic order, bars per clearance for baseline and each
/// width.
fn harmonics_figure(
    o: &StudyOutcome,
    dir: &Path,
    group: &Group,
    d: &DefectCase,
    with_baseline: bool,
    file: &str,
    title: &str,
) -> Result<Option<PathBuf>, StudyError> {
    let t = table(o, group, d);
    if t.defect.iter().flatten().all(Option::is_none) {
        return Ok(None);
    }
    let fault = if d.site == DefectSite::Inner {
        "BPFI"
    } else {
        "BPFO"
    };
    let categories: Vec<String> = t
        .clearances
        .iter()
        .map(|&pd| format!("{} µm", fmt_um(pd)))
        .collect();
    let path = dir.join(file);
    figure(&path, (1500, 560), title, (1, 3), |h, area| {
        let amp = |c: Option<&CaseAnalysis>, loading: bool| {
            c.map_or(f64::NAN, |c| {
                if loading {
                    c.loading[h].amplitude
                } else {
                    c.harmonics[h].amplitude
                }
            })
        };
        let mut series = Vec::new();
        // The baseline's line at the same frequency: Nb x FTF is BPFO, so only for the outer race.
        if with_baseline && d.site != DefectSite::Inner && t.baseline.iter().any(Option::is_some) {
            series.push((
                "baseline (Nb·FTF line)".to_owned(),
                BASELINE_COLOR,
                t.baseline.iter().map(|c| amp(*c, true)).collect(),
            ));
        }
        let reference = (group != &Group::Paper).then(|| table(o, &Group::Paper, d));
        for (j, &w) in t.widths.iter().enumerate() {
            let values: Vec<f64> = t.defect.iter().map(|row| amp(row[j], false)).collect();
            // Widths this group does not run (a variant's subset) are left out.
            if values.iter().all(|v| v.is_nan()) {
                continue;
            }
            let color = width_color(j, t.widths.len());
            // A variant's bars next to the same case with the FMU's defaults (lighter).
            if let Some(r) = &reference {
                let defaults: Vec<f64> = r.defect.iter().map(|row| amp(row[j], false)).collect();
                if defaults.iter().any(|v| !v.is_nan()) {
                    series.push((
                        format!("{} (defaults)", width_name(w)),
                        lighter(color),
                        defaults,
                    ));
                }
            }
            let label = if reference.is_some() {
                format!("{} (variant)", width_name(w))
            } else {
                width_name(w)
            };
            series.push((label, color, values));
        }
        bar_panel(
            area,
            &format!("{} × {fault}", h + 1),
            "acceleration amplitude (m/s²)",
            &categories,
            &series,
        )
    })
    .map(Some)
}

/// The sampling check: the four ways of forming the acceleration spectrum, log scale.
fn sampling_figure(o: &StudyOutcome, dir: &Path) -> Result<Option<PathBuf>, StudyError> {
    let Some(check) = &o.sampling else {
        return Ok(None);
    };
    if check.spectra.is_empty() {
        return Ok(None);
    }
    let path = dir.join("sampling_check.png");
    let colors = [
        RGBColor(255, 127, 14),
        SMALL_COLOR,
        RGBColor(148, 103, 189),
        RGBColor(44, 160, 44),
    ];
    let f_max = 2000.0;
    let curves: Vec<Owned> = check
        .spectra
        .iter()
        .enumerate()
        .map(|(i, (label, s))| {
            (
                label.clone(),
                colors[i % colors.len()],
                spectrum_points(s, f_max)
                    .into_iter()
                    .filter(|(f, a)| *f > 0.0 && *a > 0.0)
                    .collect(),
            )
        })
        .collect();
    let fault = o
        .case(&check.case_id)
        .map_or(89.79, |c| c.frequencies.fault);
    figure(
        &path,
        (1400, 800),
        &format!(
            "How the acceleration spectrum is formed ({}): point-sampled housing.ax aliases",
            check.case_id
        ),
        (1, 1),
        |_, area| {
            let mut chart = ChartBuilder::on(area)
                .margin(10)
                .x_label_area_size(45)
                .y_label_area_size(80)
                .build_cartesian_2d(0.0..f_max, (1e-4..100.0).log_scale())
                .msg()?;
            chart
                .configure_mesh()
                .x_desc("frequency (Hz)")
                .y_desc("acceleration amplitude (m/s², log scale)")
                .x_label_formatter(&|x| format!("{x:.0}"))
                .label_style((FONT, 14))
                .axis_desc_style((FONT, 16))
                .y_label_formatter(&|v| format!("{v:.0e}"))
                .light_line_style(RGBColor(235, 235, 235))
                .draw()
                .msg()?;
            for (label, color, pts) in &curves {
                let color = *color;
                chart
                    .draw_series(LineSeries::new(
                        pts.iter().map(|&(f, a)| (f, a.max(1e-4))),
                        color.stroke_width(1),
                    ))
                    .msg()?
                    .label(label.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(3))
                    });
            }
            for h in 1..=(f_max / fault) as usize {
                let f = h as f64 * fault;
                chart
                    .draw_series(DashedLineSeries::new(
                        vec![(f, 1e-4), (f, 100.0)],
                        6,
                        4,
                        FAULT_COLOR.mix(0.4).stroke_width(1),
                    ))
                    .msg()?;
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.9))
                .border_style(BLACK.mix(0.4))
                .label_font((FONT, 14))
                .position(SeriesLabelPosition::LowerRight)
                .draw()
                .msg()?;
            Ok(())
        },
    )
    .map(Some)
}

/// Draws every figure into `dir`; returns the files written.
pub fn draw_all(o: &StudyOutcome, dir: &Path) -> Result<Vec<PathBuf>, StudyError> {
    let mut files = Vec::new();
    let outer0 = DefectCase::outer(0.0);
    let outer320 = DefectCase::outer(320.0);
    let inner = DefectCase::inner();
    let has = |d: &DefectCase| {
        o.cases
            .iter()
            .any(|c| c.case.group == Group::Paper && c.case.defect == *d)
    };
    let push = |files: &mut Vec<PathBuf>, r: Option<PathBuf>| files.extend(r);
    let paper = Group::Paper;
    for d in o
        .config
        .defects
        .iter()
        .filter(|d| has(d))
        .copied()
        .collect::<Vec<_>>()
    {
        let (fig_x, fig_v, fig_s, fig_h) = if d == outer0 {
            ("fig07", "fig08", "fig09", "fig10")
        } else if d == outer320 {
            ("fig07b", "fig08b", "fig09b", "fig11")
        } else if d == inner {
            ("fig12", "fig13", "fig14", "fig15")
        } else {
            ("figx", "figx", "figx", "figx")
        };
        let key = d.key();
        let label = d.label();
        push(
            &mut files,
            waveform_figure(
                o,
                dir,
                &d,
                false,
                &format!("{fig_x}_{key}_displacement.png"),
                &format!(
                    "Housing X displacement, defect on the {label}, first {} s from the zero state",
                    o.config.waveform.map_or(0.36, |w| w.stop_time)
                ),
            )?,
        );
        push(
            &mut files,
            waveform_figure(
                o,
                dir,
                &d,
                true,
                &format!("{fig_v}_{key}_velocity.png"),
                &format!(
                    "Housing X velocity, defect on the {label}, first {} s from the zero state",
                    o.config.waveform.map_or(0.36, |w| w.stop_time)
                ),
            )?,
        );
        push(
            &mut files,
            spectrum_figure(
                o,
                dir,
                &d,
                true,
                false,
                &format!("{fig_s}_{key}_spectra.png"),
                &format!(
                    "Housing X acceleration spectra (2π f |V(f)|, {} s settled), defect on the {label}",
                    fmt_secs(o.config.stop_time - o.config.settle)
                ),
            )?,
        );
        push(
            &mut files,
            harmonics_figure(
                o,
                dir,
                &paper,
                &d,
                d.site != DefectSite::Inner,
                &format!("{fig_h}_{key}_harmonics.png"),
                &format!(
                    "Housing X acceleration at the first three fault harmonics vs clearance, \
                     defect on the {label}"
                ),
            )?,
        );
        push(
            &mut files,
            spectrum_figure(
                o,
                dir,
                &d,
                false,
                true,
                &format!("envelope_{key}_spectra.png"),
                &format!(
                    "Envelope spectra of the housing X acceleration band-passed to {}-{} Hz, \
                     defect on the {label}",
                    o.config.envelope_band.0, o.config.envelope_band.1
                ),
            )?,
        );
    }
    for v in &o.config.variants {
        let group = Group::Variant(v.name.clone());
        for d in &v.defects {
            push(
                &mut files,
                harmonics_figure(
                    o,
                    dir,
                    &group,
                    d,
                    false,
                    &format!("variant_{}_{}_harmonics.png", v.name, d.key()),
                    &format!(
                        "Variant \"{}\": {}, defect on the {}",
                        v.name,
                        v.set
                            .iter()
                            .map(|(k, x)| format!("{k} = {x}"))
                            .next()
                            .unwrap_or_else(|| "defect angle".to_owned()),
                        d.label()
                    ),
                )?,
            );
        }
    }
    push(&mut files, sampling_figure(o, dir)?);
    Ok(files)
}

fn fmt_secs(s: f64) -> String {
    super::grid::trim_float(super::grid::round_to(s, 6))
}
