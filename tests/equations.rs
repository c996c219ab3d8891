//! A plant from equations (`docs/plants.md`, "A plant from equations"): the UAV written as
//! equations (`plants/uav.json`) against the native plant (`f`, `df/du`, `df/dsigma` at many
//! points and along the paper's run, and the paper's closed loop flown with each), the
//! quadrotor written as equations (`plants/quadrotor.json`) against the native quadrotor
//! (at many points and along its preset's run), and the rejection of bad documents with
//! the JSON Pointer of the offending field.

use ftc::equations::EquationPlant;
use ftc::plant::{BuiltInPlant, NonAffinePlant, Plant};
use ftc::plant_document::PlantDocument;
use ftc::plants::BuiltIn;
use ftc::quadrotor::{Quadrotor, QuadrotorParams};
use ftc::result::SIGNALS;
use ftc::uav::{Uav, UavParams};
use ftc::{simulate, Mode, Scenario, SimResult, Status};
use nalgebra::{Matrix3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};

#[path = "support/uav_equations.rs"]
mod uav_equations;
use uav_equations::{uav_equations, UAV};

/// `plants/quadrotor.json`.
const QUADROTOR: &str = include_str!("../plants/quadrotor.json");

fn uav_value() -> Value {
    serde_json::from_str(UAV).unwrap()
}

fn compile(value: Value) -> Result<EquationPlant<3>, ftc::ValidationError> {
    let document = PlantDocument::from_value(value, "/plant")?;
    Ok(EquationPlant::new(document.compile("/plant")?).expect("three states"))
}

/// The size of the terms each rate of eq. (26) sums (what its rounding is relative to).
fn term_scale(x: &Vector3<f64>, u: &Vector3<f64>, s: &Vector3<f64>) -> Vector3<f64> {
    let p = UavParams::default();
    let (g, w) = (p.g, p.w);
    let c11 = -0.5 * p.rho * g * p.s * p.cd0 / w;
    let c12 = -2.0 * p.k * g * w / (p.rho * p.s);
    let (v, gamma) = (x[0], x[1]);
    let (t, n, mu) = (s[0] * u[0], s[1] * u[1], s[2] * u[2]);
    Vector3::new(
        (c11 * v * v).abs() + (c12 * n * n / (v * v)).abs() + (g * gamma.sin()).abs() + (g / w * t).abs(),
        ((g * gamma.cos()).abs() + (g * n * mu.cos()).abs()) / v,
        (g * n * mu.sin() / (v * gamma.cos())).abs(),
    )
}

/// The largest relative difference of `f` (to its terms) and of both Jacobians (entrywise).
fn worst_difference(eq: &EquationPlant<3>, native: &Uav, x: &Vector3<f64>, u: &Vector3<f64>, s: &Vector3<f64>) -> f64 {
    let scale = term_scale(x, u, s);
    let mut worst: f64 = 0.0;
    let (f_eq, fd_eq) = eq.f_and_jacobian_u(x, u, s);
    let (f_nat, fd_nat) = native.f_and_jacobian_u(x, u, s);
    let (_, g1_eq) = eq.f_and_jacobian_sigma(x, u, s);
    let (_, g1_nat) = native.f_and_jacobian_sigma(x, u, s);
    assert_eq!(eq.f(x, u, s), f_eq, "f and the f beside the Jacobian are one evaluation");
    for k in 0..3 {
        worst = worst.max((f_eq[k] - f_nat[k]).abs() / scale[k].max(f64::MIN_POSITIVE));
    }
    let entrywise = |a: &Matrix3<f64>, b: &Matrix3<f64>| {
        a.iter()
            .zip(b.iter())
            .map(|(p, q)| if p == q { 0.0 } else { (p - q).abs() / q.abs().max(p.abs()) })
            .fold(0.0, f64::max)
    };
    worst.max(entrywise(&fd_eq, &fd_nat)).max(entrywise(&g1_eq, &g1_nat))
}

