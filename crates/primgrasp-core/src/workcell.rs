//! The workcell around the object (paper section 6): obstacles, the object's pose in the world
//! and the arm that carries the hand.
//!
//! A plan runs in the object frame. The workcell is given in the world frame and moved into the
//! object frame once per plan: `T_obj<-body = T_world<-obj^-1 * T_world<-body`.

use std::sync::Arc;

use parry3d_f64::shape::TriMesh;

use crate::arm::SerialArm;
use crate::collision::{mesh_body, Body, BodyKind, World};
use crate::hand::Link;
use crate::math::Pose;
use crate::object::GraspObject;

/// Why an obstacle could not be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum WorkcellError {
    /// An obstacle mesh without triangles.
    #[error("obstacle {name}: no triangles")]
    NoTriangles {
        /// The obstacle's name.
        name: String,
    },
    /// An obstacle mesh the collision library refuses (the reason is its own).
    #[error("obstacle {name}: {reason}")]
    BadMesh {
        /// The obstacle's name.
        name: String,
        /// Why the mesh was refused.
        reason: String,
    },
}

/// A static obstacle: a triangle mesh placed in the world.
#[derive(Clone)]
pub struct Obstacle {
    /// Name for results.
    pub name: String,
    /// The mesh in its own frame.
    pub mesh: Arc<TriMesh>,
    /// A closed, oriented copy for inside tests, when the mesh is closed.
    pub solid: Option<Arc<TriMesh>>,
    /// Obstacle frame to world.
    pub pose: Pose,
    /// Material name.
    pub material: String,
}

impl std::fmt::Debug for Obstacle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Obstacle").field("name", &self.name).field("triangles", &self.mesh.num_triangles()).finish()
    }
}

impl Obstacle {
    /// An obstacle from vertices (m) and triangles, placed at `pose` in the world.
    pub fn new(name: &str, vertices: Vec<crate::math::Pt3>, triangles: Vec<[u32; 3]>, pose: Pose, material: &str) -> Result<Self, WorkcellError> {
        if triangles.is_empty() {
            return Err(WorkcellError::NoTriangles { name: name.to_owned() });
        }
        let solid = crate::object::closed_and_oriented(&triangles)
            .then(|| {
                TriMesh::with_flags(
                    vertices.clone(),
                    triangles.clone(),
                    parry3d_f64::shape::TriMeshFlags::HALF_EDGE_TOPOLOGY | parry3d_f64::shape::TriMeshFlags::ORIENTED,
                )
                .ok()
            })
            .flatten()
            .map(Arc::new);
        let mesh = TriMesh::new(vertices, triangles).map_err(|e| WorkcellError::BadMesh { name: name.to_owned(), reason: e.to_string() })?;
        Ok(Self { name: name.to_owned(), mesh: Arc::new(mesh), solid, pose, material: material.to_owned() })
    }
}

/// The world around the object. The default is the paper's isolated setting: the object alone,
/// at the world origin, with a free-floating hand.
#[derive(Clone, Debug, Default)]
pub struct Workcell {
    /// Object frame to world.
    pub object_pose: Pose,
    /// The obstacles (a table is one).
    pub obstacles: Vec<Obstacle>,
    /// The arm carrying the hand, if any; its base pose is in the world.
    pub arm: Option<SerialArm>,
}

impl Workcell {
    /// The bodies of the plan (object first, then the obstacles in order), in the object frame.
    pub fn world(&self, object: &GraspObject) -> World {
        let to_obj = self.object_pose.inverse();
        let mut bodies: Vec<Body> = vec![mesh_body(BodyKind::Object, object.mesh.clone(), object.solid().cloned(), Pose::identity())];
        for (i, o) in self.obstacles.iter().enumerate() {
            bodies.push(mesh_body(BodyKind::Obstacle(i), o.mesh.clone(), o.solid.clone(), to_obj * o.pose));
        }
        World { bodies }
    }

    /// The collision-free arm configuration nearest the arm's home that puts the palm at
    /// `palm` (object frame), or `None` when there is no arm or none reaches it.
    ///
    /// Arm links are checked against the object and every obstacle (not against the hand or
    /// themselves).
    pub fn reach(&self, world: &World, palm: &Pose) -> Option<Vec<f64>> {
        let arm = self.arm.as_ref()?;
        let to_obj = self.object_pose.inverse();
        let target = self.object_pose * palm;
        let mut solutions = arm.inverse(&target);
        solutions.retain(|q| !arm_collides(arm, q, world, &to_obj));
        arm.nearest(&solutions, &arm.home)
    }
}

fn arm_collides(arm: &SerialArm, q: &[f64], world: &World, to_obj: &Pose) -> bool {
    arm.forward(q).iter().zip(&arm.links).any(|(pose, link): (&Pose, &Link)| world.intersects(link, &(to_obj * pose)))
}
