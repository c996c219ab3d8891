//! The `ftc` command line.

use std::io::Write;
use std::process::{Command, Stdio};

fn ftc(args: &[&str], stdin: Option<&str>) -> (i32, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ftc"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    if let Some(text) = stdin {
        // A command refused for its arguments exits before it reads its input.
        match child.stdin.take().unwrap().write_all(text.as_bytes()) {
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
            written => written.unwrap(),
        }
    }
    drop(child.stdin.take());
    let out = child.wait_with_output().unwrap();
    (out.status.code().unwrap(), String::from_utf8(out.stdout).unwrap(), String::from_utf8(out.stderr).unwrap())
}

#[test]
fn simulate_prints_json() {
    let (code, out, err) = ftc(&["simulate", "--duration", "1", "--output-interval", "0.1"], None);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["status"], "completed");
    assert_eq!(v["time"].as_array().unwrap().len(), 11);
    assert_eq!(v["units"]["gamma"], "rad");
    assert_eq!(v["signals"]["V"][0], 300.0);
    assert!(v["metrics"]["rms_error"]["chi"].as_f64().unwrap() < 1e-3);
    assert!(err.contains("completed"));
}

#[test]
fn simulate_csv_from_stdin_scenario() {
    let doc = r#"{"duration": 0.5, "output_interval": 0.1, "controller": "baseline"}"#;
    let (code, out, err) = ftc(&["simulate", "--scenario", "-", "--format", "csv"], Some(doc));
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 7);
    assert!(lines[0].starts_with("\"time\",\"V\""));
    // The baseline has no estimate: sigma^ stays 1.
    let header: Vec<&str> = lines[0].split(',').collect();
    let col = header.iter().position(|h| *h == "\"sigma_hat_n\"").unwrap();
    assert_eq!(lines[6].split(',').nth(col).unwrap().parse::<f64>().unwrap(), 1.0);
}

