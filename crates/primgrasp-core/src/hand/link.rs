//! A rigid link of a hand: convex pieces in the link's own frame (boxes, spheres, capsules,
//! cylinders, convex hulls), and a material.
//!
//! Each piece keeps the vertices of a convex polytope that contains it (the piece's own
//! vertices for boxes and hulls, a bounding box of the round ones): every motion bound takes
//! its maximum over them, which bounds every point of the piece.

use std::sync::Arc;

use nalgebra::UnitQuaternion;
use parry3d_f64::shape::{Ball, Capsule, ConvexPolyhedron, Cuboid, Cylinder, SharedShape};

use crate::math::{Pose, Pt3, Vec3};

/// Why a piece could not be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PieceError {
    /// A size that is not a finite positive number.
    #[error("{field}: expected a finite size > 0 m, got {value}")]
    BadSize {
        /// The size's name (`half_extents`, `radius`, `half_length`).
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// Points whose hull has no volume (fewer than 4, or all in a plane).
    #[error("vertices: expected at least 4 finite points not all in one plane")]
    DegenerateHull,
}

fn positive(field: &'static str, value: f64) -> Result<f64, PieceError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(PieceError::BadSize { field, value })
    }
}

/// The 8 corners of the box `centre +- half` placed by `pose`.
fn box_corners(pose: &Pose, half: &Vec3) -> Vec<Pt3> {
    (0..8)
        .map(|i| {
            let s = Vec3::new(
                if i & 1 == 0 { -1.0 } else { 1.0 },
                if i & 2 == 0 { -1.0 } else { 1.0 },
                if i & 4 == 0 { -1.0 } else { 1.0 },
            );
            pose * Pt3::from(half.component_mul(&s))
        })
        .collect()
}

/// One convex piece of a link, placed in the link frame.
#[derive(Clone)]
pub struct ConvexPiece {
    /// Piece frame to link frame.
    pub local: Pose,
    /// The convex shape (a cuboid or a convex polyhedron).
    pub shape: SharedShape,
    /// The vertices of a convex polytope containing the piece, in the link frame (for motion
    /// bounds).
    pub vertices: Vec<Pt3>,
    /// A point inside the piece, in the link frame (for inside-a-solid tests).
    pub inside: Pt3,
}

impl std::fmt::Debug for ConvexPiece {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ConvexPiece").field("vertices", &self.vertices.len()).finish()
    }
}

impl ConvexPiece {
    /// An axis-aligned box spanning `min..max` in the link frame (metres).
    pub fn aabb(min: [f64; 3], max: [f64; 3]) -> Result<Self, PieceError> {
        let half = Vec3::new(max[0] - min[0], max[1] - min[1], max[2] - min[2]) * 0.5;
        let centre = Vec3::new(min[0] + max[0], min[1] + max[1], min[2] + max[2]) * 0.5;
        for k in 0..3 {
            positive("extent", 2.0 * half[k])?;
        }
        let mut vertices = Vec::with_capacity(8);
        for i in 0..8 {
            let s = Vec3::new(
                if i & 1 == 0 { -1.0 } else { 1.0 },
                if i & 2 == 0 { -1.0 } else { 1.0 },
                if i & 4 == 0 { -1.0 } else { 1.0 },
            );
            vertices.push(Pt3::from(centre + half.component_mul(&s)));
        }
        let inside = vertices[0];
        Ok(Self { local: Pose::translation(centre.x, centre.y, centre.z), shape: SharedShape(Arc::new(Cuboid::new(half))), vertices, inside })
    }

