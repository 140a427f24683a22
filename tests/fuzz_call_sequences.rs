//! Call-sequence fuzzing of the FMU's shared library through the importer's raw function
//! pointers: random sequences of FMI calls with random arguments (NULL pointers, NaN, +-inf,
//! huge, tiny, zero and negative step sizes and times, unknown and wrong-type value references,
//! calls in the wrong state, random FMU-state operations including altered and truncated
//! serialized buffers, unknown log categories, NULL components).
//!
//! For every call the test knows, from its own model of the FMI 2.0 Co-Simulation state machine
//! (written here from the standard's table, independently of `crates/fmi/src/export/state_machine.rs`), which
//! statuses the standard allows:
//! - a call outside its states returns exactly `fmi2Error` (never OK) and changes nothing;
//! - a call with an argument the standard or fmi.md rules out (NULL where data is needed, an
//!   unknown value reference, a non-finite Real, a step size <= 0, a communication point that is
//!   not the FMU's time, a step past the stop time, a parameter set after initialization, a
//!   size too small for the serialized state, an altered buffer, ...) returns exactly
//!   `fmi2Error`;
//! - otherwise the status is one of those the function can answer (e.g. fmi2DoStep: OK or
//!   Discard; fmi2GetRealStatus(fmi2DoStepStatus): Discard);
//! - never `fmi2Pending` (canRunAsynchronuously is false) and never `fmi2Fatal` (the debug panic
//!   hook is never used here: its value reference is excluded from the random ones);
//! - every `fmi2Error` of a live instance comes with a logged error message.
//!
//! At the end of each sequence the instance is either freed at once, or reset (which must
//! succeed in every state reached) and reused for a short normal simulation whose outputs must
//! equal, bit for bit, those of a fresh instance.
//!
//! Size and runtime: PROPTEST_CASES sequences (default 2,000, the CI size), each of 0..=3
//! plausible settings, usually a boot to stepComplete, then 1..=40 random operations (about 39
//! FMI calls per sequence counting the macro operations and the helper queries); the test
//! prints the totals. Measured on 2 shared cores: about 77,000 FMI calls in 2.3 s in release,
//! 6.8 s in the dev profile `cargo test` uses. A longer run (same checks):
//!
//!     PROPTEST_CASES=20000 cargo test --release --test fuzz_call_sequences -- --nocapture
//!
//! A failing case is shrunk and saved to proptest-regressions/fuzz_call_sequences.txt, which is
//! replayed first on the next run.
//!
//! Known bug kept out of the random sequences (see
//! `a_step_at_a_large_time_returns_instead_of_looping_forever` below): when `t + solver.step ==
//! t` in floating point (FMU time above about 3e10 s with the default 6 us step), fmi2DoStep
//! never returns. The fuzzer still draws such times, but skips (and counts) any step that would
//! hit that loop, and also skips steps that would legitimately need more internal steps than
//! its budget (a huge step without a stop time is a valid request for a very long computation).

mod support;

use std::collections::BTreeMap;
use std::ffi::{c_char, CString};
use std::ptr::{null, null_mut};
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};

use bearing_fmu::fmu::variables::{by_value_reference, variables, Causality, VarType};
use fmi::bindings::{
    fmi2Boolean, fmi2Byte, fmi2FMUstate, fmi2Integer, fmi2LastSuccessfulTime, fmi2Status,
    fmi2StatusKind, fmi2String, fmi2Terminated,
};
use fmi::importer::{Instance, LogRecord, Status};
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, TestCaseError, TestRunner};
use support::{instance, instance_with, show, vr, PANIC_TEST_VR};

const DEFAULT_CASES: u32 = 2000;
/// FMU-state handles a sequence juggles.
const SLOTS: usize = 3;
/// Internal RK4 steps a sequence may ask for in total (a few tens of ms in release).
const STEP_BUDGET: f64 = 60_000.0;
/// Internal RK4 steps one fmi2DoStep may ask for.
const STEP_BUDGET_ONE: f64 = 20_000.0;

// ---------------------------------------------------------------------------------------------
// The model of the state machine
// ---------------------------------------------------------------------------------------------

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum St {
    Instantiated,
    InitMode,
    StepComplete,
    StepFailed,
    Terminated,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum F {
    SetDebugLogging,
    SetupExperiment,
    EnterInit,
    ExitInit,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedSize,
    Serialize,
    Deserialize,
    DirectionalDerivative,
    SetInputDerivatives,
    GetOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
    NullComponent,
}

/// The standard's table (fmi.md "Allowed states"), for the states this FMU can reach.
fn allowed(f: F, s: St) -> bool {
    use St::*;
    match f {
        F::SetDebugLogging
        | F::Reset
        | F::GetFmuState
        | F::SetFmuState
        | F::FreeFmuState
        | F::SerializedSize
        | F::Serialize
        | F::Deserialize => true,
        F::SetupExperiment | F::EnterInit => s == Instantiated,
        F::ExitInit => s == InitMode,
        F::Terminate => matches!(s, StepComplete | StepFailed),
        F::GetReal
        | F::GetInteger
        | F::GetBoolean
        | F::GetString
        | F::GetOutputDerivatives
        | F::DirectionalDerivative => {
            matches!(s, InitMode | StepComplete | StepFailed | Terminated)
        }
        F::SetReal | F::SetInteger | F::SetBoolean | F::SetString | F::SetInputDerivatives => {
            matches!(s, Instantiated | InitMode | StepComplete)
        }
        F::DoStep => s == StepComplete,
        // Only in stepInProgress, which a synchronous FMU never enters.
        F::CancelStep => false,
        F::GetStatus
        | F::GetRealStatus
        | F::GetIntegerStatus
        | F::GetBooleanStatus
        | F::GetStringStatus => matches!(s, StepComplete | StepFailed | Terminated),
        F::NullComponent => true,
    }
}

/// What an FMU state (a handle or a serialized buffer) restores.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Meta {
    st: St,
    stop: Option<f64>,
    terminated: bool,
}

// ---------------------------------------------------------------------------------------------
// The operations and their random arguments
// ---------------------------------------------------------------------------------------------

/// A value reference: a row of the table (by index) or one that is not in it.
#[derive(Debug, Clone, Copy)]
enum VrPick {
    Known(usize),
    Unknown(u32),
}

impl VrPick {
    fn resolve(self) -> u32 {
        match self {
            VrPick::Known(i) => variables()[i % variables().len()].value_reference,
            VrPick::Unknown(v) => v,
        }
    }
}

#[derive(Debug, Clone, Copy)]
enum RealPick {
    Start,
    Scaled(f64),
    Min,
    Max,
    Wild(f64),
}

#[derive(Debug, Clone, Copy)]
enum IntPick {
    Start,
    Small(i32),
    Wild(i32),
}

/// Which array pointer is NULL (with `n` > 0 the call must fail; with `n` = 0 NULL is fine).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Nulls {
    None,
    Refs,
    Values,
    EmptyAndNull,
}

#[derive(Debug, Clone, Copy)]
enum TimeArg {
    Now,
    Ulps(i8),
    Offset(f64),
    Abs(f64),
}

#[derive(Debug, Clone)]
enum BufPick {
    Saved(usize),
    Flip { buf: usize, pos: usize, xor: u8 },
    Truncate { buf: usize, len: usize },
    Extend { buf: usize, extra: Vec<u8> },
    Random(Vec<u8>),
    Empty,
    NullWithSize(usize),
}

#[derive(Debug, Clone, Copy)]
enum SizePick {
    Exact,
    Smaller(usize),
    Larger(usize),
}

#[derive(Debug, Clone, Copy)]
enum CatPick {
    Known(usize),
    Unknown,
    Null,
}

