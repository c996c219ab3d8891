//! `docs/reference.md`, the names other programs rely on, generated from the code's own
//! tables: the result signals (`ftc::result::SIGNALS`), the `ftc` command tree (clap's own
//! help of every subcommand), the scenario document, the result, the metrics and the
//! endpoints (the OpenAPI document `openapi.yaml`, which `api/tests/openapi.rs` keeps equal
//! to what `ftc_api::openapi()` generates) and the FMU variables (the model descriptions
//! in `tests/fixtures/channels/`, which `fmu/packager/tests/channel_fixtures.rs` keeps
//! equal to what the packager writes from the runtime's variable tables).
//!
//! The test fails when the committed file differs from what it generates;
//! `FTC_BLESS=1 cargo test --release -p ftc --test reference` writes it instead.

use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

use ftc::result::SIGNALS;
use yaml_serde::Value;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A table cell: one line, pipes escaped, rustdoc links as plain code.
fn cell(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ").replace('|', "\\|").replace("[`", "`").replace("`]", "`")
}

fn get<'a>(value: &'a Value, key: &str) -> Option<&'a Value> {
    value.as_mapping().and_then(|m| m.get(key))
}

fn text<'a>(value: &'a Value, key: &str) -> &'a str {
    get(value, key).and_then(Value::as_str).unwrap_or("")
}

/// The OpenAPI document and what its schemas say.
struct OpenApi {
    doc: Value,
}

impl OpenApi {
    fn load() -> Self {
        let yaml = std::fs::read_to_string(root().join("openapi.yaml")).expect("openapi.yaml at the top level");
        Self { doc: yaml_serde::from_str(&yaml).expect("openapi.yaml is YAML") }
    }

    fn schema(&self, name: &str) -> &Value {
        self.find(name).unwrap_or_else(|| panic!("schema {name} in openapi.yaml"))
    }

    fn find(&self, name: &str) -> Option<&Value> {
        get(&self.doc, "components").and_then(|c| get(c, "schemas")).and_then(|s| get(s, name))
    }

    /// The schema a `$ref` names, or the schema itself.
    fn resolve<'a>(&'a self, schema: &'a Value) -> (&'a Value, Option<&'a str>) {
        match get(schema, "$ref").and_then(Value::as_str) {
            Some(reference) => {
                // A name the document does not define (utoipa's `f64` of a generic) is a leaf.
                let name = reference.rsplit('/').next().unwrap();
                (self.find(name).unwrap_or(schema), Some(name))
            }
            None => (schema, None),
        }
    }

    /// A short type: `number`, `string: a | b`, `[number]`, `Signal`, `number or null`.
    fn type_of(&self, schema: &Value) -> String {
        if let Some(one_of) = get(schema, "oneOf").and_then(Value::as_sequence) {
            return one_of.iter().map(|s| self.type_of(s)).collect::<Vec<_>>().join(" or ");
        }
        let (resolved, name) = self.resolve(schema);
        if let Some(values) = get(resolved, "enum").and_then(Value::as_sequence) {
            let values: Vec<_> = values.iter().filter_map(Value::as_str).map(|v| format!("`{v}`")).collect();
            return values.join(", ");
        }
        if get(resolved, "anyOf").is_some() {
            // One object per plant (`plant_fields`).
            return "object".into();
        }
        if let Some(name) = name {
            if name == "f64" {
                return "number".into();
            }
            if get(resolved, "properties").is_none() || name == "Signal" {
                return name.to_owned();
            }
            return "object".into();
        }
        match get(resolved, "type") {
            Some(Value::String(t)) if t == "array" => {
                let items = get(resolved, "items").map(|i| self.type_of(i)).unwrap_or_default();
                match get(resolved, "maxItems").and_then(Value::as_u64) {
                    Some(n) => format!("[{items}; {n}]"),
                    None => format!("[{items}]"),
                }
            }
            Some(Value::String(t)) => t.clone(),
            Some(Value::Sequence(ts)) => ts.iter().filter_map(Value::as_str).collect::<Vec<_>>().join(" or "),
            _ if get(resolved, "oneOf").is_some() => self.type_of(resolved),
            _ => "object".into(),
        }
    }

    /// One row per field under `pointer`, depth first, with type, default and description;
    /// a signal or an enumeration is a leaf.
    fn fields(&self, schema: &Value, pointer: &str, rows: &mut Vec<[String; 4]>) {
        let (resolved, _) = self.resolve(schema);
        if let Some(variants) = get(resolved, "anyOf").and_then(Value::as_sequence) {
            return self.plant_fields(variants, pointer, rows);
        }
        let Some(properties) = get(resolved, "properties").and_then(Value::as_mapping) else { return };
        for (name, property) in properties {
            let name = name.as_str().unwrap();
            let path = format!("{pointer}/{name}");
            let (target, target_name) = self.resolve(property);
            let description = match text(property, "description") {
                "" => text(target, "description"),
                own => own,
            };
            let default = get(property, "default").or_else(|| get(target, "default")).map(|d| {
                let json =
                    serde_json::to_string(&yaml_serde::from_value::<serde_json::Value>(d.clone()).unwrap()).unwrap();
                format!("`{json}`")
            });
            rows.push([
                format!("`{path}`"),
                cell(&self.type_of(property)),
                default.unwrap_or_default(),
                cell(description),
            ]);
            let nullable = get(property, "oneOf").and_then(Value::as_sequence).and_then(|v| v.first());
            if target_name != Some("Signal") {
                self.fields(nullable.unwrap_or(property), &path, rows);
            }
        }
    }
}

