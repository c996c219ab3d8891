//! The variable table of a model: one entry per FMI variable. The instance code
//! (get/set, checks), the value-reference constants ([`variable_table!`](crate::variable_table)) and both
//! `modelDescription.xml` files are generated from it.
//!
//! The value reference of a variable is its index in the table, for every type,
//! so one `[f64]` store indexed by value reference holds every value of an instance
//! (Integer and Boolean values are stored exactly as `f64`).

/// Declares a model's variable table and one value-reference constant per entry,
/// both from one list, so the constants cannot drift from the table:
///
/// ```ignore
/// variable_table! { VARIABLES;
///     V = Variable::input("V", 300.0, ..),
///     GAMMA = Variable::input("gamma", 0.0, ..),
/// }
/// ```
/// gives `pub const V: usize = 0; pub const GAMMA: usize = 1;` and
/// `static VARIABLES: [Variable; 2]`.
#[macro_export]
macro_rules! variable_table {
    ($table:ident; $($vr:ident = $var:expr),+ $(,)?) => {
        #[allow(non_camel_case_types, clippy::upper_case_acronyms, dead_code)]
        #[repr(usize)]
        enum ValueReferences { $($vr),+ }
        $(
            #[doc = concat!("Value reference of `", stringify!($vr), "`.")]
            pub const $vr: usize = ValueReferences::$vr as usize;
        )+
        static $table: [$crate::variables::Variable; [$(ValueReferences::$vr),+].len()] = [$($var),+];
    };
}

/// Base type of a variable (FMI 2.0 `Real`/`Integer`/`Boolean`, FMI 3.0 `Float64`/`Int32`/`Boolean`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Type {
    Real,
    Integer,
    Boolean,
}

/// Causality; it fixes variability and `initial` (see [`Variable::variability`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// `parameter`, `fixed`, `initial="exact"`: set before initialization only.
    Parameter,
    /// `input`, `continuous`: settable at every communication point.
    Input,
    /// `output`, `continuous`, `initial="calculated"`.
    Output,
    /// `local`, `continuous`, `initial="calculated"`: a continuous state of Model
    /// Exchange that is no output, or a state derivative.
    Local,
    /// `independent`, `continuous`: the time (FMI 3.0 requires one).
    Independent,
}

/// One FMI variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable {
    pub name: &'static str,
    pub ty: Type,
    pub causality: Causality,
    /// Start value of parameters and inputs (outputs have none).
    pub start: f64,
    /// Inclusive bounds; a value outside is rejected with `fmi2Discard`.
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub unit: Option<Unit>,
    pub description: &'static str,
    /// For outputs and state derivatives: the inputs and continuous states (by value
    /// reference, in the table of the same model) the value depends on directly.
    pub depends_on: &'static [usize],
    /// For a state derivative: the value reference of the state it is the derivative of.
    pub derivative_of: Option<usize>,
}

/// The units the models use, with their SI base-unit exponents.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    MetrePerSecond,
    /// Radian, displayed in degrees.
    Radian,
    Newton,
    Second,
    PerSecond,
    KilogramPerCubicMetre,
    SquareMetre,
    MetrePerSecondSquared,
    RadianPerSecond,
}

impl Unit {
    pub const ALL: [Unit; 9] = [
        Unit::MetrePerSecond,
        Unit::Radian,
        Unit::Newton,
        Unit::Second,
        Unit::PerSecond,
        Unit::KilogramPerCubicMetre,
        Unit::SquareMetre,
        Unit::MetrePerSecondSquared,
        Unit::RadianPerSecond,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Unit::MetrePerSecond => "m/s",
            Unit::Radian => "rad",
            Unit::Newton => "N",
            Unit::Second => "s",
            Unit::PerSecond => "1/s",
            Unit::KilogramPerCubicMetre => "kg/m3",
            Unit::SquareMetre => "m2",
            Unit::MetrePerSecondSquared => "m/s2",
            Unit::RadianPerSecond => "rad/s",
        }
    }

    /// `(base unit, exponent)` pairs of the `<BaseUnit>` element.
    pub fn base(self) -> &'static [(&'static str, i32)] {
        match self {
            Unit::MetrePerSecond => &[("m", 1), ("s", -1)],
            Unit::Radian => &[("rad", 1)],
            Unit::Newton => &[("kg", 1), ("m", 1), ("s", -2)],
            Unit::Second => &[("s", 1)],
            Unit::PerSecond => &[("s", -1)],
            Unit::KilogramPerCubicMetre => &[("kg", 1), ("m", -3)],
            Unit::SquareMetre => &[("m", 2)],
            Unit::MetrePerSecondSquared => &[("m", 1), ("s", -2)],
            Unit::RadianPerSecond => &[("rad", 1), ("s", -1)],
        }
    }

    /// The display unit `(name, factor)`: displayed = factor * value.
    pub fn display(self) -> Option<(&'static str, f64)> {
        match self {
            Unit::Radian => Some(("deg", 180.0 / std::f64::consts::PI)),
            Unit::RadianPerSecond => Some(("deg/s", 180.0 / std::f64::consts::PI)),
            _ => None,
        }
    }
}

impl Variable {
    const BLANK: Variable = Variable {
        name: "",
        ty: Type::Real,
        causality: Causality::Parameter,
        start: 0.0,
        min: None,
        max: None,
        unit: None,
        description: "",
        depends_on: &[],
        derivative_of: None,
    };

