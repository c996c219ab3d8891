//! The plant's channel names on the wire, pinned byte for byte: a full result of every
//! preset (JSON, CSV, Arrow) and a seeded campaign (JSON and CSV), against the bytes in
//! `tests/fixtures/channels/` written before the channels became a type (`ftc::channels`).
//! `FTC_WRITE_FIXTURES=1` writes the files instead of comparing (only when the bytes are
//! meant to move).

use std::path::{Path, PathBuf};
use std::process::Command;

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/channels")
}

/// Runs `ftc ARGS -o FILE` and compares FILE with the fixture of that name.
fn pinned(name: &str, args: &[&str]) {
    let out = std::env::temp_dir().join(format!("ftc-channel-fixtures-{}-{name}", std::process::id()));
    let run = Command::new(env!("CARGO_BIN_EXE_ftc")).args(args).arg("-o").arg(&out).output().unwrap();
    assert!(run.status.success(), "ftc {args:?}: {}", String::from_utf8_lossy(&run.stderr));
    let bytes = std::fs::read(&out).unwrap();
    std::fs::remove_file(&out).unwrap();
    let fixture = fixtures().join(name);
    if std::env::var_os("FTC_WRITE_FIXTURES").is_some() {
        std::fs::write(&fixture, &bytes).unwrap();
        return;
    }
    let expected = std::fs::read(&fixture).unwrap();
    if bytes != expected {
        let at = bytes.iter().zip(&expected).position(|(a, b)| a != b).unwrap_or(bytes.len().min(expected.len()));
        let around = |b: &[u8]| String::from_utf8_lossy(&b[at.saturating_sub(80)..(at + 80).min(b.len())]).into_owned();
        panic!(
            "{name} moved at byte {at} ({} bytes, fixture {}):\n  now:     {}\n  fixture: {}",
            bytes.len(),
            expected.len(),
            around(&bytes),
            around(&expected)
        );
    }
}

#[test]
fn every_preset_in_every_format_keeps_its_bytes() {
    for preset in ["paper", "paper-sampled", "paper-sampled-bounded", "nominal", "robust"] {
        for format in ["json", "csv", "arrow"] {
            let args = ["simulate", "--preset", preset, "--output-interval", "0.5", "--format", format];
            pinned(&format!("{preset}.{format}"), &args);
        }
    }
}

#[test]
fn a_seeded_campaign_keeps_its_bytes() {
    let spec = fixtures().join("campaign.json");
    let spec = spec.to_str().unwrap();
    pinned("campaign.out.json", &["campaign", "--spec", spec, "--quiet", "--threads", "2"]);
    pinned("campaign.out.csv", &["campaign", "--spec", spec, "--quiet", "--threads", "2", "--format", "csv"]);
}
