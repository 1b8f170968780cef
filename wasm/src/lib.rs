//! wasm-bindgen bindings of `isovol` for the npm package. Thin: it converts types (flat typed
//! arrays across the boundary), maps errors to JS `Error`s with a stable `code`, and picks the
//! backend (WebGPU where an adapter exists, the f64 CPU corrector otherwise, and the CPU again
//! if the device is lost). All logic lives in the `isovol` crate.

mod errors;

use std::cell::RefCell;
use std::rc::Rc;

use glam::DVec3;
use isovol::corrector::{
    Correction, Deformer, NodeWeights, PointConstraint, SurfacePoint, parse_axes,
};
use isovol::ffd::{Lattice, LatticeOptions, json, presets};
use isovol::gpu::GpuDeformer;
use isovol::mesh::io::{MeshFormat, read_mesh_bytes, write_mesh_bytes};
use isovol::mesh::{TriMesh, validate, vertex_normals};
use isovol::spline::{BasisKind, KnotKind};
use isovol::{Axis, Error};
use js_sys::{Float32Array, Float64Array, Promise, Uint8Array, Uint32Array};
use wasm_bindgen::prelude::*;

use errors::{arg, busy, to_js};
pub use errors::{install_panic_hook, last_panic};

/// Options of [`WasmDeformer::create`], parsed from JSON (all fields optional).
#[derive(Default)]
struct Options {
    dims: Option<[usize; 3]>,
    basis: Option<String>,
    degree: Option<[usize; 3]>,
    knots: Option<String>,
    margin: Option<f64>,
    preserve: Option<String>,
    backend: Option<String>,
}

fn triple(v: &serde_json::Value, field: &str) -> Result<Option<[usize; 3]>, Error> {
    match v {
        serde_json::Value::Null => Ok(None),
        serde_json::Value::Number(n) => {
            let n = n
                .as_u64()
                .ok_or_else(|| arg(field, "must be a positive integer"))?
                as usize;
            Ok(Some([n; 3]))
        }
        serde_json::Value::Array(a) if a.len() == 3 => {
            let mut out = [0; 3];
            for (o, x) in out.iter_mut().zip(a) {
                *o = x
                    .as_u64()
                    .ok_or_else(|| arg(field, "entries must be positive integers"))?
                    as usize;
            }
            Ok(Some(out))
        }
        _ => Err(arg(field, "must be a number or an array of three numbers")),
    }
}

fn parse_options(text: &str) -> Result<Options, Error> {
    if text.trim().is_empty() {
        return Ok(Options::default());
    }
    let v: serde_json::Value =
        serde_json::from_str(text).map_err(|e| arg("options", e.to_string()))?;
    let obj = v
        .as_object()
        .ok_or_else(|| arg("options", "must be an object"))?;
    let known = [
        "dims", "basis", "degree", "knots", "margin", "preserve", "backend",
    ];
    if let Some(k) = obj.keys().find(|k| !known.contains(&k.as_str())) {
        return Err(arg(
            &format!("options.{k}"),
            format!("unknown option (known: {})", known.join(", ")),
        ));
    }
    let s = |k: &str| -> Result<Option<String>, Error> {
        match obj.get(k) {
            None | Some(serde_json::Value::Null) => Ok(None),
            Some(serde_json::Value::String(s)) => Ok(Some(s.clone())),
            Some(_) => Err(arg(&format!("options.{k}"), "must be a string")),
        }
    };
    Ok(Options {
        dims: triple(
            obj.get("dims").unwrap_or(&serde_json::Value::Null),
            "options.dims",
        )?,
        basis: s("basis")?,
        degree: triple(
            obj.get("degree").unwrap_or(&serde_json::Value::Null),
            "options.degree",
        )?,
        knots: s("knots")?,
        margin: match obj.get("margin") {
            None | Some(serde_json::Value::Null) => None,
            Some(m) => Some(
                m.as_f64()
                    .filter(|m| m.is_finite() && *m >= 0.0)
                    .ok_or_else(|| arg("options.margin", "must be a non-negative number"))?,
            ),
        },
        preserve: s("preserve")?,
        backend: s("backend")?,
    })
}

