//! The `helictl` binary: the library's command line ([`helictl::cli`]).

fn main() -> std::process::ExitCode {
    helictl::cli::main()
}
