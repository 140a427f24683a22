//! Shared helpers of the FMI conformance tests (`tests/fmi_state_machine.rs`,
//! `tests/fmi_conformance.rs`): the cdylib of this build loaded through the crate's own importer,
//! instances driven to each reachable state of the Co-Simulation state machine, and log checks.
//!
//! The cdylib is the one cargo built for this test run: `target/<profile>/deps/libbearing_fmu.so`
//! next to the test binary, else `target/<profile>/libbearing_fmu.so`; if neither exists it runs
//! `cargo build --lib` (with `--release` for the release profile), as tests/exported_symbols.rs
//! does.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use bearing_fmu::fmu::variables::by_name;
use fmi::importer::{Fmu, Instance, InstanceOptions, LogRecord, ModelDescription, Status};

const LIBRARY: &str = "libbearing_fmu.so";

/// The 34 common and Co-Simulation functions of FMI 2.0 (the standard's list, written here
/// independently of the crate's importer).
pub const FMI2_FUNCTIONS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// `target/<profile>` of this test binary (`target/<profile>/deps/<test>-<hash>`).
fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("the test binary's path");
    let deps = exe
        .parent()
        .expect("the test binary is in target/<profile>/deps");
    deps.parent().expect("target/<profile>").to_path_buf()
}

/// The cdylib of this build, built with `cargo build --lib` if it is missing.
pub fn cdylib() -> PathBuf {
    let profile = profile_dir();
    let candidates = [profile.join("deps").join(LIBRARY), profile.join(LIBRARY)];
    if let Some(found) = candidates.iter().find(|p| p.is_file()) {
        return found.clone();
    }
    let release = profile.file_name().is_some_and(|n| n == "release");
    let mut cargo = Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()));
    cargo
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["build", "--lib", "-p", "bearing-fmu"]);
    if release {
        cargo.arg("--release");
    }
    if let Some(target) = profile.parent() {
        cargo.env("CARGO_TARGET_DIR", target);
    }
    let status = cargo.status().expect("run cargo build --lib");
    assert!(status.success(), "cargo build --lib failed");
    candidates
        .iter()
        .find(|p| p.is_file())
        .unwrap_or_else(|| panic!("{LIBRARY} not found after cargo build --lib: {candidates:?}"))
        .clone()
}

/// The committed model description (its GUID is the one the FMU accepts).
pub fn model_description() -> ModelDescription {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("modelDescription/modelDescription.xml");
    ModelDescription::from_file(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

/// The FMU of this build, loaded once per test binary.
pub fn fmu() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| {
        let lib = cdylib();
        Fmu::from_library(&lib, Some(model_description()))
            .unwrap_or_else(|e| panic!("cannot load {}: {e}", lib.display()))
    })
}

/// The GUID of the model description.
pub fn guid() -> String {
    fmu()
        .model_description()
        .expect("loaded with one")
        .guid
        .clone()
}

/// The value reference of a variable of the table.
pub fn vr(name: &str) -> u32 {
    by_name(name)
        .unwrap_or_else(|| panic!("no variable {name} in the table"))
        .value_reference
}

/// A new Co-Simulation instance (loggingOn as given; errors are logged regardless).
pub fn instance_with(name: &str, logging_on: bool) -> Instance {
    fmu()
        .instantiate(
            name,
            &InstanceOptions {
                logging_on,
                ..InstanceOptions::default()
            },
        )
        .unwrap_or_else(|e| panic!("fmi2Instantiate({name:?}): {e}"))
}

/// A new instance with loggingOn = false.
pub fn instance(name: &str) -> Instance {
    instance_with(name, false)
}

