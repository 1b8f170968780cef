//! Rust errors as JS `Error`s with a stable `code` (`Error::code()`), and a panic hook that
//! keeps the panic's message: a panic aborts the wasm instance (a `RuntimeError: unreachable`
//! in JS), and the TypeScript layer turns that into an `IsovolError` with code `internal` and
//! this message.

use std::sync::Mutex;

use isovol::Error;
use wasm_bindgen::prelude::*;

/// The first panic's message, from whichever thread (the threaded build's workers share it).
/// Only `try_lock`: the browser's main thread may not block.
static LAST_PANIC: Mutex<Option<String>> = Mutex::new(None);

/// A JS `Error` whose `code` property is the error's stable code and `message` names the cause.
pub fn to_js(e: Error) -> JsValue {
    let err = js_sys::Error::new(&e.to_string());
    let _ = js_sys::Reflect::set(&err, &"code".into(), &e.code().into());
    err.set_name("IsovolError");
    err.into()
}

/// Every error code the Rust side can throw ([`Error::CODES`]): the npm package's tests check
/// that each has a TypeScript counterpart.
#[wasm_bindgen(js_name = errorCodes)]
pub fn error_codes() -> Vec<String> {
    Error::CODES.iter().map(|c| c.to_string()).collect()
}

/// An invalid-argument error naming the argument.
pub fn arg(name: &str, message: impl Into<String>) -> Error {
    Error::InvalidArgument {
        name: name.into(),
        message: message.into(),
    }
}

/// Installs the panic hook (idempotent; called by `init()`).
#[wasm_bindgen(js_name = installPanicHook)]
pub fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        let message = format!("isovol panicked (a bug, please report it): {info}");
        web_sys::console::error_1(&message.clone().into());
        if let Ok(mut last) = LAST_PANIC.try_lock() {
            last.get_or_insert(message);
        }
        #[cfg(feature = "threads")]
        isovol::note_wasm_panic();
    }));
}

/// The message of the last panic, if any.
#[wasm_bindgen(js_name = lastPanic)]
pub fn last_panic() -> Option<String> {
    LAST_PANIC.try_lock().ok().and_then(|last| last.clone())
}
