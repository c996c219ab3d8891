//! The built-in plants through the service: the quadrotor's presets fly as the core flies
//! them (JSON bit for bit, CSV with its channels' names, campaigns), its sections are named
//! after its channels, and a UAV name in a quadrotor document is refused naming the field;
//! the quadrotor written as equations flies as a plant document.

mod common;

use common::{create, kind, problem, status_is, wait_for, Server};
use ftc::channels::with_channels;
use ftc::plants::BuiltIn;
use ftc::Scenario;
use reqwest::StatusCode;
use serde_json::{json, Value};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_plants_are_listed_and_described() {
    let server = Server::default().await;
    let list: Value = server.get("/v1/plants").await.json().await.unwrap();
    let names: Vec<&str> = list.as_array().unwrap().iter().map(|p| p["name"].as_str().unwrap()).collect();
    let built_in: Vec<&str> = BuiltIn::DESCRIPTIONS.iter().map(|(name, _)| *name).collect();
    assert_eq!(names, built_in);
    assert_eq!(names, ["uav", "quadrotor"]);
    let quadrotor: Value = server.get("/v1/plants/quadrotor").await.json().await.unwrap();
    let states: Vec<&str> =
        quadrotor["states"].as_array().unwrap().iter().map(|s| s["name"].as_str().unwrap()).collect();
    assert_eq!(states, ["v_x", "v_y", "v_z"]);
    assert_eq!(quadrotor["parameters"]["mass"], 0.027);
    problem(server.get("/v1/plants/ship").await, StatusCode::NOT_FOUND, &kind("not-found")).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_quadrotor_run_is_the_cores_bit_for_bit() {
    let server = Server::default().await;
    let document = json!({"preset": "quadrotor-robust", "output_interval": 0.1});
    let response = server.post("/v1/simulations", &document.to_string()).await;
    assert_eq!(response.status(), StatusCode::OK);
    let served: Value = response.json().await.unwrap();
    let scenario = Scenario::from_value(document.clone()).unwrap();
    let result = ftc::simulate(&scenario);
    let expected = with_channels(scenario.plant.channels(), || serde_json::to_value(&result).unwrap());
    assert_eq!(served, expected);
    assert_eq!(served["plant"], "quadrotor");
    assert_eq!(served["status"], "completed");
    assert_eq!(served["time"].as_array().unwrap().len(), 601, "60 s at 0.1 s");
    // The robust design holds the climb rate to its model under the faults (the worst
    // error at a fault's onset, 0.12 m/s).
    let worst_v_z = served["metrics"]["max_abs_error"]["v_z"].as_f64().unwrap();
    assert!(worst_v_z < 0.15, "max |e_v_z| {worst_v_z} m/s");
    let rms_v_z = served["metrics"]["rms_error"]["v_z"].as_f64().unwrap();
    assert!(rms_v_z < 0.01, "RMS e_v_z {rms_v_z} m/s (the baseline's is 2.7 m/s)");
    let csv = server.post_with("/v1/simulations", &document.to_string(), "application/json", Some("text/csv")).await;
    assert_eq!(csv.status(), StatusCode::OK);
    let text = csv.text().await.unwrap();
    let header = text.lines().next().unwrap();
    assert!(header.starts_with(r#""time","v_x","v_y","v_z","v_x_m""#), "{header}");
    assert_eq!(text.lines().count(), 602);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_uav_name_in_a_quadrotor_document_names_the_field() {
    let server = Server::default().await;
    let refused = |body: Value| {
        let server = &server;
        async move {
            let response = server.post("/v1/simulations", &body.to_string()).await;
            problem(response, StatusCode::UNPROCESSABLE_ENTITY, &kind("invalid-scenario")).await
        }
    };
    let body = refused(json!({"preset": "quadrotor", "initial": {"V": 1.0}})).await;
    assert_eq!(body["field"], "/initial/V");
    assert!(body["detail"].as_str().unwrap().contains("v_x, v_y, v_z"), "{body}");
    let body = refused(json!({"plant": {"name": "ship"}})).await;
    assert_eq!(body["field"], "/plant/name");
    assert!(body["detail"].as_str().unwrap().contains("uav, quadrotor"), "{body}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_quadrotor_campaign_completes_with_its_channels() {
    let server = Server::default().await;
    let spec = json!({
        "scenario": {"preset": "quadrotor", "duration": 2},
        "variations": [{"path": "/plant/mass", "values": [0.027, 0.032]}],
    });
    let id = create(&server, &spec.to_string()).await;
    let body = wait_for(&server, &id, status_is("completed")).await;
    assert_eq!(body["aggregates"]["finished"], 2);
    assert_eq!(body["aggregates"]["completed"], 2);
    let iae = body["aggregates"]["iae"].as_object().unwrap();
    assert_eq!(iae.keys().collect::<Vec<_>>(), ["v_x", "v_y", "v_z"]);
    for case in body["cases"].as_array().unwrap() {
        let rms = case["metrics"]["rms_error"]["v_z"].as_f64().unwrap();
        assert!(rms.is_finite() && rms < 0.05, "case {}: RMS e_v_z {rms}", case["index"]);
    }
    let csv = common::campaign_csv(&server, &id).await.text().await.unwrap();
    assert!(csv.lines().next().unwrap().contains(r#""rms_error_v_z""#), "{csv}");
    let plot = server.get(&format!("/v1/campaigns/{id}/plot?metric=rms_error.v_z")).await;
    let status = plot.status();
    assert_eq!(status, StatusCode::OK, "{}", plot.text().await.unwrap());
    let plot = server.get(&format!("/v1/campaigns/{id}/plot?metric=rms_error.v_z")).await;
    assert!(plot.text().await.unwrap().contains("v_z"));
    let refused = server.get(&format!("/v1/campaigns/{id}/plot?metric=rms_error.chi")).await;
    problem(refused, StatusCode::UNPROCESSABLE_ENTITY, &kind("invalid-parameter")).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_quadrotor_campaigns_success_bounds_are_its_channels() {
    let server = Server::default().await;
    let spec = |bounds: Value| {
        json!({"scenario": {"preset": "quadrotor", "duration": 2}, "success": {"max_rms_error": bounds}}).to_string()
    };
    let id = create(&server, &spec(json!({"v_x": 1.0, "v_y": 1.0, "v_z": 1e-9}))).await;
    let body = wait_for(&server, &id, status_is("completed")).await;
    assert_eq!(body["spec"]["success"]["max_rms_error"]["v_z"], 1e-9, "the spec as posted");
    assert_eq!(body["cases"][0]["success"], false, "RMS e_v_z above 1 nm/s");
    let response = server.post("/v1/campaigns", &spec(json!({"V": 1.0, "gamma": 1.0, "chi": 1.0}))).await;
    let body = problem(response, StatusCode::UNPROCESSABLE_ENTITY, &kind("invalid-campaign")).await;
    assert_eq!(body["field"], "/success/max_rms_error", "{body}");
    assert!(
        body["detail"].as_str().unwrap().contains("unknown field `V`, expected one of `v_x`, `v_y`, `v_z`"),
        "{body}"
    );
}

/// `plants/quadrotor.json`: the quadrotor as a plant document.
fn quadrotor_document() -> Value {
    serde_json::from_str(include_str!("../../plants/quadrotor.json")).unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_plant_document_flies_through_runs_and_campaigns_and_a_bad_one_names_its_field() {
    let server = Server::default().await;
    let document = json!({"preset": "quadrotor", "plant": quadrotor_document(), "output_interval": 0.1});
    let response = server.post("/v1/simulations", &document.to_string()).await;
    assert_eq!(response.status(), StatusCode::OK);
    let served: Value = response.json().await.unwrap();
    let scenario = Scenario::from_value(document).unwrap();
    let expected = with_channels(scenario.plant.channels(), || serde_json::to_value(ftc::simulate(&scenario)).unwrap());
    assert_eq!(served, expected, "the core's run bit for bit");
    assert_eq!((&served["plant"], &served["status"]), (&json!("quadrotor-equations"), &json!("completed")));
    // As the native quadrotor flies it: the metrics agree to 1e-12 relative.
    let native: Value = server
        .post("/v1/simulations", &json!({"preset": "quadrotor", "output_interval": 0.1}).to_string())
        .await
        .json()
        .await
        .unwrap();
    for state in ["v_x", "v_y", "v_z"] {
        let (a, b) = (
            served["metrics"]["rms_error"][state].as_f64().unwrap(),
            native["metrics"]["rms_error"][state].as_f64().unwrap(),
        );
        assert!((a - b).abs() <= 1e-12 * b, "RMS e_{state}: {a} as equations, {b} native");
    }

    // A campaign over the document's own parameter.
    let spec = json!({
        "scenario": {"preset": "quadrotor", "plant": quadrotor_document(), "duration": 2},
        "variations": [{"path": "/plant/parameters/mass", "values": [0.027, 0.032]}],
    });
    let id = create(&server, &spec.to_string()).await;
    let body = wait_for(&server, &id, status_is("completed")).await;
    assert_eq!(body["aggregates"]["completed"], 2, "{body}");
    let iae = body["aggregates"]["iae"].as_object().unwrap();
    assert_eq!(iae.keys().collect::<Vec<_>>(), ["v_x", "v_y", "v_z"]);

    // A misspelt name in `f`: 422 with the pointer into the document, nothing run.
    let mut bad = quadrotor_document();
    bad["f"]["v_x"] = json!("T/mas*sin(theta)*cos(phi) - v_x*(k_xy/mass)");
    let response = server.post("/v1/simulations", &json!({"plant": bad}).to_string()).await;
    let body = problem(response, StatusCode::UNPROCESSABLE_ENTITY, &kind("invalid-scenario")).await;
    assert_eq!(body["field"], "/plant/f/v_x", "{body}");
    assert!(body["detail"].as_str().unwrap().contains("did you mean `mass`?"), "{body}");
    // A plant of one state: the engine flies three.
    let bad = json!({
        "name": "tank",
        "states": [{"name": "h", "initial": 1}],
        "actuators": [{"name": "q", "trim": 0.5}],
        "f": {"h": "q - 0.5*h"},
    });
    let response = server.post("/v1/campaigns", &json!({"scenario": {"plant": bad}}).to_string()).await;
    let body = problem(response, StatusCode::UNPROCESSABLE_ENTITY, &kind("invalid-campaign")).await;
    assert_eq!(body["field"], "/scenario/plant/states", "{body}");
}
