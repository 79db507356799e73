//! The hand as data: links with collision geometry, joints, DOFs with linear couplings and
//! breakaway, preshapes, and the built-in hands (the Barrett BH8 and a parallel-jaw gripper).
//! Hands from URDF and MJCF files reach the core as a hand spec ([`spec`]).
pub mod barrett;
pub mod joint;
pub mod link;
pub mod model;
pub mod parallel_jaw;
pub mod preshape;
pub mod spec;

pub use barrett::barrett_bh8;
pub use joint::{Joint, JointMotion};
pub use link::{ConvexPiece, Link, PieceError};
pub use model::{Dof, HandModel, HandState, LinkId};
pub use parallel_jaw::{parallel_jaw, ParallelJawParams, ParamError};
pub use preshape::Preshape;
pub use spec::{HandError, HandSpec};

/// The name of every built-in hand, for files and errors.
pub const BUILTIN_HANDS: [&str; 2] = [barrett::NAME, parallel_jaw::NAME];

/// The built-in hand called `name`, with its default parameters.
pub fn builtin(name: &str) -> Option<HandModel> {
    match name {
        barrett::NAME => Some(barrett_bh8()),
        parallel_jaw::NAME => parallel_jaw(&ParallelJawParams::default()).ok(),
        _ => None,
    }
}
