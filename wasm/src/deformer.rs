//! `WasmDeformer`: [`isovol::session::Session`] behind wasm-bindgen.

use std::cell::RefCell;
use std::rc::Rc;

use glam::DVec3;
use isovol::corrector::VolumeScope;
use isovol::ffd::presets::Preset;
use isovol::mesh::TriMesh;
use isovol::mesh::io::{Asset, MeshFormat, ReadOptions, read_asset_bytes, write_mesh_bytes};
use isovol::session::{Falloff, Session, SessionOptions};
use isovol::take::bake::Baking;
use isovol::{Axis, Error};
use js_sys::{Float32Array, Float64Array, Promise, Uint8Array, Uint32Array};
use wasm_bindgen::prelude::*;

use crate::bake::WasmBake;
use crate::errors::{arg, to_js};
use crate::wire;
use isovol::mesh::Validation;
use serde::Serialize;

/// Whether this environment exposes WebGPU (`navigator.gpu`). An adapter may still be missing.
#[wasm_bindgen(js_name = webgpuExposed)]
pub fn webgpu_exposed() -> bool {
    let nav =
        js_sys::Reflect::get(&js_sys::global(), &"navigator".into()).unwrap_or(JsValue::UNDEFINED);
    !nav.is_undefined()
        && js_sys::Reflect::get(&nav, &"gpu".into()).is_ok_and(|g| !g.is_undefined())
}

/// The editing session: one mesh, its lattice, the correction settings and the last frame.
#[wasm_bindgen]
pub struct WasmDeformer {
    session: Rc<RefCell<Session>>,
    /// The file it was made from (its stored layout and, for glTF, its document), which
    /// exports are written through.
    asset: Option<Rc<Asset>>,
}

/// Opens the session on the backend its options ask for: WebGPU needs `navigator.gpu` and an
/// adapter; the session decides what a missing one means (`auto`: the CPU, `webgpu`: an error).
async fn create(
    mesh: TriMesh,
    options: &SessionOptions,
    asset: Option<Asset>,
) -> Result<WasmDeformer, Error> {
    let mut session = Session::new(mesh, options)?;
    if session.wants_gpu() {
        let device = if webgpu_exposed() {
            isovol::gpu::request_device()
                .await
                .map(|c| (c.device, c.queue))
        } else {
            Err(Error::GpuUnavailable(
                "WebGPU is not exposed here (no navigator.gpu)".into(),
            ))
        };
        session.attach_gpu(device)?;
    }
    Ok(WasmDeformer {
        session: Rc::new(RefCell::new(session)),
        asset: asset.map(Rc::new),
    })
}

/// Flat `x, y, z` triples, each finite.
fn vec3s(flat: &[f64], field: &str) -> Result<Vec<DVec3>, Error> {
    if !flat.len().is_multiple_of(3) {
        return Err(arg(
            field,
            format!("length {} is not a multiple of 3", flat.len()),
        ));
    }
    if let Some(i) = flat.iter().position(|x| !x.is_finite()) {
        return Err(arg(field, format!("entry {i} is not a finite number")));
    }
    Ok(flat
        .chunks_exact(3)
        .map(|c| DVec3::new(c[0], c[1], c[2]))
        .collect())
}

/// Welds `positions` (x, y, z per vertex) as the file readers do ([`isovol::mesh::weld::weld`]):
/// bitwise-equal positions for `tolerance` 0, else within `tolerance` × the bounding-box
/// diagonal (at most 0.1). Returns, for each vertex, its welded vertex, numbered in order of
/// first appearance (a welded vertex sits where its first vertex does). The three.js adapter
/// welds geometries with it.
#[wasm_bindgen(js_name = weldPositions)]
pub fn weld_positions(positions: Vec<f64>, tolerance: f64) -> Result<Vec<u32>, JsValue> {
    let points = vec3s(&positions, "geometry.position").map_err(to_js)?;
    let mesh = TriMesh::new(points, Vec::new()).map_err(to_js)?;
    let (_, weld) = isovol::mesh::weld::weld(&mesh, &[], tolerance).map_err(|e| match e {
        Error::InvalidArgument { message, .. } => to_js(arg("options.weldTolerance", message)),
        e => to_js(e),
    })?;
    Ok(weld.map)
}

