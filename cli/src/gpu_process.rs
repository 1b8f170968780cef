//! A CLI process that opened a wgpu device ends without driver teardown.
//!
//! Mesa's lavapipe (the CPU Vulkan driver of CI machines) now and then aborts a process at exit
//! with "double free or corruption", after every output is written: its worker threads race the
//! static destructors that run at `exit`. So the CLI never destroys its device and, once it has
//! opened one, ends with `_exit` after flushing stdout and stderr; the OS reclaims the rest.
//! (Files are closed before: every writer is dropped when its command returns.)

use std::mem::ManuallyDrop;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

static OPENED: AtomicBool = AtomicBool::new(false);

/// Opens the GPU device; it lives until the process ends.
pub fn open() -> isovol::Result<ManuallyDrop<isovol::gpu::GpuContext>> {
    OPENED.store(true, Ordering::Relaxed);
    Ok(ManuallyDrop::new(pollster::block_on(
        isovol::gpu::request_device(),
    )?))
}

/// The process's exit: `_exit(code)` once a device was opened (see the module docs).
pub fn exit(code: u8) -> ExitCode {
    if OPENED.load(Ordering::Relaxed) {
        end_without_teardown(code);
    }
    ExitCode::from(code)
}

#[cfg(unix)]
fn end_without_teardown(code: u8) {
    use std::io::Write;
    let _ = std::io::stdout().flush();
    let _ = std::io::stderr().flush();
    unsafe extern "C" {
        fn _exit(status: i32) -> !;
    }
    // SAFETY: `_exit` takes any status and only ends the process; nothing Rust owns needs its
    // destructor to run (outputs are flushed above, files were closed by their writers' drops).
    unsafe { _exit(i32::from(code)) }
}

#[cfg(not(unix))]
fn end_without_teardown(_code: u8) {}
