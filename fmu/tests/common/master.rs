//! A Model Exchange master over the C API, for the tests and the benchmark: both
//! units as ME, one fixed-step classic RK4 over the joint state (plant first,
//! then controller), the exchange `x -> controller -> u -> plant` at every stage,
//! time events (the fault jumps and reference corners) and step events (the
//! projection of eq. 9) handled in event mode, as an FMI 2.0 or an FMI 3.0 importer.

#![allow(dead_code)]

use std::ffi::{c_char, c_void, CString};
use std::ptr;

use ftc_fmu::fmi2::export as e2;
use ftc_fmu::fmi2::{CallbackFunctions, Component, EventInfo, Status, MODEL_EXCHANGE};
use ftc_fmu::fmi3::export as e3;
use ftc_fmu::model::instantiation_token;
use ftc_fmu::variables::value_reference;
use ftc_fmu::{FtcController, Model, Plant};

/// What the master needs from one Model Exchange instance, whatever the FMI version.
pub trait MeApi {
    fn instantiate<M: Model>(name: &str) -> Self;
    fn initialize(&mut self);
    fn set_time(&mut self, t: f64);
    fn set_states(&mut self, x: &[f64]);
    fn states(&mut self, x: &mut [f64]);
    fn derivatives(&mut self, dx: &mut [f64]);
    fn get(&mut self, vrs: &[u32], out: &mut [f64]);
    fn set(&mut self, vrs: &[u32], values: &[f64]);
    /// `completedIntegratorStep`: whether a step event is due.
    fn completed_step(&mut self) -> bool;
    /// Enters event mode, updates, returns (states changed, next event) and re-enters continuous time.
    fn event(&mut self) -> (bool, Option<f64>);
    /// The first event update after initialization, then continuous time.
    fn first_event(&mut self) -> Option<f64>;
    /// `GetDirectionalDerivative`: `sensitivity = J seed`; the call's status (0 = OK).
    fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> i32;
    fn free(&mut self);
}

fn check2(status: Status, what: &str) {
    assert_eq!(status, Status::Ok, "{what}");
}

pub struct Fmi2 {
    c: Component,
    _callbacks: Box<CallbackFunctions>,
}

impl Fmi2 {
    fn update(&mut self) -> (bool, Option<f64>) {
        let mut info = EventInfo::default();
        check2(unsafe { e2::fmi2NewDiscreteStates(self.c, &mut info) }, "fmi2NewDiscreteStates");
        assert_eq!(info.new_discrete_states_needed, 0);
        check2(unsafe { e2::fmi2EnterContinuousTimeMode(self.c) }, "fmi2EnterContinuousTimeMode");
        (
            info.values_of_continuous_states_changed != 0,
            (info.next_event_time_defined != 0).then_some(info.next_event_time),
        )
    }
}

impl MeApi for Fmi2 {
    fn instantiate<M: Model>(name: &str) -> Self {
        let callbacks = Box::new(CallbackFunctions {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: ptr::null_mut(),
        });
        let (name, token) = (CString::new(name).unwrap(), CString::new(instantiation_token::<M>()).unwrap());
        let c = unsafe {
            e2::fmi2Instantiate(name.as_ptr(), MODEL_EXCHANGE, token.as_ptr(), ptr::null(), &*callbacks, 0, 0)
        };
        assert!(!c.is_null());
        Fmi2 { c, _callbacks: callbacks }
    }

