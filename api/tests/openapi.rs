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
