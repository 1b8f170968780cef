//! Prints the `deform` case a fuzz input decodes to, and what it does:
//! `cargo run --release --manifest-path fuzz/Cargo.toml --example deform_case -- FILE`.

fn main() {
    for path in std::env::args().skip(1) {
        let bytes = std::fs::read(&path).expect("a file");
        println!("{path}:\n{:#?}", isovol_fuzz::deform_case(&bytes));
        println!("outcome: {}", isovol_fuzz::deform(&bytes));
    }
}
