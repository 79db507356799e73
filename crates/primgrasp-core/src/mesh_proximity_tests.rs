//! The culled piece-vs-mesh closest-points query against parry's plain query over the whole
//! mesh: the same verdict (intersecting, within the margin, disjoint) and the same distance, for
//! box and hull pieces at random poses around meshes with curved and flat faces. (A unit test
//! of the crate's internal `mesh_proximity`, with the integration tests' fixtures.)

use crate::test_common as common;

use common::rng::Rng;
use common::random_pose;
use primgrasp_core::hand::ConvexPiece;
use primgrasp_core::math::{Pose, Pt3, Vec3};
use primgrasp_core::mesh_proximity::{closest_points_piece_mesh, TriangleNormals};
use primgrasp_core::nalgebra::Translation3;
use primgrasp_core::parry::query::{self, ClosestPoints};
use primgrasp_core::parry::shape::TriMesh;



#[test]
fn same_verdict_and_distance_as_the_unculled_query() {
    let mut rng = Rng(21);
    let meshes = common::probe_meshes();
    let pieces = [
        ConvexPiece::aabb([-0.01, -0.005, 0.0], [0.01, 0.005, 0.05]).unwrap(),
        ConvexPiece::hull(&[
            Pt3::new(0.0, 0.0, 0.0),
            Pt3::new(0.02, 0.0, 0.0),
            Pt3::new(0.0, 0.015, 0.0),
            Pt3::new(0.0, 0.0, 0.04),
            Pt3::new(0.015, 0.01, 0.03),
        ], &Pose::identity()).unwrap(),
    ];
    let mut counts = [0_usize; 3];
    for case in 0..4000 {
        let mesh = &meshes[case % 2];
        let piece = &pieces[case / 2 % 2];
        let mesh_pose = random_pose(&mut rng, 0.01);
        let piece_pose = random_pose(&mut rng, 0.09) * piece.local;
        let margin = [0.003, 0.01, 0.03][case % 3];
        let ours = closest_points_piece_mesh(&piece_pose, piece.shape.as_ref(), &mesh_pose, mesh, &TriangleNormals::of(mesh), margin);
        let reference = query::closest_points(&piece_pose, piece.shape.as_ref(), &mesh_pose, mesh, margin).unwrap();
        match (ours, reference) {
            (ClosestPoints::Intersecting, ClosestPoints::Intersecting) => counts[0] += 1,
            (ClosestPoints::Disjoint, ClosestPoints::Disjoint) => counts[2] += 1,
            (ClosestPoints::WithinMargin(a1, b1), ClosestPoints::WithinMargin(a2, b2)) => {
                let (d1, d2) = ((a1 - b1).norm(), (a2 - b2).norm());
                assert!((d1 - d2).abs() <= 1e-12, "case {case}: {d1} vs {d2}");
                assert!(d1 <= margin);
                counts[1] += 1;
            }
            (a, b) => panic!("case {case}: {a:?} vs {b:?}"),
        }
    }
    // Every verdict is exercised.
    assert!(counts.iter().all(|&c| c > 200), "{counts:?}");
}

/// The piece at `piece_pose` slid along its closest points' direction to `to` (m) from the
/// mesh's surface (negative: into it), when it is farther than `beyond` from it now.
fn slid_to(piece_pose: &Pose, piece: &ConvexPiece, mesh_pose: &Pose, mesh: &TriMesh, to: f64, beyond: f64) -> Option<Pose> {
    let Ok(ClosestPoints::WithinMargin(a, b)) = query::closest_points(piece_pose, piece.shape.as_ref(), mesh_pose, mesh, 1.0) else { return None };
    let d = (b - a).norm();
    (d > beyond).then(|| Pose::from_parts(Translation3::from(piece_pose.translation.vector + (b - a) * ((d - to) / d)), piece_pose.rotation))
}

