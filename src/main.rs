//! The `spanfe` command: see `spanfe --help` and the README.

fn main() {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    std::process::exit(spanfe::cli::run(&argv));
}
