#![doc = include_str!("../README.md")]

pub mod arm;
pub(crate) mod certified_sweep;
#[cfg(test)]
mod certified_sweep_tests;
pub mod closing;
pub mod collision;
pub mod contacts;
pub mod hand;
pub mod kinematics;
pub mod material;
pub mod math;
pub(crate) mod mesh_proximity;
#[cfg(test)]
mod mesh_proximity_tests;
pub(crate) mod mesh_sweep;
#[cfg(test)]
mod mesh_sweep_tests;
pub mod object;
pub mod phase_clock;
pub mod plan;
pub mod primitives;
pub mod quality;
pub mod simulate;
pub mod support;
pub mod sized_preshape;
pub mod workcell;

pub use nalgebra;
// The unit tests of internal modules share the integration tests' fixtures, which name the
// crate as `primgrasp_core`.
#[cfg(test)]
extern crate self as primgrasp_core;
#[cfg(test)]
#[path = "../tests/common/mod.rs"]
mod test_common;
pub use parry3d_f64 as parry;

pub use hand::{barrett_bh8, parallel_jaw, HandModel, HandSpec, HandState, ParallelJawParams, Preshape};
pub use material::FrictionTable;
pub use object::GraspObject;
pub use plan::{plan, plan_with, PlanError, PlanHooks, PlanOptions, PlanResult, PlanSummary, Scene};
pub use primitives::{Candidate, Density, Primitive, PrimitiveShape};
pub use quality::QualityMeasure;
pub use simulate::{GraspState, Outcome, TrialResult};
pub use workcell::{Obstacle, Workcell};
