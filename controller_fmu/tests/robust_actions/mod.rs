//! The fuzzer's vocabulary: one [`Action`] per fmi2 call (all 34, on one of two instances or
//! on none), with the argument kinds a host can pass without undefined behaviour, and the
//! proptest strategies that draw them. The arguments are symbolic (`TimeArg::Current`,
//! `Handle::Live(i)`) and resolved against the run's state when executed, so that a shrunk
//! sequence still means something.
#![allow(dead_code)]
use proptest::prelude::*;
use proptest::sample::select;

/// A real number: mostly ordinary, sometimes the values that break code.
#[derive(Clone, Copy, Debug)]
pub enum RealArg {
    Plain(f64),
    Special(f64),
}

impl RealArg {
    pub fn value(self) -> f64 {
        match self {
            RealArg::Plain(x) | RealArg::Special(x) => x,
        }
    }
}

pub const SPECIAL_REALS: [f64; 16] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    f64::MAX,
    f64::MIN,
    f64::MIN_POSITIVE,
    5e-324,
    1e300,
    -1e300,
    1e4,
    1e6,
    -1.0,
    1.0,
    2.0,
];

pub fn real() -> impl Strategy<Value = RealArg> {
    prop_oneof![
        6 => (-3.0..3.0f64).prop_map(RealArg::Plain),
        2 => (-60.0..60.0f64).prop_map(RealArg::Plain),
        2 => select(&SPECIAL_REALS[..]).prop_map(RealArg::Special),
    ]
}

/// A value reference.
#[derive(Clone, Copy, Debug)]
pub enum VrArg {
    /// One of the inputs (own or neighbour), the usual target of a host.
    Input(u32),
    Param(u32),
    /// Any existing value reference, outputs included.
    Any(u32),
    Unknown(u32),
    Huge(u32),
}

impl VrArg {
    pub fn resolve(self) -> u32 {
        match self {
            VrArg::Input(i) => {
                // 6 own inputs, then 4 inputs per neighbour block of 9.
                if i < 6 {
                    18 + i
                } else {
                    let k = i - 6;
                    30 + 9 * (k / 4) + k % 4
                }
            }
            VrArg::Param(p) => p,
            VrArg::Any(vr) | VrArg::Unknown(vr) | VrArg::Huge(vr) => vr,
        }
    }
}

pub fn vr() -> impl Strategy<Value = VrArg> {
    prop_oneof![
        6 => (0..6 + 4 * 15u32).prop_map(VrArg::Input),
        3 => (0..18u32).prop_map(VrArg::Param),
        2 => (0..165u32).prop_map(VrArg::Any),
        1 => (165..100_000u32).prop_map(VrArg::Unknown),
        1 => select(&[u32::MAX, u32::MAX - 1, 1 << 31, 165][..]).prop_map(VrArg::Huge),
    ]
}

/// NULL in place of the arrays of a get or set call.
#[derive(Clone, Copy, Debug)]
pub enum Nulls {
    None,
    Refs,
    Values,
    Both,
}

pub fn nulls() -> impl Strategy<Value = Nulls> {
    prop_oneof![
        12 => Just(Nulls::None),
        1 => Just(Nulls::Refs),
        1 => Just(Nulls::Values),
        1 => Just(Nulls::Both),
    ]
}

/// fmi2DoStep's currentCommunicationPoint.
#[derive(Clone, Copy, Debug)]
pub enum TimeArg {
    /// The model's current communication point.
    Current,
    /// Within the tolerance of it (a master's `start + n * h`).
    NearlyCurrent,
    /// The current point plus this offset (usually outside the tolerance).
    Offset(f64),
    Absolute(RealArg),
}

pub fn time_arg() -> impl Strategy<Value = TimeArg> {
    prop_oneof![
        14 => Just(TimeArg::Current),
        2 => Just(TimeArg::NearlyCurrent),
        1 => select(&[0.05, -0.05, 1e-6, -1e-3, 1.0][..]).prop_map(TimeArg::Offset),
        1 => real().prop_map(TimeArg::Absolute),
    ]
}

pub fn step_size() -> impl Strategy<Value = RealArg> {
    prop_oneof![
        12 => (0.001..0.2f64).prop_map(RealArg::Plain),
        1 => (0.2..5.0f64).prop_map(RealArg::Plain),
        2 => select(&SPECIAL_REALS[..]).prop_map(RealArg::Special),
        1 => select(&[-0.05, 1e-300, 1e308][..]).prop_map(RealArg::Special),
    ]
}