fn lattice_options(o: &Options) -> Result<LatticeOptions, Error> {
    let mut l = LatticeOptions::default();
    if let Some(d) = o.dims {
        l.dims = d;
    }
    if let Some(d) = o.degree {
        l.degree = d;
    }
    if let Some(m) = o.margin {
        l.margin = m;
    }
    let knots = match o.knots.as_deref() {
        None | Some("uniform") => KnotKind::Uniform,
        Some("clamped") => KnotKind::Clamped,
        Some(k) => {
            return Err(arg(
                "options.knots",
                format!("`{k}`: use uniform or clamped"),
            ));
        }
    };
    l.basis = match o.basis.as_deref() {
        None | Some("bspline") => BasisKind::BSpline(knots),
        Some("bernstein") => BasisKind::Bernstein,
        Some(b) => {
            return Err(arg(
                "options.basis",
                format!("`{b}`: use bspline or bernstein"),
            ));
        }
    };
    Ok(l)
}

/// A drag or pin: a rest-surface point and its target.
#[derive(Clone, Copy)]
struct Drag {
    source: SurfacePoint,
    target: DVec3,
}

struct Inner {
    mesh: TriMesh,
    /// The user's lattice (what the gizmo edits); the corrected one is output only.
    lattice: Lattice,
    corrected: Option<Lattice>,
    cpu: Deformer,
    gpu: Option<GpuDeformer>,
    backend: &'static str,
    /// What the caller asked for: `auto` redoes refused GPU frames on the CPU.
    requested: &'static str,
    backend_reason: String,
    axes: Vec<Axis>,
    reference: Option<f64>,
    weights: Option<NodeWeights>,
    falloff: Option<(DVec3, f64)>,
    drags: Vec<Drag>,
    positions: Vec<DVec3>,
    normals: Vec<DVec3>,
    report: serde_json::Value,
    /// An `update()` is awaiting the GPU: calls that would rebuild or race it are refused.
    busy: bool,
}

impl Inner {
    fn correction(&self) -> Result<Correction, Error> {
        let mut c = Correction::default();
        c.axes = self.axes.clone();
        c.reference_volume = self.reference;
        c.weights = match self.falloff {
            Some((center, radius)) => {
                let w = NodeWeights::falloff(&self.lattice, center, radius)?;
                Some(match &self.weights {
                    Some(fixed) => {
                        let mask: Vec<bool> = fixed.inverse().iter().map(|&w| w == 0.0).collect();
                        w.with_fixed(&mask)?
                    }
                    None => w,
                })
            }
            None => self.weights.clone(),
        };
        c.constraints = self
            .drags
            .iter()
            .map(|d| PointConstraint {
                source: d.source,
                target: d.target,
            })
            .collect();
        Ok(c)
    }

    /// Makes `lattice` the user's lattice. A different box, dims, basis or degree re-embeds the
    /// mesh (on both backends; on failure nothing changes) and drops the per-node fixed mask;
    /// drags and pins are surface points and stay.
    fn replace_lattice(&mut self, lattice: Lattice) -> Result<(), Error> {
        let same = lattice.frame() == self.lattice.frame()
            && lattice.dims() == self.lattice.dims()
            && lattice.kind() == self.lattice.kind()
            && lattice.degree() == self.lattice.degree();
        let old = std::mem::replace(&mut self.lattice, lattice);
        if !same {
            if let Err(e) = self.rebuild() {
                self.lattice = old;
                return Err(e);
            }
            self.weights = None;
        }
        self.corrected = None;
        Ok(())
    }

    fn rebuild(&mut self) -> Result<(), Error> {
        self.cpu = Deformer::new(&self.mesh, &self.lattice)?;
        if let Some(g) = &self.gpu {
            let (device, queue) = g.device_queue();
            self.gpu = Some(GpuDeformer::new(
                &device,
                &queue,
                &self.mesh,
                &self.lattice,
            )?);
        }
        Ok(())
    }
}

fn now_ms() -> f64 {
    // `globalThis.performance` exists in browsers, workers and Node alike.
    let perf = js_sys::Reflect::get(&js_sys::global(), &"performance".into())
        .unwrap_or(JsValue::UNDEFINED);
    if perf.is_undefined() {
        return 0.0;
    }
    perf.unchecked_into::<web_sys::Performance>().now()
}

