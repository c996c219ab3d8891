//! The plant document: a plant of the paper's class written as equations
//! (`docs/plants.md`, "A plant from equations"), and its validation into
//! [`Equations`]. Every rejection names the offending field as a JSON Pointer below the
//! document's own pointer (`/plant` in a scenario) and says what is wrong in words.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use crate::equations::parse::{parse, Expr, Func, Node};
use crate::equations::tape::{Symbol, Tape};
use crate::equations::{ActuatorChannel, Channel, Equations, StateChannel};
use crate::error::{pointer, pointer_segment, ValidationError};

/// The most states (and actuators) a plant document may have.
pub const MAX_STATES: usize = 16;

/// The most parameters a plant document may have.
pub const MAX_PARAMETERS: usize = 1000;

/// Names the expressions reserve: the constant `pi` and the functions.
pub fn reserved() -> impl Iterator<Item = &'static str> {
    std::iter::once("pi").chain(Func::ALL.iter().map(|(n, _)| *n))
}

/// A number, or an expression (a string) in the parameters (and, for an actuator's trim,
/// the states at their initial values).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(untagged, try_from = "Value")]
pub enum Quantity {
    /// A number, in the quantity's unit.
    Number(f64),
    /// An expression in the parameters (`"0.5 * rho * S"`).
    Expression(String),
}

impl TryFrom<Value> for Quantity {
    type Error = String;
    fn try_from(value: Value) -> Result<Self, String> {
        match value {
            Value::Number(n) => n.as_f64().map(Quantity::Number).ok_or_else(|| "not a finite number".into()),
            Value::String(s) => Ok(Quantity::Expression(s)),
            _ => Err("must be a number or an expression (a string)".into()),
        }
    }
}

/// A state: `x_i`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[cfg_attr(feature = "openapi", schema(as = EquationState))]
#[serde(deny_unknown_fields)]
pub struct StateDocument {
    /// The name in the equations.
    pub name: String,
    /// Its unit (`1` when dimensionless).
    #[serde(default = "dimensionless")]
    pub unit: String,
    /// Its initial value `x_i(0)`.
    pub initial: Quantity,
    /// The state must stay above this (the domain of `f`; none by default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<Quantity>,
    /// The state must stay below this (none by default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<Quantity>,
    /// What the state is, in words.
    #[serde(default)]
    pub description: String,
}

/// An actuator: `u_i`, delivered as `sigma_i u_i` (eq. 2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[cfg_attr(feature = "openapi", schema(as = EquationActuator))]
#[serde(deny_unknown_fields)]
pub struct ActuatorDocument {
    /// The name in the equations: there it stands for the delivered value `sigma_i u_i`.
    pub name: String,
    /// Its unit (`1` when dimensionless).
    #[serde(default = "dimensionless")]
    pub unit: String,
    /// Lower command limit (none by default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<Quantity>,
    /// Upper command limit (none by default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<Quantity>,
    /// The command at the initial state (the input filter's `u_n(0)`, eq. 19); it may use
    /// the states, at their initial values.
    pub trim: Quantity,
    /// What the actuator is, in words.
    #[serde(default)]
    pub description: String,
}

fn dimensionless() -> String {
    "1".into()
}

/// A plant of the paper's class, `x' = f(x, sigma u) + d(t)`, as a document.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[cfg_attr(feature = "openapi", schema(as = EquationPlant))]
#[serde(deny_unknown_fields)]
pub struct PlantDocument {
    /// The plant's name (the scenario's `plant.name`, the results' `plant`).
    pub name: String,
    /// What the plant is, in words.
    #[serde(default)]
    pub description: String,
    /// The states `x`, in order.
    pub states: Vec<StateDocument>,
    /// As many as the states (`r = m`).
    pub actuators: Vec<ActuatorDocument>,
    /// Named constants: numbers, or expressions in other parameters.
    #[serde(default)]
    pub parameters: BTreeMap<String, Quantity>,
    /// The rate of each state, by the state's name.
    pub f: BTreeMap<String, String>,
    /// Whether the actuators clamp the command to their limits (`min`, `max`), as a built-in
    /// plant's `saturate` (off by default).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub saturate: bool,
    /// Gains for this plant, merged key by key over the defaults as a scenario's `gains`
    /// (the scenario's own `gains` merge over these).
    #[serde(default, skip_serializing_if = "Map::is_empty")]
    pub gains: Map<String, Value>,
}

