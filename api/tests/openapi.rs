//! The committed `openapi.yaml` is what the server serves, and the Swagger UI works offline.

mod common;

use common::Server;
use reqwest::StatusCode;
use serde_json::Value;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn committed_openapi_yaml_matches_the_served_document() {
    let server = Server::default().await;
    let response = server.get("/openapi.json").await;
    assert_eq!(response.status(), StatusCode::OK);
    let served: Value = response.json().await.unwrap();
    assert_eq!(served["openapi"], "3.1.0");
    let committed = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../openapi.yaml"))
        .expect("openapi.yaml at the top level");
    let committed: Value = yaml_serde::from_str(&committed).expect("openapi.yaml is YAML");
    assert!(
        served == committed,
        "openapi.yaml is stale; regenerate it with `cargo run -p ftc-api -- openapi > openapi.yaml`"
    );
    assert_eq!(served, serde_json::to_value(ftc_api::openapi()).unwrap(), "served as generated");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn swagger_ui_is_served_from_the_binary() {
    let server = Server::default().await;
    let response = server.get("/docs/").await;
    assert_eq!(response.status(), StatusCode::OK);
    let page = response.text().await.unwrap();
    assert!(page.contains("swagger-ui"), "{page}");
    for asset in ["/docs/swagger-ui.css", "/docs/swagger-ui-bundle.js", "/docs/swagger-initializer.js"] {
        let response = server.get(asset).await;
        assert_eq!(response.status(), StatusCode::OK, "{asset}");
        assert!(!response.bytes().await.unwrap().is_empty(), "{asset}");
    }
    let initializer = server.get("/docs/swagger-initializer.js").await.text().await.unwrap();
    assert!(initializer.contains("/openapi.json"), "the UI loads the service's document: {initializer}");
}

/// Every `$ref` string in `value`, depth first.
fn references<'a>(value: &'a Value, found: &mut Vec<&'a str>) {
    match value {
        Value::Object(map) => {
            for (key, value) in map {
                match (key.as_str(), value) {
                    ("$ref", Value::String(target)) => found.push(target),
                    _ => references(value, found),
                }
            }
        }
        Value::Array(items) => items.iter().for_each(|item| references(item, found)),
        _ => {}
    }
}

#[test]
fn every_reference_of_the_document_resolves() {
    let document = serde_json::to_value(ftc_api::openapi()).unwrap();
    let mut found = Vec::new();
    references(&document, &mut found);
    assert!(found.len() > 100, "the document refers to its components: {}", found.len());
    let components = document["components"]["schemas"].as_object().expect("components");
    let dangling: Vec<&str> = found
        .iter()
        .filter(|target| {
            let name = target.strip_prefix("#/components/schemas/").unwrap_or_else(|| panic!("{target}"));
            !components.contains_key(name)
        })
        .copied()
        .collect();
    assert!(dangling.is_empty(), "references to no component: {dangling:?}");
    // A channel container is named after what it holds (`PerState_f64`); a bare `PerState`
    // would be one of several containers under one name.
    for bare in ["PerState", "PerActuator"] {
        assert!(!components.contains_key(bare), "a component {bare} without its value type");
    }
}

/// The descriptions of `value` and everything in it, with their JSON Pointers.
fn descriptions<'a>(value: &'a Value, at: String, found: &mut Vec<(String, &'a str)>) {
    match value {
        Value::Object(map) => {
            for (key, item) in map {
                match (key.as_str(), item) {
                    ("description", Value::String(text)) => found.push((at.clone(), text)),
                    _ => descriptions(item, format!("{at}/{}", key.replace('~', "~0").replace('/', "~1")), found),
                }
            }
        }
        Value::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                descriptions(item, format!("{at}/{i}"), found);
            }
        }
        _ => {}
    }
}

/// The doc comments the contract is made of read as prose there: no Rust intra-doc link
/// (`[`crate::fdi`]`, `[`MU_MAX`]`), which a reader of the contract cannot follow.
#[test]
fn no_description_carries_a_rust_doc_link() {
    let document = serde_json::to_value(ftc_api::openapi()).unwrap();
    let mut found = Vec::new();
    descriptions(&document, String::new(), &mut found);
    assert!(found.len() > 300, "the document's descriptions: {}", found.len());
    let links: Vec<_> = found.iter().filter(|(_, text)| text.contains("[`")).collect();
    assert!(links.is_empty(), "descriptions with a Rust doc link: {links:#?}");
}
