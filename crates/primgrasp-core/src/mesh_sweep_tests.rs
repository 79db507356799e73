//! The culled linear cast of a piece against a mesh (`mesh_sweep`) against parry's own cast: the
//! same time of impact, bit for bit, and bounds that are never above a triangle's own time, for
//! box and hull pieces moving in random directions around meshes with curved and flat faces.

use crate::test_common as common;

use common::rng::Rng;
use common::{probe_meshes as meshes, probe_pieces as pieces, random_pose};
use primgrasp_core::math::Vec3;
use primgrasp_core::mesh_proximity::TriangleNormals;
use primgrasp_core::mesh_sweep::{cast_piece_mesh, MovingBox, SLACK};
use primgrasp_core::parry::query::{self, QueryDispatcher, ShapeCastOptions};





#[test]
fn the_same_time_of_impact_as_parrys_cast() {
    // Pieces around the mesh cast in random directions, half of them aimed at the mesh's
    // centre (so that most hit), with target distances from 0 to 1 mm and a long or a short
    // reach; some start within the target distance or overlapping (time 0).
    let mut rng = Rng(33);
    let (meshes, pieces) = (meshes(), pieces());
    let (mut hits, mut misses, mut at_start) = (0, 0, 0);
    for case in 0..3000 {
        let mesh = &meshes[case % 2];
        let normals = TriangleNormals::of(mesh);
        let piece = &pieces[case / 2 % 2];
        let mesh_pose = random_pose(&mut rng, 0.01);
        let piece_pose = random_pose(&mut rng, 0.15) * piece.local;
        let dir = if case % 4 < 2 {
            (mesh_pose.translation.vector - piece_pose.translation.vector + rng.unit3() * 0.03).normalize()
        } else {
            rng.unit3()
        };
        let options = ShapeCastOptions {
            max_time_of_impact: [0.4, 0.05][case % 2],
            target_distance: [0.0, 1e-4, 1e-3][case % 3],
            stop_at_penetration: true,
            compute_impact_geometry_on_penetration: false,
        };
        let ours = cast_piece_mesh(&piece_pose, &dir, piece.shape.as_ref(), &mesh_pose, mesh, &normals, options);
        let reference = query::cast_shapes(&piece_pose, &dir, piece.shape.as_ref(), &mesh_pose, &Vec3::zeros(), mesh, options).unwrap().map(|h| h.time_of_impact);
        assert_eq!(ours.map(f64::to_bits), reference.map(f64::to_bits), "case {case}: {ours:?} vs parry's {reference:?}");
        match ours {
            Some(0.0) => at_start += 1,
            Some(_) => hits += 1,
            None => misses += 1,
        }
    }
    assert!(hits > 800 && misses > 300 && at_start > 30, "hits {hits}, misses {misses}, at the start {at_start}");
}

#[test]
fn the_bounds_are_never_above_a_triangles_own_time() {
    // Every triangle's bound against parry's cast on that triangle alone (as the culled cast
    // asks it): the bound is at most the time plus the slack, and infinite only when the
    // triangle is never hit.
    let mut rng = Rng(34);
    let (meshes, pieces) = (meshes(), pieces());
    let (mut tight, mut checked) = (0, 0);
    for case in 0..300 {
        let mesh = &meshes[case % 2];
        let normals = TriangleNormals::of(mesh);
        let piece = &pieces[case / 2 % 2];
        let piece_in_mesh = random_pose(&mut rng, 0.12) * piece.local;
        let velocity = (-piece_in_mesh.translation.vector + rng.unit3() * 0.04).normalize();
        let target = [0.0, 1e-4, 1e-3][case % 3];
        let options = ShapeCastOptions { max_time_of_impact: 1.0, target_distance: target, stop_at_penetration: true, compute_impact_geometry_on_penetration: false };
        let moving = MovingBox::new(piece.shape.as_ref(), &piece_in_mesh, &velocity, target);
        for i in 0..mesh.num_triangles() as u32 {
            let tri = mesh.triangle(i);
            let bound = moving.triangle_bound([&tri.a, &tri.b, &tri.c], normals.get(i));
            let hit = query::DefaultQueryDispatcher.cast_shapes(&piece_in_mesh, &velocity, &tri, piece.shape.as_ref(), options).unwrap();
            if let Some(h) = hit {
                assert!(bound <= h.time_of_impact + SLACK, "case {case}, triangle {i}: bound {bound} above the time {}", h.time_of_impact);
                checked += 1;
                if bound > 0.5 * h.time_of_impact {
                    tight += 1;
                }
            }
        }
    }
    // Enough triangles are hit, and the bound is useful (within a factor 2 of the time for
    // most of them), not just zero.
    assert!(checked > 2000 && tight * 2 > checked, "{tight} tight of {checked}");
}