#[derive(Debug, Clone)]
enum Op {
    /// fmi2SetupExperiment + fmi2EnterInitializationMode + fmi2ExitInitializationMode, each
    /// checked on its own (so that sequences often get past initialization).
    Boot {
        stop: Option<f64>,
    },
    SetupExperiment {
        tol: Option<f64>,
        start: f64,
        stop: Option<f64>,
    },
    EnterInit,
    ExitInit,
    Terminate,
    Reset,
    DoStep {
        t: TimeArg,
        h: f64,
        no_prior: fmi2Boolean,
    },
    SetReal {
        items: Vec<(VrPick, RealPick)>,
        nulls: Nulls,
    },
    SetInteger {
        items: Vec<(VrPick, IntPick)>,
        nulls: Nulls,
    },
    SetBoolean {
        items: Vec<(VrPick, i32)>,
        nulls: Nulls,
    },
    SetString {
        items: Vec<(VrPick, Option<String>)>,
        nulls: Nulls,
    },
    Get {
        f: F,
        vrs: Vec<VrPick>,
        nulls: Nulls,
    },
    GetState {
        slot: usize,
        null: bool,
    },
    /// fmi2GetFMUstate into a slot, then fmi2SerializeFMUstate of it (a valid buffer for the
    /// pool), each checked on its own.
    Snapshot {
        slot: usize,
    },
    SetState {
        slot: Option<usize>,
    },
    FreeState {
        slot: usize,
        null: bool,
    },
    StateSize {
        slot: Option<usize>,
        null: bool,
    },
    Serialize {
        slot: Option<usize>,
        size: SizePick,
        null: bool,
    },
    Deserialize {
        buf: BufPick,
        slot: usize,
        null: bool,
    },
    SetDebugLogging {
        on: bool,
        cats: Vec<CatPick>,
        null: bool,
    },
    Status {
        f: F,
        kind: fmi2StatusKind,
        null: bool,
    },
    CancelStep,
    Derivative {
        f: F,
        n: usize,
        null: bool,
    },
    /// fmi2SetRealInputDerivatives: `n` times one of [`INPUT_DERIVATIVES`].
    InputDerivatives {
        pick: usize,
        n: usize,
        null: bool,
    },
    NullComponent {
        which: u8,
    },
}

#[derive(Debug, Clone)]
struct Case {
    logging_on: bool,
    ops: Vec<Op>,
    /// Reset and reuse at the end (else free at once).
    reuse: bool,
}

fn real_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => prop::sample::select(vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::NAN,
            -f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            -f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            1e-300,
            1e300,
        ]),
        2 => -1e3..1e3f64,
        1 => proptest::num::f64::ANY,
    ]
}

fn step_size() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => prop::sample::select(vec![1e-4, 1e-3, 5e-4, 2e-5]),
        3 => 1e-6..5e-3f64,
        4 => prop::sample::select(vec![
            0.0,
            -0.0,
            -1e-4,
            -1.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            -f64::MAX,
            1e300,
            1e-300,
            5e-324,
            1e-12,
            0.05,
            1.0,
            1e6,
        ]),
        1 => proptest::num::f64::ANY,
    ]
}

fn start_time() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => Just(0.0),
        2 => prop::sample::select(vec![1.0, -1.0, 1e3, -2.5, 1e9, 1e12, 1e15, 1e300, f64::MAX]),
        2 => prop::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
        1 => -1e4..1e4f64,
    ]
}

fn opt<T: std::fmt::Debug + Clone + 'static>(
    s: impl Strategy<Value = T> + 'static,
) -> impl Strategy<Value = Option<T>> {
    prop_oneof![1 => Just(None), 2 => s.prop_map(Some)]
}

fn vr_pick() -> impl Strategy<Value = VrPick> {
    prop_oneof![
        6 => (0..variables().len()).prop_map(VrPick::Known),
        1 => prop::sample::select(vec![0u32, 75, 76, 1000, 0x7FFF_FFFF, u32::MAX])
            .prop_map(VrPick::Unknown),
        1 => any::<u32>()
            .prop_filter("the debug panic hook is not used", |v| *v != PANIC_TEST_VR)
            .prop_map(VrPick::Unknown),
    ]
}

fn real_pick() -> impl Strategy<Value = RealPick> {
    prop_oneof![
        3 => Just(RealPick::Start),
        3 => (0.3..3.0f64).prop_map(RealPick::Scaled),
        1 => Just(RealPick::Min),
        1 => Just(RealPick::Max),
        3 => real_value().prop_map(RealPick::Wild),
    ]
}

fn int_pick() -> impl Strategy<Value = IntPick> {
    prop_oneof![
        2 => Just(IntPick::Start),
        3 => (-1..=10i32).prop_map(IntPick::Small),
        1 => any::<i32>().prop_map(IntPick::Wild),
    ]
}

fn nulls() -> impl Strategy<Value = Nulls> {
    prop_oneof![
        12 => Just(Nulls::None),
        1 => Just(Nulls::Refs),
        1 => Just(Nulls::Values),
        1 => Just(Nulls::EmptyAndNull),
    ]
}

fn items<T: std::fmt::Debug + Clone + 'static>(
    s: impl Strategy<Value = T> + 'static,
) -> impl Strategy<Value = Vec<(VrPick, T)>> {
    prop::collection::vec((vr_pick(), s), 1..4)
}

fn time_arg() -> impl Strategy<Value = TimeArg> {
    prop_oneof![
        10 => Just(TimeArg::Now),
        2 => (-4..=4i8).prop_map(TimeArg::Ulps),
        1 => prop::sample::select(vec![1e-3, -1e-3, 1e-9, 1.0, -1e-4]).prop_map(TimeArg::Offset),
        1 => real_value().prop_map(TimeArg::Abs),
    ]
}

fn buf_pick() -> impl Strategy<Value = BufPick> {
    prop_oneof![
        3 => any::<usize>().prop_map(BufPick::Saved),
        3 => (any::<usize>(), any::<usize>(), 1..=255u8)
            .prop_map(|(buf, pos, xor)| BufPick::Flip { buf, pos, xor }),
        2 => (any::<usize>(), any::<usize>()).prop_map(|(buf, len)| BufPick::Truncate { buf, len }),
        1 => (any::<usize>(), prop::collection::vec(any::<u8>(), 1..9))
            .prop_map(|(buf, extra)| BufPick::Extend { buf, extra }),
        1 => prop::collection::vec(any::<u8>(), 0..300).prop_map(BufPick::Random),
        1 => Just(BufPick::Empty),
        1 => (1..100usize).prop_map(BufPick::NullWithSize),
    ]
}

fn op() -> impl Strategy<Value = Op> {
    let slot = 0..SLOTS;
    prop_oneof![
        4 => opt(prop::sample::select(vec![0.01, 0.05, 1e-3, 0.0, 1e300]))
            .prop_map(|stop| Op::Boot { stop }),
        2 => (opt(real_value()), start_time(), opt(real_value()))
            .prop_map(|(tol, start, stop)| Op::SetupExperiment { tol, start, stop }),
        2 => Just(Op::EnterInit),
        2 => Just(Op::ExitInit),
        1 => Just(Op::Terminate),
        1 => Just(Op::Reset),
        12 => (time_arg(), step_size(), 0..2)
            .prop_map(|(t, h, no_prior)| Op::DoStep { t, h, no_prior }),
        5 => (items(real_pick()), nulls()).prop_map(|(items, nulls)| Op::SetReal { items, nulls }),
        2 => (items(int_pick()), nulls())
            .prop_map(|(items, nulls)| Op::SetInteger { items, nulls }),
        1 => (items(prop_oneof![Just(0), Just(1), any::<i32>()]), nulls())
            .prop_map(|(items, nulls)| Op::SetBoolean { items, nulls }),
        1 => (items(opt("[a-z%]{0,6}")), nulls())
            .prop_map(|(items, nulls)| Op::SetString { items, nulls }),
        5 => (
            prop::sample::select(vec![F::GetReal, F::GetInteger, F::GetBoolean, F::GetString]),
            prop::collection::vec(vr_pick(), 0..6),
            nulls()
        )
            .prop_map(|(f, vrs, nulls)| Op::Get { f, vrs, nulls }),
        2 => (slot.clone(), prop::bool::weighted(0.1))
            .prop_map(|(slot, null)| Op::GetState { slot, null }),
        2 => opt(slot.clone()).prop_map(|slot| Op::SetState { slot }),
        3 => slot.clone().prop_map(|slot| Op::Snapshot { slot }),
        1 => (slot.clone(), prop::bool::weighted(0.1))
            .prop_map(|(slot, null)| Op::FreeState { slot, null }),
        1 => (opt(slot.clone()), prop::bool::weighted(0.2))
            .prop_map(|(slot, null)| Op::StateSize { slot, null }),
        2 => (
            opt(slot.clone()),
            prop_oneof![
                4 => Just(SizePick::Exact),
                1 => (1..2000usize).prop_map(SizePick::Smaller),
                1 => (1..64usize).prop_map(SizePick::Larger),
            ],
            prop::bool::weighted(0.1)
        )
            .prop_map(|(slot, size, null)| Op::Serialize { slot, size, null }),
        3 => (buf_pick(), slot.clone(), prop::bool::weighted(0.05))
            .prop_map(|(buf, slot, null)| Op::Deserialize { buf, slot, null }),
        1 => (
            any::<bool>(),
            prop::collection::vec(
                prop_oneof![
                    6 => (0..4usize).prop_map(CatPick::Known),
                    1 => Just(CatPick::Unknown),
                    1 => Just(CatPick::Null),
                ],
                0..4
            ),
            prop::bool::weighted(0.1)
        )
            .prop_map(|(on, cats, null)| Op::SetDebugLogging { on, cats, null }),
        3 => (
            prop::sample::select(vec![
                F::GetStatus,
                F::GetRealStatus,
                F::GetIntegerStatus,
                F::GetBooleanStatus,
                F::GetStringStatus
            ]),
            prop_oneof![4 => 0..4u32, 1 => any::<u32>()],
            prop::bool::weighted(0.1)
        )
            .prop_map(|(f, kind, null)| Op::Status { f, kind, null }),
        1 => Just(Op::CancelStep),
        1 => (
            prop::sample::select(vec![F::DirectionalDerivative, F::GetOutputDerivatives]),
            0..4usize,
            any::<bool>()
        )
            .prop_map(|(f, n, null)| Op::Derivative { f, n, null }),
        2 => (0..INPUT_DERIVATIVES.len(), 0..4usize, prop::bool::weighted(0.2))
            .prop_map(|(pick, n, null)| Op::InputDerivatives { pick, n, null }),
        1 => any::<u8>().prop_map(|which| Op::NullComponent { which }),
    ]
}

