//! The certified sweep (`certified_sweep`) against brute force: a step it certifies never comes
//! within the threshold at any densely sampled state (exact piece-to-mesh distances), the
//! acceleration bound holds for random chains of parallel joints, and the box hull's support
//! is the generic one's.

use std::sync::Arc;

use crate::test_common as common;

use common::rng::Rng;
use common::{probe_meshes as meshes, probe_pieces as pieces, random_pose};
use primgrasp_core::certified_sweep::{chain_acceleration, separation, SweptBox, SweptPiece};
use primgrasp_core::collision::{mesh_body, BodyKind, World};
use primgrasp_core::hand::{ConvexPiece, Link};
use primgrasp_core::math::{Pose, Pt3, Vec3};
use primgrasp_core::nalgebra::{Translation3, Unit, UnitQuaternion};
use primgrasp_core::parry::query;
use primgrasp_core::parry::shape::{SupportMap, TriMesh};




/// The exact distance from `link` at `pose` to the mesh body (0 when overlapping).
fn exact_distance(link: &Link, pose: &Pose, mesh: &TriMesh, mesh_pose: &Pose) -> f64 {
    link.pieces.iter().map(|p| query::distance(&(pose * p.local), p.shape.as_ref(), mesh_pose, mesh).unwrap()).fold(f64::INFINITY, f64::min)
}

/// A point of a chain of parallel revolute joints (origin, unit axis, rate) after `s`: each
/// joint turns the rest of the chain by `rate * s` about its axis (the chain's start state is
/// `s = 0`).
fn chain_point(chain: &[(Vec3, Vec3, f64)], x: &Pt3, s: f64) -> Pt3 {
    // Apply the last joint first: joint i's motion moves joint i+1's axis with it.
    let mut p = *x;
    for &(o, u, r) in chain.iter().rev() {
        let rot = UnitQuaternion::from_axis_angle(&Unit::new_normalize(u), r * s);
        p = Pt3::from(o + rot * (p.coords - o));
    }
    p
}

/// Whether `world` certifies `link` turning by `angle` about the axis `(origin, axis)` from
/// `start`, at `threshold` grown by the turn's bulge; a certified turn is sampled at 401 angles,
/// each asserted at least `threshold` from the mesh by parry's exact distance. `None` when the
/// start is already within the threshold.
#[allow(clippy::too_many_arguments)]
fn certified_turn(world: &World, link: &Link, (mesh, mesh_pose): (&TriMesh, &Pose), start: &Pose, (origin, axis): (&Vec3, &Vec3), angle: f64, threshold: f64, case: usize) -> Option<bool> {
    let a = chain_acceleration(&[(*origin, *axis, 1.0)], link.vertices().map(|v| start * v)).unwrap();
    let at = |s: f64| {
        let rot = UnitQuaternion::from_axis_angle(&Unit::new_normalize(*axis), s);
        let t = Translation3::from(origin + rot * (start.translation.vector - origin));
        Pose::from_parts(t, rot * start.rotation)
    };
    if exact_distance(link, start, mesh, mesh_pose) <= threshold {
        return None;
    }
    if !world.sweep_clear(link, start, &at(angle), threshold + a * angle * angle / 8.0) {
        return Some(false);
    }
    for k in 0..=400 {
        let s = angle * k as f64 / 400.0;
        let d = exact_distance(link, &at(s), mesh, mesh_pose);
        assert!(d >= threshold - 1e-12, "case {case}: certified, but {d} at {s} of {angle} rad (threshold {threshold})");
    }
    Some(true)
}

