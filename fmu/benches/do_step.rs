//! Cost of the FMUs through their C API against the in-process sampled engine.
//!
//! `cargo bench -p ftc-fmu-runtime` (figures in docs/fmus.md):
//! - one controller `fmi2DoStep` and one `fmi3DoStep` of 1 ms inside the paper's
//!   closed loop (the two C APIs on the same instance core);
//! - one Gauss-Seidel communication step (exchange and both `fmi2DoStep`) of 1 ms;
//! - the core engine's sampled mode over the same 60 s.

use std::hint::black_box;
use std::ptr;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};
use ftc::{simulate, Scenario};
use ftc_fmu::fmi2::export::*;
use ftc_fmu::fmi2::{CallbackFunctions, Component, FmuState, Status, CO_SIMULATION};
use ftc_fmu::fmi3::export as fmi3;
use ftc_fmu::model::instantiation_token as guid;
use ftc_fmu::{controller, plant, FtcController, Model, Plant};

const H: f64 = 0.001;
/// Steps before the loop is rolled back to t = 0 (stay within the paper's 60 s).
const HORIZON: usize = 50_000;

/// The paper's wire-up through the C API, with a snapshot at t = 0 to roll back to.
struct Loop {
    plant: Component,
    controller: Component,
    start: [FmuState; 2],
    k: usize,
}

fn instantiate<M: Model>(callbacks: &CallbackFunctions) -> Component {
    let guid = std::ffi::CString::new(guid::<M>()).unwrap();
    let c = unsafe { fmi2Instantiate(c"bench".as_ptr(), CO_SIMULATION, guid.as_ptr(), ptr::null(), callbacks, 0, 0) };
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
    }
    c
}

impl Loop {
    fn new(callbacks: &CallbackFunctions) -> Self {
        let (plant, controller) = (instantiate::<Plant>(callbacks), instantiate::<FtcController>(callbacks));
        let mut start = [ptr::null_mut(); 2];
        unsafe {
            assert_eq!(fmi2GetFMUstate(plant, &mut start[0]), Status::Ok);
            assert_eq!(fmi2GetFMUstate(controller, &mut start[1]), Status::Ok);
        }
        Loop { plant, controller, start, k: 0 }
    }

    /// x_k into the controller, u_k into the plant.
    fn exchange(&mut self) {
        let three = |vr: usize| [vr as u32, vr as u32 + 1, vr as u32 + 2];
        let (x_vr, u_vr, x_in, u_in) = (three(plant::V), three(controller::T), three(controller::V), three(plant::T));
        let (mut x, mut u) = ([0.0; 3], [0.0; 3]);
        unsafe {
            fmi2GetReal(self.plant, x_vr.as_ptr(), 3, x.as_mut_ptr());
            fmi2SetReal(self.controller, x_in.as_ptr(), 3, x.as_ptr());
            fmi2GetReal(self.controller, u_vr.as_ptr(), 3, u.as_mut_ptr());
            fmi2SetReal(self.plant, u_in.as_ptr(), 3, u.as_ptr());
        }
    }

    fn time(&mut self) -> f64 {
        if self.k == HORIZON {
            unsafe {
                assert_eq!(fmi2SetFMUstate(self.plant, self.start[0]), Status::Ok);
                assert_eq!(fmi2SetFMUstate(self.controller, self.start[1]), Status::Ok);
            }
            self.k = 0;
        }
        self.k += 1;
        (self.k - 1) as f64 * H
    }

    fn step(unit: Component, t: f64) {
        assert_eq!(unsafe { fmi2DoStep(unit, t, H, 1) }, Status::Ok);
    }
}

/// The same loop through the FMI 3.0 C API: instances, exchange, `fmi3DoStep`.
struct Loop3 {
    plant: *mut std::ffi::c_void,
    controller: *mut std::ffi::c_void,
    start: [*mut std::ffi::c_void; 2],
    k: usize,
}

