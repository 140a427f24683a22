//! The `bearing` command line, run as a process: `simulate` with `--set` and with a TOML file,
//! the CSV layout and values, and the handling of bad input and unwritable output.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use bearing_fmu::fmu::access::{read_computed, OutputView, Value};
use bearing_fmu::fmu::variables::{variables, Causality};
use bearing_fmu::sim::{Scenario, Simulator};

const BIN: &str = env!("CARGO_BIN_EXE_bearing");

/// A fresh directory for one test, removed when dropped.
struct TestDir(PathBuf);

impl TestDir {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("bearing-cli-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }
    fn path(&self, file: &str) -> PathBuf {
        self.0.join(file)
    }
    fn files(&self) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }
}

impl Drop for TestDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn bearing(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .output()
        .expect("the bearing binary runs")
}

/// `bearing simulate` over a short run into `out`, plus extra arguments.
fn simulate(out: &Path, stop: &str, dt: &str, extra: &[&str]) -> Output {
    let out = out.to_str().unwrap();
    let mut args = vec![
        "simulate",
        "--stop-time",
        stop,
        "--output-interval",
        dt,
        "--out",
        out,
        "--no-progress",
    ];
    args.extend_from_slice(extra);
    bearing(&args)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn assert_success(o: &Output) {
    assert!(
        o.status.success(),
        "exit {:?}, stderr: {}",
        o.status.code(),
        stderr(o)
    );
}

fn output_names() -> Vec<String> {
    variables()
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| v.name.to_string())
        .collect()
}

#[test]
fn set_options_and_a_toml_file_give_the_same_result() {
    let dir = TestDir::new("same");
    let sets = [
        "--set",
        "bearing.Pd=30e-6",
        "--set",
        "defect.kind=outer",
        "--set",
        "defect.width=0.0006",
        "--set",
        "shaft.speed=200",
        "--set",
        "init.equilibrium=true",
    ];
    let a = simulate(&dir.path("set.csv"), "0.004", "1e-4", &sets);
    assert_success(&a);

    // Both TOML spellings: a quoted dotted key and tables.
    let config = dir.path("scenario.toml");
    std::fs::write(
        &config,
        "\"bearing.Pd\" = 30e-6\n\
         \"shaft.speed\" = 200\n\
         [defect]\n\
         kind = \"outer\"\n\
         width = 0.0006\n\
         [init]\n\
         equilibrium = true\n",
    )
    .unwrap();
    let b = simulate(
        &dir.path("toml.csv"),
        "0.004",
        "1e-4",
        &["--config", config.to_str().unwrap()],
    );
    assert_success(&b);
    let from_sets = std::fs::read_to_string(dir.path("set.csv")).unwrap();
    let from_toml = std::fs::read_to_string(dir.path("toml.csv")).unwrap();
    assert_eq!(from_sets, from_toml);

    // --set overrides the file.
    let c = simulate(
        &dir.path("override.csv"),
        "0.004",
        "1e-4",
        &[
            "--config",
            config.to_str().unwrap(),
            "--set",
            "defect.kind=none",
        ],
    );
    assert_success(&c);
    let overridden = std::fs::read_to_string(dir.path("override.csv")).unwrap();
    let engaged_col = 1 + output_names()
        .iter()
        .position(|n| n == "defect.engaged")
        .unwrap();
    let engaged = |text: &str| -> Vec<String> {
        text.lines()
            .skip(1)
            .map(|l| l.split(',').nth(engaged_col).unwrap().to_owned())
            .collect()
    };
    assert!(engaged(&overridden).iter().all(|v| v == "0"));
    assert_ne!(overridden, from_toml);

    // The defaults differ from this scenario.
    let d = simulate(&dir.path("default.csv"), "0.004", "1e-4", &[]);
    assert_success(&d);
    assert_ne!(
        std::fs::read_to_string(dir.path("default.csv")).unwrap(),
        from_sets
    );
}

