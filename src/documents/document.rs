//! The document layer of a scenario: a scenario document (`docs/reference.md`) is a
//! preset ([`crate::preset`]) with the document merged over it (sections `plant`,
//! `initial`, `gains`, `reference`, `faults`, `disturbance`, `noise` key by key, signals
//! whole),
//! then type-checked and validated ([`Scenario::validate`]); errors name the field
//! as a JSON Pointer.

use std::sync::Arc;

use serde_json::{Map, Value};

use crate::channels::{with_channels, PerActuator, PerState, UAV};
use crate::error::{pointer, pointer_segment, ValidationError};
use crate::preset;
use crate::scenario::Scenario;
use crate::scenario_plant::{DocumentPlant, ScenarioPlant};
use crate::signal::Signal;

/// Sections of a scenario that merge key by key over the preset.
const SECTIONS: [&str; 9] =
    ["plant", "initial", "gains", "reference", "faults", "disturbance", "noise", "actuator_faults", "sensor_faults"];

impl Scenario {
    /// A named preset (see [`preset::names`]).
    pub fn preset(name: &str) -> Result<Self, ValidationError> {
        preset::build(name).ok_or_else(|| {
            ValidationError::new("/preset", format!("unknown preset `{name}`; known: {}", preset::names().join(", ")))
        })
    }

    /// Parses a scenario document (JSON text), merges it over its preset and validates it.
    pub fn from_json_str(text: &str) -> Result<Self, ValidationError> {
        let value: Value =
            serde_json::from_str(text).map_err(|e| ValidationError::new("", format!("malformed JSON: {e}")))?;
        Self::from_value(value)
    }

    /// Merges a scenario document over its preset and validates the result.
    pub fn from_value(value: Value) -> Result<Self, ValidationError> {
        Self::from_complete(Self::complete(value)?)
    }

    /// The complete document a scenario document stands for: its preset with the
    /// document merged over it (not yet type-checked or validated).
    pub fn complete(value: Value) -> Result<Map<String, Value>, ValidationError> {
        let Value::Object(doc) = value else {
            return Err(ValidationError::new("", "a scenario must be a JSON object"));
        };
        let name = match doc.get("preset") {
            None => preset::DEFAULT,
            Some(Value::String(s)) => s.as_str(),
            Some(_) => return Err(ValidationError::new("/preset", "must be a string")),
        };
        let mut base = Self::preset(name)?;
        let gains = match doc.get("plant").filter(|p| ScenarioPlant::is_document(p)) {
            Some(plant) => reseat(&mut base, DocumentPlant::from_value(plant.clone())?),
            None => Map::new(),
        };
        let Value::Object(mut merged) = serde_json::to_value(&base).expect("a scenario serializes") else {
            unreachable!("a scenario serializes to an object")
        };
        merge_gains(&mut merged, gains)?;
        merge(&mut merged, doc)?;
        Ok(merged)
    }

    /// Type-checks and validates a complete document (see [`Scenario::complete`]).
    /// The plant is read first: its channels name the other sections.
    pub fn from_complete(document: Map<String, Value>) -> Result<Self, ValidationError> {
        let plant = ScenarioPlant::from_value(document.get("plant").cloned().unwrap_or(Value::Object(Map::new())))?;
        let scenario: Scenario = with_channels(plant.channels(), || {
            serde_path_to_error::deserialize(Value::Object(document)).map_err(|e| {
                let field = pointer(e.path());
                ValidationError::new(&field, e.into_inner().to_string())
            })
        })?;
        scenario.validate()?;
        Ok(scenario)
    }
}

/// Overlays `doc` on `base`: top-level keys replace, sections merge one level deeper.
fn merge(base: &mut Map<String, Value>, doc: Map<String, Value>) -> Result<(), ValidationError> {
    for (key, value) in doc {
        let Some(slot) = base.get_mut(&key) else {
            return Err(unknown_field(&format!("/{key}"), base));
        };
        let value = if key == "plant" { named_plant(slot, value) } else { value };
        if key == "plant" && (ScenarioPlant::is_document(&value) || names_another_plant(slot, &value)) {
            *slot = value;
            continue;
        }
        match (SECTIONS.contains(&key.as_str()), slot, value) {
            (true, Value::Object(section), Value::Object(entries)) => {
                for (k, v) in entries {
                    let Some(entry) = section.get_mut(&k) else {
                        return Err(unknown_field(&format!("/{key}/{k}"), section));
                    };
                    *entry = v;
                }
            }
            (_, slot, value) => *slot = value,
        }
    }
    Ok(())
}

