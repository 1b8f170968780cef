//! A monotonic millisecond clock for the per-stage timings in reports. `std::time::Instant`
//! panics on `wasm32-unknown-unknown`, so there the clock reads 0 until the embedding layer
//! provides one with [`set_clock`] (the wasm bindings pass `performance.now`), which keeps this
//! crate free of web imports.

use std::sync::OnceLock;

static CLOCK: OnceLock<fn() -> f64> = OnceLock::new();

/// Installs the millisecond clock the reports' stage timings use (first call wins). Only needed
/// where `std::time::Instant` does not work (`wasm32-unknown-unknown`); natively it is ignored.
pub fn set_clock(clock: fn() -> f64) {
    let _ = CLOCK.set(clock);
}

#[cfg(not(target_arch = "wasm32"))]
pub(crate) fn now_ms() -> f64 {
    use std::time::Instant;
    static START: OnceLock<Instant> = OnceLock::new();
    START.get_or_init(Instant::now).elapsed().as_secs_f64() * 1e3
}

#[cfg(target_arch = "wasm32")]
pub(crate) fn now_ms() -> f64 {
    CLOCK.get().map_or(0.0, |clock| clock())
}