/// What [`Op::InputDerivatives`] sets (variable, order, value) and the answer where the call is
/// allowed (canInterpolateInputs is true). The FMU honours a derivative or refuses it: a 0 is
/// always taken (it is what holding, or the cubic, assumes); the shaft's jerk is taken when a
/// case made the shaft prescribed (a random fmi2SetInteger may set coupling.shaft = 2) and
/// refused otherwise; a held input's nonzero derivative, an output and order 0 are refused. No
/// pick gives the velocity (x_in order 1) or two derivatives of one path term, so that the
/// answers and fmi2DoStep's do not depend on what came before.
const INPUT_DERIVATIVES: [(&str, i32, f64, Expect); 6] = [
    ("shaft.x_in", 2, 0.0, OK),
    ("shaft.vx_in", 2, 0.5, OK_OR_ERROR),
    ("shaft.speed", 1, 3.0, ERROR),
    ("shaft.x", 1, 0.0, ERROR),
    ("shaft.x_in", 0, 0.0, ERROR),
    ("shaft.x_in", 7, 0.0, OK),
];

fn row_index(name: &str) -> usize {
    variables()
        .iter()
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
}

/// Plausible settings before initialization: parameters near their start values, a defect, and
/// (for discarded steps) the largest internal step, at which the solution overflows.
fn prefix_op() -> impl Strategy<Value = Op> {
    let known = |names: &'static [&'static str]| {
        prop::sample::select(names.to_vec()).prop_map(|n| VrPick::Known(row_index(n)))
    };
    prop_oneof![
        3 => prop::collection::vec(
            (
                known(&["bearing.Pd", "defect.width", "defect.angle", "shaft.F_ext_x",
                        "shaft.F_ext_y", "shaft.speed", "housing.c", "cage.phi0"]),
                prop_oneof![Just(RealPick::Start), (0.5..2.0f64).prop_map(RealPick::Scaled)]
            ),
            1..4
        )
        .prop_map(|items| Op::SetReal { items, nulls: Nulls::None }),
        2 => (1..=3i32).prop_map(|k| Op::SetInteger {
            items: vec![(VrPick::Known(row_index("defect.kind")), IntPick::Small(k))],
            nulls: Nulls::None,
        }),
        // The blow-up: RK4 at its largest step (the default dopri5 controls its step). The
        // method comes first in `case()`.
        1 => Just(Op::SetReal {
            items: vec![(VrPick::Known(row_index("solver.step")), RealPick::Max)],
            nulls: Nulls::None,
        }),
    ]
}

/// Whether `op` is the blow-up's largest RK4 step.
fn is_largest_step(op: &Op) -> bool {
    matches!(op, Op::SetReal { items, .. } if items.iter().any(|(vr, pick)| {
        matches!(vr, VrPick::Known(i) if *i == row_index("solver.step"))
            && matches!(pick, RealPick::Max)
    }))
}

fn case() -> impl Strategy<Value = Case> {
    (
        prop::bool::weighted(0.3),
        prop::collection::vec(prefix_op(), 0..4),
        prop::bool::weighted(0.85),
        opt(prop::sample::select(vec![0.01, 0.05, 2.0, 1e300])),
        prop::collection::vec(op(), 1..=40),
        any::<bool>(),
    )
        .prop_map(|(logging_on, prefix, boot, stop, ops, reuse)| {
            let mut all = Vec::with_capacity(prefix.len() + ops.len() + 2);
            for op in prefix {
                if is_largest_step(&op) {
                    all.push(Op::SetInteger {
                        items: vec![(VrPick::Known(row_index("solver.method")), IntPick::Small(1))],
                        nulls: Nulls::None,
                    });
                }
                all.push(op);
            }
            if boot {
                all.push(Op::Boot { stop });
            }
            all.extend(ops);
            Case {
                logging_on,
                ops: all,
                reuse,
            }
        })
}

// ---------------------------------------------------------------------------------------------
// Running a case
// ---------------------------------------------------------------------------------------------

#[derive(Debug, Default)]
struct Stats {
    sequences: usize,
    calls: usize,
    wrong_state: usize,
    rejected_args: usize,
    statuses: BTreeMap<(F, Status), usize>,
    reused: usize,
    skipped_budget: usize,
    skipped_known_hang: usize,
    discards: usize,
    deserialized_ok: usize,
    deserialize_rejected: usize,
}

const CATEGORIES: [&str; 4] = [
    "logStatusError",
    "logStatusWarning",
    "logEvents",
    "logCalls",
];

fn status(raw: fmi2Status) -> Status {
    Status::from_raw(raw).unwrap_or_else(|| panic!("{raw} is not an fmi2Status"))
}

/// The statuses the call may return.
#[derive(Debug, Clone, Copy)]
enum Expect {
    Exactly(Status),
    OneOf(&'static [Status]),
}

impl Expect {
    fn admits(self, s: Status) -> bool {
        match self {
            Expect::Exactly(e) => s == e,
            Expect::OneOf(set) => set.contains(&s),
        }
    }
}

const OK: Expect = Expect::Exactly(Status::Ok);
const ERROR: Expect = Expect::Exactly(Status::Error);
const OK_OR_ERROR: Expect = Expect::OneOf(&[Status::Ok, Status::Error]);

struct Harness<'a> {
    inst: Instance,
    st: St,
    stop: Option<f64>,
    terminated: bool,
    slots: [fmi2FMUstate; SLOTS],
    meta: [Option<Meta>; SLOTS],
    pool: Vec<(Vec<u8>, Meta)>,
    budget: f64,
    trace: Vec<String>,
    stats: &'a mut Stats,
}

type R = Result<(), TestCaseError>;

