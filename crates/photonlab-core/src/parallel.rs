//! Where a computation made of many parallel loops should start: on a worker of the rayon
//! pool, not on the caller's thread.
//!
//! A `par_iter` started from a thread outside the pool injects its job into the pool's global
//! queue and blocks the caller on a latch until it is done; started from a worker, it pushes
//! onto that worker's own deque and the worker joins in. For one loop the difference is a few
//! microseconds; an automatic MIRE runs dozens of loops per frame and a video corrector
//! hundreds, so the entry points of those computations move once onto a worker with
//! [`on_worker`] and every inner loop then starts from there (measured: an automatic MIRE of a
//! 640x512 frame ~10% faster, bench/py_overhead.py). Results do not change: the same loops
//! run with the same splits; only where the first one starts moves.

/// Runs `op` on a worker thread of the current rayon pool and returns its result: the pool the
/// caller is running in (so `ThreadPool::install` and `threads=` are respected), the global
/// pool otherwise. Already on a worker, `op` runs in place. A panic in `op` propagates to the
/// caller, as if `op` had been called directly.
///
/// ```
/// use photonlab_core::parallel::on_worker;
/// use rayon::prelude::*;
/// // The caller is not a worker of the pool; `op` is.
/// assert!(rayon::current_thread_index().is_none());
/// let (on_pool, sum) = on_worker(|| {
///     (rayon::current_thread_index().is_some(), (0..1000u64).into_par_iter().sum::<u64>())
/// });
/// assert!(on_pool);
/// assert_eq!(sum, 499_500);
/// ```
pub fn on_worker<R, F>(op: F) -> R
where
    R: Send,
    F: FnOnce() -> R + Send,
{
    if rayon::current_thread_index().is_some() {
        return op();
    }
    // `rayon::scope` runs its body on a worker of the pool (injecting it once when called from
    // outside) and returns the body's value.
    rayon::scope(|_| op())
}

#[cfg(test)]
mod tests {
    use super::on_worker;

    #[test]
    fn respects_the_installed_pool() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap();
        let n = pool.install(|| on_worker(rayon::current_num_threads));
        assert_eq!(n, 3);
    }

    #[test]
    fn panics_reach_the_caller() {
        let r = std::panic::catch_unwind(|| on_worker(|| panic!("inside")));
        assert!(r.is_err());
    }
}