impl OpenApi {
    /// The rows of an `anyOf` one object per plant (titled by its name): a row every plant
    /// shares once, any other with its plant's name before its meaning.
    fn plant_fields(&self, variants: &[Value], pointer: &str, rows: &mut Vec<[String; 4]>) {
        let plants: Vec<(&str, Vec<[String; 4]>)> = variants
            .iter()
            .filter(|variant| !text(variant, "title").is_empty())
            .map(|variant| {
                let mut fields = Vec::new();
                self.fields(variant, pointer, &mut fields);
                (text(variant, "title"), fields)
            })
            .collect();
        for (plant, fields) in &plants {
            for row in fields {
                let mut row = row.clone();
                if !plants.iter().all(|(_, other)| other.contains(&row)) {
                    row[3] = cell(&format!("{plant}: {}", row[3]));
                }
                if !rows.contains(&row) {
                    rows.push(row);
                }
            }
        }
    }
}

fn table(out: &mut String, header: &[&str], rows: impl IntoIterator<Item = Vec<String>>) {
    writeln!(out, "| {} |", header.join(" | ")).unwrap();
    writeln!(out, "|{}", "---|".repeat(header.len())).unwrap();
    for row in rows {
        writeln!(out, "| {} |", row.join(" | ")).unwrap();
    }
    out.push('\n');
}

fn scenario_section(out: &mut String, api: &OpenApi) {
    let document = api.schema("ScenarioDocument");
    writeln!(out, "## Scenario document\n").unwrap();
    writeln!(out, "{}\n", cell(text(document, "description"))).unwrap();
    writeln!(
        out,
        "The same document for `ftc simulate --scenario`, `ftc plot`, campaigns (`scenario`) and \
         `POST /v1/simulations`. Fields by JSON Pointer (the pointer an error names); SI units, \
         radians for angles. A bad field is rejected with its pointer (exit status 2, HTTP 422).\n"
    )
    .unwrap();
    let mut rows = Vec::new();
    api.fields(document, "", &mut rows);
    table(out, &["field", "type", "default", "meaning"], rows.into_iter().map(Vec::from));
    let signal = api.schema("Signal");
    writeln!(out, "### Signal\n\n{}\n", cell(text(signal, "description"))).unwrap();
    let variants = get(signal, "oneOf").and_then(Value::as_sequence).unwrap();
    let rows = variants.iter().map(|variant| {
        let (key, property) = get(variant, "properties").and_then(Value::as_mapping).unwrap().iter().next().unwrap();
        let mut fields = Vec::new();
        api.fields(property, "", &mut fields);
        let shape = match fields.is_empty() {
            true => api.type_of(property),
            false => fields
                .iter()
                .map(|f| f[0].trim_matches('`').trim_start_matches('/').to_owned())
                .collect::<Vec<_>>()
                .join(", "),
        };
        vec![format!("`{{\"{}\": ...}}`", key.as_str().unwrap()), cell(&shape), cell(text(variant, "description"))]
    });
    table(out, &["form", "value", "meaning"], rows);
}

