//! `bearing run-fmu` and `bearing package` as a user meets them: files that are not FMUs, the
//! same exit code for the same error as `simulate`, readable and filtered logs, `--config`,
//! the ball-count and library checks of `package`, and libraries for other platforms.

mod cli_support;

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::Command;

use bearing_fmu::fmu::variables::N_MAX;
use cli_support::*;

fn zip_with(path: &Path, entries: &[(&str, &[u8])]) {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    for (name, bytes) in entries {
        zip.start_file(*name, zip::write::SimpleFileOptions::default())
            .unwrap();
        zip.write_all(bytes).unwrap();
    }
    zip.finish().unwrap();
}

fn entries(fmu: &Path) -> Vec<(String, Vec<u8>)> {
    let mut archive = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    (0..archive.len())
        .map(|i| {
            let mut f = archive.by_index(i).unwrap();
            let name = f.name().unwrap().into_owned();
            let mut bytes = Vec::new();
            f.read_to_end(&mut bytes).unwrap();
            (name, bytes)
        })
        .collect()
}

fn run_fmu(fmu: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "run-fmu",
        fmu.to_str().unwrap(),
        "--stop-time",
        "0.002",
        "--output-interval",
        "1e-4",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    bearing(&args)
}

#[test]
fn run_fmu_says_what_is_wrong_with_a_file_that_is_not_an_fmu() {
    let dir = TestDir::new("notfmu");
    let fmu = package_into(&dir.0);
    let md = entries(&fmu)
        .into_iter()
        .find(|(n, _)| n == "modelDescription.xml")
        .unwrap()
        .1;
    let out = dir.path("x.csv");

    let text = dir.path("notes.fmu");
    std::fs::write(&text, "just text").unwrap();
    let no_md = dir.path("nomd.fmu");
    zip_with(&no_md, &[("readme.txt", b"hello")]);
    let win_only = dir.path("win.fmu");
    zip_with(
        &win_only,
        &[
            ("modelDescription.xml", &md),
            ("binaries/win64/DeepGrooveBallBearing.dll", b"MZ"),
        ],
    );
    let broken = dir.path("broken.fmu");
    zip_with(
        &broken,
        &[
            ("modelDescription.xml", &md),
            (
                "binaries/linux64/DeepGrooveBallBearing.so",
                b"\x7fELF but not really",
            ),
        ],
    );
    // A bare shared library given where an FMU belongs: a file that starts like one (an ELF
    // header; `cargo test` on a fresh clone has no uplifted libbearing_fmu.so to point at).
    let library = dir.path("libsomething.so");
    let mut elf = b"\x7fELF\x02\x01\x01".to_vec();
    elf.resize(64, 0);
    std::fs::write(&library, &elf).unwrap();
    let cases: [(&Path, i32, &[&str]); 5] = [
        (&text, 2, &["not an FMU", "not a zip archive"]),
        (&no_md, 2, &["not an FMU", "modelDescription.xml"]),
        (
            &win_only,
            2,
            &["no binary for this platform", "linux64", "win64"],
        ),
        (&library, 2, &["not an FMU", "shared library"]),
        (&broken, 1, &["cannot load the shared library"]),
    ];
    for (file, code, words) in cases {
        let o = run_fmu(file, &out, &[]);
        assert_eq!(
            o.status.code(),
            Some(code),
            "{}: {}",
            file.display(),
            stderr(&o)
        );
        let line = error_line(&o);
        for w in words {
            assert!(line.contains(w), "{}: {line}", file.display());
        }
        assert!(!line.ends_with("dlopen failed"), "{line}");
        assert!(!out.exists());
    }
    // The loader's own words, not just "dlopen failed".
    let line = error_line(&run_fmu(&broken, &out, &[]));
    let after = line.split("cannot load the shared library").nth(1).unwrap();
    assert!(after.contains("dlopen failed: "), "{line}");
}

