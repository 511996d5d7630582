//! One module per subcommand; each exposes `Args` (clap) and `run(Args) -> Result<(), CliError>`.

pub mod ball;
pub mod convert;
pub mod error;
pub mod mesh_info;
pub mod predicates;
pub mod sphere;
pub mod triangulate;

pub use error::CliError;
