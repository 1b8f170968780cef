//! Mesh validation: is the mesh a closed, consistently oriented surface with a volume?

use serde::Serialize;

use super::TriMesh;

/// What [`validate`] found. Counts, so that an error can name how many edges are bad.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
#[non_exhaustive]
pub struct Validation {
    /// Number of vertices.
    pub vertices: usize,
    /// Number of triangles.
    pub faces: usize,
    /// Number of distinct undirected edges.
    pub edges: usize,
    /// Edges used by exactly one face.
    pub boundary_edges: usize,
    /// Edges used by three or more faces.
    pub non_manifold_edges: usize,
    /// Edges shared by two faces that traverse them in the same direction.
    pub inconsistent_edges: usize,
    /// Faces with a repeated index or (numerically) zero area.
    pub degenerate_faces: usize,
    /// Vertices with a NaN or infinite coordinate.
    pub non_finite_vertices: usize,
    /// Vertices referenced by no face.
    pub unreferenced_vertices: usize,
    /// Edge-connected components of the faces (shells).
    pub shells: usize,
    /// Signed volume relative to the centroid (see [`TriMesh::signed_volume`]); `None` when a
    /// coordinate is non-finite.
    pub signed_volume: Option<f64>,
    /// True when the mesh has faces, every edge is used by exactly two faces in opposite
    /// directions and all coordinates are finite: the enclosed volume is then well defined.
    pub closed: bool,
}

/// Validates a mesh (placeholder: the mesh I/O work fills this in).
pub fn validate(mesh: &TriMesh) -> Validation {
    Validation {
        vertices: mesh.vertex_count(),
        faces: mesh.face_count(),
        ..Default::default()
    }
}
