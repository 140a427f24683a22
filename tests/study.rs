//! The paper study (`bearing_fmu::study`, `bearing study paper`) on a reduced grid, through the
//! packaged FMU: one clearance (10 um), the outer defect at 0 degrees and the inner defect, both
//! widths, 0.5 s runs (the first 0.1 s discarded, 2.5 Hz bins).
//!
//! The FMU is packaged into a scratch directory from the cdylib cargo built for this test run
//! (`target/<profile>`), built with `cargo build --lib` first when missing.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use bearing_fmu::fmi::package::{find_cdylib, package_fmu};
use bearing_fmu::study::claims::SIDEBAND_RATIO;
use bearing_fmu::study::{
    run_study, CaseOverride, DefectCase, StudyConfig, StudyError, StudyOutcome,
};

/// `target/<profile>` of this test binary.
fn profile_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR"))
        .parent()
        .expect("target dir")
        .join(if cfg!(debug_assertions) {
            "debug"
        } else {
            "release"
        })
}

/// The packaged FMU, made once per test binary.
fn fmu() -> &'static Path {
    static FMU: OnceLock<PathBuf> = OnceLock::new();
    FMU.get_or_init(|| {
        let profile = profile_dir();
        let lib = find_cdylib(&profile).unwrap_or_else(|_| {
            let mut cmd = Command::new(env!("CARGO"));
            cmd.args(["build", "--lib"]);
            if !cfg!(debug_assertions) {
                cmd.arg("--release");
            }
            let status = cmd
                .current_dir(env!("CARGO_MANIFEST_DIR"))
                .status()
                .expect("run cargo build");
            assert!(status.success(), "cargo build --lib failed");
            find_cdylib(&profile).expect("the cdylib after cargo build")
        });
        let dir = scratch("fmu");
        package_fmu(&lib, &dir).expect("package the FMU")
    })
}

/// A fresh scratch directory under cargo's per-target temporary directory.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("study-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The reduced grid.
fn reduced(out: &Path) -> StudyConfig {
    let mut c = StudyConfig::paper(fmu(), out);
    c.clearances = vec![10e-6];
    c.defects = vec![DefectCase::outer(0.0), DefectCase::inner()];
    c.baseline = false;
    c.stop_time = 0.5;
    c.settle = 0.1;
    c.waveform = None;
    c.variants.clear();
    c.sampling_check = None;
    c.progress = false;
    c.threads = 2;
    c
}

/// Every file under `dir` with its contents, sorted.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    fn walk(base: &Path, dir: &Path, out: &mut Vec<(PathBuf, Vec<u8>)>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(base, &path, out);
            } else {
                let rel = path.strip_prefix(base).unwrap().to_path_buf();
                out.push((rel, std::fs::read(&path).unwrap()));
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

fn case<'a>(o: &'a StudyOutcome, id: &str) -> &'a bearing_fmu::study::CaseAnalysis {
    o.case(id)
        .unwrap_or_else(|| panic!("no case {id} in {:?}", ids(o)))
}

fn ids(o: &StudyOutcome) -> Vec<&str> {
    o.cases.iter().map(|c| c.case.id.as_str()).collect()
}

