//! The paper's claims, each checked against the measured numbers with a stated rule, and the
//! sensitivity variants that show what a claim depends on where it does not hold with the
//! defaults.
//!
//! Rules: a trend "with clearance" is checked as strict monotonicity over the study's clearances
//! of each first-three-harmonic series (one series per width and harmonic order); a claim holds
//! when every series (or comparison, or line) passes, holds partly when some do, and does not
//! hold when none do. A line is present when it stands [`super::analysis::PRESENCE_RATIO`] times (20 dB) above the
//! median of the spectrum within +-20 Hz with its peak within one bin of the expected frequency.

use serde::Serialize;

use super::analysis::{CaseAnalysis, Line};
use super::grid::{round_to, trim_float, DefectCase, DefectSite, Group, Variant};
use super::statics::{self, StaticLoads};
use super::StudyConfig;

/// A sideband counts as found when it peaks within one bin of BPFI +- f_s at this many times
/// (12 dB) the local floor: a visible peak at the right frequency, weaker than the 20 dB asked of
/// the harmonic lines themselves (which the report also lists).
pub const SIDEBAND_RATIO: f64 = 4.0;

/// The verdict on one claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Holds,
    /// Some of the series or comparisons the claim covers pass, some do not.
    HoldsPartly,
    DoesNotHold,
    /// The study's grid does not contain the cases the claim is about.
    NotChecked,
}

impl Verdict {
    pub fn text(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::HoldsPartly => "holds partly",
            Verdict::DoesNotHold => "does not hold",
            Verdict::NotChecked => "not checked",
        }
    }

    /// From a count of passing checks.
    fn from_count(ok: usize, total: usize) -> Verdict {
        if total == 0 {
            Verdict::NotChecked
        } else if ok == total {
            Verdict::Holds
        } else if ok == 0 {
            Verdict::DoesNotHold
        } else {
            Verdict::HoldsPartly
        }
    }
}

/// One claim of the paper and what the study found.
#[derive(Debug, Clone, Serialize)]
pub struct Claim {
    /// Short id, e.g. `outer0-grows`.
    pub id: String,
    /// The paper's statement (and figure).
    pub claim: String,
    pub verdict: Verdict,
    /// One or two sentences with the numbers.
    pub summary: String,
    /// Markdown lines (tables, lists) with the numbers behind the verdict.
    pub evidence: Vec<String>,
    /// What the sensitivity variants show (empty when the claim holds or none applies).
    pub depends_on: Vec<String>,
}

/// The variants run with the paper's grid. None changes a default of the FMU: each runs some
/// cases again with one parameter changed, to show what a claim that fails with the defaults
/// depends on.
pub fn paper_variants() -> Vec<Variant> {
    vec![
        Variant {
            name: "angle".into(),
            description: "outer defect nearer the start of the load zone (300 and 310 degrees \
                          instead of 320)"
                .into(),
            defects: vec![DefectCase::outer(300.0), DefectCase::outer(310.0)],
            widths: None,
            baseline: false,
            set: Vec::new(),
        },
        Variant {
            name: "housingk".into(),
            description: "housing (pedestal) stiffness 10 x the default (1.51e8 N/m)".into(),
            defects: vec![
                DefectCase::outer(0.0),
                DefectCase::outer(320.0),
                DefectCase::inner(),
            ],
            widths: None,
            baseline: false,
            set: vec![("housing.k".into(), "1.51e8".into())],
        },
        Variant {
            name: "shaftk".into(),
            description: "shaft supported to ground by Sawalhi & Randall's stiffness \
                          (7.42e7 N/m) instead of 0; the support alone carries the 1000 N at \
                          13.5 um, so once Pd/2 exceeds that the balls lose contact and the \
                          housing is silent (amplitudes 0)"
                .into(),
            defects: vec![
                DefectCase::outer(0.0),
                DefectCase::outer(320.0),
                DefectCase::inner(),
            ],
            widths: None,
            baseline: true,
            set: vec![("shaft.k".into(), "7.42e7".into())],
        },
        Variant {
            name: "depth".into(),
            description: "the 2.0 mm defect with the 0.6 mm defect's depth (9.49 um, shallower \
                          than the static contact deflection) instead of eq. (19)'s 105 um"
                .into(),
            defects: vec![DefectCase::outer(0.0), DefectCase::inner()],
            widths: Some(vec![2.0e-3]),
            baseline: false,
            set: vec![("defect.depth".into(), "9.49e-6".into())],
        },
    ]
}

/// Strict monotonic trend of a series.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Trend {
    Up,
    Down,
    Mixed,
}

fn trend(values: &[f64]) -> Trend {
    if values.len() < 2 {
        return Trend::Mixed;
    }
    if values.windows(2).all(|w| w[1] > w[0]) {
        Trend::Up
    } else if values.windows(2).all(|w| w[1] < w[0]) {
        Trend::Down
    } else {
        Trend::Mixed
    }
}

