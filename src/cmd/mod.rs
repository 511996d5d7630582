//! One module per subcommand; each exposes `Args` (clap) and `run(Args) -> Result<(), CliError>`.

pub mod convert;
pub mod error;
pub mod mesh_info;
pub mod predicates;
pub mod sqp;
pub mod triangulate;

pub use error::CliError;
