//! What a model supplies to the FMI glue layer ([`crate::instance`]): its variable
//! table, how it is built from the parameter values at `fmi2ExitInitializationMode`,
//! its outputs, its step and its state for `fmi2GetFMUstate`.

use ftc::uav::UavParams;
use ftc::Divergence;
use nalgebra::Vector3;

use crate::variables::{Unit, Variable};

/// One co-simulation model behind an FMU.
pub trait Model: Clone + Sized + 'static {
    /// `modelIdentifier`: the FMU's file name and its shared library's name.
    const IDENTIFIER: &'static str;
    /// One-line description (`modelDescription@description`).
    const DESCRIPTION: &'static str;
    /// HTML paragraphs of `documentation/index.html` beyond the variable list.
    const DOCUMENTATION: &'static str;
    /// Every variable; the value reference is the index.
    const VARIABLES: &'static [Variable];
    /// Number of `f64` in [`Model::save`].
    const STATE_LEN: usize;

    /// The model at `start_time` from the current parameter and input values.
    fn build(values: &[f64], start_time: f64) -> Result<Self, String>;
    /// Takes the inputs from `values` and writes every output into it.
    fn outputs(&mut self, values: &mut [f64]) -> Result<(), Divergence>;
    /// Takes the inputs from `values` and integrates over `[time, time + h]` with them held.
    fn do_step(&mut self, values: &[f64], h: f64) -> Result<(), Divergence>;
    /// Time of the last communication point (the last good sub-step after a divergence).
    fn time(&self) -> f64;
    /// Moves the clock to the master's communication point (round-off only).
    fn set_time(&mut self, t: f64);
    /// Every integrated quantity and the time, [`Model::STATE_LEN`] values.
    fn save(&self) -> Vec<f64>;
    /// Restores what [`Model::save`] returned on a model built from the same parameters.
    fn restore(&mut self, state: &[f64]);
}

/// `scenario` = 1: the paper's Section 4 profiles are built in (SPEC section 8).
pub fn paper_scenario(values: &[f64], vr: usize) -> bool {
    values[vr] == 1.0
}

/// The three values from value reference `vr` on.
pub fn vector3(values: &[f64], vr: usize) -> Vector3<f64> {
    Vector3::new(values[vr], values[vr + 1], values[vr + 2])
}

/// Writes `v` to the three values from value reference `vr` on.
pub fn set_vector3(values: &mut [f64], vr: usize, v: &Vector3<f64>) {
    values[vr..vr + 3].copy_from_slice(v.as_slice());
}

/// Number of variables of [`airframe`].
pub const AIRFRAME_LEN: usize = 6;

/// The Table 1 constants of eq. (26) both models use, as parameters.
pub const fn airframe() -> [Variable; AIRFRAME_LEN] {
    let d = UavParams { rho: 1.2251, w: 14515.0, s: 37.16, cd0: 0.02, k: 0.1, g: 9.81, t_max: 113_868.0, n_max: 7.0, mu_max: ftc::uav::MU_MAX, saturate: false };
    [
        Variable::parameter("rho", d.rho, Some(Unit::KilogramPerCubicMetre), "Air density rho (Table 1)"),
        Variable::parameter(
            "W",
            d.w,
            None,
            "Aircraft weight W as printed in Table 1 (14515, substituted into c11..c14 as printed; see the documentation on its units)",
        ),
        Variable::parameter("S", d.s, Some(Unit::SquareMetre), "Wing reference area S (Table 1)"),
        Variable::parameter("CD0", d.cd0, None, "Parasite drag coefficient CD0 (Table 1)"),
        Variable::parameter("k", d.k, None, "Induced drag coefficient k (Table 1)"),
        Variable::parameter("g", d.g, Some(Unit::MetrePerSecondSquared), "Gravitational acceleration g"),
    ]
}

/// The airframe constants stored from value reference `vr` on (see [`airframe`]).
pub fn airframe_params(values: &[f64], vr: usize) -> UavParams {
    UavParams {
        rho: values[vr],
        w: values[vr + 1],
        s: values[vr + 2],
        cd0: values[vr + 3],
        k: values[vr + 4],
        g: values[vr + 5],
        ..UavParams::default()
    }
}

/// `[a.., b..]` in a constant context (variable tables are built from shared parts).
pub const fn concat<const A: usize, const B: usize, const N: usize>(a: [Variable; A], b: [Variable; B]) -> [Variable; N] {
    assert!(A + B == N, "concat: N must be A + B");
    let mut out = [Variable::parameter("", 0.0, None, ""); N];
    let mut i = 0;
    while i < A {
        out[i] = a[i];
        i += 1;
    }
    while i < N {
        out[i] = b[i - A];
        i += 1;
    }
    out
}

/// The integration sub-step parameter both models have.
pub const STEP: Variable = Variable::bounded(
    "step",
    0.001,
    1e-6,
    1.0,
    Some(Unit::Second),
    "Largest internal RK4 sub-step; a communication step is cut into equal sub-steps of at most this length",
);
