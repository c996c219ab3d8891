//! One benchmark case flown as an FMI master flies the two units (`docs/model.md` section 7,
//! Gauss-Seidel): at each communication point t_k the plant's inputs `sigma_k`, `w_k`
//! and the actuator biases, and the controller's `r_k`, are set from the case's signals
//! and held over the step, the controller reads `x_k` plus the sensor biases plus the
//! measurement noise, its command `u_k` goes to the plant (which delivers it stuck, from
//! the first communication point at or after an actuator's stuck time, plus the bias, as
//! [`PlantUnit`] and the plant FMU do), then both step. Unlike `ftc simulate --mode sampled`, where the units evaluate
//! their built-in profiles at every RK4 stage, nothing here is evaluated between the
//! communication points, so any controller FMU wired to the `UavPlant` FMU flies the
//! very same inputs ([`CaseInputs`], which the harness reads).

use nalgebra::Vector3;

use crate::cosim::{ControllerUnit, PlantUnit};
use crate::engine::grid_time;
use crate::faults::{Actuators, SensorBias};
use crate::noise::MeasurementNoise;
use crate::plant::Plant;
use crate::plants;
use crate::scenario::Scenario;

/// The exogenous inputs of a case on its communication grid.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseInputs {
    /// The communication points (s).
    pub time: Vec<f64>,
    /// True LOE factors `[sigma_T, sigma_n, sigma_mu]` (eq. 2), the plant's `sigma_*` inputs.
    pub sigma: Vec<Vector3<f64>>,
    /// Disturbance `[w_V, w_gamma, w_chi]`, the plant's `w_*` inputs.
    pub w: Vec<Vector3<f64>>,
    /// The mission's reference `[r_V, r_gamma, r_chi]`, the controller's `r_*` inputs.
    pub r: Vec<Vector3<f64>>,
    /// The measurement noise the controller's measurement adds (zero without).
    pub noise: Vec<Vector3<f64>>,
    /// Additive actuator biases `[b_T, b_n, b_mu]` (`actuator_faults.*.bias`), the plant's
    /// `bias_T bias_n bias_mu` inputs (zero without).
    pub actuator_bias: Vec<Vector3<f64>>,
    /// Sensor biases `[b_V, b_gamma, b_chi]` (`sensor_faults.*.bias`), the plant's
    /// `bias_V bias_gamma bias_chi` inputs: its `V_meas gamma_meas chi_meas` are `x_k` plus
    /// them, what the controller measures before the noise (zero without).
    pub sensor_bias: Vec<Vector3<f64>>,
}

/// Names of the [`CaseInputs`] columns, as [`CaseInputs::columns`] gives them.
pub const INPUT_COLUMNS: [&str; 19] = [
    "time",
    "sigma_T",
    "sigma_n",
    "sigma_mu",
    "w_V",
    "w_gamma",
    "w_chi",
    "r_V",
    "r_gamma",
    "r_chi",
    "noise_V",
    "noise_gamma",
    "noise_chi",
    "bias_T",
    "bias_n",
    "bias_mu",
    "bias_V",
    "bias_gamma",
    "bias_chi",
];

impl CaseInputs {
    /// The inputs of scenario `s` at its communication points `k comm_step` (the last at `duration`).
    pub fn of(s: &Scenario) -> Self {
        let (steps, _) = s.grid();
        let time: Vec<f64> = (0..=steps).map(|k| grid_time(k, steps, s.comm_step, s.duration)).collect();
        let at = |signals: [crate::signal::Signal; 3]| -> Vec<Vector3<f64>> {
            time.iter().map(|&t| Vector3::new(signals[0].at(t), signals[1].at(t), signals[2].at(t))).collect()
        };
        let noise = MeasurementNoise::new(s.noise);
        let actuator_bias = Actuators::new(&s.actuator_faults);
        let sensor_bias = SensorBias::new(&s.sensor_faults);
        Self {
            sigma: at(s.faults.to_array()),
            w: at(s.disturbance.to_array()),
            r: at(s.reference.to_array()),
            noise: time.iter().map(|&t| noise.at(t)).collect(),
            actuator_bias: time.iter().map(|&t| actuator_bias.bias(t)).collect(),
            sensor_bias: time.iter().map(|&t| sensor_bias.at(t)).collect(),
            time,
        }
    }