/// Whether this environment exposes WebGPU (`navigator.gpu`). An adapter may still be missing.
#[wasm_bindgen(js_name = webgpuExposed)]
pub fn webgpu_exposed() -> bool {
    let nav =
        js_sys::Reflect::get(&js_sys::global(), &"navigator".into()).unwrap_or(JsValue::UNDEFINED);
    !nav.is_undefined()
        && js_sys::Reflect::get(&nav, &"gpu".into()).is_ok_and(|g| !g.is_undefined())
}

/// The deformer: one mesh, its lattice, the correction settings and the last result.
#[wasm_bindgen]
pub struct WasmDeformer {
    inner: Rc<RefCell<Inner>>,
}

async fn open_gpu(mesh: &TriMesh, lattice: &Lattice) -> Result<GpuDeformer, Error> {
    if !webgpu_exposed() {
        return Err(Error::GpuUnavailable(
            "WebGPU is not exposed here (no navigator.gpu)".into(),
        ));
    }
    let ctx = isovol::gpu::request_device().await?;
    GpuDeformer::new(&ctx.device, &ctx.queue, mesh, lattice)
}

async fn create(mesh: TriMesh, options: &str) -> Result<WasmDeformer, Error> {
    // The core's stage timings read this clock (`Instant` does not work in wasm).
    isovol::time::set_clock(now_ms);
    let o = parse_options(options)?;
    let (lo, hi) = mesh
        .bounds()
        .ok_or_else(|| Error::InvalidMesh("the mesh has no vertices".into()))?;
    let lattice = Lattice::fit(lo, hi, &lattice_options(&o)?)?;
    let cpu = Deformer::new(&mesh, &lattice)?;
    let closed = cpu.validation().closed;
    let axes = match &o.preserve {
        Some(p) => parse_axes(p)?,
        None if closed => Axis::ALL.to_vec(),
        None => Vec::new(),
    };
    if !axes.is_empty() && !closed {
        return Err(
            Error::not_closed(cpu.validation()).with_hint("pass preserve: 'none' for a plain FFD")
        );
    }
    let (gpu, backend, requested, reason) = match o.backend.as_deref().unwrap_or("auto") {
        "cpu" => (None, "cpu", "cpu", "requested".to_string()),
        "webgpu" => (
            Some(open_gpu(&mesh, &lattice).await?),
            "webgpu",
            "webgpu",
            "requested".to_string(),
        ),
        "auto" => match open_gpu(&mesh, &lattice).await {
            Ok(g) => (
                Some(g),
                "webgpu",
                "auto",
                "a WebGPU adapter is available".to_string(),
            ),
            Err(e) => (None, "cpu", "auto", format!("WebGPU not used: {e}")),
        },
        b => {
            return Err(arg(
                "options.backend",
                format!("`{b}`: use auto, webgpu or cpu"),
            ));
        }
    };
    let positions = mesh.positions.clone();
    let normals = vertex_normals(&positions, &mesh.triangles);
    Ok(WasmDeformer {
        inner: Rc::new(RefCell::new(Inner {
            mesh,
            lattice,
            corrected: None,
            cpu,
            gpu,
            backend,
            requested,
            backend_reason: reason,
            axes,
            reference: None,
            weights: None,
            falloff: None,
            drags: Vec::new(),
            positions,
            normals,
            report: serde_json::Value::Null,
            busy: false,
        })),
    })
}

fn to_f32(v: &[DVec3]) -> Float32Array {
    let flat: Vec<f32> = v
        .iter()
        .flat_map(|p| [p.x as f32, p.y as f32, p.z as f32])
        .collect();
    Float32Array::from(&flat[..])
}