#[test]
fn the_csv_has_every_output_at_every_communication_point_as_the_fmu_steps() {
    let dir = TestDir::new("layout");
    let out = dir.path("run.csv");
    let o = simulate(&out, "0.003", "1e-4", &["--set", "defect.kind=inner"]);
    assert_success(&o);
    let text = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let header = format!("time,{}", output_names().join(","));
    assert_eq!(lines[0], header);
    assert_eq!(lines.len(), 1 + 31, "header + N + 1 rows for N = 30");
    assert_eq!(
        dir.files(),
        vec!["run.csv", "run.json"],
        "the CSV and its sidecar, no temporary file left"
    );

    // The values: the same simulator stepped as an FMI host steps the FMU, formatted by `{}`.
    let mut scenario = Scenario::default();
    bearing_fmu::fmu::access::write(
        &mut scenario,
        bearing_fmu::fmu::variables::by_name("defect.kind").unwrap(),
        &Value::Integer(3),
    )
    .unwrap();
    let mut sim = Simulator::new(&scenario, 0.0).unwrap();
    let outputs: Vec<_> = variables()
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .collect();
    let row = |t: f64, sim: &Simulator| {
        let view = OutputView::of(sim);
        let mut s = format!("{t}");
        for v in &outputs {
            match read_computed(&view, v.key).unwrap() {
                Value::Real(x) => s += &format!(",{x}"),
                Value::Integer(n) => s += &format!(",{n}"),
                Value::Boolean(b) => s += if b { ",1" } else { ",0" },
                Value::String(_) => unreachable!("no String outputs"),
            }
        }
        s
    };
    // fmpy's loop: points t_n = n h, steps t_(n+1) - t_n (not h itself).
    let h = 1e-4;
    for (n, line) in lines[1..31].iter().enumerate() {
        let (t, next) = (n as f64 * h, (n + 1) as f64 * h);
        assert_eq!(*line, row(t, &sim), "row {n}");
        sim.set_time(t);
        sim.advance_to(t + (next - t)).unwrap();
    }
    assert_eq!(lines[31], row(30.0 * h, &sim));
    assert!(lines[31].starts_with("0.003,"), "{}", lines[31]);

    // Integer and Boolean columns are integers.
    let cols: Vec<&str> = lines[10].split(',').collect();
    for (j, v) in variables()
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .enumerate()
    {
        if matches!(
            v.ty,
            bearing_fmu::fmu::variables::VarType::Integer
                | bearing_fmu::fmu::variables::VarType::Boolean
        ) {
            assert!(
                cols[j + 1].parse::<i64>().is_ok(),
                "{} = {}",
                v.name,
                cols[j + 1]
            );
        }
    }
}

#[test]
fn a_start_time_works_and_a_non_dividing_interval_is_refused_with_a_fix() {
    let dir = TestDir::new("grid");
    let out = dir.path("g.csv");
    let run = |dt: &str| {
        bearing(&[
            "simulate",
            "--start-time",
            "0.5",
            "--stop-time",
            "0.501",
            "--output-interval",
            dt,
            "--out",
            out.to_str().unwrap(),
            "--no-progress",
        ])
    };
    let o = run("3e-4");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("does not divide"), "{err}");
    assert!(err.contains("--stop-time 0.5009"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(!out.exists());

    let o = run("1e-4");
    assert_success(&o);
    let text = std::fs::read_to_string(&out).unwrap();
    let times: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(times.len(), 11, "{times:?}");
    assert_eq!(times[0], 0.5);
    // The grid's points, t0 + n dt, exactly (they read back to the same f64).
    for (n, t) in times.iter().enumerate() {
        assert_eq!(*t, 0.5 + n as f64 * 1e-4, "row {n}");
    }
    // The summary shows times as people write them.
    let summary = stderr(&o);
    assert!(summary.contains("t = 0.5 .. 0.501 s"), "{summary}");
}

/// Runs a failing command and checks: the exit code, a one-line message naming `name`, no
/// backtrace, and no output file (nor temporary file) left.
fn assert_rejected(dir: &TestDir, extra: &[&str], code: i32, name: &str) {
    let out = dir.path("bad.csv");
    let o = simulate(&out, "0.002", "1e-4", extra);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(code), "{extra:?}: {err}");
    assert!(
        err.contains(name),
        "{extra:?}: message does not name {name}: {err}"
    );
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{extra:?}: not one line: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    assert!(!out.exists(), "{extra:?} left {}", out.display());
    assert!(
        !dir.path("bad.csv.tmp").exists(),
        "{extra:?} left a temporary file"
    );
}

