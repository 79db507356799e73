//! The clearance of a link in a hollow of a body (inside its 26-DOP, nothing within the exact
//! margin): a lower bound from the mesh's BVH boxes, larger than the margin, and never above the
//! true distance (checked against every triangle's exact distance).

mod common;

use std::sync::Arc;

use common::rng::Rng;
use parry3d_f64::query;
use parry3d_f64::shape::{Cuboid, TriMesh};
use primgrasp_core::collision::{mesh_body, BodyKind, World};
use primgrasp_core::hand::{ConvexPiece, Link};
use primgrasp_core::math::{Pose, Vec3};

const MARGIN: f64 = 3e-3;

fn world_of(v: Vec<primgrasp_core::math::Pt3>, t: Vec<[u32; 3]>, pose: Pose) -> (World, Arc<TriMesh>) {
    let mesh = Arc::new(TriMesh::new(v, t).unwrap());
    (World { bodies: vec![mesh_body(BodyKind::Object, mesh.clone(), None, pose)] }, mesh)
}

fn link_of(half: [f64; 3]) -> Link {
    Link { name: "probe".into(), pieces: vec![ConvexPiece::cuboid(half, &Pose::identity()).unwrap()], material: "plastic".into() }
}

/// The exact distance from the cuboid at `pose` to the mesh at `mesh_pose`, triangle by triangle.
fn brute_distance(half: [f64; 3], pose: &Pose, mesh: &TriMesh, mesh_pose: &Pose) -> f64 {
    let cuboid = Cuboid::new(Vec3::from(half));
    (0..mesh.num_triangles() as u32)
        .map(|i| query::distance(pose, &cuboid, mesh_pose, &mesh.triangle(i)).unwrap())
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn a_piece_in_the_middle_of_a_hollow_gets_four_margins_not_one() {
    // The inside of a 10 cm box: the box's DOP holds the piece (distance 0), and the nearest
    // face is 4 cm away, so the mesh search finds nothing within the margin. Before, the
    // clearance was the margin itself (3 mm); the BVH's boxes give four margins (12 mm).
    let (v, t) = common::box_mesh([0.1, 0.1, 0.1]);
    let (world, mesh) = world_of(v, t, Pose::identity());
    let half = [0.01, 0.005, 0.005];
    let link = link_of(half);
    let pose = Pose::identity();
    let c = world.clearance(&link, &pose, MARGIN);
    let truth = brute_distance(half, &pose, &mesh, &Pose::identity());
    assert!((truth - 0.04).abs() < 1e-9, "{truth}");
    assert!((c.distance - 4.0 * MARGIN).abs() < 1e-12, "{} (true {truth})", c.distance);
}

#[test]
fn clearance_never_exceeds_the_true_distance_and_is_exact_near() {
    // Random boxes inside and around an open-ended mesh cylinder (a hollow) and a box, at random
    // poses: the clearance is a lower bound of the exact distance everywhere, exact where that
    // is below the margin, and at least the margin where it is above.
    let mut rng = Rng(7);
    let bodies = [common::cylinder_mesh(0.04, 0.12, 48), common::box_mesh([0.06, 0.03, 0.09])];
    let mut beyond = 0;
    for (v, t) in bodies {
        let body_pose = Pose::from_parts(Vec3::new(0.01, -0.02, 0.03).into(), rng.rotation().into());
        let (world, mesh) = world_of(v, t, body_pose);
        for _ in 0..400 {
            let half = [rng.range(0.002, 0.02), rng.range(0.002, 0.01), rng.range(0.002, 0.01)];
            let centre = body_pose * primgrasp_core::math::Pt3::new(rng.range(-0.06, 0.06), rng.range(-0.06, 0.06), rng.range(-0.08, 0.08));
            let pose = Pose::from_parts(centre.coords.into(), rng.rotation().into());
            let link = link_of(half);
            let truth = brute_distance(half, &pose, &mesh, &body_pose);
            let c = world.clearance(&link, &pose, MARGIN).distance;
            assert!(c <= truth + 1e-9, "clearance {c} above the true distance {truth}");
            if truth < MARGIN - 1e-9 {
                assert!((c - truth).abs() < 1e-7, "near: clearance {c} against {truth}");
            } else {
                assert!(c >= MARGIN.min(truth) - 1e-9, "far: clearance {c} below the margin (true {truth})");
            }
            if c > MARGIN + 1e-9 && truth > MARGIN {
                beyond += 1;
            }
        }
    }
    // Many poses must have had a bound beyond the margin.
    assert!(beyond > 50, "{beyond}");
}
