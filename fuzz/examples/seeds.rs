//! Writes the committed seed corpus, `fuzz/corpus/<target>/`: small valid files of each format
//! (written by isovol's own writers from an icosphere and a cube, plus hand-written files that
//! use the features the writers do not), lattice JSON files, and a few `deform` inputs.
//!
//! ```sh
//! cargo run --manifest-path fuzz/Cargo.toml --example seeds
//! ```
//!
//! `tests/fuzz_regressions.rs` checks that every mesh and lattice seed still reads.

use std::path::{Path, PathBuf};

use isovol::Axis;
use isovol::DVec3;
use isovol::ffd::{Lattice, LatticeOptions, json, presets};
use isovol::mesh::TriMesh;
use isovol::mesh::io::{MeshFormat, write_mesh_bytes, write_ply_ascii};
use isovol::mesh::primitives::{icosphere, unit_cube};
use isovol::spline::{BasisKind, KnotKind};

fn put(dir: &Path, name: &str, bytes: &[u8]) {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join(name), bytes).unwrap();
}

fn ascii_stl(mesh: &TriMesh) -> Vec<u8> {
    let mut s = String::from("solid cube\n");
    for t in &mesh.triangles {
        s.push_str("facet normal 0 0 0\nouter loop\n");
        for &i in t {
            let p = mesh.positions[i as usize];
            s.push_str(&format!("vertex {} {} {}\n", p.x, p.y, p.z));
        }
        s.push_str("endloop\nendfacet\n");
    }
    s.push_str("endsolid cube\n");
    s.into_bytes()
}

/// A `.gltf` with a node hierarchy (translation, rotation, scale, a mirror), a triangle strip
/// and u16 indices, buffers as a data URI.
fn gltf_with_nodes() -> Vec<u8> {
    let positions: [[f32; 3]; 4] = [[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [0., 0., 1.]];
    let indices: [u16; 6] = [0, 2, 1, 0, 1, 3];
    let strip: [u16; 4] = [0, 1, 2, 3];
    let mut bin = Vec::new();
    for p in positions {
        for c in p {
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    for i in indices.iter().chain(&strip) {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    let b64 = base64_encode(&bin);
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],
"nodes":[{{"children":[1,2],"translation":[1,2,3]}},
{{"mesh":0,"rotation":[0,0,0.7071068,0.7071068],"scale":[2,2,2]}},
{{"mesh":0,"matrix":[-1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1]}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}},
{{"attributes":{{"POSITION":0}},"indices":2,"mode":5}}]}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,1]}},
{{"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}},
{{"bufferView":1,"byteOffset":12,"componentType":5123,"count":4,"type":"SCALAR"}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":48}},{{"buffer":0,"byteOffset":48,"byteLength":20}}],
"buffers":[{{"byteLength":{},"uri":"data:application/octet-stream;base64,{b64}"}}]}}"#,
        bin.len()
    )
    .into_bytes()
}