/// The verb for "n series ...".
fn trend_verb(t: Trend) -> &'static str {
    match t {
        Trend::Up => "grow",
        Trend::Down => "shrink",
        Trend::Mixed => "are not monotonic",
    }
}

fn trend_text(t: Trend) -> &'static str {
    match t {
        Trend::Up => "grows",
        Trend::Down => "shrinks",
        Trend::Mixed => "not monotonic",
    }
}

/// A number with 4 significant digits.
pub fn sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let mag = v.abs().log10().floor() as i32;
    if (-3..5).contains(&mag) {
        let decimals = (3 - mag).max(0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.3e}")
    }
}

fn um(pd: f64) -> String {
    trim_float(round_to(pd * 1e6, 6))
}

fn mm(w: f64) -> String {
    trim_float(round_to(w * 1e3, 6))
}

/// Cases of a group for one defect and width, sorted by clearance.
fn series<'a>(
    cases: &'a [CaseAnalysis],
    group: &Group,
    defect: &DefectCase,
    width: Option<f64>,
) -> Vec<&'a CaseAnalysis> {
    let mut v: Vec<&CaseAnalysis> = cases
        .iter()
        .filter(|c| &c.case.group == group && c.case.defect == *defect && c.case.width == width)
        .collect();
    v.sort_by(|a, b| a.case.clearance.total_cmp(&b.case.clearance));
    v
}

/// The widths present for a group and defect, sorted.
fn widths_of(cases: &[CaseAnalysis], group: &Group, defect: &DefectCase) -> Vec<f64> {
    let mut w: Vec<f64> = cases
        .iter()
        .filter(|c| &c.case.group == group && c.case.defect == *defect)
        .filter_map(|c| c.case.width)
        .collect();
    w.sort_by(f64::total_cmp);
    w.dedup();
    w
}

/// Checks the harmonic series of one defect (every width, harmonics 1..3) for a trend; returns
/// (passing, total, evidence lines).
fn harmonic_trends(
    cases: &[CaseAnalysis],
    group: &Group,
    defect: &DefectCase,
    want: Trend,
) -> (usize, usize, Vec<String>) {
    let mut ok = 0;
    let mut total = 0;
    let mut lines = Vec::new();
    for w in widths_of(cases, group, defect) {
        let s = series(cases, group, defect, Some(w));
        if s.len() < 2 {
            continue;
        }
        for h in 0..3 {
            let values: Vec<f64> = s.iter().map(|c| c.harmonics[h].amplitude).collect();
            let t = trend(&values);
            total += 1;
            if t == want {
                ok += 1;
            }
            lines.push(format!(
                "| {} mm | {} x {} | {} | {} | {:+.0} % |",
                mm(w),
                h + 1,
                fault_name(defect),
                values
                    .iter()
                    .map(|v| sig(*v))
                    .collect::<Vec<_>>()
                    .join(" → "),
                trend_text(t),
                100.0 * (values[values.len() - 1] / values[0] - 1.0),
            ));
        }
    }
    (ok, total, lines)
}

/// Supplementary rows: the envelope's line at the fault frequency against clearance (not counted
/// in the verdict, which is about the acceleration harmonics the paper plots).
fn envelope_rows(cases: &[CaseAnalysis], group: &Group, defect: &DefectCase) -> Vec<String> {
    let mut lines = Vec::new();
    for w in widths_of(cases, group, defect) {
        let s = series(cases, group, defect, Some(w));
        if s.len() < 2 {
            continue;
        }
        let values: Vec<f64> = s.iter().map(|c| c.envelope[0].amplitude).collect();
        lines.push(format!(
            "| {} mm | envelope 1 x {} (not counted) | {} | {} | {:+.0} % |",
            mm(w),
            fault_name(defect),
            values
                .iter()
                .map(|v| sig(*v))
                .collect::<Vec<_>>()
                .join(" → "),
            trend_text(trend(&values)),
            100.0 * (values[values.len() - 1] / values[0] - 1.0),
        ));
    }
    lines
}

/// The quasi-static load distribution as a table, with the loads at `angles`.
fn statics_table(statics: &[StaticLoads], angles: &[f64]) -> String {
    let mut head = "| Pd (µm) | δ_r (µm) | load zone ± (°) | balls loaded |".to_owned();
    let mut rule = "|---|---|---|---|".to_owned();
    for a in angles {
        head.push_str(&format!(" Q at {a}° (N) |"));
        rule.push_str("---|");
    }
    let mut out = vec![head, rule];
    for s in statics {
        let mut row = format!(
            "| {} | {} | {:.1} | {} |",
            um(s.clearance),
            sig(s.delta_r * 1e6),
            s.zone_half_angle_deg,
            s.loaded_balls
        );
        for a in angles {
            let q = s
                .loads_at
                .iter()
                .find(|(x, _)| x == a)
                .map_or(f64::NAN, |(_, q)| *q);
            row.push_str(&format!(" {} |", sig(q)));
        }
        out.push(row);
    }
    out.join("\n")
}

