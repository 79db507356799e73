//! Collision and proximity queries between hand links and the bodies of a scene (the object and
//! any obstacles), over parry3d.
//!
//! Every body is placed in the plan frame (the object frame); its query structures (the mesh
//! BVH) are built once, when the body is made, never per candidate. Hand links are unions of
//! convex pieces, so every query is convex-vs-body:
//! - `intersects`: any piece overlaps any body;
//! - `distance`: the smallest distance from a link to any body (0 when overlapping);
//! - `sweep`: the first time of impact of a link moving in a straight line (parry's linear
//!   shape cast, exact up to `target_distance`);
//! - `contacts`: every mesh triangle within a threshold of a link, with the closest points.

use parry3d_f64::bounding_volume::BoundingVolume;
use parry3d_f64::query::{self, ShapeCastOptions};
use parry3d_f64::shape::{SharedShape, TriMesh};

use crate::hand::Link;
use crate::math::{Pose, Pt3, Vec3};

/// What a body is in the scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BodyKind {
    /// The object being grasped.
    Object,
    /// An obstacle (index among the obstacles).
    Obstacle(usize),
}

/// A static body: a shape with a pose in the plan frame.
#[derive(Clone)]
pub struct Body {
    /// What it is.
    pub kind: BodyKind,
    /// Its shape (a triangle mesh or any parry shape).
    pub shape: SharedShape,
    /// Body frame to plan frame.
    pub pose: Pose,
    /// A closed, oriented copy of the mesh for inside tests (a link wholly inside a solid body
    /// touches none of its surface but still collides).
    pub solid: Option<std::sync::Arc<TriMesh>>,
}

/// A contact between one piece of a link and a body, in the plan frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RawContact {
    /// Which body.
    pub body: BodyKind,
    /// The point on the body's surface (m).
    pub point: Pt3,
    /// Unit normal pointing from the link into the body.
    pub normal: Vec3,
    /// Separation distance (m; <= 0 when touching or overlapping).
    pub distance: f64,
}

/// The bodies of a scene with their query structures.
#[derive(Clone)]
pub struct World {
    /// All bodies; the object first.
    pub bodies: Vec<Body>,
}

impl World {
    /// True when any piece of `link` at `pose` overlaps any body: crosses its surface, or lies
    /// wholly inside a solid body.
    pub fn intersects(&self, link: &Link, pose: &Pose) -> bool {
        use parry3d_f64::query::PointQuery;
        link.pieces.iter().any(|p| {
            let pp = pose * p.local;
            self.bodies.iter().any(|b| {
                query::intersection_test(&pp, p.shape.as_ref(), &b.pose, b.shape.as_ref()).unwrap_or(true)
                    || b.solid.as_ref().is_some_and(|s| s.contains_point(&b.pose, &(pose * p.vertices[0])))
            })
        })
    }

    /// The smallest distance from `link` at `pose` to any body, and that body.
    pub fn distance(&self, link: &Link, pose: &Pose) -> (f64, Option<BodyKind>) {
        let mut best = (f64::INFINITY, None);
        for p in &link.pieces {
            let pp = pose * p.local;
            for b in &self.bodies {
                let d = query::distance(&pp, p.shape.as_ref(), &b.pose, b.shape.as_ref()).unwrap_or(0.0);
                if d < best.0 {
                    best = (d, Some(b.kind));
                }
            }
        }
        best
    }

    /// The first time of impact (distance travelled, m) of `link` at `pose` moving along the unit
    /// direction `dir`, up to `max_distance`, stopping at `target_distance` from a body. `None`
    /// when nothing is hit.
    pub fn sweep(&self, link: &Link, pose: &Pose, dir: &Vec3, max_distance: f64, target_distance: f64) -> Option<(f64, BodyKind)> {
        let options = ShapeCastOptions {
            max_time_of_impact: max_distance,
            target_distance,
            stop_at_penetration: true,
            compute_impact_geometry_on_penetration: false,
        };
        let mut best: Option<(f64, BodyKind)> = None;
        for p in &link.pieces {
            let pp = pose * p.local;
            for b in &self.bodies {
                let hit = query::cast_shapes(&pp, dir, p.shape.as_ref(), &b.pose, &Vec3::zeros(), b.shape.as_ref(), options);
                if let Ok(Some(h)) = hit {
                    if best.is_none_or(|(t, _)| h.time_of_impact < t) {
                        best = Some((h.time_of_impact, b.kind));
                    }
                }
            }
        }
        best
    }

    /// Every contact between `link` at `pose` and a body within `threshold` (m). Mesh bodies give
    /// one contact per triangle within the threshold (closest points of the piece and the
    /// triangle); other shapes give one per piece.
    pub fn contacts(&self, link: &Link, pose: &Pose, threshold: f64, out: &mut Vec<RawContact>) {
        for p in &link.pieces {
            let pp = pose * p.local;
            for b in &self.bodies {
                let rel = b.pose.inv_mul(&pp);
                if let Some(mesh) = b.shape.as_trimesh() {
                    self.mesh_contacts(mesh, b, &rel, p.shape.as_ref(), threshold, out);
                } else if let Ok(Some(c)) = query::contact(&b.pose, b.shape.as_ref(), &pp, p.shape.as_ref(), threshold) {
                    out.push(RawContact { body: b.kind, point: c.point1, normal: c.normal2.into_inner(), distance: c.dist });
                }
            }
        }
    }

    fn mesh_contacts(
        &self,
        mesh: &TriMesh,
        body: &Body,
        piece_in_body: &Pose,
        shape: &dyn parry3d_f64::shape::Shape,
        threshold: f64,
        out: &mut Vec<RawContact>,
    ) {
        let aabb = shape.compute_aabb(piece_in_body).loosened(threshold);
        for tri in mesh.bvh().intersect_aabb(&aabb) {
            let t = mesh.triangle(tri);
            // Closest points of the triangle (shape 1) and the piece (shape 2), in the body frame.
            if let Ok(Some(c)) = query::contact(&Pose::identity(), &t, piece_in_body, shape, threshold) {
                out.push(RawContact {
                    body: body.kind,
                    point: body.pose * c.point1,
                    // normal2 points out of the piece, toward the triangle: into the body.
                    normal: body.pose.rotation * c.normal2.into_inner(),
                    distance: c.dist,
                });
            }
        }
    }
}

/// Wrap a triangle mesh (and its solid copy, if closed) as a body at `pose`.
pub fn mesh_body(kind: BodyKind, mesh: std::sync::Arc<TriMesh>, solid: Option<std::sync::Arc<TriMesh>>, pose: Pose) -> Body {
    Body { kind, shape: SharedShape(mesh), pose, solid }
}
