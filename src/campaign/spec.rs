//! The campaign document: base scenario, variations, sampling and success criterion.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::channels::{PerState, PlantChannels, State, UAV};
use crate::error::ValidationError;
use crate::metrics::Metrics;
use crate::scenario::Scenario;
use crate::scenario_plant::ScenarioPlant;

/// A campaign as posted or read from a file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct CampaignSpec {
    /// The base scenario document (every field optional, as for a single run).
    #[serde(default = "empty_object")]
    #[cfg_attr(feature = "openapi", schema(value_type = Object))]
    pub scenario: Value,
    /// What changes from case to case.
    #[serde(default)]
    pub variations: Vec<Variation>,
    /// Draws per grid point when a variation is random (`uniform`, `normal`).
    pub samples: Option<usize>,
    /// Seed of the random draws.
    #[serde(default)]
    pub seed: u64,
    /// When a case counts as a success.
    #[serde(default)]
    pub success: Success,
}

/// The plant a campaign's base `scenario` document flies (the UAV when the document names
/// none, or is not one: its errors are reported where the scenario is checked), whose
/// channels name the spec's `success` bounds and the campaign's results.
pub fn plant_of(scenario: &Value) -> &'static PlantChannels {
    let plant = Scenario::complete(scenario.clone()).ok().and_then(|mut doc| doc.remove("plant"));
    plant.and_then(|p| ScenarioPlant::from_value(p).ok()).map_or(&UAV, |p| p.channels())
}

fn empty_object() -> Value {
    Value::Object(Default::default())
}

/// One varied parameter: a JSON Pointer into the complete scenario (or several that
/// take the same value, e.g. both times of a jump) and exactly one of `values` (a
/// grid), `uniform` `[lo, hi]` or `normal` `{mean, sd}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct Variation {
    /// RFC 6901 pointer(s), e.g. `/gains/zeta` or `["/faults/n/points/1/0", "/faults/n/points/2/0"]`.
    pub path: Paths,
    /// A grid: every case takes each of these values in turn.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "openapi", schema(value_type = Option<Vec<Value>>))]
    pub values: Option<Vec<Value>>,
    /// A seeded uniform draw in `[lo, hi]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub uniform: Option<[f64; 2]>,
    /// A seeded normal draw.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub normal: Option<Normal>,
}

/// One JSON Pointer, or several that take the same value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(untagged)]
pub enum Paths {
    /// One pointer.
    One(String),
    /// Several pointers that take the same value.
    Many(Vec<String>),
}

impl Paths {
    /// The pointers, one or several.
    pub fn as_slice(&self) -> &[String] {
        match self {
            Paths::One(p) => std::slice::from_ref(p),
            Paths::Many(ps) => ps,
        }
    }

    /// The name of the varied parameter: its (first) path.
    pub fn name(&self) -> &str {
        self.as_slice().first().map_or("", String::as_str)
    }
}

/// A normal distribution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct Normal {
    /// The mean, in the varied parameter's unit.
    pub mean: f64,
    /// The standard deviation, in the same unit (at least 0).
    pub sd: f64,
}

/// How a variation draws its values.
#[derive(Debug, Clone, PartialEq)]
pub enum Distribution {
    /// Each value in turn (`values`).
    Grid(Vec<Value>),
    /// Uniform in `[lo, hi]` (`uniform`).
    Uniform(f64, f64),
    /// Normal (`normal`).
    Normal(Normal),
}

impl Variation {
    /// The distribution, checked; `field` locates the variation in the campaign.
    pub fn distribution(&self, field: &str) -> Result<Distribution, ValidationError> {
        let finite = |v: f64| v.is_finite();
        match (&self.values, self.uniform, self.normal) {
            (Some(values), None, None) => {
                if values.is_empty() {
                    return Err(ValidationError::new(&format!("{field}/values"), "needs at least one value"));
                }
                Ok(Distribution::Grid(values.clone()))
            }
            (None, Some([lo, hi]), None) => {
                if !(finite(lo) && finite(hi) && lo <= hi) {
                    return Err(ValidationError::new(
                        &format!("{field}/uniform"),
                        "must be [lo, hi] with finite lo <= hi",
                    ));
                }
                Ok(Distribution::Uniform(lo, hi))
            }
            (None, None, Some(n)) => {
                if !(finite(n.mean) && finite(n.sd) && n.sd >= 0.0) {
                    return Err(ValidationError::new(
                        &format!("{field}/normal"),
                        "needs a finite mean and a finite sd >= 0",
                    ));
                }
                Ok(Distribution::Normal(n))
            }
            _ => Err(ValidationError::new(field, "give exactly one of `values`, `uniform` or `normal`")),
        }
    }
}

