//! `bearing system export` as a user meets it: what it writes by default and with `--ssp` and
//! `--osp`, and one line with exit code 2 for a bad system file (unknown component or variable,
//! type or causality mismatch, a file that does not exist), exit code 1 for output that cannot
//! be written. The FMU here is a zip with the committed `modelDescription.xml` only: the
//! exporter reads nothing else of it.

mod cli_support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use cli_support::*;

/// `dir/bearing.fmu`: an archive holding the bearing's modelDescription.xml.
fn fake_fmu(dir: &Path) -> PathBuf {
    let md = std::fs::read(workspace_root().join("modelDescription/modelDescription.xml"))
        .expect("the committed modelDescription.xml");
    let path = dir.join("bearing.fmu");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    zip.start_file(
        "modelDescription.xml",
        zip::write::SimpleFileOptions::default(),
    )
    .unwrap();
    std::io::Write::write_all(&mut zip, &md).unwrap();
    zip.finish().unwrap();
    path
}

/// A system of two bearings A and B on `bearing.fmu` (beside the file), with `connections`.
fn system_file(dir: &Path, connections: &str) -> PathBuf {
    let text = format!(
        "name = \"pair\"\n\
         [experiment]\nstop = 0.01\nstep = 1e-4\n\
         [[components]]\nname = \"A\"\nfmu = \"bearing.fmu\"\n\
         [components.parameters]\n\"defect.kind\" = \"outer\"\n\
         [[components]]\nname = \"B\"\nfmu = \"bearing.fmu\"\n\
         [components.parameters]\n\"coupling.housing\" = 2\n\
         {connections}"
    );
    let path = dir.join("pair.toml");
    std::fs::write(&path, text).unwrap();
    path
}

const GOOD: &str = "[[connections]]\nfrom = \"A.housing.x\"\nto = \"B.housing.x_in\"\n\
                    rate = \"A.housing.vx\"\n\
                    [[connections]]\nfrom = \"A.bearing.Fx\"\nto = \"B.shaft.F_ext_x\"\n\
                    factor = -1.0\n";

/// `bearing system export ARGS...` run in `cwd`.
fn export_in(cwd: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .arg("system")
        .arg("export")
        .args(args)
        .current_dir(cwd)
        .stdin(Stdio::null())
        .output()
        .expect("the bearing binary runs")
}

/// The one line on stderr of a failed command, with its exit code.
fn failure(o: &Output) -> (i32, String) {
    assert!(
        o.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let text = stderr(o);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1, "one line: {text}");
    (o.status.code().unwrap(), lines[0].to_owned())
}

#[test]
fn export_writes_the_ssp_package_and_the_osp_directory_under_fmu_out() {
    let dir = TestDir::new("system-export");
    fake_fmu(&dir.0);
    system_file(&dir.0, GOOD);
    let o = export_in(&dir.0, &["pair.toml"]);
    assert_success(&o);
    assert_eq!(
        String::from_utf8_lossy(&o.stdout),
        "fmu-out/pair.ssp\nfmu-out/pair/OspSystemStructure.xml\n"
    );
    // The package: the SSD and the FMU once.
    let mut zip =
        zip::ZipArchive::new(std::fs::File::open(dir.path("fmu-out/pair.ssp")).unwrap()).unwrap();
    let names: Vec<String> = (0..zip.len())
        .map(|i| zip.by_index(i).unwrap().name().unwrap().into_owned())
        .collect();
    assert_eq!(names, ["SystemStructure.ssd", "resources/bearing.fmu"]);
    let mut ssd = String::new();
    std::io::Read::read_to_string(&mut zip.by_name("SystemStructure.ssd").unwrap(), &mut ssd)
        .unwrap();
    assert!(
        ssd.contains("<ssd:Connector name=\"housing.x_in\" kind=\"input\">"),
        "{ssd}"
    );
    // The rate partner is the master's business: no connector, no connection.
    assert!(!ssd.contains("housing.vx"), "{ssd}");
    // The OSP file refers to the FMU where it is, relative to its own directory.
    let osp = std::fs::read_to_string(dir.path("fmu-out/pair/OspSystemStructure.xml")).unwrap();
    assert_eq!(
        osp.matches("source=\"../../bearing.fmu\"").count(),
        2,
        "{osp}"
    );
    assert!(osp.contains("<LinearTransformation name=\"B.shaft.F_ext_x:linear\" factor=\"-1.0\""));

    // --ssp and --osp choose the places (and only what is asked for is written).
    let o = export_in(&dir.0, &["pair.toml", "--ssp", "elsewhere/p.ssp"]);
    assert_success(&o);
    assert_eq!(String::from_utf8_lossy(&o.stdout), "elsewhere/p.ssp\n");
    let o = export_in(&dir.0, &["pair.toml", "--osp", "osp"]);
    assert_success(&o);
    assert_eq!(
        String::from_utf8_lossy(&o.stdout),
        "osp/OspSystemStructure.xml\n"
    );
    assert!(!dir.path("osp/p.ssp").exists());
}

