//! `World::clearance_within`, the clearance of a link known to be within some distance of a
//! body, against the plain `World::clearance`: the same distance, body and closest points to
//! the last bit, for the Barrett's links (several boxes, a fingertip hull) near a world of two
//! meshes (a curved and a flat one) and a box obstacle that is not a mesh, with the bound the
//! closing uses (the last closest points carried along with the link over a small motion), also
//! with faces parallel to the mesh's (where GJK overstates distances), and the plain answer
//! still when the bound is wrong.

mod common;

use common::rng::Rng;
use common::random_pose;
use primgrasp_core::collision::BodyKind;
use primgrasp_core::hand::barrett_bh8;
use primgrasp_core::math::{Pose, Vec3};
use primgrasp_core::nalgebra::{Translation3, UnitQuaternion};

const MARGIN: f64 = 3e-3;

#[test]
fn the_carried_closest_points_give_the_plain_clearance_bit_for_bit_and_a_wrong_bound_falls_back() {
    let hand = barrett_bh8();
    let links: Vec<_> = hand.links.iter().filter(|l| !l.pieces.is_empty()).collect();
    assert!(links.iter().any(|l| l.pieces.len() > 1), "some link has several pieces");
    let mut rng = Rng(5);
    let world = common::two_meshes_and_a_box(&mut rng);
    let (mut carried, mut wrong, mut bodies) = (0, 0, [0; 3]);
    for case in 0..4000 {
        let link = links[case % links.len()];
        // A third of the links axis-aligned beside the flat mesh, moved only by shifts: faces
        // parallel to the mesh's, where GJK's distance runs above the true one.
        let parallel = case % 3 == 0;
        let mut pose = Pose::translation(rng.range(-0.2, 0.2), 0.0, 0.0) * random_pose(&mut rng, 0.1);
        if parallel {
            pose = Pose::translation(0.12 + rng.range(0.02, 0.06), rng.range(-0.08, 0.08), rng.range(-0.03, 0.03));
        }
        // Slide the link to within about the margin of the nearest body, most of the time.
        let far = world.clearance(link, &pose, 1.0);
        if let (Some((a, b)), true) = (far.witness, case % 4 != 0) {
            let d = (b - a).norm();
            let to = rng.range(0.0, 1.5 * MARGIN);
            pose = Pose::from_parts(Translation3::from(pose.translation.vector + (b - a) * ((d - to) / d)), pose.rotation);
        }
        let before = world.clearance(link, &pose, MARGIN);
        let Some((a, b)) = before.witness else { continue };
        // A small motion, as one closing step makes: a turn of up to 0.1 rad about an axis
        // through a point near the link, and a shift of up to 1 mm.
        let axis = nalgebra_unit(rng.unit3());
        let pivot = pose.translation.vector + Vec3::new(rng.range(-0.05, 0.05), rng.range(-0.05, 0.05), rng.range(-0.05, 0.05));
        let turn = UnitQuaternion::from_axis_angle(&axis, if parallel { 0.0 } else { rng.range(-0.1, 0.1) });
        let shift = Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)) * 1e-3;
        let motion = Pose::from_parts(Translation3::from(pivot + shift), turn) * Pose::from_parts(Translation3::from(-pivot), UnitQuaternion::identity());
        let moved = motion * pose;
        let plain = world.clearance(link, &moved, MARGIN);
        // The closing's bound: the link's closest point carried along, to the body's.
        let upper = (moved * pose.inverse_transform_point(&a) - b).norm();
        assert!(upper + 1e-12 >= plain.distance, "case {case}: the carried bound {upper} is below the clearance {}", plain.distance);
        let within = world.clearance_within(link, &moved, MARGIN, upper);
        assert_eq!(format!("{within:?}"), format!("{plain:?}"), "case {case}, bound {upper}");
        carried += 1;
        if let Some(k) = plain.body {
            bodies[match k {
                BodyKind::Object => 0,
                BodyKind::Obstacle(i) => i + 1,
            }] += 1;
        }
        // A bound below the truth: nothing is found within it, and the plain query answers.
        if plain.distance > 1e-6 && plain.distance < MARGIN {
            let within = world.clearance_within(link, &moved, MARGIN, 0.3 * plain.distance);
            assert_eq!(format!("{within:?}"), format!("{plain:?}"), "case {case}, a wrong bound");
            wrong += 1;
        }
    }
    assert!(carried > 900 && wrong > 500, "carried {carried}, wrong {wrong}");
    assert!(bodies.iter().all(|&n| n > 100), "nearest bodies {bodies:?}");
}

fn nalgebra_unit(v: Vec3) -> primgrasp_core::nalgebra::Unit<Vec3> {
    primgrasp_core::nalgebra::Unit::new_normalize(v)
}
