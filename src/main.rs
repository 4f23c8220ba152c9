//! The `demx` command.

fn main() {
    std::process::exit(demx::cli::main());
}
