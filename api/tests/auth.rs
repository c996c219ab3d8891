//! The optional API token: campaign mutations need `Authorization: Bearer TOKEN` (401
//! problem+json without it), reads stay open unless `--api-token-reads`.

mod common;

use common::{create, kind, problem, Config, Server};
use ftc_api::config::Secret;
use reqwest::StatusCode;

const SHORT: &str = r#"{"scenario": {"duration": 1}, "variations": [{"path": "/gains/zeta", "values": [40, 50]}]}"#;

fn with_token(reads: bool) -> Config {
    Config { api_token: Some(Secret("t0ken".to_owned())), api_token_reads: reads, ..Config::default() }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn campaign_mutations_need_the_token_and_reads_stay_open() {
    let server = Server::start(with_token(false)).await;
    let post = |token: Option<&'static str>| {
        let mut request =
            server.client.post(server.url("/v1/campaigns")).header("content-type", "application/json").body(SHORT);
        if let Some(token) = token {
            request = request.bearer_auth(token);
        }
        async move { request.send().await.expect("POST") }
    };
    let missing = post(None).await;
    assert_eq!(missing.headers()["www-authenticate"], "Bearer");
    let body = problem(missing, StatusCode::UNAUTHORIZED, &kind("unauthorized")).await;
    assert!(body["detail"].as_str().unwrap().contains("Authorization: Bearer"), "{body}");
    problem(post(Some("wrong")).await, StatusCode::UNAUTHORIZED, &kind("unauthorized")).await;
    let created = post(Some("t0ken")).await;
    assert_eq!(created.status(), StatusCode::ACCEPTED);
    let id = created.json::<serde_json::Value>().await.unwrap()["id"].as_str().unwrap().to_owned();

    assert_eq!(server.get(&format!("/v1/campaigns/{id}")).await.status(), StatusCode::OK, "reads are open");
    assert_eq!(server.get("/v1/campaigns").await.status(), StatusCode::OK);
    let single = server.post("/v1/simulations", r#"{"duration": 1, "output_interval": 1}"#).await;
    assert_eq!(single.status(), StatusCode::OK, "single runs change nothing and need no token");
    let delete = server.client.delete(server.url(&format!("/v1/campaigns/{id}"))).send().await.unwrap();
    problem(delete, StatusCode::UNAUTHORIZED, &kind("unauthorized")).await;
    let resume = server.client.post(server.url(&format!("/v1/campaigns/{id}/resume"))).send().await.unwrap();
    problem(resume, StatusCode::UNAUTHORIZED, &kind("unauthorized")).await;
    server.shutdown().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn with_token_reads_every_request_but_health_needs_it() {
    let server = Server::start(with_token(true)).await;
    problem(server.get("/v1/campaigns").await, StatusCode::UNAUTHORIZED, &kind("unauthorized")).await;
    problem(server.get("/v1/presets").await, StatusCode::UNAUTHORIZED, &kind("unauthorized")).await;
    assert_eq!(server.get("/v1/health").await.status(), StatusCode::OK);
    let listed = server.client.get(server.url("/v1/campaigns")).bearer_auth("t0ken").send().await.unwrap();
    assert_eq!(listed.status(), StatusCode::OK);
    server.shutdown().await;

    let open = Server::default().await;
    create(&open, SHORT).await; // no token configured: nothing asks for one
    open.shutdown().await;
}
