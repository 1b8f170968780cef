// The demo page's renderer (www/viewer): the shaded mesh, overlay lines (lattice edges, move
// widget) and screen-space round points (control handles, drag and pin markers). Vertex buffers
// and one uniform only, so the same shader runs on WebGPU and, through naga's GLSL ES 3.0 output,
// on WebGL2.

struct Camera {
    view_proj: mat4x4<f32>,
    // xyz: the eye in world space.
    eye: vec4<f32>,
    // x, y: viewport size in pixels; z: 1 when the target is an sRGB format (the shader then
    // returns linear values, so colours look the same on both backends); w: unused.
    viewport: vec4<f32>,
};

@group(0) @binding(0) var<uniform> cam: Camera;

// Colours below are written as display (sRGB) values.
fn to_target(c: vec3<f32>) -> vec3<f32> {
    if (cam.viewport.z > 0.5) {
        return pow(c, vec3<f32>(2.2));
    }
    return c;
}

// ---- mesh ---------------------------------------------------------------------------------

struct MeshOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    // 1 at vertices where the deformation folds (Jacobian ≤ 0).
    @location(2) flag: f32,
};

@vertex
fn vs_mesh(
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) flag: f32,
) -> MeshOut {
    var out: MeshOut;
    out.clip = cam.view_proj * vec4<f32>(position, 1.0);
    out.world = position;
    out.normal = normal;
    out.flag = flag;
    return out;
}

@fragment
fn fs_mesh(in: MeshOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let to_eye = normalize(cam.eye.xyz - in.world);
    var n = in.normal;
    let len = length(n);
    if (len > 1e-12) {
        n = n / len;
    } else {
        n = to_eye;
    }
    // Two-sided: the inside of an open mesh is shaded too, in a warmer tint.
    var base = vec3<f32>(0.74, 0.77, 0.82);
    if (!front) {
        n = -n;
        base = vec3<f32>(0.80, 0.62, 0.45);
    }
    base = mix(base, vec3<f32>(0.95, 0.18, 0.12), clamp(in.flag, 0.0, 1.0));
    // A headlight plus a fixed key light from above, and a little rim.
    let head = max(dot(n, to_eye), 0.0);
    let key = max(dot(n, normalize(vec3<f32>(0.35, 0.85, 0.4))), 0.0);
    let half_vec = normalize(to_eye + normalize(vec3<f32>(0.35, 0.85, 0.4)));
    let spec = pow(max(dot(n, half_vec), 0.0), 48.0) * 0.18;
    let rim = pow(1.0 - head, 3.0) * 0.12;
    let shade = 0.16 + 0.52 * head + 0.32 * key;
    return vec4<f32>(to_target(base * shade + vec3<f32>(spec + rim)), 1.0);
}

// ---- lines --------------------------------------------------------------------------------

struct LineOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_line(@location(0) position: vec3<f32>, @location(1) color: vec4<f32>) -> LineOut {
    var out: LineOut;
    out.clip = cam.view_proj * vec4<f32>(position, 1.0);
    out.color = color;
    return out;
}

@fragment
fn fs_line(in: LineOut) -> @location(0) vec4<f32> {
    return vec4<f32>(to_target(in.color.rgb), in.color.a);
}

// ---- points (instanced screen-space discs) ------------------------------------------------

struct PointOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
    @location(1) local: vec2<f32>,
};

@vertex
fn vs_point(
    @builtin(vertex_index) corner: u32,
    // xyz: centre; w: diameter in pixels.
    @location(0) center_size: vec4<f32>,
    @location(1) color: vec4<f32>,
) -> PointOut {
    // Two triangles: (0,1,2) (2,1,3) over the corners (-1,-1) (1,-1) (-1,1) (1,1).
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(-1.0, 1.0),
        vec2<f32>(-1.0, 1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
    );
    let local = corners[corner];
    var clip = cam.view_proj * vec4<f32>(center_size.xyz, 1.0);
    let half_px = 0.5 * center_size.w;
    clip = vec4<f32>(clip.xy + local * half_px * 2.0 / cam.viewport.xy * clip.w, clip.z, clip.w);
    var out: PointOut;
    out.clip = clip;
    out.color = color;
    out.local = local;
    return out;
}

@fragment
fn fs_point(in: PointOut) -> @location(0) vec4<f32> {
    let r = length(in.local);
    if (r > 1.0) {
        discard;
    }
    // A dark outline so handles read on any background.
    var c = in.color.rgb;
    if (r > 0.72) {
        c = vec3<f32>(0.08, 0.09, 0.11);
    }
    return vec4<f32>(to_target(c), in.color.a);
}