    fn initialize(&mut self) {
        unsafe {
            check2(e2::fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0), "setup");
            check2(e2::fmi2EnterInitializationMode(self.c), "enter init");
            check2(e2::fmi2ExitInitializationMode(self.c), "exit init");
        }
    }

    fn set_time(&mut self, t: f64) {
        check2(unsafe { e2::fmi2SetTime(self.c, t) }, "fmi2SetTime");
    }

    fn set_states(&mut self, x: &[f64]) {
        check2(unsafe { e2::fmi2SetContinuousStates(self.c, x.as_ptr(), x.len()) }, "fmi2SetContinuousStates");
    }

    fn states(&mut self, x: &mut [f64]) {
        check2(unsafe { e2::fmi2GetContinuousStates(self.c, x.as_mut_ptr(), x.len()) }, "fmi2GetContinuousStates");
    }

    fn derivatives(&mut self, dx: &mut [f64]) {
        check2(unsafe { e2::fmi2GetDerivatives(self.c, dx.as_mut_ptr(), dx.len()) }, "fmi2GetDerivatives");
    }

    fn get(&mut self, vrs: &[u32], out: &mut [f64]) {
        check2(unsafe { e2::fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }, "fmi2GetReal");
    }

    fn set(&mut self, vrs: &[u32], values: &[f64]) {
        check2(unsafe { e2::fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }, "fmi2SetReal");
    }

    fn completed_step(&mut self) -> bool {
        let (mut enter, mut terminate) = (0, 0);
        check2(
            unsafe { e2::fmi2CompletedIntegratorStep(self.c, 1, &mut enter, &mut terminate) },
            "fmi2CompletedIntegratorStep",
        );
        assert_eq!(terminate, 0);
        enter != 0
    }

    fn event(&mut self) -> (bool, Option<f64>) {
        check2(unsafe { e2::fmi2EnterEventMode(self.c) }, "fmi2EnterEventMode");
        self.update()
    }

    fn first_event(&mut self) -> Option<f64> {
        self.update().1
    }

    fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> i32 {
        assert_eq!((knowns.len(), unknowns.len()), (seed.len(), sensitivity.len()), "FMI 2.0 has no separate lengths");
        let status = unsafe {
            e2::fmi2GetDirectionalDerivative(
                self.c,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                sensitivity.as_mut_ptr(),
            )
        };
        status as i32
    }

    fn free(&mut self) {
        unsafe { e2::fmi2FreeInstance(self.c) };
        self.c = ptr::null_mut();
    }
}

pub struct Fmi3 {
    c: *mut c_void,
}

impl Fmi3 {
    /// The instance, for calls the trait does not cover.
    pub fn raw(&self) -> *mut c_void {
        self.c
    }
}

fn check3(status: i32, what: &str) {
    assert_eq!(status, 0, "{what}");
}

/// An FMI 3.0 logger that prints (the tests expect no message).
unsafe extern "C" fn print3(_env: *mut c_void, status: i32, category: *const c_char, message: *const c_char) {
    let text = |p: *const c_char| unsafe { std::ffi::CStr::from_ptr(p) }.to_string_lossy().into_owned();
    eprintln!("[{status}] {}: {}", text(category), text(message));
}

impl Fmi3 {
    fn update(&mut self) -> (bool, Option<f64>) {
        let (mut needed, mut terminate, mut nominals, mut changed, mut defined, mut next) =
            (false, false, false, false, false, 0.0);
        check3(
            unsafe {
                e3::fmi3UpdateDiscreteStates(
                    self.c,
                    &mut needed,
                    &mut terminate,
                    &mut nominals,
                    &mut changed,
                    &mut defined,
                    &mut next,
                )
            },
            "fmi3UpdateDiscreteStates",
        );
        assert!(!needed && !terminate);
        check3(unsafe { e3::fmi3EnterContinuousTimeMode(self.c) }, "fmi3EnterContinuousTimeMode");
        (changed, defined.then_some(next))
    }
}

impl MeApi for Fmi3 {
    fn instantiate<M: Model>(name: &str) -> Self {
        let (name, token) = (CString::new(name).unwrap(), CString::new(instantiation_token::<M>()).unwrap());
        let c = unsafe {
            e3::fmi3InstantiateModelExchange(
                name.as_ptr(),
                token.as_ptr(),
                ptr::null(),
                false,
                false,
                ptr::null_mut(),
                Some(print3),
            )
        };
        assert!(!c.is_null());
        Fmi3 { c }
    }

    fn initialize(&mut self) {
        unsafe {
            check3(e3::fmi3EnterInitializationMode(self.c, false, 0.0, 0.0, false, 0.0), "enter init");
            check3(e3::fmi3ExitInitializationMode(self.c), "exit init");
        }
    }

    fn set_time(&mut self, t: f64) {
        check3(unsafe { e3::fmi3SetTime(self.c, t) }, "fmi3SetTime");
    }