/// Optional bounds per state channel (SI units, rad for angles).
// Keyed by the names of the plant's states in force (`crate::channels::with_channels`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[cfg_attr(feature = "openapi", serde(deny_unknown_fields))]
pub struct StateBounds {
    /// Bound on the airspeed V (m/s).
    #[cfg_attr(feature = "openapi", schema(rename = "V", required = false))]
    pub v: Option<f64>,
    /// Bound on the flight-path angle gamma (rad).
    #[cfg_attr(feature = "openapi", schema(required = false))]
    pub gamma: Option<f64>,
    /// Bound on the heading chi (rad).
    #[cfg_attr(feature = "openapi", schema(required = false))]
    pub chi: Option<f64>,
}

/// The bounds given, each under its state's name.
impl Serialize for StateBounds {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let given: Vec<(State, f64)> = self.per_state().iter().filter_map(|(s, b)| b.map(|b| (s, b))).collect();
        let mut map = serializer.serialize_map(Some(given.len()))?;
        for (state, bound) in given {
            map.serialize_entry(state.name(), &bound)?;
        }
        map.end()
    }
}

/// Any of the states' names, each at most once; no other key.
impl<'de> Deserialize<'de> for StateBounds {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let given = std::collections::BTreeMap::<String, Option<f64>>::deserialize(deserializer)?;
        let mut bounds = PerState::<Option<f64>>::default();
        for (name, bound) in given {
            let state = State::named(&name).ok_or_else(|| {
                let names: Vec<String> = State::ALL.iter().map(|s| format!("`{}`", s.name())).collect();
                serde::de::Error::custom(format!("unknown field `{name}`, expected one of {}", names.join(", ")))
            })?;
            bounds[state] = bound;
        }
        Ok(Self { v: bounds.v, gamma: bounds.gamma, chi: bounds.chi })
    }
}

impl StateBounds {
    /// The bounds per state (its fields are optional on the wire, each left out when absent).
    fn per_state(&self) -> PerState<Option<f64>> {
        PerState { v: self.v, gamma: self.gamma, chi: self.chi }
    }

    fn holds(&self, value: &PerState<f64>) -> bool {
        self.per_state().zip(*value).iter().all(|(_, (bound, v))| bound.is_none_or(|b| *v <= b))
    }

    fn validate(&self, field: &str) -> Result<(), ValidationError> {
        for (state, bound) in self.per_state().iter() {
            if bound.is_some_and(|b| !(b.is_finite() && b >= 0.0)) {
                return Err(ValidationError::new(&format!("{field}/{}", state.name()), "must be a finite number >= 0"));
            }
        }
        Ok(())
    }
}

/// A case succeeds when it completes (not diverged) and meets every bound given.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct Success {
    /// Bounds on the RMS of `e = x - x_m` over the run, per state.
    #[serde(default)]
    pub max_rms_error: StateBounds,
    /// Bounds on `max |e|` over the run, per state.
    #[serde(default)]
    pub max_abs_error: StateBounds,
    /// Bound on |sigma^ - sigma| at the end of the run, every actuator.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_sigma_error: Option<f64>,
}

impl Success {
    /// Whether a completed case with these metrics and final LOE error succeeds.
    pub fn holds(&self, metrics: &Metrics, final_sigma_error: f64) -> bool {
        self.max_rms_error.holds(&metrics.rms_error)
            && self.max_abs_error.holds(&metrics.max_abs_error)
            && self.max_sigma_error.is_none_or(|b| final_sigma_error <= b)
    }

    /// Checks that every bound given is a finite number at least 0.
    pub fn validate(&self) -> Result<(), ValidationError> {
        self.max_rms_error.validate("/success/max_rms_error")?;
        self.max_abs_error.validate("/success/max_abs_error")?;
        if self.max_sigma_error.is_some_and(|b| !(b.is_finite() && b >= 0.0)) {
            return Err(ValidationError::new("/success/max_sigma_error", "must be a finite number >= 0"));
        }
        Ok(())
    }
}
