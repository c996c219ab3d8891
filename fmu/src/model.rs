//! What a model supplies to the FMI glue ([`crate::instance`]), whatever the FMI
//! version: its variable table, how it is built from the parameter values at the
//! end of initialization, its outputs, its step (Co-Simulation), its continuous
//! states, derivatives and time events (Model Exchange) and its state for FMU
//! state snapshots. Also the instantiation token (FMI 2.0 GUID) derived from it.

use ftc::uav::UavParams;
use ftc::Divergence;
use nalgebra::Vector3;

use crate::variables::{Unit, Variable};

/// One model behind an FMU, for Co-Simulation and Model Exchange alike.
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
    /// Version of the layout of [`Model::save`]: bump it when the meaning of the
    /// saved values changes, so an old serialized FMU state is refused.
    const LAYOUT_VERSION: u32;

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

    /// Model Exchange: the continuous states, in the order of
    /// [`crate::variables::states`].
    fn continuous_states(&self, x: &mut [f64]);
    /// Model Exchange: sets the continuous states.
    fn set_continuous_states(&mut self, x: &[f64]);
    /// Model Exchange: the state derivatives at the model's time, states and the
    /// inputs in `values`; called with the outputs in `values` up to date.
    fn derivatives(&mut self, values: &[f64], dx: &mut [f64]) -> Result<(), Divergence>;
    /// The exact partial derivatives of the calculated outputs and the state derivatives
    /// (unknowns) with respect to the continuous states and the inputs (knowns), at the
    /// model's time and states with the inputs in `values` (outputs up to date in it):
    /// `out(unknown, known, value)` by value reference for every entry that may be nonzero,
    /// except an output's own state (an output that is a state has the identity; the
    /// instance adds it). The unit Jacobians of the core ([`ftc::cosim`]), no differences.
    fn partials(&mut self, values: &[f64], out: &mut dyn FnMut(usize, usize, f64)) -> Result<(), Divergence>;
    /// Model Exchange: the next time event strictly after the model's time (a
    /// breakpoint of a built-in signal: a fault jump or a ramp's corner).
    fn next_time_event(&self) -> Option<f64>;
    /// Model Exchange: whether a state lies outside its projection bounds (eq. 9;
    /// a step event: [`Model::project`] runs in event mode).
    fn out_of_bounds(&self) -> bool;
    /// Clamps the states to their projection bounds.
    fn project(&mut self);
    /// Model Exchange, after an accepted integrator step: advances the discrete logic
    /// and tells whether a discrete output is due to change (an event to enter).
    fn discrete_change_due(&mut self) -> bool {
        false
    }
    /// Model Exchange, in event mode: applies the discrete changes (with the inputs in
    /// `values`); whether any happened.
    fn update_discrete(&mut self, _values: &[f64]) -> bool {
        false
    }
}

/// The instantiation token (FMI 2.0: GUID): a hash of everything the importer
/// relies on (identifier, version, variable table), so any change of the
/// interface changes it. FMI 2.0 and 3.0 archives of one model share it.
pub fn instantiation_token<M: Model>() -> String {
    let text = format!("{} {} {:?}", M::IDENTIFIER, env!("CARGO_PKG_VERSION"), M::VARIABLES);
    let (a, b) = (fnv1a(&text, 0xcbf2_9ce4_8422_2325), fnv1a(&text, 0x8422_2325_cbf2_9ce4));
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

/// A 64-bit FNV-1a hash of `text`, started from `seed`.
fn fnv1a(text: &str, seed: u64) -> u64 {
    text.bytes().fold(seed, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3))
}

/// `scenario` = 1: the paper's Section 4 profiles are built in (`docs/reference.md`).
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

/// Number of variables of [`AIRFRAME`].
pub const AIRFRAME_LEN: usize = 6;

/// The Table 1 constants of eq. (26) both models use, as parameters, in the order
/// [`airframe_params`] reads them: rho, W, S, CD0, k, g.
pub const AIRFRAME: [Variable; AIRFRAME_LEN] = {
    let d = UavParams {
        rho: 1.2251,
        w: 14515.0,
        s: 37.16,
        cd0: 0.02,
        k: 0.1,
        g: 9.81,
        t_max: 113_868.0,
        n_max: 7.0,
        mu_max: ftc::uav::MU_MAX,
        saturate: false,
    };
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
};

/// The airframe constants stored from value reference `vr` on (see [`AIRFRAME`]).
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

/// The integration sub-step parameter both models have.
pub const STEP: Variable = Variable::bounded(
    "step",
    0.001,
    1e-6,
    1.0,
    Some(Unit::Second),
    "Largest internal RK4 sub-step; a communication step is cut into equal sub-steps of at most this length",
);
