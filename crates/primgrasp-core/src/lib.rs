//! primgrasp-core: automatic grasp planning with shape primitives.
//!
//! A modern implementation of Miller, Knoop, Christensen and Allen, "Automatic Grasp Planning
//! Using Shape Primitives" (ICRA 2003). An object is modelled by a few shape primitives beside its
//! real mesh; rules per primitive generate grasp starting poses and preshapes
//! ([`primitives`]); each candidate is simulated with a Barrett hand on the real mesh
//! ([`simulate`]); each grasp is scored by the Ferrari-Canny epsilon quality ([`quality`]).
//! [`plan`] runs the whole pipeline over the candidates in parallel.
//!
//! Units are SI everywhere: metres, radians, kilograms. Quaternions are (w, x, y, z).
//! Poses are [`nalgebra::Isometry3<f64>`] mapping local coordinates to the parent frame.

pub mod arm;
pub mod closing;
pub mod collision;
pub mod contacts;
pub mod hand;
pub mod kinematics;
pub mod material;
pub mod math;
pub mod mesh_proximity;
pub mod object;
pub mod plan;
pub mod primitives;
pub mod quality;
pub mod simulate;
pub mod workcell;

pub use nalgebra;
pub use parry3d_f64 as parry;
