//! The model-independent part of an FMU instance: the value store, the FMI 2.0
//! Co-Simulation state machine, the checks of every call, `fmi2FMUstate`
//! snapshots and their serialization. [`crate::export`] turns the C calls into
//! calls of [`Slave`]; [`Instance`] implements it for every [`Model`].

use std::any::Any;

use crate::fmi2::Status;
use crate::model::Model;
use crate::variables::{start_values, Causality, Type, Variable};

/// The states of the FMI 2.0 Co-Simulation state machine (FMI 2.0.4, section 4.2.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    Instantiated = 1,
    InitializationMode = 2,
    StepComplete = 4,
    /// `fmi2DoStep` returned `fmi2Discard`: only roll back, read, terminate or reset.
    StepFailed = 8,
    Terminated = 16,
    Error = 32,
    Fatal = 64,
}

impl State {
    fn from_code(code: u32) -> Option<State> {
        [State::Instantiated, State::InitializationMode, State::StepComplete, State::StepFailed, State::Terminated, State::Error, State::Fatal]
            .into_iter()
            .find(|s| *s as u32 == code)
    }
}

/// Sets of states in which a function may be called (bit masks of [`State`]).
pub mod mask {
    use super::State::*;
    pub const SETUP: u32 = Instantiated as u32;
    pub const EXIT_INIT: u32 = InitializationMode as u32;
    pub const TERMINATE: u32 = StepComplete as u32 | StepFailed as u32;
    pub const ANY_LIVE: u32 = Instantiated as u32 | INITIALIZED | Terminated as u32 | Error as u32;
    pub const GET: u32 = InitializationMode as u32 | INITIALIZED | Terminated as u32 | Error as u32;
    pub const SET: u32 = Instantiated as u32 | InitializationMode as u32 | StepComplete as u32;
    pub const DO_STEP: u32 = StepComplete as u32;
    pub const STATUS: u32 = INITIALIZED | Terminated as u32;
    const INITIALIZED: u32 = InitializationMode as u32 | StepComplete as u32 | StepFailed as u32;
}

/// Why a call did not succeed and what it does to the instance.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    pub status: Status,
    pub message: String,
    /// The instance enters [`State::Error`] (a failure of the model, not of the call's arguments).
    pub enters_error_state: bool,
}

impl Failure {
    /// A call that was wrong and had no effect (illegal sequence, bad argument): `fmi2Error`.
    pub fn usage(message: impl Into<String>) -> Self {
        Failure { status: Status::Error, message: message.into(), enters_error_state: false }
    }

    /// The model cannot go on: `fmi2Error`, the instance enters the error state.
    pub fn model(message: impl Into<String>) -> Self {
        Failure { status: Status::Error, message: message.into(), enters_error_state: true }
    }

    /// A request that was refused, the instance unchanged and usable: `fmi2Discard`.
    pub fn discard(message: impl Into<String>) -> Self {
        Failure { status: Status::Discard, message: message.into(), enters_error_state: false }
    }
}

pub type Outcome<T = ()> = Result<T, Failure>;

/// What [`crate::export`] calls on an instance, whatever its model.
pub trait Slave {
    fn state(&self) -> State;
    fn set_state(&mut self, state: State);
    fn setup_experiment(&mut self, start_time: f64) -> Outcome;
    fn enter_initialization_mode(&mut self) -> Outcome;
    fn exit_initialization_mode(&mut self) -> Outcome;
    fn terminate(&mut self) -> Outcome;
    fn reset(&mut self);
    /// Reads the variables `vrs` of type `ty` into `out`.
    fn get(&mut self, ty: Type, vrs: &[u32], out: &mut dyn FnMut(usize, f64)) -> Outcome;
    /// Sets the variables `vrs` of type `ty`; all or none are taken.
    fn set(&mut self, ty: Type, vrs: &[u32], values: &[f64]) -> Outcome;
    fn do_step(&mut self, t: f64, h: f64) -> Outcome;
    fn last_successful_time(&self) -> f64;
    /// The slave cannot continue (after a discarded step).
    fn terminated(&self) -> bool;
    fn last_step_status(&self) -> Status;
    fn snapshot(&self) -> Box<dyn Any>;
    fn restore(&mut self, snapshot: &dyn Any) -> Outcome;
    fn serialized_size(&self) -> usize;
    fn serialize(&self, snapshot: &dyn Any) -> Outcome<Vec<u8>>;
    fn deserialize(&self, bytes: &[u8]) -> Outcome<Box<dyn Any>>;
}

/// Everything an instance is, which is also what an `fmi2FMUstate` holds.
#[derive(Debug, Clone)]
pub struct Instance<M: Model> {
    /// Every variable's value, indexed by value reference.
    values: Vec<f64>,
    /// Built at `fmi2ExitInitializationMode`.
    model: Option<M>,
    state: State,
    start_time: f64,
    outputs_current: bool,
    terminated: bool,
    last_step: Status,
}

