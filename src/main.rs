//! The `chainsynth` binary; all work is in the library's `cli` module.

// Counts the bytes in use, so that --max-memory ends in UNKNOWN, not an abort.
#[global_allocator]
static ALLOCATOR: chainsynth::limits::CountingAllocator = chainsynth::limits::CountingAllocator;

fn main() {
    std::process::exit(chainsynth::cli::main());
}