    /// The convex hull of `points` (piece frame, metres) placed by `pose` in the link frame.
    pub fn hull(points: &[Pt3], pose: &Pose) -> Result<Self, PieceError> {
        if points.len() < 4 || points.iter().any(|p| !p.coords.iter().all(|c| c.is_finite())) {
            return Err(PieceError::DegenerateHull);
        }
        let placed: Vec<Pt3> = points.iter().map(|p| pose * p).collect();
        let poly = ConvexPolyhedron::from_convex_hull(&placed).ok_or(PieceError::DegenerateHull)?;
        let vertices = poly.points().to_vec();
        let mut lo = Vec3::repeat(f64::INFINITY);
        let mut hi = -lo;
        for v in &vertices {
            lo = lo.inf(&v.coords);
            hi = hi.sup(&v.coords);
        }
        if (0..3).any(|i| hi[i] - lo[i] <= 1e-9 * (1.0 + hi.amax())) {
            return Err(PieceError::DegenerateHull);
        }
        let inside = Pt3::from(vertices.iter().fold(Vec3::zeros(), |s, v| s + v.coords) / vertices.len() as f64);
        Ok(Self { local: Pose::identity(), shape: SharedShape(Arc::new(poly)), vertices, inside })
    }

    /// The centre and radius of a sphere containing the piece (link frame): the centre of its
    /// vertices' bounding box and the largest vertex distance from it.
    pub fn bounding_sphere(&self) -> (Pt3, f64) {
        let mut lo = Vec3::repeat(f64::INFINITY);
        let mut hi = -lo;
        for v in &self.vertices {
            lo = lo.inf(&v.coords);
            hi = hi.sup(&v.coords);
        }
        let c = Pt3::from((lo + hi) * 0.5);
        (c, self.vertices.iter().map(|v| (v - c).norm()).fold(0.0, f64::max))
    }

    /// A box of half extents `half` (m) centred at `pose` (link frame).
    pub fn cuboid(half: [f64; 3], pose: &Pose) -> Result<Self, PieceError> {
        for h in half {
            positive("half_extents", h)?;
        }
        let h = Vec3::from(half);
        Ok(Self { local: *pose, shape: SharedShape(Arc::new(Cuboid::new(h))), vertices: box_corners(pose, &h), inside: pose * Pt3::origin() })
    }

    /// A sphere of radius `radius` (m) centred at `pose` (link frame).
    pub fn sphere(radius: f64, pose: &Pose) -> Result<Self, PieceError> {
        let r = positive("radius", radius)?;
        Ok(Self { local: *pose, shape: SharedShape(Arc::new(Ball::new(r))), vertices: box_corners(pose, &Vec3::repeat(r)), inside: pose * Pt3::origin() })
    }

    /// A capsule: the points within `radius` of the segment `z in [-half_length, half_length]`
    /// of the frame `pose` (link frame).
    pub fn capsule(radius: f64, half_length: f64, pose: &Pose) -> Result<Self, PieceError> {
        let r = positive("radius", radius)?;
        let h = positive("half_length", half_length)?;
        let shape = Capsule::new(Pt3::new(0.0, 0.0, -h), Pt3::new(0.0, 0.0, h), r);
        Ok(Self { local: *pose, shape: SharedShape(Arc::new(shape)), vertices: box_corners(pose, &Vec3::new(r, r, h + r)), inside: pose * Pt3::origin() })
    }

    /// A solid cylinder of `radius` about the z axis of `pose`, `z in [-half_length,
    /// half_length]` (link frame). parry's cylinder runs along its y axis, so it is turned by
    /// +90 deg about x.
    pub fn cylinder(radius: f64, half_length: f64, pose: &Pose) -> Result<Self, PieceError> {
        let r = positive("radius", radius)?;
        let h = positive("half_length", half_length)?;
        let turn = Pose::from_parts(nalgebra::Translation3::identity(), UnitQuaternion::from_axis_angle(&Vec3::x_axis(), std::f64::consts::FRAC_PI_2));
        Ok(Self {
            local: pose * turn,
            shape: SharedShape(Arc::new(Cylinder::new(h, r))),
            vertices: box_corners(pose, &Vec3::new(r, r, h)),
            inside: pose * Pt3::origin(),
        })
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
