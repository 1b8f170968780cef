//! Reading GPU buffers back, asynchronously: `map_async` completes through a one-shot future,
//! which natively is driven by `Device::poll` and in the browser by its event loop.

use std::future::Future;
use std::pin::Pin;
use std::sync::{Arc, Mutex};
use std::task::{Context, Poll, Waker};

use crate::{Error, Result};

/// A one-shot channel's shared slot.
struct Slot<T> {
    value: Option<T>,
    waker: Option<Waker>,
}

/// Completes with the value sent to its [`Sender`].
pub struct Receiver<T>(Arc<Mutex<Slot<T>>>);

/// Sends one value to its [`Receiver`].
pub struct Sender<T>(Arc<Mutex<Slot<T>>>);

pub fn oneshot<T>() -> (Sender<T>, Receiver<T>) {
    let slot = Arc::new(Mutex::new(Slot {
        value: None,
        waker: None,
    }));
    (Sender(slot.clone()), Receiver(slot))
}

impl<T> Sender<T> {
    pub fn send(self, value: T) {
        if let Ok(mut s) = self.0.lock() {
            s.value = Some(value);
            if let Some(w) = s.waker.take() {
                w.wake();
            }
        }
    }
}

impl<T> Future for Receiver<T> {
    type Output = T;
    fn poll(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<T> {
        let mut s = match self.0.lock() {
            Ok(s) => s,
            Err(poisoned) => poisoned.into_inner(),
        };
        match s.value.take() {
            Some(v) => Poll::Ready(v),
            None => {
                s.waker = Some(cx.waker().clone());
                Poll::Pending
            }
        }
    }
}

/// Copies `sources` (buffer, bytes) into fresh staging buffers, submits, and returns their
/// contents once mapped.
pub async fn read_buffers(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    sources: &[(&wgpu::Buffer, u64)],
) -> Result<Vec<Vec<u8>>> {
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("readback"),
    });
    let staging: Vec<wgpu::Buffer> = sources
        .iter()
        .map(|&(src, size)| {
            let b = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("staging"),
                size: size.max(4),
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            if size > 0 {
                encoder.copy_buffer_to_buffer(src, 0, &b, 0, size);
            }
            b
        })
        .collect();
    queue.submit([encoder.finish()]);
    let mut receivers = Vec::with_capacity(staging.len());
    for b in &staging {
        let (tx, rx) = oneshot();
        b.slice(..)
            .map_async(wgpu::MapMode::Read, move |r| tx.send(r));
        receivers.push(rx);
    }
    #[cfg(not(target_arch = "wasm32"))]
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| Error::DeviceLost(format!("waiting for the GPU: {e}")))?;
    let mut out = Vec::with_capacity(staging.len());
    for ((b, rx), &(_, size)) in staging.iter().zip(receivers).zip(sources) {
        rx.await
            .map_err(|e| Error::DeviceLost(format!("mapping a result buffer: {e}")))?;
        let view = b
            .slice(..)
            .get_mapped_range()
            .map_err(|e| Error::DeviceLost(format!("reading a result buffer: {e}")))?;
        out.push(view[..size as usize].to_vec());
        drop(view);
        b.unmap();
    }
    Ok(out)
}
