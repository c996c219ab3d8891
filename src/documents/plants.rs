//! The built-in plants, registered once: a scenario's `plant` names one with its parameters
//! (`{"name": "quadrotor", "mass": 0.03}`), or is the UAV's parameters as they always were
//! (`{"rho": .., "W": ..}`: no name, the UAV), so that every UAV document keeps its meaning
//! and its bits. The engine matches the plant once ([`BuiltIn::fly`]) and runs code
//! monomorphized for it: no dispatch per step.
//!
//! A new native plant: its file beside `src/model/uav.rs` implementing
//! [`crate::plant::Plant`] and [`crate::plant::BuiltInPlant`], and one line in the
//! `built_in!` list below (with the plant written as equations, `plants/NAME.json`).

use serde::{Serialize, Serializer};
use serde_json::{Map, Value};

use crate::channels::PlantChannels;
use crate::error::ValidationError;
use crate::plant::{BuiltInPlant, Plant};
use crate::quadrotor::Quadrotor;
use crate::uav::{Uav, UavParams};

/// What runs with a plant of any type: [`BuiltIn::fly`] calls it with the scenario's.
pub trait Flight {
    /// What the flight returns.
    type Output;
    /// Runs with `plant`.
    fn fly<P: Plant>(self, plant: P) -> Self::Output;
}

macro_rules! built_in {
    ($( $(#[$doc:meta])* $variant:ident => $plant:ty, $description:literal, $equations:literal; )*) => {
        /// A built-in plant with its parameters.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub enum BuiltIn {
            $( $(#[$doc])* $variant(<$plant as BuiltInPlant>::Params), )*
        }

        impl BuiltIn {
            /// Every built-in plant's channels (its name first), in the order of the list.
            pub const ALL: [&'static PlantChannels; [$(stringify!($variant)),*].len()] = [$(<$plant as BuiltInPlant>::CHANNELS),*];

            /// Every built-in plant: its name and what it is, in words.
            pub const DESCRIPTIONS: [(&'static str, &'static str); [$(stringify!($variant)),*].len()] =
                [$((<$plant as BuiltInPlant>::CHANNELS.plant, $description)),*];

            /// Every built-in plant's name and the plant written as equations: a plant
            /// document (`docs/plants.md`, A plant from equations) with its default parameters,
            /// that `tests/equations.rs` checks against the native plant.
            pub const EQUATIONS: [(&'static str, &'static str); [$(stringify!($variant)),*].len()] =
                [$((<$plant as BuiltInPlant>::CHANNELS.plant, include_str!($equations))),*];

            /// The plant named `name` with its default parameters.
            pub fn named(name: &str) -> Option<Self> {
                $( if name == <$plant as BuiltInPlant>::CHANNELS.plant {
                    return Some(Self::$variant(Default::default()));
                } )*
                None
            }

            /// What the plant is, in words.
            pub fn description(&self) -> &'static str {
                match self { $( Self::$variant(_) => $description, )* }
            }

            /// The plant's channels.
            pub fn channels(&self) -> &'static PlantChannels {
                match self { $( Self::$variant(_) => <$plant as BuiltInPlant>::CHANNELS, )* }
            }

            /// `flight` with the plant built from its parameters.
            pub fn fly<F: Flight>(&self, flight: F) -> F::Output {
                match self { $( Self::$variant(p) => flight.fly(<$plant as BuiltInPlant>::new(*p)), )* }
            }

            /// The parameters as a JSON object (without the name).
            pub fn parameters(&self) -> Value {
                match self { $( Self::$variant(p) => serde_json::to_value(p), )* }.expect("parameters serialize")
            }

            /// The first of the parameters out of range, as its field (under `/plant`) and why.
            pub fn invalid(&self) -> Option<(&'static str, String)> {
                match self { $( Self::$variant(p) => <$plant as BuiltInPlant>::invalid(p), )* }
            }

            /// Every built-in plant's parameters as schemas of a scenario's `plant`.
            #[cfg(feature = "openapi")]
            pub(crate) fn schemas_of_parameters() -> Vec<utoipa::openapi::RefOr<utoipa::openapi::schema::Schema>> {
                vec![$(openapi::named(
                    <$plant as BuiltInPlant>::CHANNELS.plant,
                    $description,
                    <<$plant as BuiltInPlant>::Params as utoipa::PartialSchema>::schema(),
                )),*]
            }

            /// The plant of `name` with the parameters `params`; the error's pointer is under `/plant`.
            fn with_params(name: &str, params: Map<String, Value>) -> Result<Self, ValidationError> {
                $( if name == <$plant as BuiltInPlant>::CHANNELS.plant {
                    return parse(Value::Object(params)).map(Self::$variant);
                } )*
                let known: Vec<&str> = Self::ALL.iter().map(|c| c.plant).collect();
                Err(ValidationError::new("/plant/name", format!("unknown plant `{name}`; built in: {}", known.join(", "))))
            }
        }
    };
}

built_in! {
    /// The 3-DOF point-mass UAV of Section 4 (eq. 25-26), Table 1's constants.
    Uav => Uav, "the paper's 3-DOF point-mass UAV (eq. 25-26), Table 1's constants: airspeed, flight-path angle, heading by thrust, load factor, bank angle", "../../plants/uav.json";
    /// A quadrotor's translational dynamics (`src/model/quadrotor.rs`).
    Quadrotor => Quadrotor, "a quadrotor's translational dynamics (the Crazyflie 2.0): velocity v_x, v_y, v_z by collective thrust, roll and pitch, yaw held, linear drag", "../../plants/quadrotor.json";
}

/// The schemas of the built-in plants' parameters in a scenario's `plant`
/// ([`crate::scenario_plant`] puts them together).
#[cfg(feature = "openapi")]
mod openapi {
    use utoipa::openapi::schema::{ObjectBuilder, Schema, Type};
    use utoipa::openapi::RefOr;

    use super::BuiltIn;

    /// The parameters of the plant `name` with the property `name`, required but for the
    /// default plant's.
    pub(super) fn named(name: &'static str, description: &str, parameters: RefOr<Schema>) -> RefOr<Schema> {
        let RefOr::T(Schema::Object(mut object)) = parameters else {
            unreachable!("a plant's parameters are an object")
        };
        let property = ObjectBuilder::new()
            .schema_type(Type::String)
            .enum_values(Some([name]))
            .description(Some("The built-in plant (`GET /v1/plants`)"));
        object.properties.insert("name".to_owned(), property.build().into());
        if BuiltIn::default().channels().plant != name {
            object.required.insert(0, "name".to_owned());
        }
        object.title = Some(name.to_owned());
        object.description = Some(description.to_owned());
        Schema::Object(object).into()
    }
}

/// Parameters from a JSON object, the error naming the field under `/plant`.
fn parse<T: serde::de::DeserializeOwned>(value: Value) -> Result<T, ValidationError> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let field = if path == "." { "/plant".to_owned() } else { format!("/plant/{}", path.replace('.', "/")) };
        ValidationError::new(&field, e.inner().to_string())
    })
}

