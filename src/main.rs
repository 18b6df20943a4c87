//! The `chainsynth` binary; all work is in the library's `cli` module.

fn main() {
    std::process::exit(chainsynth::cli::main());
}
