//! The channel names the service answers with, pinned byte for byte: `/v1/presets` and a
//! seeded campaign's aggregates and CSV listing (the store's metric columns; the
//! same CSV as `ftc campaign`), against
//! `tests/fixtures/channels/` written before the channels became a type (`ftc::channels`).
//! `FTC_WRITE_FIXTURES=1` writes the files instead of comparing.

mod common;

use std::path::Path;

use common::{create, status_is, wait_for, Server};

fn pinned(name: &str, text: &str) {
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/channels").join(name);
    if std::env::var_os("FTC_WRITE_FIXTURES").is_some() {
        std::fs::write(&fixture, text).unwrap();
        return;
    }
    assert_eq!(text, std::fs::read_to_string(&fixture).unwrap(), "{name} moved");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn presets_and_a_campaign_listing_keep_their_bytes() {
    let server = Server::default().await;
    pinned("service.presets.json", &server.get("/v1/presets").await.text().await.unwrap());

    let spec =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/channels/campaign.json"))
            .unwrap();
    let id = create(&server, &spec).await;
    let detail = wait_for(&server, &id, status_is("completed")).await;
    pinned("service.campaign.aggregates.json", &serde_json::to_string_pretty(&detail["aggregates"]).unwrap());
    let csv = server
        .client
        .get(server.url(&format!("/v1/campaigns/{id}")))
        .header("accept", "text/csv")
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    pinned("campaign.out.csv", &csv);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_channels_are_served_with_their_names_and_units() {
    let server = Server::default().await;
    let channels: serde_json::Value = server.get("/v1/channels").await.json().await.unwrap();
    let field = |kind: &str, key: &str| -> Vec<String> {
        channels[kind].as_array().unwrap().iter().map(|c| c[key].as_str().unwrap().to_owned()).collect()
    };
    assert_eq!(field("states", "name"), ["V", "gamma", "chi"]);
    assert_eq!(field("states", "unit"), ["m/s", "rad", "rad"]);
    assert_eq!(field("states", "symbol"), ["V", "γ", "χ"]);
    assert_eq!(field("actuators", "name"), ["T", "n", "mu"]);
    assert_eq!(field("actuators", "unit"), ["N", "1", "rad"]);
    assert_eq!(field("actuators", "description"), ["Thrust", "Load factor", "Bank angle"]);
}
