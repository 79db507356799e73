//! Contacts of a grasp: found at the final hand pose, merged, and given a friction coefficient.
//!
//! A contact is a point (3,) on the body surface, a unit normal (3,) pointing *into* the body,
//! the link that makes it and the static friction coefficient of the (link, body) material pair.
//! Contacts of one link closer than `merge_radius` (3 mm, as GraspIt!) are duplicates: the
//! closest one of each cluster is kept.
//!
//! We take the full contact set at the final pose. GraspIt! keeps the palm contacts found during
//! the approach and the finger contacts found while closing, so its set depends on the path;
//! ours depends only on where the hand ends up.

use crate::collision::{BodyKind, RawContact, World};
use crate::hand::{HandModel, HandState, LinkId};
use crate::math::{Pose, Pt3, Vec3};

/// One contact between a hand link and a body, in the plan frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GraspContact {
    /// The link touching.
    pub link: LinkId,
    /// The body touched.
    pub body: BodyKind,
    /// Contact point on the body surface (m).
    pub point: Pt3,
    /// Unit normal into the body.
    pub normal: Vec3,
    /// Static friction coefficient of the material pair.
    pub friction: f64,
    /// Separation at the contact (m).
    pub distance: f64,
}

/// Contact search settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactSettings {
    /// Pairs closer than this are in contact (m). GraspIt!: 0.2 mm.
    pub threshold: f64,
    /// Contacts of one link closer than this are merged (m). GraspIt!: 3 mm.
    pub merge_radius: f64,
}

impl Default for ContactSettings {
    fn default() -> Self {
        Self { threshold: 2e-4, merge_radius: 3e-3 }
    }
}

/// Keep, per (link, body), the closest contact of each cluster of contacts within `radius`.
/// The result is deterministic: sorted by (link, distance, point).
pub fn merge(mut contacts: Vec<GraspContact>, radius: f64) -> Vec<GraspContact> {
    contacts.sort_by(|a, b| {
        (a.link, body_key(a.body))
            .cmp(&(b.link, body_key(b.body)))
            .then(a.distance.total_cmp(&b.distance))
            .then(a.point.x.total_cmp(&b.point.x))
            .then(a.point.y.total_cmp(&b.point.y))
            .then(a.point.z.total_cmp(&b.point.z))
    });
    let mut kept: Vec<GraspContact> = Vec::with_capacity(contacts.len());
    for c in contacts {
        let dup = kept.iter().rev().take_while(|k| k.link == c.link && k.body == c.body).any(|k| (k.point - c.point).norm() < radius);
        if !dup {
            kept.push(c);
        }
    }
    kept
}

fn body_key(b: BodyKind) -> usize {
    match b {
        BodyKind::Object => 0,
        BodyKind::Obstacle(i) => i + 1,
    }
}

/// Every contact of the hand at `palm_pose` and `state` with the bodies of `world`, merged.
/// `friction(link, body)` gives the coefficient of each pair.
pub fn find_contacts(
    hand: &HandModel,
    state: &HandState,
    palm_pose: &Pose,
    world: &World,
    settings: &ContactSettings,
    friction: &dyn Fn(LinkId, BodyKind) -> f64,
) -> Vec<GraspContact> {
    let mut all = Vec::new();
    let mut raw: Vec<RawContact> = Vec::new();
    for (id, local) in hand.link_poses(state) {
        raw.clear();
        world.contacts(hand.link(id), &(palm_pose * local), settings.threshold, &mut raw);
        all.extend(raw.iter().map(|r| GraspContact {
            link: id,
            body: r.body,
            point: r.point,
            normal: r.normal,
            friction: friction(id, r.body),
            distance: r.distance,
        }));
    }
    merge(all, settings.merge_radius)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(link: LinkId, x: f64, d: f64) -> GraspContact {
        GraspContact { link, body: BodyKind::Object, point: Pt3::new(x, 0.0, 0.0), normal: Vec3::z(), friction: 0.3, distance: d }
    }

    #[test]
    fn merge_keeps_the_closest_of_each_cluster_per_link() {
        let m = merge(
            vec![c(LinkId(0), 0.0, 1e-4), c(LinkId(0), 0.002, 5e-5), c(LinkId(0), 0.010, 0.0), c(LinkId(6), 0.001, 1e-4)],
            3e-3,
        );
        assert_eq!(m.len(), 3);
        assert!(m.iter().any(|k| k.link == LinkId(0) && (k.point.x - 0.002).abs() < 1e-12));
        assert!(m.iter().any(|k| k.link == LinkId(6)));
    }
}