    fn set_states(&mut self, x: &[f64]) {
        check3(unsafe { e3::fmi3SetContinuousStates(self.c, x.as_ptr(), x.len()) }, "fmi3SetContinuousStates");
    }

    fn states(&mut self, x: &mut [f64]) {
        check3(unsafe { e3::fmi3GetContinuousStates(self.c, x.as_mut_ptr(), x.len()) }, "fmi3GetContinuousStates");
    }

    fn derivatives(&mut self, dx: &mut [f64]) {
        check3(
            unsafe { e3::fmi3GetContinuousStateDerivatives(self.c, dx.as_mut_ptr(), dx.len()) },
            "fmi3GetContinuousStateDerivatives",
        );
    }

    fn get(&mut self, vrs: &[u32], out: &mut [f64]) {
        check3(
            unsafe { e3::fmi3GetFloat64(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) },
            "fmi3GetFloat64",
        );
    }

    fn set(&mut self, vrs: &[u32], values: &[f64]) {
        check3(
            unsafe { e3::fmi3SetFloat64(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len()) },
            "fmi3SetFloat64",
        );
    }

    fn completed_step(&mut self) -> bool {
        let (mut enter, mut terminate) = (false, false);
        check3(
            unsafe { e3::fmi3CompletedIntegratorStep(self.c, true, &mut enter, &mut terminate) },
            "fmi3CompletedIntegratorStep",
        );
        assert!(!terminate);
        enter
    }

    fn event(&mut self) -> (bool, Option<f64>) {
        check3(unsafe { e3::fmi3EnterEventMode(self.c) }, "fmi3EnterEventMode");
        self.update()
    }

    fn first_event(&mut self) -> Option<f64> {
        self.update().1
    }

    fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> i32 {
        let status = unsafe {
            e3::fmi3GetDirectionalDerivative(
                self.c,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                seed.len(),
                sensitivity.as_mut_ptr(),
                sensitivity.len(),
            )
        };
        status as i32
    }

    fn free(&mut self) {
        unsafe { e3::fmi3FreeInstance(self.c) };
        self.c = ptr::null_mut();
    }
}

/// Plant states (3) then controller states (14).
pub const NP: usize = 3;
pub const NC: usize = 14;
pub const N: usize = NP + NC;
type Y = [f64; N];

/// The recorded samples at every grid point, before the step from it.
#[derive(Debug, Default)]
pub struct Recording {
    pub time: Vec<f64>,
    /// V, gamma, chi.
    pub x: Vec<[f64; 3]>,
    /// T, n, mu.
    pub u: Vec<[f64; 3]>,
    /// sigma_hat_T, sigma_hat_n, sigma_hat_mu, m, V_m, gamma_m, chi_m.
    pub estimates: Vec<[f64; 7]>,
    pub events: Vec<f64>,
    /// Calls of the derivative functions (both units count one).
    pub evaluations: usize,
}

/// The two units and their value references.
pub struct Loop<A: MeApi> {
    pub plant: A,
    pub controller: A,
    plant_x: [u32; 3],
    plant_u: [u32; 3],
    ctrl_x: [u32; 3],
    ctrl_u: [u32; 3],
    ctrl_estimates: [u32; 7],
    pub evaluations: usize,
}

fn vrs<M: Model, const K: usize>(names: [&str; K]) -> [u32; K] {
    names.map(|n| value_reference(M::VARIABLES, n).unwrap())
}

impl<A: MeApi> Loop<A> {
    pub fn new() -> Self {
        let mut plant = A::instantiate::<Plant>("plant");
        let mut controller = A::instantiate::<FtcController>("controller");
        plant.initialize();
        controller.initialize();
        Loop {
            plant,
            controller,
            plant_x: vrs::<Plant, 3>(["V", "gamma", "chi"]),
            plant_u: vrs::<Plant, 3>(["T", "n", "mu"]),
            ctrl_x: vrs::<FtcController, 3>(["V", "gamma", "chi"]),
            ctrl_u: vrs::<FtcController, 3>(["T", "n", "mu"]),
            ctrl_estimates: vrs::<FtcController, 7>([
                "sigma_hat_T",
                "sigma_hat_n",
                "sigma_hat_mu",
                "m",
                "V_m",
                "gamma_m",
                "chi_m",
            ]),
            evaluations: 0,
        }
    }