/// An fmi2FMUstate value passed to a call.
#[derive(Clone, Copy, Debug)]
pub enum Handle {
    Null,
    /// The i-th (modulo) live state of this instance.
    Live(usize),
    /// The i-th (modulo) live state of the other instance.
    Foreign(usize),
    /// The i-th (modulo) state freed earlier: the FMU must look it up, never follow it.
    Stale(usize),
    /// The address of a buffer of the test's that is no FMU state at all.
    Garbage,
}

pub fn handle() -> impl Strategy<Value = Handle> {
    prop_oneof![
        8 => any::<usize>().prop_map(Handle::Live),
        1 => Just(Handle::Null),
        1 => any::<usize>().prop_map(Handle::Foreign),
        1 => any::<usize>().prop_map(Handle::Stale),
        1 => Just(Handle::Garbage),
    ]
}

/// What fmi2GetFMUstate, fmi2FreeFMUstate and fmi2DeSerializeFMUstate are given as the
/// `fmi2FMUstate*`: NULL, or a pointer to a variable holding a handle.
#[derive(Clone, Copy, Debug)]
pub enum Target {
    NullPointer,
    Holding(Handle),
}

pub fn get_target() -> impl Strategy<Value = Target> {
    prop_oneof![
        8 => Just(Target::Holding(Handle::Null)),
        3 => handle().prop_map(Target::Holding),
        1 => Just(Target::NullPointer),
    ]
}

pub fn free_target() -> impl Strategy<Value = Target> {
    prop_oneof![
        8 => handle().prop_map(Target::Holding),
        1 => Just(Target::NullPointer),
    ]
}

/// Bytes given to fmi2DeSerializeFMUstate.
#[derive(Clone, Debug)]
pub enum Blob {
    /// The i-th (modulo) serialized state of the run.
    Pool(usize),
    Truncated(usize, usize),
    BitFlip(usize, usize, u8),
    Random(Vec<u8>),
    /// A NULL buffer with this size.
    Null(usize),
}

pub fn blob() -> impl Strategy<Value = Blob> {
    prop_oneof![
        6 => any::<usize>().prop_map(Blob::Pool),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(i, n)| Blob::Truncated(i, n)),
        1 => (any::<usize>(), any::<usize>(), 0..8u8).prop_map(|(i, p, b)| Blob::BitFlip(i, p, b)),
        1 => prop::collection::vec(any::<u8>(), 0..200).prop_map(Blob::Random),
        1 => select(&[0usize, 1, 4096][..]).prop_map(Blob::Null),
    ]
}

/// A bad fmi2Instantiate: each must return NULL, logging why when it has a logger.
#[derive(Clone, Copy, Debug)]
pub enum BadInstantiate {
    WrongGuid,
    ModelExchange,
    UnknownType(i32),
    NullName,
    NullGuid,
    NullCallbacks,
    NotAFileUri,
    OtherHost,
    BadPercentEscape,
    BrokenConfig,
    ConfigOutOfRange,
}

pub fn bad_instantiate() -> impl Strategy<Value = BadInstantiate> {
    use BadInstantiate::*;
    select(vec![
        WrongGuid,
        ModelExchange,
        UnknownType(-1),
        UnknownType(2),
        UnknownType(i32::MIN),
        NullName,
        NullGuid,
        NullCallbacks,
        NotAFileUri,
        OtherHost,
        BadPercentEscape,
        BrokenConfig,
        ConfigOutOfRange,
    ])
}

/// Where a good instance finds its resources.
#[derive(Clone, Copy, Debug)]
pub enum Resources {
    None,
    /// A directory whose config.txt says max_vehicles = 16.
    Config16,
    /// A directory without config.txt: the default group size.
    Missing,
}

