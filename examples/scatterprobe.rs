use isovol::corrector::Deformer;
use isovol::ffd::{Lattice, LatticeOptions};
fn main() {
    let mesh =
        isovol::mesh::io::read_mesh(std::path::Path::new("data/meshes/armadillo.off")).unwrap();
    let mesh = isovol::mesh::primitives::subdivide_midpoint(
        &isovol::mesh::primitives::subdivide_midpoint(&mesh),
    );
    let (lo, hi) = mesh.bounds().unwrap();
    let l = Lattice::fit(lo, hi, &LatticeOptions::default()).unwrap();
    let d = Deformer::new(&mesh, &l).unwrap();
    let e = d.embedding();
    let g: Vec<f64> = (0..mesh.vertex_count()).map(|i| (i % 7) as f64).collect();
    let mut out = vec![0.0; l.node_count()];
    let run = |label: &str, out: &mut Vec<f64>| {
        let mut t = vec![];
        for _ in 0..15 {
            let s = std::time::Instant::now();
            out.fill(0.0);
            e.scatter(&g, out);
            t.push(s.elapsed().as_secs_f64() * 1e3);
        }
        t.sort_by(|a, b| a.partial_cmp(b).unwrap());
        println!("{label}: min {:.2} median {:.2}", t[0], t[7]);
    };
    run("main thread (global pool)", &mut out);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| run("1-thread pool", &mut out.clone()));
    let mut x = vec![0.0; mesh.vertex_count()];
    let mut t = vec![];
    for _ in 0..15 {
        let s = std::time::Instant::now();
        pool.install(|| e.gather_add(&out, &mut x));
        t.push(s.elapsed().as_secs_f64() * 1e3);
    }
    t.sort_by(|a, b| a.partial_cmp(b).unwrap());
    println!("gather 1-thread: min {:.2} median {:.2}", t[0], t[7]);
}