    /// The inputs as named columns, in the order of [`INPUT_COLUMNS`].
    pub fn columns(&self) -> Vec<(&'static str, Vec<f64>)> {
        let mut columns = vec![(INPUT_COLUMNS[0], self.time.clone())];
        let series = [&self.sigma, &self.w, &self.r, &self.noise, &self.actuator_bias, &self.sensor_bias];
        for (i, series) in series.into_iter().enumerate() {
            for c in 0..3 {
                columns.push((INPUT_COLUMNS[1 + 3 * i + c], series.iter().map(|v| v[c]).collect()));
            }
        }
        columns
    }
}

/// What a master records of a flight at every communication point it reached.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Flight {
    /// The communication points reached (s).
    pub time: Vec<f64>,
    /// Plant outputs `[V, gamma, chi]`.
    pub x: Vec<Vector3<f64>>,
    /// The controller's command `[T, n, mu]`.
    pub u: Vec<Vector3<f64>>,
    /// The true LOE factors set into the plant.
    pub sigma: Vec<Vector3<f64>>,
    /// The controller's LOE estimates `sigma_hat_*`, when it has them.
    pub sigma_hat: Option<Vec<Vector3<f64>>>,
    /// The controller's fault flags `fault_T fault_n fault_mu`, when it reports them.
    pub flags: Option<Vec<[bool; 3]>>,
    /// Where a step failed (the unit's last successful time); none when the flight completed.
    pub diverged_at: Option<f64>,
}

/// Flies scenario `s` (its controller and gains, sampled at its `comm_step`; its
/// actuators' stuck times) on `inputs`.
pub fn fly(s: &Scenario, inputs: &CaseInputs) -> Flight {
    s.plant.fly(FlyCase(s, inputs))
}

/// [`fly`] with the scenario's plant.
struct FlyCase<'a>(&'a Scenario, &'a CaseInputs);

impl plants::Flight for FlyCase<'_> {
    type Output = Flight;
    fn fly<P: Plant>(self, model: P) -> Flight {
        fly_plant(model, self.0, self.1)
    }
}

fn fly_plant<P: Plant>(model: P, s: &Scenario, inputs: &CaseInputs) -> Flight {
    let x0 = Vector3::from(s.initial);
    let stuck = Actuators::new(&s.actuator_faults).stuck().clone();
    let mut ctrl = ControllerUnit::of(model.clone(), s.controller, &s.gains, x0, s.step, None);
    let mut plant = PlantUnit::of(model, x0, s.step, None).with_stuck(stuck);
    let n = inputs.time.len();
    let mut flight =
        Flight { sigma_hat: Some(Vec::with_capacity(n)), flags: Some(Vec::with_capacity(n)), ..Flight::default() };
    for k in 0..n {
        let t = inputs.time[k];
        plant.sigma = inputs.sigma[k];
        plant.w = inputs.w[k];
        ctrl.x = (plant.x + inputs.sensor_bias[k]) + inputs.noise[k];
        ctrl.r = inputs.r[k];
        let u = match ctrl.output() {
            Ok(u) => u,
            Err(_) => {
                flight.diverged_at = Some(ctrl.time);
                break;
            }
        };
        (plant.u, plant.bias) = (u, inputs.actuator_bias[k]);
        flight.time.push(t);
        flight.x.push(plant.x);
        flight.u.push(u);
        flight.sigma.push(inputs.sigma[k]);
        flight.sigma_hat.as_mut().expect("set above").push(ctrl.state.sigma_hat);
        flight.flags.as_mut().expect("set above").push(ctrl.detector.flags());
        if k + 1 == n {
            break;
        }
        let h = inputs.time[k + 1] - t;
        if ctrl.do_step_applying(u, h).is_err() {
            flight.diverged_at = Some(ctrl.time);
            break;
        }
        if plant.do_step(h).is_err() {
            flight.diverged_at = Some(plant.time);
            break;
        }
    }
    flight
}