/// One `[x, y, z]`.
fn vec3(flat: &[f64], field: &str) -> Result<DVec3, JsValue> {
    match vec3s(flat, field).map_err(to_js)?.as_slice() {
        [v] => Ok(*v),
        _ => Err(to_js(arg(field, "is [x, y, z]"))),
    }
}

impl WasmDeformer {
    /// [`WasmDeformer::from_arrays`] for Rust callers.
    pub async fn create_from_arrays(
        positions: &[f64],
        indices: &[u32],
        options: &str,
    ) -> Result<WasmDeformer, JsValue> {
        let points = vec3s(positions, "positions").map_err(to_js)?;
        if !indices.len().is_multiple_of(3) {
            let message = format!("length {} is not a multiple of 3", indices.len());
            return Err(to_js(arg("indices", message)));
        }
        let triangles = indices
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        let mesh = TriMesh::new(points, triangles).map_err(to_js)?;
        let options = SessionOptions::from_json(options).map_err(to_js)?;
        create(mesh, &options, None).await.map_err(to_js)
    }

    /// [`WasmDeformer::from_bytes`] for Rust callers (the browser tests).
    pub async fn create_from_bytes(
        bytes: &[u8],
        name: Option<&str>,
        options: &str,
    ) -> Result<WasmDeformer, JsValue> {
        let options = SessionOptions::from_json(options).map_err(to_js)?;
        let format = MeshFormat::detect(bytes, name).map_err(to_js)?;
        let read = ReadOptions {
            weld: options.weld.unwrap_or(0.0),
        };
        let asset = read_asset_bytes(bytes, format, &read).map_err(|e| match e {
            // The reader's weld tolerance is the option's.
            Error::InvalidArgument { name, message } if name == "weld" => Error::InvalidArgument {
                name: "options.weld".into(),
                message,
            },
            e => e,
        });
        let asset = asset.map_err(to_js)?;
        create(asset.surface().clone(), &options, Some(asset))
            .await
            .map_err(to_js)
    }

    fn with<T>(&self, f: impl FnOnce(&mut Session) -> Result<T, Error>) -> Result<T, JsValue> {
        f(&mut self.session.borrow_mut()).map_err(to_js)
    }
}

#[wasm_bindgen]
impl WasmDeformer {
    /// From file bytes (glb, gltf with embedded buffers, obj, stl, ply, off), the format sniffed
    /// from the content (`name` helps, e.g. `bunny.stl`). `options` is the JSON of
    /// `SessionOptions`: `{dims, basis, degree, knots, margin, preserve, backend, volume, weld}`.
    #[wasm_bindgen(js_name = fromBytes)]
    pub fn from_bytes(bytes: Vec<u8>, name: Option<String>, options: String) -> Promise {
        wasm_bindgen_futures::future_to_promise(async move {
            WasmDeformer::create_from_bytes(&bytes, name.as_deref(), &options)
                .await
                .map(JsValue::from)
        })
    }

    /// From flat arrays: `positions` (x, y, z per vertex), `indices` (three per triangle; empty
    /// for a point cloud).
    #[wasm_bindgen(js_name = fromArrays)]
    pub fn from_arrays(positions: Vec<f64>, indices: Vec<u32>, options: String) -> Promise {
        wasm_bindgen_futures::future_to_promise(async move {
            WasmDeformer::create_from_arrays(&positions, &indices, &options)
                .await
                .map(JsValue::from)
        })
    }

    /// Testing hook: from the next `update()` on, the WebGPU update kernel moves mesh vertex
    /// `vertex` by `offset` × the bounding-box diagonal per pass, so that the frame fails its
    /// volume check (`gpu_inaccurate`; `auto` redoes it on the CPU). No effect on the CPU.
    #[wasm_bindgen(js_name = injectGpuFaultForTesting)]
    pub fn inject_gpu_fault_for_testing(&self, vertex: u32, offset: f64) {
        if let Some(g) = self.session.borrow_mut().gpu_mut() {
            g.set_fault_for_testing(Some(isovol::gpu::GpuFault { vertex, offset }));
        }
    }

    /// Testing hook: panics (the panic hook records the message, the instance aborts), so the
    /// package's tests can check what a real panic becomes in JS.
    #[wasm_bindgen(js_name = panicForTesting)]
    pub fn panic_for_testing(&self) {
        panic!("panicForTesting: a deliberate panic");
    }

