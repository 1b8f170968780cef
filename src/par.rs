//! Fixed-chunk data parallelism: the one place that decides how the CPU corrector's loops are
//! split across threads.
//!
//! Every loop over `n` items is cut into chunks of [`CHUNK`] items, the same chunks whatever the
//! thread count; a reduction computes one partial per chunk and combines the partials in chunk
//! order. So one thread, seven threads and the build without threads perform the same
//! floating-point operations in the same order, and their results are bit-identical.
//!
//! With the `parallel` feature the chunks run on rayon's current thread pool (the global one,
//! or the one a caller `install`s); without it, in order on the calling thread.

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
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        (0..count)
            .into_par_iter()
            .map(|c| f(chunk_range(c, n)))
            .collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        (0..count).map(|c| f(chunk_range(c, n))).collect()
    }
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
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        data.par_chunks_mut(CHUNK)
            .enumerate()
            .map(|(c, chunk)| f(c * CHUNK, chunk))
            .collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        data.chunks_mut(CHUNK)
            .enumerate()
            .map(|(c, chunk)| f(c * CHUNK, chunk))
            .collect()
    }
}

/// `f(start, [chunk of a, chunk of b, chunk of c])` over three equally long slices.
pub(crate) fn for_each_chunk_mut3<T: Send>(
    [a, b, c]: [&mut [T]; 3],
    f: impl Fn(usize, [&mut [T]; 3]) + Sync,
) {
    assert!(a.len() == b.len() && b.len() == c.len());
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        a.par_chunks_mut(CHUNK)
            .zip(b.par_chunks_mut(CHUNK))
            .zip(c.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(i, ((a, b), c))| f(i * CHUNK, [a, b, c]));
    }
    #[cfg(not(feature = "parallel"))]
    {
        for (i, ((a, b), c)) in a
            .chunks_mut(CHUNK)
            .zip(b.chunks_mut(CHUNK))
            .zip(c.chunks_mut(CHUNK))
            .enumerate()
        {
            f(i * CHUNK, [a, b, c]);
        }
    }
}

/// Threads the CPU corrector runs on here: rayon's current pool, or 1 without the `parallel`
/// feature.
pub fn threads() -> usize {
    #[cfg(feature = "parallel")]
    {
        rayon::current_num_threads()
    }
    #[cfg(not(feature = "parallel"))]
    {
        1
    }
}
