//! Shape primitives and the paper's grasp generation rules (section 4).
pub mod candidate;
pub mod rules;
pub mod sampling;
pub mod shape;

pub use candidate::Candidate;
pub use rules::{generate, generate_all, START_DISTANCE};
pub use sampling::{Density, SamplingError, SamplingParams};
pub use shape::{Primitive, PrimitiveShape};
