//! `WasmSurface`: [`isovol::surface::SurfaceSession`] behind wasm-bindgen (marshalling only).
//! Requests and reports cross as camelCase JSON of the session's types; meshes and nets as flat
//! typed arrays.

use isovol::Error;
use isovol::mesh::TriMesh;
use isovol::mesh::io::{MeshFormat, write_mesh_bytes};
use isovol::surface::examples::{VaseOptions, cube, sphere_cube, vase};
use isovol::surface::json::{from_json, to_json};
use isovol::surface::{Surface, SurfaceSession};
use js_sys::{Float64Array, Object, Reflect, Uint8Array, Uint32Array};
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

use crate::errors::{arg, to_js};
use crate::wire::{f32_triples, f64_triples, json};

/// Control points per side the examples accept (6 n² points in all).
const MAX_EXAMPLE_SIDE: usize = 512;

/// A closed B-spline surface and its editing session.
#[wasm_bindgen]
pub struct WasmSurface {
    session: SurfaceSession,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ExampleOptions {
    n: Option<usize>,
    degree: Option<usize>,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct PatchInfo {
    name: Option<String>,
    degree: [usize; 2],
    size: [usize; 2],
}

fn set(o: &Object, key: &str, value: &JsValue) {
    let _ = Reflect::set(o, &key.into(), value);
}

#[wasm_bindgen]
impl WasmSurface {
    /// Parses `.surface.json` text.
    #[wasm_bindgen(js_name = fromJson)]
    pub fn from_json_text(text: &str) -> Result<WasmSurface, JsValue> {
        let surface = from_json(text).map_err(to_js)?;
        WasmSurface::open(surface)
    }

    /// One of the built-in examples: `cube` (the paper's, 6 bicubic n×n patches, default
    /// n = 15), `sphere` (the cube's points pushed onto a sphere), `vase`.
    pub fn example(name: &str, options: &str) -> Result<WasmSurface, JsValue> {
        let o: ExampleOptions = if options.trim().is_empty() {
            ExampleOptions {
                n: None,
                degree: None,
            }
        } else {
            serde_json::from_str(options).map_err(|e| to_js(arg("options", e.to_string())))?
        };
        let degree = o.degree.unwrap_or(3);
        let n = o.n.unwrap_or(15);
        if !(1..=5).contains(&degree) {
            return Err(to_js(arg("options.degree", format!("{degree}; use 1..=5"))));
        }
        if n > MAX_EXAMPLE_SIDE {
            return Err(to_js(arg(
                "options.n",
                format!("{n} control points per side; the limit is {MAX_EXAMPLE_SIDE}"),
            )));
        }
        let surface = match name {
            "cube" => cube(n, degree),
            "sphere" => sphere_cube(n, degree),
            "vase" => {
                if o.n.is_some() || o.degree.is_some() {
                    return Err(to_js(arg("options", "the vase takes no options")));
                }
                vase(&VaseOptions::default())
            }
            other => {
                return Err(to_js(arg(
                    "name",
                    format!("`{other}`: use 'cube', 'sphere' or 'vase'"),
                )));
            }
        }
        .map_err(|e| to_js(rename(e, "options.n")))?;
        WasmSurface::open(surface)
    }

    /// The exact enclosed volume now.
    pub fn volume(&self) -> f64 {
        self.session.volume()
    }

    /// `[{ name, degree, size }]` per patch, as JSON.
    pub fn patches(&self) -> Result<String, JsValue> {
        let info: Vec<PatchInfo> = self
            .session
            .surface()
            .patches()
            .iter()
            .map(|p| PatchInfo {
                name: p.name().map(str::to_string),
                degree: p.degree(),
                size: p.size(),
            })
            .collect();
        json(&info)
    }

    /// Control points referenced by the patches.
    #[wasm_bindgen(js_name = pointCount)]
    pub fn point_count(&self) -> u32 {
        self.session.surface().referenced_points() as u32
    }

    /// The finest multiresolution level `n` (levels `0..=n`), or `undefined` for knots that are
    /// not uniform with `p·2^n` spans.
    pub fn levels(&self) -> Option<u32> {
        self.session.levels().map(|n| n as u32)
    }

    /// A triangle mesh for drawing and picking: `{ positions, normals (Float32Array),
    /// indices (Uint32Array), patch (Uint32Array, per triangle), uv (Float64Array, u, v of
    /// each triangle's three corners) }`.
    pub fn tessellate(&self, samples_per_span: u32) -> Result<Object, JsValue> {
        let t = self
            .session
            .surface()
            .tessellation(samples_per_span as usize)
            .map_err(|e| to_js(rename(e, "samplesPerSpan")))?;
        let positions = &t.mesh.positions;
        let triangles = &t.mesh.triangles;
        let normals = isovol::mesh::vertex_normals(positions, triangles);
        let indices: Vec<u32> = triangles.iter().flatten().copied().collect();
        let uv: Vec<f64> = t.triangle_uv.iter().flatten().flatten().copied().collect();
        let o = Object::new();
        set(&o, "positions", &f32_triples(positions));
        set(&o, "normals", &f32_triples(&normals));
        set(&o, "indices", &Uint32Array::from(&indices[..]));
        set(&o, "patch", &Uint32Array::from(&t.triangle_patch[..]));
        set(&o, "uv", &Float64Array::from(&uv[..]));
        Ok(o)
    }

    /// The control net of a scale (JSON, as in `edit`): `{ points (Float64Array, x, y, z per
    /// coarse index; NaN where unused), edges (Uint32Array, pairs), exact }`.
    #[wasm_bindgen(js_name = controlNet)]
    pub fn control_net(&mut self, scale: &str) -> Result<Object, JsValue> {
        let scale = self.session.scale_from_json(scale).map_err(to_js)?;
        let net = self.session.control_net(&scale).map_err(to_js)?;
        let edges: Vec<u32> = net.edges.iter().flatten().copied().collect();
        let o = Object::new();
        set(&o, "points", &f64_triples(&net.points));
        set(&o, "edges", &Uint32Array::from(&edges[..]));
        set(&o, "exact", &net.exact.into());
        Ok(o)
    }

    /// One edit (JSON request, see `SurfaceSession::edit_from_json`); returns the report as JSON.
    pub fn edit(&mut self, request: &str) -> Result<String, JsValue> {
        let edit = self.session.edit_from_json(request).map_err(to_js)?;
        let report = self.session.edit(&edit).map_err(to_js)?;
        json(&report)
    }

    /// The surface point `S_patch(u, v)` as `[x, y, z]`.
    pub fn eval(&self, patch: u32, u: f64, v: f64) -> Result<Float64Array, JsValue> {
        let p = self
            .session
            .surface()
            .eval(patch as usize, u, v)
            .map_err(to_js)?;
        Ok(Float64Array::from(&p.to_array()[..]))
    }

    /// The fine control points, x, y, z per point.
    pub fn points(&self) -> Float64Array {
        f64_triples(self.session.surface().points())
    }

    /// `.surface.json` text of the surface now.
    #[wasm_bindgen(js_name = toJson)]
    pub fn to_json_text(&self) -> String {
        to_json(self.session.surface())
    }

    /// A tessellation written as `format` (`glb`, `gltf`, `obj`, `stl`, `ply`, `off`).
    #[wasm_bindgen(js_name = exportMesh)]
    pub fn export_mesh(&self, format: &str, samples_per_span: u32) -> Result<Uint8Array, JsValue> {
        let format = MeshFormat::from_extension(format).ok_or_else(|| {
            to_js(Error::UnsupportedFormat(format!(
                "`{format}`: use glb, gltf, obj, stl, ply or off"
            )))
        })?;
        let mesh: TriMesh = self
            .session
            .surface()
            .tessellate(samples_per_span as usize)
            .map_err(|e| to_js(rename(e, "samplesPerSpan")))?;
        let bytes = write_mesh_bytes(&mesh, format).map_err(to_js)?;
        Ok(Uint8Array::from(&bytes[..]))
    }
}

impl WasmSurface {
    fn open(surface: Surface) -> Result<WasmSurface, JsValue> {
        Ok(WasmSurface {
            session: SurfaceSession::new(surface).map_err(to_js)?,
        })
    }
}

/// An argument error under the name the JS caller used.
fn rename(e: Error, name: &str) -> Error {
    match e {
        Error::InvalidArgument { message, .. } => arg(name, message),
        other => other,
    }
}
