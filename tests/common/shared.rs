//! Helpers that the CLI's tests (`cli/tests/tests.rs`) include as well: temporary directories,
//! a deterministic random source, mesh builders and distances.

use isovol::DVec3;
use isovol::mesh::TriMesh;

/// Largest distance between corresponding points of two lists (they must have equal lengths).
pub fn max_distance(a: &[DVec3], b: &[DVec3]) -> f64 {
    assert_eq!(a.len(), b.len(), "point lists of different lengths");
    a.iter()
        .zip(b)
        .map(|(p, q)| p.distance(*q))
        .fold(0.0, f64::max)
}

pub fn diagonal(mesh: &TriMesh) -> f64 {
    let (lo, hi) = mesh.bounds().unwrap();
    lo.distance(hi)
}

/// A fresh, unique directory under the system temp dir, removed (best effort) on drop.
pub struct TempDir(pub std::path::PathBuf);

impl TempDir {
    pub fn new(tag: &str) -> TempDir {
        use std::sync::atomic::{AtomicUsize, Ordering};
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir =
            std::env::temp_dir().join(format!("isovol-{tag}-{}-{nanos}-{n}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }

    pub fn path(&self, name: &str) -> std::path::PathBuf {
        self.0.join(name)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A small deterministic pseudo-random generator (64-bit LCG, top bits), for reproducible
/// "random-ish" test data.
pub struct Lcg(pub u64);

impl Lcg {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 11
    }

    /// Uniform in `0..n`.
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// `a` and `b` as one mesh (two shells).
pub fn join(a: &TriMesh, b: &TriMesh) -> TriMesh {
    let n = a.vertex_count() as u32;
    let mut m = a.clone();
    m.positions.extend_from_slice(&b.positions);
    m.triangles
        .extend(b.triangles.iter().map(|t| t.map(|i| i + n)));
    m
}

/// `mesh` with every face turned over (inside out).
pub fn flipped(mesh: &TriMesh) -> TriMesh {
    let mut m = mesh.clone();
    for t in &mut m.triangles {
        t.swap(1, 2);
    }
    m
}
