//! A direction that a grasp's wrenches cannot push along, remembered from one grasp to the next,
//! so that a grasp without force closure can be told so without a search.
//!
//! The epsilon search ([`super::epsilon`]) ends a grasp without force closure with a separating
//! direction `u`: `u . w <= 0` for every wrench `w` of the grasp, up to the search's tolerance.
//! The grasp wrench space is the convex hull of the wrenches, so it lies in the half-space
//! `u . x <= 0`, the origin is not strictly inside it, and the epsilon is 0 (as for every
//! measure that is 0 without force closure). A later grasp whose wrenches all satisfy
//! `u . w <= 0` for a remembered `u` (tested with no tolerance at all) has no force closure
//! either, by the same argument, and its epsilon is 0 without the search.
//!
//! This is what back-off retries (`simulate`) meet: the same candidate closes again from 4 mm
//! further back, its contacts move a little, and a grasp that could not resist a push along
//! `-u` usually still cannot. The test costs one dot product per wrench. Its answer is the one
//! the search gives, by a numerical argument rather than a bitwise one: the search returns a
//! positive epsilon only when every facet of its inner polytope passes the origin by more than
//! the force-closure tolerance (1e-10 of the wrenches' scale). A polytope of points inside
//! `u . x <= 0`, even joggled by 1e-12 of that scale as the search's last attempt does, has a
//! facet within about 1e-12 of the origin.

use std::sync::Mutex;

use super::wrench::Wrench;

/// The separating direction of the last grasp without force closure, shared by the closings of
/// one candidate (which may run on several threads: the answer does not depend on which
/// direction is remembered, only the time it takes).
#[derive(Debug, Default)]
pub struct SeparationHint(Mutex<Option<Wrench>>);

impl SeparationHint {
    /// A hint that remembers nothing yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// True when the remembered direction `u` has `u . w <= 0` for every wrench of
    /// `wrenches`: the grasp has no force closure (module docs).
    pub fn rules_out(&self, wrenches: &[Wrench]) -> bool {
        let u = *self.0.lock().unwrap_or_else(|e| e.into_inner());
        u.is_some_and(|u| wrenches.iter().all(|w| u.dot(w) <= 0.0))
    }

    /// Remember `u`, a separating direction of a grasp without force closure.
    pub fn remember(&self, u: Wrench) {
        *self.0.lock().unwrap_or_else(|e| e.into_inner()) = Some(u);
    }
}
