//! The UAV written as equations (`plants/uav.json`), compiled: `#[path]`-included by
//! `tests/equations.rs` and `benches/equations.rs`.

use ftc::equations::EquationPlant;
use ftc::plant_document::PlantDocument;

/// `plants/uav.json`.
pub const UAV: &str = include_str!("../../plants/uav.json");

/// The UAV written as equations.
pub fn uav_equations() -> EquationPlant<3> {
    let document = PlantDocument::from_value(serde_json::from_str(UAV).unwrap(), "/plant").unwrap();
    EquationPlant::new(document.compile("/plant").unwrap()).expect("three states")
}