fn result_section(out: &mut String, api: &OpenApi) {
    writeln!(out, "## Result\n").unwrap();
    let result = api.schema("SimResult");
    writeln!(out, "{} As JSON (`ftc simulate`, `POST /v1/simulations`):\n", cell(text(result, "description"))).unwrap();
    let mut rows = Vec::new();
    api.fields(result, "", &mut rows);
    rows.retain(|row| {
        !row[0].starts_with("`/metrics/") && !row[0].starts_with("`/signals/") && !row[0].starts_with("`/units/")
    });
    table(out, &["field", "type", "meaning"], rows.into_iter().map(|r| vec![r[0].clone(), r[1].clone(), r[3].clone()]));
    writeln!(out, "### Signals\n").unwrap();
    writeln!(
        out,
        "`signals` and `units` hold these {} signals, in this order (`ftc::result::SIGNALS`); \
         the CSV has one header line `\"time\",` then the names below and one row per sample; \
         the Arrow IPC stream (`ftc simulate --format arrow`, `Accept: \
         application/vnd.apache.arrow.stream`) has the Float64 columns `time` and the names \
         below, each field's metadata `unit`, the schema's metadata `units`, and the run's \
         `status`, `metrics`, `solver_stats` (`diverged_at`, `message` when diverged) as JSON \
         text in the custom metadata of the last batch.\n",
        SIGNALS.len()
    )
    .unwrap();
    let rows = SIGNALS
        .iter()
        .map(|(name, unit, description)| vec![format!("`{name}`"), format!("`{unit}`"), cell(description)]);
    table(out, &["signal", "unit", "meaning"], rows);
    writeln!(
        out,
        "CSV header: `\"time\",{}`\n",
        SIGNALS.iter().map(|(n, ..)| format!("\"{n}\"")).collect::<Vec<_>>().join(",")
    )
    .unwrap();
    writeln!(out, "### Metrics\n").unwrap();
    let metrics = api.schema("Metrics");
    writeln!(out, "{} Under `metrics`:\n", cell(text(metrics, "description"))).unwrap();
    let mut rows = Vec::new();
    api.fields(metrics, "/metrics", &mut rows);
    table(out, &["field", "type", "meaning"], rows.into_iter().map(|r| vec![r[0].clone(), r[1].clone(), r[3].clone()]));
}

fn endpoints_section(out: &mut String, api: &OpenApi) {
    writeln!(out, "## HTTP endpoints\n").unwrap();
    writeln!(
        out,
        "`cargo run --release -p ftc-api` serves them on 127.0.0.1:8080 (`--addr HOST:PORT` or \
         `FTC_ADDR`); the contract is `openapi.yaml`, served at `/openapi.json` with a Swagger UI \
         at `/docs`. Errors are `application/problem+json` naming the `field`. Details: \
         [service.md](service.md).\n"
    )
    .unwrap();
    let paths = get(&api.doc, "paths").and_then(Value::as_mapping).unwrap();
    let mut rows = Vec::new();
    for (path, operations) in paths {
        for (method, operation) in operations.as_mapping().unwrap() {
            let statuses: Vec<_> = get(operation, "responses")
                .and_then(Value::as_mapping)
                .unwrap()
                .keys()
                .filter_map(Value::as_str)
                .collect();
            let summary = text(operation, "summary").split("\n\n").next().unwrap();
            rows.push(vec![
                format!("`{} {}`", method.as_str().unwrap().to_uppercase(), path.as_str().unwrap()),
                cell(summary),
                statuses.join(", "),
            ]);
        }
    }
    table(out, &["endpoint", "what it does", "statuses"], rows);
}

