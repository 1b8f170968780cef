//! A mesh file as read ([`Asset`]): the surface the deformer works on, and what writing the
//! file back needs (its own vertex layout, and for glTF the whole document).

use std::path::Path;

use glam::DVec3;

use super::gltf::Scene;
use super::{MeshFormat, check_file_size, gltf, read_bytes_of, write_mesh_bytes};
use crate::mesh::TriMesh;
use crate::mesh::weld::{Weld, weld};
use crate::{Error, Result};

/// How [`read_asset`] reads a file.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReadOptions {
    /// Weld tolerance, relative to the bounding-box diagonal (default `0`: only bitwise-equal
    /// positions weld; at most [`crate::mesh::weld::MAX_WELD_TOLERANCE`]). See
    /// [`crate::mesh::weld`].
    pub weld: f64,
}

/// A mesh file as read: its vertices as stored, the welded surface the deformer sees, and (for
/// glTF) the document, so that the deformed file can be written with everything else kept.
pub struct Asset {
    stored: TriMesh,
    weld: Weld,
    surface: TriMesh,
    format: MeshFormat,
    scene: Option<Scene>,
    /// An OBJ's own text, rewritten on output (`vt`, `vn`, materials and groups kept).
    obj_source: Option<Vec<u8>>,
    /// A PLY's own bytes, rewritten on output (extra properties, polygons, other elements kept).
    ply_source: Option<Vec<u8>>,
}

impl std::fmt::Debug for Asset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Asset")
            .field("format", &self.format)
            .field("stored_vertices", &self.stored.positions.len())
            .field("welded_vertices", &self.weld.welded)
            .field("faces", &self.stored.triangles.len())
            .field("scene", &self.scene.is_some())
            .finish()
    }
}

/// Reads a mesh file as an [`Asset`], choosing the format by content (then by extension). A
/// glTF's external buffers (and, when writing, images) are read from the file's directory.
pub fn read_asset(path: &Path, options: &ReadOptions) -> Result<Asset> {
    let (bytes, format) = read_bytes_of(path)?;
    read_with_base(
        &bytes,
        format,
        Some(path.parent().unwrap_or(Path::new(""))),
        options,
    )
}

/// Reads an [`Asset`] from bytes in a known format; a glTF document may then only use
/// embedded data (`data:` URIs or the GLB binary chunk).
pub fn read_asset_bytes(bytes: &[u8], format: MeshFormat, options: &ReadOptions) -> Result<Asset> {
    read_with_base(bytes, format, None, options)
}

fn read_with_base(
    bytes: &[u8],
    format: MeshFormat,
    base: Option<&Path>,
    options: &ReadOptions,
) -> Result<Asset> {
    check_file_size(format.name(), bytes.len() as u64)?;
    let (stored, scene) = match format {
        MeshFormat::Gltf | MeshFormat::Glb => {
            let (mesh, scene) = gltf::read_scene(bytes, format, base)?;
            (mesh, Some(scene))
        }
        _ => (super::read_with_base(bytes, format, base)?, None),
    };
    stored.check()?;
    // glTF: each mesh instance welds on its own (objects that touch stay apart).
    let groups: Vec<_> = scene
        .as_ref()
        .map(|s| s.instances.iter().map(|i| i.vertices.clone()).collect())
        .unwrap_or_default();
    let (surface, weld) = weld(&stored, &groups, options.weld)?;
    Ok(Asset {
        stored,
        weld,
        surface,
        format,
        scene,
        obj_source: (format == MeshFormat::Obj).then(|| bytes.to_vec()),
        ply_source: (format == MeshFormat::Ply).then(|| bytes.to_vec()),
    })
}

impl AsRef<Asset> for Asset {
    fn as_ref(&self) -> &Asset {
        self
    }
}

impl Asset {
    /// A mesh that came from no file, as an asset: every vertex its own surface vertex (no
    /// weld), written back as one mesh.
    pub fn from_surface(mesh: TriMesh) -> Result<Asset> {
        mesh.check()?;
        Ok(Asset {
            weld: Weld::identity(mesh.positions.len()),
            stored: mesh.clone(),
            surface: mesh,
            format: MeshFormat::Off,
            scene: None,
            obj_source: None,
            ply_source: None,
        })
    }

    /// The welded surface: what volumes, closedness and the deformer see.
    pub fn surface(&self) -> &TriMesh {
        &self.surface
    }

