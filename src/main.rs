//! The `seatlab` binary: a thin wrapper over the library's command line (`seatlab::cli`).

fn main() -> std::process::ExitCode {
    seatlab::cli::main()
}