fn base64_encode(bytes: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(T[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("corpus");
    let sphere = icosphere(1, 1.0, DVec3::new(0.5, -0.25, 2.0));
    let cube = unit_cube();
    let cloud = TriMesh {
        positions: vec![DVec3::new(1.0, 2.0, 3.0), DVec3::new(-1e-3, 4.5, 1e6)],
        triangles: vec![],
    };
    let w = |m: &TriMesh, f: MeshFormat| write_mesh_bytes(m, f).unwrap();

    for (format, dir) in [
        (MeshFormat::Gltf, "gltf"),
        (MeshFormat::Glb, "glb"),
        (MeshFormat::Obj, "obj"),
        (MeshFormat::Stl, "stl"),
        (MeshFormat::Ply, "ply"),
        (MeshFormat::Off, "off"),
    ] {
        let d = root.join(dir);
        let ext = format.extension();
        put(&d, &format!("icosphere1.{ext}"), &w(&sphere, format));
        put(&d, &format!("cube.{ext}"), &w(&cube, format));
        if format != MeshFormat::Stl {
            put(&d, &format!("cloud.{ext}"), &w(&cloud, format));
        }
        // Detection sees one of everything.
        put(
            &root.join("detect"),
            &format!("icosphere1.{ext}"),
            &w(&sphere, format),
        );
    }
    put(
        &root.join("gltf"),
        "nodes_strip_u16.gltf",
        &gltf_with_nodes(),
    );
    put(
        &root.join("detect"),
        "nodes_strip_u16.gltf",
        &gltf_with_nodes(),
    );
    // A sparse POSITION accessor without a buffer view (implicit zeros, one substitution).
    put(
        &root.join("gltf"),
        "sparse_points.gltf",
        br#"{"asset":{"version":"2.0"},"meshes":[{"primitives":[{"attributes":{"POSITION":0},"mode":0}]}],
"accessors":[{"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,2,3],
 "sparse":{"count":1,"indices":{"bufferView":0,"componentType":5125},"values":{"bufferView":1}}}],
"bufferViews":[{"buffer":0,"byteLength":4},{"buffer":0,"byteOffset":4,"byteLength":12}],
"buffers":[{"byteLength":16,"uri":"data:application/octet-stream;base64,AAAAAAAAgD8AAABAAABAQA=="}]}"#,
    );
    put(&root.join("stl"), "cube_ascii.stl", &ascii_stl(&cube));
    put(&root.join("detect"), "cube_ascii.stl", &ascii_stl(&cube));
    put(
        &root.join("ply"),
        "cube_ascii.ply",
        &write_ply_ascii(&cube).unwrap(),
    );
    put(
        &root.join("ply"),
        "polygons_strips.ply",
        b"ply\nformat ascii 1.0\ncomment c\nelement vertex 5\nproperty float x\nproperty float y\n\
property float z\nproperty uchar red\nelement face 2\nproperty list uchar int vertex_index\n\
property int flags\nelement tristrips 1\nproperty list int int vertex_indices\nelement edge 1\n\
property int a\nproperty int b\nend_header\n0 0 0 255\n1 0 0 0\n1 1 0 0\n0 1 0 0\n0 0 1 0\n\
4 0 1 2 3 7\n3 0 1 4 0\n8 0 1 2 3 -1 2 3 4\n0 1\n",
    );
    put(&root.join("ply"), "big_endian_float.ply", &{
        let mut b = b"ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\n\
property float y\nproperty float z\nelement face 1\nproperty list uchar ushort vertex_indices\n\
end_header\n"
            .to_vec();
        for p in [[0f32, 0., 0.], [1., 0., 0.], [0., 1., 0.]] {
            for c in p {
                b.extend_from_slice(&c.to_be_bytes());
            }
        }
        b.push(3);
        for i in [0u16, 1, 2] {
            b.extend_from_slice(&i.to_be_bytes());
        }
        b
    });
    put(
        &root.join("off"),
        "coff_polygons.off",
        b"# a comment\nCOFF 5 2 0 # counts on the header line\n0 0 0 255 0 0 255\n1 0 0\n1 1 0\n\
0 1 0\n\n0.5 0.5 1\n4 0 1 2 3 0.1 0.2 0.3\n3 0 1 4\n",
    );
    put(
        &root.join("off"),
        "homogeneous.off",
        b"4OFF\n3 1 0\n2 0 0 2\n0 4 0 2\n0 0 2 2\n3 0 1 2\n",
    );
    put(
        &root.join("off"),
        "ndim.off",
        b"nOFF 3\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    );
    put(
        &root.join("obj"),
        "polygons_refs.obj",
        b"mtllib a.mtl\no a\nv 0 0 0\nv 1 0 0\nv 1 1 0 1\nv 0 1 0 0.5 0.5 0.5\nvt 0 0\nvn 0 0 1\n\
usemtl m\ns 1\nf 1/1/1 2/1/1 3/1/1 4/1/1\ng b\nf -4//1 -3//1 -1//1\nl 1 2\n# end\n",
    );

    // Lattices: every basis family, moved points, a rotated frame.
    let d = root.join("lattice_json");
    let (lo, hi) = (DVec3::ZERO, DVec3::ONE);
    let mut o = LatticeOptions::default();
    o.dims = [2, 2, 2];
    o.degree = [1, 1, 1];
    put(
        &d,
        "trilinear.lattice.json",
        json::to_json(&Lattice::fit(lo, hi, &o).unwrap()).as_bytes(),
    );
    o.dims = [4, 4, 4];
    o.degree = [3, 3, 3];
    let mut l = Lattice::fit(lo, hi, &o).unwrap();
    presets::twist(&mut l, Axis::W, 45.0);
    put(
        &d,
        "cubic_twisted.lattice.json",
        json::to_json(&l).as_bytes(),
    );
    o.dims = [3, 4, 2];
    o.basis = BasisKind::Bernstein;
    let mut l = Lattice::fit(lo, hi, &o).unwrap();
    l.points_mut()[5] += DVec3::new(0.1, -0.2, 1e-7);
    put(&d, "bernstein.lattice.json", json::to_json(&l).as_bytes());
    o.dims = [3, 5, 6];
    o.degree = [2, 4, 5];
    o.basis = BasisKind::BSpline(KnotKind::Clamped);
    put(
        &d,
        "clamped_mixed.lattice.json",
        json::to_json(&Lattice::fit(lo, hi, &o).unwrap()).as_bytes(),
    );
    put(
        &d,
        "rotated_frame.lattice.json",
        br#"{"basis":"bspline","degree":[1,1,1],"knots":"uniform","dims":[2,2,2],
"frame":{"origin":[0,0,0],"axes":[[0,1,0],[-1,0,0],[0,0,1]],"size":[1,2,3]},
"points":[[0,0,0],[0,1,0],[-2,0,0],[-2,1,0],[0,0,3],[0,1,3],[-2,0,3],[-2,1,3]]}"#,
    );

    // `deform` takes structured bytes (arbitrary): a few deterministic pseudo-random inputs.
    let d = root.join("deform");
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    for k in 0..6 {
        let len = 64 + 96 * k;
        let bytes: Vec<u8> = (0..len)
            .map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (state >> 56) as u8
            })
            .collect();
        put(&d, &format!("random{k}"), &bytes);
    }
    println!("wrote seeds under {}", root.display());
}
