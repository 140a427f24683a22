//! Long runs through the FMU's shared library, and what happens when a solution cannot go on.
//!
//! - `sixty_seconds_with_the_large_inner_defect_at_the_largest_clearance_stay_finite`: 60 s of
//!   simulated time with the large inner-race defect (defect.kind = inner, defect.width = 2 mm)
//!   at the largest clearance of the study (bearing.Pd = 60 um), stepped as fmpy steps it
//!   (communication points k * 1e-3 s, 60,000 steps): every step returns fmi2OK, and every
//!   output (Real, Integer, Boolean) at every 1e-3 s point is finite and within physical
//!   bounds; the defect is engaged periodically throughout. This needs 1e7 internal RK4 steps,
//!   so it runs the release cdylib: the one of this build when the test itself is built in
//!   release, else target/release/libbearing_fmu.so (scripts/test.sh runs `cargo build
//!   --release` before `cargo test`, so it is current there); when that is missing the test
//!   fails with instructions. Measured: 7-10 s on 2 shared cores (an unoptimised cdylib would
//!   take minutes).
//! - `a_solution_that_becomes_non_finite_is_discarded_with_a_logged_reason`: with
//!   solver.step = 1e-3 (far beyond the RK4 stability limit of the contact modes) the solution
//!   overflows after some steps: that fmi2DoStep returns fmi2Discard, a logged message says why,
//!   the outputs still read the last valid (finite, unchanged) values, fmi2LastSuccessfulTime is
//!   the last good communication point, fmi2GetBooleanStatus(fmi2Terminated) is true, further
//!   steps are refused and the instance terminates and resets normally. Runtime: well under 1 s.

mod support;

use std::path::PathBuf;
use std::sync::OnceLock;
use std::time::Instant;

use bearing_fmu::fmu::variables::{variables, VarType, Variable};
use fmi::bindings::{fmi2LastSuccessfulTime, fmi2Terminated};
use fmi::importer::{Fmu, Instance, InstanceOptions, Status};
use support::{show, vr};

const LIBRARY: &str = "libbearing_fmu.so";

/// The release cdylib: this build's when the test is a release build, else
/// target/release/libbearing_fmu.so.
fn release_fmu() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| {
        let exe = std::env::current_exe().expect("the test binary's path");
        let profile = exe
            .parent()
            .and_then(|d| d.parent())
            .expect("target/<profile>");
        let path = if profile.file_name().is_some_and(|n| n == "release") {
            support::cdylib()
        } else {
            let release = profile.with_file_name("release");
            let candidates: Vec<PathBuf> =
                vec![release.join(LIBRARY), release.join("deps").join(LIBRARY)];
            candidates
                .iter()
                .find(|p| p.is_file())
                .cloned()
                .unwrap_or_else(|| {
                    panic!(
                    "the long run needs the release cdylib (1e7 RK4 steps; a debug build takes \
                     minutes) and none of {candidates:?} exists: run `cargo build --release --lib` \
                     first (scripts/test.sh does), or run this test with `cargo test --release --test \
                     long_run`. Note that a target/release library older than the \
                     sources is used as it is."
                )
                })
        };
        Fmu::from_library(&path, Some(support::model_description()))
            .unwrap_or_else(|e| panic!("cannot load {}: {e}", path.display()))
    })
}

fn new_instance(name: &str, logging_on: bool) -> Instance {
    release_fmu()
        .instantiate(
            name,
            &InstanceOptions {
                logging_on,
                ..InstanceOptions::default()
            },
        )
        .unwrap_or_else(|e| panic!("fmi2Instantiate({name}): {e}"))
}

#[track_caller]
fn ok(s: Status, what: &str, inst: &Instance) {
    assert_eq!(
        s,
        Status::Ok,
        "{what}; the FMU logged:\n{}",
        show(&inst.log())
    );
}

fn large_inner_defect_at_largest_clearance(inst: &mut Instance) {
    ok(
        inst.set_integer(&[vr("defect.kind")], &[3]).unwrap(),
        "defect.kind = inner",
        inst,
    );
    let s = inst
        .set_real(&[vr("defect.width"), vr("bearing.Pd")], &[2e-3, 60e-6])
        .unwrap();
    ok(s, "defect.width = 2 mm, bearing.Pd = 60 um", inst);
}

/// The computed variables (outputs and calculated parameters) by base type.
struct Readout {
    reals: Vec<&'static Variable>,
    ints: Vec<&'static Variable>,
    bools: Vec<&'static Variable>,
}

impl Readout {
    fn new() -> Readout {
        let computed = || variables().iter().filter(|v| !v.is_settable());
        Readout {
            reals: computed().filter(|v| v.ty == VarType::Real).collect(),
            ints: computed()
                .filter(|v| matches!(v.ty, VarType::Integer | VarType::Choice(_)))
                .collect(),
            bools: computed().filter(|v| v.ty == VarType::Boolean).collect(),
        }
    }

