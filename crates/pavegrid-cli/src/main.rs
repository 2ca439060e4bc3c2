//! The `pavegrid` binary: a thin shell over [`pavegrid_cli::run`].
fn main() {
    // A closed pipe (`pavegrid study plan table-6-7 | head`) ends the process quietly, as it
    // does other Unix tools; Rust's runtime ignores SIGPIPE, so `println!` would panic instead.
    #[allow(unsafe_code)]
    // SAFETY: the first thing the process does, before any other thread exists; SIG_DFL is a
    // valid disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let code = pavegrid_cli::run(std::env::args_os());
    std::process::exit(code);
}
