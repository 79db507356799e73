//! Shape primitives and the paper's grasp generation rules (section 4).
pub mod candidate;
pub mod conventions;
pub mod rules;
pub mod sampling;
pub mod shape;

pub use candidate::Candidate;
pub use conventions::Conventions;
pub use rules::{generate, generate_all, generate_all_with, generate_with, START_DISTANCE};
pub use sampling::{Density, SamplingError, SamplingParams};
pub use shape::{Primitive, PrimitiveShape};