#[test]
fn a_bad_system_file_is_one_line_and_exit_code_2() {
    let dir = TestDir::new("system-bad");
    fake_fmu(&dir.0);
    let conn =
        |from: &str, to: &str| format!("[[connections]]\nfrom = \"{from}\"\nto = \"{to}\"\n");
    let cases = [
        (
            conn("A.housing.x", "C.housing.x_in"),
            "pair.toml: connection A.housing.x -> C.housing.x_in: no component C",
        ),
        (
            conn("A.housing.z", "B.housing.x_in"),
            "pair.toml: connection A.housing.z -> B.housing.x_in: A.housing.z: the FMU has no \
             variable of this name",
        ),
        (
            conn("A.bearing.n_loaded", "B.shaft.speed"),
            "pair.toml: connection A.bearing.n_loaded -> B.shaft.speed: connects an FMI Integer \
             output to an FMI Real input",
        ),
        (
            conn("B.shaft.speed", "A.shaft.F_ext_x"),
            "pair.toml: connection B.shaft.speed -> A.shaft.F_ext_x: connects a variable of \
             causality input to one of causality input; a connection runs from an output to an \
             input (or from a calculated parameter to a parameter)",
        ),
        (
            format!(
                "{}rate = \"A.shaft.speed\"\n",
                conn("A.housing.x", "B.housing.x_in")
            ),
            "pair.toml: connection A.housing.x -> B.housing.x_in: rate A.shaft.speed: not an \
             output but of causality input",
        ),
        (
            "[master]\nalgorithm = \"gauss-seidel\"\norder = [\"B\"]\n".to_owned(),
            "pair.toml: master: order: A is missing (list every component once)",
        ),
    ];
    for (connections, want) in cases {
        system_file(&dir.0, &connections);
        let (code, line) = failure(&export_in(&dir.0, &["pair.toml"]));
        assert_eq!(code, 2, "{line}");
        assert_eq!(line, format!("bearing: error: {want}"));
    }
    assert!(!dir.path("fmu-out").exists(), "nothing written");

    // Files that do not exist: the system file, a component's FMU.
    let (code, line) = failure(&export_in(&dir.0, &["nope.toml"]));
    assert_eq!(code, 2, "{line}");
    assert_eq!(
        line,
        "bearing: error: nope.toml: No such file or directory (os error 2)"
    );
    let text = std::fs::read_to_string(system_file(&dir.0, GOOD))
        .unwrap()
        .replacen("fmu = \"bearing.fmu\"", "fmu = \"missing.fmu\"", 1);
    std::fs::write(dir.path("pair.toml"), text).unwrap();
    let (code, line) = failure(&export_in(&dir.0, &["pair.toml"]));
    assert_eq!(code, 2, "{line}");
    assert_eq!(
        line,
        "bearing: error: pair.toml: component A: missing.fmu: No such file or directory (os error \
         2)"
    );
    // A file that is not an FMU.
    std::fs::write(dir.path("missing.fmu"), "not a zip").unwrap();
    let (code, line) = failure(&export_in(&dir.0, &["pair.toml"]));
    assert_eq!(code, 2, "{line}");
    assert!(
        line.starts_with(
            "bearing: error: pair.toml: component A: missing.fmu: not an FMU (zip archive)"
        ),
        "{line}"
    );
}

