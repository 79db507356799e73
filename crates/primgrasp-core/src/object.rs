//! The object to grasp: its real mesh (used for every collision and contact query), its
//! primitive model (used only to generate candidates), its material, mass and centre of gravity.

use std::sync::Arc;

use parry3d_f64::shape::{TriMesh, TriMeshFlags};

use crate::math::Pt3;
use crate::primitives::Primitive;

/// Why an object could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ObjectError {
    /// The mesh has no triangles, an index out of range, or a non-finite vertex.
    #[error("invalid mesh: {0}")]
    Mesh(String),
    /// Mass not finite or not > 0.
    #[error("mass must be finite and > 0, got {0}")]
    Mass(f64),
}

/// A graspable object, in its own frame (the plan frame).
#[derive(Clone)]
pub struct GraspObject {
    /// Name for reports.
    pub name: String,
    /// The triangle mesh, with its BVH built once.
    pub mesh: Arc<TriMesh>,
    /// The primitive model.
    pub primitives: Vec<Primitive>,
    /// Material name (looked up in the friction table).
    pub material: String,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of gravity (m, object frame).
    pub cog: Pt3,
    /// Largest distance from the CoG to any mesh vertex (m), derived: [`Self::max_radius`].
    max_radius: f64,
    /// The closed, oriented copy of the mesh, derived: [`Self::solid`].
    solid: Option<Arc<TriMesh>>,
}

impl std::fmt::Debug for GraspObject {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GraspObject")
            .field("name", &self.name)
            .field("triangles", &self.mesh.num_triangles())
            .field("primitives", &self.primitives.len())
            .field("material", &self.material)
            .field("mass", &self.mass)
            .field("cog", &self.cog)
            .finish()
    }
}

impl GraspObject {
    /// Build an object from vertices (m) and triangles (indices into `vertices`).
    pub fn new(
        name: &str,
        vertices: Vec<Pt3>,
        triangles: Vec<[u32; 3]>,
        primitives: Vec<Primitive>,
        material: &str,
        mass: f64,
        cog: Pt3,
    ) -> Result<Self, ObjectError> {
        if triangles.is_empty() {
            return Err(ObjectError::Mesh("no triangles".into()));
        }
        if let Some(v) = vertices.iter().find(|v| !v.coords.iter().all(|c| c.is_finite())) {
            return Err(ObjectError::Mesh(format!("non-finite vertex {v:?}")));
        }
        let n = vertices.len() as u32;
        if let Some(t) = triangles.iter().find(|t| t.iter().any(|&i| i >= n)) {
            return Err(ObjectError::Mesh(format!("triangle {t:?} indexes past the {n} vertices")));
        }
        if !(mass.is_finite() && mass > 0.0) {
            return Err(ObjectError::Mass(mass));
        }
        let max_radius = max_radius(&vertices, &cog);
        let solid = closed_and_oriented(&triangles)
            .then(|| TriMesh::with_flags(vertices.clone(), triangles.clone(), TriMeshFlags::HALF_EDGE_TOPOLOGY | TriMeshFlags::ORIENTED).ok())
            .flatten()
            .map(Arc::new);
        let mesh = TriMesh::with_flags(vertices, triangles, TriMeshFlags::empty()).map_err(|e| ObjectError::Mesh(e.to_string()))?;
        Ok(Self { name: name.to_owned(), mesh: Arc::new(mesh), primitives, material: material.to_owned(), mass, cog, max_radius, solid })
    }

    /// Largest distance from the CoG to any mesh vertex (m): the torque scale of the quality.
    pub fn max_radius(&self) -> f64 {
        self.max_radius
    }

    /// The same mesh with oriented pseudo-normals, for inside/outside tests, when the mesh is
    /// closed and consistently wound (`None` for open meshes, where "inside" is undefined).
    pub fn solid(&self) -> Option<&Arc<TriMesh>> {
        self.solid.as_ref()
    }

    /// Radius of a sphere about the mesh's bounding-box centre that contains the mesh (m).
    pub fn bounding_radius(&self) -> f64 {
        self.mesh.local_aabb().half_extents().norm()
    }
}

/// The largest distance (m) from `cog` to a vertex: [`GraspObject::max_radius`], the torque
/// scale of the wrench space (0 without vertices).
pub fn max_radius(vertices: &[Pt3], cog: &Pt3) -> f64 {
    vertices.iter().map(|v| (v - cog).norm()).fold(0.0, f64::max)
}

/// True when every directed edge appears exactly once and its reverse exactly once: the mesh is
/// closed (watertight by index) and consistently wound.
pub fn closed_and_oriented(triangles: &[[u32; 3]]) -> bool {
    let mut edges: Vec<(u32, u32)> = triangles.iter().flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])]).collect();
    edges.sort_unstable();
    if edges.windows(2).any(|w| w[0] == w[1]) {
        return false;
    }
    edges.iter().all(|&(a, b)| edges.binary_search(&(b, a)).is_ok())
}