impl Harness<'_> {
    fn here(&self) -> String {
        let from = self.trace.len().saturating_sub(12);
        format!(
            "tracked state {:?}; last calls:\n  {}\nthe FMU logged:\n{}",
            self.st,
            self.trace[from..].join("\n  "),
            show(&self.inst.log())
        )
    }

    /// Records one call of `f` made in tracked state `self.st` and checks its status.
    fn check(&mut self, f: F, what: String, raw: fmi2Status, expect: Expect) -> R {
        self.stats.calls += 1;
        let got = Status::from_raw(raw);
        self.trace
            .push(format!("{what} -> {got:?} (expected {expect:?})"));
        let Some(got) = got else {
            return Err(TestCaseError::fail(format!(
                "{what} returned {raw}, not an fmi2Status; {}",
                self.here()
            )));
        };
        *self.stats.statuses.entry((f, got)).or_default() += 1;
        prop_assert!(
            !matches!(got, Status::Pending | Status::Fatal),
            "{what} returned {got}: never allowed here; {}",
            self.here()
        );
        prop_assert!(
            expect.admits(got),
            "{what} returned {got}, the standard allows {expect:?}; {}",
            self.here()
        );
        let log = self.inst.take_log();
        if got == Status::Error && f != F::NullComponent {
            prop_assert!(
                log.iter().any(|r: &LogRecord| r.status == Status::Error),
                "{what} returned fmi2Error without logging a reason; {}",
                self.here()
            );
        }
        Ok(())
    }

    /// Checks a call against the state table: outside its states it must be exactly fmi2Error;
    /// inside, `expect`. Returns whether it was allowed.
    fn call(
        &mut self,
        f: F,
        what: String,
        raw: fmi2Status,
        expect: Expect,
    ) -> Result<bool, TestCaseError> {
        let ok_state = allowed(f, self.st);
        if !ok_state {
            self.stats.wrong_state += 1;
            self.check(f, format!("{what} [wrong state]"), raw, ERROR)?;
        } else {
            if let Expect::Exactly(Status::Error) = expect {
                self.stats.rejected_args += 1;
            }
            self.check(f, what, raw, expect)?;
        }
        Ok(ok_state)
    }

    // -- helper queries (only in states where they are allowed) ------------------------------

    fn fmu_time(&mut self) -> Result<f64, TestCaseError> {
        let api = *self.inst.api();
        let mut t = f64::NAN;
        // SAFETY: live component, valid out pointer.
        let raw =
            unsafe { (api.fmi2GetRealStatus)(self.inst.raw(), fmi2LastSuccessfulTime, &mut t) };
        self.check(
            F::GetRealStatus,
            "helper: fmi2GetRealStatus(lastSuccessfulTime)".into(),
            raw,
            OK,
        )?;
        prop_assert!(t.is_finite(), "the FMU's time is {t}");
        Ok(t)
    }

    fn solver_method(&mut self) -> Result<i32, TestCaseError> {
        let api = *self.inst.api();
        let r = [vr("solver.method")];
        let mut m = [0];
        // SAFETY: live component, arrays of length 1.
        let raw = unsafe { (api.fmi2GetInteger)(self.inst.raw(), r.as_ptr(), 1, m.as_mut_ptr()) };
        self.check(
            F::GetInteger,
            "helper: fmi2GetInteger(solver.method)".into(),
            raw,
            OK,
        )?;
        Ok(m[0])
    }

    fn solver_step(&mut self) -> Result<f64, TestCaseError> {
        let api = *self.inst.api();
        let r = [vr("solver.step")];
        let mut h = [f64::NAN];
        // SAFETY: live component, arrays of length 1.
        let raw = unsafe { (api.fmi2GetReal)(self.inst.raw(), r.as_ptr(), 1, h.as_mut_ptr()) };
        self.check(
            F::GetReal,
            "helper: fmi2GetReal(solver.step)".into(),
            raw,
            OK,
        )?;
        Ok(h[0])
    }

    fn serialize_slot(&mut self, slot: usize) -> Result<Vec<u8>, TestCaseError> {
        let api = *self.inst.api();
        let mut size = 0usize;
        // SAFETY: a live state handle of this instance, valid out pointer.
        let raw = unsafe {
            (api.fmi2SerializedFMUstateSize)(self.inst.raw(), self.slots[slot], &mut size)
        };
        self.check(
            F::SerializedSize,
            "helper: fmi2SerializedFMUstateSize".into(),
            raw,
            OK,
        )?;
        let mut bytes = vec![0u8; size];
        // SAFETY: the buffer holds `size` bytes.
        let raw = unsafe {
            (api.fmi2SerializeFMUstate)(
                self.inst.raw(),
                self.slots[slot],
                bytes.as_mut_ptr().cast(),
                size,
            )
        };
        self.check(
            F::Serialize,
            "helper: fmi2SerializeFMUstate".into(),
            raw,
            OK,
        )?;
        Ok(bytes)
    }

    // -- the operations ----------------------------------------------------------------------

    fn run(&mut self, op: &Op) -> R {
        let api = *self.inst.api();
        let c = self.inst.raw();
        match op {
            Op::Boot { stop } => {
                self.setup(None, 0.0, *stop)?;
                self.simple(F::EnterInit)?;
                self.simple(F::ExitInit)?;
            }
            Op::SetupExperiment { tol, start, stop } => self.setup(*tol, *start, *stop)?,
            Op::EnterInit => self.simple(F::EnterInit)?,
            Op::ExitInit => self.simple(F::ExitInit)?,
            Op::Terminate => self.simple(F::Terminate)?,
            Op::Reset => self.simple(F::Reset)?,
            Op::DoStep { t, h, no_prior } => self.do_step(*t, *h, *no_prior)?,
            Op::SetReal { items, nulls } => {
                let refs: Vec<u32> = items.iter().map(|(v, _)| v.resolve()).collect();
                let values: Vec<f64> = items
                    .iter()
                    .map(|&(v, p)| resolve_real(v.resolve(), p))
                    .collect();
                let bad_value = values.iter().zip(&refs).any(|(x, &r)| {
                    !x.is_finite()
                        || by_value_reference(r).is_some_and(|v| out_of_range(v.min, v.max, *x))
                });
                self.set(
                    F::SetReal,
                    &refs,
                    *nulls,
                    bad_value,
                    |c, r, n| {
                        // SAFETY: `r` and the values are NULL or valid for `n` elements.
                        unsafe { (api.fmi2SetReal)(c, r, n, ptr(&values, *nulls)) }
                    },
                    |ty| ty == VarType::Real,
                    format!("{values:?}"),
                )?;
            }
            Op::SetInteger { items, nulls } => {
                let refs: Vec<u32> = items.iter().map(|(v, _)| v.resolve()).collect();
                let values: Vec<fmi2Integer> = items
                    .iter()
                    .map(|&(v, p)| resolve_int(v.resolve(), p))
                    .collect();
                let bad_value = values.iter().zip(&refs).any(|(&n, &r)| {
                    by_value_reference(r).is_some_and(|v| match v.ty {
                        VarType::Choice(e) => n < 1 || n as usize > e.items.len(),
                        _ => out_of_range(v.min, v.max, f64::from(n)),
                    })
                });
                self.set(
                    F::SetInteger,
                    &refs,
                    *nulls,
                    bad_value,
                    |c, r, n| {
                        // SAFETY: as for fmi2SetReal.
                        unsafe { (api.fmi2SetInteger)(c, r, n, ptr(&values, *nulls)) }
                    },
                    |ty| matches!(ty, VarType::Integer | VarType::Choice(_)),
                    format!("{values:?}"),
                )?;
            }
            Op::SetBoolean { items, nulls } => {
                let refs: Vec<u32> = items.iter().map(|(v, _)| v.resolve()).collect();
                let values: Vec<fmi2Boolean> = items.iter().map(|&(_, b)| b).collect();
                self.set(
                    F::SetBoolean,
                    &refs,
                    *nulls,
                    false,
                    |c, r, n| {
                        // SAFETY: as for fmi2SetReal.
                        unsafe { (api.fmi2SetBoolean)(c, r, n, ptr(&values, *nulls)) }
                    },
                    |ty| ty == VarType::Boolean,
                    format!("{values:?}"),
                )?;
            }
            Op::SetString { items, nulls } => {
                let refs: Vec<u32> = items.iter().map(|(v, _)| v.resolve()).collect();
                let owned: Vec<Option<CString>> = items
                    .iter()
                    .map(|(_, s)| s.as_ref().map(|s| CString::new(s.as_str()).unwrap()))
                    .collect();
                let values: Vec<fmi2String> = owned
                    .iter()
                    .map(|s| s.as_ref().map_or(null(), |s| s.as_ptr()))
                    .collect();
                // No String variables: every reference is unknown to fmi2SetString.
                self.set(
                    F::SetString,
                    &refs,
                    *nulls,
                    false,
                    |c, r, n| {
                        // SAFETY: as for fmi2SetReal; each string is NULL or NUL-terminated.
                        unsafe { (api.fmi2SetString)(c, r, n, ptr(&values, *nulls)) }
                    },
                    |_| false,
                    format!("{items:?}"),
                )?;
            }
            Op::Get { f, vrs, nulls } => self.get(*f, vrs, *nulls)?,
            Op::GetState { slot, null } => {
                let what = format!(
                    "fmi2GetFMUstate(slot {slot}{})",
                    if *null { ", NULL" } else { "" }
                );
                let p: *mut fmi2FMUstate = if *null {
                    null_mut()
                } else {
                    &mut self.slots[*slot]
                };
                // SAFETY: NULL or a valid location holding NULL or a state of this instance.
                let raw = unsafe { (api.fmi2GetFMUstate)(c, p) };
                let expect = if *null { ERROR } else { OK };
                if self.call(F::GetFmuState, what, raw, expect)? && status(raw) == Status::Ok {
                    prop_assert!(
                        !self.slots[*slot].is_null(),
                        "fmi2GetFMUstate left the handle NULL"
                    );
                    self.meta[*slot] = Some(self.now_meta());
                }
            }
            Op::Snapshot { slot } => {
                self.run(&Op::GetState {
                    slot: *slot,
                    null: false,
                })?;
                self.serialize(Some(*slot), SizePick::Exact, false)?;
            }
            Op::SetState { slot } => {
                let handle = slot.map_or(null_mut(), |s| self.slots[s]);
                let what = format!(
                    "fmi2SetFMUstate(slot {slot:?}, handle null: {})",
                    handle.is_null()
                );
                // SAFETY: NULL or a live state of this instance.
                let raw = unsafe { (api.fmi2SetFMUstate)(c, handle) };
                let expect = if handle.is_null() { ERROR } else { OK };
                if self.call(F::SetFmuState, what, raw, expect)? && status(raw) == Status::Ok {
                    let m =
                        self.meta[slot.expect("non-NULL handle")].expect("a live handle has meta");
                    (self.st, self.stop, self.terminated) = (m.st, m.stop, m.terminated);
                }
            }
            Op::FreeState { slot, null } => {
                let what = format!(
                    "fmi2FreeFMUstate(slot {slot}{})",
                    if *null { ", NULL" } else { "" }
                );
                let p: *mut fmi2FMUstate = if *null {
                    null_mut()
                } else {
                    &mut self.slots[*slot]
                };
                // SAFETY: NULL or a valid location holding NULL or a state of this instance.
                let raw = unsafe { (api.fmi2FreeFMUstate)(c, p) };
                // A NULL pointer to the handle frees nothing; the standard does not say more.
                let expect = if *null { OK_OR_ERROR } else { OK };
                if self.call(F::FreeFmuState, what, raw, expect)?
                    && !*null
                    && status(raw) == Status::Ok
                {
                    prop_assert!(
                        self.slots[*slot].is_null(),
                        "fmi2FreeFMUstate did not clear the handle"
                    );
                    self.meta[*slot] = None;
                }
            }
            Op::StateSize { slot, null } => {
                let handle = slot.map_or(null_mut(), |s| self.slots[s]);
                let mut size = usize::MAX;
                let p: *mut usize = if *null { null_mut() } else { &mut size };
                // SAFETY: NULL or a live state; NULL or a valid out pointer.
                let raw = unsafe { (api.fmi2SerializedFMUstateSize)(c, handle, p) };
                let expect = if handle.is_null() || *null { ERROR } else { OK };
                let what = format!(
                    "fmi2SerializedFMUstateSize(handle null: {}, size null: {null})",
                    handle.is_null()
                );
                if self.call(F::SerializedSize, what, raw, expect)? && status(raw) == Status::Ok {
                    prop_assert!(size > 0 && size < 1 << 20, "implausible state size {size}");
                }
            }
            Op::Serialize { slot, size, null } => self.serialize(*slot, *size, *null)?,
            Op::Deserialize { buf, slot, null } => self.deserialize(buf, *slot, *null)?,
            Op::SetDebugLogging {
                on,
                cats,
                null: null_arg,
            } => {
                let owned: Vec<Option<CString>> = cats
                    .iter()
                    .map(|c| match c {
                        CatPick::Known(i) => Some(CString::new(CATEGORIES[*i]).unwrap()),
                        CatPick::Unknown => Some(CString::new("logNoSuchCategory").unwrap()),
                        CatPick::Null => None,
                    })
                    .collect();
                let ptrs: Vec<fmi2String> = owned
                    .iter()
                    .map(|s| s.as_ref().map_or(null(), |s| s.as_ptr()))
                    .collect();
                let p = if *null_arg { null() } else { ptrs.as_ptr() };
                // SAFETY: NULL or `n` entries, each NULL or a C string.
                let raw =
                    unsafe { (api.fmi2SetDebugLogging)(c, fmi2Boolean::from(*on), ptrs.len(), p) };
                let bad = !cats.is_empty()
                    && (*null_arg || cats.iter().any(|c| !matches!(c, CatPick::Known(_))));
                let expect = if bad { ERROR } else { OK };
                self.call(
                    F::SetDebugLogging,
                    format!("fmi2SetDebugLogging({on}, {cats:?}, null: {null_arg})"),
                    raw,
                    expect,
                )?;
            }
            Op::Status { f, kind, null } => self.status_call(*f, *kind, *null)?,
            Op::CancelStep => {
                // SAFETY: live component.
                let raw = unsafe { (api.fmi2CancelStep)(c) };
                self.call(F::CancelStep, "fmi2CancelStep".into(), raw, ERROR)?;
            }
            Op::Derivative {
                f,
                n,
                null: null_arg,
            } => {
                let refs = vec![vr("shaft.x"); *n];
                let orders = vec![1 as fmi2Integer; *n];
                let mut values = vec![0.0f64; *n];
                let known = vec![vr("shaft.F_ext_x"); *n];
                let dv = vec![1.0f64; *n];
                let (r, o, v, k, d) = if *null_arg {
                    (null(), null(), null_mut(), null(), null())
                } else {
                    (
                        refs.as_ptr(),
                        orders.as_ptr(),
                        values.as_mut_ptr(),
                        known.as_ptr(),
                        dv.as_ptr(),
                    )
                };
                // SAFETY: NULL or arrays of `n` elements.
                let raw = unsafe {
                    match f {
                        F::DirectionalDerivative => {
                            (api.fmi2GetDirectionalDerivative)(c, r, *n, k, *n, d, v)
                        }
                        _ => (api.fmi2GetRealOutputDerivatives)(c, r, *n, o, v),
                    }
                };
                // providesDirectionalDerivative is false and maxOutputDerivativeOrder 0: always
                // an error with a logged reason.
                self.call(*f, format!("{f:?}(n={n}, null: {null_arg})"), raw, ERROR)?;
            }
            Op::InputDerivatives {
                pick,
                n,
                null: null_arg,
            } => {
                let (name, order, value, answer) = INPUT_DERIVATIVES[*pick];
                let refs = vec![vr(name); *n];
                let orders = vec![order as fmi2Integer; *n];
                let values = vec![value; *n];
                let (r, o, d) = if *null_arg {
                    (null(), null(), null())
                } else {
                    (refs.as_ptr(), orders.as_ptr(), values.as_ptr())
                };
                // SAFETY: NULL or arrays of `n` elements.
                let raw = unsafe { (api.fmi2SetRealInputDerivatives)(c, r, *n, o, d) };
                // No variables: nothing to refuse. NULL arrays of n > 0: refused.
                let expect = match (*n, *null_arg) {
                    (0, _) => OK,
                    (_, true) => ERROR,
                    _ => answer,
                };
                self.call(
                    F::SetInputDerivatives,
                    format!("fmi2SetRealInputDerivatives({name} order {order} = {value} x {n}, null: {null_arg})"),
                    raw,
                    expect,
                )?;
            }
            Op::NullComponent { which } => {
                let raw = null_component_call(*which);
                let what = format!("function #{} with a NULL component", which % 12);
                match raw {
                    None => {
                        self.stats.calls += 1;
                        self.trace.push(format!("{what} (fmi2FreeInstance(NULL))"));
                    }
                    Some(raw) => self.check(F::NullComponent, what, raw, ERROR)?,
                }
            }
        }
        Ok(())
    }

    fn now_meta(&self) -> Meta {
        Meta {
            st: self.st,
            stop: self.stop,
            terminated: self.terminated,
        }
    }

    fn setup(&mut self, tol: Option<f64>, start: f64, stop: Option<f64>) -> R {
        let api = *self.inst.api();
        // SAFETY: live component, value arguments.
        let raw = unsafe {
            (api.fmi2SetupExperiment)(
                self.inst.raw(),
                fmi2Boolean::from(tol.is_some()),
                tol.unwrap_or(f64::NAN),
                start,
                fmi2Boolean::from(stop.is_some()),
                stop.unwrap_or(f64::NAN),
            )
        };
        let valid = start.is_finite()
            && stop.is_none_or(|s| s.is_finite() && s >= start)
            && tol.is_none_or(|t| t.is_finite() && t > 0.0);
        let what = format!("fmi2SetupExperiment(tol {tol:?}, start {start}, stop {stop:?})");
        if self.call(
            F::SetupExperiment,
            what,
            raw,
            if valid { OK } else { ERROR },
        )? && valid
        {
            self.stop = stop;
        }
        Ok(())
    }

    fn simple(&mut self, f: F) -> R {
        let api = *self.inst.api();
        let c = self.inst.raw();
        // SAFETY: live component.
        let raw = unsafe {
            match f {
                F::EnterInit => (api.fmi2EnterInitializationMode)(c),
                F::ExitInit => (api.fmi2ExitInitializationMode)(c),
                F::Terminate => (api.fmi2Terminate)(c),
                _ => (api.fmi2Reset)(c),
            }
        };
        // Exit may fail on an inconsistent geometry (cross-field checks); the others cannot.
        let expect = if f == F::ExitInit { OK_OR_ERROR } else { OK };
        if self.call(f, format!("{f:?}"), raw, expect)? && status(raw) == Status::Ok {
            self.st = match f {
                F::EnterInit => St::InitMode,
                F::ExitInit => St::StepComplete,
                F::Terminate => St::Terminated,
                _ => {
                    self.stop = None;
                    self.terminated = false;
                    St::Instantiated
                }
            };
        }
        Ok(())
    }

    fn do_step(&mut self, targ: TimeArg, h: f64, no_prior: fmi2Boolean) -> R {
        let api = *self.inst.api();
        let (mut expect, mut t) = (
            ERROR,
            match targ {
                TimeArg::Abs(x) => x,
                _ => 0.0,
            },
        );
        if self.st == St::StepComplete {
            let now = self.fmu_time()?;
            t = match targ {
                TimeArg::Now => now,
                TimeArg::Ulps(k) => f64::from_bits((now.to_bits() as i64 + i64::from(k)) as u64),
                TimeArg::Offset(d) => now + d,
                TimeArg::Abs(x) => x,
            };
            let scale = now.abs().max(1.0);
            let diff = (t - now).abs();
            let end = t + h;
            let t_matches = diff <= 1e-9 * scale; // false for a NaN point
            let clearly_bad = !(h.is_finite() && h > 0.0 && t_matches)
                || self.stop.is_some_and(|s| end > s + 1e-9 * s.abs().max(1.0));
            let clearly_ok = diff <= 1e-14 * scale && self.stop.is_none_or(|s| end <= s);
            if !clearly_bad {
                // Would the FMU be asked for more work than this test affords?
                let step = self.solver_step()?;
                // Where the spacing of doubles near the end time exceeds a quarter of the
                // smallest internal step, `t + step` may round back to `t` somewhere in the
                // step, which the FMU reports as an error (see the regression test below).
                // dopri5 (the default) steps as short as it must to land on an event: 1e-9 s
                // bounds its short steps here.
                let smallest = if self.solver_method()? == 2 {
                    1e-9
                } else {
                    step
                };
                let coarse = 2.0 * f64::EPSILON * t.abs().max(end.abs()) * 4.0 > smallest;
                if coarse && end > t {
                    self.stats.skipped_known_hang += 1;
                    self.trace.push(format!(
                        "skipped fmi2DoStep({t}, {h}): t + solver.step may equal t"
                    ));
                    return Ok(());
                }
                let cost = if end > t { h / step } else { 0.0 };
                if cost > STEP_BUDGET_ONE || cost > self.budget {
                    self.stats.skipped_budget += 1;
                    self.trace.push(format!(
                        "skipped fmi2DoStep({t}, {h}): {cost:e} internal steps"
                    ));
                    return Ok(());
                }
                self.budget -= cost;
                expect = if clearly_ok {
                    Expect::OneOf(&[Status::Ok, Status::Discard])
                } else {
                    Expect::OneOf(&[Status::Ok, Status::Discard, Status::Error])
                };
            }
        }
        // SAFETY: live component, value arguments.
        let raw = unsafe { (api.fmi2DoStep)(self.inst.raw(), t, h, no_prior) };
        let what = format!("fmi2DoStep({t:e}, {h:e}, {no_prior}) ({targ:?})");
        if self.call(F::DoStep, what, raw, expect)? {
            match status(raw) {
                Status::Discard => {
                    self.stats.discards += 1;
                    self.st = St::StepFailed;
                    self.terminated = true;
                }
                Status::Ok => {
                    let now = self.fmu_time()?;
                    prop_assert!(
                        now == t + h || (t + h - now).abs() <= 1e-12 * now.abs().max(1.0),
                        "after fmi2DoStep({t}, {h}) the FMU's time is {now}"
                    );
                }
                _ => {}
            }
        }
        Ok(())
    }

    #[allow(clippy::too_many_arguments)]
    fn set(
        &mut self,
        f: F,
        refs: &[u32],
        nulls: Nulls,
        bad_value: bool,
        call: impl FnOnce(*mut std::ffi::c_void, *const u32, usize) -> fmi2Status,
        right_type: impl Fn(VarType) -> bool,
        shown: String,
    ) -> R {
        let n = if nulls == Nulls::EmptyAndNull {
            0
        } else {
            refs.len()
        };
        let r = if matches!(nulls, Nulls::Refs | Nulls::EmptyAndNull) {
            null()
        } else {
            refs.as_ptr()
        };
        let raw = call(self.inst.raw(), r, n);
        let after_init = matches!(self.st, St::StepComplete);
        let bad = n > 0
            && (nulls != Nulls::None
                || bad_value
                || refs.iter().any(|&r| match by_value_reference(r) {
                    None => true,
                    Some(v) => {
                        !v.is_settable()
                            || !right_type(v.ty)
                            || (after_init && v.causality == Causality::Parameter)
                    }
                }));
        let expect = if n == 0 {
            OK
        } else if bad {
            ERROR
        } else {
            OK_OR_ERROR
        };
        self.call(
            f,
            format!("{f:?}(refs {refs:?}, values {shown}, nulls {nulls:?}, n {n})"),
            raw,
            expect,
        )?;
        Ok(())
    }

    fn get(&mut self, f: F, picks: &[VrPick], nulls: Nulls) -> R {
        let api = *self.inst.api();
        let refs: Vec<u32> = picks.iter().map(|v| v.resolve()).collect();
        let n = if nulls == Nulls::EmptyAndNull {
            0
        } else {
            refs.len()
        };
        let r = if matches!(nulls, Nulls::Refs | Nulls::EmptyAndNull) {
            null()
        } else {
            refs.as_ptr()
        };
        let out_null = matches!(nulls, Nulls::Values | Nulls::EmptyAndNull);
        let c = self.inst.raw();
        let mut reals = vec![0.0f64; refs.len()];
        let mut ints = vec![0 as fmi2Integer; refs.len()];
        let mut strings = vec![null::<c_char>(); refs.len()];
        // SAFETY: NULL or arrays of `n` elements.
        let raw = unsafe {
            match f {
                F::GetReal => (api.fmi2GetReal)(
                    c,
                    r,
                    n,
                    if out_null {
                        null_mut()
                    } else {
                        reals.as_mut_ptr()
                    },
                ),
                F::GetInteger => (api.fmi2GetInteger)(
                    c,
                    r,
                    n,
                    if out_null {
                        null_mut()
                    } else {
                        ints.as_mut_ptr()
                    },
                ),
                F::GetBoolean => (api.fmi2GetBoolean)(
                    c,
                    r,
                    n,
                    if out_null {
                        null_mut()
                    } else {
                        ints.as_mut_ptr()
                    },
                ),
                _ => (api.fmi2GetString)(
                    c,
                    r,
                    n,
                    if out_null {
                        null_mut()
                    } else {
                        strings.as_mut_ptr()
                    },
                ),
            }
        };
        let right_type = |ty: VarType| match f {
            F::GetReal => ty == VarType::Real,
            F::GetInteger => matches!(ty, VarType::Integer | VarType::Choice(_)),
            F::GetBoolean => ty == VarType::Boolean,
            _ => false,
        };
        let rows: Vec<_> = refs.iter().map(|&r| by_value_reference(r)).collect();
        let bad = n > 0
            && (nulls != Nulls::None || rows.iter().any(|v| v.is_none_or(|v| !right_type(v.ty))));
        // In initialization mode the outputs come from a model built from the values set so
        // far, which fails (fmi2Error) while they are inconsistent.
        let computed = rows.iter().any(|v| v.is_some_and(|v| !v.is_settable()));
        let expect = if n == 0 {
            OK
        } else if bad {
            ERROR
        } else if self.st == St::InitMode && computed {
            OK_OR_ERROR
        } else {
            OK
        };
        self.call(
            f,
            format!("{f:?}(refs {refs:?}, nulls {nulls:?}, n {n})"),
            raw,
            expect,
        )?;
        if f == F::GetBoolean && status(raw) == Status::Ok {
            prop_assert!(
                ints[..n].iter().all(|&b| b == 0 || b == 1),
                "fmi2GetBoolean gave {ints:?}"
            );
        }
        Ok(())
    }

    fn serialize(&mut self, slot: Option<usize>, size: SizePick, null_buf: bool) -> R {
        let api = *self.inst.api();
        let c = self.inst.raw();
        let handle = slot.map_or(null_mut(), |s| self.slots[s]);
        let mut need = 0usize;
        if !handle.is_null() {
            // SAFETY: a live state, valid out pointer.
            let raw = unsafe { (api.fmi2SerializedFMUstateSize)(c, handle, &mut need) };
            self.check(
                F::SerializedSize,
                "helper: fmi2SerializedFMUstateSize".into(),
                raw,
                OK,
            )?;
        }
        let given = match size {
            SizePick::Exact => need,
            SizePick::Smaller(k) => need.saturating_sub(k.min(need.max(1))),
            SizePick::Larger(k) => need + k,
        };
        let mut buf = vec![0u8; given.max(1)];
        let p: *mut fmi2Byte = if null_buf {
            null_mut()
        } else {
            buf.as_mut_ptr().cast()
        };
        // SAFETY: NULL or a buffer of at least `given` bytes.
        let raw = unsafe { (api.fmi2SerializeFMUstate)(c, handle, p, given) };
        let bad = handle.is_null() || given < need || null_buf;
        let what = format!(
            "fmi2SerializeFMUstate(slot {slot:?}, size {given} of {need}, null buffer: {null_buf})"
        );
        if self.call(F::Serialize, what, raw, if bad { ERROR } else { OK })?
            && status(raw) == Status::Ok
        {
            buf.truncate(need);
            let meta = self.meta[slot.expect("non-NULL")].expect("live handle");
            if self.pool.len() < 8 {
                self.pool.push((buf, meta));
            }
        }
        Ok(())
    }

    fn deserialize(&mut self, pick: &BufPick, slot: usize, null_slot: bool) -> R {
        let api = *self.inst.api();
        let c = self.inst.raw();
        let pooled =
            |i: usize| (!self.pool.is_empty()).then(|| self.pool[i % self.pool.len()].clone());
        // (bytes, pointer is NULL, meta when the buffer is an unmodified serialized state)
        let (bytes, null_bytes, valid): (Vec<u8>, bool, Option<Meta>) = match pick {
            BufPick::Saved(i) => match pooled(*i) {
                Some((b, m)) => (b, false, Some(m)),
                None => (Vec::new(), true, None),
            },
            BufPick::Flip { buf, pos, xor } => match pooled(*buf) {
                Some((mut b, _)) => {
                    let at = pos % b.len();
                    b[at] ^= xor;
                    (b, false, None)
                }
                None => (vec![*xor], false, None),
            },
            BufPick::Truncate { buf, len } => match pooled(*buf) {
                Some((b, _)) => (b[..len % b.len()].to_vec(), false, None),
                None => (Vec::new(), false, None),
            },
            BufPick::Extend { buf, extra } => match pooled(*buf) {
                Some((mut b, _)) => {
                    b.extend_from_slice(extra);
                    (b, false, None)
                }
                None => (extra.clone(), false, None),
            },
            BufPick::Random(b) => (b.clone(), false, None),
            BufPick::Empty => (Vec::new(), true, None),
            BufPick::NullWithSize(n) => (vec![0; *n], true, None),
        };
        // What the target handle holds before, to check that a rejection leaves it alone.
        let before = if !null_slot && !self.slots[slot].is_null() {
            Some(self.serialize_slot(slot)?)
        } else {
            None
        };
        let p: *const fmi2Byte = if null_bytes {
            null()
        } else {
            bytes.as_ptr().cast()
        };
        let sp: *mut fmi2FMUstate = if null_slot {
            null_mut()
        } else {
            &mut self.slots[slot]
        };
        // SAFETY: NULL or `bytes.len()` readable bytes; NULL or a location holding NULL or a
        // state of this instance.
        let raw = unsafe { (api.fmi2DeSerializeFMUstate)(c, p, bytes.len(), sp) };
        let expect = match valid {
            Some(_) if !null_slot && !null_bytes => OK,
            _ => ERROR,
        };
        let what = format!(
            "fmi2DeSerializeFMUstate({} bytes, {pick:?}, slot {slot}, null slot: {null_slot})",
            bytes.len()
        );
        self.call(F::Deserialize, what, raw, expect)?;
        if status(raw) == Status::Ok {
            self.stats.deserialized_ok += 1;
            prop_assert!(
                !self.slots[slot].is_null(),
                "fmi2DeSerializeFMUstate left the handle NULL"
            );
            self.meta[slot] = valid;
        } else {
            self.stats.deserialize_rejected += 1;
            if let Some(before) = before {
                let after = self.serialize_slot(slot)?;
                prop_assert!(
                    before == after,
                    "a rejected fmi2DeSerializeFMUstate changed the state it was given"
                );
            }
        }
        Ok(())
    }

    fn status_call(&mut self, f: F, kind: fmi2StatusKind, null_value: bool) -> R {
        let api = *self.inst.api();
        let c = self.inst.raw();
        let mut s: fmi2Status = 99;
        let mut x = f64::NAN;
        let mut n: fmi2Integer = 77;
        let mut b: fmi2Boolean = 77;
        let mut text: fmi2String = null();
        // SAFETY: NULL or valid out pointers.
        let raw = unsafe {
            match f {
                F::GetStatus => {
                    (api.fmi2GetStatus)(c, kind, if null_value { null_mut() } else { &mut s })
                }
                F::GetRealStatus => {
                    (api.fmi2GetRealStatus)(c, kind, if null_value { null_mut() } else { &mut x })
                }
                F::GetIntegerStatus => (api.fmi2GetIntegerStatus)(
                    c,
                    kind,
                    if null_value { null_mut() } else { &mut n },
                ),
                F::GetBooleanStatus => (api.fmi2GetBooleanStatus)(
                    c,
                    kind,
                    if null_value { null_mut() } else { &mut b },
                ),
                _ => (api.fmi2GetStringStatus)(
                    c,
                    kind,
                    if null_value { null_mut() } else { &mut text },
                ),
            }
        };
        let answered = match f {
            F::GetRealStatus => kind == fmi2LastSuccessfulTime,
            F::GetBooleanStatus => kind == fmi2Terminated,
            _ => false,
        };
        // "If a status is required which cannot be retrieved by the slave it returns
        // fmi2Discard" (FMI 2.0.4, 4.2.3).
        let expect = if null_value {
            ERROR
        } else if answered {
            OK
        } else {
            Expect::Exactly(Status::Discard)
        };
        let what = format!("{f:?}(kind {kind}, null: {null_value})");
        if self.call(f, what, raw, expect)? && status(raw) == Status::Ok {
            if f == F::GetRealStatus {
                prop_assert!(x.is_finite(), "fmi2LastSuccessfulTime = {x}");
            } else {
                prop_assert_eq!(
                    b,
                    fmi2Boolean::from(self.terminated),
                    "fmi2GetBooleanStatus(fmi2Terminated); {}",
                    self.here()
                );
            }
        }
        Ok(())
    }

    /// Frees every FMU state still held (allowed in every live state).
    fn free_states(&mut self) -> R {
        let api = *self.inst.api();
        for slot in 0..SLOTS {
            if !self.slots[slot].is_null() {
                // SAFETY: a live state of this instance, freed once (the FMU clears the handle).
                let raw = unsafe { (api.fmi2FreeFMUstate)(self.inst.raw(), &mut self.slots[slot]) };
                self.check(F::FreeFmuState, "final fmi2FreeFMUstate".into(), raw, OK)?;
                prop_assert!(self.slots[slot].is_null());
            }
        }
        Ok(())
    }
}

