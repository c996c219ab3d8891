//! Directional derivatives of both FMUs, FMI 2.0 and 3.0, in Model Exchange: against
//! central differences of the FMU itself (its states and inputs set, its outputs and
//! derivatives read through the C API) at many points along the paper's trajectory
//! under the ME master of `common/master.rs`, and the statuses on misuse.

mod common;
#[path = "../../tests/support/differences.rs"]
mod differences;

use common::master::{run_observed, Fmi2, Fmi3, MeApi};
use differences::{assert_matches, central_differences};
use ftc_fmu::variables::{derivatives, states, value_reference, Causality, Type};
use ftc_fmu::{FtcController, Model, Plant};
use nalgebra::{DMatrix, DVector};

/// A unit's knowns (continuous states, then Real inputs) and unknowns (state derivatives,
/// then Real outputs), by value reference.
struct Roles {
    states: usize,
    knowns: Vec<u32>,
    unknowns: Vec<u32>,
}

fn roles<M: Model>() -> Roles {
    let table = M::VARIABLES;
    let real = |causality: Causality| {
        (0..table.len()).filter(move |&vr| table[vr].causality == causality && table[vr].ty == Type::Real)
    };
    let states = states(table);
    let knowns = states.iter().copied().chain(real(Causality::Input)).map(|vr| vr as u32).collect();
    let unknowns = derivatives(table).chain(real(Causality::Output)).map(|vr| vr as u32).collect();
    Roles { states: states.len(), knowns, unknowns }
}

/// The unknowns of `unit` at the knowns `k` (states and inputs set through the API); the
/// unit is left at `base`.
fn evaluate<A: MeApi>(unit: &mut A, r: &Roles, k: &DVector<f64>) -> DVector<f64> {
    unit.set_states(&k.as_slice()[..r.states]);
    unit.set(&r.knowns[r.states..], &k.as_slice()[r.states..]);
    let mut out = vec![0.0; r.unknowns.len()];
    unit.get(&r.unknowns, &mut out);
    DVector::from_vec(out)
}

/// The Jacobian of `unit` column by column from `GetDirectionalDerivative` with unit seeds,
/// checked against central differences of the FMU, and its structural zeros (a known not
/// in the unknown's `dependencies` of the ModelStructure) against zeros; the unit is left as
/// it was.
fn check_unit<A: MeApi, M: Model>(unit: &mut A, r: &Roles, what: &str) {
    let mut base = vec![0.0; r.knowns.len()];
    unit.states(&mut base[..r.states]);
    unit.get(&r.knowns[r.states..], &mut base[r.states..]);
    let base = DVector::from_vec(base);
    let mut exact = DMatrix::zeros(r.unknowns.len(), r.knowns.len());
    for j in 0..r.knowns.len() {
        let mut column = vec![f64::NAN; r.unknowns.len()];
        assert_eq!(unit.directional_derivative(&r.unknowns, &r.knowns[j..=j], &[1.0], &mut column), 0, "{what}");
        exact.set_column(j, &DVector::from_vec(column));
    }
    // All knowns at once: the sum of the columns weighted by the seed.
    let seed: Vec<f64> = (0..r.knowns.len()).map(|j| 0.5 + j as f64).collect();
    let mut combined = vec![0.0; r.unknowns.len()];
    assert_eq!(unit.directional_derivative(&r.unknowns, &r.knowns, &seed, &mut combined), 0);
    let expected = &exact * DVector::from_column_slice(&seed);
    for (a, b) in combined.iter().zip(expected.iter()) {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{what}: seeded {a} vs {b}");
    }
    let table = M::VARIABLES;
    for (i, &u) in r.unknowns.iter().enumerate() {
        for (j, &k) in r.knowns.iter().enumerate() {
            // An output that is a state is the identity of itself, which the ModelStructure leaves implicit.
            let declared = table[u as usize].depends_on.contains(&(k as usize)) || u == k;
            assert!(
                declared || exact[(i, j)] == 0.0,
                "{what}: d {} / d {} = {} is a structural zero of the ModelStructure",
                table[u as usize].name,
                table[k as usize].name,
                exact[(i, j)]
            );
        }
    }
    let differences = central_differences(|k| evaluate(unit, r, k), &base);
    evaluate(unit, r, &base);
    assert_matches(&exact, &differences, 1e-6, what);
}

/// Both units every 3 s of the paper's 60 s (3 s to 60 s) under the ME master at 1 ms.
fn along_the_paper<A: MeApi>() -> usize {
    let (plant, controller) = (roles::<Plant>(), roles::<FtcController>());
    let mut checked = 0;
    run_observed::<A>(1e-3, 60.0, false, |lp, t| {
        let k = (t / 1e-3).round() as usize;
        if k > 0 && k.is_multiple_of(3000) {
            check_unit::<A, Plant>(&mut lp.plant, &plant, &format!("plant at t = {t}"));
            check_unit::<A, FtcController>(&mut lp.controller, &controller, &format!("controller at t = {t}"));
            checked += 1;
        }
    });
    checked
}