    /// The mesh as the file stores it (every split vertex, all primitives flattened into one
    /// mesh in world space).
    pub fn stored(&self) -> &TriMesh {
        &self.stored
    }

    /// Which stored vertex is which surface vertex.
    pub fn weld(&self) -> &Weld {
        &self.weld
    }

    /// The format read.
    pub fn format(&self) -> MeshFormat {
        self.format
    }

    /// Whether writing to glTF/GLB writes the whole document back (a glTF input) rather than
    /// one bare mesh.
    pub fn has_scene(&self) -> bool {
        self.scene.is_some()
    }

    /// The stored mesh with its vertices moved to `positions` (one per surface vertex).
    pub fn stored_mesh(&self, positions: &[DVec3]) -> Result<TriMesh> {
        Ok(TriMesh {
            positions: self.weld.expand(positions)?,
            triangles: self.stored.triangles.clone(),
        })
    }

    /// The file, deformed: `positions` are the surface's (one per welded vertex). A glTF
    /// input written as glTF/GLB keeps its document (docs/assets.md lists what is kept), an OBJ
    /// written as OBJ its own text (`vt`, `vn` recomputed, `mtllib`, `usemtl`, groups), a PLY
    /// written as PLY its own layout (extra vertex properties, polygons, other elements and the
    /// encoding kept; `nx ny nz` recomputed); any other combination writes the stored layout as
    /// one mesh of `format`.
    pub fn write_bytes(&self, positions: &[DVec3], format: MeshFormat) -> Result<Vec<u8>> {
        let mesh = self.stored_mesh(positions)?;
        match (&self.scene, format) {
            (Some(scene), MeshFormat::Gltf | MeshFormat::Glb) => {
                mesh.check()?;
                super::gltf_scene::write(scene, &mesh, &self.weld, format)
            }
            (None, MeshFormat::Obj) if self.obj_source.is_some() => {
                mesh.check()?;
                super::obj::rewrite(self.obj_source.as_deref().unwrap_or_default(), &mesh)
            }
            (None, MeshFormat::Ply) if self.ply_source.is_some() => {
                mesh.check()?;
                super::ply_rewrite::rewrite(self.ply_source.as_deref().unwrap_or_default(), &mesh)
            }
            _ => write_mesh_bytes(&mesh, format),
        }
    }

    /// The file with `frames` (each one position per surface vertex) baked in as morph targets
    /// and an animation named `name` that shows frame `k` at `times[k]` seconds, target `k`
    /// named `target_names[k]`; glTF or GLB only. A glTF input keeps its document, any other
    /// input becomes one mesh. What is written is in `gltf_bake`'s docs (docs/bake.md).
    pub fn write_animation_bytes(
        &self,
        frames: &[Vec<DVec3>],
        times: &[f64],
        target_names: &[String],
        name: &str,
        format: MeshFormat,
    ) -> Result<Vec<u8>> {
        if !matches!(format, MeshFormat::Gltf | MeshFormat::Glb) {
            return Err(Error::UnsupportedFormat(format!(
                "an animation is written as glTF (.glb or .gltf), not {}",
                format.name()
            )));
        }
        if let Some(f) = frames.iter().find(|f| f.len() != self.weld.welded) {
            return Err(Error::arg(
                "frames",
                format!(
                    "{} positions for a surface of {} welded vertices",
                    f.len(),
                    self.weld.welded
                ),
            ));
        }
        let animation = super::gltf_bake::Animation {
            name,
            times,
            target_names,
        };
        match &self.scene {
            Some(scene) => {
                super::gltf_bake::write(scene, &self.stored, frames, &self.weld, &animation, format)
            }
            None => {
                // One mesh in a document of its own, read back as a scene (its rest positions
                // rounded to the f32 that glTF stores).
                let bytes = gltf::write(&self.stored, MeshFormat::Glb)?;
                let (rest, scene) = gltf::read_scene(&bytes, MeshFormat::Glb, None)?;
                super::gltf_bake::write(&scene, &rest, frames, &self.weld, &animation, format)
            }
        }
    }

    /// [`Asset::write_bytes`] to a file, the format chosen by its extension.
    pub fn write(&self, positions: &[DVec3], path: &Path) -> Result<()> {
        let format = super::output_format(path)?;
        let bytes = self.write_bytes(positions, format)?;
        std::fs::write(path, bytes).map_err(|source| Error::Io {
            path: path.display().to_string(),
            source,
        })
    }
}
