//! The `quadplan` binary: the window (no command) and the headless commands;
//! compiled to wasm32 it is the browser app (see `web/build.sh`).

#[cfg(not(target_arch = "wasm32"))]
mod cli;

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    use clap::Parser;
    // Rust ignores SIGPIPE, so printing into a closed pipe (`| head`) would
    // panic; restore the default: end quietly, like any Unix filter.
    #[cfg(unix)]
    // SAFETY: called once at start-up, before any thread exists; SIG_DFL is a valid handler.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = match cli::Cli::try_parse() {
        Ok(cli) => cli,
        // --help and --version go to stdout: a full disk there is an error, not a silent success.
        Err(e) if !e.use_stderr() => {
            use std::io::Write as _;
            return match write!(std::io::stdout(), "{}", e.render()).and_then(|()| std::io::stdout().flush()) {
                Ok(()) => std::process::ExitCode::SUCCESS,
                Err(w) => {
                    let _ = writeln!(std::io::stderr(), "error: cannot write to stdout: {w}");
                    std::process::ExitCode::FAILURE
                }
            };
        }
        Err(e) => e.exit(),
    };
    match cli::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            // Not eprintln!: a full stderr must not turn the error into a panic.
            use std::io::Write as _;
            let _ = writeln!(std::io::stderr(), "error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

#[cfg(target_arch = "wasm32")]
fn main() {
    quadplan::app::web::start();
}
