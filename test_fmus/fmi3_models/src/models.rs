//! The three models: their variables and equations. No FMI here.

/// A variable's type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ty {
    Float64,
    Int32,
    Boolean,
}

impl Ty {
    pub fn name(self) -> &'static str {
        match self {
            Ty::Float64 => "Float64",
            Ty::Int32 => "Int32",
            Ty::Boolean => "Boolean",
        }
    }
}

/// A value of one variable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Val {
    F(f64),
    I(i32),
    B(bool),
}

impl Val {
    pub fn ty(self) -> Ty {
        match self {
            Val::F(_) => Ty::Float64,
            Val::I(_) => Ty::Int32,
            Val::B(_) => Ty::Boolean,
        }
    }

    /// The `start` attribute.
    pub fn literal(self) -> String {
        match self {
            Val::F(x) => format!("{x:?}"),
            Val::I(i) => i.to_string(),
            Val::B(b) => b.to_string(),
        }
    }

    pub fn f(self) -> f64 {
        match self {
            Val::F(x) => x,
            Val::I(i) => i as f64,
            Val::B(b) => b as i32 as f64,
        }
    }
}

/// One variable. Its value reference is its index in [`Model::vars`] (0 is `time`).
#[derive(Clone, Copy, Debug)]
pub struct Var {
    pub name: &'static str,
    pub ty: Ty,
    pub causality: &'static str,
    pub variability: &'static str,
    pub initial: Option<&'static str>,
    pub start: Option<Val>,
    pub description: &'static str,
}

impl Var {
    /// May the importer set it (inputs and parameters)?
    pub fn settable(&self) -> bool {
        matches!(self.causality, "input" | "parameter")
    }
}

const fn var(
    name: &'static str,
    ty: Ty,
    causality: &'static str,
    variability: &'static str,
    initial: Option<&'static str>,
    start: Option<Val>,
    description: &'static str,
) -> Var {
    Var {
        name,
        ty,
        causality,
        variability,
        initial,
        start,
        description,
    }
}

const TIME: Var = var(
    "time",
    Ty::Float64,
    "independent",
    "continuous",
    None,
    None,
    "simulation time",
);

/// A model: its description and its equations over the value vector (index = value
/// reference).
#[derive(Debug)]
pub struct Model {
    pub id: &'static str,
    pub token: &'static str,
    pub description: &'static str,
    pub vars: &'static [Var],
    pub fixed_internal_step: Option<f64>,
    pub stop_time: f64,
    /// Outputs from inputs and parameters (after every set and at the end of initialization).
    pub calculate: fn(&mut [Val]),
    /// Advance from `t` by `h`.
    pub step: fn(&mut [Val], f64, f64),
}

impl Model {
    /// The start values (`time` reads the current time and has none: 0 here).
    pub fn start_values(&self) -> Vec<Val> {
        self.vars
            .iter()
            .map(|v| {
                v.start.unwrap_or(match v.ty {
                    Ty::Float64 => Val::F(0.0),
                    Ty::Int32 => Val::I(0),
                    Ty::Boolean => Val::B(false),
                })
            })
            .collect()
    }
}

/// Feedthrough3: outputs equal inputs; the continuous output adds the tunable parameter.
pub const FEEDTHROUGH: Model = Model {
    id: "Feedthrough3",
    token: "{6b1d3f0e-7f0a-4c1e-9a57-f3e0a1b2c301}",
    description: "Float64, Int32 and Boolean inputs fed through to outputs",
    vars: &[
        TIME,
        var(
            "Float64_tunable_parameter",
            Ty::Float64,
            "parameter",
            "tunable",
            Some("exact"),
            Some(Val::F(0.0)),
            "added to the continuous output",
        ),
        var(
            "Float64_continuous_input",
            Ty::Float64,
            "input",
            "continuous",
            None,
            Some(Val::F(0.0)),
            "continuous input",
        ),
        var(
            "Float64_continuous_output",
            Ty::Float64,
            "output",
            "continuous",
            Some("calculated"),
            None,
            "continuous input + parameter",
        ),
        var(
            "Float64_discrete_input",
            Ty::Float64,
            "input",
            "discrete",
            None,
            Some(Val::F(0.0)),
            "discrete input",
        ),
        var(
            "Float64_discrete_output",
            Ty::Float64,
            "output",
            "discrete",
            Some("calculated"),
            None,
            "discrete input",
        ),
        var(
            "Int32_input",
            Ty::Int32,
            "input",
            "discrete",
            None,
            Some(Val::I(0)),
            "integer input",
        ),
        var(
            "Int32_output",
            Ty::Int32,
            "output",
            "discrete",
            Some("calculated"),
            None,
            "integer input",
        ),
        var(
            "Boolean_input",
            Ty::Boolean,
            "input",
            "discrete",
            None,
            Some(Val::B(false)),
            "boolean input",
        ),
        var(
            "Boolean_output",
            Ty::Boolean,
            "output",
            "discrete",
            Some("calculated"),
            None,
            "boolean input",
        ),
    ],
    fixed_internal_step: None,
    stop_time: 2.0,
    calculate: |v| {
        v[3] = Val::F(v[2].f() + v[1].f());
        v[5] = v[4];
        v[7] = v[6];
        v[9] = v[8];
    },
    step: |v, _, _| (FEEDTHROUGH.calculate)(v),
};

/// Dahlquist3: dx/dt = -k x by forward Euler, internal steps of at most 0.1.
pub const DAHLQUIST: Model = Model {
    id: "Dahlquist3",
    token: "{6b1d3f0e-7f0a-4c1e-9a57-f3e0a1b2c302}",
    description: "the test equation dx/dt = -k x, forward Euler",
    vars: &[
        TIME,
        var(
            "x",
            Ty::Float64,
            "output",
            "continuous",
            Some("exact"),
            Some(Val::F(1.0)),
            "the state",
        ),
        var(
            "k",
            Ty::Float64,
            "parameter",
            "fixed",
            Some("exact"),
            Some(Val::F(1.0)),
            "the rate",
        ),
    ],
    fixed_internal_step: Some(0.1),
    stop_time: 10.0,
    calculate: |_| {},
    step: |v, _, h| {
        let n = (h / 0.1 - 1e-9).ceil().max(1.0) as u64;
        let dt = h / n as f64;
        let k = v[2].f();
        let mut x = v[1].f();
        for _ in 0..n {
            x += dt * (-k * x);
        }
        v[1] = Val::F(x);
    },
};

/// Stair3: a counter starting at 1, one up at every whole second reached.
pub const STAIR: Model = Model {
    id: "Stair3",
    token: "{6b1d3f0e-7f0a-4c1e-9a57-f3e0a1b2c303}",
    description: "an Int32 counter stepping up by one every second",
    vars: &[
        TIME,
        var(
            "counter",
            Ty::Int32,
            "output",
            "discrete",
            Some("exact"),
            Some(Val::I(1)),
            "1 + the whole seconds passed",
        ),
    ],
    fixed_internal_step: None,
    stop_time: 10.0,
    calculate: |_| {},
    step: |v, t, h| {
        // Whole seconds reached by t + h, with a margin for the rounding of t + h.
        let end = t + h;
        v[1] = Val::I(1 + (end + 1e-9 * end.abs().max(1.0)).floor() as i32);
    },
};

/// Every model.
pub const MODELS: [&Model; 3] = [&FEEDTHROUGH, &DAHLQUIST, &STAIR];

/// The model of an instantiation token.
pub fn by_token(token: &str) -> Option<&'static Model> {
    MODELS.into_iter().find(|m| m.token == token)
}
