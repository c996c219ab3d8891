//! The exact Jacobians of the two co-simulation units (forward-mode dual numbers over the
//! units' own code) against central differences of the same code, at many points along
//! the paper's trajectory, for the paper's design, the robust one and the baseline.

use ftc::controller::{ControllerState, CONTROLLER_STATES};
use ftc::cosim::{ControllerUnit, PlantUnit, CONTROLLER_KNOWNS, CONTROLLER_UNKNOWNS, PLANT_KNOWNS};
use ftc::engine::{units, ClosedLoopSystem, CLOSED_LOOP_DIM};
use ftc::rk4;
use ftc::uav::Uav;
use ftc::Scenario;
use nalgebra::{DMatrix, DVector, SVector, Vector3};

#[path = "support/differences.rs"]
mod differences;
use differences::{assert_matches, central_differences};

fn plant_knowns(p: &PlantUnit) -> DVector<f64> {
    DVector::from_iterator(PLANT_KNOWNS, p.x.iter().chain(&p.u).chain(&p.sigma).chain(&p.w).chain(&p.bias).copied())
}

fn controller_knowns(c: &ControllerUnit) -> DVector<f64> {
    let s = c.state.to_vector();
    DVector::from_iterator(CONTROLLER_KNOWNS, s.iter().chain(&c.x).chain(&c.r).copied())
}

fn v3(v: &DVector<f64>, i: usize) -> Vector3<f64> {
    Vector3::new(v[i], v[i + 1], v[i + 2])
}

/// The plant unit's derivatives as a function of its knowns, at `t`.
fn plant_rates(p: &PlantUnit, t: f64, k: &DVector<f64>) -> DVector<f64> {
    let mut p = p.clone();
    (p.u, p.sigma, p.w, p.bias) = (v3(k, 3), v3(k, 6), v3(k, 9), v3(k, 12));
    DVector::from_column_slice(p.rates(t, &v3(k, 0)).unwrap().as_slice())
}

/// The controller unit's control, derivatives and governed commands as a function of its knowns.
fn controller_unknowns(c: &ControllerUnit, k: &DVector<f64>) -> DVector<f64> {
    let mut c = c.clone();
    c.state = ControllerState::from_vector(&SVector::from_column_slice(&k.as_slice()[..CONTROLLER_STATES]));
    (c.x, c.r, c.extrapolated) = (v3(k, CONTROLLER_STATES), v3(k, CONTROLLER_STATES + 3), None);
    let u = c.output().unwrap();
    let rates = c.controller().rates(&c.x, &u, &c.state, &c.reference(c.time)).to_vector();
    let governed = c.governed(c.time);
    DVector::from_iterator(CONTROLLER_UNKNOWNS, u.iter().chain(&rates).chain(&governed).copied())
}

/// Flies `scenario` in the sampled mode (the units under the Gauss-Seidel master, 1 ms)
/// and checks both units' Jacobians at every `every` seconds after the start.
fn check_along(scenario: &str, every: f64) -> usize {
    check_biased(scenario, every, Vector3::zeros())
}

/// [`check_along`] with the plant's actuator bias input held at `bias`.
fn check_biased(scenario: &str, every: f64, bias: Vector3<f64>) -> usize {
    let s = Scenario::from_json_str(scenario).unwrap();
    let (mut plant, mut ctrl) = units(uav(&s), &s);
    let h = 1e-3;
    let (mut checked, steps) = (0, (s.duration / h).round() as usize);
    let every = (every / h).round() as usize;
    for k in 0..steps {
        let t = k as f64 * h;
        ctrl.x = plant.x;
        let u = ctrl.output().unwrap();
        (plant.u, plant.bias) = (u, bias);
        if k > 0 && k.is_multiple_of(every) {
            let exact = plant.jacobian(t).unwrap();
            let exact = DMatrix::from_column_slice(3, PLANT_KNOWNS, exact.as_slice());
            let fd = central_differences(|k| plant_rates(&plant, t, k), &plant_knowns(&plant));
            assert_matches(&exact, &fd, 1e-6, &format!("plant at t = {t}"));
            let exact = ctrl.jacobian().unwrap();
            let exact = DMatrix::from_column_slice(CONTROLLER_UNKNOWNS, CONTROLLER_KNOWNS, exact.as_slice());
            let fd = central_differences(|k| controller_unknowns(&ctrl, k), &controller_knowns(&ctrl));
            assert_matches(&exact, &fd, 1e-6, &format!("controller at t = {t}"));
            checked += 1;
        }
        ctrl.do_step_applying(u, h).unwrap();
        plant.do_step(h).unwrap();
    }
    checked
}

