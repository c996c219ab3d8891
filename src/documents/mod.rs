//! What a scenario says: its types and their validation, the time signals of references,
//! faults and disturbances, the measurement noise, the presets and the document layer (a
//! document merged over its preset), and the errors that name a field. Imports only the
//! model.

pub mod document;
pub mod error;
pub mod faults;
pub mod noise;
pub mod plant_document;
pub mod plants;
pub mod preset;
pub mod scenario;
pub mod scenario_plant;
pub mod signal;