#[test]
fn the_same_error_exits_with_the_same_code_in_simulate_and_run_fmu() {
    let dir = TestDir::new("codes");
    let fmu = package_into(&dir.0);
    let out = dir.path("x.csv");
    for (set, code, word) in [
        ("bearing.d_o=0.07", 2, "bearing.d_o"),
        ("bearing.Nb=0", 2, "bearing.Nb"),
        ("solver.step=1e-3", 1, "solver.step"),
    ] {
        let stop = if code == 1 { "0.05" } else { "0.002" };
        let dt = if code == 1 { "1e-3" } else { "1e-4" };
        // RK4 (the step is its own); the default dopri5 controls its step.
        let method = "solver.method=rk4";
        let native = simulate(
            out.to_str().unwrap(),
            stop,
            dt,
            &["--set", method, "--set", set],
        );
        let mut args = vec!["run-fmu", fmu.to_str().unwrap(), "--stop-time", stop];
        args.extend([
            "--output-interval",
            dt,
            "--out",
            out.to_str().unwrap(),
            "--set",
            method,
            "--set",
            set,
        ]);
        let via_fmu = bearing(&args);
        for (what, o) in [("simulate", &native), ("run-fmu", &via_fmu)] {
            assert_eq!(o.status.code(), Some(code), "{what} {set}: {}", stderr(o));
            let line = error_line(o);
            // A value is named by both; a failed run in each tool's words.
            assert!(code == 1 || line.contains(word), "{what} {set}: {line}");
        }
        assert!(error_line(&native).contains(word));
        assert!(!out.exists());
    }
}

#[test]
fn run_fmu_logs_read_like_text_and_filter_by_category() {
    let dir = TestDir::new("log");
    let fmu = package_into(&dir.0);
    let out = dir.path("x.csv");
    // Every message as `[category] text`, with the status only when it is not fmi2OK.
    let o = run_fmu(&fmu, &out, &["--log", "--set", "shaft.F_ext_x=1500"]);
    assert_success(&o);
    let err = stderr(&o);
    assert!(err.lines().any(|l| l.starts_with("[logEvents] ")), "{err}");
    assert!(!err.contains("[fmi2OK]"), "{err}");
    let o = run_fmu(
        &fmu,
        &out,
        &[
            "--log-categories",
            "logCalls,logEvents",
            "--set",
            "shaft.F_ext_x=1500",
        ],
    );
    assert_success(&o);
    let err = stderr(&o);
    let calls: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("[logCalls] "))
        .collect();
    assert!(
        calls
            .iter()
            .any(|l| l.starts_with("[logCalls] fmi2DoStep(")),
        "{err}"
    );
    assert!(
        calls
            .iter()
            .any(|l| l.starts_with("[logCalls] fmi2GetReal(")),
        "{err}"
    );
    assert!(err.lines().any(|l| l.starts_with("[logEvents] ")), "{err}");

    let o = run_fmu(
        &fmu,
        &out,
        &["--log-categories", "logEvents,logStatusWarning"],
    );
    assert_success(&o);
    let err = stderr(&o);
    assert!(err.lines().any(|l| l.starts_with("[logEvents] ")), "{err}");
    assert!(!err.contains("[logCalls]"), "{err}");

    let o = run_fmu(&fmu, &out, &["--log-categories", "logNope"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(error_line(&o).contains("logNope"));
}

#[test]
fn run_fmu_takes_the_config_file_simulate_takes() {
    let dir = TestDir::new("config");
    let fmu = package_into(&dir.0);
    let toml = dir.path("s.toml");
    std::fs::write(
        &toml,
        "[defect]\nkind = \"inner\"\nwidth = \"2 mm\"\n[shaft]\nspeed = \"1200 rpm\"\n",
    )
    .unwrap();
    let a = dir.path("fmu.csv");
    assert_success(&run_fmu(&fmu, &a, &["--config", toml.to_str().unwrap()]));
    let b = dir.path("native.csv");
    assert_success(&simulate(
        b.to_str().unwrap(),
        "0.002",
        "1e-4",
        &["--config", toml.to_str().unwrap()],
    ));
    let (a, b) = (std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
    assert!(a == b, "run-fmu --config and simulate --config differ");
    // The sidecar names the FMU and its GUID.
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path("fmu.json")).unwrap()).unwrap();
    assert_eq!(
        doc["fmu"]["guid"],
        bearing_fmu::fmu::model_description::guid()
    );
    let kind = doc["start_values"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == "defect.kind")
        .unwrap();
    assert_eq!(kind["item"], "inner");
}

