//! `ftc-api`: serve the HTTP API, or print its OpenAPI document.

use std::io::Write;

use clap::{Parser, Subcommand};

use ftc_api::campaigns::fleet::{run_worker, WorkerArgs};
use ftc_api::telemetry::{self, LogFormat};
use ftc_api::Config;

#[derive(Parser)]
#[command(
    name = "ftc-api",
    version,
    about = "HTTP service: run the fault-tolerant control scenarios over REST (OpenAPI at /openapi.json, Swagger UI at /docs)"
)]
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
    /// Run campaign cases for a service started with `--nats`: pull batches from the fleet's
    /// work queue on this machine's cores until stopped (SIGINT/SIGTERM).
    Worker(WorkerArgs),
}

#[tokio::main]
async fn main() -> std::process::ExitCode {
    match run().await {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ftc-api: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

async fn run() -> std::io::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Some(Command::Openapi) => {
            print!("{}", ftc_api::openapi::to_yaml(&ftc_api::openapi()));
            return Ok(());
        }
        Some(Command::Worker(args)) => {
            telemetry::init(cli.log_format);
            return run_worker(args, telemetry::shutdown_signal()).await;
        }
        None => {}
    }
    telemetry::init(cli.log_format);
    // Ready before listening: the store opened and checked, with --nats the fleet connected;
    // a damaged store, an unreachable server or wrong credentials end here, before `listening on`.
    let state = ftc_api::app::ready(cli.config.clone()).await?;
    let listener = tokio::net::TcpListener::bind(cli.config.addr).await?;
    let addr = listener.local_addr()?;
    // The first line of standard output names the address, for scripts that start the server on port 0.
    println!("listening on http://{addr}");
    std::io::stdout().flush()?;
    tracing::info!(%addr, workers = cli.config.workers, queue = cli.config.queue, nats = cli.config.nats, "serving; API docs at /docs");
    ftc_api::app::serve_state(listener, state, telemetry::shutdown_signal()).await
}
