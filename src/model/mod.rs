//! The model: the plant class and the aircraft, the auxiliary system, the reconfigurable
//! controller with its gains and designs, the reference models and what bounds them, and
//! the fault flags read from the estimates. Imports nothing else of the crate.

pub mod channels;
pub mod controller;
pub mod design;
pub mod equations;
pub mod fdi;
pub mod gains;
pub mod governor;
pub mod math;
pub mod observer;
pub mod plant;
pub mod quadrotor;
pub mod reference;
pub mod uav;