    fn refs(vars: &[&Variable]) -> Vec<u32> {
        vars.iter().map(|v| v.value_reference).collect()
    }

    fn read(&self, inst: &mut Instance) -> (Vec<f64>, Vec<i32>, Vec<bool>) {
        let mut x = vec![f64::NAN; self.reals.len()];
        ok(
            inst.get_real(&Self::refs(&self.reals), &mut x).unwrap(),
            "fmi2GetReal",
            inst,
        );
        let mut n = vec![i32::MIN; self.ints.len()];
        ok(
            inst.get_integer(&Self::refs(&self.ints), &mut n).unwrap(),
            "fmi2GetInteger",
            inst,
        );
        let mut b = vec![false; self.bools.len()];
        ok(
            inst.get_boolean(&Self::refs(&self.bools), &mut b).unwrap(),
            "fmi2GetBoolean",
            inst,
        );
        (x, n, b)
    }
}

fn index(vars: &[&Variable], name: &str) -> usize {
    vars.iter()
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("no output {name}"))
}

#[test]
fn sixty_seconds_with_the_large_inner_defect_at_the_largest_clearance_stay_finite() {
    const H: f64 = 1e-3;
    const STEPS: usize = 60_000;
    let started = Instant::now();
    let mut inst = new_instance("long-run", false);
    large_inner_defect_at_largest_clearance(&mut inst);
    ok(
        inst.setup_experiment(None, 0.0, Some(STEPS as f64 * H))
            .unwrap(),
        "setup",
        &inst,
    );
    ok(inst.enter_initialization_mode().unwrap(), "enter", &inst);
    ok(inst.exit_initialization_mode().unwrap(), "exit", &inst);
    let out = Readout::new();
    let (xs, xh, q) = (
        index(&out.reals, "shaft.x"),
        index(&out.reals, "housing.x"),
        index(&out.reals, "bearing.Q_max"),
    );
    let (ys, yh) = (index(&out.reals, "shaft.y"), index(&out.reals, "housing.y"));
    let nb = 9;
    let mut max_rel = 0.0f64; // largest shaft-housing displacement
    let mut max_q = 0.0f64;
    let mut engaged_steps = 0usize;
    let mut engaged_per_10s = [0usize; 6];
    let mut loaded = (i32::MAX, i32::MIN);
    for k in 0..STEPS {
        let t = k as f64 * H;
        let s = inst.do_step(t, H).unwrap();
        assert_eq!(
            s,
            Status::Ok,
            "fmi2DoStep({t}, {H}) returned {s}; the FMU logged:\n{}",
            show(&inst.log())
        );
        let (x, n, b) = out.read(&mut inst);
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            panic!("at t = {} s, {} = {}", t + H, out.reals[i].name, x[i]);
        }
        let rel = (x[xs] - x[xh]).hypot(x[ys] - x[yh]);
        max_rel = max_rel.max(rel);
        max_q = max_q.max(x[q]);
        let n_loaded = n[index(&out.ints, "bearing.n_loaded")];
        assert!(
            (0..=nb).contains(&n_loaded),
            "at t = {} s, bearing.n_loaded = {n_loaded}",
            t + H
        );
        loaded = (loaded.0.min(n_loaded), loaded.1.max(n_loaded));
        if b[index(&out.bools, "defect.engaged")] {
            engaged_steps += 1;
            engaged_per_10s[k * 6 / STEPS] += 1;
        }
    }
    let (st, t_end) = inst.get_real_status(fmi2LastSuccessfulTime).unwrap();
    ok(st, "fmi2GetRealStatus", &inst);
    assert!((t_end - 60.0).abs() < 1e-9, "the run ended at {t_end} s");
    ok(inst.terminate().unwrap(), "fmi2Terminate", &inst);
    let elapsed = started.elapsed().as_secs_f64();
    eprintln!(
        "long run: 60 s simulated ({STEPS} steps of 1 ms, inner defect 2 mm, Pd 60 um) in \
         {elapsed:.1} s: largest shaft-housing displacement {:.2} um, largest ball load {max_q:.0} \
         N, {loaded:?} balls loaded, defect engaged at {engaged_steps} of {STEPS} points \
         (per 10 s: {engaged_per_10s:?})",
        max_rel * 1e6
    );
    // Physical bounds: the shaft stays within the clearance plus the Hertz deflection (tens of
    // micrometres), and the ball loads stay of the order of the 1 kN load.
    assert!(
        max_rel < 200e-6,
        "the shaft moved {max_rel} m from the housing"
    );
    assert!(max_q > 100.0 && max_q < 2e4, "largest ball load {max_q} N");
    assert!(loaded.1 >= 1, "no ball was ever loaded");
    // The defect stays active through the whole run.
    assert!(
        engaged_per_10s.iter().all(|&n| n > 0),
        "defect engagement per 10 s: {engaged_per_10s:?}"
    );
}