/// The messages of `log`, one per line, for assertion texts.
pub fn show(log: &[LogRecord]) -> String {
    log.iter()
        .map(|r| format!("  {r}"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Whether some record with `status` contains every one of `parts`.
pub fn logged(log: &[LogRecord], status: Status, parts: &[&str]) -> bool {
    log.iter()
        .any(|r| r.status == status && parts.iter().all(|p| r.message.contains(p)))
}

/// Asserts that an error message containing every one of `parts` was logged.
#[track_caller]
pub fn assert_error_logged(log: &[LogRecord], parts: &[&str]) {
    assert!(
        logged(log, Status::Error, parts),
        "no fmi2Error message containing {parts:?}; the FMU logged:\n{}",
        show(log)
    );
}

/// The reachable states of the FMI 2.0 Co-Simulation state machine. `StepInProgress` and
/// `StepCanceled` are not reachable: this FMU's `fmi2DoStep` is synchronous and never returns
/// `fmi2Pending`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    /// After `fmi2Fatal` (reached through the panic hook of debug builds).
    Fatal,
}

impl State {
    /// The states the tests can reach in this build.
    pub fn reachable() -> &'static [State] {
        if cfg!(debug_assertions) {
            &[
                State::Instantiated,
                State::InitializationMode,
                State::StepComplete,
                State::StepFailed,
                State::Terminated,
                State::Fatal,
            ]
        } else {
            &[
                State::Instantiated,
                State::InitializationMode,
                State::StepComplete,
                State::StepFailed,
                State::Terminated,
            ]
        }
    }
}

/// The value reference that panics inside fmi2SetReal in debug builds
/// (`fmi::export::PANIC_TEST_VR`).
pub const PANIC_TEST_VR: u32 = fmi::export::PANIC_TEST_VR;

#[track_caller]
fn ok(what: &str, status: fmi::importer::Status, inst: &Instance) {
    assert_eq!(
        status,
        Status::Ok,
        "{what} while driving {} to its state; the FMU logged:\n{}",
        inst.name(),
        show(&inst.log())
    );
}

/// Makes the next fmi2DoStep fail: RK4 (solver.method = 1) at its largest internal step
/// (1e-3 s) is far beyond the stability limit of the contact and housing modes, so the solution
/// overflows to a non-finite value within one communication step and fmi2DoStep returns
/// fmi2Discard. (The default dopri5 controls its step and does not blow up.)
pub fn configure_blow_up(inst: &mut Instance) {
    let s = inst
        .set_integer(&[vr("solver.method")], &[1])
        .expect("importer");
    ok("fmi2SetInteger(solver.method = rk4)", s, inst);
    let s = inst
        .set_real(&[vr("solver.step")], &[1e-3])
        .expect("importer");
    ok("fmi2SetReal(solver.step = 1e-3)", s, inst);
}

/// The communication step that blows up after [`configure_blow_up`].
pub const BLOW_UP_STEP: f64 = 1.0;

/// Drives a fresh instance to `state` with ordinary calls (no stop time, start 0).
pub fn drive(inst: &mut Instance, state: State) {
    if state == State::Instantiated {
        return;
    }
    if state == State::Fatal {
        if cfg!(not(debug_assertions)) {
            panic!("Fatal is reachable in debug builds only (the panic hook)");
        }
        let s = inst.set_real(&[PANIC_TEST_VR], &[0.0]).expect("importer");
        assert_eq!(s, Status::Fatal, "the panic hook:\n{}", show(&inst.log()));
        return;
    }
    if state == State::StepFailed {
        configure_blow_up(inst);
    }
    let s = inst.setup_experiment(None, 0.0, None).expect("importer");
    ok("fmi2SetupExperiment", s, inst);
    let s = inst.enter_initialization_mode().expect("importer");
    ok("fmi2EnterInitializationMode", s, inst);
    if state == State::InitializationMode {
        return;
    }
    let s = inst.exit_initialization_mode().expect("importer");
    ok("fmi2ExitInitializationMode", s, inst);
    match state {
        State::StepComplete => {}
        State::StepFailed => {
            let s = inst.do_step(0.0, BLOW_UP_STEP).expect("importer");
            assert_eq!(
                s,
                Status::Discard,
                "a step with solver.step = 1e-3 must be discarded; the FMU logged:\n{}",
                show(&inst.log())
            );
        }
        State::Terminated => {
            let s = inst.terminate().expect("importer");
            ok("fmi2Terminate", s, inst);
        }
        _ => unreachable!(),
    }
}

/// A fresh instance in `state`, its log cleared.
pub fn instance_in(name: &str, state: State) -> Instance {
    let mut inst = instance(name);
    drive(&mut inst, state);
    inst.take_log();
    inst
}
