//! The model- and version-independent part of an FMU instance, one file per job:
//! `state_machine` (statuses, modes, failures, the life cycle), `values` (the
//! value store and the checks of every get and set), `co_simulation` (steps),
//! `model_exchange` (states, derivatives, time and step events),
//! `directional` (directional derivatives from the model's exact partials) and
//! `snapshot` (FMU state snapshots and their serialization).
//!
//! The export layers ([`crate::fmi2::export`], [`crate::fmi3::export`]) own which
//! call is legal in which [`State`] and the C types; they call [`Fmu`], which
//! [`Instance`] implements for every [`Model`].

mod access;
mod co_simulation;
mod directional;
mod model_exchange;
mod snapshot;
mod state_machine;
mod values;

use std::any::Any;
use std::sync::Arc;

pub use model_exchange::EventUpdate;
use state_machine::require;
pub use state_machine::{Failure, Interface, Outcome, State, Status, CALLS, LOG_CATEGORIES};

use crate::model::Model;
use crate::variables::{start_values, Type};

/// What the export layers call on an instance, whatever its model.
pub trait Fmu {
    fn state(&self) -> State;
    fn set_state(&mut self, state: State);
    fn interface(&self) -> Interface;
    fn setup_experiment(&mut self, start_time: f64) -> Outcome;
    fn enter_initialization_mode(&mut self) -> Outcome;
    /// Builds the model; Co-Simulation enters Step Mode, Model Exchange Event Mode.
    fn exit_initialization_mode(&mut self) -> Outcome;
    fn terminate(&mut self) -> Outcome;
    fn reset(&mut self);
    /// Reads the variables `vrs` of type `ty` into `out` (as long as `vrs`).
    fn get(&mut self, ty: Type, vrs: &[u32], out: &mut [f64]) -> Outcome;
    /// Sets the variables `vrs` of type `ty`; all or none are taken.
    fn set(&mut self, ty: Type, vrs: &[u32], values: &[f64]) -> Outcome;
    fn do_step(&mut self, t: f64, h: f64) -> Outcome;
    fn last_successful_time(&self) -> f64;
    /// The instance cannot continue (after a discarded step).
    fn terminated(&self) -> bool;
    fn last_step_status(&self) -> Status;
    fn number_of_states(&self) -> usize;
    fn enter_event_mode(&mut self) -> Outcome;
    fn update_discrete_states(&mut self) -> Outcome<EventUpdate>;
    fn enter_continuous_time_mode(&mut self) -> Outcome;
    /// Whether a step event is due (a state left its projection bounds).
    fn completed_integrator_step(&mut self) -> Outcome<bool>;
    fn set_time(&mut self, t: f64) -> Outcome;
    fn set_continuous_states(&mut self, x: &[f64]) -> Outcome;
    fn continuous_states(&mut self, x: &mut [f64]) -> Outcome;
    fn derivatives(&mut self, dx: &mut [f64]) -> Outcome;
    fn nominals(&self, nominals: &mut [f64]) -> Outcome;
    /// `sensitivity = J seed`, `J` the partials of `unknowns` with respect to `knowns`.
    fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Outcome;
    fn snapshot(&self) -> Box<dyn Any>;
    fn restore(&mut self, snapshot: &dyn Any) -> Outcome;
    fn serialized_size(&self) -> usize;
    fn serialize(&self, snapshot: &dyn Any) -> Outcome<Vec<u8>>;
    fn deserialize(&self, bytes: &[u8]) -> Outcome<Box<dyn Any>>;
}

/// Everything an instance is, which is also what an FMU state snapshot holds.
#[derive(Debug, Clone)]
pub struct Instance<M: Model> {
    interface: Interface,
    /// Every variable's value, indexed by value reference.
    values: Vec<f64>,
    /// Built at the end of initialization.
    model: Option<M>,
    state: State,
    start_time: f64,
    outputs_current: bool,
    derivatives_current: bool,
    terminated: bool,
    last_step: Status,
    /// The checks and copies of every call, precomputed from the variable table.
    tables: Arc<access::Tables>,
}