fn instantiate3<M: Model>() -> *mut std::ffi::c_void {
    let token = std::ffi::CString::new(guid::<M>()).unwrap();
    let c = unsafe {
        fmi3::fmi3InstantiateCoSimulation(
            c"bench".as_ptr(),
            token.as_ptr(),
            ptr::null(),
            false,
            false,
            false,
            false,
            ptr::null(),
            0,
            ptr::null_mut(),
            None,
            ptr::null(),
        )
    };
    unsafe {
        assert_eq!(fmi3::fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0), 0);
        assert_eq!(fmi3::fmi3ExitInitializationMode(c), 0);
    }
    c
}

impl Loop3 {
    fn new() -> Self {
        let (plant, controller) = (instantiate3::<Plant>(), instantiate3::<FtcController>());
        let mut start = [ptr::null_mut(); 2];
        unsafe {
            assert_eq!(fmi3::fmi3GetFMUState(plant, &mut start[0]), 0);
            assert_eq!(fmi3::fmi3GetFMUState(controller, &mut start[1]), 0);
        }
        Loop3 { plant, controller, start, k: 0 }
    }

    fn exchange(&mut self) {
        let three = |vr: usize| [vr as u32, vr as u32 + 1, vr as u32 + 2];
        let (x_vr, u_vr, x_in, u_in) = (three(plant::V), three(controller::T), three(controller::V), three(plant::T));
        let (mut x, mut u) = ([0.0; 3], [0.0; 3]);
        unsafe {
            fmi3::fmi3GetFloat64(self.plant, x_vr.as_ptr(), 3, x.as_mut_ptr(), 3);
            fmi3::fmi3SetFloat64(self.controller, x_in.as_ptr(), 3, x.as_ptr(), 3);
            fmi3::fmi3GetFloat64(self.controller, u_vr.as_ptr(), 3, u.as_mut_ptr(), 3);
            fmi3::fmi3SetFloat64(self.plant, u_in.as_ptr(), 3, u.as_ptr(), 3);
        }
    }

    fn time(&mut self) -> f64 {
        if self.k == HORIZON {
            unsafe {
                assert_eq!(fmi3::fmi3SetFMUState(self.plant, self.start[0]), 0);
                assert_eq!(fmi3::fmi3SetFMUState(self.controller, self.start[1]), 0);
            }
            self.k = 0;
        }
        self.k += 1;
        (self.k - 1) as f64 * H
    }

    fn step(unit: *mut std::ffi::c_void, t: f64) {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
        assert_eq!(unsafe { fmi3::fmi3DoStep(unit, t, H, true, &mut event, &mut terminate, &mut early, &mut last) }, 0);
    }
}

fn bench(c: &mut Criterion) {
    let callbacks = CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: ptr::null_mut(),
    };
    let mut lp = Loop::new(&callbacks);
    c.bench_function("controller fmi2DoStep, 1 ms", |b| {
        b.iter_custom(|iters| {
            let mut spent = Duration::ZERO;
            for _ in 0..iters {
                let t = lp.time();
                lp.exchange();
                let started = Instant::now();
                Loop::step(black_box(lp.controller), t);
                spent += started.elapsed();
                Loop::step(lp.plant, t);
            }
            spent
        })
    });
    let mut lp3 = Loop3::new();
    c.bench_function("controller fmi3DoStep, 1 ms", |b| {
        b.iter_custom(|iters| {
            let mut spent = Duration::ZERO;
            for _ in 0..iters {
                let t = lp3.time();
                lp3.exchange();
                let started = Instant::now();
                Loop3::step(black_box(lp3.controller), t);
                spent += started.elapsed();
                Loop3::step(lp3.plant, t);
            }
            spent
        })
    });
    c.bench_function("Gauss-Seidel communication step via the C API, 1 ms", |b| {
        b.iter(|| {
            let t = lp.time();
            lp.exchange();
            Loop::step(lp.controller, t);
            Loop::step(lp.plant, t);
        })
    });
    let mut scenario = Scenario::preset("paper-sampled").unwrap();
    scenario.output_interval = 60.0;
    let mut group = c.benchmark_group("60 s of the paper at 1 ms");
    group.sample_size(10);
    group.bench_function("core sampled engine (in process)", |b| b.iter(|| black_box(simulate(&scenario))));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