fn to_f64(v: &[DVec3]) -> Float64Array {
    let flat: Vec<f64> = v.iter().flat_map(|p| p.to_array()).collect();
    Float64Array::from(&flat[..])
}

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
        create(mesh, options).await.map_err(to_js)
    }

    /// [`WasmDeformer::from_bytes`] for Rust callers (the browser tests).
    pub async fn create_from_bytes(
        bytes: &[u8],
        name: Option<&str>,
        options: &str,
    ) -> Result<WasmDeformer, JsValue> {
        let format = MeshFormat::detect(bytes, name).map_err(to_js)?;
        let mesh = read_mesh_bytes(bytes, format).map_err(to_js)?;
        create(mesh, options).await.map_err(to_js)
    }
}

#[wasm_bindgen]
impl WasmDeformer {
    /// Testing hook: from the next `update()` on, the WebGPU update kernel moves mesh vertex
    /// `vertex` by `offset` × the bounding-box diagonal per pass, so that the frame fails its
    /// volume check (`gpu_inaccurate`; `auto` redoes it on the CPU). No effect on the CPU.
    #[wasm_bindgen(js_name = injectGpuFaultForTesting)]
    pub fn inject_gpu_fault_for_testing(&self, vertex: u32, offset: f64) {
        if let Some(g) = &mut self.inner.borrow_mut().gpu {
            g.set_fault_for_testing(Some(isovol::gpu::GpuFault { vertex, offset }));
        }
    }

    /// Testing hook: destroys the WebGPU device (as a lost GPU would), so the next `update()`
    /// exercises the fallback to the CPU. No effect on the CPU backend.
    #[wasm_bindgen(js_name = destroyDeviceForTesting)]
    pub fn destroy_device_for_testing(&self) {
        if let Some(g) = &self.inner.borrow().gpu {
            g.device_queue().0.destroy();
        }
    }

    /// From file bytes (glb, gltf with embedded buffers, obj, stl, ply, off), the format sniffed
    /// from the content (`name` helps, e.g. `bunny.stl`). `options` is JSON:
    /// `{dims, basis, degree, knots, margin, preserve, backend}`.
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

    /// `webgpu` or `cpu`.
    #[wasm_bindgen(getter)]
    pub fn backend(&self) -> String {
        self.inner.borrow().backend.to_string()
    }

    /// Why that backend was chosen (or fallen back to).
    #[wasm_bindgen(getter, js_name = backendReason)]
    pub fn backend_reason(&self) -> String {
        self.inner.borrow().backend_reason.clone()
    }

    #[wasm_bindgen(getter, js_name = vertexCount)]
    pub fn vertex_count(&self) -> u32 {
        self.inner.borrow().mesh.vertex_count() as u32
    }

    #[wasm_bindgen(getter, js_name = faceCount)]
    pub fn face_count(&self) -> u32 {
        self.inner.borrow().mesh.face_count() as u32
    }

    /// Validation of the mesh as JSON (counts of boundary / non-manifold edges, closed, volume).
    pub fn validation(&self) -> Result<String, JsValue> {
        serde_json::to_string(&validate(&self.inner.borrow().mesh))
            .map_err(|e| to_js(Error::Internal(format!("validation report: {e}"))))
    }

    /// Triangle indices.
    pub fn indices(&self) -> Uint32Array {
        let i = self.inner.borrow();
        let flat: Vec<u32> = i.mesh.triangles.iter().flatten().copied().collect();
        Uint32Array::from(&flat[..])
    }

    /// Deformed positions after the last `update()` (rest positions before).
    pub fn positions(&self) -> Float32Array {
        to_f32(&self.inner.borrow().positions)
    }

    /// Deformed positions in f64.
    #[wasm_bindgen(js_name = positions64)]
    pub fn positions64(&self) -> Float64Array {
        to_f64(&self.inner.borrow().positions)
    }

    /// Unit vertex normals of the deformed mesh.
    pub fn normals(&self) -> Float32Array {
        to_f32(&self.inner.borrow().normals)
    }

    /// Lattice dims `[nu, nv, nw]`.
    #[wasm_bindgen(js_name = latticeDims)]
    pub fn lattice_dims(&self) -> Uint32Array {
        let d = self.inner.borrow().lattice.dims();
        Uint32Array::from(&[d[0] as u32, d[1] as u32, d[2] as u32][..])
    }

    /// The user's control points (x, y, z per node, index `i + nu*(j + nv*k)`).
    #[wasm_bindgen(js_name = latticePoints)]
    pub fn lattice_points(&self) -> Float64Array {
        to_f64(self.inner.borrow().lattice.points())
    }