#[test]
fn options_override_the_scenario_file() {
    let dir = std::env::temp_dir().join(format!("ftc-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("s.json");
    std::fs::write(&file, r#"{"duration": 5, "mode": "sampled", "comm_step": 0.01, "gains": {"m0": 0.2}}"#).unwrap();
    let (code, out, err) = ftc(
        &[
            "simulate",
            "--scenario",
            file.to_str().unwrap(),
            "--duration",
            "0.1",
            "--m-max",
            "0.3",
            "--output-interval",
            "0.01",
        ],
        None,
    );
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["time"].as_array().unwrap().len(), 11, "duration from the option, comm_step from the file");
    assert_eq!(v["signals"]["m"][0], 0.2);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn invalid_scenario_names_the_field_and_exits_2() {
    let (code, out, err) = ftc(&["simulate", "--step", "-1"], None);
    assert_eq!(code, 2);
    assert!(out.is_empty());
    assert!(err.contains("/step") && err.contains("> 0"), "{err}");
    let (code, _, err) = ftc(&["simulate", "--scenario", "-"], Some(r#"{"gains": {"P": [1, 2]}}"#));
    assert_eq!(code, 2);
    assert!(err.contains("/gains/P"), "{err}");
    let (code, _, err) = ftc(&["simulate", "--scenario", "/nonexistent/s.json"], None);
    assert_eq!(code, 2);
    assert!(err.contains("/nonexistent/s.json"), "{err}");
}

#[test]
fn plants_print_a_built_in_plant_as_equations() {
    let (code, out, err) = ftc(&["plants", "quadrotor", "--equations"], None);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out, include_str!("../plants/quadrotor.json"));
    let document =
        ftc::plant_document::PlantDocument::from_value(serde_json::from_str(&out).unwrap(), "/plant").unwrap();
    assert!(document.compile("/plant").is_ok(), "a document that compiles, to start from");
    let (code, out, _) = ftc(&["plants", "uav"], None);
    assert_eq!(code, 0);
    assert_eq!(
        serde_json::from_str::<serde_json::Value>(&out).unwrap()["name"],
        "uav",
        "without the flag: channels and parameters"
    );
    let (code, _, err) = ftc(&["plants", "--equations"], None);
    assert_eq!((code, err.trim()), (2, "ftc: --equations prints one plant: name it (`ftc plants uav --equations`)"));
    let (code, _, err) = ftc(&["plants", "moon", "--equations"], None);
    assert_eq!((code, err.trim()), (2, "ftc: unknown plant `moon`; built in: uav, quadrotor"));
}

#[test]
fn simulate_flies_the_plant_a_user_starts_from_the_printed_equations() {
    let (_, printed, _) = ftc(&["plants", "quadrotor", "--equations"], None);
    let mut plant: serde_json::Value = serde_json::from_str(&printed).unwrap();
    plant["name"] = "my-drone".into();
    plant["parameters"]["mass"] = 0.035.into();
    let scenario = serde_json::json!({"preset": "quadrotor", "plant": plant, "duration": 12});
    let (code, out, err) = ftc(&["simulate", "--scenario", "-"], Some(&scenario.to_string()));
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!((&v["plant"], &v["status"]), (&"my-drone".into(), &"completed".into()));
    assert!(v["metrics"]["rms_error"]["v_z"].as_f64().unwrap() < 5e-3, "{}", v["metrics"]);
    assert!(err.contains("e_v_z"), "the summary names the document's channels: {err}");
    plant["f"]["v_z"] = "T/mass*cos(theta)*cos(phi) - v_z*(k_z/mass) - g +".into();
    let bad = serde_json::json!({"plant": plant});
    let (code, _, err) = ftc(&["simulate", "--scenario", "-"], Some(&bad.to_string()));
    assert_eq!(code, 2);
    assert!(err.contains("/plant/f/v_z") && err.contains("syntax error at column"), "{err}");
}

#[test]
fn presets_list_and_show() {
    let (code, out, _) = ftc(&["presets"], None);
    assert_eq!(code, 0);
    assert!(out.lines().any(|l| l.starts_with("paper ")));
    assert!(out.lines().any(|l| l.starts_with("paper-sampled-bounded")));
    let (code, out, _) = ftc(&["presets", "paper-sampled-bounded"], None);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["gains"]["m_max"], 0.3);
    assert_eq!(v["mode"], "sampled");
    let (code, _, err) = ftc(&["presets", "moon"], None);
    assert_eq!(code, 2);
    assert!(err.contains("unknown preset"));
}

#[test]
fn campaign_prints_aggregates_and_cases() {
    let spec = r#"{"scenario": {"duration": 1}, "variations": [{"path": "/gains/zeta", "values": [30, 50]}, {"path": "/controller", "values": ["ftc", "baseline"]}]}"#;
    let (code, out, err) = ftc(&["campaign", "--spec", "-", "--quiet"], Some(spec));
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["total"], 4);
    assert_eq!(v["aggregates"]["finished"], 4);
    assert_eq!(v["cases"][3]["parameters"]["/controller"], "baseline");
    assert_eq!(v["cases"][3]["parameters"]["/gains/zeta"], 50);
    let (code, out, _) = ftc(&["campaign", "--spec", "-", "--quiet", "--format", "csv"], Some(spec));
    assert_eq!(code, 0);
    assert_eq!(out.lines().count(), 5);
    let (code, out, _) = ftc(&["campaign", "--spec", "-", "--quiet", "--shard", "1/3"], Some(spec));
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let indices: Vec<u64> = v["cases"].as_array().unwrap().iter().map(|c| c["index"].as_u64().unwrap()).collect();
    assert_eq!(indices, [1]);
    assert_eq!(v["aggregates"]["finished"], 1);
    let (code, _, err) = ftc(&["campaign", "--spec", "-", "--shard", "3/3"], Some(spec));
    assert_eq!(code, 2);
    assert!(err.contains("K/N"), "{err}");
    let (code, _, err) =
        ftc(&["campaign", "--spec", "-"], Some(r#"{"variations": [{"path": "/nope", "values": [1]}]}"#));
    assert_eq!(code, 2);
    assert!(err.contains("/variations/0/path"), "{err}");
}

#[test]
fn simulate_with_dopri5() {
    let (code, out, err) = ftc(&["simulate", "--solver", "dopri5", "--rtol", "1e-7", "--output-interval", "1"], None);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["time"].as_array().unwrap().len(), 61);
    let stats = &v["solver_stats"];
    let accepted = stats["accepted"].as_u64().unwrap();
    assert!(accepted > 1000 && accepted < 10_000, "{stats}");
    assert!(stats["max_step"].as_f64().unwrap() > 0.01, "{stats}");
    let (code, _, err) = ftc(&["simulate", "--solver", "dopri5", "--rtol", "2"], None);
    assert_ne!(code, 0);
    assert!(err.contains("/rtol"), "{err}");
}

#[test]
fn simulate_writes_an_arrow_stream() {
    use arrow_array::cast::AsArray;
    use arrow_array::types::Float64Type;

    let dir = std::env::temp_dir().join(format!("ftc-cli-arrow-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("paper.arrows");
    let (code, out, err) =
        ftc(&["simulate", "--duration", "2", "--format", "arrow", "--output", file.to_str().unwrap()], None);
    assert_eq!(code, 0, "{err}");
    assert!(out.is_empty() && err.contains("completed"));
    let (_, json, _) = ftc(&["simulate", "--duration", "2"], None);
    let json: serde_json::Value = serde_json::from_str(&json).unwrap();
    let reader = arrow_ipc::reader::StreamReader::try_new(std::fs::File::open(&file).unwrap(), None).unwrap();
    assert_eq!(reader.schema().field_with_name("V").unwrap().metadata()["unit"], "m/s");
    let batches: Vec<_> = reader.map(Result::unwrap).collect();
    let column = |name: &str| -> Vec<u64> {
        batches
            .iter()
            .flat_map(|b| {
                b.column_by_name(name)
                    .unwrap()
                    .as_primitive::<Float64Type>()
                    .values()
                    .iter()
                    .map(|v| v.to_bits())
                    .collect::<Vec<_>>()
            })
            .collect()
    };
    let expected = |values: &serde_json::Value| -> Vec<u64> {
        values.as_array().unwrap().iter().map(|v| v.as_f64().unwrap().to_bits()).collect()
    };
    assert!(column("time") == expected(&json["time"]), "time column");
    for (name, ..) in ftc::result::SIGNALS {
        assert!(
            column(name) == expected(&json["signals"][name]),
            "{name}: the Arrow column equals the JSON one bit for bit"
        );
    }
    std::fs::remove_dir_all(dir).unwrap();
}
