//! The fuzzer's vocabulary: one [`Action`] per fmi2 call (all 34, on one of two instances or
//! on none), with the argument kinds a host can pass without undefined behaviour, and the
//! proptest strategies that draw them. The arguments are symbolic (`TimeArg::Current`,
//! `Handle::Live(i)`) and resolved against the run's state when executed, so that a shrunk
//! sequence still means something.
#![allow(dead_code)]
mod args;

use crate::robust_model::{nbr_vr, param_vr};
pub use args::*;
use proptest::prelude::*;
use proptest::sample::select;

/// One call on an instance.
#[derive(Clone, Debug)]
pub enum Op {
    /// On or off, category indices (logEvents, logStatusWarning, logStatusError, an unknown
    /// name, a NULL entry), a NULL array.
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
        1 => (any::<bool>(), prop::collection::vec(0..5usize, 0..3), any::<bool>())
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
        2 => (prop::collection::vec(((0..15u32).prop_map(|j| VrArg::Any(nbr_vr(j as usize, 3))), boolean()), 1..6), Just(Nulls::None))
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

/// What a well-behaved master does to bring instance `i` to stepComplete, with a formation,
/// an integrator, an observer kind and sometimes a gain K of its choice.
fn init_chunk(i: usize) -> impl Strategy<Value = Vec<Action>> {
    let structure = (1..3i32, 1..3i32, 1..4i32, any::<bool>());
    let gain = prop::option::of(prop_oneof![(-3.0..3.0f64), Just(0.0)]);
    (prop::option::of(-5.0..5.0f64), structure, gain).prop_map(
        move |(start, (formation, integrator, kind, observer), gain)| {
            let mut ops = Vec::new();
            if let Some(start) = start {
                ops.push(Op::Setup(RealArg::Plain(start), None));
            }
            ops.push(Op::EnterInit);
            let vrs = ["formation", "observer_integrator", "observer_kind"].map(param_vr);
            let integers = vrs
                .into_iter()
                .map(VrArg::Param)
                .zip([formation, integrator, kind]);
            ops.push(Op::SetInteger(integers.collect(), Nulls::None));
            let observer = (VrArg::Param(param_vr("use_observer")), observer as i32);
            ops.push(Op::SetBoolean(vec![observer], Nulls::None));
            if let Some(k) = gain {
                let k = (VrArg::Param(param_vr("K")), RealArg::Plain(k));
                ops.push(Op::SetReal(vec![k], Nulls::None));
            }
            ops.push(Op::ExitInit);
            ops.into_iter().map(|op| Action::On(i, op)).collect()
        },
    )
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
                    .map(|(j, b)| (VrArg::Any(nbr_vr(j as usize, 3)), b))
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