    /// Testing hook: destroys the WebGPU device (as a lost GPU would), so the next `update()`
    /// exercises the fallback to the CPU. No effect on the CPU backend.
    #[wasm_bindgen(js_name = destroyDeviceForTesting)]
    pub fn destroy_device_for_testing(&self) {
        if let Some(g) = self.session.borrow_mut().gpu_mut() {
            g.device_queue().0.destroy();
        }
    }

    /// `webgpu` or `cpu`.
    #[wasm_bindgen(getter)]
    pub fn backend(&self) -> String {
        self.session.borrow().backend().name().into()
    }

    /// Why that backend was chosen (or fallen back to).
    #[wasm_bindgen(getter, js_name = backendReason)]
    pub fn backend_reason(&self) -> String {
        self.session.borrow().backend_reason().into()
    }

    #[wasm_bindgen(getter, js_name = vertexCount)]
    pub fn vertex_count(&self) -> u32 {
        self.session.borrow().mesh().vertex_count() as u32
    }

    /// Vertices as the file stores them (before welding); `vertexCount` for arrays input.
    #[wasm_bindgen(getter, js_name = storedVertexCount)]
    pub fn stored_vertex_count(&self) -> u32 {
        match &self.asset {
            Some(a) => a.stored().vertex_count() as u32,
            None => self.vertex_count(),
        }
    }

    #[wasm_bindgen(getter, js_name = faceCount)]
    pub fn face_count(&self) -> u32 {
        self.session.borrow().mesh().face_count() as u32
    }

    /// Validation of the mesh as camelCase JSON.
    pub fn validation(&self) -> Result<String, JsValue> {
        wire::json(&ValidationJson::from(self.session.borrow().validation()))
    }

    /// Triangle indices.
    pub fn indices(&self) -> Uint32Array {
        let s = self.session.borrow();
        let flat: Vec<u32> = s.mesh().triangles.iter().flatten().copied().collect();
        Uint32Array::from(&flat[..])
    }

    /// Deformed positions after the last `update()` (rest positions before).
    pub fn positions(&self) -> Float32Array {
        wire::f32_triples(self.session.borrow().positions())
    }

    /// Deformed positions in f64.
    #[wasm_bindgen(js_name = positions64)]
    pub fn positions64(&self) -> Float64Array {
        wire::f64_triples(self.session.borrow().positions())
    }

    /// Unit vertex normals of the deformed mesh.
    pub fn normals(&self) -> Float32Array {
        wire::f32_triples(self.session.borrow().normals())
    }

    /// Lattice dims `[nu, nv, nw]`.
    #[wasm_bindgen(js_name = latticeDims)]
    pub fn lattice_dims(&self) -> Uint32Array {
        let d = self.session.borrow().lattice().dims();
        Uint32Array::from(&[d[0] as u32, d[1] as u32, d[2] as u32][..])
    }

    /// The user's control points (x, y, z per node, index `i + nu*(j + nv*k)`).
    #[wasm_bindgen(js_name = latticePoints)]
    pub fn lattice_points(&self) -> Float64Array {
        wire::f64_triples(self.session.borrow().lattice().points())
    }

    /// The rest control points.
    #[wasm_bindgen(js_name = latticeRestPoints)]
    pub fn lattice_rest_points(&self) -> Float64Array {
        wire::f64_triples(self.session.borrow().lattice().rest_points())
    }

    /// The corrected control points of the last `update()` (the user's before).
    #[wasm_bindgen(js_name = correctedPoints)]
    pub fn corrected_points(&self) -> Float64Array {
        wire::f64_triples(self.session.borrow().corrected_lattice().points())
    }

    /// Replaces the user's control points.
    #[wasm_bindgen(js_name = setLatticePoints)]
    pub fn set_lattice_points(&self, points: Vec<f64>) -> Result<(), JsValue> {
        let p = vec3s(&points, "points").map_err(to_js)?;
        self.with(|s| s.set_lattice_points(&p))
    }

    /// Moves the listed nodes by `(dx, dy, dz)`.
    #[wasm_bindgen(js_name = moveNodes)]
    pub fn move_nodes(&self, nodes: Vec<u32>, dx: f64, dy: f64, dz: f64) -> Result<(), JsValue> {
        self.with(|s| s.move_nodes(&nodes, DVec3::new(dx, dy, dz)))
    }