    /// The rest control points.
    #[wasm_bindgen(js_name = latticeRestPoints)]
    pub fn lattice_rest_points(&self) -> Float64Array {
        to_f64(self.inner.borrow().lattice.rest_points())
    }

    /// The corrected control points of the last `update()` (the user's before).
    #[wasm_bindgen(js_name = correctedPoints)]
    pub fn corrected_points(&self) -> Float64Array {
        let i = self.inner.borrow();
        to_f64(i.corrected.as_ref().unwrap_or(&i.lattice).points())
    }

    /// Replaces the user's control points.
    #[wasm_bindgen(js_name = setLatticePoints)]
    pub fn set_lattice_points(&self, points: Vec<f64>) -> Result<(), JsValue> {
        let p = vec3s(&points, "points").map_err(to_js)?;
        self.inner
            .borrow_mut()
            .lattice
            .set_points(&p)
            .map_err(to_js)
    }

    /// Moves the listed nodes by `(dx, dy, dz)`.
    #[wasm_bindgen(js_name = moveNodes)]
    pub fn move_nodes(&self, nodes: Vec<u32>, dx: f64, dy: f64, dz: f64) -> Result<(), JsValue> {
        let d = DVec3::new(dx, dy, dz);
        if !d.is_finite() {
            return Err(to_js(arg("delta", "must be finite")));
        }
        let mut i = self.inner.borrow_mut();
        let n = i.lattice.node_count();
        if let Some(&bad) = nodes.iter().find(|&&k| k as usize >= n) {
            return Err(to_js(arg(
                "nodes",
                format!("node {bad} is out of range (lattice has {n})"),
            )));
        }
        for k in nodes {
            i.lattice.points_mut()[k as usize] += d;
        }
        Ok(())
    }

    /// Puts every control point back at rest and clears drags and pins.
    #[wasm_bindgen(js_name = resetLattice)]
    pub fn reset_lattice(&self) {
        let mut i = self.inner.borrow_mut();
        i.lattice.reset();
        i.drags.clear();
        i.corrected = None;
    }

    /// Applies a preset (`twist`, `bend` in degrees; `taper`, `squash` factors) along a box
    /// axis (`x`, `y`, `z`).
    pub fn preset(&self, name: &str, axis: &str, amount: f64) -> Result<(), JsValue> {
        let a = axis
            .chars()
            .next()
            .and_then(Axis::from_char)
            .filter(|_| axis.len() == 1)
            .ok_or_else(|| to_js(arg("axis", format!("`{axis}` is not x, y or z"))))?;
        if !amount.is_finite() {
            return Err(to_js(arg("amount", "must be finite")));
        }
        let mut i = self.inner.borrow_mut();
        match name {
            "twist" => presets::twist(&mut i.lattice, a, amount),
            "bend" => presets::bend(&mut i.lattice, a, amount),
            "taper" => presets::taper(&mut i.lattice, a, amount),
            "squash" => presets::squash(&mut i.lattice, a, amount),
            _ => {
                return Err(to_js(arg(
                    "preset",
                    format!("`{name}`: use twist, bend, taper or squash"),
                )));
            }
        }
        Ok(())
    }

    /// The corrected lattice as `.lattice.json` (the one that produced the output).
    #[wasm_bindgen(js_name = latticeJson)]
    pub fn lattice_json(&self) -> String {
        let i = self.inner.borrow();
        json::to_json(i.corrected.as_ref().unwrap_or(&i.lattice))
    }

    /// The user's lattice as `.lattice.json`.
    #[wasm_bindgen(js_name = userLatticeJson)]
    pub fn user_lattice_json(&self) -> String {
        json::to_json(&self.inner.borrow().lattice)
    }

    /// Loads a `.lattice.json` as the user's lattice (re-embeds the mesh if its structure
    /// differs; drags and pins stay, a fixed-node mask is dropped).
    #[wasm_bindgen(js_name = setLatticeJson)]
    pub fn set_lattice_json(&self, text: &str) -> Result<(), JsValue> {
        if self.inner.borrow().busy {
            return Err(busy("setLatticeJson"));
        }
        let lattice = json::from_json(text).map_err(to_js)?;
        self.inner
            .borrow_mut()
            .replace_lattice(lattice)
            .map_err(to_js)
    }