impl PlantDocument {
    /// Reads a plant document from JSON (`at` is its pointer, `/plant` in a scenario).
    pub fn from_value(value: Value, at: &str) -> Result<Self, ValidationError> {
        serde_path_to_error::deserialize(value)
            .map_err(|e| ValidationError::new(&format!("{at}{}", pointer(e.path())), e.into_inner().to_string()))
    }

    /// Validates the document and compiles its equations; errors point below `at`.
    pub fn compile(&self, at: &str) -> Result<Arc<Equations>, ValidationError> {
        let err = |field: &str, message: String| ValidationError::new(&format!("{at}{field}"), message);
        if self.name.trim().is_empty() {
            return Err(err("/name", "must name the plant".into()));
        }
        let n = self.states.len();
        if n == 0 || n > MAX_STATES {
            return Err(err("/states", format!("must list 1 to {MAX_STATES} states, not {n}")));
        }
        if self.actuators.len() != n {
            return Err(err(
                "/actuators",
                format!(
                    "{n} state{} but {} actuator{}: the design needs as many actuators as states (r = m)",
                    plural(n),
                    self.actuators.len(),
                    plural(self.actuators.len())
                ),
            ));
        }
        if self.parameters.len() > MAX_PARAMETERS {
            return Err(err("/parameters", format!("more than {MAX_PARAMETERS} parameters")));
        }
        self.check_names(&err)?;
        let channels = self.channel_names();
        let parameters = self.parameters(&err)?;
        let constant =
            |field: &str, q: &Quantity| evaluate(q, &parameters, &[], &[], &channels).map_err(|m| err(field, m));

        let mut states = Vec::with_capacity(n);
        for (i, s) in self.states.iter().enumerate() {
            let initial = constant(&format!("/states/{i}/initial"), &s.initial)?;
            let bound = |key: &str, q: &Option<Quantity>, default: f64| match q {
                Some(q) => constant(&format!("/states/{i}/{key}"), q),
                None => Ok(default),
            };
            let domain = [bound("min", &s.min, f64::NEG_INFINITY)?, bound("max", &s.max, f64::INFINITY)?];
            if !(domain[0] < initial && initial < domain[1]) {
                return Err(err(
                    &format!("/states/{i}/initial"),
                    format!(
                        "the initial value {initial} lies outside the state's domain ({}, {})",
                        domain[0], domain[1]
                    ),
                ));
            }
            states.push(StateChannel { channel: channel(&s.name, &s.unit, &s.description), initial, domain });
        }
        let state_names: Vec<&str> = self.states.iter().map(|s| s.name.as_str()).collect();
        let initial: Vec<f64> = states.iter().map(|s| s.initial).collect();

        let mut actuators = Vec::with_capacity(n);
        for (i, a) in self.actuators.iter().enumerate() {
            let bound = |key: &str, q: &Option<Quantity>, default: f64| match q {
                Some(q) => constant(&format!("/actuators/{i}/{key}"), q),
                None => Ok(default),
            };
            let limits = [bound("min", &a.min, f64::NEG_INFINITY)?, bound("max", &a.max, f64::INFINITY)?];
            if limits[0] >= limits[1] {
                return Err(err(
                    &format!("/actuators/{i}/max"),
                    format!("the upper limit {} is not above the lower {}", limits[1], limits[0]),
                ));
            }
            let trim = evaluate(&a.trim, &parameters, &state_names, &initial, &channels)
                .map_err(|m| err(&format!("/actuators/{i}/trim"), m))?;
            if !(limits[0] <= trim && trim <= limits[1]) {
                return Err(err(
                    &format!("/actuators/{i}/trim"),
                    format!("the trim {trim} lies outside the limits [{}, {}]", limits[0], limits[1]),
                ));
            }
            actuators.push(ActuatorChannel { channel: channel(&a.name, &a.unit, &a.description), limits, trim });
        }

        let tape = self.rates(&err, &parameters)?;
        for (i, a) in self.actuators.iter().enumerate() {
            if !tape.reads_actuator(i) {
                return Err(err(&format!("/actuators/{i}"), format!("no rate in `f` uses the actuator `{}`", a.name)));
            }
        }
        for (k, s) in self.states.iter().enumerate() {
            if !tape.output_reads_actuator(k) {
                return Err(err(
                    &format!("/f/{}", pointer_segment(&s.name)),
                    format!("the rate of `{}` uses no actuator: the state cannot be steered", s.name),
                ));
            }
        }
        let equations =
            Equations::new(self.name.clone(), self.description.clone(), states, actuators, self.saturate, tape);
        check_jacobian(&equations, &err)?;
        Ok(Arc::new(equations))
    }