    /// Puts every control point back at rest and clears drags and pins.
    #[wasm_bindgen(js_name = resetLattice)]
    pub fn reset_lattice(&self) {
        self.session.borrow_mut().reset_lattice();
    }

    /// Applies a preset (`twist`, `bend` in degrees; `taper`, `squash` factors) along a box
    /// axis (`x`, `y`, `z`).
    pub fn preset(&self, name: &str, axis: &str, amount: f64) -> Result<(), JsValue> {
        let preset = Preset::from_name(name).map_err(to_js)?;
        let a = axis
            .chars()
            .next()
            .and_then(Axis::from_char)
            .filter(|_| axis.len() == 1)
            .ok_or_else(|| to_js(arg("axis", format!("`{axis}` is not x, y or z"))))?;
        self.with(|s| s.apply_preset(preset, a, amount))
    }

    /// The corrected lattice of the last update as `.lattice.json` (the user's before).
    #[wasm_bindgen(js_name = correctedLatticeJson)]
    pub fn corrected_lattice_json(&self) -> String {
        isovol::ffd::json::to_json(self.session.borrow().corrected_lattice())
    }

    /// The user's lattice as `.lattice.json`.
    #[wasm_bindgen(js_name = latticeJson)]
    pub fn lattice_json(&self) -> String {
        self.session.borrow().lattice_json()
    }

    /// Loads a `.lattice.json` as the user's lattice (`Session::load_lattice_json`).
    #[wasm_bindgen(js_name = setLatticeJson)]
    pub fn set_lattice_json(&self, text: &str) -> Result<(), JsValue> {
        self.with(|s| s.load_lattice_json(text))
    }

    /// A new lattice at rest from lattice options JSON (`Session::configure`).
    pub fn configure(&self, options: &str) -> Result<(), JsValue> {
        let o = SessionOptions::from_json(options).map_err(to_js)?;
        self.with(|s| s.configure(&o))
    }

    /// Axes of the volume correction: `xyz`, `xy`, `z`, ... or `none`.
    #[wasm_bindgen(js_name = setPreserve)]
    pub fn set_preserve(&self, axes: &str) -> Result<(), JsValue> {
        self.with(|s| s.set_preserve(axes))
    }

    /// The volume-correction axes, e.g. `xyz` (`none` when off).
    #[wasm_bindgen(getter)]
    pub fn preserve(&self) -> String {
        let axes: String = self
            .session
            .borrow()
            .preserve()
            .iter()
            .map(|a| a.to_string())
            .collect();
        if axes.is_empty() { "none".into() } else { axes }
    }

    /// Whose volume is kept when the mesh has several objects: `total` or `each`.
    #[wasm_bindgen(js_name = setVolumeScope)]
    pub fn set_volume_scope(&self, scope: &str) -> Result<(), JsValue> {
        let scope = VolumeScope::parse(scope, "volume").map_err(to_js)?;
        self.session.borrow_mut().set_volume_scope(scope);
        Ok(())
    }

    /// `total` or `each`.
    #[wasm_bindgen(getter, js_name = volumeScope)]
    pub fn volume_scope(&self) -> String {
        match self.session.borrow().volume_scope() {
            VolumeScope::Each => "each".into(),
            _ => "total".into(),
        }
    }

    /// Objects of the mesh (vertex-connected components).
    #[wasm_bindgen(getter, js_name = objectCount)]
    pub fn object_count(&self) -> u32 {
        self.session.borrow().object_count() as u32
    }

    /// The volume to keep (`undefined`: the rest volume).
    #[wasm_bindgen(js_name = setReferenceVolume)]
    pub fn set_reference_volume(&self, volume: Option<f64>) -> Result<(), JsValue> {
        self.with(|s| s.set_reference_volume(volume))
    }

    /// The volume to keep, or `undefined` for the rest volume.
    #[wasm_bindgen(getter, js_name = referenceVolume)]
    pub fn reference_volume(&self) -> Option<f64> {
        self.session.borrow().reference_volume()
    }

    /// Drags the rest-surface point nearest to `source` to `target` (each `[x, y, z]`); returns
    /// the new constraint's index (move its target with `setDragTarget`).
    pub fn drag(&self, source: Vec<f64>, target: Vec<f64>) -> Result<u32, JsValue> {
        let (source, target) = (vec3(&source, "source")?, vec3(&target, "target")?);
        self.with(|s| s.drag(source, target)).map(|i| i as u32)
    }

