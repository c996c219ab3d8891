//! `ftc-api`: serve the HTTP API, or print its OpenAPI document.

use std::io::Write;

use clap::{Parser, Subcommand};

use ftc_api::telemetry::{self, LogFormat};
use ftc_api::Config;

#[derive(Parser)]
#[command(name = "ftc-api", version, about = "HTTP service: run the fault-tolerant control scenarios over REST (OpenAPI at /openapi.json, Swagger UI at /docs)")]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    config: Config,
    /// Log lines as text or as JSON.
    #[arg(long, value_enum, env = "FTC_LOG_FORMAT", default_value = "text")]
    log_format: LogFormat,
}

#[derive(Subcommand)]
enum Command {
    /// Print the OpenAPI document as YAML (the content of openapi.yaml).
    Openapi,
}

#[tokio::main]
async fn main() -> std::io::Result<()> {
    let cli = Cli::parse();
    if let Some(Command::Openapi) = cli.command {
        print!("{}", ftc_api::openapi::to_yaml(&ftc_api::openapi()));
        return Ok(());
    }
    telemetry::init(cli.log_format);
    let listener = tokio::net::TcpListener::bind(cli.config.addr).await?;
    let addr = listener.local_addr()?;
    // The first line of standard output names the address, for scripts that start the server on port 0.
    println!("listening on http://{addr}");
    std::io::stdout().flush()?;
    tracing::info!(%addr, workers = cli.config.workers, queue = cli.config.queue, "serving; API docs at /docs");
    ftc_api::serve(listener, cli.config, telemetry::shutdown_signal()).await
}