    /// The names of the states and the actuators.
    fn channel_names(&self) -> Vec<&str> {
        self.states.iter().map(|s| s.name.as_str()).chain(self.actuators.iter().map(|a| a.name.as_str())).collect()
    }

    /// Names: identifiers, none reserved, none twice.
    fn check_names(&self, err: &impl Fn(&str, String) -> ValidationError) -> Result<(), ValidationError> {
        let mut seen: BTreeMap<&str, String> = BTreeMap::new();
        let states = self.states.iter().enumerate().map(|(i, s)| (s.name.as_str(), format!("/states/{i}/name")));
        let actuators =
            self.actuators.iter().enumerate().map(|(i, a)| (a.name.as_str(), format!("/actuators/{i}/name")));
        let parameters = self.parameters.keys().map(|p| (p.as_str(), format!("/parameters/{}", pointer_segment(p))));
        for (name, field) in states.chain(actuators).chain(parameters) {
            let identifier = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
                && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
            if !identifier {
                return Err(err(
                    &field,
                    format!("`{name}` is not a name: letters, digits and `_`, not starting with a digit"),
                ));
            }
            if reserved().any(|r| r == name) {
                return Err(err(&field, format!("`{name}` is reserved (the constant `pi` and the functions)")));
            }
            if let Some(first) = seen.insert(name, field.clone()) {
                return Err(err(&field, format!("the name `{name}` is given twice (also at {first})")));
            }
        }
        Ok(())
    }

    /// The parameters' values, each after those it uses.
    fn parameters(
        &self,
        err: &impl Fn(&str, String) -> ValidationError,
    ) -> Result<BTreeMap<String, f64>, ValidationError> {
        let field = |name: &str| format!("/parameters/{}", pointer_segment(name));
        let channels = self.channel_names();
        let syntax = |name: &str, e: crate::equations::parse::ParseError| err(&field(name), e.to_string());
        let mut exprs: BTreeMap<&str, Expr> = BTreeMap::new();
        let mut values: BTreeMap<String, f64> = BTreeMap::new();
        for (name, q) in &self.parameters {
            match q {
                Quantity::Number(v) => {
                    values.insert(name.clone(), *v);
                }
                Quantity::Expression(text) => {
                    exprs.insert(name, parse(text).map_err(|e| syntax(name, e))?);
                }
            }
        }
        // Each expression after the parameters it names (a depth-first order without recursion).
        let uses = |e: &Expr| -> BTreeSet<String> {
            e.nodes()
                .iter()
                .filter_map(|(node, _)| match node {
                    Node::Name(n) if self.parameters.contains_key(n) => Some(n.clone()),
                    _ => None,
                })
                .collect()
        };
        let mut done: BTreeSet<&str> = BTreeSet::new();
        for &start in exprs.keys() {
            let mut path: Vec<&str> = vec![start];
            while let Some(&name) = path.last() {
                if done.contains(name) {
                    path.pop();
                    continue;
                }
                let pending: Vec<String> = uses(&exprs[name])
                    .into_iter()
                    .filter(|u| exprs.contains_key(u.as_str()) && !done.contains(u.as_str()))
                    .collect();
                match pending.first() {
                    None => {
                        let value = evaluate_parsed(&exprs[name], &values, &[], &[], &channels)
                            .map_err(|m| err(&field(name), m))?;
                        values.insert(name.to_owned(), value);
                        done.insert(name);
                        path.pop();
                    }
                    Some(next) => {
                        let next = exprs.get_key_value(next.as_str()).map(|(k, _)| *k).expect("pending is a parameter");
                        if let Some(at) = path.iter().position(|&p| p == next) {
                            let cycle: Vec<&str> = path[at..].iter().copied().chain([next]).collect();
                            return Err(err(
                                &field(next),
                                format!("the parameters are defined in terms of themselves: {}", cycle.join(" -> ")),
                            ));
                        }
                        path.push(next);
                    }
                }
            }
        }
        for (name, v) in &values {
            if !v.is_finite() {
                return Err(err(&field(name), format!("the parameter `{name}` is not finite ({v})")));
            }
        }
        Ok(values)
    }