/// One call on an instance.
#[derive(Clone, Debug)]
pub enum Op {
    SetDebugLogging(bool, Vec<usize>, bool),
    Setup(RealArg, Option<RealArg>),
    EnterInit,
    ExitInit,
    Terminate,
    Reset,
    GetReal(Vec<VrArg>, Nulls),
    GetInteger(Vec<VrArg>, Nulls),
    GetBoolean(Vec<VrArg>, Nulls),
    GetString(Vec<VrArg>, Nulls),
    SetReal(Vec<(VrArg, RealArg)>, Nulls),
    SetInteger(Vec<(VrArg, i32)>, Nulls),
    SetBoolean(Vec<(VrArg, i32)>, Nulls),
    SetString(Vec<VrArg>, Nulls),
    GetState(Target),
    SetState(Handle),
    FreeState(Target),
    StateSize(Handle, bool),
    Serialize(Handle, i64, bool),
    Deserialize(Blob, Target),
    DirectionalDerivative(usize),
    SetInputDerivatives(usize),
    GetOutputDerivatives(usize),
    DoStep(TimeArg, RealArg, bool),
    CancelStep,
    GetStatus(i32),
    GetRealStatus(i32, bool),
    GetIntegerStatus(i32),
    GetBooleanStatus(i32, bool),
    GetStringStatus(i32),
}

/// One step of a sequence.
#[derive(Clone, Debug)]
pub enum Action {
    /// A call on instance 0 or 1.
    On(usize, Op),
    /// Free instance i (fmi2FreeInstance, its FMU states with it) and make a fresh one.
    Recreate(usize, Resources, bool),
    BadInstantiate(BadInstantiate),
    /// The i-th (modulo 20) call with a NULL instance.
    NullInstance(usize),
    Platform,
    Version,
}

fn status_kind() -> impl Strategy<Value = i32> {
    prop_oneof![4 => 0..4i32, 1 => select(&[-1, 4, 99, i32::MIN][..])]
}

fn integer() -> impl Strategy<Value = i32> {
    prop_oneof![6 => 0..4i32, 1 => select(&[-1, 7, i32::MIN, i32::MAX][..])]
}

fn boolean() -> impl Strategy<Value = i32> {
    prop_oneof![8 => 0..2i32, 1 => select(&[2, -1, i32::MIN][..])]
}

fn vrs() -> impl Strategy<Value = Vec<VrArg>> {
    prop::collection::vec(vr(), 0..6)
}

fn set_real_items() -> impl Strategy<Value = Vec<(VrArg, RealArg)>> {
    prop::collection::vec((vr(), real()), 0..8)
}

pub fn op() -> impl Strategy<Value = Op> {
    let lifecycle = prop_oneof![
        3 => (real(), prop::option::of(real())).prop_map(|(a, b)| Op::Setup(a, b)),
        6 => Just(Op::EnterInit),
        6 => Just(Op::ExitInit),
        1 => Just(Op::Terminate),
        1 => Just(Op::Reset),
        1 => (any::<bool>(), prop::collection::vec(0..4usize, 0..3), any::<bool>())
            .prop_map(|(on, c, null)| Op::SetDebugLogging(on, c, null)),
    ];
    let values = prop_oneof![
        3 => (vrs(), nulls()).prop_map(|(v, n)| Op::GetReal(v, n)),
        1 => (vrs(), nulls()).prop_map(|(v, n)| Op::GetInteger(v, n)),
        1 => (vrs(), nulls()).prop_map(|(v, n)| Op::GetBoolean(v, n)),
        1 => (vrs(), nulls()).prop_map(|(v, n)| Op::GetString(v, n)),
        8 => (set_real_items(), nulls()).prop_map(|(v, n)| Op::SetReal(v, n)),
        2 => (prop::collection::vec((vr(), integer()), 0..4), nulls())
            .prop_map(|(v, n)| Op::SetInteger(v, n)),
        2 => (prop::collection::vec((vr(), boolean()), 0..6), nulls())
            .prop_map(|(v, n)| Op::SetBoolean(v, n)),
        2 => (prop::collection::vec(((0..15u32).prop_map(|j| VrArg::Any(33 + 9 * j)), boolean()), 1..6), Just(Nulls::None))
            .prop_map(|(v, n)| Op::SetBoolean(v, n)),
        1 => (vrs(), nulls()).prop_map(|(v, n)| Op::SetString(v, n)),
    ];
    let states = prop_oneof![
        3 => get_target().prop_map(Op::GetState),
        3 => handle().prop_map(Op::SetState),
        2 => free_target().prop_map(Op::FreeState),
        1 => (handle(), prop::bool::weighted(0.1)).prop_map(|(h, n)| Op::StateSize(h, n)),
        2 => (handle(), prop_oneof![8 => Just(0i64), 1 => -1..=1i64], prop::bool::weighted(0.1))
            .prop_map(|(h, d, n)| Op::Serialize(h, d, n)),
        2 => (blob(), get_target()).prop_map(|(b, t)| Op::Deserialize(b, t)),
    ];
    let rest = prop_oneof![
        Just(Op::CancelStep),
        (0..3usize).prop_map(Op::DirectionalDerivative),
        (0..3usize).prop_map(Op::SetInputDerivatives),
        (0..3usize).prop_map(Op::GetOutputDerivatives),
        status_kind().prop_map(Op::GetStatus),
        (status_kind(), prop::bool::weighted(0.1)).prop_map(|(k, n)| Op::GetRealStatus(k, n)),
        status_kind().prop_map(Op::GetIntegerStatus),
        (status_kind(), prop::bool::weighted(0.1)).prop_map(|(k, n)| Op::GetBooleanStatus(k, n)),
        status_kind().prop_map(Op::GetStringStatus),
    ];
    let step = (time_arg(), step_size(), any::<bool>()).prop_map(|(t, h, n)| Op::DoStep(t, h, n));
    prop_oneof![
        6 => lifecycle,
        10 => values,
        4 => states,
        2 => rest,
        12 => step,
    ]
}

