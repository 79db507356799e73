//! A rigid link of a hand: one or more convex pieces in the link's own frame, and a material.

use std::sync::Arc;

use parry3d_f64::shape::{ConvexPolyhedron, Cuboid, SharedShape};

use crate::math::{Pose, Pt3, Vec3};

/// One convex piece of a link, placed in the link frame.
#[derive(Clone)]
pub struct ConvexPiece {
    /// Piece frame to link frame.
    pub local: Pose,
    /// The convex shape (a cuboid or a convex polyhedron).
    pub shape: SharedShape,
    /// The piece's vertices in the link frame (for motion bounds and drawing).
    pub vertices: Vec<Pt3>,
}

impl std::fmt::Debug for ConvexPiece {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ConvexPiece").field("vertices", &self.vertices.len()).finish()
    }
}

impl ConvexPiece {
    /// An axis-aligned box spanning `min..max` in the link frame (metres).
    pub fn aabb(min: [f64; 3], max: [f64; 3]) -> Self {
        let half = Vec3::new(max[0] - min[0], max[1] - min[1], max[2] - min[2]) * 0.5;
        let centre = Vec3::new(min[0] + max[0], min[1] + max[1], min[2] + max[2]) * 0.5;
        assert!(half.min() > 0.0, "a box piece needs positive extents");
        let mut vertices = Vec::with_capacity(8);
        for i in 0..8 {
            let s = Vec3::new(
                if i & 1 == 0 { -1.0 } else { 1.0 },
                if i & 2 == 0 { -1.0 } else { 1.0 },
                if i & 4 == 0 { -1.0 } else { 1.0 },
            );
            vertices.push(Pt3::from(centre + half.component_mul(&s)));
        }
        Self { local: Pose::translation(centre.x, centre.y, centre.z), shape: SharedShape(Arc::new(Cuboid::new(half))), vertices }
    }

    /// The convex hull of `points` (link frame, metres).
    pub fn hull(points: &[Pt3]) -> Self {
        let poly = ConvexPolyhedron::from_convex_hull(points).expect("a hull piece needs a non-degenerate point set");
        let vertices = poly.points().to_vec();
        Self { local: Pose::identity(), shape: SharedShape(Arc::new(poly)), vertices }
    }
}

/// A rigid link: convex pieces and a material name.
#[derive(Clone, Debug)]
pub struct Link {
    /// Name used in results, e.g. `finger1.distal`.
    pub name: String,
    /// Convex pieces in the link frame.
    pub pieces: Vec<ConvexPiece>,
    /// Material name (looked up in the friction table).
    pub material: String,
}

impl Link {
    /// All piece vertices in the link frame.
    pub fn vertices(&self) -> impl Iterator<Item = &Pt3> {
        self.pieces.iter().flat_map(|p| p.vertices.iter())
    }

    /// The largest distance of any point of the link from the line through `point` with unit
    /// direction `axis` (both in the link frame). Every point of a convex piece lies in the hull
    /// of its vertices, so the maximum over vertices bounds the whole link.
    pub fn max_radius_about(&self, point: &Vec3, axis: &Vec3) -> f64 {
        self.vertices()
            .map(|v| {
                let r = v.coords - point;
                (r - axis * r.dot(axis)).norm()
            })
            .fold(0.0, f64::max)
    }
}