    /// A new lattice of the given options (`{dims, basis, degree, knots, margin}`), at rest
    /// (drags and pins stay, a fixed-node mask is dropped).
    #[wasm_bindgen(js_name = setLatticeOptions)]
    pub fn set_lattice_options(&self, options: &str) -> Result<(), JsValue> {
        if self.inner.borrow().busy {
            return Err(busy("setLatticeOptions"));
        }
        let o = parse_options(options).map_err(to_js)?;
        if o.preserve.is_some() || o.backend.is_some() {
            return Err(to_js(arg(
                "options",
                "setLatticeOptions takes dims, basis, degree, knots and margin only",
            )));
        }
        let mut i = self.inner.borrow_mut();
        let (lo, hi) = i
            .mesh
            .bounds()
            .ok_or_else(|| to_js(Error::InvalidMesh("no vertices".into())))?;
        let lattice = Lattice::fit(lo, hi, &lattice_options(&o).map_err(to_js)?).map_err(to_js)?;
        i.replace_lattice(lattice).map_err(to_js)
    }

    /// Axes of the volume correction: `xyz`, `xy`, `z`, ... or `none`.
    #[wasm_bindgen(js_name = setPreserve)]
    pub fn set_preserve(&self, axes: &str) -> Result<(), JsValue> {
        let parsed = parse_axes(axes).map_err(to_js)?;
        let mut i = self.inner.borrow_mut();
        if !parsed.is_empty() && !i.cpu.validation().closed {
            return Err(to_js(Error::not_closed(i.cpu.validation())));
        }
        i.axes = parsed;
        Ok(())
    }

    /// The volume to keep (`undefined`: the rest volume).
    #[wasm_bindgen(js_name = setReferenceVolume)]
    pub fn set_reference_volume(&self, volume: Option<f64>) -> Result<(), JsValue> {
        if volume.is_some_and(|v| !v.is_finite()) {
            return Err(to_js(arg("referenceVolume", "must be finite")));
        }
        self.inner.borrow_mut().reference = volume;
        Ok(())
    }

    /// Drags the rest-surface point nearest to `source` to `target` (each `[x, y, z]`); returns
    /// the new constraint's index (move its target with `setDragTarget`).
    pub fn drag(&self, source: Vec<f64>, target: Vec<f64>) -> Result<u32, JsValue> {
        let s = vec3s(&source, "source").map_err(to_js)?;
        let t = vec3s(&target, "target").map_err(to_js)?;
        let (s, t) = match (s.as_slice(), t.as_slice()) {
            ([s], [t]) => (*s, *t),
            _ => return Err(to_js(arg("source", "source and target are [x, y, z]"))),
        };
        let mut i = self.inner.borrow_mut();
        let source = SurfacePoint::closest(&i.mesh, s).map_err(to_js)?;
        i.drags.push(Drag { source, target: t });
        Ok(i.drags.len() as u32 - 1)
    }

    /// Pins the rest-surface point nearest to `point` where the current (deformed) mesh shows
    /// it, so later edits keep it there; returns its index among drags and pins.
    pub fn pin(&self, point: Vec<f64>) -> Result<u32, JsValue> {
        let p = vec3s(&point, "point").map_err(to_js)?;
        let p = *p
            .first()
            .filter(|_| p.len() == 1)
            .ok_or_else(|| to_js(arg("point", "is [x, y, z]")))?;
        let mut i = self.inner.borrow_mut();
        let source = SurfacePoint::closest(&i.mesh, p).map_err(to_js)?;
        let target = source.position(&i.mesh, &i.positions).map_err(to_js)?;
        i.drags.push(Drag { source, target });
        Ok(i.drags.len() as u32 - 1)
    }