impl<M: Model> Instance<M> {
    pub fn new(interface: Interface) -> Self {
        Instance {
            interface,
            values: start_values(M::VARIABLES),
            model: None,
            state: State::Instantiated,
            start_time: 0.0,
            outputs_current: false,
            derivatives_current: false,
            terminated: false,
            last_step: Status::Ok,
            tables: Arc::new(access::Tables::new(M::VARIABLES)),
        }
    }

    fn invalidate(&mut self) {
        self.outputs_current = false;
        self.derivatives_current = false;
    }

    fn model_mut(&mut self) -> Outcome<&mut M> {
        self.model.as_mut().ok_or_else(|| Failure::usage("the model exists after initialization only"))
    }
}

impl<M: Model> Fmu for Instance<M> {
    fn state(&self) -> State {
        self.state
    }

    fn set_state(&mut self, state: State) {
        self.state = state;
    }

    fn interface(&self) -> Interface {
        self.interface
    }

    fn terminated(&self) -> bool {
        self.terminated
    }

    fn last_step_status(&self) -> Status {
        self.last_step
    }

    fn setup_experiment(&mut self, start_time: f64) -> Outcome {
        Instance::setup_experiment(self, start_time)
    }

    fn enter_initialization_mode(&mut self) -> Outcome {
        Instance::enter_initialization_mode(self)
    }

    fn exit_initialization_mode(&mut self) -> Outcome {
        Instance::exit_initialization_mode(self)
    }

    fn terminate(&mut self) -> Outcome {
        Instance::terminate(self)
    }

    fn reset(&mut self) {
        Instance::reset(self)
    }

    fn get(&mut self, ty: Type, vrs: &[u32], out: &mut [f64]) -> Outcome {
        Instance::get(self, ty, vrs, out)
    }

    fn set(&mut self, ty: Type, vrs: &[u32], values: &[f64]) -> Outcome {
        Instance::set(self, ty, vrs, values)
    }

    fn do_step(&mut self, t: f64, h: f64) -> Outcome {
        Instance::do_step(self, t, h)
    }

    fn last_successful_time(&self) -> f64 {
        Instance::last_successful_time(self)
    }

    fn number_of_states(&self) -> usize {
        Instance::number_of_states(self)
    }

    fn enter_event_mode(&mut self) -> Outcome {
        Instance::enter_event_mode(self)
    }

    fn update_discrete_states(&mut self) -> Outcome<EventUpdate> {
        Instance::update_discrete_states(self)
    }

    fn enter_continuous_time_mode(&mut self) -> Outcome {
        Instance::enter_continuous_time_mode(self)
    }

    fn completed_integrator_step(&mut self) -> Outcome<bool> {
        Instance::completed_integrator_step(self)
    }

    fn set_time(&mut self, t: f64) -> Outcome {
        Instance::set_time(self, t)
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> Outcome {
        Instance::set_continuous_states(self, x)
    }

    fn continuous_states(&mut self, x: &mut [f64]) -> Outcome {
        Instance::continuous_states(self, x)
    }

    fn derivatives(&mut self, dx: &mut [f64]) -> Outcome {
        Instance::derivatives(self, dx)
    }

    fn nominals(&self, nominals: &mut [f64]) -> Outcome {
        Instance::nominals(self, nominals)
    }

    fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Outcome {
        Instance::directional_derivative(self, unknowns, knowns, seed, sensitivity)
    }

    fn snapshot(&self) -> Box<dyn Any> {
        Instance::snapshot(self)
    }

    fn restore(&mut self, snapshot: &dyn Any) -> Outcome {
        Instance::restore(self, snapshot)
    }

    fn serialized_size(&self) -> usize {
        Instance::serialized_size(self)
    }

    fn serialize(&self, snapshot: &dyn Any) -> Outcome<Vec<u8>> {
        Instance::serialize(self, snapshot)
    }

    fn deserialize(&self, bytes: &[u8]) -> Outcome<Box<dyn Any>> {
        Instance::deserialize(self, bytes)
    }
}
