//! Tallies what the `deform` fuzz target's inputs do (which error, or which kind of success),
//! to see that a corpus reaches the solver: `cargo run --release --manifest-path fuzz/Cargo.toml
//! --example deform_stats -- fuzz/corpus/deform [more dirs]`.

fn main() {
    let mut tally = std::collections::BTreeMap::<&str, usize>::new();
    for dir in std::env::args().skip(1) {
        for entry in std::fs::read_dir(&dir).expect("a corpus directory") {
            let path = entry.unwrap().path();
            let bytes = std::fs::read(&path).unwrap();
            match std::panic::catch_unwind(|| isovol_fuzz::deform(&bytes)) {
                Ok(outcome) => *tally.entry(outcome).or_default() += 1,
                Err(_) => {
                    println!("FAILED: {}", path.display());
                    *tally.entry("FAILED").or_default() += 1;
                }
            }
        }
    }
    for (outcome, n) in tally {
        println!("{n:8}  {outcome}");
    }
}
