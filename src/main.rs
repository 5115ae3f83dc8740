//! The `sphflume` command line: parse the arguments, then hand the subcommand to its module in [`cli`].

#![deny(unsafe_code)]

mod cli;

use clap::Parser;
use cli::args::{BenchCommand, ChartCommand, Cli, Command};
use std::process::ExitCode;

fn main() -> ExitCode {
    match Cli::parse().command {
        Command::Run(a) => cli::run::run(a),
        Command::Serve(a) => cli::serve::serve(a),
        Command::Replay(a) => cli::replay::replay(a),
        Command::Check(a) => cli::check::check(a),
        Command::Schema(a) => cli::schema::schema(a),
        Command::Sweep(a) => cli::sweep::sweep(a),
        Command::Worker(a) => cli::worker::worker(a),
        Command::Stability(a) => cli::stability::stability(a),
        Command::Bench(BenchCommand::Sph(a)) => cli::bench::sph(a),
        Command::Bench(BenchCommand::Nnps(a)) => cli::bench::nnps(a),
        Command::Chart(ChartCommand::Nnps(a)) => cli::bench::chart_nnps(a),
        Command::Chart(ChartCommand::Sweep(a)) => cli::sweep::chart(a),
        Command::Plot(a) => cli::plot::plot(a),
    }
}
