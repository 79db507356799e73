//! `World::clearance_within`, the clearance of a link known to be within some distance of a
//! body, against the plain `World::clearance`: the same distance, body and closest points to
//! the last bit whenever the bound holds, for the Barrett's links (several boxes, a fingertip
//! hull) at random poses near a curved and a flat mesh; and the plain answer still when the
//! bound is wrong.

mod common;

use std::sync::Arc;

use common::rng::Rng;
use common::random_pose;
use primgrasp_core::collision::{mesh_body, BodyKind, World};
use primgrasp_core::hand::barrett_bh8;
use primgrasp_core::math::{Pose, Vec3};
use primgrasp_core::nalgebra::Translation3;

const MARGIN: f64 = 3e-3;

#[test]
fn a_true_bound_gives_the_plain_clearance_bit_for_bit_and_a_wrong_one_falls_back() {
    let hand = barrett_bh8();
    let links: Vec<_> = hand.links.iter().filter(|l| !l.pieces.is_empty()).collect();
    assert!(links.iter().any(|l| l.pieces.len() > 1), "some link has several pieces");
    let mut rng = Rng(5);
    let (mut bounded, mut wrong) = (0, 0);
    for (mi, mesh) in common::probe_meshes().into_iter().enumerate() {
        let world = World { bodies: vec![mesh_body(BodyKind::Object, Arc::new(mesh), None, random_pose(&mut rng, 0.01))] };
        for case in 0..600 {
            let link = links[case % links.len()];
            let mut pose = random_pose(&mut rng, 0.12);
            // Slide the link to within the margin of the body, most of the time.
            let far = world.clearance(link, &pose, 1.0);
            if let (Some((a, b)), true) = (far.witness, case % 4 != 0) {
                let d = (b - a).norm();
                let to = rng.range(0.0, 1.2 * MARGIN);
                pose = Pose::from_parts(Translation3::from(pose.translation.vector + (b - a) * ((d - to) / d)), pose.rotation);
            }
            let plain = world.clearance(link, &pose, MARGIN);
            let Some((a, b)) = plain.witness else { continue };
            // An upper bound as the closing has one: the distance between a point of the link
            // and a point of the body, here the closest points themselves or farther ones.
            let d = (b - a).norm();
            let moved = b + (b - a) * rng.range(0.0, 1.0) + Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)) * 1e-4;
            for upper in [d, (moved - a).norm(), 0.5 * MARGIN.max(d)] {
                let within = world.clearance_within(link, &pose, MARGIN, upper.max(d));
                assert_eq!(format!("{within:?}"), format!("{plain:?}"), "mesh {mi}, case {case}, bound {upper} for {d}");
                bounded += 1;
            }
            // A bound below the truth: nothing is found within it, and the plain query answers.
            if d > 1e-6 {
                let within = world.clearance_within(link, &pose, MARGIN, 0.3 * d);
                assert_eq!(format!("{within:?}"), format!("{plain:?}"), "mesh {mi}, case {case}, a wrong bound");
                wrong += 1;
            }
        }
    }
    assert!(bounded > 1500 && wrong > 500, "bounded {bounded}, wrong {wrong}");
}