    /// A Real parameter.
    pub const fn parameter(name: &'static str, start: f64, unit: Option<Unit>, description: &'static str) -> Self {
        Variable { name, start, unit, description, ..Self::BLANK }
    }

    /// A Real parameter that must lie in `[min, max]`.
    pub const fn bounded(
        name: &'static str,
        start: f64,
        min: f64,
        max: f64,
        unit: Option<Unit>,
        description: &'static str,
    ) -> Self {
        Variable { min: Some(min), max: Some(max), ..Self::parameter(name, start, unit, description) }
    }

    /// An Integer parameter in `[min, max]`.
    pub const fn integer(name: &'static str, start: i32, min: i32, max: i32, description: &'static str) -> Self {
        Variable {
            ty: Type::Integer,
            min: Some(min as f64),
            max: Some(max as f64),
            ..Self::parameter(name, start as f64, None, description)
        }
    }

    /// A Boolean parameter.
    pub const fn boolean(name: &'static str, start: bool, description: &'static str) -> Self {
        Variable { ty: Type::Boolean, ..Self::parameter(name, if start { 1.0 } else { 0.0 }, None, description) }
    }

    /// A continuous Real input.
    pub const fn input(name: &'static str, start: f64, unit: Option<Unit>, description: &'static str) -> Self {
        Variable { causality: Causality::Input, ..Self::parameter(name, start, unit, description) }
    }

    /// A continuous Real output depending directly on the inputs in `depends_on`.
    pub const fn output(
        name: &'static str,
        unit: Option<Unit>,
        depends_on: &'static [usize],
        description: &'static str,
    ) -> Self {
        Variable { causality: Causality::Output, depends_on, ..Self::parameter(name, 0.0, unit, description) }
    }

    /// A discrete Boolean output: it changes at communication points (Co-Simulation) and
    /// at events (Model Exchange) only.
    pub const fn flag(name: &'static str, description: &'static str) -> Self {
        Variable { ty: Type::Boolean, causality: Causality::Output, ..Self::parameter(name, 0.0, None, description) }
    }

    /// A continuous state of Model Exchange that is not an output.
    pub const fn state(name: &'static str, unit: Option<Unit>, description: &'static str) -> Self {
        Variable { causality: Causality::Local, ..Self::parameter(name, 0.0, unit, description) }
    }

    /// The derivative `name` of the state `of`, depending on the states and inputs in `depends_on`.
    pub const fn derivative(
        name: &'static str,
        of: usize,
        unit: Option<Unit>,
        depends_on: &'static [usize],
        description: &'static str,
    ) -> Self {
        Variable {
            causality: Causality::Local,
            depends_on,
            derivative_of: Some(of),
            ..Self::parameter(name, 0.0, unit, description)
        }
    }

    /// The independent variable `time`.
    pub const fn time() -> Self {
        Variable {
            causality: Causality::Independent,
            ..Self::parameter("time", 0.0, Some(Unit::Second), "Simulation time")
        }
    }

    /// Computed by the model (outputs, states, derivatives), never set by the importer.
    pub fn is_calculated(&self) -> bool {
        matches!(self.causality, Causality::Output | Causality::Local)
    }

    pub fn variability(&self) -> &'static str {
        match (self.causality, self.ty) {
            (Causality::Parameter, _) => "fixed",
            (_, Type::Real) => "continuous",
            _ => "discrete",
        }
    }

    pub fn initial(&self) -> Option<&'static str> {
        match self.causality {
            Causality::Parameter => Some("exact"),
            Causality::Input => None,
            Causality::Output | Causality::Local => Some("calculated"),
            Causality::Independent => None,
        }
    }

    pub fn has_start(&self) -> bool {
        matches!(self.causality, Causality::Parameter | Causality::Input)
    }

    /// Why `value` cannot be stored in this variable, if it cannot.
    pub fn reject(&self, value: f64) -> Option<String> {
        if !value.is_finite() {
            return Some(format!("{} = {value} is not a finite number", self.name));
        }
        let below = self.min.is_some_and(|min| value < min);
        let above = self.max.is_some_and(|max| value > max);
        if below || above {
            let (min, max) = (self.min.unwrap_or(f64::NEG_INFINITY), self.max.unwrap_or(f64::INFINITY));
            return Some(format!("{} = {value} is outside [{min}, {max}]", self.name));
        }
        None
    }
}

/// The start values of a table, indexed by value reference.
pub fn start_values(table: &[Variable]) -> Vec<f64> {
    table.iter().map(|v| v.start).collect()
}

/// The value reference of the variable called `name` (for tests and importers).
pub fn value_reference(table: &[Variable], name: &str) -> Option<u32> {
    table.iter().position(|v| v.name == name).map(|i| i as u32)
}

/// The value references of the state derivatives, in the table's order: the order
/// of the continuous-state vector of Model Exchange.
pub fn derivatives(table: &[Variable]) -> impl Iterator<Item = usize> + '_ {
    table.iter().enumerate().filter(|(_, v)| v.derivative_of.is_some()).map(|(vr, _)| vr)
}

/// The value references of the continuous states, in the order of their derivatives.
pub fn states(table: &[Variable]) -> Vec<usize> {
    derivatives(table).filter_map(|vr| table[vr].derivative_of).collect()
}
