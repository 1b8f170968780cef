//! Fixed-chunk data parallelism: the one place that decides how the CPU corrector's loops are
//! split across threads.
//!
//! Every loop over `n` items is cut into chunks of [`CHUNK`] items, the same chunks whatever the
//! thread count; a reduction computes one partial per chunk and combines the partials in chunk
//! order. So one thread, seven threads and the build without threads perform the same
//! floating-point operations in the same order, and their results are bit-identical.
//!
//! Every loop goes through one primitive, `for_each_index(count, job)`, which runs `job(c)` once
//! for every chunk `c`:
//! - without the `parallel` feature, in order on the calling thread;
//! - natively, on rayon's current thread pool (the global one, or one a caller `install`s);
//!   the calling thread waits, asleep;
//! - in the threaded wasm build, on the calling thread **and** the pool's Web Workers. The
//!   browser's main thread may not block (`memory.atomic.wait` traps there), so rayon would
//!   leave it spinning while the workers compute; instead it takes chunks itself, and spins
//!   only while the last chunks finish. A pool of `n − 1` workers then keeps `n` cores busy.

use std::ops::Range;

/// Items per chunk. Large enough that a chunk's work (≥ ~100 µs for the vertex kernels) hides
/// the scheduling cost, small enough that a 100K-vertex mesh still splits over 12 threads.
pub(crate) const CHUNK: usize = 8192;

/// The chunk ranges of `0..n`.
fn chunk_range(c: usize, n: usize) -> Range<usize> {
    c * CHUNK..((c + 1) * CHUNK).min(n)
}

/// `f(range)` for every chunk of `0..n`; the results in chunk order.
pub(crate) fn map_chunks<T: Send>(n: usize, f: impl Fn(Range<usize>) -> T + Sync) -> Vec<T> {
    let count = n.div_ceil(CHUNK);
    let mut out: Vec<T> = Vec::with_capacity(count);
    let slots = SharedPtr(out.as_mut_ptr());
    for_each_index(count, &|c| {
        let value = f(chunk_range(c, n));
        // SAFETY: every `c < count` is visited exactly once, so each slot is written once, and
        // the capacity holds `count` slots.
        unsafe { slots.get().add(c).write(value) };
    });
    // SAFETY: all `count` slots were written above (a panicking `f` unwinds past this line).
    unsafe { out.set_len(count) };
    out
}

/// `f(i)` for every `i < n`, one job each; the results in order. For coarse, independent items
/// (a bake's frames), whose results do not depend on the thread count.
pub(crate) fn map_each<T: Send>(n: usize, f: impl Fn(usize) -> T + Sync) -> Vec<T> {
    let mut out: Vec<T> = Vec::with_capacity(n);
    let slots = SharedPtr(out.as_mut_ptr());
    for_each_index(n, &|i| {
        let value = f(i);
        // SAFETY: every `i < n` is visited exactly once, so each slot is written once, and the
        // capacity holds `n` slots.
        unsafe { slots.get().add(i).write(value) };
    });
    // SAFETY: all `n` slots were written above (a panicking `f` unwinds past this line).
    unsafe { out.set_len(n) };
    out
}

/// `f(start, chunk)` for every chunk of `data` (`start` = index of the chunk's first item).
pub(crate) fn for_each_chunk_mut<T: Send>(data: &mut [T], f: impl Fn(usize, &mut [T]) + Sync) {
    map_chunks_mut(data, f);
}

/// `f(start, chunk)` for every chunk of `data`; the results in chunk order.
pub(crate) fn map_chunks_mut<T: Send, R: Send>(
    data: &mut [T],
    f: impl Fn(usize, &mut [T]) -> R + Sync,
) -> Vec<R> {
    let n = data.len();
    let base = SharedPtr(data.as_mut_ptr());
    map_chunks(n, |r| {
        let start = r.start;
        // SAFETY: the chunk ranges are disjoint and inside `data`, borrowed mutably for the call.
        f(start, unsafe { base.slice(r) })
    })
}

/// `f(start, [chunk of a, chunk of b, chunk of c])` over three equally long slices.
pub(crate) fn for_each_chunk_mut3<T: Send>(
    [a, b, c]: [&mut [T]; 3],
    f: impl Fn(usize, [&mut [T]; 3]) + Sync,
) {
    assert!(a.len() == b.len() && b.len() == c.len());
    let n = a.len();
    let [a, b, c] = [a, b, c].map(|s| SharedPtr(s.as_mut_ptr()));
    map_chunks(n, |r| {
        // SAFETY: as in `map_chunks_mut`, for each of the three slices.
        let chunks = unsafe { [a.slice(r.clone()), b.slice(r.clone()), c.slice(r.clone())] };
        f(r.start, chunks)
    });
}

/// A pointer handed to every chunk's job; each job touches only its own chunk's items.
struct SharedPtr<T>(*mut T);

// SAFETY: the jobs write disjoint items (see the call sites), and `T: Send` moves them across.
unsafe impl<T: Send> Sync for SharedPtr<T> {}

impl<T> SharedPtr<T> {
    /// The pointer (a method, so closures capture the `Sync` wrapper, not its field).
    fn get(&self) -> *mut T {
        self.0
    }