    fn states(&mut self) -> Y {
        let mut y = [0.0; N];
        self.plant.states(&mut y[..NP]);
        self.controller.states(&mut y[NP..]);
        y
    }

    /// Sets time and states, exchanges x and u, and returns the derivatives and u.
    pub fn rhs(&mut self, t: f64, y: &Y) -> (Y, [f64; 3], [f64; 3]) {
        self.plant.set_time(t);
        self.controller.set_time(t);
        self.plant.set_states(&y[..NP]);
        self.controller.set_states(&y[NP..]);
        let (mut x, mut u) = ([0.0; 3], [0.0; 3]);
        self.plant.get(&self.plant_x, &mut x);
        self.controller.set(&self.ctrl_x, &x);
        self.controller.get(&self.ctrl_u, &mut u);
        self.plant.set(&self.plant_u, &u);
        let mut dy = [0.0; N];
        self.plant.derivatives(&mut dy[..NP]);
        self.controller.derivatives(&mut dy[NP..]);
        self.evaluations += 1;
        (dy, x, u)
    }

    pub fn free(&mut self) {
        self.plant.free();
        self.controller.free();
    }
}

fn axpy(y: &Y, k: &Y, a: f64) -> Y {
    std::array::from_fn(|i| y[i] + k[i] * a)
}

/// Runs the paper's scenario over `duration` with RK4 steps of `h`, the grid of
/// `ftc simulate --mode continuous` (the last step ends exactly at `duration`).
pub fn run<A: MeApi>(h: f64, duration: f64, record: bool) -> Recording {
    run_observed::<A>(h, duration, record, |_, _| {})
}

/// [`run`], with `observe` called at every grid point once both units hold its time,
/// states and exchanged inputs (before the step from it).
pub fn run_observed<A: MeApi>(
    h: f64,
    duration: f64,
    record: bool,
    mut observe: impl FnMut(&mut Loop<A>, f64),
) -> Recording {
    let mut lp = Loop::<A>::new();
    let mut rec = Recording::default();
    let mut next_events = [lp.plant.first_event(), lp.controller.first_event()];
    let mut y = lp.states();
    let steps = ((duration / h) - 1e-9).ceil() as usize;
    for k in 0..=steps {
        let t = if k == steps { duration } else { k as f64 * h };
        let (k1, x, u) = lp.rhs(t, &y);
        observe(&mut lp, t);
        if record {
            let mut est = [0.0; 7];
            lp.controller.get(&lp.ctrl_estimates, &mut est);
            rec.time.push(t);
            rec.x.push(x);
            rec.u.push(u);
            rec.estimates.push(est);
        }
        if k == steps {
            break;
        }
        let t_next = if k + 1 == steps { duration } else { (k + 1) as f64 * h };
        let h = t_next - t;
        // The classic RK4 step, in the arithmetic order of ftc::rk4.
        let k2 = lp.rhs(t + 0.5 * h, &axpy(&y, &k1, 0.5 * h)).0;
        let k3 = lp.rhs(t + 0.5 * h, &axpy(&y, &k2, 0.5 * h)).0;
        let k4 = lp.rhs(t + h, &axpy(&y, &k3, h)).0;
        let slope: Y = std::array::from_fn(|i| k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]);
        y = axpy(&y, &slope, h / 6.0);
        lp.plant.set_time(t_next);
        lp.controller.set_time(t_next);
        lp.plant.set_states(&y[..NP]);
        lp.controller.set_states(&y[NP..]);
        let step_events = [lp.plant.completed_step(), lp.controller.completed_step()];
        // A time event within round-off of the grid point is handled there.
        let due = |e: &Option<f64>| e.is_some_and(|te| te <= t_next + 1e-9 * h);
        let mut changed = false;
        for (i, unit) in [&mut lp.plant, &mut lp.controller].into_iter().enumerate() {
            if step_events[i] || due(&next_events[i]) {
                if due(&next_events[i]) {
                    rec.events.push(t_next);
                }
                let (c, next) = unit.event();
                changed |= c;
                next_events[i] = next;
            }
        }
        if changed {
            y = lp.states();
        }
    }
    rec.evaluations = lp.evaluations;
    lp.free();
    rec
}
