//! Puma 560 link bodies: where they sit, and that non-adjacent links (and the Barrett palm)
//! stay apart at the home and zero configurations.

use primgrasp_core::arm::{puma560, SerialArm};
use primgrasp_core::hand::{barrett_bh8, Link};
use primgrasp_core::math::{deg, Pose, Vec3};
use primgrasp_core::parry::query::intersection_test;

fn links_intersect(a: &Link, pa: &Pose, b: &Link, pb: &Pose) -> bool {
    a.pieces.iter().any(|x| {
        b.pieces.iter().any(|y| intersection_test(&(pa * x.local), x.shape.as_ref(), &(pb * y.local), y.shape.as_ref()).expect("convex shapes"))
    })
}

/// Pairs `(i, j)`, `i < j`, of bodies that overlap at `q`, skipping adjacent links; index
/// `n + 1` is the Barrett palm on the tool frame (adjacent to the last link).
fn overlaps(arm: &SerialArm, q: &[f64]) -> Vec<(usize, usize)> {
    let mut links: Vec<Link> = arm.links.clone();
    links.push(barrett_bh8().links[0].clone());
    let mut poses = arm.link_poses(q);
    poses.push(arm.tool_pose(q));
    let mut out = Vec::new();
    for i in 0..links.len() {
        for j in i + 2..links.len() {
            if links_intersect(&links[i], &poses[i], &links[j], &poses[j]) {
                out.push((i, j));
            }
        }
    }
    out
}

#[test]
fn links_sit_where_the_docs_say() {
    let arm = puma560(Pose::identity());
    assert_eq!(arm.links.len(), arm.dof() + 1);
    let names: Vec<&str> = arm.links.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(
        names,
        ["puma560.pedestal", "puma560.trunk", "puma560.upper_arm", "puma560.forearm", "puma560.wrist_housing", "puma560.wrist", "puma560.flange"]
    );
    // The pedestal stands on the floor 0.67 m below the shoulder.
    let lowest = arm.links[0].vertices().map(|v| v.z).fold(f64::INFINITY, f64::min);
    assert!((lowest + 0.67).abs() < 1e-12);
    // Column (about frame-0 z) and trunk (about frame-1 y, the same line) within 0.1 m of the
    // column axis.
    let column = arm.links[0].pieces[0].vertices.iter().map(|v| v.x.hypot(v.y)).fold(0.0, f64::max);
    assert!((column - 0.1).abs() < 1e-12);
    let trunk = arm.links[1].max_radius_about(&Vec3::zeros(), &Vec3::y());
    assert!((trunk - 0.1).abs() < 1e-12);
    // The upper arm spans the shoulder (x = -a2) to the elbow (x = 0) in frame 2.
    let (lo, hi) = arm.links[2].vertices().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v.x), hi.max(v.x)));
    assert!(lo < -0.4318 && hi > 0.0);
    // The forearm spans the elbow (z = 0) toward the wrist centre (z = d4) in frame 3.
    let (lo, hi) = arm.links[3].vertices().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v.z), hi.max(v.z)));
    assert!(lo < 0.0 && hi > 0.3 && hi < 0.4318);
    // The flange stops below the Barrett palm's lowest point (frame-6 z = 175.05 - 82.9 mm).
    let top = arm.links[6].vertices().map(|v| v.z).fold(f64::NEG_INFINITY, f64::max);
    assert!(top < 0.17505 - 0.0829);
}

#[test]
fn non_adjacent_bodies_are_apart_at_home_and_zero() {
    let arm = puma560(Pose::identity());
    assert_eq!(overlaps(&arm, &arm.home), Vec::<(usize, usize)>::new(), "home");
    assert_eq!(overlaps(&arm, &[0.0; 6]), Vec::<(usize, usize)>::new(), "zero");
    // The wrist bent to its limits and the elbow folded in both directions.
    for q in [
        [0.0, deg(45.0), deg(-180.0), 0.0, deg(100.0), 0.0],
        [0.0, deg(45.0), deg(-180.0), deg(90.0), deg(-100.0), 0.0],
        [0.0, deg(90.0), deg(-90.0), 0.0, 0.0, 0.0],
        [deg(90.0), deg(0.0), deg(-90.0), 0.0, deg(60.0), 0.0],
    ] {
        assert_eq!(overlaps(&arm, &q), Vec::<(usize, usize)>::new(), "q = {q:?}");
    }
}
