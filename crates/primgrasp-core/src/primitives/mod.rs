//! Shape primitives and the paper's grasp generation rules (section 4).
pub mod candidate;
pub mod shape;

pub use candidate::Candidate;
pub use shape::{Primitive, PrimitiveShape};