fn trend_table_header(clearances: &[f64]) -> Vec<String> {
    vec![
        format!(
            "| width | line | amplitude (m/s²) at Pd = {} µm | trend | {} → {} µm |",
            clearances
                .iter()
                .map(|c| um(*c))
                .collect::<Vec<_>>()
                .join(", "),
            clearances.first().map_or(String::new(), |c| um(*c)),
            clearances.last().map_or(String::new(), |c| um(*c)),
        ),
        "|---|---|---|---|---|".into(),
    ]
}

fn fault_name(d: &DefectCase) -> &'static str {
    if d.site == DefectSite::Inner {
        "BPFI"
    } else {
        "BPFO"
    }
}

/// What each variant that repeats `defect` shows for the trend `want`.
fn variant_findings(
    config: &StudyConfig,
    cases: &[CaseAnalysis],
    defects: &[DefectCase],
    want: Trend,
) -> Vec<String> {
    let mut out = Vec::new();
    for v in &config.variants {
        let group = Group::Variant(v.name.clone());
        for d in defects.iter().filter(|d| v.defects.contains(d)) {
            let (ok, total, lines) = harmonic_trends(cases, &group, d, want);
            if total == 0 {
                continue;
            }
            let settings = if v.set.is_empty() {
                "FMU defaults".to_owned()
            } else {
                v.set
                    .iter()
                    .map(|(k, x)| format!("`{k}` = {x}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let mut text = format!(
                "Variant **{}** ({}; {}), defect on the {}: {ok} of {total} harmonic series {}.",
                v.name,
                v.description,
                settings,
                d.label(),
                trend_verb(want)
            );
            text.push('\n');
            text.push('\n');
            text.push_str(&trend_table_header(&config.clearances).join("\n"));
            text.push('\n');
            text.push_str(&lines.join("\n"));
            out.push(text);
        }
    }
    out
}

fn line_cell(l: &Line) -> String {
    format!(
        "{} m/s² at {} Hz ({:.0} dB)",
        sig(l.amplitude),
        format_args!("{:.2}", l.peak_hz_interpolated),
        l.snr_db()
    )
}

/// Checks every claim.
pub fn evaluate(
    config: &StudyConfig,
    cases: &[CaseAnalysis],
    statics: &[StaticLoads],
) -> Vec<Claim> {
    let paper = Group::Paper;
    let outer0 = DefectCase::outer(0.0);
    let outer320 = DefectCase::outer(320.0);
    let inner = DefectCase::inner();
    let mut claims = Vec::new();
    let baseline = series(cases, &paper, &DefectCase::BASELINE, None);
    let outer_cases: Vec<&CaseAnalysis> = cases
        .iter()
        .filter(|c| c.case.group == paper && c.case.defect.site == DefectSite::Outer)
        .collect();
    let inner_cases: Vec<&CaseAnalysis> = cases
        .iter()
        .filter(|c| c.case.group == paper && c.case.defect == inner)
        .collect();

    // 1. The varying-compliance line of the baseline.
    {
        let ok = baseline.iter().filter(|c| c.loading[0].present).count();
        let mut evidence = vec![
            "| Pd (µm) | Nb x FTF expected (Hz) | line | 2 x | 3 x |".to_owned(),
            "|---|---|---|---|---|".to_owned(),
        ];
        for c in &baseline {
            evidence.push(format!(
                "| {} | {:.3} | {} | {} | {} |",
                um(c.case.clearance),
                c.frequencies.loading,
                line_cell(&c.loading[0]),
                line_cell(&c.loading[1]),
                line_cell(&c.loading[2]),
            ));
        }
        claims.push(Claim {
            id: "baseline-line".into(),
            claim: "The baseline (no defect) shows the loading (varying-compliance) frequency, \
                    the cage frequency times the number of balls (Fig. 9)."
                .into(),
            verdict: Verdict::from_count(ok, baseline.len()),
            summary: format!(
                "The line at Nb x FTF = {} Hz is present in {ok} of {} baseline runs. Nb x FTF is \
                 BPFO by definition, so the baseline's line sits exactly where the outer defect's \
                 line does.",
                baseline
                    .first()
                    .map_or("?".into(), |c| format!("{:.3}", c.frequencies.loading)),
                baseline.len()
            ),
            evidence,
            depends_on: Vec::new(),
        });
    }

    // 2. Baseline vibration grows with clearance.
    {
        let metrics: Vec<(&str, Vec<f64>)> = vec![
            (
                "settled displacement peak-to-peak (µm)",
                baseline.iter().map(|c| c.settled.x_pp * 1e6).collect(),
            ),
            (
                "settled velocity RMS (mm/s)",
                baseline.iter().map(|c| c.settled.v_rms * 1e3).collect(),
            ),
            (
                "Nb x FTF line (m/s²)",
                baseline.iter().map(|c| c.loading[0].amplitude).collect(),
            ),
            (
                "paper window 0-0.36 s displacement peak-to-peak (µm)",
                baseline
                    .iter()
                    .filter_map(|c| c.paper_window.map(|w| w.x_pp * 1e6))
                    .collect(),
            ),
            (
                "paper window 0-0.36 s velocity peak-to-peak (mm/s)",
                baseline
                    .iter()
                    .filter_map(|c| c.paper_window.map(|w| w.v_pp * 1e3))
                    .collect(),
            ),
        ];
        let metrics: Vec<_> = metrics
            .into_iter()
            .filter(|(_, v)| v.len() == baseline.len() && v.len() >= 2)
            .collect();
        let ok = metrics
            .iter()
            .filter(|(_, v)| trend(v) == Trend::Up)
            .count();
        let mut evidence = vec![
            format!(
                "| quantity | at Pd = {} µm | trend |",
                baseline
                    .iter()
                    .map(|c| um(c.case.clearance))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            "|---|---|---|".to_owned(),
        ];
        for (name, v) in &metrics {
            evidence.push(format!(
                "| {name} | {} | {} |",
                v.iter().map(|x| sig(*x)).collect::<Vec<_>>().join(" → "),
                trend_text(trend(v))
            ));
        }
        claims.push(Claim {
            id: "baseline-grows".into(),
            claim: "The baseline's vibration (displacement, velocity, the loading-frequency \
                    amplitude) increases with clearance (Figs. 7, 8, 10)."
                .into(),
            verdict: Verdict::from_count(ok, metrics.len()),
            summary: format!(
                "{ok} of {} baseline measures grow strictly with clearance.",
                metrics.len()
            ),
            evidence,
            depends_on: Vec::new(),
        });
    }

    // 3. Impulses each 40 degrees of cage rotation.
    {
        let with: Vec<&&CaseAnalysis> = outer_cases
            .iter()
            .filter(|c| c.impulses.is_some())
            .collect();
        // 360 / Nb degrees; Nb = (Nb x FTF) / FTF.
        let pitch = with
            .first()
            .map_or(40.0, |c| 360.0 * c.frequencies.ftf / c.frequencies.loading);
        let ok = with
            .iter()
            .filter(|c| {
                let i = c.impulses.expect("filtered");
                (i.mean_spacing_cage_deg - pitch).abs() < 0.5 && i.max_spacing_error_deg < 1.0
            })
            .count();
        let mut evidence = vec![
            "| case | ball entries | mean cage rotation between entries (°) | largest deviation (°) | mean spacing (ms) | 1/BPFO (ms) |".to_owned(),
            "|---|---|---|---|---|---|".to_owned(),
        ];
        for c in &with {
            let i = c.impulses.expect("filtered");
            evidence.push(format!(
                "| {} | {} | {:.3} | {:.3} | {:.3} | {:.3} |",
                c.case.id,
                i.count,
                i.mean_spacing_cage_deg,
                i.max_spacing_error_deg,
                i.mean_spacing_s * 1e3,
                1e3 / c.frequencies.bpfo
            ));
        }
        claims.push(Claim {
            id: "outer-40deg".into(),
            claim: "With an outer-race defect the impulse from the ball-defect contact repeats \
                    every 40 degrees of cage rotation (Fig. 8)."
                .into(),
            verdict: Verdict::from_count(ok, with.len()),
            summary: format!(
                "In {ok} of {} outer-defect waveform runs the balls enter the defect every \
                 {pitch:.1}° of cage rotation (within 0.5° on average, 1° at most), i.e. at \
                 1/BPFO.",
                with.len()
            ),
            evidence,
            depends_on: Vec::new(),
        });
    }

    // 4. BPFO 89.8 Hz and harmonics.
    {
        let mut ok = 0;
        let mut total = 0;
        let mut evidence = vec![
            "| case | 1 x BPFO | 2 x BPFO | 3 x BPFO |".to_owned(),
            "|---|---|---|---|".to_owned(),
        ];
        let mut exceptions = Vec::new();
        for c in &outer_cases {
            for l in &c.harmonics {
                total += 1;
                if l.present {
                    ok += 1;
                } else {
                    exceptions.push(format!("{} {}", c.case.id, l.label));
                }
            }
            evidence.push(format!(
                "| {} | {} | {} | {} |",
                c.case.id,
                line_cell(&c.harmonics[0]),
                line_cell(&c.harmonics[1]),
                line_cell(&c.harmonics[2])
            ));
        }
        let fundamental: Vec<f64> = outer_cases
            .iter()
            .filter(|c| c.harmonics[0].present)
            .map(|c| c.harmonics[0].peak_hz_interpolated)
            .collect();
        let (lo, hi) = (
            fundamental.iter().copied().fold(f64::INFINITY, f64::min),
            fundamental
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max),
        );
        claims.push(Claim {
            id: "outer-bpfo".into(),
            claim: "An outer-race defect gives the ball pass frequency BPFO = 89.8 Hz and its \
                    harmonics (Fig. 9)."
                .into(),
            verdict: Verdict::from_count(ok, total),
            summary: format!(
                "{ok} of {total} harmonic lines (1-3 x BPFO) are present (≥ 20 dB over the local \
                 floor, peak within one {:.2} Hz bin). The fundamental peaks at {} Hz between \
                 bins (paper: 89.8 Hz; FMU: {:.3} Hz).{}",
                outer_cases.first().map_or(1.0, |c| c.resolution),
                if fundamental.is_empty() {
                    "?".to_owned()
                } else {
                    format!("{lo:.2}-{hi:.2}")
                },
                outer_cases.first().map_or(f64::NAN, |c| c.frequencies.bpfo),
                if exceptions.is_empty() {
                    String::new()
                } else {
                    format!(
                        " Not present: {} — the small defect's fundamental coincides with the \
                         baseline's Nb x FTF line and partly cancels it (the paper notes the \
                         small defect's BPFO 'is greatly affected by the loading frequency').",
                        exceptions.join(", ")
                    )
                }
            ),
            evidence,
            depends_on: Vec::new(),
        });
    }

    // 5. Larger impulses for the larger defect.
    {
        let mut ok = 0;
        let mut total = 0;
        let mut evidence = vec![
            "| defect | Pd (µm) | small → large: velocity p-p per pass (mm/s) | time in the defect (ms) | 1 x | 2 x | 3 x BPFO (m/s²) |".to_owned(),
            "|---|---|---|---|---|---|---|".to_owned(),
        ];
        for d in [outer0, outer320] {
            let ws = widths_of(cases, &paper, &d);
            if ws.len() < 2 {
                continue;
            }
            let (ws_small, ws_large) = (ws[0], ws[ws.len() - 1]);
            let small = series(cases, &paper, &d, Some(ws_small));
            let large = series(cases, &paper, &d, Some(ws_large));
            for (s, l) in small.iter().zip(&large) {
                let mut cells = Vec::new();
                if let (Some(a), Some(b)) = (s.impulses, l.impulses) {
                    total += 2;
                    ok += usize::from(b.mean_pass_v_pp > a.mean_pass_v_pp)
                        + usize::from(b.mean_duration_s > a.mean_duration_s);
                    cells.push(format!(
                        "{} → {}",
                        sig(a.mean_pass_v_pp * 1e3),
                        sig(b.mean_pass_v_pp * 1e3)
                    ));
                    cells.push(format!(
                        "{} → {}",
                        sig(a.mean_duration_s * 1e3),
                        sig(b.mean_duration_s * 1e3)
                    ));
                } else {
                    cells.push("–".into());
                    cells.push("–".into());
                }
                for h in 0..3 {
                    total += 1;
                    let (a, b) = (s.harmonics[h].amplitude, l.harmonics[h].amplitude);
                    ok += usize::from(b > a);
                    cells.push(format!("{} → {}", sig(a), sig(b)));
                }
                evidence.push(format!(
                    "| {} | {} | {} |",
                    d.label(),
                    um(s.case.clearance),
                    cells.join(" | ")
                ));
            }
        }
        claims.push(Claim {
            id: "outer-larger-defect".into(),
            claim: "The larger (2.0 mm) outer defect gives larger impulses, of larger magnitude \
                    and duration, and higher fault harmonics than the small (0.6 mm) one \
                    (Figs. 7-10)."
                .into(),
            verdict: Verdict::from_count(ok, total),
            summary: format!(
                "{ok} of {total} small-vs-large comparisons (per-pass velocity peak-to-peak, time \
                 in the defect, 1-3 x BPFO) are larger for the large defect."
            ),
            evidence,
            depends_on: Vec::new(),
        });
    }

    // 6. At 0 degrees the BPFO harmonics grow with clearance.
    {
        let (ok, total, lines) = harmonic_trends(cases, &paper, &outer0, Trend::Up);
        let mut evidence = trend_table_header(&config.clearances);
        evidence.extend(lines);
        evidence.extend(envelope_rows(cases, &paper, &outer0));
        let disp: Vec<String> = widths_of(cases, &paper, &outer0)
            .iter()
            .map(|&w| {
                let s = series(cases, &paper, &outer0, Some(w));
                format!(
                    "{} mm: settled displacement p-p {} µm",
                    mm(w),
                    s.iter()
                        .map(|c| sig(c.settled.x_pp * 1e6))
                        .collect::<Vec<_>>()
                        .join(" → ")
                )
            })
            .collect();
        evidence.push(String::new());
        evidence.push(format!("Displacement (Fig. 7): {}.", disp.join("; ")));
        let verdict = Verdict::from_count(ok, total);
        claims.push(Claim {
            id: "outer0-grows".into(),
            claim: "With the outer defect at 0° (centre of the load zone) the BPFO magnitude \
                    and its harmonics increase with clearance (Fig. 10), as do the periodic \
                    displacement amplitudes (Fig. 7)."
                .into(),
            verdict,
            summary: format!(
                "{ok} of {total} harmonic series grow strictly with clearance. {}",
                summary_by_width(cases, &paper, &outer0, Trend::Up)
            ),
            evidence,
            depends_on: if verdict == Verdict::Holds {
                Vec::new()
            } else {
                let mut d = vec![format!(
                    "The small defect's 1 x and 2 x BPFO share their frequencies with the \
                     baseline's varying-compliance lines (Nb x FTF = BPFO), which themselves grow \
                     with clearance ({} m/s² at 1 x): the two add with a phase that changes with \
                     clearance, so these two series are not monotonic, as the paper itself notes \
                     ('the magnitude of the BPFO of the small defect is greatly affected by the \
                     loading frequency'). The envelope's BPFO line, which the varying compliance \
                     barely enters, grows for both widths (rows marked 'not counted').",
                    series(cases, &paper, &DefectCase::BASELINE, None)
                        .iter()
                        .map(|c| sig(c.loading[0].amplitude))
                        .collect::<Vec<_>>()
                        .join(" → ")
                )];
                d.extend(variant_findings(config, cases, &[outer0], Trend::Up));
                d
            },
        });
    }

    // 7. At 320 degrees they shrink.
    {
        let (ok, total, lines) = harmonic_trends(cases, &paper, &outer320, Trend::Down);
        let mut evidence = trend_table_header(&config.clearances);
        evidence.extend(lines);
        evidence.extend(envelope_rows(cases, &paper, &outer320));
        let verdict = Verdict::from_count(ok, total);
        claims.push(Claim {
            id: "outer320-shrinks".into(),
            claim: "With the outer defect at 320° (near the start of the load zone) the BPFO \
                    magnitude and its harmonics decrease with clearance (Fig. 11)."
                .into(),
            verdict,
            summary: format!(
                "{ok} of {total} harmonic series shrink strictly with clearance. {}",
                summary_by_width(cases, &paper, &outer320, Trend::Down)
            ),
            evidence,
            depends_on: if verdict == Verdict::Holds {
                Vec::new()
            } else {
                let mut d = Vec::new();
                if !statics.is_empty() {
                    let q = |angle: f64| {
                        statics
                            .iter()
                            .map(|s| {
                                s.loads_at
                                    .iter()
                                    .find(|(a, _)| *a == angle)
                                    .map_or("?".into(), |(_, q)| sig(*q))
                            })
                            .collect::<Vec<_>>()
                            .join(" → ")
                    };
                    d.push(format!(
                        "Why: in the quasi-static load distribution (below; the FMU's K, the \
                         bearing carrying the whole load, one ball at 0°) the load zone narrows \
                         from ±{}° as the clearance grows. The ball load at 320° (−40°, still \
                         inside the zone at every clearance) falls, {} N, while at 0° it rises, \
                         {} N. At 0° the harmonics follow the rising load; at 320° they do not \
                         follow the falling load until the largest clearance, so the harmonics \
                         are not simply proportional to the static load at the defect. Nearer the \
                         edge of the zone the load falls faster (310°: {} N; 300°: {} N) and \
                         the angle variant below shows how far the harmonics follow there. The \
                         claim therefore depends on where the defect sits relative to the edge \
                         of the load zone: `defect.angle`, together with the clearance and the \
                         load that set the zone.\n\n{}",
                        statics
                            .iter()
                            .map(|s| format!("{:.0}", s.zone_half_angle_deg))
                            .collect::<Vec<_>>()
                            .join(" → "),
                        q(320.0),
                        q(0.0),
                        q(310.0),
                        q(300.0),
                        statics_table(statics, &statics::ANGLES_DEG)
                    ));
                }
                d.extend(variant_findings(
                    config,
                    cases,
                    &[outer320, DefectCase::outer(300.0), DefectCase::outer(310.0)],
                    Trend::Down,
                ));
                d
            },
        });
    }

    // 8. 0 degrees gives higher amplitudes than 320 degrees.
    {
        let mut ok = 0;
        let mut total = 0;
        let mut evidence = vec![
            "| width | Pd (µm) | 1 x BPFO 0° vs 320° | 2 x | 3 x (m/s²) |".to_owned(),
            "|---|---|---|---|---|".to_owned(),
        ];
        for w in widths_of(cases, &paper, &outer0) {
            let a = series(cases, &paper, &outer0, Some(w));
            let b = series(cases, &paper, &outer320, Some(w));
            for (x, y) in a.iter().zip(&b) {
                let mut cells = Vec::new();
                for h in 0..3 {
                    total += 1;
                    let (p, q) = (x.harmonics[h].amplitude, y.harmonics[h].amplitude);
                    ok += usize::from(p > q);
                    cells.push(format!("{} vs {}", sig(p), sig(q)));
                }
                evidence.push(format!(
                    "| {} mm | {} | {} |",
                    mm(w),
                    um(x.case.clearance),
                    cells.join(" | ")
                ));
            }
        }
        claims.push(Claim {
            id: "outer-0-above-320".into(),
            claim: "The outer defect in the load zone (0°) produces higher amplitudes than \
                    away from it (320°) (Figs. 10, 11; Conclusion)."
                .into(),
            verdict: Verdict::from_count(ok, total),
            summary: format!(
                "{ok} of {total} harmonic amplitudes are higher at 0° than at 320° (same width \
                 and clearance)."
            ),
            evidence,
            depends_on: Vec::new(),
        });
    }

    // 9. BPFI 135.198 Hz with BPFI +- fs sidebands.
    {
        let sideband_db = 20.0 * SIDEBAND_RATIO.log10();
        let mut ok = 0;
        let mut total = 0;
        let mut evidence = vec![
            "| case | 1 x BPFI | BPFI - f_s | BPFI + f_s | 2 BPFI - f_s | 2 BPFI + f_s |"
                .to_owned(),
            "|---|---|---|---|---|---|".to_owned(),
        ];
        let mut weak = Vec::new();
        for c in &inner_cases {
            total += 1;
            ok += usize::from(c.harmonics[0].present);
            for l in &c.sidebands {
                total += 1;
                let at_bin = l.bin_offset.abs() <= 1;
                let pass = at_bin && l.snr_db() >= sideband_db;
                ok += usize::from(pass);
                if pass && !l.present {
                    weak.push(format!("{} {} ({:.1} dB)", c.case.id, l.label, l.snr_db()));
                }
                if !pass {
                    weak.push(format!(
                        "{} {} missing ({:.1} dB)",
                        c.case.id,
                        l.label,
                        l.snr_db()
                    ));
                }
            }
            evidence.push(format!(
                "| {} | {} | {} | {} | {} | {} |",
                c.case.id,
                line_cell(&c.harmonics[0]),
                line_cell(&c.sidebands[0]),
                line_cell(&c.sidebands[1]),
                line_cell(&c.sidebands[2]),
                line_cell(&c.sidebands[3]),
            ));
        }
        let fundamental: Vec<f64> = inner_cases
            .iter()
            .map(|c| c.harmonics[0].peak_hz_interpolated)
            .collect();
        claims.push(Claim {
            id: "inner-bpfi-sidebands".into(),
            claim: "An inner-race defect gives BPFI = 135.198 Hz, amplitude-modulated by the \
                    shaft rotation: peaks at BPFI ± f_s and their harmonics (Fig. 14)."
                .into(),
            verdict: Verdict::from_count(ok, total),
            summary: format!(
                "{ok} of {total} lines pass: BPFI present (≥ 20 dB) and the sidebands peaking at \
                 their bin at least {sideband_db:.0} dB over the local floor. BPFI peaks at {} Hz \
                 (paper 135.198 Hz; FMU {:.3} Hz).{}",
                if fundamental.is_empty() {
                    "?".to_owned()
                } else {
                    format!(
                        "{:.2}-{:.2}",
                        fundamental.iter().copied().fold(f64::INFINITY, f64::min),
                        fundamental
                            .iter()
                            .copied()
                            .fold(f64::NEG_INFINITY, f64::max)
                    )
                },
                inner_cases.first().map_or(f64::NAN, |c| c.frequencies.bpfi),
                if weak.is_empty() {
                    String::new()
                } else {
                    format!(" Below 20 dB: {}.", weak.join(", "))
                }
            ),
            evidence,
            depends_on: Vec::new(),
        });
    }

    // 10. Inner amplitude shrinks with clearance.
    {
        let (ok, total, lines) = harmonic_trends(cases, &paper, &inner, Trend::Down);
        let mut evidence = trend_table_header(&config.clearances);
        evidence.extend(lines);
        evidence.extend(envelope_rows(cases, &paper, &inner));
        let verdict = Verdict::from_count(ok, total);
        claims.push(Claim {
            id: "inner-shrinks".into(),
            claim: "The inner-defect amplitude decreases with clearance (Fig. 15; Conclusion)."
                .into(),
            verdict,
            summary: format!(
                "{ok} of {total} harmonic series shrink strictly with clearance. {}",
                summary_by_width(cases, &paper, &inner, Trend::Down)
            ),
            evidence,
            depends_on: if verdict == Verdict::Holds {
                Vec::new()
            } else {
                let mut d = Vec::new();
                if let (Some(a), Some(b)) = (statics.first(), statics.last()) {
                    d.push(format!(
                        "Why it differs between the widths: as the clearance grows, the load \
                         zone the rotating defect passes through narrows (±{:.0}° at {} µm to \
                         ±{:.0}° at {} µm) while the most loaded ball carries more ({} N to {} N; \
                         static relative deflection {} to {} µm). The 0.6 mm defect (9.49 µm \
                         deep, less than that deflection) only partly unloads a ball, and most \
                         of its harmonics follow the narrowing zone; the 2.0 mm defect (105 µm \
                         deep by eq. 19) unloads the ball completely, so each passage through \
                         the zone releases the full, larger ball load and its harmonics grow. \
                         The depth variant (the 2.0 mm width with the small defect's depth) \
                         tests this: see its table. A 10 x stiffer housing does not reverse the \
                         large defect's trend; with the shaft supported (`shaft.k` = 7.42e7) the \
                         amplitudes do fall with clearance, but only because the support takes \
                         over the load and the bearing falls silent at 30 and 60 µm.",
                        a.zone_half_angle_deg,
                        um(a.clearance),
                        b.zone_half_angle_deg,
                        um(b.clearance),
                        sig(a.q_max),
                        sig(b.q_max),
                        sig(a.delta_r * 1e6),
                        sig(b.delta_r * 1e6),
                    ));
                }
                d.extend(variant_findings(config, cases, &[inner], Trend::Down));
                d
            },
        });
    }

    // 11. Inner defect: modulation by the load zone (envelope).
    {
        let ok = inner_cases
            .iter()
            .filter(|c| c.envelope.last().is_some_and(|l| l.present))
            .count();
        let mut evidence = vec![
            "| case | envelope at f_s | envelope at BPFI | settled velocity RMS (mm/s) |"
                .to_owned(),
            "|---|---|---|---|".to_owned(),
        ];
        for c in &inner_cases {
            evidence.push(format!(
                "| {} | {} | {} | {} |",
                c.case.id,
                line_cell(&c.envelope[3]),
                line_cell(&c.envelope[0]),
                sig(c.settled.v_rms * 1e3)
            ));
        }
        claims.push(Claim {
            id: "inner-modulated".into(),
            claim: "The inner-defect velocity is larger when the defect meets the balls in the \
                    load zone and smaller in the unloaded zone (Fig. 13)."
                .into(),
            verdict: Verdict::from_count(ok, inner_cases.len()),
            summary: format!(
                "The envelope of the band-passed acceleration ({}-{} Hz) has a line at the shaft \
                 frequency f_s (the once-per-revolution passage through the load zone) in {ok} \
                 of {} inner-defect runs.",
                config.envelope_band.0,
                config.envelope_band.1,
                inner_cases.len()
            ),
            evidence,
            depends_on: Vec::new(),
        });
    }
    claims
}

/// "0.6 mm: 1 of 3 series; 2 mm: 3 of 3 series."
fn summary_by_width(
    cases: &[CaseAnalysis],
    group: &Group,
    defect: &DefectCase,
    want: Trend,
) -> String {
    let parts: Vec<String> = widths_of(cases, group, defect)
        .iter()
        .map(|&w| {
            let s = series(cases, group, defect, Some(w));
            let ok = (0..3)
                .filter(|&h| {
                    trend(
                        &s.iter()
                            .map(|c| c.harmonics[h].amplitude)
                            .collect::<Vec<_>>(),
                    ) == want
                })
                .count();
            format!("{} mm defect: {ok} of 3", mm(w))
        })
        .collect();
    format!("By width: {}.", parts.join("; "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trends_and_verdicts() {
        assert_eq!(trend(&[1.0, 2.0, 3.0]), Trend::Up);
        assert_eq!(trend(&[3.0, 2.0, 1.0]), Trend::Down);
        assert_eq!(trend(&[1.0, 3.0, 2.0]), Trend::Mixed);
        assert_eq!(Verdict::from_count(3, 3), Verdict::Holds);
        assert_eq!(Verdict::from_count(1, 3), Verdict::HoldsPartly);
        assert_eq!(Verdict::from_count(0, 3), Verdict::DoesNotHold);
        assert_eq!(Verdict::from_count(0, 0), Verdict::NotChecked);
        assert_eq!(sig(0.5), "0.5000");
        assert_eq!(sig(12.5), "12.50");
    }
}
