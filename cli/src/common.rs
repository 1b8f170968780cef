//! What several subcommands share: the report format flag, and (from `isovol-bench`) the
//! embedded mesh and thread pools.

use clap::ValueEnum;

pub use isovol_bench::common::{BUNNY_OFF, cores, thread_pool};

/// `--report`: a human-readable report or one JSON document.
#[derive(Clone, Copy, ValueEnum, PartialEq)]
pub enum ReportArg {
    Text,
    Json,
}
