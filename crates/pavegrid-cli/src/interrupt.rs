//! Ctrl-C for the long subcommands (`genesis`, `triaxial`): the first SIGINT asks the run to stop
//! at its next cycle check, so it ends through its normal error path (the state it reached kept in
//! `failed_state.h5`, files already written left alone) and the program exits 130; a second
//! SIGINT kills it at once, as the default handler would.
//!
//! The handler is installed only while such a subcommand runs and the previous one is restored
//! afterwards, so the Python wheel's `pavegrid` entry point (which runs this CLI inside the
//! interpreter) gets Python's own handler back.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// True once Ctrl-C was pressed while a [`Guard`] was alive.
pub(crate) fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// The exit status of a run stopped by Ctrl-C (128 + SIGINT, as shells report it).
pub(crate) const EXIT: i32 = 130;

#[cfg(unix)]
extern "C" fn on_sigint(_: libc::c_int) {
    // Only async-signal-safe work here: an atomic swap, signal() and raise().
    if REQUESTED.swap(true, Ordering::Relaxed) {
        // SAFETY: signal and raise are async-signal-safe (POSIX.1-2008, signal-safety(7)).
        #[allow(unsafe_code)]
        unsafe {
            libc::signal(libc::SIGINT, libc::SIG_DFL);
            libc::raise(libc::SIGINT);
        }
    }
}

/// Installs the handler; dropping it restores the previous one.
pub(crate) struct Guard {
    #[cfg(unix)]
    previous: libc::sighandler_t,
}

impl Guard {
    /// Installs the Ctrl-C handler (on Unix; elsewhere Ctrl-C keeps its default effect).
    pub(crate) fn install() -> Guard {
        REQUESTED.store(false, Ordering::Relaxed);
        #[cfg(unix)]
        {
            let handler = on_sigint as extern "C" fn(libc::c_int);
            // SAFETY: installs a handler that does only async-signal-safe work.
            #[allow(unsafe_code)]
            let previous = unsafe { libc::signal(libc::SIGINT, handler as libc::sighandler_t) };
            Guard { previous }
        }
        #[cfg(not(unix))]
        Guard {}
    }
}

impl Drop for Guard {
    fn drop(&mut self) {
        #[cfg(unix)]
        if self.previous != libc::SIG_ERR {
            // SAFETY: restores the handler that was installed before (or the default).
            #[allow(unsafe_code)]
            unsafe {
                libc::signal(libc::SIGINT, self.previous);
            }
        }
    }
}
