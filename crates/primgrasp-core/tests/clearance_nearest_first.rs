//! `World::clearance` asks a link's pieces nearest first, by their boxes' gaps from each
//! body's half-spaces, and passes over a piece whose gap already reaches the best distance.
//! Its answer against the smallest of the pieces' own clearances (each piece alone as a
//! link, so that nothing is passed over): never below it, and above it by no more than GJK's
//! rounding, for the Barrett's links, and for one link of all their pieces (more pieces and
//! bodies than the order keeps without allocating), near and far from a world of two meshes
//! and a box obstacle, and from the two meshes alone.

mod common;

use common::random_pose;
use common::rng::Rng;
use primgrasp_core::collision::World;
use primgrasp_core::hand::{barrett_bh8, Link};
use primgrasp_core::math::Pose;
use primgrasp_core::nalgebra::Translation3;

const MARGIN: f64 = 3e-3;

#[test]
fn a_link_clearance_is_the_smallest_of_its_pieces_own_to_gjk_rounding() {
    let hand = barrett_bh8();
    let mut links: Vec<Link> = hand.links.iter().filter(|l| l.pieces.len() > 1).cloned().collect();
    let all = Link { name: "all".into(), pieces: hand.links.iter().flat_map(|l| l.pieces.iter().cloned()).collect(), material: String::new() };
    assert!(all.pieces.len() * 3 > 16, "the all-pieces link has {} pieces", all.pieces.len());
    links.push(all);
    let alone: Vec<Vec<Link>> = links.iter().map(|l| l.pieces.iter().map(|p| Link { name: l.name.clone(), pieces: vec![p.clone()], material: String::new() }).collect()).collect();
    let mut rng = Rng(11);
    let three = common::two_meshes_and_a_box(&mut rng);
    // Without the box, which answers the margin itself beyond it (it is not a mesh), so that
    // far links get the meshes' 26-DOP distances.
    let meshes = World { bodies: three.bodies[..2].to_vec() };
    let (mut near, mut far, mut moved_up) = (0, 0, 0);
    for case in 0..3000 {
        let k = case % links.len();
        let link = &links[k];
        let world = if case % 2 == 0 { &three } else { &meshes };
        let mut pose = Pose::translation(rng.range(-0.2, 0.2), 0.0, 0.0) * random_pose(&mut rng, 0.1);
        // Slid to within two margins of the nearest body, or to 1.5 to 15 margins from it (one
        // case in three), unless it fell overlapping one.
        let exact = world.clearance(link, &pose, 1.0);
        if let Some((a, b)) = exact.witness {
            let d = (b - a).norm();
            let to = if case % 3 == 0 { rng.range(1.5, 15.0) * MARGIN } else { rng.range(0.0, 2.0 * MARGIN) };
            pose = Pose::from_parts(Translation3::from(pose.translation.vector + (b - a) * ((d - to) / d)), pose.rotation);
        }
        let got = world.clearance(link, &pose, MARGIN);
        let smallest = alone[k].iter().map(|p| world.clearance(p, &pose, MARGIN)).min_by(|x, y| x.distance.total_cmp(&y.distance)).expect("pieces");
        assert!(got.distance >= smallest.distance, "case {case}: {} below the smallest piece's {}", got.distance, smallest.distance);
        let tolerance = 1e-12 + 1e-9 * smallest.distance;
        assert!(got.distance <= smallest.distance + tolerance, "case {case}: {} above the smallest piece's {}", got.distance, smallest.distance);
        if got.distance > smallest.distance {
            moved_up += 1;
        } else if got.distance > 0.0 && got.distance < MARGIN {
            // (Overlapping, or at the margin itself, several bodies can tie.)
            assert_eq!(got.body, smallest.body, "case {case}: {} {}", got.distance, smallest.distance);
        }
        // Beyond the margin a clearance is any lower bound above it: the 26-DOP's distance, or
        // the margin itself where that is no help (`tests/clearance_hollow.rs`).
        if smallest.distance < MARGIN {
            near += 1;
        } else if smallest.distance > MARGIN {
            far += 1;
        }
    }
    assert!(near > 1000 && far > 300, "near {near}, far {far}");
    // Only pieces at one distance (faces parallel to a body's) answer above the smallest.
    assert!(moved_up < 300, "{moved_up} cases above the smallest piece's clearance");
}
