//! The covariance's eigendecomposition, stoppable part way.
//!
//! nalgebra's [`SymmetricEigen`] is O(n^3) and cannot stop part way: in a
//! thousand dimensions it takes seconds, longer than a Ctrl-C may wait.
//! From [`THREAD_FROM_DIM`] dimensions up it therefore runs on a thread of
//! its own while the caller polls its stop; once stopped the caller goes on
//! without it and the thread ends alone when its decomposition is done
//! (seconds at most; its result is dropped). Below that size it runs
//! inline, where it takes under a millisecond; in the browser, which has
//! no threads to spawn, it always does. Both paths call the same function,
//! so the values are the same to the bit.

use std::sync::mpsc;
use std::time::Duration;

use nalgebra::{DMatrix, Dyn, SymmetricEigen};

/// Dimensions from which the decomposition runs on its own thread (about
/// 10 ms of work there, so a thread's start is a small share of it).
pub const THREAD_FROM_DIM: usize = 200;

/// How often the caller looks at its stop while a decomposition runs.
const POLL: Duration = Duration::from_millis(10);

/// The eigendecomposition of the symmetric `sym`, or `None` once
/// `interrupted` says so before it is done.
pub fn symmetric_eigen(sym: DMatrix<f64>, interrupted: &dyn Fn() -> bool) -> Option<SymmetricEigen<f64, Dyn>> {
    // The browser has no threads to spawn.
    if sym.nrows() < THREAD_FROM_DIM || cfg!(target_arch = "wasm32") {
        return Some(SymmetricEigen::new(sym));
    }
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        // The caller may have gone on without it: a closed channel is fine.
        let _ = tx.send(SymmetricEigen::new(sym));
    });
    loop {
        match rx.recv_timeout(POLL) {
            Ok(eig) => return Some(eig),
            // A thread that panicked has no result to give.
            Err(mpsc::RecvTimeoutError::Disconnected) => return None,
            Err(mpsc::RecvTimeoutError::Timeout) if interrupted() => return None,
            Err(mpsc::RecvTimeoutError::Timeout) => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spd(n: usize) -> DMatrix<f64> {
        let a = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 13) % 11) as f64 / 11.0);
        &a * a.transpose() + DMatrix::identity(n, n)
    }

    #[test]
    fn the_thread_gives_the_inline_values_to_the_bit() {
        let m = spd(THREAD_FROM_DIM);
        let threaded = symmetric_eigen(m.clone(), &|| false).expect("not interrupted");
        let inline = SymmetricEigen::new(m);
        assert_eq!(threaded.eigenvalues, inline.eigenvalues);
        assert_eq!(threaded.eigenvectors, inline.eigenvectors);
    }

    #[test]
    fn a_stop_ends_the_wait() {
        assert!(symmetric_eigen(spd(THREAD_FROM_DIM + 300), &|| true).is_none());
        assert!(
            symmetric_eigen(spd(3), &|| true).is_some(),
            "small ones run inline, whole"
        );
    }
}