    /// Pins the rest-surface point nearest to `point` where the current (deformed) mesh shows
    /// it, so later edits keep it there; returns its index among drags and pins.
    pub fn pin(&self, point: Vec<f64>) -> Result<u32, JsValue> {
        let point = vec3(&point, "point")?;
        self.with(|s| s.pin(point)).map(|i| i as u32)
    }

    /// Moves the target of drag `index`.
    #[wasm_bindgen(js_name = setDragTarget)]
    pub fn set_drag_target(&self, index: u32, target: Vec<f64>) -> Result<(), JsValue> {
        let target = vec3(&target, "target")?;
        self.with(|s| s.set_drag_target(index as usize, target))
    }

    /// Removes every drag and pin.
    #[wasm_bindgen(js_name = clearDrags)]
    pub fn clear_drags(&self) {
        self.session.borrow_mut().clear_drags();
    }

    /// Sets both weight settings: a falloff (`center` `[x, y, z]` and `radius`; no `center`:
    /// none) and fixed nodes (one byte per node, non-zero = fixed; empty: none).
    #[wasm_bindgen(js_name = setWeights)]
    pub fn set_weights(
        &self,
        center: Option<Vec<f64>>,
        radius: f64,
        fixed: Vec<u8>,
    ) -> Result<(), JsValue> {
        let falloff = match center {
            Some(c) => Some(Falloff {
                center: vec3(&c, "falloff.center")?,
                radius,
            }),
            None => None,
        };
        let fixed = (!fixed.is_empty()).then(|| fixed.iter().map(|&m| m != 0).collect());
        self.with(|s| s.set_weights(falloff, fixed))
    }

    /// Deforms by the user's lattice and corrects the volume on the current backend, with the
    /// session's fallback to the CPU (`Session::finish_frame`). The session stays usable while
    /// the GPU works: edits apply to the next frame; a new lattice structure is refused (`busy`).
    /// `readback: false` keeps a WebGPU frame's outputs on the GPU (`gpuOutputs()`), reading
    /// back only its 144-byte state (`Session::begin_frame_on_gpu`).
    pub fn update(&self, readback: Option<bool>) -> Promise {
        let session = self.session.clone();
        wasm_bindgen_futures::future_to_promise(async move {
            let frame = if readback.unwrap_or(true) {
                session.borrow_mut().begin_frame()
            } else {
                session.borrow_mut().begin_frame_on_gpu()
            };
            let frame = frame.map_err(to_js)?;
            let frame = frame.run().await;
            session
                .borrow_mut()
                .finish_frame(frame)
                .map(|_| JsValue::UNDEFINED)
                .map_err(to_js)
        })
    }

    /// The GPU's output buffers as JS objects, `{device, positions, normals, indices,
    /// jacobians, vertexCount, indexCount}` (`GPUDevice`, `GPUBuffer`s; layout in `GpuOutputs`), or
    /// `undefined` on the CPU backend and while an update runs.
    #[wasm_bindgen(js_name = gpuOutputs)]
    pub fn gpu_outputs(&self) -> JsValue {
        let s = self.session.borrow();
        let Some(out) = s.gpu_outputs() else {
            return JsValue::UNDEFINED;
        };
        let handles = (
            out.device.as_webgpu(),
            out.positions.as_webgpu(),
            out.normals.as_webgpu(),
            out.indices.as_webgpu(),
            out.jacobians.as_webgpu(),
        );
        let (Some(device), Some(positions), Some(normals), Some(indices), Some(jacobians)) =
            handles
        else {
            return JsValue::UNDEFINED;
        };
        let o = js_sys::Object::new();
        let set = |k: &str, v: &JsValue| {
            let _ = js_sys::Reflect::set(&o, &k.into(), v);
        };
        set("device", device.as_ref());
        set("positions", positions.as_ref());
        set("normals", normals.as_ref());
        set("indices", indices.as_ref());
        set("jacobians", jacobians.as_ref());
        set("vertexCount", &out.vertex_count.into());
        set("indexCount", &out.index_count.into());
        o.into()
    }

    /// Whether `positions()` and `normals()` are the last update's (false after one kept on
    /// the GPU).
    #[wasm_bindgen(getter, js_name = positionsCurrent)]
    pub fn positions_current(&self) -> bool {
        self.session.borrow().positions_current()
    }