pub fn action() -> impl Strategy<Value = Action> {
    let resources = prop_oneof![
        4 => Just(Resources::None),
        1 => Just(Resources::Config16),
        1 => Just(Resources::Missing),
    ];
    prop_oneof![
        60 => op().prop_map(|op| Action::On(0, op)),
        15 => op().prop_map(|op| Action::On(1, op)),
        1 => (0..2usize, resources, any::<bool>()).prop_map(|(i, r, l)| Action::Recreate(i, r, l)),
        1 => bad_instantiate().prop_map(Action::BadInstantiate),
        1 => (0..20usize).prop_map(Action::NullInstance),
        1 => prop_oneof![Just(Action::Platform), Just(Action::Version)],
    ]
}

/// What a well-behaved master does to bring instance `i` to stepComplete.
fn init_chunk(i: usize) -> impl Strategy<Value = Vec<Action>> {
    (prop::option::of(-5.0..5.0f64), any::<bool>()).prop_map(move |(start, observer)| {
        let mut ops = Vec::new();
        if let Some(start) = start {
            ops.push(Op::Setup(RealArg::Plain(start), None));
        }
        ops.push(Op::EnterInit);
        if observer {
            ops.push(Op::SetBoolean(vec![(VrArg::Param(1), 1)], Nulls::None));
        }
        ops.push(Op::ExitInit);
        ops.into_iter().map(|op| Action::On(i, op)).collect()
    })
}

/// A master's co-simulation loop on instance `i`: inputs, then a step, k times.
fn run_chunk(i: usize) -> impl Strategy<Value = Vec<Action>> {
    let one_step = (
        prop::collection::vec(
            ((0..6 + 4 * 15u32).prop_map(VrArg::Input), (-30.0..30.0f64)),
            1..12,
        ),
        prop::collection::vec((0..15u32, 0..2i32), 0..3),
        0.01..0.2f64,
    );
    prop::collection::vec(one_step, 1..25).prop_map(move |steps| {
        let mut actions = Vec::new();
        for (inputs, valid, h) in steps {
            let reals = inputs
                .into_iter()
                .map(|(v, x)| (v, RealArg::Plain(x)))
                .collect();
            actions.push(Action::On(i, Op::SetReal(reals, Nulls::None)));
            if !valid.is_empty() {
                let flags = valid
                    .into_iter()
                    .map(|(j, b)| (VrArg::Any(33 + 9 * j), b))
                    .collect();
                actions.push(Action::On(i, Op::SetBoolean(flags, Nulls::None)));
            }
            actions.push(Action::On(
                i,
                Op::DoStep(TimeArg::Current, RealArg::Plain(h), true),
            ));
        }
        actions
    })
}

/// A sequence: runs of random actions, with now and then a proper initialisation or a
/// stretch of a proper co-simulation loop in between (so that deep states are reached).
pub fn sequence(max_chunks: usize) -> impl Strategy<Value = Vec<Action>> {
    let chunk = prop_oneof![
        8 => prop::collection::vec(action(), 1..12),
        1 => prop_oneof![3 => init_chunk(0), 1 => init_chunk(1)],
        2 => prop_oneof![3 => run_chunk(0), 1 => run_chunk(1)],
    ];
    prop::collection::vec(chunk, 1..max_chunks)
        .prop_map(|chunks| chunks.into_iter().flatten().collect())
}
