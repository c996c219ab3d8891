//! The model- and version-independent part of an FMU instance: the value store,
//! the states of the FMI state machines (FMI 2.0 and 3.0 name the same modes), the
//! checks of every call, Co-Simulation steps, Model Exchange (states, derivatives,
//! time and step events), FMU state snapshots and their serialization.
//!
//! The export layers ([`crate::fmi2::export`], [`crate::fmi3::export`]) own which
//! call is legal in which [`State`] and the C types; they call [`Fmu`], which
//! [`Instance`] implements for every [`Model`].

use std::any::Any;

use ftc::Divergence;

use crate::model::{instantiation_token, Model};
use crate::variables::{derivatives, start_values, Causality, Type, Variable};

/// The log categories of both `modelDescription.xml`, in this order.
pub const LOG_CATEGORIES: [(&str, &str); 4] = [
    ("logStatusDiscard", "Refused values and discarded steps (divergence of the plant or the controller)"),
    ("logStatusError", "Illegal calls, bad arguments and model errors"),
    ("logStatusFatal", "Internal errors (a caught panic)"),
    ("logCalls", "Every successful FMI call (debug logging)"),
];
/// Index of `logCalls` in [`LOG_CATEGORIES`].
pub const CALLS: usize = 3;

/// The outcome of a call, whatever the FMI version (`fmi2Status` and `fmi3Status`
/// share these codes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

/// Which interface an instance was instantiated for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    ModelExchange = 0,
    CoSimulation = 1,
}

/// The modes of the FMI 2.0 and 3.0 state machines (FMI 2.0.4 sections 3.2.3 and
/// 4.2.4; FMI 3.0 section 3.2): bit flags, so the export layers test a call
/// against a mask of the states it is legal in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    Instantiated = 1,
    InitializationMode = 2,
    /// Model Exchange: discrete changes (time and step events).
    EventMode = 4,
    /// Model Exchange: the importer integrates the continuous states.
    ContinuousTimeMode = 8,
    /// Co-Simulation: FMI 2.0 `stepComplete`, FMI 3.0 Step Mode.
    StepMode = 16,
    /// A step returned Discard: only read, roll back, terminate, reset (FMI 2.0
    /// `stepFailed`, FMI 3.0 the discarded step).
    StepFailed = 32,
    Terminated = 64,
    Error = 128,
    Fatal = 256,
}

impl State {
    const ALL: [State; 9] = [
        State::Instantiated,
        State::InitializationMode,
        State::EventMode,
        State::ContinuousTimeMode,
        State::StepMode,
        State::StepFailed,
        State::Terminated,
        State::Error,
        State::Fatal,
    ];

    fn from_code(code: u32) -> Option<State> {
        State::ALL.into_iter().find(|s| *s as u32 == code)
    }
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
    /// A call that was wrong and had no effect (illegal sequence, bad argument): Error.
    pub fn usage(message: impl Into<String>) -> Self {
        Failure { status: Status::Error, message: message.into(), enters_error_state: false }
    }

    /// The model cannot go on: Error, the instance enters the error state.
    pub fn model(message: impl Into<String>) -> Self {
        Failure { status: Status::Error, message: message.into(), enters_error_state: true }
    }

    /// A request that was refused, the instance unchanged and usable: Discard.
    pub fn discard(message: impl Into<String>) -> Self {
        Failure { status: Status::Discard, message: message.into(), enters_error_state: false }
    }
}

pub type Outcome<T = ()> = Result<T, Failure>;

/// What the event update of Model Exchange reports (`fmi2EventInfo`, the outputs
/// of `fmi3UpdateDiscreteStates`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventUpdate {
    /// The continuous states changed (a projection of eq. 9 clamped them): the
    /// importer must read them again.
    pub values_of_continuous_states_changed: bool,
    pub next_event_time: Option<f64>,
}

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
    /// Reads the variables `vrs` of type `ty` into `out`.
    fn get(&mut self, ty: Type, vrs: &[u32], out: &mut dyn FnMut(usize, f64)) -> Outcome;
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
    /// Outputs were computed since initialization ended: the store holds real values.
    outputs_known: bool,
    derivatives_current: bool,
    terminated: bool,
    last_step: Status,
    /// Value references of the state derivatives, in state order.
    derivative_vrs: Vec<usize>,
    /// Value references of the outputs and the states that are no output.
    output_vrs: Vec<usize>,
}