impl<M: Model> Default for Instance<M> {
    fn default() -> Self {
        Instance {
            values: start_values(M::VARIABLES),
            model: None,
            state: State::Instantiated,
            start_time: 0.0,
            outputs_current: false,
            terminated: false,
            last_step: Status::Ok,
        }
    }
}

/// Identifies the serialized format; bump [`FORMAT_VERSION`] when it changes.
const MAGIC: &[u8; 8] = b"ftc-fmu\0";
const FORMAT_VERSION: u32 = 1;
/// magic, version, table length, state, flags, last step status, start time.
const HEADER: usize = 8 + 4 * 5 + 8;

fn variable(table: &[Variable], vr: u32) -> Outcome<&Variable> {
    table.get(vr as usize).ok_or_else(|| Failure::usage(format!("unknown value reference {vr}")))
}

impl<M: Model> Instance<M> {
    /// Brings the outputs up to date with the inputs and the model state.
    fn update_outputs(&mut self) -> Outcome {
        if self.outputs_current || self.state == State::Error {
            return Ok(());
        }
        let result = match &mut self.model {
            Some(model) => model.outputs(&mut self.values),
            None => {
                let mut provisional = M::build(&self.values, self.start_time).map_err(Failure::model)?;
                provisional.outputs(&mut self.values)
            }
        };
        result.map_err(|d| Failure::model(d.to_string()))?;
        self.outputs_current = true;
        Ok(())
    }

    fn check_settable(&self, var: &Variable, ty: Type) -> Outcome {
        if var.ty != ty {
            return Err(Failure::usage(format!("{} is a {:?} variable, not {ty:?}", var.name, var.ty)));
        }
        match var.causality {
            Causality::Output => Err(Failure::usage(format!("{} is an output and cannot be set", var.name))),
            Causality::Parameter if !matches!(self.state, State::Instantiated | State::InitializationMode) => Err(Failure::usage(format!(
                "{} is a fixed parameter and cannot be set after initialization (fmi2Reset first)",
                var.name
            ))),
            _ => Ok(()),
        }
    }

    fn encode(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.serialized_size());
        out.extend_from_slice(MAGIC);
        let flags = u32::from(self.model.is_some()) | u32::from(self.terminated) << 1 | u32::from(self.outputs_current) << 2;
        for word in [FORMAT_VERSION, self.values.len() as u32, self.state as u32, flags, self.last_step as u32] {
            out.extend_from_slice(&word.to_le_bytes());
        }
        out.extend_from_slice(&self.start_time.to_le_bytes());
        let model_state = self.model.as_ref().map_or_else(|| vec![0.0; M::STATE_LEN], M::save);
        for v in self.values.iter().chain(&model_state) {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out
    }

    fn decode(bytes: &[u8]) -> Result<Self, String> {
        let size = HEADER + 8 * (M::VARIABLES.len() + M::STATE_LEN);
        if bytes.len() != size {
            return Err(format!("a serialized {} state has {size} bytes, got {}", M::IDENTIFIER, bytes.len()));
        }
        if &bytes[..8] != MAGIC {
            return Err("not a serialized ftc-fmu state".into());
        }
        let word = |i: usize| u32::from_le_bytes(bytes[8 + 4 * i..12 + 4 * i].try_into().expect("4 bytes"));
        let real = |offset: usize| f64::from_le_bytes(bytes[offset..offset + 8].try_into().expect("8 bytes"));
        if word(0) != FORMAT_VERSION {
            return Err(format!("serialized state format {} is not the supported {FORMAT_VERSION}", word(0)));
        }
        if word(1) as usize != M::VARIABLES.len() {
            return Err(format!("serialized state has {} variables, {} has {}", word(1), M::IDENTIFIER, M::VARIABLES.len()));
        }
        let state = State::from_code(word(2)).ok_or("serialized state has an unknown instance state")?;
        let flags = word(3);
        let last_step = [Status::Ok, Status::Discard].into_iter().find(|s| *s as u32 == word(4)).ok_or("unknown step status")?;
        let start_time = real(HEADER - 8);
        let reals: Vec<f64> = (0..M::VARIABLES.len() + M::STATE_LEN).map(|i| real(HEADER + 8 * i)).collect();
        let (values, model_state) = reals.split_at(M::VARIABLES.len());
        let model = if flags & 1 != 0 {
            let mut model = M::build(values, start_time)?;
            model.restore(model_state);
            Some(model)
        } else if matches!(state, State::Instantiated | State::InitializationMode) {
            None
        } else {
            return Err(format!("serialized state in {state:?} has no model state"));
        };
        Ok(Instance {
            values: values.to_vec(),
            model,
            state,
            start_time,
            outputs_current: flags & 4 != 0,
            terminated: flags & 2 != 0,
            last_step,
        })
    }
}

