//! A monotonic millisecond clock for the per-stage timings in reports. `std::time::Instant`
//! panics on `wasm32-unknown-unknown`, so there the clock reads 0 until the wasm layer
//! provides one.

#[cfg(not(target_arch = "wasm32"))]
pub(crate) fn now_ms() -> f64 {
    use std::sync::OnceLock;
    use std::time::Instant;
    static START: OnceLock<Instant> = OnceLock::new();
    START.get_or_init(Instant::now).elapsed().as_secs_f64() * 1e3
}

#[cfg(target_arch = "wasm32")]
pub(crate) fn now_ms() -> f64 {
    0.0
}