/// The preset `base` flying the plant document `plant` (`docs/plants.md`, A scenario with
/// a plant document): the preset's sections stay where they name the document's channels
/// (a preset of the same plant); otherwise the plant starts at its initial state and holds
/// it (references constant there), with no fault, no disturbance, no noise. Returns the
/// document's `gains`, which merge over the preset's.
fn reseat(base: &mut Scenario, plant: DocumentPlant) -> Map<String, Value> {
    let channels = plant.equations.channels().expect("kept when the document was read");
    let names = |c: &crate::channels::PlantChannels| (c.states.map(|s| s.name), c.actuators.map(|a| a.name));
    if names(base.plant.channels()) != names(channels) {
        let initial = PerState::from_fn(|s| plant.equations.states[s.index()].initial);
        base.initial = initial;
        base.reference = initial.map(Signal::Constant);
        base.faults = PerActuator::from_fn(|_| Signal::Constant(1.0));
        base.disturbance = PerState::from_fn(|_| Signal::Constant(0.0));
        base.noise = Default::default();
        base.actuator_faults = Default::default();
        base.sensor_faults = Default::default();
    }
    let gains = plant.document.gains.clone();
    base.plant = ScenarioPlant::Document(Arc::new(plant));
    gains
}

/// Merges a plant document's `gains` over the complete document's, key by key.
fn merge_gains(merged: &mut Map<String, Value>, gains: Map<String, Value>) -> Result<(), ValidationError> {
    let Some(Value::Object(section)) = merged.get_mut("gains") else { unreachable!("a scenario serializes its gains") };
    for (k, v) in gains {
        let Some(entry) = section.get_mut(&k) else {
            return Err(unknown_field(&format!("/plant/gains/{}", pointer_segment(&k)), section));
        };
        *entry = v;
    }
    Ok(())
}

/// The `plant` section `doc` without a `name` that repeats the UAV's of a `base` without
/// one (the UAV), so that it merges key by key.
fn named_plant(base: &Value, mut doc: Value) -> Value {
    if base.get("name").is_none() && doc.get("name").and_then(Value::as_str) == Some(UAV.plant) {
        doc.as_object_mut().map(|d| d.remove("name"));
    }
    doc
}

/// Whether the `plant` section `doc` names another plant than `base` (no name: the UAV):
/// then it stands whole, its missing parameters the plant's defaults.
fn names_another_plant(base: &Value, doc: &Value) -> bool {
    let name = |v: &Value| v.get("name").cloned().unwrap_or_else(|| UAV.plant.into());
    doc.get("name").is_some() && name(base) != name(doc)
}