/// The exact distance from a point to an axis-aligned box of half extents `h` at the origin.
fn point_box_distance(p: &Vec3, h: &Vec3) -> f64 {
    Vec3::new((p.x.abs() - h.x).max(0.0), (p.y.abs() - h.y).max(0.0), (p.z.abs() - h.z).max(0.0)).norm()
}

#[test]
fn certified_distances_of_parallel_faces_are_exact_lower_bounds() {
    // A box piece and single triangles lying in planes parallel to one of its faces (where GJK
    // overstates distances): the certified distance is never above the true one (the minimum of
    // the exact point-to-box distance over a dense sampling of the triangle, less the sampling
    // error) and within the sampling error of it.
    let mut rng = Rng(5);
    let h = Vec3::new(0.011, 0.005, 0.0175);
    let piece = ConvexPiece::aabb([-h.x, -h.y, -h.z], [h.x, h.y, h.z]).unwrap();
    let mut checked = 0;
    for case in 0..300 {
        let k = case % 3;
        let height = h[k] + rng.range(1e-5, 0.004);
        let side = if rng.uniform() < 0.5 { 1.0 } else { -1.0 };
        let corner = |rng: &mut Rng| {
            let mut p = Vec3::new(rng.range(-0.03, 0.03), rng.range(-0.03, 0.03), rng.range(-0.03, 0.03));
            p[k] = side * height;
            Pt3::from(p)
        };
        let tri = [corner(&mut rng), corner(&mut rng), corner(&mut rng)];
        if (tri[1] - tri[0]).cross(&(tri[2] - tri[0])).norm() < 1e-6 {
            continue;
        }
        let mesh = TriMesh::new(tri.to_vec(), vec![[0, 1, 2]]).unwrap();
        let (_, certified) = primgrasp_core::mesh_proximity::distance_piece_mesh(&Pose::identity(), piece.shape.as_ref(), &Pose::identity(), &mesh, &TriangleNormals::of(&mesh), 0.1);
        let n = 200;
        let mut sampled = f64::INFINITY;
        for i in 0..=n {
            for j in 0..=(n - i) {
                let (a, b) = (i as f64 / n as f64, j as f64 / n as f64);
                let p = tri[0].coords * (1.0 - a - b) + tri[1].coords * a + tri[2].coords * b;
                sampled = sampled.min(point_box_distance(&p, &h));
            }
        }
        let edge = (0..3).map(|e| (tri[(e + 1) % 3] - tri[e]).norm()).fold(0.0, f64::max);
        let resolution = edge / n as f64;
        assert!(certified <= sampled + 1e-12, "case {case}: certified {certified} above a sampled distance {sampled}");
        assert!(certified >= sampled - resolution - 1e-12, "case {case}: certified {certified} far below {sampled}");
        checked += 1;
    }
    assert!(checked > 250);
}

#[test]
fn the_culled_intersection_test_gives_parrys_verdict() {
    // Random poses in and around a curved and a flat mesh, and the same pieces moved to touch
    // the surface within 1e-12 to 1e-6 m (from either side): the same verdict as parry's
    // unculled test in every case.
    use primgrasp_core::mesh_proximity::piece_intersects_mesh;
    let mut rng = Rng(22);
    let meshes = common::probe_meshes();
    let pieces = common::probe_pieces();
    let (mut overlapping, mut apart, mut grazing) = (0, 0, 0);
    for case in 0..4000 {
        let mesh = &meshes[case % 2];
        let normals = TriangleNormals::of(mesh);
        let piece = &pieces[case / 2 % 2];
        let mesh_pose = random_pose(&mut rng, 0.01);
        let mut piece_pose = random_pose(&mut rng, 0.09) * piece.local;
        if case % 3 == 0 {
            // Slide the piece until it is `gap` from the surface (negative: into it).
            let gap = [1e-12, -1e-12, 1e-9, -1e-9, 1e-6][case / 3 % 5];
            if let Some(slid) = slid_to(&piece_pose, piece, &mesh_pose, mesh, gap, 1e-6) {
                piece_pose = slid;
                grazing += 1;
            }
        }
        let ours = piece_intersects_mesh(&piece_pose, piece.shape.as_ref(), &mesh_pose, mesh, &normals);
        let reference = query::intersection_test(&piece_pose, piece.shape.as_ref(), &mesh_pose, mesh).unwrap();
        assert_eq!(ours, reference, "case {case}");
        if ours {
            overlapping += 1;
        } else {
            apart += 1;
        }
    }
    assert!(overlapping > 300 && apart > 300 && grazing > 800, "overlapping {overlapping}, apart {apart}, grazing {grazing}");
}

