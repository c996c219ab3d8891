//! A scenario's `plant` (`docs/plants.md`): a built-in plant with its parameters
//! ([`BuiltIn`]: the UAV's parameters alone, or `{"name": "quadrotor", ..}`), or a plant of
//! the class written as equations (a plant document with `states`, `actuators` and `f`:
//! [`PlantDocument`]), which the engine flies as it flies the native plants
//! ([`EquationPlant`]) when it has the engine's three states and three actuators.

use std::sync::Arc;

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use serde_json::Value;

use crate::channels::PlantChannels;
use crate::equations::{EquationPlant, Equations};
use crate::error::ValidationError;
use crate::plant_document::PlantDocument;
use crate::plants::{BuiltIn, Flight};
use crate::uav::UavParams;

/// The plant a scenario flies.
#[derive(Debug, Clone, PartialEq)]
pub enum ScenarioPlant {
    /// A built-in plant with its parameters.
    BuiltIn(BuiltIn),
    /// A plant written as equations.
    Document(Arc<DocumentPlant>),
}

/// A plant document as a scenario gives it, and its compiled equations.
#[derive(Debug, Clone, PartialEq)]
pub struct DocumentPlant {
    /// The document as given (a scenario writes it back as such).
    pub document: PlantDocument,
    /// Its equations, compiled once when the scenario is read.
    pub equations: Arc<Equations>,
}

/// The number of states (and actuators) the engine flies.
const ENGINE_STATES: usize = 3;

impl DocumentPlant {
    /// The document `value` (the scenario's `plant`), validated and compiled; errors point
    /// under `/plant`.
    pub fn from_value(value: Value) -> Result<Self, ValidationError> {
        let document = PlantDocument::from_value(value, "/plant")?;
        if let Some((name, _)) = BuiltIn::DESCRIPTIONS.iter().find(|(name, _)| *name == document.name) {
            return Err(ValidationError::new(
                "/plant/name",
                format!("`{name}` is a built-in plant's name; name the plant document otherwise"),
            ));
        }
        let equations = document.compile("/plant")?;
        let n = equations.states.len();
        if n != ENGINE_STATES {
            return Err(ValidationError::new(
                "/plant/states",
                format!(
                    "the engine flies plants of {ENGINE_STATES} states and {ENGINE_STATES} actuators; this one has {n}"
                ),
            ));
        }
        if equations.channels().is_none() {
            return Err(ValidationError::new(
                "/plant",
                format!(
                    "this process keeps the channel names of as many plant documents as it may ({} MiB of names, units and descriptions); restart it to fly others",
                    crate::channels::MAX_INTERNED_BYTES >> 20
                ),
            ));
        }
        Ok(Self { document, equations })
    }

    /// The plant the engine flies.
    pub fn plant(&self) -> EquationPlant<ENGINE_STATES> {
        EquationPlant::new(self.equations.clone()).expect("checked to have the engine's dimension")
    }
}

impl ScenarioPlant {
    /// A scenario's `plant` section: a plant document (it has `states`), a built-in plant
    /// by `name` with its parameters, or the UAV's parameters; the error's pointer is under
    /// `/plant`.
    pub fn from_value(value: Value) -> Result<Self, ValidationError> {
        if Self::is_document(&value) {
            DocumentPlant::from_value(value).map(|d| Self::Document(Arc::new(d)))
        } else {
            BuiltIn::from_value(value).map(Self::BuiltIn)
        }
    }

    /// Whether a `plant` section is a plant document.
    pub fn is_document(value: &Value) -> bool {
        value.get("states").is_some()
    }

    /// The plant's channels.
    pub fn channels(&self) -> &'static PlantChannels {
        match self {
            Self::BuiltIn(plant) => plant.channels(),
            Self::Document(d) => d.equations.channels().expect("kept when the document was read"),
        }
    }

    /// `flight` with the plant.
    pub fn fly<F: Flight>(&self, flight: F) -> F::Output {
        match self {
            Self::BuiltIn(plant) => plant.fly(flight),
            Self::Document(d) => flight.fly(d.plant()),
        }
    }

    /// Whether the actuators clamp the command to their limits.
    pub fn saturates(&self) -> bool {
        match self {
            Self::BuiltIn(plant) => plant.saturates(),
            Self::Document(d) => d.equations.saturate,
        }
    }

    /// The UAV's parameters, if the plant is the UAV.
    pub fn uav(&self) -> Option<&UavParams> {
        match self {
            Self::BuiltIn(plant) => plant.uav(),
            Self::Document(_) => None,
        }
    }

    /// The plant document, if the plant is one.
    pub fn document(&self) -> Option<&PlantDocument> {
        match self {
            Self::BuiltIn(_) => None,
            Self::Document(d) => Some(&d.document),
        }
    }
}

impl Default for ScenarioPlant {
    fn default() -> Self {
        Self::BuiltIn(BuiltIn::default())
    }
}

impl From<BuiltIn> for ScenarioPlant {
    fn from(plant: BuiltIn) -> Self {
        Self::BuiltIn(plant)
    }
}

/// A built-in plant as [`BuiltIn`] writes it, a plant document as it was given.
impl Serialize for ScenarioPlant {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::BuiltIn(plant) => plant.serialize(serializer),
            Self::Document(d) => d.document.serialize(serializer),
        }
    }
}

impl<'de> Deserialize<'de> for ScenarioPlant {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        Self::from_value(Value::deserialize(deserializer)?).map_err(serde::de::Error::custom)
    }
}

/// The schema of a scenario's `plant` (`Plant` in the OpenAPI document): `anyOf` each
/// built-in plant's parameters with its `name` (the UAV's need none) and a plant document.
#[cfg(feature = "openapi")]
mod openapi {
    use utoipa::openapi::schema::{AnyOfBuilder, Schema};
    use utoipa::openapi::{Ref, RefOr};
    use utoipa::{PartialSchema, ToSchema};

    use super::ScenarioPlant;
    use crate::plant_document::PlantDocument;
    use crate::plants::BuiltIn;

    impl PartialSchema for ScenarioPlant {
        fn schema() -> RefOr<Schema> {
            let document = Ref::from_schema_name(PlantDocument::name());
            let plants = BuiltIn::schemas_of_parameters().into_iter().fold(AnyOfBuilder::new(), AnyOfBuilder::item);
            let description = "The plant: a built-in plant's parameters with its `name`, the UAV's parameters alone (no `name`: the UAV), or a plant of the class written as equations (a plant document: `states`, `actuators`, `f`; the engine flies three states and three actuators).";
            Schema::from(plants.item(document).description(Some(description)).build()).into()
        }
    }

    impl ToSchema for ScenarioPlant {
        fn name() -> std::borrow::Cow<'static, str> {
            "Plant".into()
        }

        fn schemas(schemas: &mut Vec<(String, RefOr<Schema>)>) {
            schemas.push((PlantDocument::name().into(), PlantDocument::schema()));
            PlantDocument::schemas(schemas);
        }
    }
}
