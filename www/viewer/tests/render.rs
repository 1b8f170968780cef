//! The viewer's renderer on a real adapter (lavapipe in CI), offscreen: what lands in the pixels.
//! And the shader through naga: valid WGSL, and GLSL ES 3.00 for WebGL2 from every entry point.
#![cfg(not(target_arch = "wasm32"))]

use isovol::DVec3;
use isovol::gpu::{GpuContext, request_device};
use isovol::mesh::primitives::icosphere;
use isovol::mesh::vertex_normals;
use isovol_viewer::{Renderer, renderer::SHADER};

const SIZE: u32 = 128;

fn context() -> Option<GpuContext> {
    match pollster::block_on(request_device()) {
        Ok(c) => Some(c),
        Err(e) if std::env::var_os("ISOVOL_ALLOW_NO_GPU").is_some() => {
            eprintln!("skipping viewer test: {e}");
            None
        }
        Err(e) => panic!("no GPU adapter ({e}); install mesa-vulkan-drivers (lavapipe)"),
    }
}

/// Column-major view-projection: eye on +z at `distance`, looking at the origin, 45° fov,
/// WebGPU clip z in 0..1 (the same convention as www/src/camera.ts).
fn view_proj(distance: f32) -> [f32; 16] {
    let f = 1.0 / (std::f32::consts::FRAC_PI_8).tan();
    let (near, far) = (0.1f32, 100.0f32);
    // Perspective (right-handed, depth 0..1) times a translation by -distance along z.
    let a = far / (near - far);
    let b = near * far / (near - far);
    [
        f,
        0.0,
        0.0,
        0.0, //
        0.0,
        f,
        0.0,
        0.0, //
        0.0,
        0.0,
        a,
        -1.0, //
        0.0,
        0.0,
        a * -distance + b,
        distance,
    ]
}

struct Scene {
    positions: Vec<f32>,
    normals: Vec<f32>,
    indices: Vec<u32>,
}

fn sphere() -> Scene {
    let mesh = icosphere(8, 1.0, DVec3::ZERO);
    let normals = vertex_normals(&mesh.positions, &mesh.triangles);
    Scene {
        positions: mesh
            .positions
            .iter()
            .flat_map(|p| p.to_array().map(|c| c as f32))
            .collect(),
        normals: normals
            .iter()
            .flat_map(|p| p.to_array().map(|c| c as f32))
            .collect(),
        indices: mesh.triangles.iter().flatten().copied().collect(),
    }
}

/// Renders with `setup` applied and returns RGBA8 pixels (row-major, top row first).
fn render(
    ctx: &GpuContext,
    format: wgpu::TextureFormat,
    setup: impl FnOnce(&mut Renderer, &wgpu::Device, &wgpu::Queue),
) -> Vec<[u8; 4]> {
    let (device, queue) = (&ctx.device, &ctx.queue);
    let mut renderer = Renderer::new(device, format);
    setup(&mut renderer, device, queue);
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("target"),
        size: wgpu::Extent3d {
            width: SIZE,
            height: SIZE,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    renderer.render(
        device,
        queue,
        &texture.create_view(&Default::default()),
        SIZE,
        SIZE,
    );
    let row = SIZE * 4; // 512: a multiple of COPY_BYTES_PER_ROW_ALIGNMENT (256)
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: u64::from(row * SIZE),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: None,
            },
        },
        wgpu::Extent3d {
            width: SIZE,
            height: SIZE,
            depth_or_array_layers: 1,
        },
    );
    queue.submit([encoder.finish()]);
    buffer
        .slice(..)
        .map_async(wgpu::MapMode::Read, |r| r.unwrap());
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("poll");
    let bytes = buffer
        .slice(..)
        .get_mapped_range()
        .expect("mapped")
        .to_vec();
    bytes
        .chunks_exact(4)
        .map(|c| [c[0], c[1], c[2], c[3]])
        .collect()
}

fn at(pixels: &[[u8; 4]], x: u32, y: u32) -> [u8; 4] {
    pixels[(y * SIZE + x) as usize]
}

fn background() -> [u8; 4] {
    let b = isovol_viewer::renderer::BACKGROUND.map(|c| (c * 255.0).round() as u8);
    [b[0], b[1], b[2], 255]
}

fn close(a: [u8; 4], b: [u8; 4], tol: u8) -> bool {
    a.iter().zip(b).all(|(x, y)| x.abs_diff(y) <= tol)
}

fn draw_sphere(flags: Option<u8>) -> impl FnOnce(&mut Renderer, &wgpu::Device, &wgpu::Queue) {
    move |r, d, q| {
        let s = sphere();
        r.set_mesh(d, q, &s.positions, &s.normals, &s.indices)
            .unwrap();
        if let Some(f) = flags {
            r.set_flags(d, q, &vec![f; s.positions.len() / 3]).unwrap();
        }
        r.set_camera(&view_proj(4.0), &[0.0, 0.0, 4.0]).unwrap();
    }
}

