//! `KHR_mesh_quantization` positions, uncompressed: every component type, normalized or not,
//! against the specification's formulas computed here; strided views and sparse accessors (on a
//! dense and on an implicit base) read every value where the file puts it.

use glam::DVec3;
use isovol::Error;
use isovol::mesh::io::{MeshFormat, read_mesh_bytes};
use serde_json::{Value, json};

/// A one-primitive `POINTS` glTF whose POSITION is `count` values of `component_type` from
/// `bytes` (at `stride` when given), plus `extra` accessor fields.
fn quantized_points(
    component_type: u32,
    normalized: bool,
    bytes: &[u8],
    count: usize,
    stride: Option<usize>,
    extra: Value,
) -> Vec<u8> {
    let mut padded = bytes.to_vec();
    padded.resize(padded.len().next_multiple_of(4), 0);
    let mut view = json!({"buffer": 0, "byteLength": padded.len()});
    if let Some(s) = stride {
        view["byteStride"] = s.into();
    }
    let mut accessor = json!({"bufferView": 0, "componentType": component_type, "normalized": normalized,
                              "count": count, "type": "VEC3", "min": [-1e9, -1e9, -1e9], "max": [1e9, 1e9, 1e9]});
    for (k, v) in extra.as_object().unwrap() {
        accessor[k] = v.clone();
    }
    serde_json::to_vec(&json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_mesh_quantization"],
        "extensionsRequired": ["KHR_mesh_quantization"],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 0}]}],
        "accessors": [accessor],
        "bufferViews": [view],
        "buffers": [{"byteLength": padded.len(),
                     "uri": format!("data:application/octet-stream;base64,{}", base64::encode(&padded))}],
    }))
    .unwrap()
}

#[test]
fn quantized_positions_of_every_component_type_read_as_the_specification_normalizes_them() {
    // Component values with the extremes, each type's: (type, size, values as i64).
    let cases: [(u32, usize, Vec<i64>); 4] = [
        (5120, 1, vec![-128, -127, -1, 0, 1, 64, 127, 5, -5]),
        (5121, 1, vec![0, 1, 2, 127, 128, 200, 255, 7, 9]),
        (
            5122,
            2,
            vec![-32768, -32767, -1, 0, 1, 1000, 32767, -300, 12],
        ),
        (5123, 2, vec![0, 1, 2, 32767, 32768, 40000, 65535, 3, 4]),
    ];
    for (ty, size, values) in cases {
        let bytes: Vec<u8> = values
            .iter()
            .flat_map(|&v| v.to_le_bytes()[..size].to_vec())
            .collect();
        for normalized in [false, true] {
            let file = quantized_points(ty, normalized, &bytes, 3, None, json!({}));
            let mesh = read_mesh_bytes(&file, MeshFormat::Gltf)
                .unwrap_or_else(|e| panic!("{ty} {normalized}: {e}"));
            // The specification's formulas, in f64.
            let expected: Vec<f64> = values
                .iter()
                .map(|&c| {
                    let c = c as f64;
                    match (ty, normalized) {
                        (_, false) => c,
                        (5120, true) => (c / 127.0).max(-1.0),
                        (5121, true) => c / 255.0,
                        (5122, true) => (c / 32767.0).max(-1.0),
                        _ => c / 65535.0,
                    }
                })
                .collect();
            let got: Vec<f64> = mesh.positions.iter().flat_map(|p| p.to_array()).collect();
            assert_eq!(got.len(), expected.len());
            for (g, e) in got.iter().zip(&expected) {
                // Read as f32 (what the file's precision allows).
                assert!(
                    (g - e).abs() <= 1e-7 * e.abs().max(1e-3),
                    "{ty} {normalized}: {g} vs {e}"
                );
            }
            if normalized {
                assert!(got.iter().all(|g| (-1.0..=1.0).contains(g)));
            }
        }
    }
}

#[test]
fn strided_and_sparse_quantized_positions_read_every_value_where_it_is() {
    // i16 VEC3 at stride 8 (gltfpack's layout), the padding filled with junk.
    let values: [[i16; 3]; 3] = [[1, 2, 3], [-4, 5, -6], [700, -800, 900]];
    let mut bytes = Vec::new();
    for v in values {
        for c in v.into_iter().chain([0x7777]) {
            bytes.extend(c.to_le_bytes());
        }
    }
    let file = quantized_points(5122, false, &bytes, 3, Some(8), json!({}));
    let mesh = read_mesh_bytes(&file, MeshFormat::Gltf).unwrap();
    let want: Vec<DVec3> = values
        .iter()
        .map(|v| DVec3::from_array(v.map(f64::from)))
        .collect();
    assert_eq!(mesh.positions, want);

    // Sparse: value 1 replaced, on a dense base and on an implicit (all-zero) one. The sparse
    // indices (u8) and values (i16) follow the dense values in the same buffer view.
    let mut with_sparse = bytes.clone();
    let index_offset = with_sparse.len();
    with_sparse.extend([1u8, 0, 0, 0]);
    let value_offset = with_sparse.len();
    for c in [10i16, 20, 30] {
        with_sparse.extend(c.to_le_bytes());
    }
    let sparse = json!({"count": 1,
        "indices": {"bufferView": 1, "byteOffset": index_offset, "componentType": 5121},
        "values": {"bufferView": 1, "byteOffset": value_offset}});
    let mut json: Value = serde_json::from_slice(&quantized_points(
        5122,
        false,
        &with_sparse,
        3,
        None,
        json!({ "sparse": sparse }),
    ))
    .unwrap();
    // View 0: the dense values at stride 8; view 1: the whole buffer, for the sparse parts.
    let length = json["buffers"][0]["byteLength"].clone();
    json["bufferViews"] = json!([{"buffer": 0, "byteLength": 24, "byteStride": 8},
                                 {"buffer": 0, "byteLength": length}]);
    let mesh = read_mesh_bytes(&serde_json::to_vec(&json).unwrap(), MeshFormat::Gltf).unwrap();
    let mut replaced = want.clone();
    replaced[1] = DVec3::new(10.0, 20.0, 30.0);
    assert_eq!(mesh.positions, replaced);
    json["accessors"][0]
        .as_object_mut()
        .unwrap()
        .remove("bufferView");
    let mesh = read_mesh_bytes(&serde_json::to_vec(&json).unwrap(), MeshFormat::Gltf).unwrap();
    assert_eq!(
        mesh.positions,
        vec![DVec3::ZERO, DVec3::new(10.0, 20.0, 30.0), DVec3::ZERO]
    );
    // A sparse index past the count is a parse error naming the accessor.
    let at = json["accessors"][0]["sparse"]["indices"]["byteOffset"]
        .as_u64()
        .unwrap() as usize;
    let mut data = with_sparse.clone();
    data[at] = 3;
    data.resize(data.len().next_multiple_of(4), 0);
    json["buffers"][0]["uri"] = format!(
        "data:application/octet-stream;base64,{}",
        base64::encode(&data)
    )
    .into();
    match read_mesh_bytes(&serde_json::to_vec(&json).unwrap(), MeshFormat::Gltf) {
        Err(Error::Parse { message, .. }) => {
            assert!(
                message.contains("POSITION accessor 0: sparse index 0 is 3"),
                "{message}"
            )
        }
        other => panic!("{other:?}"),
    }
}
