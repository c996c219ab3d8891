//! A real server on an ephemeral loopback port, and a client for it.

#![allow(dead_code)] // each test binary uses a part of this module

pub mod fleet;
pub mod hostile;
pub mod postgres;

use std::time::{Duration, Instant};

use reqwest::{Response, StatusCode};
use serde_json::Value;
use tokio::net::TcpListener;
use tokio::sync::oneshot;

pub use ftc_api::Config;

/// A server started with [`ftc_api::serve`], stopped (gracefully) on drop.
pub struct Server {
    pub base: String,
    pub client: reqwest::Client,
    stop: Option<oneshot::Sender<()>>,
    served: Option<tokio::task::JoinHandle<std::io::Result<()>>>,
    /// The campaign store of a server started with the default data dir.
    _data: Option<tempfile::TempDir>,
}

impl Server {
    /// Starts the service with `config` (its address is ignored: 127.0.0.1, port 0). With
    /// the default data dir the campaigns go to a fresh temporary directory, so that tests
    /// running in parallel never share a store; an explicit data dir is used as given.
    pub async fn start(mut config: Config) -> Self {
        let data = (config.data_dir == Config::default().data_dir)
            .then(|| tempfile::tempdir().expect("a temporary directory"));
        if let Some(dir) = &data {
            config.data_dir = dir.path().to_owned();
        }
        let listener = TcpListener::bind("127.0.0.1:0").await.expect("binding a loopback port");
        let base = format!("http://{}", listener.local_addr().unwrap());
        let (stop, stopped) = oneshot::channel::<()>();
        let served = tokio::spawn(ftc_api::serve(listener, config, async {
            stopped.await.ok();
        }));
        let client = reqwest::Client::builder().timeout(Duration::from_secs(120)).build().unwrap();
        let server = Self { base, client, stop: Some(stop), served: Some(served), _data: data };
        server.until_serving().await
    }

    /// A client of the service of another process, listening at `base`.
    pub fn at(base: String) -> Self {
        let client = reqwest::Client::builder().timeout(Duration::from_secs(120)).build().unwrap();
        Self { base, client, stop: None, served: None, _data: None }
    }

