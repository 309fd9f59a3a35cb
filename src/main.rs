//! The `bluenoise` binary: the explorer by default, headless subcommands otherwise.

fn main() -> std::process::ExitCode {
    bluenoise::cli::main()
}