    /// Moves the target of drag `index`.
    #[wasm_bindgen(js_name = setDragTarget)]
    pub fn set_drag_target(&self, index: u32, target: Vec<f64>) -> Result<(), JsValue> {
        let t = vec3s(&target, "target").map_err(to_js)?;
        let mut i = self.inner.borrow_mut();
        let n = i.drags.len();
        let d = i.drags.get_mut(index as usize).ok_or_else(|| {
            to_js(arg(
                "index",
                format!("drag {index} does not exist ({n} drags)"),
            ))
        })?;
        d.target = *t
            .first()
            .filter(|_| t.len() == 1)
            .ok_or_else(|| to_js(arg("target", "is [x, y, z]")))?;
        Ok(())
    }

    /// Removes every drag and pin.
    #[wasm_bindgen(js_name = clearDrags)]
    pub fn clear_drags(&self) {
        self.inner.borrow_mut().drags.clear();
    }

    /// Local correction: weights `exp(distance / radius)` from `center` (radius > 0).
    #[wasm_bindgen(js_name = setFalloff)]
    pub fn set_falloff(&self, center: Vec<f64>, radius: f64) -> Result<(), JsValue> {
        let mut i = self.inner.borrow_mut();
        let c = vec3s(&center, "center").map_err(to_js)?;
        let c = *c
            .first()
            .filter(|_| c.len() == 1)
            .ok_or_else(|| to_js(arg("center", "is [x, y, z]")))?;
        NodeWeights::falloff(&i.lattice, c, radius).map_err(to_js)?;
        i.falloff = Some((c, radius));
        Ok(())
    }

    /// Removes the falloff (uniform weights again; fixed nodes stay fixed).
    #[wasm_bindgen(js_name = clearFalloff)]
    pub fn clear_falloff(&self) {
        self.inner.borrow_mut().falloff = None;
    }

    /// The volume-correction axes, e.g. `xyz` (`none` when off).
    #[wasm_bindgen(getter)]
    pub fn preserve(&self) -> String {
        let axes: String = self
            .inner
            .borrow()
            .axes
            .iter()
            .map(|a| a.to_string())
            .collect();
        if axes.is_empty() { "none".into() } else { axes }
    }

    /// The volume to keep, or `undefined` for the rest volume.
    #[wasm_bindgen(getter, js_name = referenceVolume)]
    pub fn reference_volume(&self) -> Option<f64> {
        self.inner.borrow().reference
    }

    /// Fixes the nodes whose mask byte is non-zero (one byte per node); an empty mask frees all.
    #[wasm_bindgen(js_name = setFixedNodes)]
    pub fn set_fixed_nodes(&self, mask: Vec<u8>) -> Result<(), JsValue> {
        let mut i = self.inner.borrow_mut();
        if mask.is_empty() {
            i.weights = None;
            return Ok(());
        }
        let fixed: Vec<bool> = mask.iter().map(|&m| m != 0).collect();
        let w = NodeWeights::uniform(i.lattice.node_count())
            .with_fixed(&fixed)
            .map_err(to_js)?;
        i.weights = Some(w);
        Ok(())
    }