#[test]
fn fmi2_directional_derivatives_match_central_differences_of_the_fmu() {
    assert_eq!(along_the_paper::<Fmi2>(), 20);
}

#[test]
fn fmi3_directional_derivatives_match_central_differences_of_the_fmu() {
    assert_eq!(along_the_paper::<Fmi3>(), 20);
}

/// Misuse answers Error and writes nothing: unknown references, a known that is neither a
/// state nor an input, an unknown that is an input, and a call before initialization.
fn misuse<A: MeApi>() {
    let vr = |name: &str| value_reference(FtcController::VARIABLES, name).unwrap();
    let mut fresh = A::instantiate::<FtcController>("controller");
    let mut out = [7.0];
    assert_eq!(fresh.directional_derivative(&[vr("T")], &[vr("V")], &[1.0], &mut out), 3, "before initialization");
    fresh.initialize();
    fresh.first_event();
    assert_eq!(fresh.directional_derivative(&[vr("T")], &[vr("V")], &[1.0], &mut out), 0);
    assert!(out[0].is_finite() && out[0] != 7.0);
    out = [7.0];
    let unknown = FtcController::VARIABLES.len() as u32;
    for (unknowns, knowns) in [
        ([unknown], [vr("V")]),
        ([vr("T")], [unknown]),
        ([vr("T")], [vr("gamma1")]),
        ([vr("V")], [vr("gamma")]),
        ([vr("T")], [vr("design")]),
    ] {
        assert_eq!(fresh.directional_derivative(&unknowns, &knowns, &[1.0], &mut out), 3, "{unknowns:?} {knowns:?}");
        assert_eq!(out, [7.0], "nothing is written on an error");
    }
    assert_eq!(fresh.directional_derivative(&[vr("T")], &[vr("V")], &[f64::NAN], &mut out), 3, "a NaN seed");
    assert_eq!(fresh.directional_derivative(&[], &[], &[], &mut []), 0, "nothing asked, nothing done");
    fresh.free();
}

#[test]
fn fmi2_misuse_is_an_error() {
    misuse::<Fmi2>();
}

#[test]
fn fmi3_misuse_is_an_error() {
    misuse::<Fmi3>();
}

#[test]
fn null_pointers_and_lengths() {
    use ftc_fmu::fmi3::export::fmi3GetDirectionalDerivative;
    let vr = |name: &str| value_reference(Plant::VARIABLES, name).unwrap();
    let mut unit = Fmi3::instantiate::<Plant>("plant");
    unit.initialize();
    unit.first_event();
    let c = unit.raw();
    let (unknowns, knowns, seed, mut out) = ([vr("der(V)")], [vr("T")], [1.0], [0.0]);
    unsafe {
        let call = |u: *const u32, nu, k: *const u32, nk, s: *const f64, ns, o: *mut f64, no| {
            fmi3GetDirectionalDerivative(c, u, nu, k, nk, s, ns, o, no)
        };
        assert_eq!(call(unknowns.as_ptr(), 1, knowns.as_ptr(), 1, seed.as_ptr(), 1, out.as_mut_ptr(), 1), 0);
        assert!(out[0] > 0.0, "more thrust accelerates: {}", out[0]);
        assert_eq!(call(std::ptr::null(), 1, knowns.as_ptr(), 1, seed.as_ptr(), 1, out.as_mut_ptr(), 1), 3);
        assert_eq!(call(unknowns.as_ptr(), 1, std::ptr::null(), 1, seed.as_ptr(), 1, out.as_mut_ptr(), 1), 3);
        assert_eq!(call(unknowns.as_ptr(), 1, knowns.as_ptr(), 1, std::ptr::null(), 1, out.as_mut_ptr(), 1), 3);
        assert_eq!(call(unknowns.as_ptr(), 1, knowns.as_ptr(), 1, seed.as_ptr(), 1, std::ptr::null_mut(), 1), 3);
        assert_eq!(call(unknowns.as_ptr(), 1, knowns.as_ptr(), 1, seed.as_ptr(), 0, out.as_mut_ptr(), 1), 3, "nSeed");
        assert_eq!(
            call(unknowns.as_ptr(), 1, knowns.as_ptr(), 1, seed.as_ptr(), 1, out.as_mut_ptr(), 0),
            3,
            "nSensitivity"
        );
    }
    unit.free();
}