    /// The last update's report as camelCase JSON (`FrameReport`; `null` before the first).
    pub fn report(&self) -> Result<String, JsValue> {
        wire::json(&self.session.borrow().report())
    }

    /// The vertices where the current (corrected) deformation folds (Jacobian determinant ≤ 0),
    /// ascending: the last CPU frame's, or checked now by the per-cell bound.
    #[wasm_bindgen(js_name = foldedVertices)]
    pub fn folded_vertices(&self) -> Result<Uint32Array, JsValue> {
        let folded = self.session.borrow().folded_vertices().map_err(to_js)?;
        Ok(Uint32Array::from(&folded[..]))
    }

    /// Jacobian determinant of the current (corrected) deformation at each vertex, for fold-over
    /// warnings: non-positive means the lattice folds there.
    #[wasm_bindgen(js_name = jacobianDeterminants)]
    pub fn jacobian_determinants(&self) -> Float32Array {
        let d: Vec<f32> = self
            .session
            .borrow()
            .fold_determinants()
            .iter()
            .map(|&d| d as f32)
            .collect();
        Float32Array::from(&d[..])
    }

    /// The deformed mesh in a file format: `glb`, `gltf`, `obj`, `stl`, `ply`, `off`. A deformer
    /// made from file bytes writes the file's own vertex layout; from a glTF, as glb/gltf, its
    /// whole document (nodes, materials, textures, UVs, skins, animations).
    #[wasm_bindgen(js_name = exportMesh)]
    pub fn export_mesh(&self, format: &str) -> Result<Uint8Array, JsValue> {
        let f = MeshFormat::from_extension(format).ok_or_else(|| {
            to_js(Error::UnsupportedFormat(format!(
                "`{format}`: use glb, gltf, obj, stl, ply or off"
            )))
        })?;
        let session = self.session.borrow();
        let bytes = match &self.asset {
            Some(asset) => asset.write_bytes(session.positions(), f),
            None => write_mesh_bytes(&session.output_mesh(), f),
        };
        Ok(Uint8Array::from(&bytes.map_err(to_js)?[..]))
    }
}

#[wasm_bindgen]
impl WasmDeformer {
    /// Begins baking a take (`.take.json` text; without a `lattice` of its own it poses the
    /// session's current lattice) with the session's correction (axes, volume scope, weights,
    /// drags and pins) as they are now: a `WasmBake`, solved sample by sample.
    #[wasm_bindgen(js_name = beginBake)]
    pub fn begin_bake(&self, take: &str) -> Result<WasmBake, JsValue> {
        let take = isovol::take::json::from_json(take).map_err(to_js)?;
        let (lattice, correction) = {
            let session = self.session.borrow();
            let lattice = take
                .lattice
                .clone()
                .unwrap_or_else(|| session.lattice().clone());
            (lattice, session.correction().map_err(to_js)?)
        };
        let asset = match &self.asset {
            Some(asset) => asset.clone(),
            None => {
                Rc::new(Asset::from_surface(self.session.borrow().mesh().clone()).map_err(to_js)?)
            }
        };
        let baking = Baking::new(asset, take, lattice, correction).map_err(to_js)?;
        Ok(WasmBake::new(baking))
    }
}

/// [`Validation`] in the JS package's spelling.
#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ValidationJson {
    vertices: usize,
    faces: usize,
    edges: usize,
    boundary_edges: usize,
    non_manifold_edges: usize,
    inconsistent_edges: usize,
    degenerate_faces: usize,
    non_finite_vertices: usize,
    unreferenced_vertices: usize,
    shells: usize,
    signed_volume: Option<f64>,
    closed: bool,
}

impl From<&Validation> for ValidationJson {
    fn from(v: &Validation) -> Self {
        ValidationJson {
            vertices: v.vertices,
            faces: v.faces,
            edges: v.edges,
            boundary_edges: v.boundary_edges,
            non_manifold_edges: v.non_manifold_edges,
            inconsistent_edges: v.inconsistent_edges,
            degenerate_faces: v.degenerate_faces,
            non_finite_vertices: v.non_finite_vertices,
            unreferenced_vertices: v.unreferenced_vertices,
            shells: v.shells,
            signed_volume: v.signed_volume,
            closed: v.closed,
        }
    }
}
