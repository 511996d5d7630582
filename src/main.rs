//! `monge`: the command-line front end of the monge optimal-transport toolkit.
//!
//! Conventions shared by every subcommand: `--json` prints exactly one JSON object on stdout, progress and human
//! summaries go to stderr, and the exit code is 0 on success and non-zero with a one-line cause on error.

mod cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Exact-geometry optimal transport.
#[derive(Parser)]
#[command(name = "monge", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Stress the exact predicates on built-in degenerate configurations and report how each was decided.
    Predicates(cmd::predicates::Args),
    /// Counts, volume/area, bounding box, components, boundary, manifoldness, genus and bad elements of a mesh.
    MeshInfo(cmd::mesh_info::Args),
    /// Convert a mesh between formats (chosen by extension); never overwrites without --force.
    Convert(cmd::convert::Args),
    /// The 3D regular (weighted Delaunay) triangulation of a POINTS file.
    Triangulate(cmd::triangulate::Args),
    /// L2 optimal mass transport between two grid densities (PNG/.npy) by inexact SQP (Haber–Rehman–Tannenbaum).
    Sqp(cmd::sqp::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Predicates(args) => cmd::predicates::run(args),
        Command::MeshInfo(args) => cmd::mesh_info::run(args),
        Command::Convert(args) => cmd::convert::run(args),
        Command::Triangulate(args) => cmd::triangulate::run(args),
        Command::Sqp(args) => cmd::sqp::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("monge: error: {err}");
            ExitCode::FAILURE
        }
    }
}