#[test]
fn the_mesh_covers_its_projection_and_nothing_else() {
    let Some(ctx) = context() else { return };
    let px = render(&ctx, wgpu::TextureFormat::Rgba8Unorm, draw_sphere(None));
    // A unit sphere 4 units away under a 45° fov: its silhouette radius is
    // tan(asin(1/4)) / tan(22.5°) = 0.6246 of the half-width.
    let expected = std::f64::consts::PI * (0.6246 * f64::from(SIZE) / 2.0).powi(2);
    let covered = px.iter().filter(|&&p| !close(p, background(), 2)).count() as f64;
    assert!(
        (covered - expected).abs() < 0.04 * expected,
        "covered {covered} px, expected {expected:.0}"
    );
    assert!(
        close(at(&px, 2, 2), background(), 2),
        "corner is background"
    );
    let centre = at(&px, SIZE / 2, SIZE / 2);
    // Lit grey facing the eye: bright and nearly neutral.
    assert!(centre[0] > 150 && centre[2] > 150, "centre {centre:?}");
    assert!(centre[0].abs_diff(centre[2]) < 40, "centre {centre:?}");
}

#[test]
fn fold_flags_turn_the_mesh_red() {
    let Some(ctx) = context() else { return };
    let px = render(&ctx, wgpu::TextureFormat::Rgba8Unorm, draw_sphere(Some(1)));
    let c = at(&px, SIZE / 2, SIZE / 2);
    assert!(
        c[0] > 180 && c[1] < 90 && c[2] < 90,
        "flagged centre should be red: {c:?}"
    );
}

#[test]
fn srgb_and_unorm_targets_show_the_same_colours() {
    let Some(ctx) = context() else { return };
    let a = render(&ctx, wgpu::TextureFormat::Rgba8Unorm, draw_sphere(None));
    let b = render(&ctx, wgpu::TextureFormat::Rgba8UnormSrgb, draw_sphere(None));
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| x.iter().zip(y).map(|(p, q)| p.abs_diff(*q)).max().unwrap())
        .max()
        .unwrap();
    // pow(2.2) against the true sRGB curve: a few levels at most.
    assert!(worst <= 8, "largest channel difference {worst}");
}

#[test]
fn points_and_lines_draw_over_the_mesh() {
    let Some(ctx) = context() else { return };
    let px = render(&ctx, wgpu::TextureFormat::Rgba8Unorm, |r, d, q| {
        draw_sphere(None)(r, d, q);
        // A 21 px opaque yellow handle at the centre (behind the sphere's front: overlays
        // ignore depth) and a green line along y = 0 at the far right.
        r.set_points(d, q, &[0.0, 0.0, -0.5, 21.0, 1.0, 1.0, 0.0, 1.0])
            .unwrap();
        r.set_lines(
            d,
            q,
            &[
                1.2, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, //
                1.6, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0,
            ],
        )
        .unwrap();
    });
    let c = at(&px, SIZE / 2, SIZE / 2);
    assert!(c[0] > 240 && c[1] > 240 && c[2] < 20, "handle centre {c:?}");
    // 12 px from the centre: past the 10.5 px radius, the sphere again.
    let out = at(&px, SIZE / 2 + 12, SIZE / 2);
    assert!(!(out[0] > 240 && out[2] < 20), "outside the handle {out:?}");
    // x = 1.4 at depth 4: 1.4 / 4 / tan(22.5°) of the half-width right of centre.
    let x = (f64::from(SIZE) / 2.0 * (1.0 + 1.4 / 4.0 / (std::f64::consts::PI / 8.0).tan())) as u32;
    let line = (SIZE / 2 - 2..=SIZE / 2 + 1)
        .map(|y| at(&px, x, y))
        .find(|p| p[1] > 200 && p[0] < 60);
    assert!(line.is_some(), "no green line pixel at x = {x}");
}

#[test]
fn bad_arrays_are_named_errors() {
    let Some(ctx) = context() else { return };
    let (d, q) = (&ctx.device, &ctx.queue);
    let mut r = Renderer::new(d, wgpu::TextureFormat::Rgba8Unorm);
    let e = r
        .set_mesh(d, q, &[0.0; 9], &[0.0; 9], &[0, 1, 3])
        .unwrap_err();
    assert_eq!(e.to_string(), "indices: 3 is out of range for 3 vertices");
    r.set_mesh(d, q, &[0.0; 9], &[0.0; 9], &[0, 1, 2]).unwrap();
    let e = r.update_mesh(d, q, &[0.0; 6], &[0.0; 9]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "positions: length 6, expected 9 (3 × 3 vertices)"
    );
    assert!(r.set_lines(d, q, &[0.0; 7]).is_err());
    assert!(r.set_points(d, q, &[0.0; 7]).is_err());
    assert!(r.set_flags(d, q, &[1, 0]).is_err());
    assert!(r.set_camera(&[0.0; 15], &[0.0; 3]).is_err());
}

#[test]
fn the_shader_validates_and_translates_to_webgl2_glsl() {
    let module = naga::front::wgsl::parse_str(SHADER).expect("WGSL parses");
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .expect("WGSL validates");
    let options = naga::back::glsl::Options {
        version: naga::back::glsl::Version::Embedded {
            version: 300,
            is_webgl: true,
        },
        ..Default::default()
    };
    let mut seen = 0;
    for ep in &module.entry_points {
        let pipeline = naga::back::glsl::PipelineOptions {
            shader_stage: ep.stage,
            entry_point: ep.name.clone(),
            multiview: None,
        };
        let mut out = String::new();
        naga::back::glsl::Writer::new(
            &mut out,
            &module,
            &info,
            &options,
            &pipeline,
            naga::proc::BoundsCheckPolicies::default(),
        )
        .and_then(|mut w| w.write().map(|_| ()))
        .unwrap_or_else(|e| panic!("{}: GLSL ES 3.00: {e}", ep.name));
        assert!(out.starts_with("#version 300 es"), "{}", ep.name);
        seen += 1;
    }
    assert_eq!(seen, 6, "three vertex and three fragment entry points");
}