#[test]
fn a_solution_that_becomes_non_finite_is_discarded_with_a_logged_reason() {
    const H: f64 = 1e-3;
    let mut inst = new_instance("blow-up", true);
    large_inner_defect_at_largest_clearance(&mut inst);
    // RK4 at its largest step is unstable on the contact; the default dopri5 is not.
    ok(
        inst.set_integer(&[vr("solver.method")], &[1]).unwrap(),
        "solver.method = rk4",
        &inst,
    );
    ok(
        inst.set_real(&[vr("solver.step")], &[1e-3]).unwrap(),
        "solver.step = 1e-3",
        &inst,
    );
    ok(
        inst.setup_experiment(None, 0.0, None).unwrap(),
        "setup",
        &inst,
    );
    ok(inst.enter_initialization_mode().unwrap(), "enter", &inst);
    ok(inst.exit_initialization_mode().unwrap(), "exit", &inst);
    let out = Readout::new();
    let mut last = out.read(&mut inst);
    let mut k = 0usize;
    let status = loop {
        assert!(
            k < 100_000,
            "no blow-up within 100 s with solver.step = 1e-3"
        );
        inst.take_log();
        let s = inst.do_step(k as f64 * H, H).unwrap();
        if s != Status::Ok {
            break s;
        }
        last = out.read(&mut inst);
        assert!(
            last.0.iter().all(|v| v.is_finite()),
            "after an fmi2OK step at t = {} s the outputs are not all finite: {:?}",
            (k + 1) as f64 * H,
            last.0
        );
        k += 1;
    };
    let log = inst.take_log();
    assert_eq!(
        status,
        Status::Discard,
        "the failing step returned {status}:\n{}",
        show(&log)
    );
    // The reason is logged whatever the debug-logging settings, with the status fmi2Warning
    // (hosts such as libcosim hide messages of status fmi2Discard).
    let reason = log
        .iter()
        .find(|r| r.status == Status::Warning && r.message.contains("fmi2DoStep"))
        .unwrap_or_else(|| panic!("no logged reason for the discarded step:\n{}", show(&log)));
    assert!(
        // The blow-up is caught at its onset as a state no bearing reaches (a ball load beyond
        // 8 x the static capacity's), naming the solver step as the likely cause.
        reason.message.contains("no real bearing gets there")
            && reason.message.contains("solver.step = 0.001 s")
            && reason.message.contains("discarded"),
        "the logged reason does not say that the solution blew up: {}",
        reason.message
    );
    // The outputs are those of the last valid point, unchanged and finite (not NaN).
    let now = out.read(&mut inst);
    assert!(
        now.0.iter().all(|v| v.is_finite()),
        "outputs after the discard: {:?}",
        now.0
    );
    let same = now
        .0
        .iter()
        .zip(&last.0)
        .all(|(a, b)| a.to_bits() == b.to_bits())
        && now.1 == last.1
        && now.2 == last.2;
    assert!(same, "the outputs changed with the discarded step");
    let (s, t) = inst.get_real_status(fmi2LastSuccessfulTime).unwrap();
    ok(s, "fmi2GetRealStatus(fmi2LastSuccessfulTime)", &inst);
    assert_eq!(t, k as f64 * H, "fmi2LastSuccessfulTime after the discard");
    let (s, terminated) = inst.get_boolean_status(fmi2Terminated).unwrap();
    ok(s, "fmi2GetBooleanStatus(fmi2Terminated)", &inst);
    assert!(terminated, "fmi2Terminated is false after the discard");
    // No further step (stepFailed), but the instance terminates, resets and runs again.
    assert_eq!(inst.do_step(t, H).unwrap(), Status::Error);
    ok(inst.terminate().unwrap(), "fmi2Terminate", &inst);
    ok(inst.reset().unwrap(), "fmi2Reset", &inst);
    let (s, terminated) = {
        ok(
            inst.setup_experiment(None, 0.0, None).unwrap(),
            "setup",
            &inst,
        );
        ok(inst.enter_initialization_mode().unwrap(), "enter", &inst);
        ok(inst.exit_initialization_mode().unwrap(), "exit", &inst);
        ok(
            inst.do_step(0.0, H).unwrap(),
            "fmi2DoStep after reset",
            &inst,
        );
        inst.get_boolean_status(fmi2Terminated).unwrap()
    };
    ok(s, "fmi2GetBooleanStatus", &inst);
    assert!(!terminated, "fmi2Terminated is still true after fmi2Reset");
    eprintln!(
        "blow-up: fmi2DoStep({:e}, {H}) discarded after {k} good steps; reason: {}",
        k as f64 * H,
        reason.message
    );
}