#[test]
fn uav_as_equations_matches_the_native_plant_at_random_points() {
    let eq = uav_equations();
    let native = Uav::new(UavParams::default());
    let mut rng = ChaCha8Rng::seed_from_u64(28);
    let mut worst: f64 = 0.0;
    for _ in 0..20_000 {
        let x = Vector3::new(rng.random_range(150.0..400.0), rng.random_range(-1.2..1.2), rng.random_range(-4.0..4.0));
        let u =
            Vector3::new(rng.random_range(0.0..113_868.0), rng.random_range(-7.0..7.0), rng.random_range(-2.8..2.8));
        let s = Vector3::new(rng.random_range(0.2..1.2), rng.random_range(0.2..1.2), rng.random_range(0.2..1.2));
        worst = worst.max(worst_difference(&eq, &native, &x, &u, &s));
        // The generic evaluation (what the core differentiates the loop with) agrees too.
        let generic: Vector3<f64> = eq.rhs(&x, &u, &s);
        let scale = term_scale(&x, &u, &s);
        for k in 0..3 {
            assert!((generic[k] - native.f(&x, &u, &s)[k]).abs() <= 1e-12 * scale[k]);
        }
    }
    assert!(worst <= 1e-12, "largest relative difference {worst:e}");
    println!("largest relative difference at 20,000 random points: {worst:e}");
}