#[test]
fn a_query_cut_off_above_the_distance_gives_the_full_querys_answer_bit_for_bit() {
    // The full query (margin 3 mm) against the same query told the piece is within a cut-off:
    // with the cut-off at or above the distance found, the same closest points and the same
    // certified distance to the last bit; below it, disjoint with the full query's certified
    // distance capped at the cut-off, also to the last bit. Poses slid to within the margin so
    // that most cases are near; every fourth piece axis-aligned with the axis-aligned box mesh,
    // faces parallel, where GJK's distance runs above the true one.
    use primgrasp_core::mesh_proximity::{distance_piece_mesh, distance_piece_mesh_within};
    let mut rng = Rng(33);
    let meshes = common::probe_meshes();
    let pieces = common::probe_pieces();
    let margin = 3e-3;
    let (mut same, mut short) = (0, 0);
    for case in 0..3000 {
        let mesh = &meshes[case % 2];
        let normals = TriangleNormals::of(mesh);
        let piece = &pieces[case / 2 % 2];
        let parallel = case % 8 >= 6;
        let mesh_pose = if parallel { Pose::identity() } else { random_pose(&mut rng, 0.01) };
        let mut piece_pose = random_pose(&mut rng, 0.09) * piece.local;
        if parallel {
            piece_pose = Pose::translation(rng.range(-0.02, 0.02), rng.range(-0.08, 0.08), 0.015 + rng.range(0.0, 0.01)) * piece.local;
        }
        let to = rng.range(0.0, margin);
        piece_pose = slid_to(&piece_pose, piece, &mesh_pose, mesh, to, 1e-9).unwrap_or(piece_pose);
        let full = distance_piece_mesh(&piece_pose, piece.shape.as_ref(), &mesh_pose, mesh, &normals, margin);
        let ClosestPoints::WithinMargin(a, b) = full.0 else { continue };
        let d = (b - a).norm();
        // (The distance is measured in the mesh frame there: a relative 1e-9 covers the rounding.)
        for cutoff in [d * (1.0 + 1e-9), 2.0 * d, 0.5 * (d + margin), margin] {
            let cut = distance_piece_mesh_within(&piece_pose, piece.shape.as_ref(), &mesh_pose, mesh, &normals, margin, cutoff);
            assert_eq!(format!("{:?}", cut), format!("{:?}", full), "case {case}, cut-off {cutoff} for a distance {d}");
            same += 1;
        }
        if d > 1e-7 {
            // Below the distance. (These poses give no certificate below GJK's distance;
            // tests/clearance_within.rs meets such certificates with the Barrett's links.)
            let cutoff = 0.9 * d;
            let (cp, dist) = distance_piece_mesh_within(&piece_pose, piece.shape.as_ref(), &mesh_pose, mesh, &normals, margin, cutoff);
            assert!(matches!(cp, ClosestPoints::Disjoint), "case {case}: {cp:?} below a distance {d}");
            assert_eq!(dist.to_bits(), full.1.min(cutoff).to_bits(), "case {case}: {dist} against {} capped at {cutoff}", full.1);
            short += 1;
        }
    }
    assert!(same > 4000 && short > 1000, "same {same}, short {short}");
}