#[test]
fn output_that_cannot_be_written_is_exit_code_1() {
    let dir = TestDir::new("system-unwritable");
    fake_fmu(&dir.0);
    system_file(&dir.0, GOOD);
    std::fs::write(dir.path("file"), "").unwrap();
    let (code, line) = failure(&export_in(&dir.0, &["pair.toml", "--ssp", "file/p.ssp"]));
    assert_eq!(code, 1, "{line}");
    assert!(
        line.starts_with("bearing: error: creating file: "),
        "{line}"
    );
    let (code, line) = failure(&export_in(&dir.0, &["pair.toml", "--osp", "file/osp"]));
    assert_eq!(code, 1, "{line}");
    assert!(
        line.starts_with("bearing: error: creating file/osp: "),
        "{line}"
    );
}

// ---- bearing system run --------------------------------------------------------------------

/// `bearing system run ARGS...` run in `cwd`.
fn run_in(cwd: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .arg("system")
        .arg("run")
        .args(args)
        .current_dir(cwd)
        .stdin(Stdio::null())
        .output()
        .expect("the bearing binary runs")
}

/// The example system `examples/systems/NAME` in `dir`, its FMUs (`../../fmu-out/X.fmu`) those
/// in `fmus` (packaged for the test), `step` (if given) its communication step.
fn example_in(dir: &Path, name: &str, fmus: &Path, step: Option<&str>) -> PathBuf {
    let text =
        std::fs::read_to_string(workspace_root().join(format!("examples/systems/{name}"))).unwrap();
    assert!(text.contains("fmu = \"../../fmu-out/"), "{name}");
    let mut text = text.replace(
        "fmu = \"../../fmu-out/",
        &format!("fmu = \"{}/", fmus.display()),
    );
    if let Some(step) = step {
        let line = text
            .lines()
            .find(|l| l.starts_with("step = "))
            .expect("a step line")
            .to_owned();
        text = text.replace(&line, &format!("step = {step}"));
    }
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn run_refuses_bad_files_and_what_the_master_cannot_run_in_one_line_exit_2() {
    let dir = TestDir::new("system-run-bad");
    fake_fmu(&dir.0);
    let conn =
        |from: &str, to: &str| format!("[[connections]]\nfrom = \"{from}\"\nto = \"{to}\"\n");
    let cases = [
        (
            conn("A.housing.x", "C.housing.x_in"),
            "pair.toml: connection A.housing.x -> C.housing.x_in: no component C".to_owned(),
        ),
        (
            conn("A.housing.z", "B.housing.x_in"),
            "pair.toml: connection A.housing.z -> B.housing.x_in: A.housing.z: the FMU has no \
             variable of this name"
                .to_owned(),
        ),
        (
            // A calculated parameter into a parameter: SSP and OSP carry it, the master cannot
            // set a parameter at every step.
            conn("A.bearing.K_used", "B.bearing.K"),
            "pair.toml: connection A.bearing.K_used -> B.bearing.K: connects a calculated \
             parameter to a parameter; `bearing system run` (fmi::master) sets connected values \
             at every step, and a parameter is fixed after initialization"
                .to_owned(),
        ),
        (
            "[master]\nalgorithm = \"jacobi\"\npasses = 3\n".to_owned(),
            "pair.toml: master: passes = 3 iterates a Gauss-Seidel step (the values that flow \
             against its order are the unknowns); a Jacobi step has no order: use algorithm = \
             \"gauss-seidel\" or passes = 1"
                .to_owned(),
        ),
    ];
    for (connections, want) in cases {
        system_file(&dir.0, &connections);
        let (code, line) = failure(&run_in(&dir.0, &["pair.toml", "--out", "x.csv"]));
        assert_eq!(code, 2, "{line}");
        assert_eq!(line, format!("bearing: error: {want}"));
    }
    let (code, line) = failure(&run_in(&dir.0, &["nope.toml"]));
    assert_eq!(code, 2, "{line}");
    assert_eq!(
        line,
        "bearing: error: nope.toml: No such file or directory (os error 2)"
    );
    // An FMU without FMU state and a master that needs it: the committed modelDescription with
    // canGetAndSetFMUstate off.
    let md =
        std::fs::read_to_string(workspace_root().join("modelDescription/modelDescription.xml"))
            .unwrap();
    assert!(md.contains("canGetAndSetFMUstate=\"true\""));
    let md = md.replace(
        "canGetAndSetFMUstate=\"true\"",
        "canGetAndSetFMUstate=\"false\"",
    );
    let mut zip = zip::ZipWriter::new(std::fs::File::create(dir.path("bearing.fmu")).unwrap());
    zip.start_file(
        "modelDescription.xml",
        zip::write::SimpleFileOptions::default(),
    )
    .unwrap();
    std::io::Write::write_all(&mut zip, md.as_bytes()).unwrap();
    zip.finish().unwrap();
    system_file(&dir.0, "[master]\nmax_halvings = 2\n");
    let (code, line) = failure(&run_in(&dir.0, &["pair.toml", "--out", "x.csv"]));
    assert_eq!(code, 2, "{line}");
    assert_eq!(
        line,
        "bearing: error: pair.toml: master: max_halvings = 2 needs \
         fmi2GetFMUstate/fmi2SetFMUstate, and component A's FMU does not offer them \
         (canGetAndSetFMUstate)"
    );
    assert_eq!(dir.files(), ["bearing.fmu", "pair.toml"], "nothing written");
}

#[test]
fn run_writes_every_components_outputs_at_every_communication_point() {
    let dir = TestDir::new("system-run");
    package_into(&dir.0);
    let toml = example_in(&dir.0, "two_bearings.toml", &dir.0, None);
    let o = run_in(&dir.0, &[toml.to_str().unwrap(), "--out", "all.csv"]);
    assert_success(&o);
    assert_eq!(
        String::from_utf8_lossy(&o.stdout),
        "wrote all.csv (2001 rows, t = 0 .. 0.2 s, 2 components, Jacobi)\n"
    );
    let all = std::fs::read_to_string(dir.path("all.csv")).unwrap();
    let header: Vec<&str> = all.lines().next().unwrap().split(',').collect();
    // time, then every output of A, then every output of B, in modelDescription order.
    let outputs = header.len() - 1;
    assert_eq!(outputs % 2, 0);
    assert_eq!(header[0], "time");
    assert_eq!(header[1], "A.shaft.x");
    assert_eq!(header[1 + outputs / 2], "B.shaft.x");
    for (a, b) in header[1..=outputs / 2]
        .iter()
        .zip(&header[1 + outputs / 2..])
    {
        assert_eq!(a.strip_prefix("A."), b.strip_prefix("B."));
    }
    for name in ["A.bearing.n_loaded", "A.defect.engaged", "B.ball[9].Q"] {
        assert!(header.contains(&name), "{name}");
    }
    // 2001 rows at t_k = k * 1e-4 s as libcosim's nanosecond clock gives them.
    let time = column(&all, "time");
    assert_eq!(time.len(), 2001);
    for (k, t) in time.iter().enumerate() {
        assert_eq!(*t, (k as i64 * 100_000) as f64 / 1e9);
    }
    assert_eq!(time[2000], 0.2);

    // --outputs picks columns by glob, in the order given, each once; `-` streams the same
    // numbers.
    let o = run_in(
        &dir.0,
        &[
            toml.to_str().unwrap(),
            "--out",
            "-",
            "--outputs",
            "B.housing.*,A.housing.x",
            "B.shaft.x",
            "--outputs",
            "A.housing.x",
        ],
    );
    assert_success(&o);
    let picked = String::from_utf8(o.stdout).unwrap();
    assert_eq!(
        picked.lines().next().unwrap(),
        "time,B.housing.x,B.housing.y,B.housing.vx,B.housing.vy,B.housing.ax,B.housing.ay,\
         B.housing.ax_mean,B.housing.ay_mean,A.housing.x,B.shaft.x"
    );
    for name in ["A.housing.x", "B.shaft.x", "B.housing.ax"] {
        assert_eq!(column(&picked, name), column(&all, name), "{name}");
    }
    // A's outer-race defect shakes A's housing, and B's housing with it.
    let ax = column(&all, "A.housing.x");
    let bx = column(&all, "B.housing.x");
    let spread = |v: &[f64]| {
        v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
    };
    assert!(spread(&ax) > 1e-6, "{}", spread(&ax));
    assert!(spread(&bx) > 0.5 * spread(&ax), "{}", spread(&bx));

    // Names that are not columns: one line, exit 2, nothing written.
    let cases = [
        (
            "C.housing.x",
            "--outputs C.housing.x: no component C (the components are A, B)",
        ),
        (
            "A.housing.z",
            "--outputs A.housing.z is not a variable (the columns are component.variable, an \
             output of the component's FMU)",
        ),
        (
            "B.housing.x_in",
            "--outputs B.housing.x_in is an input, not an output (the columns are \
             component.variable, an output of the component's FMU)",
        ),
        (
            "C*",
            "--outputs C* matches no output (the columns are component.variable, an output of \
             the component's FMU)",
        ),
    ];
    for (outputs, want) in cases {
        let (code, line) = failure(&run_in(
            &dir.0,
            &[
                toml.to_str().unwrap(),
                "--out",
                "bad.csv",
                "--outputs",
                outputs,
            ],
        ));
        assert_eq!(code, 2, "{line}");
        assert_eq!(line, format!("bearing: error: {want}"));
    }
    assert!(!dir.path("bad.csv").exists());
}

#[test]
fn a_discarded_step_names_the_component_and_the_time_and_keeps_the_rows_as_other_verbs_do() {
    let dir = TestDir::new("system-run-discard");
    let fmu = package_into(&dir.0);
    // A's internal step is the communication step of 1 ms: far too long for the contact
    // stiffness, so A discards its first step.
    let text = format!(
        "name = \"blow\"\n[experiment]\nstop = 0.05\nstep = 1e-3\n\
         [[components]]\nname = \"A\"\nfmu = {fmu:?}\n\
         [components.parameters]\n\"solver.method\" = 1\n\"solver.step\" = 1e-3\n\
         [[components]]\nname = \"B\"\nfmu = {fmu:?}\n\
         [components.parameters]\n\"coupling.housing\" = \"prescribed\"\n\
         [[connections]]\nfrom = \"A.housing.x\"\nto = \"B.housing.x_in\"\n"
    );
    std::fs::write(dir.path("blow.toml"), text).unwrap();
    std::fs::write(dir.path("blow.csv"), "earlier\n").unwrap();
    let (code, line) = failure(&run_in(
        &dir.0,
        &["blow.toml", "--out", "blow.csv", "--outputs", "A.housing.x"],
    ));
    assert_eq!(code, 1, "{line}");
    assert!(
        line.starts_with(
            "bearing: error: the co-simulation failed: A discarded the step from t = 0 s (h = \
             0.001 s): step from t = 0 s with communicationStepSize = 0.001 s discarded: "
        ),
        "{line}"
    );
    assert!(line.contains("solver.step = 0.001 s too large"), "{line}");
    assert!(
        line.ends_with("; blow.csv not written (the earlier blow.csv is unchanged)"),
        "{line}"
    );
    assert_eq!(
        std::fs::read_to_string(dir.path("blow.csv")).unwrap(),
        "earlier\n"
    );
    assert!(!dir.path("blow.csv.tmp").exists());
    // On standard output the rows before the step stay: the header and t = 0.
    let o = run_in(
        &dir.0,
        &["blow.toml", "--out", "-", "--outputs", "A.housing.x"],
    );
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        String::from_utf8_lossy(&o.stdout),
        "time,A.housing.x\n0,0\n"
    );
    assert!(
        stderr(&o).ends_with("; the row before it is on standard output\n"),
        "{}",
        stderr(&o)
    );
}