#[test]
fn package_refuses_another_ball_count_and_a_library_that_does_not_match() {
    let dir = TestDir::new("nmax");
    let other = (N_MAX + 3).to_string();
    let o = Command::new(BIN)
        .args(["package", "--out-dir", dir.0.to_str().unwrap()])
        .env("BEARING_N_MAX", &other)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let line = error_line(&o);
    assert!(
        line.contains(&format!("BEARING_N_MAX={other}"))
            && line.contains(&format!("N_MAX = {N_MAX}"))
            && line.contains("cargo build"),
        "{line}"
    );
    assert!(dir.files().is_empty());
    // The same value as the build is fine, and the default profile directory does not depend
    // on the current directory.
    let o = Command::new(BIN)
        .current_dir(&dir.0)
        .args(["package", "--out-dir", "out"])
        .env("BEARING_N_MAX", N_MAX.to_string())
        .output()
        .unwrap();
    assert_success(&o);
    assert!(dir.path("out/DeepGrooveBallBearing.fmu").is_file());

    // A library that is not this build's: the importer's stub FMU (it wants another GUID).
    let lib_dir = dir.path("stub");
    std::fs::create_dir(&lib_dir).unwrap();
    let root = workspace_root();
    let cc = Command::new(std::env::var_os("CC").unwrap_or_else(|| "cc".into()))
        .args(["-std=c99", "-shared", "-fPIC", "-o"])
        .arg(lib_dir.join("libbearing_fmu.so"))
        .arg("-I")
        .arg(root.join("crates/fmi/c"))
        .arg(root.join("crates/fmi/src/importer/test_stub_fmu.c"))
        .arg("-lm")
        .output()
        .expect("a C compiler");
    assert!(
        cc.status.success(),
        "{}",
        String::from_utf8_lossy(&cc.stderr)
    );
    let package = |profile: &Path| {
        bearing(&[
            "package",
            "--profile-dir",
            profile.to_str().unwrap(),
            "--out-dir",
            dir.path("refused").to_str().unwrap(),
        ])
    };
    let o = package(&lib_dir);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let line = error_line(&o);
    assert!(
        line.contains("does not match") && line.contains("GUID"),
        "{line}"
    );
    // A file that is not a library at all.
    std::fs::write(lib_dir.join("libbearing_fmu.so"), "not a library").unwrap();
    let o = package(&lib_dir);
    assert_eq!(o.status.code(), Some(1));
    assert!(error_line(&o).contains("cannot be loaded"));
    assert!(!dir.path("refused").exists());
}

/// A minimal PE DLL header for x86-64.
fn fake_dll() -> Vec<u8> {
    let mut b = vec![0u8; 0x100];
    b[0..2].copy_from_slice(b"MZ");
    b[0x3c..0x40].copy_from_slice(&0x40u32.to_le_bytes());
    b[0x40..0x44].copy_from_slice(b"PE\0\0");
    b[0x44..0x46].copy_from_slice(&0x8664u16.to_le_bytes());
    b[0x56..0x58].copy_from_slice(&0x2022u16.to_le_bytes());
    b
}

/// A minimal 64-bit little-endian ELF shared object header for a machine.
fn fake_so(machine: u16) -> Vec<u8> {
    let mut b = vec![0u8; 64];
    b[0..4].copy_from_slice(b"\x7fELF");
    b[4] = 2;
    b[5] = 1;
    b[6] = 1;
    b[16..18].copy_from_slice(&3u16.to_le_bytes());
    b[18..20].copy_from_slice(&machine.to_le_bytes());
    b
}

