//! The FMI state machine: the statuses, interfaces and modes both FMI versions
//! share, the failures of a call, and the transitions of the life cycle
//! (setup, initialization, termination, reset).

use super::Instance;
use crate::model::Model;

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

    pub(super) fn from_code(code: u32) -> Option<State> {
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

/// Refuses a Model Exchange function on a Co-Simulation instance and vice versa.
pub(super) fn require(interface: Interface, needed: Interface, what: &str) -> Outcome {
    if interface == needed {
        Ok(())
    } else {
        Err(Failure::usage(format!("{what} needs a {needed:?} instance; this one was instantiated for {interface:?}")))
    }
}

impl<M: Model> Instance<M> {
    pub(super) fn setup_experiment(&mut self, start_time: f64) -> Outcome {
        if !start_time.is_finite() {
            return Err(Failure::usage(format!("startTime = {start_time} is not a finite number")));
        }
        self.start_time = start_time;
        self.invalidate();
        Ok(())
    }

    pub(super) fn enter_initialization_mode(&mut self) -> Outcome {
        self.state = State::InitializationMode;
        Ok(())
    }

    pub(super) fn exit_initialization_mode(&mut self) -> Outcome {
        self.model = Some(M::build(&self.values, self.start_time).map_err(Failure::model)?);
        self.invalidate();
        self.state = match self.interface {
            Interface::CoSimulation => State::StepMode,
            Interface::ModelExchange => State::EventMode,
        };
        Ok(())
    }

    pub(super) fn terminate(&mut self) -> Outcome {
        self.state = State::Terminated;
        Ok(())
    }

    pub(super) fn reset(&mut self) {
        *self = Instance::new(self.interface);
    }
}