/// A built-in plant as a document: its name, what it is, its states and actuators (name,
/// unit, symbol, description) and its parameters with their defaults, so that a user
/// starts their own scenario (or plant) from it.
pub fn describe(name: &str) -> Option<Value> {
    let plant = BuiltIn::named(name)?;
    let channels = plant.channels();
    let list = |infos: &[crate::channels::ChannelInfo]| -> Value {
        infos
            .iter()
            .map(|c| serde_json::json!({"name": c.name, "unit": c.unit, "symbol": c.symbol, "description": c.description}))
            .collect()
    };
    Some(serde_json::json!({
        "name": channels.plant,
        "description": plant.description(),
        "states": list(&channels.states),
        "actuators": list(&channels.actuators),
        "parameters": plant.parameters(),
    }))
}

impl Default for BuiltIn {
    fn default() -> Self {
        Self::Uav(Default::default())
    }
}

/// Whether a plant's actuators saturate.
struct Saturates;

impl Flight for Saturates {
    type Output = bool;
    fn fly<P: Plant>(self, plant: P) -> bool {
        plant.saturates()
    }
}

impl BuiltIn {
    /// The UAV's parameters, if the plant is the UAV.
    pub fn uav(&self) -> Option<&UavParams> {
        match self {
            Self::Uav(p) => Some(p),
            _ => None,
        }
    }

    /// Whether the actuators clamp the command to their limits.
    pub fn saturates(&self) -> bool {
        self.fly(Saturates)
    }

    /// A built-in plant's `plant` section: an object with `name` (a built-in plant and its
    /// parameters), or the UAV's parameters; the error's pointer is under `/plant`.
    pub fn from_value(value: Value) -> Result<Self, ValidationError> {
        let Value::Object(mut object) = value else {
            return Err(ValidationError::new("/plant", "must be an object"));
        };
        match object.remove("name") {
            None => parse(Value::Object(object)).map(Self::Uav),
            Some(Value::String(name)) => Self::with_params(&name, object),
            Some(_) => Err(ValidationError::new("/plant/name", "must be a string")),
        }
    }
}

/// The UAV as its parameters alone (its documents as they always were), any other plant
/// as `{"name": .., parameters}`.
impl Serialize for BuiltIn {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match (self, self.parameters()) {
            (Self::Uav(p), _) => p.serialize(serializer),
            (_, Value::Object(params)) => {
                let mut named = Map::new();
                named.insert("name".into(), self.channels().plant.into());
                named.extend(params);
                named.serialize(serializer)
            }
            (_, other) => other.serialize(serializer),
        }
    }
}