#[test]
fn a_certified_turn_never_comes_within_the_threshold() {
    // A piece turning about a random axis near a mesh, by up to 1.2 rad: whenever the sweep of
    // its two end poses is certified at `threshold + A D^2 / 8`, the exact distance at 400
    // states along the turn stays at least `threshold`. Enough turns are certified for the
    // test to mean something, and enough are refused.
    let mut rng = Rng(71);
    let (meshes, pieces) = (meshes(), pieces());
    let (mut certified, mut refused) = (0, 0);
    for case in 0..400 {
        let mesh = &meshes[case % 2];
        let mesh_pose = random_pose(&mut rng, 0.01);
        let world = World { bodies: vec![mesh_body(BodyKind::Object, Arc::new(mesh.clone()), None, mesh_pose)] };
        let piece = pieces[case / 2 % 2].clone();
        let link = Link { name: "l".into(), pieces: vec![piece], material: "m".into() };
        let mut start = random_pose(&mut rng, 0.0);
        start.translation.vector = rng.unit3() * rng.range(0.04, 0.1);
        let axis = rng.unit3();
        let origin = start.translation.vector + rng.unit3() * rng.range(0.0, 0.1);
        let angle = rng.range(0.01, 1.2);
        let threshold = [1e-4, 1e-3, 5e-3][case % 3];
        match certified_turn(&world, &link, (mesh, &mesh_pose), &start, (&origin, &axis), angle, threshold, case) {
            Some(true) => certified += 1,
            Some(false) => refused += 1,
            None => {}
        }
    }
    assert!(certified > 60 && refused > 40, "certified {certified}, refused {refused}");
}

#[test]
fn a_short_certified_turn_near_the_surface_never_comes_within_the_threshold() {
    // As above, with the piece slid to within a few thresholds of the mesh first and turned by
    // a closing step's angle (up to 0.05 rad): the certificate goes down to the triangles near
    // the piece, most of them settled by the direction that separated the one before.
    let mut rng = Rng(73);
    let (meshes, pieces) = (meshes(), pieces());
    let (mut certified, mut refused) = (0, 0);
    for case in 0..600 {
        let mesh = &meshes[case % 2];
        let mesh_pose = random_pose(&mut rng, 0.01);
        let world = World { bodies: vec![mesh_body(BodyKind::Object, Arc::new(mesh.clone()), None, mesh_pose)] };
        let piece = pieces[case / 2 % 2].clone();
        let link = Link { name: "l".into(), pieces: vec![piece], material: "m".into() };
        let threshold = [1e-4, 5e-4, 1e-3][case % 3];
        let mut start = random_pose(&mut rng, 0.0);
        start.translation.vector = rng.unit3() * rng.range(0.04, 0.1);
        let p = &link.pieces[0];
        let Ok(query::ClosestPoints::WithinMargin(a, b)) = query::closest_points(&(start * p.local), p.shape.as_ref(), &mesh_pose, mesh, 1.0) else { continue };
        let d = (b - a).norm();
        let to = threshold * rng.range(1.2, 6.0);
        start.translation.vector += (b - a) * ((d - to) / d);
        let axis = rng.unit3();
        let origin = start.translation.vector + rng.unit3() * rng.range(0.0, 0.1);
        let angle = rng.range(0.001, 0.05);
        match certified_turn(&world, &link, (mesh, &mesh_pose), &start, (&origin, &axis), angle, threshold, case) {
            Some(true) => certified += 1,
            Some(false) => refused += 1,
            None => {}
        }
    }
    assert!(certified > 200 && refused > 30, "certified {certified}, refused {refused}");
}