    /// # Safety
    /// `r` lies inside the allocation, and no other live reference overlaps it.
    unsafe fn slice<'a>(&self, r: Range<usize>) -> &'a mut [T] {
        unsafe { std::slice::from_raw_parts_mut(self.0.add(r.start), r.len()) }
    }
}

/// `job(c)` for every `c < count`, each exactly once, in any order and on any thread.
#[cfg(not(feature = "parallel"))]
fn for_each_index(count: usize, job: &(dyn Fn(usize) + Sync)) {
    (0..count).for_each(job);
}

/// `job(c)` for every `c < count`, each exactly once, in any order and on any thread.
#[cfg(all(feature = "parallel", not(target_arch = "wasm32")))]
fn for_each_index(count: usize, job: &(dyn Fn(usize) + Sync)) {
    use rayon::prelude::*;
    (0..count).into_par_iter().for_each(job);
}

/// `job(c)` for every `c < count`, each exactly once: the calling thread and up to
/// `count − 1` pool workers take indices from one counter.
#[cfg(all(feature = "parallel", target_arch = "wasm32"))]
fn for_each_index(count: usize, job: &(dyn Fn(usize) + Sync)) {
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// What the helpers share with the caller, on the caller's stack.
    struct Shared<'a> {
        next: AtomicUsize,
        running: AtomicUsize,
        count: usize,
        job: &'a (dyn Fn(usize) + Sync),
    }
    impl Shared<'_> {
        fn drain(&self) {
            loop {
                let c = self.next.fetch_add(1, Ordering::Relaxed);
                if c >= self.count {
                    break;
                }
                (self.job)(c);
            }
        }
    }

    // Before the pool exists, rayon must not be touched (its default pool cannot start threads
    // here). A job that itself runs chunks, on a worker, runs them in place.
    let workers = WASM_WORKERS.load(Ordering::Acquire);
    let helpers = if workers == 0 || rayon::current_thread_index().is_some() {
        0
    } else {
        workers.min(count.saturating_sub(1))
    };
    if helpers == 0 {
        (0..count).for_each(job);
        return;
    }
    let shared = Shared {
        next: AtomicUsize::new(0),
        running: AtomicUsize::new(helpers),
        count,
        job,
    };
    let address = &shared as *const Shared<'_> as usize;
    for _ in 0..helpers {
        rayon::spawn(move || {
            // SAFETY: the caller does not return (and `shared` stays alive) until every helper
            // has decremented `running`, the helper's last access to `shared`.
            let shared = unsafe { &*(address as *const Shared<'_>) };
            shared.drain();
            shared.running.fetch_sub(1, Ordering::Release);
        });
    }
    shared.drain();
    // The last chunks are at most one chunk's work away; a helper that never started finds
    // no index left and leaves at once.
    while shared.running.load(Ordering::Acquire) != 0 {
        // A panicking worker aborts its own instance and never decrements `running`: panic
        // here too, so that the caller sees an error rather than a page that hangs.
        assert!(
            !WASM_WORKER_PANICKED.load(Ordering::Relaxed),
            "a CPU corrector worker thread panicked (its message is in the console)"
        );
        std::hint::spin_loop();
    }
}

/// Threads the CPU corrector runs on here: rayon's current pool; in the threaded wasm build
/// the pool's workers plus the calling thread, which computes too; 1 without the `parallel`
/// feature.
pub fn threads() -> usize {
    #[cfg(all(feature = "parallel", not(target_arch = "wasm32")))]
    {
        rayon::current_num_threads()
    }
    #[cfg(all(feature = "parallel", target_arch = "wasm32"))]
    {
        WASM_WORKERS.load(std::sync::atomic::Ordering::Acquire) + 1
    }
    #[cfg(not(feature = "parallel"))]
    {
        1
    }
}

/// Workers of the global rayon pool in the threaded wasm build; 0 until the bindings have
/// started it.
#[cfg(all(feature = "parallel", target_arch = "wasm32"))]
static WASM_WORKERS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// Threaded wasm build: tells the CPU corrector that the global rayon pool now runs `workers`
/// Web Workers (the bindings call this once their `initThreadPool` has resolved). Until then
/// every loop runs on the calling thread.
#[cfg(all(feature = "parallel", target_arch = "wasm32"))]
#[doc(hidden)]
pub fn set_wasm_workers(workers: usize) {
    WASM_WORKERS.store(workers, std::sync::atomic::Ordering::Release);
}

/// Set by the bindings' panic hook when a thread panics (threaded wasm build).
#[cfg(all(feature = "parallel", target_arch = "wasm32"))]
static WASM_WORKER_PANICKED: std::sync::atomic::AtomicBool =
    std::sync::atomic::AtomicBool::new(false);

/// Threaded wasm build: the bindings' panic hook calls this, so that a thread waiting for a
/// panicked worker's chunks stops waiting.
#[cfg(all(feature = "parallel", target_arch = "wasm32"))]
#[doc(hidden)]
pub fn note_wasm_panic() {
    WASM_WORKER_PANICKED.store(true, std::sync::atomic::Ordering::Relaxed);
}