    /// `f` compiled in state order, over the states and the delivered actuator values.
    fn rates(
        &self,
        err: &impl Fn(&str, String) -> ValidationError,
        parameters: &BTreeMap<String, f64>,
    ) -> Result<Tape, ValidationError> {
        for key in self.f.keys() {
            if !self.states.iter().any(|s| &s.name == key) {
                let names: Vec<&str> = self.states.iter().map(|s| s.name.as_str()).collect();
                return Err(err(
                    &format!("/f/{}", pointer_segment(key)),
                    format!("there is no state `{key}`; `f` gives the rate of each of {}", names.join(", ")),
                ));
            }
        }
        let mut exprs = Vec::with_capacity(self.states.len());
        for s in &self.states {
            let Some(text) = self.f.get(&s.name) else {
                return Err(err("/f", format!("no rate for the state `{}`", s.name)));
            };
            exprs.push(parse(text).map_err(|e| err(&format!("/f/{}", pointer_segment(&s.name)), e.to_string()))?);
        }
        let resolve = |name: &str| {
            if let Some(i) = self.states.iter().position(|s| s.name == name) {
                Some(Symbol::State(i))
            } else if let Some(i) = self.actuators.iter().position(|a| a.name == name) {
                Some(Symbol::Actuator(i))
            } else {
                parameters.get(name).map(|&v| Symbol::Constant(v))
            }
        };
        let known: Vec<&str> = self
            .states
            .iter()
            .map(|s| s.name.as_str())
            .chain(self.actuators.iter().map(|a| a.name.as_str()))
            .chain(parameters.keys().map(String::as_str))
            .chain(["pi"])
            .collect();
        let refs: Vec<&Expr> = exprs.iter().collect();
        Tape::compile(&refs, self.states.len(), self.actuators.len(), resolve, &known).map_err(|e| {
            let name = &self.states[e.expr].name;
            err(&format!("/f/{}", pointer_segment(name)), format!("at column {}: {}", e.column, e.message))
        })
    }
}