fn assert_signatures(o: &StudyOutcome) {
    let small_o = case(o, "outer000_w0.6_pd10");
    let large_o = case(o, "outer000_w2.0_pd10");
    let small_i = case(o, "inner_w0.6_pd10");
    let large_i = case(o, "inner_w2.0_pd10");
    let df = large_o.resolution;
    assert!(
        (df - 2.5).abs() < 1e-9,
        "0.4 s settled: 2.5 Hz bins, got {df}"
    );
    // The FMU's characteristic frequencies are the paper's.
    let f = large_o.frequencies;
    assert!((f.bpfo - 89.8).abs() < 0.05, "BPFO {}", f.bpfo);
    assert!((f.bpfi - 135.198).abs() < 0.05, "BPFI {}", f.bpfi);
    assert!((f.fs - 25.0).abs() < 1e-6, "f_s {}", f.fs);

    // Peaks within one bin of 1-3 x BPFO / BPFI, and standing out of the floor.
    for (c, expected, name) in [
        (large_o, f.bpfo, "BPFO"),
        (small_o, f.bpfo, "BPFO"),
        (large_i, f.bpfi, "BPFI"),
        (small_i, f.bpfi, "BPFI"),
    ] {
        let large = c.case.width == Some(2.0e-3);
        for (h, l) in c.harmonics.iter().enumerate() {
            let want = (h + 1) as f64 * expected;
            // The small outer defect's fundamental shares its bin with the varying-compliance
            // line (Nb x FTF = BPFO) and partly cancels it.
            if c.case.id == small_o.case.id && h == 0 {
                continue;
            }
            // Large defects: a line 20 dB over the local floor. Small ones, on the short
            // window: a peak at the right bin, at least twice the floor.
            let ok = if large {
                l.present
            } else {
                l.amplitude > 2.0 * l.floor
            };
            assert!(
                ok,
                "{} {}x{name}: {} m/s2 vs floor {}",
                c.case.id,
                h + 1,
                l.amplitude,
                l.floor
            );
            assert!(
                (l.peak_hz - want).abs() <= df,
                "{} {}x{name}: peak at {} Hz, expected {want:.2} +- {df}",
                c.case.id,
                h + 1,
                l.peak_hz
            );
        }
        // The paper's numbers too.
        let paper = if name == "BPFO" { 89.8 } else { 135.198 };
        assert!((c.harmonics[0].peak_hz_interpolated - paper).abs() <= df);
    }

    // Sidebands at BPFI +- f_s (25 Hz) for the large inner defect.
    // The claims' rule for sidebands: a peak at its bin, 12 dB over the local floor.
    for l in &large_i.sidebands[..2] {
        assert!(
            l.amplitude >= SIDEBAND_RATIO * l.floor,
            "{}: {} m/s2 vs floor {} ({:.1} dB)",
            l.label,
            l.amplitude,
            l.floor,
            l.snr_db()
        );
        assert!(
            l.bin_offset.abs() <= 1,
            "{}: {} bins off",
            l.label,
            l.bin_offset
        );
    }
    assert!((large_i.sidebands[0].expected_hz - (f.bpfi - 25.0)).abs() < 1e-6);
    assert!((large_i.sidebands[1].expected_hz - (f.bpfi + 25.0)).abs() < 1e-6);
    // And the envelope shows the once-per-revolution modulation.
    assert!(large_i.envelope[3].present, "envelope f_s line");

    // The large defect's harmonics are above the small one's.
    for (small, large) in [(small_o, large_o), (small_i, large_i)] {
        for h in 0..3 {
            assert!(
                large.harmonics[h].amplitude > small.harmonics[h].amplitude,
                "{} vs {} at {}x: {} <= {}",
                large.case.id,
                small.case.id,
                h + 1,
                large.harmonics[h].amplitude,
                small.harmonics[h].amplitude
            );
        }
    }
}

