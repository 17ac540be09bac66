//! The library's unit tests: what a source file checked of its own functions, kept here so
//! that `cargo test` compiles the library once (`[lib] test = false` in Cargo.toml).

mod alloc;
mod decay;
mod exact;
mod expr;
mod figures_paper;
mod figures_style;
mod files;
mod generate;
mod interval;
mod lib_example;
mod lm;
mod margins;
mod numfmt;
mod proof_potentials;
mod rodas;
mod scalar;
mod stats;
mod summary;
mod sweep;
mod sweep_files;