/// A minimal thin Mach-O dylib header for arm64.
fn fake_dylib() -> Vec<u8> {
    let mut b = vec![0u8; 32];
    b[0..4].copy_from_slice(&[0xcf, 0xfa, 0xed, 0xfe]);
    b[4..8].copy_from_slice(&0x0100_000cu32.to_le_bytes());
    b[12..16].copy_from_slice(&6u32.to_le_bytes());
    b
}

fn package_with(dir: &TestDir, out: &str, extra: &[String]) -> std::process::Output {
    let profile_dir = Path::new(BIN).parent().unwrap();
    let mut args: Vec<String> = vec![
        "package".into(),
        "--profile-dir".into(),
        profile_dir.display().to_string(),
        "--out-dir".into(),
        dir.path(out).display().to_string(),
    ];
    args.extend_from_slice(extra);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    bearing(&args)
}

#[test]
fn package_merges_libraries_for_other_platforms_into_one_fmu() {
    let dir = TestDir::new("platforms");
    let files: [(&str, Vec<u8>); 3] = [
        ("bearing_fmu.dll", fake_dll()),
        ("libbearing_fmu.dylib", fake_dylib()),
        ("arm/libbearing_fmu.so", fake_so(183)),
    ];
    std::fs::create_dir(dir.path("arm")).unwrap();
    for (name, bytes) in &files {
        std::fs::write(dir.path(name), bytes).unwrap();
    }
    let add = |platform: &str, name: &str| {
        vec![
            "--add-binary".to_owned(),
            format!("{platform}={}", dir.path(name).display()),
        ]
    };
    let mut extra = add("win64", "bearing_fmu.dll");
    extra.extend(add("darwin64", "libbearing_fmu.dylib"));
    let o = package_with(&dir, "a", &extra);
    assert_success(&o);
    let fmu_a = PathBuf::from(String::from_utf8(o.stdout).unwrap().trim());
    // Merge that FMU with an aarch64 library into a third.
    let mut extra = add("aarch64-linux", "arm/libbearing_fmu.so");
    extra.extend(["--merge".to_owned(), fmu_a.display().to_string()]);
    let o = package_with(&dir, "b", &extra);
    assert_success(&o);
    let fmu_b = PathBuf::from(String::from_utf8(o.stdout).unwrap().trim());
    let e = entries(&fmu_b);
    let names: Vec<&str> = e.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "modelDescription.xml",
            "binaries/win64/DeepGrooveBallBearing.dll",
            "binaries/linux64/DeepGrooveBallBearing.so",
            "binaries/darwin64/DeepGrooveBallBearing.dylib",
            "binaries/aarch64-linux/DeepGrooveBallBearing.so",
            "documentation/index.html",
        ]
    );
    let local = bearing_fmu::fmu::package_spec()
        .find_cdylib(Path::new(BIN).parent().unwrap())
        .unwrap();
    let lib = std::fs::read(local).unwrap();
    assert_eq!(e[1].1, files[0].1);
    assert!(e[2].1 == lib, "the local build's library");
    assert_eq!(e[3].1, files[1].1);
    assert_eq!(e[4].1, files[2].1);
    // The merged FMU still runs here.
    let out = dir.path("run.csv");
    assert_success(&run_fmu(&fmu_b, &out, &[]));

    // Refused: a wrong format, a wrong machine, an unknown platform, a wrong name, another
    // model's FMU. Nothing is written.
    let md = entries(&fmu_a)
        .into_iter()
        .find(|(n, _)| n == "modelDescription.xml")
        .unwrap()
        .1;
    let foreign_md = String::from_utf8(md).unwrap().replace(
        &bearing_fmu::fmu::model_description::guid(),
        "{another-guid}",
    );
    let foreign = dir.path("foreign.fmu");
    zip_with(&foreign, &[("modelDescription.xml", foreign_md.as_bytes())]);
    std::fs::write(dir.path("DeepGrooveBallBearing.dll"), fake_so(62)).unwrap();
    std::fs::create_dir(dir.path("x86")).unwrap();
    std::fs::write(dir.path("x86/libbearing_fmu.so"), fake_so(62)).unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (add("win64", "DeepGrooveBallBearing.dll"), "PE DLL"),
        (add("aarch64-linux", "x86/libbearing_fmu.so"), "AArch64"),
        (add("linux64", "arm/libbearing_fmu.so"), "x86-64"),
        (add("amiga", "bearing_fmu.dll"), "unknown platform"),
        (add("darwin64", "bearing_fmu.dll"), "must be named"),
        (
            vec!["--merge".into(), foreign.display().to_string()],
            "GUID",
        ),
    ];
    for (extra, word) in cases {
        let o = package_with(&dir, "refused", &extra);
        assert_ne!(o.status.code(), Some(0), "{extra:?}");
        let line = error_line(&o);
        assert!(line.contains(word), "{extra:?}: {line}");
        assert!(!dir
            .path("refused")
            .join("DeepGrooveBallBearing.fmu")
            .exists());
    }
}