    /// Deforms by the user's lattice and corrects the volume, on the current backend. If the
    /// GPU device is lost, or (with backend `auto`) the GPU frame is refused as inaccurate,
    /// switches to the CPU and redoes the frame there: the lattice, drags and settings are
    /// untouched.
    pub fn update(&self) -> Promise {
        let inner = self.inner.clone();
        wasm_bindgen_futures::future_to_promise(async move {
            let t0 = now_ms();
            if inner.borrow().busy {
                return Err(busy("update"));
            }
            let correction = inner.borrow().correction().map_err(to_js)?;
            let lattice = inner.borrow().lattice.clone();
            let gpu = inner.borrow_mut().gpu.take();
            if let Some(mut gpu) = gpu {
                inner.borrow_mut().busy = true;
                let result = gpu.solve(&lattice, &correction).await;
                inner.borrow_mut().busy = false;
                match result {
                    Ok(s) => {
                        let mut i = inner.borrow_mut();
                        i.report = serde_json::json!({
                            "backend": "webgpu",
                            "reference": s.report.reference_volume,
                            "rest": s.report.rest_volume,
                            "plainFfd": s.report.plain_volume,
                            "corrected": s.report.corrected_volume,
                            "relativeError": s.report.relative_error,
                            "constraintResidual": s.report.constraint_residual,
                            "stageMs": s.report.stage_ms,
                            "frameMs": now_ms() - t0,
                        });
                        i.positions = s.positions;
                        i.normals = s.normals;
                        i.corrected = Some(s.lattice);
                        i.gpu = Some(gpu);
                        return Ok(JsValue::UNDEFINED);
                    }
                    Err(Error::DeviceLost(m)) => {
                        let mut i = inner.borrow_mut();
                        i.backend = "cpu";
                        i.backend_reason =
                            format!("the WebGPU device was lost ({m}); continuing on the CPU");
                    }
                    // An input the f32 pipeline cannot keep to its bound will likely fail again
                    // on the next frames of the same edit: stay on the exact CPU path.
                    Err(e @ Error::GpuInaccurate { .. }) if inner.borrow().requested == "auto" => {
                        let mut i = inner.borrow_mut();
                        i.backend = "cpu";
                        i.backend_reason = format!("{e}; this frame and the next run on the CPU");
                    }
                    Err(e) => {
                        inner.borrow_mut().gpu = Some(gpu);
                        return Err(to_js(e));
                    }
                }
            }
            let mut i = inner.borrow_mut();
            let s = i.cpu.solve(&lattice, &correction).map_err(to_js)?;
            let r = &s.report;
            let t = &r.times;
            let passes =
                |f: fn(&isovol::corrector::PassTimes) -> f64| t.passes.iter().map(f).sum::<f64>();
            let stages = serde_json::json!([
                ["ffd", t.ffd_ms],
                ["gradient", passes(|p| p.gradient_ms)],
                ["alpha", passes(|p| p.alpha_ms)],
                ["solve", passes(|p| p.solve_ms)],
                ["update", passes(|p| p.update_ms)],
                ["measure", t.measure_ms],
                ["output", t.output_ms],
            ]);
            i.report = serde_json::json!({
                "backend": "cpu",
                "stageMs": stages,
                "reference": r.reference_volume,
                "rest": r.rest_volume,
                "plainFfd": r.plain_volume,
                "corrected": r.corrected_volume,
                "relativeError": r.relative_error,
                "constraintResidual": r.constraint_residual,
                "frameMs": now_ms() - t0,
            });
            i.normals = vertex_normals(&s.positions, &i.mesh.triangles);
            i.positions = s.positions;
            i.corrected = Some(s.lattice);
            Ok(JsValue::UNDEFINED)
        })
    }

    /// The last update's report as JSON: `{backend, reference, rest, plainFfd, corrected,
    /// relativeError, constraintResidual, frameMs, stageMs?}` (`null` before the first update).
    pub fn report(&self) -> String {
        self.inner.borrow().report.to_string()
    }

    /// Jacobian determinant of the current (corrected) deformation at each vertex, for fold-over
    /// warnings: non-positive means the lattice folds there.
    #[wasm_bindgen(js_name = jacobianDeterminants)]
    pub fn jacobian_determinants(&self) -> Float32Array {
        let i = self.inner.borrow();
        let l = i.corrected.as_ref().unwrap_or(&i.lattice);
        let d: Vec<f32> = i
            .mesh
            .positions
            .iter()
            .map(|&p| l.jacobian(p).determinant() as f32)
            .collect();
        Float32Array::from(&d[..])
    }

    /// The deformed mesh in a file format: `glb`, `gltf`, `obj`, `stl`, `ply`, `off`.
    #[wasm_bindgen(js_name = exportMesh)]
    pub fn export_mesh(&self, format: &str) -> Result<Uint8Array, JsValue> {
        let f = MeshFormat::from_extension(format).ok_or_else(|| {
            to_js(Error::UnsupportedFormat(format!(
                "`{format}`: use glb, gltf, obj, stl, ply or off"
            )))
        })?;
        let i = self.inner.borrow();
        let mesh = TriMesh {
            positions: i.positions.clone(),
            triangles: i.mesh.triangles.clone(),
        };
        let bytes = write_mesh_bytes(&mesh, f).map_err(to_js)?;
        Ok(Uint8Array::from(&bytes[..]))
    }
}
