//! Memory per vertex, measured with a counting global allocator (this test binary only): what a
//! `Deformer` keeps (set-up data and working buffers), its peak while being built, and what a
//! solve allocates on top. The limits table of docs/limits.md quotes these numbers; this test keeps
//! them true (`cargo test --release --test memory -- --nocapture` prints them).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use isovol::Axis;
use isovol::DVec3;
use isovol::corrector::{Correction, Deformer};
use isovol::ffd::{Lattice, LatticeOptions, presets};
use isovol::mesh::primitives::icosphere;
use isovol::spline::{BasisKind, KnotKind};

struct Counting;

static CURRENT: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grow(n: usize) {
    let now = CURRENT.fetch_add(n, Ordering::Relaxed) + n;
    PEAK.fetch_max(now, Ordering::Relaxed);
}

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        grow(layout.size());
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        grow(layout.size());
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        CURRENT.fetch_sub(layout.size(), Ordering::Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size >= layout.size() {
            grow(new_size - layout.size());
        } else {
            CURRENT.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Runs `f`; returns its value, the bytes still allocated afterwards (net of what `f` freed)
/// and the peak above the starting point.
fn measure<T>(f: impl FnOnce() -> T) -> (T, isize, usize) {
    let before = CURRENT.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let value = f();
    let after = CURRENT.load(Ordering::Relaxed);
    let peak = PEAK.load(Ordering::Relaxed);
    (value, after as isize - before as isize, peak - before)
}

#[cfg(feature = "parallel")]
#[test]
fn bytes_per_vertex() {
    // 163,842 vertices, 327,680 faces.
    let mesh = icosphere(128, 1.0, DVec3::ZERO);
    let n = mesh.vertex_count() as f64;
    let mesh_bytes = (mesh.positions.capacity() * 24 + mesh.triangles.capacity() * 12) as f64;
    println!(
        "mesh itself: {:.1} B/vertex ({} vertices, {} faces)",
        mesh_bytes / n,
        mesh.vertex_count(),
        mesh.face_count()
    );
    let (lo, hi) = mesh.bounds().unwrap();
    let mut cases = Vec::new();
    for (name, basis, degree, dims) in [
        (
            "uniform cubic B-spline 10³ (fast path)",
            BasisKind::BSpline(KnotKind::Uniform),
            3,
            10,
        ),
        (
            "clamped cubic B-spline 10³",
            BasisKind::BSpline(KnotKind::Clamped),
            3,
            10,
        ),
        (
            "clamped quintic B-spline 10³",
            BasisKind::BSpline(KnotKind::Clamped),
            5,
            10,
        ),
        ("Bernstein 8³ (degree 7)", BasisKind::Bernstein, 7, 8),
    ] {
        let mut o = LatticeOptions::default();
        o.basis = basis;
        o.degree = [degree; 3];
        o.dims = [dims; 3];
        let mut lattice = Lattice::fit(lo, hi, &o).unwrap();
        presets::squash(&mut lattice, Axis::W, 0.7);
        let (deformer, kept, build_peak) = measure(|| Deformer::new(&mesh, &lattice).unwrap());
        let embedding = deformer.embedding().bytes_per_point();
        let mut deformer = deformer;
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let (solution, output, solve_peak) =
            measure(|| one.install(|| deformer.solve(&lattice, &Correction::default()).unwrap()));
        assert!(solution.report.relative_error <= 1e-12);
        drop(solution);
        // On several threads the first solve also builds the faces around each vertex (28) and
        // a per-face scratch value (16), which the deformer then keeps (and 4 while building).
        let two = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let (solution, _, threaded_peak) =
            measure(|| two.install(|| deformer.solve(&lattice, &Correction::default()).unwrap()));
        drop(solution);
        assert!(
            threaded_peak as f64 / n <= 26.0 + 49.0,
            "{}",
            threaded_peak as f64 / n
        );
        let per = |b: f64| b / n;
        println!(
            "{name}: embedding {embedding} B/vertex; Deformer keeps {:.1} B/vertex (peak {:.1} while \
             built); a solve peaks {:.1} B/vertex above that, returns {:.1} B/vertex",
            per(kept as f64),
            per(build_peak as f64),
            per(solve_peak as f64),
            per(output as f64),
        );
        cases.push((
            embedding,
            per(kept as f64),
            per(build_peak as f64),
            per(solve_peak as f64),
        ));
    }
    // What docs/limits.md quotes. Kept: the mesh copy (48: 24 per vertex + 12 per face, two faces
    // per vertex), working triangles (24), order and rank (8), rest and current coordinates
    // (48), the gradient (8) and the embedding: 136 + embedding bytes per vertex. While being
    // built, validation's sorted half-edges and the sort keys add about 76 + embedding.
    // A solve allocates the returned positions (24) and per-node buffers.
    assert_eq!(cases[0].0, 32);
    for &(embedding, kept, build, solve) in &cases {
        let embedding = embedding as f64;
        assert!(
            (kept - (136.0 + embedding)).abs() < 2.0,
            "{kept} vs 136 + {embedding}"
        );
        assert!(build <= 215.0 + 2.0 * embedding, "{build}");
        assert!(solve <= 26.0, "{solve}");
    }
}