#[test]
fn reduced_study_reproduces_the_signatures_reuses_runs_and_rejects_bad_arguments() {
    let out = scratch("reduced");
    let config = reduced(&out);

    // First invocation: every run is simulated.
    let first = run_study(&config).expect("study");
    assert_eq!(first.runs_total, 4, "{:?}", ids(&first));
    assert_eq!((first.runs_computed, first.runs_reused), (4, 0));
    assert_signatures(&first);
    let report = std::fs::read_to_string(out.join("report.md")).expect("report.md");
    assert!(report.contains("## Verdict"), "{report}");
    assert!(report.contains("89.8") && report.contains("135.198"));
    let pngs: Vec<&PathBuf> = first
        .files
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .collect();
    assert!(!pngs.is_empty(), "figures: {:?}", first.files);
    for p in &pngs {
        let bytes = std::fs::read(p).unwrap();
        assert!(bytes.starts_with(b"\x89PNG"), "{}", p.display());
    }
    // Every run has its CSV and a sidecar listing all parameters.
    let sidecars: Vec<PathBuf> = std::fs::read_dir(out.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    assert_eq!(sidecars.len(), 4);
    for s in &sidecars {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(s).unwrap()).expect("sidecar is JSON");
        let params = v["parameters"].as_object().expect("parameters");
        for name in [
            "bearing.Pd",
            "defect.kind",
            "defect.width",
            "shaft.k",
            "shaft.speed",
        ] {
            assert!(params.contains_key(name), "{} lacks {name}", s.display());
        }
        assert!(v["fmu"]["guid"].as_str().is_some_and(|g| g == first.guid));
        assert!(s.with_extension("csv").is_file());
    }

    // Second invocation: nothing is recomputed, and the numbers are the same.
    let second = run_study(&config).expect("study again");
    assert_eq!((second.runs_computed, second.runs_reused), (0, 4));
    for (a, b) in first.cases.iter().zip(&second.cases) {
        assert_eq!(a.harmonics, b.harmonics, "{}", a.case.id);
    }

    // A changed parameter of one case invalidates only its run.
    let mut changed = config.clone();
    changed.case_overrides.push(CaseOverride {
        case_id: "inner_w2.0_pd10".into(),
        name: "housing.c".into(),
        value: "3000".into(),
    });
    let third = run_study(&changed).expect("study with one change");
    assert_eq!((third.runs_computed, third.runs_reused), (1, 3));
    for id in [
        "outer000_w0.6_pd10",
        "outer000_w2.0_pd10",
        "inner_w0.6_pd10",
    ] {
        assert_eq!(
            case(&first, id).harmonics,
            case(&third, id).harmonics,
            "{id}"
        );
    }
    assert_ne!(
        case(&first, "inner_w2.0_pd10").harmonics,
        case(&third, "inner_w2.0_pd10").harmonics
    );
    // Going back reuses the original run: nothing was overwritten.
    let fourth = run_study(&config).expect("study back to the defaults");
    assert_eq!((fourth.runs_computed, fourth.runs_reused), (0, 4));

    // Bad arguments: a clear error, and the earlier results stay as they are.
    let before = snapshot(&out);
    let mut bad = config.clone();
    bad.widths = vec![0.6e-3, -2.0e-3];
    let e = run_study(&bad).unwrap_err();
    assert!(matches!(e, StudyError::Invalid(_)) && e.is_usage(), "{e}");
    assert!(e.to_string().contains("width -2 mm"), "{e}");
    let mut bad = config.clone();
    bad.clearances = vec![f64::NAN];
    assert!(run_study(&bad).unwrap_err().is_usage());
    let mut bad = config.clone();
    bad.set = vec![("no.such.variable".into(), "1".into())];
    let e = run_study(&bad).unwrap_err();
    assert!(
        e.is_usage() && e.to_string().contains("no.such.variable"),
        "{e}"
    );
    let mut bad = config.clone();
    bad.case_overrides = vec![CaseOverride {
        case_id: "outer999_w9.9_pd99".into(),
        name: "housing.c".into(),
        value: "1".into(),
    }];
    assert!(run_study(&bad).unwrap_err().is_usage());
    // Through the command line: an unknown defect and a negative width, exit code 2.
    for args in [
        &["--defects", "outer@0,cage"][..],
        &["--widths", "0.6,-2"][..],
    ] {
        let out_cli = Command::new(env!("CARGO_BIN_EXE_bearing"))
            .args(["study", "paper", "--no-progress", "--fmu"])
            .arg(fmu())
            .arg("--out")
            .arg(&out)
            .args(args)
            .output()
            .expect("run bearing");
        let stderr = String::from_utf8_lossy(&out_cli.stderr);
        assert_eq!(out_cli.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains("unknown defect \"cage\"") || stderr.contains("width -2 mm"),
            "{args:?}: {stderr}"
        );
    }
    assert!(
        before == snapshot(&out),
        "a failed invocation changed the results"
    );
}

#[test]
fn an_unwritable_output_folder_is_a_clear_error_that_touches_nothing() {
    let dir = scratch("unwritable");
    // A regular file where a folder is expected: no one (root included) can create the folder.
    let blocker = dir.join("results.txt");
    std::fs::write(&blocker, b"earlier results").unwrap();
    let config = reduced(&blocker.join("paper"));
    let e = run_study(&config).unwrap_err();
    assert!(
        matches!(e, StudyError::OutputDir { .. }) && e.is_usage(),
        "{e}"
    );
    assert!(e.to_string().contains("not writable"), "{e}");
    assert_eq!(std::fs::read(&blocker).unwrap(), b"earlier results");
    assert_eq!(snapshot(&dir).len(), 1);
}

#[test]
fn defect_names_parse_or_fail_clearly() {
    assert_eq!(
        "outer@320".parse::<DefectCase>().unwrap(),
        DefectCase::outer(320.0)
    );
    let e = "cage".parse::<DefectCase>().unwrap_err();
    assert!(e.is_usage());
    assert!(e.to_string().contains("unknown defect \"cage\""), "{e}");
    assert!("outer@north".parse::<DefectCase>().is_err());
}