#[test]
fn the_chain_bound_holds_for_parallel_joints() {
    // Chains of 1 to 3 parallel joints with random origins, senses and rates: the second
    // difference of every vertex's path never exceeds the bound, neither does its distance
    // from the chord over a step (A D^2 / 8), nor its displacement the grown speed bound.
    let mut rng = Rng(72);
    for case in 0..300 {
        let u = rng.unit3();
        let n = 1 + case % 3;
        let chain: Vec<(Vec3, Vec3, f64)> = (0..n).map(|_| (rng.unit3() * rng.range(0.0, 0.08), if rng.uniform() < 0.3 { -u } else { u }, rng.range(-1.5, 1.5))).collect();
        let points: Vec<Pt3> = (0..8).map(|_| Pt3::from(rng.unit3() * rng.range(0.0, 0.12))).collect();
        let a = chain_acceleration(&chain, points.iter().copied()).unwrap();
        let h = 1e-3;
        for x in &points {
            for k in 0..20 {
                let s = k as f64 * 0.05;
                let second = (chain_point(&chain, x, s + h) - 2.0 * chain_point(&chain, x, s).coords + chain_point(&chain, x, s - h).coords).coords / (h * h);
                assert!(second.norm() <= a * (1.0 + 1e-4) + 1e-9, "case {case}: |x''| {} above the bound {a}", second.norm());
            }
            let step = 0.7;
            let (p0, p1) = (chain_point(&chain, x, 0.0), chain_point(&chain, x, step));
            for k in 0..=50 {
                let t = k as f64 / 50.0;
                let chord = p0 + (p1 - p0) * t;
                let off = (chain_point(&chain, x, step * t) - chord).norm();
                assert!(off <= a * step * step / 8.0 + 1e-12, "case {case}: {off} from the chord, bound {}", a * step * step / 8.0);
            }
            // The speed grows by at most A per unit of step, so `(|x'(0)| + A D) (s2 - s1)`
            // bounds every displacement over the step (what closing's self-collision check
            // takes for a certified link).
            let v0 = (chain_point(&chain, x, h) - chain_point(&chain, x, -h)).norm() / (2.0 * h);
            for k in 0..50 {
                let (s1, s2) = (step * k as f64 / 50.0, step * (k + 1) as f64 / 50.0);
                let moved = (chain_point(&chain, x, s2) - chain_point(&chain, x, s1)).norm();
                assert!(moved <= (v0 * (1.0 + 1e-6) + a * step) * (s2 - s1) + 1e-12, "case {case}: moved {moved} over {}", s2 - s1);
            }
        }
    }
    // Axes that are not parallel have no bound here.
    let skew = [(Vec3::zeros(), Vec3::z(), 1.0), (Vec3::x(), Vec3::x(), 1.0)];
    assert!(chain_acceleration(&skew, [Pt3::origin()].into_iter()).is_none());
}

#[test]
fn the_box_hull_supports_as_the_generic_one() {
    let mut rng = Rng(73);
    let piece = ConvexPiece::aabb([-0.01, -0.005, -0.02], [0.01, 0.005, 0.02]).unwrap();
    let cuboid = piece.shape.as_cuboid().unwrap();
    for _ in 0..200 {
        let (a, b) = (random_pose(&mut rng, 0.1) * piece.local, random_pose(&mut rng, 0.1) * piece.local);
        let generic = SweptPiece::new(cuboid, a, b);
        let boxed = SweptBox::new(&cuboid.half_extents, &a, &b);
        for _ in 0..20 {
            let d = rng.unit3();
            let (p, q) = (generic.local_support_point(&d), boxed.local_support_point(&d));
            assert!((d.dot(&p.coords) - d.dot(&q.coords)).abs() < 1e-12, "{p} against {q} along {d}");
        }
    }
}

#[test]
fn the_separation_is_a_lower_bound_and_tight_when_apart() {
    // Against parry's distance between a piece and a triangle of the mesh: never above it, and
    // within 1e-9 of it where the shapes are apart.
    let mut rng = Rng(74);
    let mesh = &meshes()[0];
    let piece = &pieces()[1];
    let hull = piece.shape.as_convex_polyhedron().unwrap();
    let mut apart = 0;
    for case in 0..500 {
        let p = random_pose(&mut rng, 0.1) * piece.local;
        let tri = mesh.triangle(rng.below(mesh.num_triangles()) as u32);
        let swept = SweptPiece::new(hull, p, p);
        let s = separation(&swept, &tri);
        let d = query::distance(&p, hull, &Pose::identity(), &tri).unwrap();
        assert!(s <= d + 1e-12, "case {case}: separation {s} above the distance {d}");
        if d > 1e-3 {
            apart += 1;
            assert!(s >= d - 1e-9, "case {case}: separation {s} far below the distance {d}");
        }
    }
    assert!(apart > 400);
}
