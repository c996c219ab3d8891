//! `plant-reference`: the core library's plant ([`ftc::cosim::PlantUnit`]) driven
//! open loop the way a fixed-step FMI master drives `UavPlant`, as the oracle of the
//! harness's open-loop tests.
//!
//! Reads a JSON document on stdin:
//! `{"comm_step": h, "duration": t_end, "scenario": 0|1, "initial": [V0, gamma0, chi0],
//!   "inputs": {"T": [[t, v], ...], "n": [...], "mu": [...]}, "step": s}`
//! (each input piecewise linear as a `points` signal, sampled at every
//! communication point `k h` and held over the step; RK4 sub-steps of at most
//! `step`, by default `h`), and writes
//! `{"time": [...], "V": [...], "gamma": [...], "chi": [...]}` with the plant's
//! outputs at every communication point (after the step that ends there).

use std::io::{self, Read};
use std::process::ExitCode;

use ftc::cosim::{PlantProfiles, PlantUnit};
use ftc::preset::{paper_disturbance, paper_faults};
use ftc::signal::Signal;
use ftc::uav::UavParams;
use nalgebra::Vector3;
use serde_json::{json, Value};

fn field<'a>(doc: &'a Value, key: &str) -> Result<&'a Value, String> {
    doc.get(key).ok_or_else(|| format!("missing \"{key}\""))
}

fn number(doc: &Value, key: &str) -> Result<f64, String> {
    field(doc, key)?.as_f64().ok_or_else(|| format!("\"{key}\" must be a number"))
}

fn run(doc: &Value) -> Result<Value, String> {
    let h = number(doc, "comm_step")?;
    let duration = number(doc, "duration")?;
    let initial: [f64; 3] =
        serde_json::from_value(field(doc, "initial")?.clone()).map_err(|e| format!("initial: {e}"))?;
    let inputs = field(doc, "inputs")?;
    let signal = |name: &str| -> Result<Signal, String> {
        let points = serde_json::from_value(field(inputs, name)?.clone()).map_err(|e| format!("inputs/{name}: {e}"))?;
        let s = Signal::Points(points);
        s.validate(name).map_err(|e| e.to_string())?;
        Ok(s)
    };
    let u = [signal("T")?, signal("n")?, signal("mu")?];
    let profiles = (number(doc, "scenario")? == 1.0)
        .then(|| PlantProfiles { faults: paper_faults().to_array(), disturbance: paper_disturbance().to_array() });
    let step = match doc.get("step") {
        Some(_) => number(doc, "step")?,
        None => h,
    };
    let mut plant = PlantUnit::new(UavParams::default(), initial.into(), step, profiles);
    let steps = ((duration / h) - 1e-9).ceil() as usize;
    let (mut time, mut x) = (vec![0.0], vec![plant.x]);
    for k in 0..steps {
        let (t, next) = (k as f64 * h, (k + 1) as f64 * h);
        plant.u = Vector3::new(u[0].at(t), u[1].at(t), u[2].at(t));
        if let Err(d) = plant.do_step(next - t) {
            return Err(d.to_string());
        }
        time.push(next);
        x.push(plant.x);
    }
    let channel = |i: usize| x.iter().map(|x| x[i]).collect::<Vec<f64>>();
    Ok(json!({"time": time, "V": channel(0), "gamma": channel(1), "chi": channel(2)}))
}

fn main() -> ExitCode {
    let mut text = String::new();
    let result = io::stdin()
        .read_to_string(&mut text)
        .map_err(|e| e.to_string())
        .and_then(|_| serde_json::from_str(&text).map_err(|e| format!("malformed JSON: {e}")))
        .and_then(|doc| run(&doc));
    match result {
        Ok(out) => {
            println!("{out}");
            ExitCode::SUCCESS
        }
        Err(message) => {
            eprintln!("plant-reference: {message}");
            ExitCode::FAILURE
        }
    }
}