#[test]
fn uav_as_equations_matches_along_the_paper_run() {
    let eq = uav_equations();
    let native = Uav::new(UavParams::default());
    let run = simulate(&Scenario::from_json_str(r#"{"output_interval": 0.01}"#).unwrap());
    let col = |name: &str| run.signals.get(name).unwrap();
    let mut worst: f64 = 0.0;
    for i in 0..run.time.len() {
        let x = Vector3::new(col("V")[i], col("gamma")[i], col("chi")[i]);
        let u = Vector3::new(col("T")[i], col("n")[i], col("mu")[i]);
        let sigma = Vector3::new(col("sigma_T")[i], col("sigma_n")[i], col("sigma_mu")[i]);
        let sigma_hat = Vector3::new(col("sigma_hat_T")[i], col("sigma_hat_n")[i], col("sigma_hat_mu")[i]);
        for s in [sigma, sigma_hat] {
            worst = worst.max(worst_difference(&eq, &native, &x, &u, &s));
        }
    }
    assert!(worst <= 1e-12, "largest relative difference {worst:e}");
}

#[test]
fn initial_point_limits_and_domain_are_the_native_ones() {
    let eq = uav_equations();
    let native = Uav::new(UavParams::default());
    let x0 = Vector3::new(300.0, 0.0, 0.0);
    assert_eq!(eq.initial(), x0);
    assert_eq!(eq.trim(), native.trim(&x0), "the trim expression is the native trim, bit for bit");
    let wild = Vector3::new(2e5, -9.0, 4.0);
    assert_eq!(eq.limit(&wild), native.limit(&wild));
    for x in [
        Vector3::new(0.0, 0.1, 0.0),
        Vector3::new(300.0, std::f64::consts::FRAC_PI_2 - 1e-10, 0.0),
        Vector3::new(300.0, -std::f64::consts::FRAC_PI_2, 0.0),
        Vector3::new(f64::NAN, 0.0, 0.0),
        Vector3::new(300.0, 1.5, 1e9),
    ] {
        assert_eq!(eq.singular_state(&x).is_some(), native.singular_state(&x).is_some(), "at {x}");
    }
}

/// The scenario of `preset` flying the plant document `text` in place of its plant.
fn flying(preset: &str, text: &str, mode: Mode) -> Scenario {
    let plant: Value = serde_json::from_str(text).unwrap();
    Scenario::from_value(json!({"preset": preset, "plant": plant, "mode": mode})).unwrap()
}

/// The largest difference of run `a` from run `b`, each signal relative to its largest
/// magnitude over `b` (the states pass through zero): of the plant's states (the first
/// three signals) and of every signal.
fn run_difference(a: &SimResult, b: &SimResult) -> (f64, f64) {
    assert_eq!((a.status, a.time.len()), (b.status, b.time.len()));
    let (mut plant, mut all) = (0.0_f64, 0.0_f64);
    for i in 0..SIGNALS.len() {
        let (p, q) = (a.signals.column(i), b.signals.column(i));
        let size = q.iter().fold(0.0_f64, |m, v| m.max(v.abs())).max(f64::MIN_POSITIVE);
        let d = p.iter().zip(q).fold(0.0_f64, |m, (p, q)| m.max((p - q).abs() / size));
        all = all.max(d);
        if i < 3 {
            plant = plant.max(d);
        }
    }
    (plant, all)
}

#[test]
fn the_paper_closed_loop_with_the_uav_as_equations_is_the_native_one() {
    let s = Scenario::preset("paper").unwrap();
    let native = simulate(&s);
    let eq = flying("paper", UAV, Mode::Continuous);
    assert!(eq.plant.document().is_some() && eq.plant.uav().is_none(), "the plant document flies");
    let eq_run = simulate(&eq);
    assert_eq!(serde_json::to_value(&eq_run).unwrap()["plant"], "uav-equations", "the result names its plant");
    let (plant, all) = run_difference(&eq_run, &native);
    // The yardstick: the native loop from V(0) one ulp away. The sliding gain m and
    // sigma^_T integrate x~ = x^ - x, a small difference of large states, so the loop's
    // own rounding moves them by more than 1e-12.
    let mut nudged = s.clone();
    nudged.initial.v = f64::from_bits(s.initial.v.to_bits() + 1);
    let (ulp_plant, ulp_all) = run_difference(&simulate(&nudged), &native);
    println!("closed loop over 60 s, largest relative difference: plant {plant:e}, every signal {all:e}");
    println!("the native loop from V(0) one ulp away: plant {ulp_plant:e}, every signal {ulp_all:e}");
    assert!(plant <= 1e-13, "plant state: {plant:e}");
    assert!(all <= 1e-11, "every signal: {all:e}");
    assert!(ulp_all > 1e-12, "one ulp moves the loop by {ulp_all:e}");
}

#[test]
fn the_quadrotor_as_equations_flies_its_preset_as_the_native_one_in_both_semantics() {
    for mode in [Mode::Continuous, Mode::Sampled] {
        let mut native = Scenario::preset("quadrotor").unwrap();
        native.mode = mode;
        let eq_run = simulate(&flying("quadrotor", QUADROTOR, mode));
        assert_eq!(eq_run.status, Status::Completed, "{mode:?}");
        let (plant, all) = run_difference(&eq_run, &simulate(&native));
        println!("quadrotor, {mode:?}: largest relative difference: plant {plant:e}, every signal {all:e}");
        assert!(plant <= 1e-13 && all <= 1e-12, "{mode:?}: plant {plant:e}, every signal {all:e}");
    }
}

#[test]
fn a_plant_document_without_a_preset_of_its_own_starts_trimmed_and_follows_its_references() {
    // The default preset (the paper's, the UAV's channels) gives the document's plant its
    // initial state, constant references there, no fault and the document's gains.
    let plant: Value = serde_json::from_str(QUADROTOR).unwrap();
    let held = Scenario::from_value(json!({"plant": plant.clone(), "duration": 5})).unwrap();
    assert_eq!(Vector3::from(held.initial), Vector3::zeros());
    assert_eq!(held.gains.p, [20.0, 20.0, 20.0], "the document's gains");
    let run = simulate(&held);
    assert_eq!(run.status, Status::Completed);
    assert!(run.metrics.rms_error.v.abs() < 1e-12, "hover holds: {:?}", run.metrics.rms_error);
    // Then a climb at 1 m/s with thrust lost to 0.7, sections named after its channels.
    let climb = json!({
        "plant": plant,
        "duration": 20,
        "reference": {"v_z": {"points": [[0, 0], [2, 0], [4, 1]]}},
        "faults": {"T": {"points": [[0, 1], [8, 1], [8, 0.7]]}},
    });
    let s = Scenario::from_value(climb).unwrap();
    let run = simulate(&s);
    assert_eq!(run.status, Status::Completed, "{:?}", run.message);
    let last = |name: &str| *run.signal(name).unwrap().last().unwrap();
    assert!((last("v_z") - 1.0).abs() < 1e-3, "v_z {}", last("v_z"));
    assert!((last("sigma_hat_T") - 0.7).abs() < 0.02, "sigma^_T {}", last("sigma_hat_T"));
    // Written back, the scenario reads as itself.
    let written = serde_json::to_value(&s).unwrap();
    assert_eq!(written["plant"]["name"], "quadrotor-equations");
    assert_eq!(Scenario::from_value(written).unwrap(), s);
}

/// The scenario's error for the plant section `plant` (over the default preset).
fn scenario_error(plant: Value) -> ftc::ValidationError {
    Scenario::from_value(json!({"plant": plant})).expect_err("rejected")
}

#[test]
fn a_scenario_refuses_a_plant_document_the_engine_cannot_fly() {
    let mut one_state = json!({
        "name": "tank",
        "states": [{"name": "h", "initial": 1}],
        "actuators": [{"name": "q", "trim": 0.5}],
        "f": {"h": "q - 0.5*h"},
    });
    let e = scenario_error(one_state.clone());
    assert_eq!(
        (e.field.as_str(), e.message.contains("3 states and 3 actuators; this one has 1")),
        ("/plant/states", true),
        "{e}"
    );
    one_state["name"] = json!("quadrotor");
    let e = scenario_error(one_state);
    assert_eq!(e.field, "/plant/name", "{e}");
    assert!(e.message.contains("built-in plant's name"), "{e}");
    let mut gains: Value = serde_json::from_str(QUADROTOR).unwrap();
    gains["gains"]["Q"] = json!(1);
    let e = scenario_error(gains);
    assert_eq!(e.field, "/plant/gains/Q", "{e}");
    // The equations' own errors keep their pointers through the scenario.
    let mut bad = uav_value();
    bad["f"]["V"] = json!("c11*V^2 + c12*n^2/V^2 + c13*sin(gama) + c14*T");
    let e = scenario_error(bad);
    assert_eq!(e.field, "/plant/f/V", "{e}");
    assert!(e.message.contains("did you mean `gamma`?"), "{e}");
    // A section named after the UAV's channels, given to the quadrotor's.
    let plant: Value = serde_json::from_str(QUADROTOR).unwrap();
    let e = Scenario::from_value(json!({"plant": plant, "initial": {"V": 1}})).expect_err("rejected");
    assert_eq!(e.field, "/initial/V", "{e}");
}

/// `plants/quadrotor.json`, compiled.
fn quadrotor_equations() -> EquationPlant<3> {
    compile(serde_json::from_str(QUADROTOR).unwrap()).unwrap()
}

/// The largest difference of the quadrotor as equations from the native one at `(x, u, s)`:
/// of `f` relative to the size of its terms, of both Jacobians entrywise relative.
fn quadrotor_difference(
    eq: &EquationPlant<3>,
    native: &Quadrotor,
    x: &Vector3<f64>,
    u: &Vector3<f64>,
    s: &Vector3<f64>,
) -> f64 {
    let p = QuadrotorParams::default();
    let thrust = (s[0] * u[0] / p.mass).abs();
    let scale = Vector3::new(
        thrust + x[0].abs() * p.k_xy / p.mass,
        thrust + x[1].abs() * p.k_xy / p.mass,
        thrust + x[2].abs() * p.k_z / p.mass + p.g,
    );
    let (f_eq, fd_eq) = eq.f_and_jacobian_u(x, u, s);
    let (f_nat, fd_nat) = native.f_and_jacobian_u(x, u, s);
    let (_, g1_eq) = eq.f_and_jacobian_sigma(x, u, s);
    let (_, g1_nat) = native.f_and_jacobian_sigma(x, u, s);
    let mut worst: f64 = (0..3).map(|k| (f_eq[k] - f_nat[k]).abs() / scale[k]).fold(0.0, f64::max);
    for (a, b) in [(&fd_eq, &fd_nat), (&g1_eq, &g1_nat)] {
        for (p, q) in a.iter().zip(b.iter()) {
            if p != q {
                worst = worst.max((p - q).abs() / q.abs().max(p.abs()));
            }
        }
    }
    worst
}

#[test]
fn quadrotor_as_equations_matches_the_native_plant_at_random_points_and_along_its_run() {
    let eq = quadrotor_equations();
    let native = Quadrotor::new(QuadrotorParams::default());
    let t_max = QuadrotorParams::default().t_max;
    let mut rng = ChaCha8Rng::seed_from_u64(28);
    let mut worst: f64 = 0.0;
    for _ in 0..20_000 {
        let x = Vector3::new(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0), rng.random_range(-3.0..3.0));
        let u = Vector3::new(rng.random_range(0.0..t_max), rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5));
        let s = Vector3::new(rng.random_range(0.2..1.2), rng.random_range(0.2..1.2), rng.random_range(0.2..1.2));
        worst = worst.max(quadrotor_difference(&eq, &native, &x, &u, &s));
    }
    println!("quadrotor: largest relative difference at 20,000 random points: {worst:e}");
    assert!(worst <= 1e-12, "largest relative difference at random points {worst:e}");

    // Along the quadrotor preset's run (its faults, commands and estimates).
    let run = simulate(&Scenario::preset("quadrotor").unwrap());
    let col = |name: &str| run.signal(name).unwrap();
    let at = |names: [&str; 3], i: usize| Vector3::new(col(names[0])[i], col(names[1])[i], col(names[2])[i]);
    let mut along: f64 = 0.0;
    for i in 0..run.time.len() {
        let (x, u) = (at(["v_x", "v_y", "v_z"], i), at(["T", "phi", "theta"], i));
        for s in
            [at(["sigma_T", "sigma_phi", "sigma_theta"], i), at(["sigma_hat_T", "sigma_hat_phi", "sigma_hat_theta"], i)]
        {
            along = along.max(quadrotor_difference(&eq, &native, &x, &u, &s));
        }
    }
    println!("quadrotor: largest relative difference along its preset's run ({} samples): {along:e}", run.time.len());
    assert!(along <= 1e-12, "largest relative difference along the run {along:e}");
}