#[test]
fn bad_input_is_a_usage_error_naming_the_variable() {
    let dir = TestDir::new("bad");
    let cases: &[(&[&str], &str)] = &[
        (&["--set", "bearing.Dx=0.01"], "bearing.Dx"),
        (&["--set", "bearing.D=abc"], "bearing.D"),
        (&["--set", "bearing.D=NaN"], "bearing.D"),
        (&["--set", "shaft.speed=inf"], "shaft.speed"),
        (&["--set", "bearing.Nb=0"], "bearing.Nb"),
        (&["--set", "bearing.Pd=-1"], "bearing.Pd"),
        (&["--set", "defect.kind=middle"], "defect.kind"),
        (&["--set", "shaft.x=0.1"], "shaft.x"),
        // d_o no longer equals d_i + 2 D: reported when the model is built.
        (&["--set", "bearing.d_o=0.07"], "bearing.d_o"),
        (&["--set", "bearing.Pd"], "bearing.Pd"),
    ];
    for (extra, name) in cases {
        assert_rejected(&dir, extra, 2, name);
    }

    // The same through a TOML file: the file and the variable are named.
    let config = dir.path("bad.toml");
    std::fs::write(&config, "[bearing]\nNb = 0\n").unwrap();
    assert_rejected(
        &dir,
        &["--config", config.to_str().unwrap()],
        2,
        "bearing.Nb",
    );
    std::fs::write(&config, "[bearing]\nD = nan\n").unwrap();
    assert_rejected(
        &dir,
        &["--config", config.to_str().unwrap()],
        2,
        "bearing.D",
    );
    std::fs::write(&config, "[bearing]\nD = [1, 2]\n").unwrap();
    assert_rejected(
        &dir,
        &["--config", config.to_str().unwrap()],
        2,
        "bearing.D",
    );
    std::fs::write(&config, "[bearing\nD = 1\n").unwrap();
    assert_rejected(&dir, &["--config", config.to_str().unwrap()], 2, "bad.toml");
    assert_rejected(
        &dir,
        &["--config", dir.path("missing.toml").to_str().unwrap()],
        2,
        "missing.toml",
    );

    // Bad grids.
    let o = simulate(&dir.path("bad.csv"), "0.002", "0", &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--output-interval"));
    let o = simulate(&dir.path("bad.csv"), "-1", "1e-4", &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--stop-time"));
    assert_eq!(dir.files(), vec!["bad.toml"]);
}

#[test]
fn failures_leave_no_partial_file_and_keep_an_earlier_result() {
    let dir = TestDir::new("atomic");
    let out = dir.path("result.csv");
    assert_success(&simulate(&out, "0.002", "1e-4", &[]));
    let earlier = std::fs::read(&out).unwrap();

    // A run that blows up (an internal step far too large for the contact stiffness) fails
    // with exit 1 and leaves the earlier result as it was.
    let o = simulate(
        &out,
        "0.05",
        "1e-3",
        &["--set", "solver.method=rk4", "--set", "solver.step=1e-3"],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("no real bearing gets there"),
        "{}",
        stderr(&o)
    );
    assert!(stderr(&o).contains("solver.step"), "{}", stderr(&o));
    assert_eq!(std::fs::read(&out).unwrap(), earlier);

    // Bad input: the same.
    let o = simulate(&out, "0.002", "1e-4", &["--set", "bearing.Nb=0"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read(&out).unwrap(), earlier);
    assert_eq!(dir.files(), vec!["result.csv", "result.json"]);

    // An output in a directory that does not exist: exit 1, naming the path, no file.
    let missing = dir.path("no-such-dir").join("x.csv");
    let o = simulate(&missing, "0.002", "1e-4", &[]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("no-such-dir"), "{}", stderr(&o));
    assert_eq!(stderr(&o).trim_end().lines().count(), 1);
    assert!(!missing.exists());

    // An output path that is a directory.
    let o = simulate(&dir.0, "0.002", "1e-4", &[]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(dir.0.is_dir());
    assert_eq!(dir.files(), vec!["result.csv", "result.json"]);
}

#[test]
fn variables_lists_the_table() {
    let o = bearing(&["variables"]);
    assert_success(&o);
    let text = String::from_utf8(o.stdout).unwrap();
    for name in [
        "bearing.Pd",
        "defect.kind",
        "shaft.speed",
        "ball[1].Q",
        "freq.BPFO",
    ] {
        assert!(
            text.lines().any(|l| l.starts_with(&format!("{name}\t"))),
            "{name} missing"
        );
    }
}

#[test]
fn run_fmu_without_an_fmu_is_a_usage_error() {
    let dir = TestDir::new("nofmu");
    let o = bearing(&[
        "run-fmu",
        dir.path("none.fmu").to_str().unwrap(),
        "--out",
        dir.path("x.csv").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("none.fmu"));
    assert_eq!(dir.files(), Vec::<String>::new());
}

#[test]
fn simulate_and_the_packaged_fmu_write_byte_identical_csvs() {
    let dir = TestDir::new("fmu");
    // The cdylib cargo built for these tests sits beside the binary (or in deps/).
    let profile_dir = Path::new(BIN).parent().unwrap();
    let o = bearing(&[
        "package",
        "--profile-dir",
        profile_dir.to_str().unwrap(),
        "--out-dir",
        dir.0.to_str().unwrap(),
    ]);
    assert_success(&o);
    let fmu = String::from_utf8(o.stdout).unwrap().trim().to_owned();
    assert!(fmu.ends_with("DeepGrooveBallBearing.fmu"), "{fmu}");

    let sets = [
        "--set",
        "defect.kind=outer",
        "--set",
        "bearing.Pd=30e-6",
        "--set",
        "shaft.speed=200",
    ];
    let native = dir.path("native.csv");
    assert_success(&simulate(&native, "0.02", "1e-4", &sets));
    let via_fmu = dir.path("fmu.csv");
    let mut args = vec![
        "run-fmu",
        fmu.as_str(),
        "--stop-time",
        "0.02",
        "--output-interval",
        "1e-4",
        "--out",
        via_fmu.to_str().unwrap(),
    ];
    args.extend_from_slice(&sets);
    assert_success(&bearing(&args));
    let (a, b) = (
        std::fs::read_to_string(&native).unwrap(),
        std::fs::read_to_string(&via_fmu).unwrap(),
    );
    assert_eq!(a.lines().count(), 202);
    assert!(a == b, "the native and the FMU CSV differ");

    // A value the FMU refuses at set time is a usage error naming the variable.
    let o = bearing(&[
        "run-fmu",
        fmu.as_str(),
        "--out",
        dir.path("bad.csv").to_str().unwrap(),
        "--set",
        "bearing.Nb=0",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("bearing.Nb"), "{}", stderr(&o));
    assert!(!dir.path("bad.csv").exists());
}
