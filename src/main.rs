//! The `aqmaps` binary: everything happens in `aqmaps::cli`.

fn main() -> std::process::ExitCode {
    let code = aqmaps::cli::main_with_args(std::env::args().collect());
    std::process::ExitCode::from(u8::from(code))
}
