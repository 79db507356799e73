//! `World::contacts`, which culls a mesh's triangles (the separating-axis bound of the piece's
//! box, then the last contact's normal) before parry's contact query, against that query asked
//! of every triangle of every mesh: the same contacts, bit for bit, for the Barrett's links
//! (several boxes, a fingertip hull) within a fraction of a millimetre of a curved mesh, a flat
//! mesh and a box obstacle that is not a mesh.

mod common;

use common::rng::Rng;
use common::random_pose;
use parry3d_f64::query;
use primgrasp_core::collision::{RawContact, World};
use primgrasp_core::hand::{barrett_bh8, Link};
use primgrasp_core::math::Pose;
use primgrasp_core::nalgebra::Translation3;

/// The contact threshold of the planner's default settings (m).
const THRESHOLD: f64 = 2e-4;

/// parry's contact query for every piece of `link` against every triangle of every mesh (and
/// every other body whole), in the frames `World::contacts` uses.
fn every_triangle(world: &World, link: &Link, pose: &Pose) -> Vec<RawContact> {
    let mut out = Vec::new();
    for p in &link.pieces {
        let pp = pose * p.local;
        for b in &world.bodies {
            let rel = b.pose.inv_mul(&pp);
            match b.shape.as_trimesh() {
                Some(mesh) => {
                    for i in 0..mesh.num_triangles() as u32 {
                        if let Ok(Some(c)) = query::contact(&Pose::identity(), &mesh.triangle(i), &rel, p.shape.as_ref(), THRESHOLD) {
                            out.push(RawContact { body: b.kind, point: b.pose * c.point1, normal: b.pose.rotation * c.normal2.into_inner(), distance: c.dist });
                        }
                    }
                }
                None => {
                    if let Ok(Some(c)) = query::contact(&b.pose, b.shape.as_ref(), &pp, p.shape.as_ref(), THRESHOLD) {
                        out.push(RawContact { body: b.kind, point: c.point1, normal: c.normal2.into_inner(), distance: c.dist });
                    }
                }
            }
        }
    }
    out
}

/// The contacts as sortable bit patterns (the two queries visit triangles in different orders).
fn bits(contacts: &[RawContact]) -> Vec<String> {
    let mut v: Vec<String> = contacts
        .iter()
        .map(|c| {
            let f = [c.point.x, c.point.y, c.point.z, c.normal.x, c.normal.y, c.normal.z, c.distance];
            format!("{:?} {:?}", c.body, f.map(f64::to_bits))
        })
        .collect();
    v.sort();
    v
}

#[test]
fn culled_contacts_are_parrys_over_every_triangle_bit_for_bit() {
    let hand = barrett_bh8();
    let links: Vec<_> = hand.links.iter().filter(|l| !l.pieces.is_empty()).collect();
    let mut rng = Rng(17);
    let world = common::two_meshes_and_a_box(&mut rng);
    let (mut with, mut several, mut total) = (0, 0, 0);
    for case in 0..2000 {
        let link = links[case % links.len()];
        let mut pose = Pose::translation(rng.range(-0.2, 0.2), 0.0, 0.0) * random_pose(&mut rng, 0.1);
        // Slide the link to within the threshold of the nearest body, or a little beyond it, or
        // into it.
        let far = world.clearance(link, &pose, 1.0);
        let Some((a, b)) = far.witness else { continue };
        let d = (b - a).norm();
        let to = rng.range(-0.5, 1.2) * THRESHOLD;
        pose = Pose::from_parts(Translation3::from(pose.translation.vector + (b - a) * ((d - to) / d)), pose.rotation);
        let mut ours = Vec::new();
        world.contacts(link, &pose, THRESHOLD, &mut ours);
        let reference = every_triangle(&world, link, &pose);
        assert_eq!(bits(&ours), bits(&reference), "case {case}");
        with += usize::from(!ours.is_empty());
        several += usize::from(ours.len() > 2);
        total += ours.len();
    }
    // Most cases touch, many at several triangles (where the last contact's normal culls).
    assert!(with > 1000 && several > 150, "{with} cases with contacts, {several} with more than two ({total} contacts)");
}