fn ptr<T>(v: &[T], nulls: Nulls) -> *const T {
    if matches!(nulls, Nulls::Values | Nulls::EmptyAndNull) {
        null()
    } else {
        v.as_ptr()
    }
}

fn out_of_range(min: Option<f64>, max: Option<f64>, x: f64) -> bool {
    min.is_some_and(|m| x < m) || max.is_some_and(|m| x > m)
}

fn resolve_real(r: u32, p: RealPick) -> f64 {
    let row = by_value_reference(r);
    let start = row.and_then(|v| match v.start {
        Some(bearing_fmu::fmu::variables::Start::Real(x)) => Some(x),
        _ => None,
    });
    match p {
        RealPick::Start => start.unwrap_or(0.0),
        RealPick::Scaled(k) => start.unwrap_or(1.0) * k,
        RealPick::Min => row.and_then(|v| v.min).unwrap_or(-1.0),
        RealPick::Max => row.and_then(|v| v.max).unwrap_or(1.0),
        RealPick::Wild(x) => x,
    }
}

fn resolve_int(r: u32, p: IntPick) -> i32 {
    let start = by_value_reference(r).and_then(|v| match v.start {
        Some(bearing_fmu::fmu::variables::Start::Integer(n)) => Some(n),
        _ => None,
    });
    match p {
        IntPick::Start => start.unwrap_or(1),
        IntPick::Small(n) | IntPick::Wild(n) => n,
    }
}

