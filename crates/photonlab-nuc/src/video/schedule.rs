//! Where a key frame's MIRE runs ([`super::keys`]): on a thread of its own when the caller
//! pushes from outside the rayon pool, and in a pool of its own when the caller waits for its
//! frames (a camera's frame period) rather than pushing them back to back. The output is the
//! same wherever it runs; only when the pushes return depends on it.

use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The time between pushes above which the caller counts as waiting for its frames (a camera)
/// rather than pushing them back to back (frames read ahead from a file).
pub(super) const CALLER_WAITED: Duration = Duration::from_millis(2);

/// Where the pushes come from, and when.
#[derive(Clone, Copy, Debug)]
pub(super) struct Caller {
    /// The last push came from outside the rayon pool (a key frame's MIRE can then run on a
    /// thread of its own; a blocking wait inside the pool could hold the very worker it needs).
    pub(super) outside_pool: bool,
    /// The last push came [`CALLER_WAITED`] or more after the one before returned.
    pub(super) waited: bool,
    /// When the last push returned.
    pub(super) returned: Option<Instant>,
}

impl Default for Caller {
    fn default() -> Self {
        Caller {
            outside_pool: false,
            waited: true,
            returned: None,
        }
    }
}

impl Caller {
    /// Notes where a push comes from and whether the caller waited for it.
    pub(super) fn arrive(&mut self) {
        self.outside_pool = rayon::current_thread_index().is_none();
        self.waited = self.returned.is_none_or(|t| t.elapsed() >= CALLER_WAITED);
    }

    /// Notes when a push returns.
    pub(super) fn leave(&mut self) {
        self.returned = Some(Instant::now());
    }

    /// Starts `job` on a thread of its own, called from a worker of the caller's pool. When
    /// the caller waits for its frames, the job runs in the key-frame pool ([`key_pool`]), so
    /// that its parallel loops queue apart from those of the pushes; frames pushed back to
    /// back gain nothing from a second pool, and it runs in the caller's.
    pub(super) fn spawn<T: Send + 'static>(
        &self,
        job: impl FnOnce() -> T + Send + 'static,
    ) -> std::io::Result<JoinHandle<T>> {
        let threads = rayon::current_num_threads();
        let apart = self.waited;
        std::thread::Builder::new()
            .name("photonlab-key-frame".into())
            .spawn(move || match apart.then(|| key_pool(threads)).flatten() {
                Some(pool) => pool.install(job),
                None => job(),
            })
    }
}

/// Waits for a job [`Caller::spawn`] started: a caller outside the pool blocks (the job's
/// parallel loops run on the pool's workers); a worker runs the pool's pending jobs meanwhile
/// (among them, when it is the same pool, the job's own loops).
pub(super) fn join<T>(handle: JoinHandle<T>) -> std::thread::Result<T> {
    if rayon::current_thread_index().is_some() {
        while !handle.is_finished() {
            if rayon::yield_now() != Some(rayon::Yield::Executed) {
                std::thread::yield_now();
            }
        }
    }
    handle.join()
}

/// The pool of the key frames' MIRE when the caller waits for its frames, as many threads as
/// the caller's pool, the two pools sharing the cores: a rayon pool takes up a newly injected
/// job only once its workers' own queues are empty, so in the caller's pool the pushes would
/// wait behind whole loops of the key frame's MIRE. `None` if it cannot be built (the key
/// frame's MIRE then shares the caller's pool).
fn key_pool(threads: usize) -> Option<&'static rayon::ThreadPool> {
    static POOL: std::sync::OnceLock<Option<rayon::ThreadPool>> = std::sync::OnceLock::new();
    POOL.get_or_init(|| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("photonlab-key-frame-{i}"))
            .build()
            .ok()
    })
    .as_ref()
}
