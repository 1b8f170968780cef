//! `isovol-viewer`: the demo page's renderer. wgpu draws into the page's canvas on WebGPU, or on
//! WebGL2 (wgpu's GL backend) where WebGPU is missing. It is a module of its own, next to the npm
//! package's wasm, because wgpu's GL backend weighs ≈ 2.6 MB that library users should not
//! download. No deformation math here: the page passes flat arrays from the `isovol` package.

pub mod renderer;

pub use renderer::{LINE_FLOATS, POINT_FLOATS, Renderer, ViewerError};

#[cfg(target_arch = "wasm32")]
mod web {
    use super::{Renderer, ViewerError};
    use wasm_bindgen::prelude::*;

    fn js_error(code: &str, message: impl std::fmt::Display) -> JsValue {
        let e = js_sys::Error::new(&message.to_string());
        let _ = js_sys::Reflect::set(&e, &"code".into(), &code.into());
        e.into()
    }

    fn arg_error(e: ViewerError) -> JsValue {
        js_error("invalid_argument", e)
    }

    /// The renderer bound to a canvas.
    #[wasm_bindgen]
    pub struct WasmViewer {
        device: wgpu::Device,
        queue: wgpu::Queue,
        surface: wgpu::Surface<'static>,
        config: wgpu::SurfaceConfiguration,
        renderer: Renderer,
        backend: &'static str,
        adapter: String,
        lost: std::sync::Arc<std::sync::atomic::AtomicBool>,
    }

