//! The paper's closed loop written out over `Controller<P>` for any plant, and the UAV as
//! equations made a plant the controller takes (the governor off): `#[path]`-included by
//! `tests/equations.rs` and `benches/equations.rs`.

use std::ops::{Add, Mul};

use ftc::controller::{Controller, ControllerState};
use ftc::equations::EquationPlant;
use ftc::governor::{Deliverable, Envelope};
use ftc::plant::NonAffinePlant;
use ftc::plant_document::PlantDocument;
use ftc::{rk4, Scenario};
use nalgebra::{Matrix3, Vector3};

/// `plants/uav.json`.
pub const UAV: &str = include_str!("../../plants/uav.json");

/// The UAV written as equations.
pub fn uav_equations() -> EquationPlant<3> {
    let document = PlantDocument::from_value(serde_json::from_str(UAV).unwrap(), "/plant").unwrap();
    EquationPlant::new(document.compile("/plant").unwrap()).expect("three states")
}

/// The equations plant for the reconfigurable controller (the governor is off: a plant
/// from equations says nothing of what it can deliver).
#[derive(Clone)]
pub struct Flown(pub EquationPlant<3>);

impl NonAffinePlant for Flown {
    fn rhs<D: num_dual::DualNum<Primitive = f64> + Copy>(
        &self,
        x: &Vector3<D>,
        u: &Vector3<D>,
        s: &Vector3<D>,
    ) -> Vector3<D> {
        self.0.rhs(x, u, s)
    }
    fn singular_state(&self, x: &Vector3<f64>) -> Option<&'static str> {
        self.0.singular_state(x)
    }
    fn limit(&self, u: &Vector3<f64>) -> Vector3<f64> {
        self.0.limit(u)
    }
    fn f(&self, x: &Vector3<f64>, u: &Vector3<f64>, s: &Vector3<f64>) -> Vector3<f64> {
        self.0.f(x, u, s)
    }
    fn f_and_jacobian_u(&self, x: &Vector3<f64>, u: &Vector3<f64>, s: &Vector3<f64>) -> (Vector3<f64>, Matrix3<f64>) {
        self.0.f_and_jacobian_u(x, u, s)
    }
    fn f_and_jacobian_sigma(
        &self,
        x: &Vector3<f64>,
        u: &Vector3<f64>,
        s: &Vector3<f64>,
    ) -> (Vector3<f64>, Matrix3<f64>) {
        self.0.f_and_jacobian_sigma(x, u, s)
    }
    fn f_and_applied_jacobian_times(
        &self,
        x: &Vector3<f64>,
        u: &Vector3<f64>,
        s: &Vector3<f64>,
        w: &Vector3<f64>,
    ) -> (Vector3<f64>, Matrix3<f64>) {
        self.0.f_and_applied_jacobian_times(x, u, s, w)
    }
}

impl Deliverable for Flown {
    fn envelope(&self, _: &Vector3<f64>, _: &Vector3<f64>) -> Envelope {
        unreachable!("the governor is off")
    }
    fn gamma_dot(&self, _: &Vector3<f64>, _: &Vector3<f64>, _: f64) -> [f64; 2] {
        unreachable!("the governor is off")
    }
    fn gamma_sustained(&self, _: f64, _: &Vector3<f64>) -> f64 {
        unreachable!("the governor is off")
    }
}

/// Plant and controller states of the continuous loop.
#[derive(Clone, Copy)]
pub struct Loop {
    pub x: Vector3<f64>,
    pub c: ControllerState,
}

impl Add for Loop {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self { x: self.x + o.x, c: self.c + o.c }
    }
}

impl Mul<f64> for Loop {
    type Output = Self;
    fn mul(self, k: f64) -> Self {
        Self { x: self.x * k, c: self.c * k }
    }
}

/// The paper's closed loop (continuous semantics, RK4 at the scenario's step, the law at
/// every stage) with the plant `plant` for both the controller's model and the plant:
/// the states at every step.
pub fn fly<P: NonAffinePlant + Deliverable>(plant: P, trim: Vector3<f64>, s: &Scenario) -> Vec<Loop> {
    let ctrl = Controller::new(plant, s.controller, &s.gains);
    let x0 = Vector3::from(s.initial);
    let mut y = Loop { x: x0, c: ctrl.initial_state(&x0, &trim, &s.gains) };
    let at =
        |signals: [&ftc::signal::Signal; 3], t: f64| Vector3::new(signals[0].at(t), signals[1].at(t), signals[2].at(t));
    let [rv, rg, rc] = s.reference.to_array();
    let [ft, fn_, fm] = s.faults.to_array();
    let [dv, dg, dc] = s.disturbance.to_array();
    let rhs = |t: f64, y: &Loop| -> Result<Loop, &'static str> {
        let (u, c) = ctrl.control_and_rates(&y.x, &y.c, &at([&rv, &rg, &rc], t))?;
        let x = ctrl.plant().f(&y.x, &u, &at([&ft, &fn_, &fm], t)) + at([&dv, &dg, &dc], t);
        Ok(Loop { x, c })
    };
    let (steps, _) = s.grid();
    let mut out = vec![y];
    for k in 0..steps {
        let t = k as f64 * s.step;
        let mut next = rk4::step(rhs, t, &y, s.step).unwrap();
        ctrl.project(&mut next.c);
        y = next;
        out.push(y);
    }
    out
}
