//! Not a test: the measured time of `update()` on the CPU path in the browser (wasm) for the
//! benchmark's mesh sizes, printed for docs/demo.md. Run with
//! `cargo test -p isovol-wasm --target wasm32-unknown-unknown --release --test timing -- --include-ignored --nocapture`.
#![cfg(target_arch = "wasm32")]

use isovol::mesh::primitives::{icosphere, icosphere_frequency_for};
use isovol_wasm::WasmDeformer;
use wasm_bindgen_futures::JsFuture;
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

fn now() -> f64 {
    web_sys::window().unwrap().performance().unwrap().now()
}

#[wasm_bindgen_test]
#[ignore = "a measurement, not a test"]
async fn cpu_update_time() {
    for n in [100_000usize, 436_812] {
        let mesh = icosphere(icosphere_frequency_for(n), 1.0, glam::DVec3::ZERO);
        let positions: Vec<f64> = mesh.positions.iter().flat_map(|p| p.to_array()).collect();
        let indices: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
        let d = WasmDeformer::create_from_arrays(&positions, &indices, r#"{"backend": "cpu"}"#)
            .await
            .unwrap();
        d.preset("squash", "z", 0.7).unwrap();
        d.preset("twist", "z", 60.0).unwrap();
        let mut times = Vec::new();
        for _ in 0..6 {
            let t = now();
            JsFuture::from(d.update(None)).await.unwrap();
            times.push(now() - t);
        }
        times.sort_by(f64::total_cmp);
        console_log!(
            "wasm CPU update(), {} vertices: median {:.1} ms (min {:.1})",
            mesh.vertex_count(),
            times[3],
            times[0]
        );
    }
}