fn ftc(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_ftc")).args(args).output().unwrap();
    assert!(out.status.success(), "ftc {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

fn cli_section(out: &mut String) {
    writeln!(out, "## The `ftc` command\n").unwrap();
    writeln!(out, "`cargo run --release --bin ftc -- COMMAND`, or `target/release/ftc COMMAND`. Exit status 0 when the command did its work (a diverged run is a result, `\"status\": \"diverged\"`), 2 on bad input or a failed write (the message names the field or the file).\n").unwrap();
    let top = ftc(&["--help"]);
    writeln!(out, "```text\n{top}```\n").unwrap();
    let commands: Vec<String> = top
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next().map(str::to_owned))
        .filter(|c| c != "help")
        .collect();
    assert!(commands.iter().any(|c| c == "simulate"), "{top}");
    for command in commands {
        writeln!(out, "### `ftc {command}`\n\n```text\n{}```\n", ftc(&[command.as_str(), "--help"])).unwrap();
    }
}

fn fmu_section(out: &mut String) {
    writeln!(out, "## FMU variables\n").unwrap();
    writeln!(
        out,
        "`cargo run --release -p ftc-fmu` writes `target/fmu/FtcController.fmu` and \
         `target/fmu/UavPlant.fmu` (FMI 2.0) and `target/fmu/fmi3/` (FMI 3.0); both interfaces \
         (Model Exchange, Co-Simulation) in each. The value reference is the row's position. \
         Parameters are fixed (`initial=\"exact\"`), inputs and outputs continuous; a value \
         outside `min`..`max` is refused with `fmi2Discard`. Details: [fmus.md](fmus.md).\n"
    )
    .unwrap();
    for model in ["UavPlant", "FtcController"] {
        let xml = std::fs::read_to_string(root().join(format!("tests/fixtures/channels/{model}.fmi2.xml"))).unwrap();
        let doc = roxmltree::Document::parse(&xml).unwrap();
        let description = doc.root_element().attribute("description").unwrap_or("");
        writeln!(out, "### `{model}`\n\n{}\n", cell(description)).unwrap();
        let rows = doc.descendants().filter(|n| n.has_tag_name("ScalarVariable")).map(|v| {
            let ty = v.children().find(|c| c.is_element()).unwrap();
            let range = match (ty.attribute("min"), ty.attribute("max")) {
                (None, None) => String::new(),
                (min, max) => format!("{}..{}", min.unwrap_or(""), max.unwrap_or("")),
            };
            vec![
                format!("`{}`", v.attribute("name").unwrap()),
                v.attribute("causality").unwrap_or("local").to_owned(),
                ty.tag_name().name().to_owned(),
                ty.attribute("unit").unwrap_or("").to_owned(),
                ty.attribute("start").unwrap_or("").to_owned(),
                range,
                cell(v.attribute("description").unwrap_or("")),
            ]
        });
        table(out, &["variable", "causality", "type", "unit", "start", "range", "meaning"], rows);
        let fmi3 = std::fs::read_to_string(root().join(format!("tests/fixtures/channels/{model}.fmi3.xml"))).unwrap();
        let fmi3 = roxmltree::Document::parse(&fmi3).unwrap();
        let names = |d: &roxmltree::Document| -> Vec<String> {
            d.descendants()
                .filter(|n| n.attribute("valueReference").is_some() && n.attribute("name").is_some())
                .map(|n| n.attribute("name").unwrap().to_owned())
                .collect()
        };
        let (two, three) = (names(&doc), names(&fmi3));
        let extra: Vec<_> = three.iter().filter(|n| !two.contains(n)).map(|n| format!("`{n}`")).collect();
        let missing: Vec<_> = two.iter().filter(|n| !three.contains(n)).collect();
        assert!(missing.is_empty(), "{model}: FMI 3.0 lacks {missing:?}");
        writeln!(
            out,
            "FMI 3.0: the same variables (`Float64`, `Int32`, `Boolean`){}.\n",
            match extra.is_empty() {
                true => String::new(),
                false => format!(", plus {}", extra.join(", ")),
            }
        )
        .unwrap();
    }
}

fn generate() -> String {
    let api = OpenApi::load();
    let mut out = String::new();
    writeln!(
        out,
        "# Reference: the names other programs rely on\n\n\
         Generated from the code's own tables by `tests/reference.rs` (do not edit by hand; \
         `FTC_BLESS=1 cargo test --release -p ftc --test reference` regenerates it, and the test \
         fails when this file drifts from the code). Keep these names: add beside them.\n\n\
         - [Scenario document](#scenario-document)\n- [Result](#result) (signals, CSV and Arrow \
         columns, metrics)\n- [HTTP endpoints](#http-endpoints)\n- [The `ftc` command](#the-ftc-command)\n\
         - [FMU variables](#fmu-variables)\n"
    )
    .unwrap();
    scenario_section(&mut out, &api);
    result_section(&mut out, &api);
    endpoints_section(&mut out, &api);
    cli_section(&mut out);
    fmu_section(&mut out);
    out.truncate(out.trim_end().len());
    out.push('\n');
    out
}

#[test]
fn reference_is_generated_from_the_code() {
    let path = root().join("docs/reference.md");
    let generated = generate();
    if std::env::var_os("FTC_BLESS").is_some() {
        std::fs::write(&path, &generated).unwrap();
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    if committed != generated {
        let line = generated.lines().zip(committed.lines()).position(|(a, b)| a != b).unwrap_or(0);
        panic!(
            "docs/reference.md is stale at line {}:\n  now:       {}\n  committed: {}\n\
             regenerate it with `FTC_BLESS=1 cargo test --release -p ftc --test reference`",
            line + 1,
            generated.lines().nth(line).unwrap_or(""),
            committed.lines().nth(line).unwrap_or("")
        );
    }
}