/// Identifies the serialized format; bump [`FORMAT_VERSION`] when the header changes.
const MAGIC: &[u8; 8] = b"ftc-fmu\0";
const FORMAT_VERSION: u32 = 2;
/// Bytes of the instantiation token (`{8-4-4-4-12}`).
const TOKEN_LEN: usize = 38;
/// magic, token, then 7 words (format, model layout, interface, table length,
/// state, flags, last step status) and the start time.
const HEADER: usize = 8 + TOKEN_LEN + 4 * 7 + 8;

/// The most continuous states a model may have.
const MAX_STATES: usize = 32;

fn variable(table: &[Variable], vr: u32) -> Outcome<&Variable> {
    table.get(vr as usize).ok_or_else(|| Failure::usage(format!("unknown value reference {vr}")))
}

/// Refuses a Model Exchange function on a Co-Simulation instance and vice versa.
fn require(interface: Interface, needed: Interface, what: &str) -> Outcome {
    if interface == needed {
        Ok(())
    } else {
        Err(Failure::usage(format!("{what} needs a {needed:?} instance; this one was instantiated for {interface:?}")))
    }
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
            outputs_known: false,
            derivatives_current: false,
            terminated: false,
            last_step: Status::Ok,
            derivative_vrs: derivatives(M::VARIABLES).collect(),
            output_vrs: (0..M::VARIABLES.len())
                .filter(|&vr| M::VARIABLES[vr].is_calculated() && M::VARIABLES[vr].derivative_of.is_none())
                .collect(),
        }
    }

    fn invalidate(&mut self) {
        self.outputs_current = false;
        self.derivatives_current = false;
    }

    /// Brings the outputs and the states in the value store up to date with the
    /// inputs and the model state (before initialization ends, with a model built
    /// provisionally from the current values). An output that is not a finite
    /// number is a divergence, never a value.
    fn refresh(&mut self) -> Result<(), String> {
        let values = &mut self.values;
        let result = match &mut self.model {
            Some(model) => model.outputs(values),
            None => M::build(values, self.start_time)?.outputs(values),
        };
        result.map_err(|d| d.to_string())?;
        match self.output_vrs.iter().find(|&&vr| !values[vr].is_finite()) {
            Some(&vr) => Err(format!("{} = {} is not a finite number", M::VARIABLES[vr].name, values[vr])),
            None => Ok(()),
        }
    }

    fn update_outputs(&mut self) -> Outcome {
        if self.outputs_current || self.state == State::Error {
            return Ok(());
        }
        self.refresh().map_err(Failure::model)?;
        self.outputs_current = true;
        self.outputs_known = self.model.is_some();
        Ok(())
    }

    /// The state derivatives into the value store.
    fn update_derivatives(&mut self) -> Outcome {
        if self.derivatives_current || self.state == State::Error {
            return Ok(());
        }
        self.update_outputs()?;
        // Before initialization ends (the derivatives are initial unknowns): a provisional model.
        let mut provisional;
        let model = match self.model.as_mut() {
            Some(model) => model,
            None => {
                provisional = M::build(&self.values, self.start_time).map_err(Failure::model)?;
                &mut provisional
            }
        };
        let mut buffer = [0.0; MAX_STATES];
        let dx = &mut buffer[..self.derivative_vrs.len()];
        model.derivatives(&self.values, dx).map_err(|d| Failure::model(d.to_string()))?;
        if let Some(i) = dx.iter().position(|v| !v.is_finite()) {
            return Err(Failure::model(format!(
                "{} is not a finite number",
                M::VARIABLES[self.derivative_vrs[i]].name
            )));
        }
        for (&vr, &v) in self.derivative_vrs.iter().zip(dx.iter()) {
            self.values[vr] = v;
        }
        self.derivatives_current = true;
        Ok(())
    }

    fn model_mut(&mut self) -> Outcome<&mut M> {
        self.model.as_mut().ok_or_else(|| Failure::usage("the model exists after initialization only"))
    }

    fn check_settable(&self, var: &Variable, ty: Type) -> Outcome {
        if var.ty != ty {
            return Err(Failure::usage(format!("{} is a {:?} variable, not {ty:?}", var.name, var.ty)));
        }
        match var.causality {
            Causality::Output => Err(Failure::usage(format!("{} is an output and cannot be set", var.name))),
            Causality::Local => {
                Err(Failure::usage(format!("{} is calculated by the model and cannot be set", var.name)))
            }
            Causality::Independent => Err(Failure::usage(format!(
                "{} is the independent variable: set it with the time of a step or setTime",
                var.name
            ))),
            Causality::Parameter if !matches!(self.state, State::Instantiated | State::InitializationMode) => {
                Err(Failure::usage(format!(
                    "{} is a fixed parameter and cannot be set after initialization (reset first)",
                    var.name
                )))
            }
            _ => Ok(()),
        }
    }

    /// Discards a step that diverged: the outputs stay the values last read (at
    /// or before the start of the step; computed from the last good sub-step, and
    /// refused when not finite, if none were ever read); the instance can only be
    /// read, rolled back or ended.
    fn discard(&mut self, divergence: Divergence, t: f64, h: f64) -> Failure {
        self.state = State::StepFailed;
        self.terminated = true;
        self.last_step = Status::Discard;
        self.outputs_current = self.outputs_known;
        self.derivatives_current = false;
        Failure::discard(format!(
            "{divergence}; the step from {t} s over {h} s was discarded, the last successful time is {} s",
            self.last_successful_time()
        ))
    }

    fn encode(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.serialized_size());
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(instantiation_token::<M>().as_bytes());
        let flags = u32::from(self.model.is_some())
            | u32::from(self.terminated) << 1
            | u32::from(self.outputs_current) << 2
            | u32::from(self.derivatives_current) << 3
            | u32::from(self.outputs_known) << 4;
        let words = [
            FORMAT_VERSION,
            M::LAYOUT_VERSION,
            self.interface as u32,
            self.values.len() as u32,
            self.state as u32,
            flags,
            self.last_step as u32,
        ];
        for word in words {
            out.extend_from_slice(&word.to_le_bytes());
        }
        out.extend_from_slice(&self.start_time.to_le_bytes());
        let model_state = self.model.as_ref().map_or_else(|| vec![0.0; M::STATE_LEN], M::save);
        for v in self.values.iter().chain(&model_state) {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out
    }

    fn decode(&self, bytes: &[u8]) -> Result<Self, String> {
        let size = HEADER + 8 * (M::VARIABLES.len() + M::STATE_LEN);
        if bytes.len() < 8 + TOKEN_LEN || &bytes[..8] != MAGIC {
            return Err("not a serialized ftc-fmu state".into());
        }
        let token = instantiation_token::<M>();
        if &bytes[8..8 + TOKEN_LEN] != token.as_bytes() {
            let given = String::from_utf8_lossy(&bytes[8..8 + TOKEN_LEN]);
            return Err(format!(
                "the serialized state belongs to instantiation token {given}, not {} {token}",
                M::IDENTIFIER
            ));
        }
        if bytes.len() != size {
            return Err(format!("a serialized {} state has {size} bytes, got {}", M::IDENTIFIER, bytes.len()));
        }
        let word = |i: usize| {
            u32::from_le_bytes(bytes[8 + TOKEN_LEN + 4 * i..12 + TOKEN_LEN + 4 * i].try_into().expect("4 bytes"))
        };
        let real = |offset: usize| f64::from_le_bytes(bytes[offset..offset + 8].try_into().expect("8 bytes"));
        if word(0) != FORMAT_VERSION {
            return Err(format!("serialized state format {} is not the supported {FORMAT_VERSION}", word(0)));
        }
        if word(1) != M::LAYOUT_VERSION {
            return Err(format!(
                "serialized {} state layout {} is not the supported {}",
                M::IDENTIFIER,
                word(1),
                M::LAYOUT_VERSION
            ));
        }
        if word(2) != self.interface as u32 {
            return Err(format!("the serialized state was taken from another interface than {:?}", self.interface));
        }
        if word(3) as usize != M::VARIABLES.len() {
            return Err(format!(
                "serialized state has {} variables, {} has {}",
                word(3),
                M::IDENTIFIER,
                M::VARIABLES.len()
            ));
        }
        let state = State::from_code(word(4)).ok_or("serialized state has an unknown instance state")?;
        let flags = word(5);
        let last_step =
            [Status::Ok, Status::Discard].into_iter().find(|s| *s as u32 == word(6)).ok_or("unknown step status")?;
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
            interface: self.interface,
            values: values.to_vec(),
            model,
            state,
            start_time,
            outputs_current: flags & 4 != 0,
            outputs_known: flags & 16 != 0,
            derivatives_current: flags & 8 != 0,
            terminated: flags & 2 != 0,
            last_step,
            derivative_vrs: self.derivative_vrs.clone(),
            output_vrs: self.output_vrs.clone(),
        })
    }

    fn saved<'a>(&self, snapshot: &'a dyn Any) -> Outcome<&'a Instance<M>> {
        snapshot.downcast_ref::<Instance<M>>().filter(|saved| saved.interface == self.interface).ok_or_else(|| {
            Failure::usage(format!(
                "the FMU state was not taken from a {} {:?} instance",
                M::IDENTIFIER,
                self.interface
            ))
        })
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

    fn setup_experiment(&mut self, start_time: f64) -> Outcome {
        if !start_time.is_finite() {
            return Err(Failure::usage(format!("startTime = {start_time} is not a finite number")));
        }
        self.start_time = start_time;
        self.invalidate();
        Ok(())
    }

    fn enter_initialization_mode(&mut self) -> Outcome {
        self.state = State::InitializationMode;
        Ok(())
    }

    fn exit_initialization_mode(&mut self) -> Outcome {
        self.model = Some(M::build(&self.values, self.start_time).map_err(Failure::model)?);
        self.invalidate();
        self.state = match self.interface {
            Interface::CoSimulation => State::StepMode,
            Interface::ModelExchange => State::EventMode,
        };
        Ok(())
    }

    fn terminate(&mut self) -> Outcome {
        self.state = State::Terminated;
        Ok(())
    }

    fn reset(&mut self) {
        *self = Instance::new(self.interface);
    }

    fn get(&mut self, ty: Type, vrs: &[u32], out: &mut dyn FnMut(usize, f64)) -> Outcome {
        let (mut calculated, mut derivative) = (false, false);
        for &vr in vrs {
            let var = variable(M::VARIABLES, vr)?;
            if var.ty != ty {
                return Err(Failure::usage(format!("{} is a {:?} variable, not {ty:?}", var.name, var.ty)));
            }
            calculated |= var.is_calculated();
            derivative |= var.derivative_of.is_some();
        }
        if derivative {
            self.update_derivatives()?;
        } else if calculated {
            self.update_outputs()?;
        }
        for (i, &vr) in vrs.iter().enumerate() {
            let independent = M::VARIABLES[vr as usize].causality == Causality::Independent;
            out(i, if independent { self.last_successful_time() } else { self.values[vr as usize] });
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
        if !vrs.is_empty() {
            self.invalidate();
        }
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Outcome {
        require(self.interface, Interface::CoSimulation, "a step")?;
        if !(h > 0.0 && h.is_finite()) {
            return Err(Failure::usage(format!("communicationStepSize = {h} must be a finite number > 0")));
        }
        let model = self.model.as_mut().expect("a model exists in Step Mode");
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
        match model.do_step(&self.values, h) {
            Ok(()) => {
                self.invalidate();
                self.last_step = Status::Ok;
                Ok(())
            }
            Err(divergence) => Err(self.discard(divergence, t, h)),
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

    fn number_of_states(&self) -> usize {
        self.derivative_vrs.len()
    }

    fn enter_event_mode(&mut self) -> Outcome {
        require(self.interface, Interface::ModelExchange, "event mode")?;
        self.state = State::EventMode;
        Ok(())
    }

    /// Clamps the states to their projection bounds (the step event of eq. 9) and
    /// tells the next time event.
    fn update_discrete_states(&mut self) -> Outcome<EventUpdate> {
        require(self.interface, Interface::ModelExchange, "an event update")?;
        let model = self.model_mut()?;
        let changed = model.out_of_bounds();
        if changed {
            model.project();
        }
        if model.update_discrete() {
            self.outputs_current = false;
        }
        let model = self.model_mut()?;
        // A breakpoint within round-off of the current time is this event, not the next.
        let now = model.time();
        let mut next = model.next_time_event();
        if let Some(t) = next.filter(|t| *t <= now + 1e-9 * (1.0 + now.abs())) {
            let mut probe = model.clone();
            probe.set_time(t);
            next = probe.next_time_event();
        }
        if changed {
            self.invalidate();
        }
        Ok(EventUpdate { values_of_continuous_states_changed: changed, next_event_time: next })
    }

    fn enter_continuous_time_mode(&mut self) -> Outcome {
        require(self.interface, Interface::ModelExchange, "continuous-time mode")?;
        self.state = State::ContinuousTimeMode;
        Ok(())
    }

    fn completed_integrator_step(&mut self) -> Outcome<bool> {
        let model = self.model_mut()?;
        let due = model.discrete_change_due();
        Ok(model.out_of_bounds() || due)
    }

    fn set_time(&mut self, t: f64) -> Outcome {
        if !t.is_finite() {
            return Err(Failure::usage(format!("time = {t} is not a finite number")));
        }
        self.model_mut()?.set_time(t);
        self.invalidate();
        Ok(())
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> Outcome {
        if x.len() != self.number_of_states() {
            return Err(Failure::usage(format!(
                "{} has {} continuous states, got {}",
                M::IDENTIFIER,
                self.number_of_states(),
                x.len()
            )));
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(Failure::usage(format!("continuous state {i} = {} is not a finite number", x[i])));
        }
        self.model_mut()?.set_continuous_states(x);
        self.invalidate();
        Ok(())
    }

    fn continuous_states(&mut self, x: &mut [f64]) -> Outcome {
        if x.len() != self.number_of_states() {
            return Err(Failure::usage(format!(
                "{} has {} continuous states, got an array of {}",
                M::IDENTIFIER,
                self.number_of_states(),
                x.len()
            )));
        }
        match &self.model {
            Some(model) => model.continuous_states(x),
            None => M::build(&self.values, self.start_time).map_err(Failure::model)?.continuous_states(x),
        }
        Ok(())
    }

    fn derivatives(&mut self, dx: &mut [f64]) -> Outcome {
        if dx.len() != self.number_of_states() {
            return Err(Failure::usage(format!(
                "{} has {} continuous states, got an array of {}",
                M::IDENTIFIER,
                self.number_of_states(),
                dx.len()
            )));
        }
        self.update_derivatives()?;
        for (out, &vr) in dx.iter_mut().zip(&self.derivative_vrs) {
            *out = self.values[vr];
        }
        Ok(())
    }

    fn nominals(&self, nominals: &mut [f64]) -> Outcome {
        if nominals.len() != self.number_of_states() {
            return Err(Failure::usage(format!(
                "{} has {} continuous states, got an array of {}",
                M::IDENTIFIER,
                self.number_of_states(),
                nominals.len()
            )));
        }
        nominals.fill(1.0);
        Ok(())
    }

    fn snapshot(&self) -> Box<dyn Any> {
        Box::new(self.clone())
    }

    fn restore(&mut self, snapshot: &dyn Any) -> Outcome {
        *self = self.saved(snapshot)?.clone();
        Ok(())
    }

    fn serialized_size(&self) -> usize {
        HEADER + 8 * (self.values.len() + M::STATE_LEN)
    }

    fn serialize(&self, snapshot: &dyn Any) -> Outcome<Vec<u8>> {
        self.saved(snapshot).map(Instance::encode)
    }

    fn deserialize(&self, bytes: &[u8]) -> Outcome<Box<dyn Any>> {
        self.decode(bytes).map(|i| Box::new(i) as Box<dyn Any>).map_err(Failure::usage)
    }
}
