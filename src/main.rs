//! `ftc`: run the paper's scenario and variations of it from the command line.

mod cli;

use clap::Parser;

fn main() -> std::process::ExitCode {
    cli::Cli::parse().run()
}
