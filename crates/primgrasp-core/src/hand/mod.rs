//! The hand model: links, DOFs, breakaway, preshapes.
pub mod preshape;