/// One of the functions called with a NULL component (`None` for fmi2FreeInstance, which
/// returns nothing and must simply ignore it).
fn null_component_call(which: u8) -> Option<fmi2Status> {
    let api = *support::fmu().api();
    let c = null_mut();
    let r = [1u32];
    let mut x = [0.0f64];
    let mut n = [0 as fmi2Integer];
    let mut state: fmi2FMUstate = null_mut();
    // SAFETY: every function must check the component first; the other arguments are valid.
    unsafe {
        Some(match which % 12 {
            0 => (api.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0),
            1 => (api.fmi2EnterInitializationMode)(c),
            2 => (api.fmi2DoStep)(c, 0.0, 1e-3, 0),
            3 => (api.fmi2GetReal)(c, r.as_ptr(), 1, x.as_mut_ptr()),
            4 => (api.fmi2SetReal)(c, r.as_ptr(), 1, x.as_ptr()),
            5 => (api.fmi2GetInteger)(c, r.as_ptr(), 1, n.as_mut_ptr()),
            6 => (api.fmi2GetFMUstate)(c, &mut state),
            7 => (api.fmi2Reset)(c),
            8 => (api.fmi2Terminate)(c),
            9 => (api.fmi2GetRealStatus)(c, fmi2LastSuccessfulTime, x.as_mut_ptr()),
            10 => (api.fmi2SetDebugLogging)(c, 1, 0, null()),
            _ => {
                (api.fmi2FreeInstance)(c);
                return None;
            }
        })
    }
}

