//! The kinds of argument the fuzzer passes: reals, value references, NULL arrays, time
//! points, FMU-state handles and pointers to them, serialized bytes, bad instantiations.
use crate::robust_model::{nbr_vr, N_PARAMS, N_VARS, OWN_BASE};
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
                    OWN_BASE as u32 + i
                } else {
                    let k = (i - 6) as usize;
                    nbr_vr(k / 4, k % 4)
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
        3 => (0..N_PARAMS as u32).prop_map(VrArg::Param),
        2 => (0..N_VARS).prop_map(VrArg::Any),
        1 => (N_VARS..100_000u32).prop_map(VrArg::Unknown),
        1 => select(vec![u32::MAX, u32::MAX - 1, 1 << 31, N_VARS]).prop_map(VrArg::Huge),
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