/// `df/du` at the initial point (states' initial values, actuators' trim, `sigma = 1`) is
/// invertible: no zero row, no zero column, and a condition number below `1e12` once rows
/// and columns are scaled to the unit largest entry (so units do not count).
fn check_jacobian(
    equations: &Equations,
    err: &impl Fn(&str, String) -> ValidationError,
) -> Result<(), ValidationError> {
    let n = equations.states.len();
    let tape = equations.tape();
    let x: Vec<f64> = equations.states.iter().map(|s| s.initial).collect();
    let a: Vec<f64> = equations.actuators.iter().map(|a| a.trim).collect();
    // One pass per actuator with a derivative along it (dimension-free: Tangent<1>).
    let mut h = DMatrix::<f64>::zeros(n, n);
    let mut f = vec![0.0; n];
    let split = tape.split();
    let mut lower = vec![0.0; tape.len()];
    tape.run(0..split, 0, &[], &mut lower, &x, &[]);
    for j in 0..n {
        use crate::equations::number::Tangent;
        let inputs: Vec<Tangent<1>> = a
            .iter()
            .enumerate()
            .map(|(i, &v)| if i == j { Tangent::variable(v, 0) } else { Tangent { v, d: [0.0] } })
            .collect();
        let mut own = vec![Tangent { v: 0.0, d: [0.0] }; tape.len() - split];
        tape.run(split..tape.len(), split, &lower[..split], &mut own, &[], &inputs);
        for k in 0..n {
            let out = tape.output(k, split, &lower[..split], &own);
            f[k] = out.v;
            h[(k, j)] = out.d[0];
        }
    }
    let at = "at the initial point (the states' initial values, the actuators' trim)";
    for (k, s) in equations.states.iter().enumerate() {
        let field = format!("/f/{}", pointer_segment(&s.channel.name));
        if !f[k].is_finite() {
            return Err(err(&field, format!("the rate of `{}` is {} {at}", s.channel.name, f[k])));
        }
        if let Some(j) = (0..n).find(|&j| !h[(k, j)].is_finite()) {
            return Err(err(
                &field,
                format!("d{}/d{} is {} {at}", s.channel.name, equations.actuators[j].channel.name, h[(k, j)]),
            ));
        }
    }
    let row_max: Vec<f64> = (0..n).map(|k| h.row(k).amax()).collect();
    if let Some(k) = row_max.iter().position(|&m| m == 0.0) {
        let name = &equations.states[k].channel.name;
        return Err(err(
            &format!("/f/{}", pointer_segment(name)),
            format!("df/du is singular {at}: the rate of `{name}` depends on no actuator there"),
        ));
    }
    let scaled = DMatrix::from_fn(n, n, |k, j| h[(k, j)] / row_max[k]);
    let col_max: Vec<f64> = (0..n).map(|j| scaled.column(j).amax()).collect();
    if let Some(j) = col_max.iter().position(|&m| m == 0.0) {
        let name = &equations.actuators[j].channel.name;
        return Err(err(
            &format!("/actuators/{j}"),
            format!("df/du is singular {at}: no rate depends on the actuator `{name}` there"),
        ));
    }
    let scaled = DMatrix::from_fn(n, n, |k, j| scaled[(k, j)] / col_max[j]);
    let sv = scaled.singular_values();
    let condition = sv.max() / sv.min();
    // A NaN condition (a non-finite entry) is singular too.
    if condition.is_nan() || condition >= 1e12 {
        return Err(err(
            "/f",
            format!("df/du is singular {at}: its condition number is {condition:.3e} once rows and columns are scaled"),
        ));
    }
    Ok(())
}

fn channel(name: &str, unit: &str, description: &str) -> Channel {
    Channel { name: name.into(), unit: unit.into(), description: description.into() }
}

fn plural(n: usize) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
    }
}

/// The value of a quantity in the parameters and the named states' values (`channels`: the
/// names of every state and actuator, which a constant may not use).
fn evaluate(
    q: &Quantity,
    parameters: &BTreeMap<String, f64>,
    states: &[&str],
    values: &[f64],
    channels: &[&str],
) -> Result<f64, String> {
    match q {
        Quantity::Number(v) => Ok(*v),
        Quantity::Expression(text) => {
            evaluate_parsed(&parse(text).map_err(|e| e.to_string())?, parameters, states, values, channels)
        }
    }
}

/// The value of a parsed constant expression; a state of `states` stands for its value.
fn evaluate_parsed(
    expr: &Expr,
    parameters: &BTreeMap<String, f64>,
    states: &[&str],
    values: &[f64],
    channels: &[&str],
) -> Result<f64, String> {
    for (node, column) in expr.nodes() {
        if let Node::Name(name) = node {
            if channels.contains(&name.as_str()) && !states.contains(&name.as_str()) {
                let may = if states.is_empty() {
                    "numbers, parameters and `pi`"
                } else {
                    "numbers, parameters, `pi` and the states"
                };
                return Err(format!("at column {column}: `{name}` is not a constant; this value may use only {may}"));
            }
        }
    }
    let resolve = |name: &str| match states.iter().position(|s| *s == name) {
        Some(i) => Some(Symbol::Constant(values[i])),
        None => parameters.get(name).map(|&v| Symbol::Constant(v)),
    };
    let known: Vec<&str> = parameters.keys().map(String::as_str).chain(states.iter().copied()).chain(["pi"]).collect();
    let tape =
        Tape::compile(&[expr], 0, 0, resolve, &known).map_err(|e| format!("at column {}: {}", e.column, e.message))?;
    let value = tape.constants()[0];
    if value.is_finite() {
        Ok(value)
    } else {
        Err(format!("evaluates to {value}, not a finite number"))
    }
}