/// A short ordinary simulation: an outer defect, a changed load, 10 steps of 1 ms to a stop
/// time of 10 ms; every output and calculated parameter after each step, as bits.
fn normal_run(inst: &mut Instance) -> Vec<u64> {
    let ok = |s: Status, what: &str, inst: &Instance| {
        assert_eq!(
            s,
            Status::Ok,
            "{what}; the FMU logged:\n{}",
            show(&inst.log())
        );
    };
    let s = inst.set_integer(&[vr("defect.kind")], &[2]).unwrap();
    ok(s, "set defect.kind", inst);
    let s = inst
        .set_real(&[vr("defect.width"), vr("shaft.F_ext_x")], &[2e-3, 1500.0])
        .unwrap();
    ok(s, "set defect.width, shaft.F_ext_x", inst);
    ok(
        inst.setup_experiment(None, 0.0, Some(0.01)).unwrap(),
        "setup",
        inst,
    );
    ok(inst.enter_initialization_mode().unwrap(), "enter", inst);
    ok(inst.exit_initialization_mode().unwrap(), "exit", inst);
    let computed: Vec<_> = variables().iter().filter(|v| !v.is_settable()).collect();
    let reals: Vec<u32> = computed
        .iter()
        .filter(|v| v.ty == VarType::Real)
        .map(|v| v.value_reference)
        .collect();
    let ints: Vec<u32> = computed
        .iter()
        .filter(|v| matches!(v.ty, VarType::Integer | VarType::Choice(_)))
        .map(|v| v.value_reference)
        .collect();
    let bools: Vec<u32> = computed
        .iter()
        .filter(|v| v.ty == VarType::Boolean)
        .map(|v| v.value_reference)
        .collect();
    let mut out = Vec::new();
    for k in 0..10 {
        ok(
            inst.do_step(k as f64 * 1e-3, 1e-3).unwrap(),
            "fmi2DoStep",
            inst,
        );
        let mut x = vec![0.0; reals.len()];
        ok(inst.get_real(&reals, &mut x).unwrap(), "get_real", inst);
        let mut n = vec![0; ints.len()];
        ok(
            inst.get_integer(&ints, &mut n).unwrap(),
            "get_integer",
            inst,
        );
        let mut b = vec![false; bools.len()];
        ok(
            inst.get_boolean(&bools, &mut b).unwrap(),
            "get_boolean",
            inst,
        );
        out.extend(x.iter().map(|x| x.to_bits()));
        out.extend(n.iter().map(|&n| n as u32 as u64));
        out.extend(b.iter().map(|&b| u64::from(b)));
    }
    out
}

