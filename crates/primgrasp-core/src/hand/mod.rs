//! The hand model: links, DOFs, breakaway coupling, preshapes, and the built-in Barrett BH8.
pub mod barrett;
pub mod link;
pub mod model;
pub mod preshape;

pub use barrett::barrett_bh8;
pub use link::{ConvexPiece, Link};
pub use model::{Finger, FingerFrames, Hand, HandState, LinkId};
pub use preshape::Preshape;