fn unknown_field(field: &str, known: &Map<String, Value>) -> ValidationError {
    let names: Vec<&str> = known.keys().map(String::as_str).collect();
    ValidationError::new(field, format!("unknown field; expected one of {}", names.join(", ")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::ControllerKind;
    use crate::signal::Signal;

    fn err(json: &str) -> ValidationError {
        Scenario::from_json_str(json).unwrap_err()
    }

    #[test]
    fn empty_document_is_the_paper() {
        let s = Scenario::from_json_str("{}").unwrap();
        assert_eq!(s, Scenario::preset("paper").unwrap());
        assert_eq!(s.duration, 60.0);
        assert_eq!(s.gains.p, [0.3, 1800.0, 2000.0]);
    }

    #[test]
    fn sections_merge_key_by_key() {
        let s = Scenario::from_json_str(r#"{"controller": "baseline", "plant": {"W": 142392.15}, "gains": {"m_max": 0.3}, "faults": {"n": {"constant": 0.5}}}"#).unwrap();
        assert_eq!(s.controller, ControllerKind::Baseline);
        assert_eq!(s.plant.uav().unwrap().w, 142392.15);
        assert_eq!(s.plant.uav().unwrap().rho, 1.2251, "other plant fields come from the preset");
        assert_eq!(s.gains.m_max, Some(0.3));
        assert_eq!(s.faults.n, Signal::Constant(0.5));
        assert_eq!(s.faults.t, Scenario::preset("paper").unwrap().faults.t);
    }

    #[test]
    fn errors_name_the_field() {
        assert_eq!(err(r#"{"step": -0.001}"#).field, "/step");
        assert_eq!(err(r#"{"step": 0}"#).field, "/step");
        assert_eq!(err(r#"{"mode": "sampled", "comm_step": 0.0015}"#).field, "/comm_step");
        assert!(
            Scenario::from_json_str(r#"{"mode": "sampled", "comm_step": 0.0005}"#).is_ok(),
            "one sub-step of comm_step"
        );
        assert!(Scenario::from_json_str(r#"{"mode": "sampled", "comm_step": 0.003}"#).is_ok());
        assert_eq!(err(r#"{"duration": 1e6}"#).field, "/duration");
        assert_eq!(err(r#"{"gains": {"sigma_min": [0.0, 0.2, 0.2]}}"#).field, "/gains/sigma_min/0");
        assert_eq!(err(r#"{"gains": {"sigma_max": [1.2, 0.1, 1.2]}}"#).field, "/gains/sigma_max/1");
        assert_eq!(err(r#"{"gains": {"P": [0.3, "a", 1]}}"#).field, "/gains/P/1");
        assert_eq!(err(r#"{"gains": {"P": [0.3, 1]}}"#).field, "/gains/P");
        assert_eq!(err(r#"{"warp": 9}"#).field, "/warp");
        assert_eq!(err(r#"{"plant": {"mass": 9}}"#).field, "/plant/mass");
        assert_eq!(err(r#"{"faults": {"T": {"ramp": 1}}}"#).field, "/faults/T");
        assert_eq!(err(r#"{"faults": {"T": {"points": [[0, 1], [2, 1], [1, 0]]}}}"#).field, "/faults/T/points/2");
        assert_eq!(err(r#"{"preset": "moon"}"#).field, "/preset");
        assert_eq!(err(r#"{"controller": "pid"}"#).field, "/controller");
        assert_eq!(err(r#"{"initial": {"gamma": 2}}"#).field, "/initial/gamma");
        assert_eq!(err(r#"{"output_interval": 0.0015}"#).field, "/output_interval");
        assert_eq!(err(r#"{"duration": 10, "step": 1e-5, "output_interval": 1e-5}"#).field, "/output_interval");
        assert!(err("[1]").message.contains("object"));
        assert!(err("{").message.contains("malformed"));
        assert!(err(r#"{"warp": 9}"#).message.contains("expected one of"));
        assert_eq!(err(r#"{"actuator_faults": {"n": {"stuck_at": -1}}}"#).field, "/actuator_faults/n/stuck_at");
        assert_eq!(err(r#"{"actuator_faults": {"n": {"stuck": 1}}}"#).field, "/actuator_faults/n/stuck");
        assert_eq!(err(r#"{"sensor_faults": {"chi": {"bias": {"ramp": 1}}}}"#).field, "/sensor_faults/chi/bias");
        assert_eq!(err(r#"{"sensor_faults": {"beta": {}}}"#).field, "/sensor_faults/beta");
    }

    #[test]
    fn non_finite_numbers_are_rejected() {
        let mut s = Scenario::preset("paper").unwrap();
        s.gains.zeta = f64::INFINITY;
        assert_eq!(s.validate().unwrap_err().field, "/gains/zeta");
        let mut s = Scenario::preset("paper").unwrap();
        s.initial.chi = f64::NAN;
        assert_eq!(s.validate().unwrap_err().field, "/initial/chi");
    }

    #[test]
    fn every_preset_is_valid_and_round_trips() {
        for name in preset::names() {
            let s = Scenario::preset(name).unwrap();
            s.validate().unwrap();
            let text = serde_json::to_string(&s).unwrap();
            assert_eq!(Scenario::from_json_str(&text).unwrap(), s, "preset {name}");
        }
    }
}
