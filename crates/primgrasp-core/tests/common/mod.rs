//! Shared test fixtures: analytic meshes and deterministic randomness.
#![allow(dead_code)]

pub mod rng;

use std::sync::Arc;

use primgrasp_core::collision::{mesh_body, Body, BodyKind, World};
use primgrasp_core::hand::{barrett_bh8, ConvexPiece};
use primgrasp_core::material::FrictionTable;
use primgrasp_core::math::{Pose, Pt3, Vec3};
use primgrasp_core::nalgebra::{Translation3, UnitQuaternion};
use primgrasp_core::parry::shape::{SharedShape, TriMesh};
use primgrasp_core::object::GraspObject;
use primgrasp_core::plan::Scene;
use primgrasp_core::primitives::{Primitive, PrimitiveShape};

/// A pose translated uniformly within `spread` (m) along each axis and turned at random.
pub fn random_pose(rng: &mut rng::Rng, spread: f64) -> Pose {
    let t = Vec3::new(rng.range(-spread, spread), rng.range(-spread, spread), rng.range(-spread, spread));
    Pose::from_parts(Translation3::from(t), UnitQuaternion::from_rotation_matrix(&rng.rotation()))
}

/// The pieces the mesh-query tests probe with: a 20 x 10 x 50 mm box and a five-point hull.
pub fn probe_pieces() -> [ConvexPiece; 2] {
    [
        ConvexPiece::aabb([-0.01, -0.005, 0.0], [0.01, 0.005, 0.05]).unwrap(),
        ConvexPiece::hull(
            &[Pt3::new(0.0, 0.0, 0.0), Pt3::new(0.02, 0.0, 0.0), Pt3::new(0.0, 0.015, 0.0), Pt3::new(0.0, 0.0, 0.04), Pt3::new(0.015, 0.01, 0.03)],
            &Pose::identity(),
        )
        .unwrap(),
    ]
}

/// The meshes they probe: a curved one (a 48-segment cylinder, r 40 mm, h 100 mm) and a flat
/// one (a 60 x 200 x 30 mm box).
pub fn probe_meshes() -> [TriMesh; 2] {
    let m = |(v, t): (Vec<Pt3>, Vec<[u32; 3]>)| TriMesh::new(v, t).unwrap();
    [m(cylinder_mesh(0.04, 0.1, 48)), m(box_mesh([0.06, 0.2, 0.03]))]
}

/// A world of the probe meshes and a box that is not a mesh: the curved mesh as the object,
/// at a random pose within 10 mm of the origin; the flat one as obstacle 0, axis-aligned about
/// 120 mm along +x (so that links turned as their frames meet its faces in parallel); and a
/// 40 x 100 x 60 mm box as obstacle 1, 120 mm along -x.
pub fn two_meshes_and_a_box(rng: &mut rng::Rng) -> World {
    let [curved, flat] = probe_meshes();
    let shift = |x: f64| Pose::translation(x, 0.0, 0.0);
    let obstacle = Body {
        kind: BodyKind::Obstacle(1),
        shape: SharedShape::cuboid(0.02, 0.05, 0.03),
        pose: shift(-0.12),
        solid: None,
        hull: None,
        hull_support: None,
        hull_planes: Vec::new(),
        normals: None,
    };
    World {
        bodies: vec![
            mesh_body(BodyKind::Object, Arc::new(curved), None, random_pose(rng, 0.01)),
            mesh_body(BodyKind::Obstacle(0), Arc::new(flat), None, shift(0.12 + rng.range(-0.01, 0.01))),
            obstacle,
        ],
    }
}

/// A closed cylinder mesh, axis z, centred, `n` segments, outward winding.
pub fn cylinder_mesh(r: f64, h: f64, n: usize) -> (Vec<Pt3>, Vec<[u32; 3]>) {
    let mut v = Vec::new();
    for k in 0..n {
        let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
        v.push(Pt3::new(r * a.cos(), r * a.sin(), -h / 2.0));
        v.push(Pt3::new(r * a.cos(), r * a.sin(), h / 2.0));
    }
    let bot = v.len() as u32;
    v.push(Pt3::new(0.0, 0.0, -h / 2.0));
    let top = v.len() as u32;
    v.push(Pt3::new(0.0, 0.0, h / 2.0));
    let mut t = Vec::new();
    for k in 0..n as u32 {
        let j = (k + 1) % n as u32;
        let (b0, t0, b1, t1) = (2 * k, 2 * k + 1, 2 * j, 2 * j + 1);
        t.push([b0, b1, t1]);
        t.push([b0, t1, t0]);
        t.push([bot, b1, b0]);
        t.push([top, t0, t1]);
    }
    (v, t)
}

/// A closed box mesh with full extents `size`, centred.
pub fn box_mesh(size: [f64; 3]) -> (Vec<Pt3>, Vec<[u32; 3]>) {
    let h = [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0];
    let v: Vec<Pt3> = (0..8)
        .map(|i| Pt3::new(if i & 1 == 0 { -h[0] } else { h[0] }, if i & 2 == 0 { -h[1] } else { h[1] }, if i & 4 == 0 { -h[2] } else { h[2] }))
        .collect();
    let t = vec![
        [0, 2, 3], [0, 3, 1], // -z
        [4, 5, 7], [4, 7, 6], // +z
        [0, 1, 5], [0, 5, 4], // -y
        [2, 6, 7], [2, 7, 3], // +y
        [0, 4, 6], [0, 6, 2], // -x
        [1, 3, 7], [1, 7, 5], // +x
    ];
    (v, t)
}

/// A scene with a cylinder object modelled by its own primitive.
pub fn cylinder_scene(r: f64, h: f64, material: &str) -> Scene {
    let (v, t) = cylinder_mesh(r, h, 64);
    let prim = Primitive { shape: PrimitiveShape::Cylinder { radius: r, height: h }, pose: Pose::identity() };
    let object = GraspObject::new("cylinder", v, t, vec![prim], material, 0.3, Pt3::origin()).unwrap();
    Scene::isolated(barrett_bh8(), object, FrictionTable::default())
}

/// A scene with a box object modelled by its own primitive.
pub fn box_scene(size: [f64; 3], material: &str) -> Scene {
    let (v, t) = box_mesh(size);
    let prim = Primitive { shape: PrimitiveShape::Box { size }, pose: Pose::identity() };
    let object = GraspObject::new("box", v, t, vec![prim], material, 0.3, Pt3::origin()).unwrap();
    Scene::isolated(barrett_bh8(), object, FrictionTable::default())
}