fn reference_run() -> &'static [u64] {
    static REFERENCE: OnceLock<Vec<u64>> = OnceLock::new();
    REFERENCE.get_or_init(|| normal_run(&mut instance("fuzz-reference")))
}

fn run_case(case: &Case, stats: &mut Stats) -> R {
    stats.sequences += 1;
    let inst = instance_with("fuzz", case.logging_on);
    let mut h = Harness {
        inst,
        st: St::Instantiated,
        stop: None,
        terminated: false,
        slots: [null_mut(); SLOTS],
        meta: [None; SLOTS],
        pool: Vec::new(),
        budget: STEP_BUDGET,
        trace: Vec::new(),
        stats,
    };
    h.inst.take_log();
    for op in &case.ops {
        h.run(op)?;
    }
    h.free_states()?;
    if case.reuse {
        // fmi2Reset is allowed in every state this FMU can reach; afterwards the instance must
        // behave exactly like a fresh one.
        h.simple(F::Reset)?;
        prop_assert_eq!(
            h.st,
            St::Instantiated,
            "fmi2Reset did not succeed; {}",
            h.here()
        );
        let got = normal_run(&mut h.inst);
        prop_assert!(
            got == reference_run(),
            "after fmi2Reset the instance does not run like a fresh one; {}",
            h.here()
        );
        h.stats.reused += 1;
    }
    // Dropping the wrapper calls fmi2FreeInstance, in whatever state the sequence left.
    Ok(())
}

fn cases_from_env() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(DEFAULT_CASES)
}

#[test]
fn random_call_sequences_never_crash_and_every_status_is_one_the_standard_allows() {
    let started = Instant::now();
    reference_run();
    let config = Config {
        cases: cases_from_env(),
        max_shrink_iters: 2000,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(
            "proptest-regressions/fuzz_call_sequences.txt",
        ))),
        source_file: Some(file!()),
        ..Config::default()
    };
    let stats = Mutex::new(Stats::default());
    let mut runner = TestRunner::new(config);
    let result = runner.run(&case(), |case| {
        let mut s = stats.lock().unwrap_or_else(|e| e.into_inner());
        run_case(&case, &mut s)
    });
    let s = stats.into_inner().unwrap_or_else(|e| e.into_inner());
    let mut by_status: BTreeMap<Status, usize> = BTreeMap::new();
    for ((_, st), n) in &s.statuses {
        *by_status.entry(*st).or_default() += n;
    }
    eprintln!(
        "call-sequence fuzz: {} sequences ({} reset and reused), {} FMI calls, {} in the wrong \
         state, {} with arguments that must be rejected, {} discarded steps, {} states \
         deserialized / {} buffers rejected, doSteps skipped: {} over budget, {} at the known \
         t + h == t hang; statuses {by_status:?}; {:.1} s",
        s.sequences,
        s.reused,
        s.calls,
        s.wrong_state,
        s.rejected_args,
        s.discards,
        s.deserialized_ok,
        s.deserialize_rejected,
        s.skipped_budget,
        s.skipped_known_hang,
        started.elapsed().as_secs_f64()
    );
    if std::env::var_os("FUZZ_VERBOSE").is_some() {
        for ((f, st), n) in &s.statuses {
            eprintln!("  {f:?} -> {st}: {n}");
        }
    }
    if let Err(e) = result {
        panic!("{e}");
    }
    // The sequences did reach the interesting places.
    assert!(
        s.statuses
            .keys()
            .any(|(f, st)| *f == F::DoStep && *st == Status::Ok),
        "no step succeeded"
    );
    assert!(s.wrong_state > 0 && s.rejected_args > 0);
    if s.sequences >= 100 {
        assert!(s.discards > 0, "no sequence provoked a discarded step");
        assert!(s.deserialized_ok > 0 && s.deserialize_rejected > 0);
    }
}

/// Regression test for a hang the fuzzer finds: when the FMU's time is so large that adding the
/// internal step does not change it (`t + solver.step == t`; with the default 6 us step from
/// about 3e10 s on), `solver::advance` loops forever without progress, so fmi2DoStep never
/// returns and the host hangs. Any status is acceptable here (fmi2Error with a reason would be
/// the natural one); not returning is not. The call runs on its own thread and is given 20 s
/// (it takes microseconds when it returns); if it hangs, the thread is left spinning until the
/// test process exits.
#[test]
fn a_step_at_a_large_time_returns_instead_of_looping_forever() {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut inst = instance("large-time");
        let start = 1e15;
        let r = (
            inst.setup_experiment(None, start, None).unwrap(),
            inst.enter_initialization_mode().unwrap(),
            inst.exit_initialization_mode().unwrap(),
        );
        assert_eq!(
            r,
            (Status::Ok, Status::Ok, Status::Ok),
            "{}",
            show(&inst.log())
        );
        let s = inst.do_step(start, 1.0).unwrap();
        let _ = tx.send((s, inst.take_log()));
    });
    match rx.recv_timeout(Duration::from_secs(20)) {
        Ok((s, log)) => eprintln!("fmi2DoStep(1e15, 1.0) returned {s}:\n{}", show(&log)),
        Err(_) => panic!(
            "fmi2DoStep(1e15, 1.0) after fmi2SetupExperiment(startTime = 1e15) did not return \
             within 20 s: at t = 1e15, t + solver.step (6e-6) == t, so the internal loop never \
             advances (src/solver/mod.rs `advance`: `while *t < t_end {{ ... *t = *t + h }}`)"
        ),
    }
}