impl<M: Model> Slave for Instance<M> {
    fn state(&self) -> State {
        self.state
    }

    fn set_state(&mut self, state: State) {
        self.state = state;
    }

    fn setup_experiment(&mut self, start_time: f64) -> Outcome {
        if !start_time.is_finite() {
            return Err(Failure::usage(format!("startTime = {start_time} is not a finite number")));
        }
        self.start_time = start_time;
        self.outputs_current = false;
        Ok(())
    }

    fn enter_initialization_mode(&mut self) -> Outcome {
        self.state = State::InitializationMode;
        Ok(())
    }

    fn exit_initialization_mode(&mut self) -> Outcome {
        self.model = Some(M::build(&self.values, self.start_time).map_err(Failure::model)?);
        self.outputs_current = false;
        self.state = State::StepComplete;
        Ok(())
    }

    fn terminate(&mut self) -> Outcome {
        self.state = State::Terminated;
        Ok(())
    }

    fn reset(&mut self) {
        *self = Instance::default();
    }

    fn get(&mut self, ty: Type, vrs: &[u32], out: &mut dyn FnMut(usize, f64)) -> Outcome {
        for &vr in vrs {
            let var = variable(M::VARIABLES, vr)?;
            if var.ty != ty {
                return Err(Failure::usage(format!("{} is a {:?} variable, not {ty:?}", var.name, var.ty)));
            }
        }
        if vrs.iter().any(|&vr| M::VARIABLES[vr as usize].causality == Causality::Output) {
            self.update_outputs()?;
        }
        for (i, &vr) in vrs.iter().enumerate() {
            out(i, self.values[vr as usize]);
        }
        Ok(())
    }

    fn set(&mut self, ty: Type, vrs: &[u32], values: &[f64]) -> Outcome {
        for (&vr, &value) in vrs.iter().zip(values) {
            let var = variable(M::VARIABLES, vr)?;
            self.check_settable(var, ty)?;
            if let Some(reason) = var.reject(value) {
                return Err(Failure::discard(format!("{reason}; the value was not taken")));
            }
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            self.values[vr as usize] = value;
        }
        self.outputs_current &= vrs.is_empty();
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Outcome {
        let model = self.model.as_mut().expect("a model exists in StepComplete");
        if !(h > 0.0 && h.is_finite()) {
            return Err(Failure::usage(format!("communicationStepSize = {h} must be a finite number > 0")));
        }
        // The master's clock and the FMU's (a sum of step sizes) differ by round-off
        // only; a drift beyond 1e-9 relative, within 1e-3 of the step, is taken up.
        let now = model.time();
        let offset = (t - now).abs();
        let round_off = 1e-9 * (1.0 + now.abs());
        if offset.is_nan() || offset > round_off.max(1e-3 * h) {
            return Err(Failure::usage(format!("currentCommunicationPoint = {t} s is not the FMU's time {now} s")));
        }
        if offset > round_off {
            model.set_time(t);
        }
        self.outputs_current = false;
        match model.do_step(&self.values, h) {
            Ok(()) => {
                self.last_step = Status::Ok;
                Ok(())
            }
            Err(divergence) => {
                self.state = State::StepFailed;
                self.terminated = true;
                self.last_step = Status::Discard;
                Err(Failure::discard(format!(
                    "{divergence}; the step from {t} s over {h} s was discarded, the last successful time is {} s",
                    model.time()
                )))
            }
        }
    }

    fn last_successful_time(&self) -> f64 {
        self.model.as_ref().map_or(self.start_time, M::time)
    }

    fn terminated(&self) -> bool {
        self.terminated
    }

    fn last_step_status(&self) -> Status {
        self.last_step
    }

    fn snapshot(&self) -> Box<dyn Any> {
        Box::new(self.clone())
    }

    fn restore(&mut self, snapshot: &dyn Any) -> Outcome {
        let saved = snapshot
            .downcast_ref::<Instance<M>>()
            .ok_or_else(|| Failure::usage(format!("the FMU state was not taken from a {} instance", M::IDENTIFIER)))?;
        *self = saved.clone();
        Ok(())
    }

    fn serialized_size(&self) -> usize {
        HEADER + 8 * (self.values.len() + M::STATE_LEN)
    }

    fn serialize(&self, snapshot: &dyn Any) -> Outcome<Vec<u8>> {
        snapshot
            .downcast_ref::<Instance<M>>()
            .map(Instance::encode)
            .ok_or_else(|| Failure::usage(format!("the FMU state was not taken from a {} instance", M::IDENTIFIER)))
    }

    fn deserialize(&self, bytes: &[u8]) -> Outcome<Box<dyn Any>> {
        Instance::<M>::decode(bytes).map(|i| Box::new(i) as Box<dyn Any>).map_err(Failure::usage)
    }
}