    #[wasm_bindgen]
    impl WasmViewer {
        /// Opens `canvas` with `backend` = `webgpu` or `webgl2`. Throws with code
        /// `gpu_unavailable` where that backend has no adapter.
        pub async fn create(
            canvas: web_sys::HtmlCanvasElement,
            backend: String,
        ) -> Result<WasmViewer, JsValue> {
            let (backends, name) = match backend.as_str() {
                "webgpu" => (wgpu::Backends::BROWSER_WEBGPU, "webgpu"),
                "webgl2" => (wgpu::Backends::GL, "webgl2"),
                other => {
                    return Err(js_error(
                        "invalid_argument",
                        format!("backend: `{other}`: use webgpu or webgl2"),
                    ));
                }
            };
            let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
            desc.backends = backends;
            let instance = wgpu::Instance::new(desc);
            let (width, height) = (canvas.width().max(1), canvas.height().max(1));
            let surface = instance
                .create_surface(wgpu::SurfaceTarget::Canvas(canvas))
                .map_err(|e| js_error("gpu_unavailable", format!("{name}: canvas: {e}")))?;
            let adapter = instance
                .request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::HighPerformance,
                    force_fallback_adapter: false,
                    compatible_surface: Some(&surface),
                    apply_limit_buckets: false,
                })
                .await
                .map_err(|e| js_error("gpu_unavailable", format!("{name}: no adapter: {e}")))?;
            let info = adapter.get_info();
            // On WebGPU the page's deformer computes on this device too, so ask for what its own
            // request would (the adapter's limits, timestamp queries where offered).
            let (limits, features) = if name == "webgpu" {
                (
                    adapter.limits(),
                    adapter.features() & wgpu::Features::TIMESTAMP_QUERY,
                )
            } else {
                let limits = wgpu::Limits::downlevel_webgl2_defaults()
                    .using_resolution(adapter.limits())
                    .using_alignment(adapter.limits());
                let limits = wgpu::Limits {
                    max_buffer_size: adapter.limits().max_buffer_size,
                    ..limits
                };
                (limits, wgpu::Features::empty())
            };
            let (device, queue) = adapter
                .request_device(&wgpu::DeviceDescriptor {
                    label: Some("isovol viewer"),
                    required_limits: limits,
                    required_features: features,
                    ..Default::default()
                })
                .await
                .map_err(|e| js_error("gpu_unavailable", format!("{name}: device: {e}")))?;
            let lost = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
            let flag = lost.clone();
            device.set_device_lost_callback(move |_, _| {
                flag.store(true, std::sync::atomic::Ordering::Relaxed)
            });
            let caps = surface.get_capabilities(&adapter);
            let format = caps
                .formats
                .iter()
                .copied()
                .find(|f| !f.is_srgb())
                .or_else(|| caps.formats.first().copied())
                .ok_or_else(|| js_error("gpu_unavailable", format!("{name}: no canvas format")))?;
            let config = wgpu::SurfaceConfiguration {
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                format,
                color_space: wgpu::SurfaceColorSpace::default(),
                width,
                height,
                present_mode: wgpu::PresentMode::Fifo,
                desired_maximum_frame_latency: 2,
                alpha_mode: caps
                    .alpha_modes
                    .first()
                    .copied()
                    .unwrap_or(wgpu::CompositeAlphaMode::Auto),
                view_formats: vec![],
            };
            surface.configure(&device, &config);
            let renderer = Renderer::new(&device, format);
            Ok(WasmViewer {
                device,
                queue,
                surface,
                config,
                renderer,
                backend: name,
                adapter: format!("{} ({:?}, {:?})", info.name, info.device_type, format),
                lost,
            })
        }

        /// `webgpu` or `webgl2`.
        #[wasm_bindgen(getter)]
        pub fn backend(&self) -> String {
            self.backend.into()
        }

        /// Adapter name, type and canvas format.
        #[wasm_bindgen(getter)]
        pub fn adapter(&self) -> String {
            self.adapter.clone()
        }

        /// Whether the device was lost (the page then makes a new viewer).
        #[wasm_bindgen(getter)]
        pub fn lost(&self) -> bool {
            self.lost.load(std::sync::atomic::Ordering::Relaxed)
        }

        /// Canvas size in device pixels.
        pub fn resize(&mut self, width: u32, height: u32) {
            let (width, height) = (width.max(1), height.max(1));
            if (width, height) != (self.config.width, self.config.height) {
                self.config.width = width;
                self.config.height = height;
                self.surface.configure(&self.device, &self.config);
            }
        }

        #[wasm_bindgen(js_name = setMesh)]
        pub fn set_mesh(
            &mut self,
            positions: &[f32],
            normals: &[f32],
            indices: &[u32],
        ) -> Result<(), JsValue> {
            self.renderer
                .set_mesh(&self.device, &self.queue, positions, normals, indices)
                .map_err(arg_error)
        }

        #[wasm_bindgen(js_name = updateMesh)]
        pub fn update_mesh(&mut self, positions: &[f32], normals: &[f32]) -> Result<(), JsValue> {
            self.renderer
                .update_mesh(&self.device, &self.queue, positions, normals)
                .map_err(arg_error)
        }

        /// The `GPUDevice` this renderer draws with (WebGPU only, else `undefined`), to compute
        /// on the same device (the npm package's `Deformer.create(mesh, { device })`).
        #[wasm_bindgen(js_name = gpuDevice)]
        pub fn gpu_device(&self) -> JsValue {
            self.device
                .as_webgpu()
                .map_or(JsValue::UNDEFINED, |d| AsRef::<JsValue>::as_ref(d).clone())
        }

        /// The mesh's vertex buffers as `GPUBuffer`s, `{positions, normals}` (three `f32` per
        /// vertex, `COPY_DST`; WebGPU only, else `undefined`), for a GPU-side copy of a frame
        /// computed on [`WasmViewer::gpu_device`]; valid until the next `setMesh`.
        #[wasm_bindgen(js_name = meshBuffers)]
        pub fn mesh_buffers(&self) -> JsValue {
            let (positions, normals) = self.renderer.mesh_buffers();
            let (Some(p), Some(n)) = (positions.as_webgpu(), normals.as_webgpu()) else {
                return JsValue::UNDEFINED;
            };
            let o = js_sys::Object::new();
            let _ = js_sys::Reflect::set(&o, &"positions".into(), p.as_ref());
            let _ = js_sys::Reflect::set(&o, &"normals".into(), n.as_ref());
            o.into()
        }

        /// Fold-over highlight: one 0/1 per vertex, or empty to clear.
        #[wasm_bindgen(js_name = setFlags)]
        pub fn set_flags(&mut self, flags: &[u8]) -> Result<(), JsValue> {
            self.renderer
                .set_flags(&self.device, &self.queue, flags)
                .map_err(arg_error)
        }

        /// Line segments, 7 floats per vertex (x, y, z, r, g, b, a), two vertices each.
        #[wasm_bindgen(js_name = setLines)]
        pub fn set_lines(&mut self, data: &[f32]) -> Result<(), JsValue> {
            self.renderer
                .set_lines(&self.device, &self.queue, data)
                .map_err(arg_error)
        }

        /// Round points, 8 floats each (x, y, z, diameter px, r, g, b, a).
        #[wasm_bindgen(js_name = setPoints)]
        pub fn set_points(&mut self, data: &[f32]) -> Result<(), JsValue> {
            self.renderer
                .set_points(&self.device, &self.queue, data)
                .map_err(arg_error)
        }

        /// Column-major view-projection (clip z in 0..1) and the eye position.
        #[wasm_bindgen(js_name = setCamera)]
        pub fn set_camera(&mut self, view_proj: &[f32], eye: &[f32]) -> Result<(), JsValue> {
            self.renderer.set_camera(view_proj, eye).map_err(arg_error)
        }

        /// Draws and presents a frame. Returns false when the frame was skipped (surface busy
        /// or outdated; it is reconfigured for the next one).
        pub fn render(&mut self) -> Result<bool, JsValue> {
            if self.lost.load(std::sync::atomic::Ordering::Relaxed) {
                return Err(js_error("device_lost", "the viewer's GPU device was lost"));
            }
            let frame = match self.surface.get_current_texture() {
                wgpu::CurrentSurfaceTexture::Success(t)
                | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
                wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                    self.surface.configure(&self.device, &self.config);
                    return Ok(false);
                }
                _ => return Ok(false),
            };
            let view = frame.texture.create_view(&Default::default());
            self.renderer.render(
                &self.device,
                &self.queue,
                &view,
                self.config.width,
                self.config.height,
            );
            self.queue.present(frame);
            Ok(true)
        }
    }
}