#[test]
fn package_writes_the_rotor_fmu_and_both_with_model_all() {
    let lib = rotor_library();
    let dir = TestDir::new("rotor");
    let o = package_with(&dir, "a", &["--model".into(), "JeffcottRotor".into()]);
    assert_success(&o);
    let fmu = PathBuf::from(String::from_utf8(o.stdout).unwrap().trim());
    assert_eq!(fmu, dir.path("a/JeffcottRotor.fmu"));
    let e = entries(&fmu);
    let names: Vec<&str> = e.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "modelDescription.xml",
            "binaries/linux64/JeffcottRotor.so",
            "documentation/index.html"
        ]
    );
    assert_eq!(e[0].1, rotor_fmu::info().model_description_xml().as_bytes());
    assert!(e[1].1 == std::fs::read(&lib).unwrap(), "the built library");
    assert_eq!(e[2].1, rotor_fmu::documentation::index_html().as_bytes());

    flexrotor_library();
    let o = package_with(&dir, "b", &["--model".into(), "all".into()]);
    assert_success(&o);
    let lines: Vec<PathBuf> = String::from_utf8(o.stdout)
        .unwrap()
        .lines()
        .map(PathBuf::from)
        .collect();
    assert_eq!(
        lines,
        [
            dir.path("b/DeepGrooveBallBearing.fmu"),
            dir.path("b/JeffcottRotor.fmu"),
            dir.path("b/FlexibleRotor.fmu")
        ]
    );
    // The rotor FMU runs through the importer like the bearing's.
    let out = dir.path("rotor.csv");
    assert_success(&run_fmu(&lines[1], &out, &[]));
    let csv = std::fs::read_to_string(&out).unwrap();
    assert!(csv.starts_with("time,journal.x,journal.y,journal.vx,journal.vy,rotor.angle,"));

    // Another model's library under the rotor's name is refused (its GUID is not the rotor's).
    let stub = dir.path("stub");
    std::fs::create_dir(&stub).unwrap();
    let bearing_lib = bearing_fmu::fmu::package_spec()
        .find_cdylib(Path::new(BIN).parent().unwrap())
        .unwrap();
    std::fs::copy(bearing_lib, stub.join("libjeffcott_rotor.so")).unwrap();
    let o = bearing(&[
        "package",
        "--model",
        "JeffcottRotor",
        "--profile-dir",
        stub.to_str().unwrap(),
        "--out-dir",
        dir.path("refused").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let line = error_line(&o);
    assert!(
        line.contains("does not match") && line.contains("rotor-fmu-cdylib"),
        "{line}"
    );
    // --add-binary and --merge name one model's libraries.
    let o = package_with(
        &dir,
        "refused",
        &[
            "--model".into(),
            "all".into(),
            "--merge".into(),
            fmu.display().to_string(),
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(error_line(&o).contains("one model's libraries"));
    assert!(!dir.path("refused").exists());
}