#[test]
fn quadrotor_as_equations_has_the_native_trim_and_limits() {
    let eq = quadrotor_equations();
    let native = Quadrotor::new(QuadrotorParams::default());
    assert_eq!(eq.initial(), Vector3::zeros());
    assert_eq!(eq.trim(), native.trim(&Vector3::zeros()), "hover: T = m g, level attitude, bit for bit");
    for wild in [Vector3::new(9.0, -2.0, 2.0), Vector3::new(-1.0, 0.1, -0.2), Vector3::new(0.3, 0.6, -0.6)] {
        assert_eq!(eq.limit(&wild), native.limit(&wild), "at {wild}");
    }
    // A trimmed drift (the trim expressions at another initial velocity) holds it steady.
    let mut moving: Value = serde_json::from_str(QUADROTOR).unwrap();
    for (k, v) in [2.0, -0.5, 1.0].into_iter().enumerate() {
        moving["states"][k]["initial"] = json!(v);
    }
    let moving = compile(moving).unwrap();
    let x = Vector3::new(2.0, -0.5, 1.0);
    let rates = moving.f(&x, &moving.trim(), &Vector3::repeat(1.0));
    assert!(rates.norm() < 1e-12, "the trim at {x} gives {rates}");
    let native_trim = native.trim(&x);
    assert!((moving.trim() - native_trim).norm() <= 1e-15 * native_trim.norm(), "{} vs {native_trim}", moving.trim());
}