/// The mean of a column from `after` on (the rotor has dropped onto the balls and settled).
fn late_mean(csv: &str, name: &str, after: f64) -> f64 {
    let t = column(csv, "time");
    let v: Vec<f64> = column(csv, name)
        .into_iter()
        .zip(t)
        .filter(|(_, t)| *t >= after)
        .map(|(v, _)| v)
        .collect();
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn the_iterated_rotor_bearing_runs_at_1ms_where_the_jacobi_coupling_diverges() {
    let dir = TestDir::new("system-run-rotor");
    package_both_into(&dir.0);
    let columns = "rotor.journal.x,bearing.bearing.Fx";

    // The explicit coupling (Jacobi, held force) at 1e-4 s, below its stability limit of about
    // sqrt(m / k_contact) = 2.2e-4 s: the reference here.
    let jacobi = example_in(&dir.0, "rotor_bearing.toml", &dir.0, None);
    let o = run_in(
        &dir.0,
        &[jacobi.to_str().unwrap(), "--out", "-", "--outputs", columns],
    );
    assert_success(&o);
    let reference = String::from_utf8(o.stdout).unwrap();
    assert_eq!(column(&reference, "time").len(), 2001);

    // The same at 1 ms: the journal's oscillation grows until the bearing discards a step.
    let long = example_in(&dir.0, "rotor_bearing.toml", &dir.0, Some("1e-3"));
    let (code, line) = failure(&run_in(
        &dir.0,
        &[
            long.to_str().unwrap(),
            "--out",
            "long.csv",
            "--outputs",
            columns,
        ],
    ));
    assert_eq!(code, 1, "{line}");
    assert!(
        line.starts_with(
            "bearing: error: the co-simulation failed: bearing discarded the step from t = 0.00"
        ),
        "{line}"
    );
    assert!(line.contains("explicit co-simulation coupling"), "{line}");
    assert!(line.ends_with("; long.csv not written"), "{line}");

    // Iterated Gauss-Seidel with the cubic path and the impulses at 1 ms: every step converges
    // (more than one pass each), and the rotor's load is carried as at 1e-4 s.
    let iterated = example_in(&dir.0, "rotor_bearing_iterated.toml", &dir.0, None);
    let o = run_in(
        &dir.0,
        &[
            iterated.to_str().unwrap(),
            "--out",
            "it.csv",
            "--outputs",
            columns,
        ],
    );
    assert_success(&o);
    let summary = String::from_utf8(o.stdout).unwrap();
    assert!(
        summary.starts_with(
            "wrote it.csv (201 rows, t = 0 .. 0.2 s, 2 components, Gauss-Seidel rotor, bearing \
             iterated (up to 12 passes): "
        ),
        "{summary}"
    );
    let passes: usize = summary
        .split(": ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{summary}"));
    assert!(passes > 2 * 200, "{summary}");
    let it = std::fs::read_to_string(dir.path("it.csv")).unwrap();
    for name in ["bearing.bearing.Fx", "rotor.journal.x"] {
        let (a, b) = (
            late_mean(&it, name, 0.05),
            late_mean(&reference, name, 0.05),
        );
        assert!(
            (a - b).abs() <= 0.01 * b.abs(),
            "{name}: {a} at 1 ms, {b} at 1e-4 s"
        );
    }
    assert!((late_mean(&it, "bearing.bearing.Fx", 0.05) - 1000.0).abs() < 10.0);
}
