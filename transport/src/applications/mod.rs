//! The applications of semi-discrete OT of the simplex-soup paper, Section 6.2: optimal quantization
//! (Lloyd-like iteration), remeshing (dual of the restricted Laguerre diagram) and OT-ICP rigid registration.

pub mod quantize;
pub mod register;
pub mod remesh;
pub mod sampling;