#[test]
fn every_built_in_plant_written_as_equations_compiles_with_its_channels() {
    assert_eq!(BuiltIn::EQUATIONS.len(), BuiltIn::ALL.len());
    for ((name, text), channels) in BuiltIn::EQUATIONS.into_iter().zip(BuiltIn::ALL) {
        assert_eq!(name, channels.plant);
        let value: Value = serde_json::from_str(text).unwrap();
        let names = |key: &str| -> Vec<String> {
            value[key].as_array().unwrap().iter().map(|c| c["name"].as_str().unwrap().to_owned()).collect()
        };
        assert_eq!(names("states"), channels.states.map(|c| c.name.to_owned()), "{name}");
        assert_eq!(names("actuators"), channels.actuators.map(|c| c.name.to_owned()), "{name}");
        assert!(compile(value).is_ok(), "{name}");
    }
}

/// A change to the UAV's document.
type Edit = Box<dyn FnOnce(&mut Value)>;

fn rejected(edit: impl FnOnce(&mut Value)) -> ftc::ValidationError {
    let mut v = uav_value();
    edit(&mut v);
    match compile(v) {
        Ok(_) => panic!("accepted"),
        Err(e) => e,
    }
}

#[test]
fn bad_documents_are_rejected_with_the_field_and_the_reason() {
    let cases: Vec<(Edit, &str, &str)> = vec![
        (
            Box::new(|v| v["f"]["V"] = json!("c11*V^2 + c12*n^2/V^2 + c13*sin(gama) + c14*T")),
            "/plant/f/V",
            "unknown name `gama`; did you mean `gamma`?",
        ),
        (
            Box::new(|v| v["f"]["gamma"] = json!("(c21*cos(gamma) + c22*n*cos(mu)))/V")),
            "/plant/f/gamma",
            "syntax error at column 33",
        ),
        (
            Box::new(|v| v["f"]["chi"] = json!("c31*n*sin(mu)/(V*cos(gamma)) +")),
            "/plant/f/chi",
            "syntax error at column 31",
        ),
        (Box::new(|v| v["f"]["chi"] = json!("c31*V")), "/plant/f/chi", "uses no actuator"),
        (
            Box::new(|v| {
                v["f"]["gamma"] = json!("(c21*cos(gamma) + c22*n)/V");
                v["f"]["chi"] = json!("c31*n*sin(T)/V");
            }),
            "/plant/actuators/2",
            "no rate in `f` uses the actuator `mu`",
        ),
        (
            Box::new(|v| v["f"]["gamma"] = json!("c22*n*cos(mu)*sin(chi)")),
            "/plant/f/gamma",
            "depends on no actuator there",
        ),
        (
            Box::new(|v| v["f"]["chi"] = json!("c31*n*cos(mu)/V")),
            "/plant/actuators/2",
            "no rate depends on the actuator `mu` there",
        ),
        (
            Box::new(|v| {
                v["f"]["gamma"] = json!("(c21*cos(gamma) + c22*n*cos(mu))/V + 0.001*mu");
                v["f"]["chi"] = json!("2*((c21*cos(gamma) + c22*n*cos(mu))/V + 0.001*mu)");
            }),
            "/plant/f",
            "condition number",
        ),
        (
            Box::new(|v| {
                v["f"].as_object_mut().unwrap().remove("chi");
            }),
            "/plant/f",
            "no rate for the state `chi`",
        ),
        (Box::new(|v| v["f"]["beta"] = json!("n")), "/plant/f/beta", "there is no state `beta`"),
        (
            Box::new(|v| {
                v["actuators"].as_array_mut().unwrap().pop();
            }),
            "/plant/actuators",
            "3 states but 2 actuators",
        ),
        (Box::new(|v| v["states"][2]["name"] = json!("gamma")), "/plant/states/2/name", "given twice"),
        (Box::new(|v| v["actuators"][0]["name"] = json!("g")), "/plant/parameters/g", "given twice"),
        (Box::new(|v| v["actuators"][0]["name"] = json!("sin")), "/plant/actuators/0/name", "reserved"),
        (Box::new(|v| v["states"][0]["name"] = json!("2V")), "/plant/states/0/name", "not a name"),
        (Box::new(|v| v["parameters"]["W"] = json!("1/0")), "/plant/parameters/W", "not a finite number"),
        (Box::new(|v| v["parameters"]["W"] = json!("c14*2")), "/plant/parameters/W", "in terms of themselves"),
        (Box::new(|v| v["parameters"]["W"] = json!(true)), "/plant/parameters/W", "a number or an expression"),
        (Box::new(|v| v["parameters"]["W"] = json!("V*2")), "/plant/parameters/W", "`V` is not a constant"),
        (
            Box::new(|v| v["actuators"][0]["trim"] = json!("n*2")),
            "/plant/actuators/0/trim",
            "`n` is not a constant; this value may use only numbers, parameters, `pi` and the states",
        ),
        (
            Box::new(|v| v["parameters"]["c14"] = json!("g/Wx")),
            "/plant/parameters/c14",
            "unknown name `Wx`; did you mean `W`?",
        ),
        (Box::new(|v| v["states"][0]["initial"] = json!(0)), "/plant/states/0/initial", "outside the state's domain"),
        (Box::new(|v| v["actuators"][0]["trim"] = json!(-5)), "/plant/actuators/0/trim", "outside the limits"),
        (Box::new(|v| v["actuators"][1]["max"] = json!("-n_max")), "/plant/actuators/1/max", "not above the lower"),
        (Box::new(|v| v["actuators"][0]["trim"] = json!("T_mx")), "/plant/actuators/0/trim", "did you mean `T_max`?"),
        (
            Box::new(|v| v["states"][0]["initial"] = json!("300 +")),
            "/plant/states/0/initial",
            "syntax error at column 6",
        ),
        (Box::new(|v| v["states"][1]["colour"] = json!("red")), "/plant/states/1/colour", "unknown field"),
        (Box::new(|v| v["states"] = json!([])), "/plant/states", "1 to 16 states"),
        (
            Box::new(|v| v["f"]["V"] = json!(format!("{}V{}", "(".repeat(100_000), ")".repeat(100_000)))),
            "/plant/f/V",
            "characters long",
        ),
        (
            Box::new(|v| v["f"]["V"] = json!(format!("{}T{}", "(".repeat(200), ")".repeat(200)))),
            "/plant/f/V",
            "nested more than 64 levels",
        ),
        (Box::new(|v| v["f"]["V"] = json!("log(-V) + T")), "/plant/f/V", "the rate of `V` is NaN"),
    ];
    let mut wrong = Vec::new();
    for (edit, field, words) in cases {
        let e = rejected(edit);
        if e.field != field || !e.message.contains(words) {
            wrong.push(format!("expected {field} saying `{words}`, got {e}"));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