    /// Waits until the service answers (with `--nats` it sets up the fleet first); panics
    /// with the service's error when it ended instead.
    async fn until_serving(mut self) -> Self {
        let deadline = Instant::now() + Duration::from_secs(30);
        loop {
            let answered = self.client.get(self.url("/v1/health")).timeout(Duration::from_secs(30)).send().await;
            if answered.is_ok() {
                return self;
            }
            if self.served.as_ref().is_some_and(|served| served.is_finished()) {
                let ended = self.served.take().unwrap().await;
                panic!("the service ended before serving: {ended:?}");
            }
            assert!(Instant::now() < deadline, "the service did not answer /v1/health within 30 s: {answered:?}");
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }

    /// Shuts the server down gracefully and waits until it has stopped (campaigns included).
    pub async fn shutdown(mut self) {
        self.stop.take().expect("running").send(()).ok();
        self.served.take().expect("running").await.expect("the server task").expect("the server stops cleanly");
    }

    /// The service with its default settings.
    pub async fn default() -> Self {
        Self::start(Config::default()).await
    }

    pub fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    pub async fn get(&self, path: &str) -> Response {
        self.client.get(self.url(path)).send().await.expect("GET")
    }

    /// POSTs `body` as JSON text.
    pub async fn post(&self, path: &str, body: &str) -> Response {
        self.post_with(path, body, "application/json", None).await
    }

    pub async fn post_with(&self, path: &str, body: &str, content_type: &str, accept: Option<&str>) -> Response {
        let mut request = self.client.post(self.url(path)).header("content-type", content_type).body(body.to_owned());
        if let Some(accept) = accept {
            request = request.header("accept", accept);
        }
        request.send().await.expect("POST")
    }

    /// Polls `/v1/health` until `n` computations are in flight (at most 30 s).
    pub async fn wait_in_flight(&self, n: u64) {
        for _ in 0..3000 {
            let health: Value = self.get("/v1/health").await.json().await.unwrap();
            if health["in_flight"] == n {
                return;
            }
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
        panic!("never saw {n} computations in flight");
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        if let Some(stop) = self.stop.take() {
            stop.send(()).ok();
        }
    }
}

/// Asserts an `application/problem+json` answer with `status` and the problem `type`, and returns it.
/// The server-sent events at `path` (a job's `events`): `(event, data)` in order, read
/// until the server closes the stream.
pub async fn events(server: &Server, path: &str) -> Vec<(String, Value)> {
    let response = server.get(path).await;
    assert_eq!(response.status(), StatusCode::OK);
    assert_eq!(response.headers()["content-type"], "text/event-stream");
    let text = response.text().await.unwrap();
    text.split("\n\n")
        .filter_map(|block| {
            let field = |name: &str| block.lines().find_map(|l| l.strip_prefix(name)).map(str::trim);
            Some((field("event:")?.to_owned(), serde_json::from_str(field("data:")?).unwrap()))
        })
        .collect()
}

/// The `done` of every event but the last, each a `progress` event of a queued or running job.
pub fn progress_done(events: &[(String, Value)]) -> Vec<u64> {
    events[..events.len() - 1]
        .iter()
        .map(|(name, data)| {
            assert_eq!(name, "progress");
            assert!(data["status"] == "queued" || data["status"] == "running", "{data}");
            data["progress"]["done"].as_u64().unwrap()
        })
        .collect()
}

pub async fn problem(response: Response, status: StatusCode, kind: &str) -> Value {
    assert_eq!(response.status(), status, "status of {}", response.url());
    let content_type = response.headers()["content-type"].to_str().unwrap().to_owned();
    assert_eq!(content_type, "application/problem+json");
    let body: Value = response.json().await.unwrap();
    assert_eq!(body["type"], kind, "{body}");
    assert_eq!(body["status"], status.as_u16(), "{body}");
    assert!(body["title"].as_str().is_some_and(|t| !t.is_empty()), "{body}");
    assert!(body["detail"].as_str().is_some_and(|d| !d.is_empty()), "{body}");
    body
}

/// The problem `type` of the service's own errors.
pub fn kind(slug: &str) -> String {
    format!("urn:ftc:problem:{slug}")
}

/// The texts of an SVG document, in document order (the first is the figure's title);
/// panics unless it parses as XML with an `<svg>` root.
pub fn svg_texts(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).expect("well-formed SVG");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or_default().trim().to_owned())
        .collect()
}

/// POSTs a campaign, checks the 202 and its Location, and returns the campaign's id.
pub async fn create(server: &Server, spec: &str) -> String {
    let response = server.post("/v1/campaigns", spec).await;
    assert_eq!(response.status(), StatusCode::ACCEPTED);
    let location = response.headers()["location"].to_str().unwrap().to_owned();
    let body: Value = response.json().await.unwrap();
    let id = body["id"].as_str().unwrap().to_owned();
    assert_eq!(location, format!("/v1/campaigns/{id}"));
    assert_eq!(body["status"], "queued");
    assert_eq!(body["progress"]["done"], 0);
    id
}

/// POSTs campaign `spec` to the service at `base` with `client` and returns its id (for
/// the benches, which time their own requests).
pub async fn post_campaign(client: &reqwest::Client, base: &str, spec: &str) -> String {
    let created: Value = client
        .post(format!("{base}/v1/campaigns"))
        .header("content-type", "application/json")
        .body(spec.to_owned())
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    created["id"].as_str().expect("created").to_owned()
}

/// `GET /v1/campaigns/{id}` as CSV.
pub async fn campaign_csv(server: &Server, id: &str) -> Response {
    server.client.get(server.url(&format!("/v1/campaigns/{id}"))).header("accept", "text/csv").send().await.unwrap()
}

pub async fn campaign(server: &Server, id: &str) -> Value {
    let response = server.get(&format!("/v1/campaigns/{id}?limit=1000")).await;
    assert_eq!(response.status(), StatusCode::OK);
    response.json().await.unwrap()
}

/// Polls the campaign every 10 ms until `until` holds (at most 60 s).
pub async fn wait_for(server: &Server, id: &str, until: impl Fn(&Value) -> bool) -> Value {
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let body = campaign(server, id).await;
        if until(&body) {
            return body;
        }
        assert!(Instant::now() < deadline, "the campaign never got there: {}", body["progress"]);
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
}

pub fn status_is(status: &'static str) -> impl Fn(&Value) -> bool {
    move |body| body["status"] == status
}