#[test]
fn unit_jacobians_match_central_differences_along_the_paper() {
    assert_eq!(check_along("{}", 1.5), 39);
}

#[test]
fn unit_jacobians_of_the_robust_design_and_the_baseline() {
    assert!(check_along(r#"{"preset": "robust", "duration": 30}"#, 1.5) >= 19);
    assert!(check_along(r#"{"controller": "baseline", "duration": 30}"#, 1.5) >= 19);
}

#[test]
fn plant_jacobian_with_an_actuator_stuck_and_a_bias() {
    let s = r#"{"preset": "robust", "duration": 12, "actuator_faults": {"n": {"stuck_at": 4.5}}}"#;
    let bias = Vector3::new(2000.0, 0.0, 0.01);
    assert!(check_biased(s, 1.5, bias) >= 7);
    let s = Scenario::from_json_str(s).unwrap();
    let (mut plant, _) = units(uav(&s), &s);
    plant.bias = bias;
    for _ in 0..5000 {
        plant.do_step(1e-3).unwrap();
    }
    let jac = plant.jacobian(plant.time).unwrap();
    // n is locked in place: its command no longer acts, its bias (columns 12-14) still does.
    assert!(jac.column(4).iter().all(|&v| v == 0.0), "{jac}");
    assert!(jac.column(13).iter().any(|&v| v != 0.0), "{jac}");
    assert_eq!(jac.column(3), jac.column(12), "the thrust's command and bias enter alike");
}

#[test]
fn references_enter_only_without_built_in_ones() {
    let s = Scenario::from_json_str("{}").unwrap();
    let (_, ctrl) = units(uav(&s), &s);
    let jac = ctrl.jacobian().unwrap();
    // The unit from the scenario has built-in references: its r inputs are ignored.
    assert!(jac.columns(CONTROLLER_STATES + 3, 3).iter().all(|&v| v == 0.0));
    let held =
        ControllerUnit::new(*s.plant.uav().unwrap(), s.controller, &s.gains, Vector3::new(300.0, 0.0, 0.0), 1e-3, None);
    let jac = held.jacobian().unwrap();
    // r_chi drives chi_m' = -chi_m + r_chi (row 3 + 13) with slope 1.
    assert_eq!(jac[(3 + 13, CONTROLLER_STATES + 5)], 1.0);
}

/// The closed loop's Jacobian (the units' partials chained through the coupling) along the paper's trajectory (RK4 at 1 ms), every 2 s. Relative
/// 1e-4: along the continuous loop `x~` is of the order of 1e-6, and the sliding term's
/// `||P x~||` (eq. 10) bends on that scale, so that the central differences themselves
/// pick a value 6e-5 off there (by hand at t = 32 s, d x^_V'/d gamma: 8.4900e-2,
/// 8.5833e-2, 8.5842e-2, 8.58373e-2, 8.58371e-2 for h = 1e-4 .. 1e-8; exact 8.58372e-2).
fn check_closed_loop(scenario: &str) -> usize {
    let s = Scenario::from_json_str(scenario).unwrap();
    let (lp, mut y) = ClosedLoopSystem::new(uav(&s), &s);
    let h = 1e-3;
    let mut checked = 0;
    for k in 0..(s.duration / h).round() as usize {
        let t = k as f64 * h;
        if k > 0 && k.is_multiple_of(2000) {
            let exact = lp.jacobian(t, &y).unwrap();
            let exact = DMatrix::from_column_slice(CLOSED_LOOP_DIM, CLOSED_LOOP_DIM, exact.as_slice());
            let f = |v: &DVector<f64>| {
                let v = SVector::<f64, CLOSED_LOOP_DIM>::from_column_slice(v.as_slice());
                DVector::from_column_slice(lp.rates(t, &v).unwrap().as_slice())
            };
            assert_matches(
                &exact,
                &central_differences(f, &DVector::from_column_slice(y.as_slice())),
                1e-4,
                &format!("loop at t = {t}"),
            );
            checked += 1;
        }
        let k1 = lp.rates(t, &y).unwrap();
        y = rk4::step_from(|t, y: &SVector<f64, CLOSED_LOOP_DIM>| lp.rates(t, y), t, &y, &k1, h).unwrap();
    }
    checked
}

#[test]
fn closed_loop_jacobian_matches_central_differences() {
    assert_eq!(check_closed_loop("{}"), 29);
    assert_eq!(check_closed_loop(r#"{"preset": "robust", "duration": 30}"#), 14);
}

/// The scenario's UAV.
fn uav(s: &Scenario) -> Uav {
    Uav::new(*s.plant.uav().expect("a UAV scenario"))
}
