//! The instance's worker threads: a rayon pool that the instance owns, started at its first
//! build or solve and joined when the instance is dropped.
//!
//! A host may unload the library after fmi2FreeInstance (fmpy does at every free of its last
//! instance), and a study that extracts the FMU anew for every run loads a fresh copy each
//! time. A process-wide pool would outlive its copy: its threads would keep running (and keep
//! the copy's code mapped) after the host let go of it. Here the pool is the instance's, and
//! dropping it waits until every one of its threads has returned: rayon's own `ThreadPool`
//! drop only tells the threads to stop, so the threads are spawned by this module (rayon's
//! `spawn_handler`) and joined. When fmi2FreeInstance returns, no thread of the instance runs.
//!
//! The threads are plain POSIX threads (`pthread_create`), not `std::thread`s. With
//! `std::thread`s, joined all the same, every copy a host loaded stayed mapped after its
//! unload (the standard library's spawn leaves a thread-local destructor of the library on the
//! spawning thread, the host's, and glibc keeps a library loaded for as long as a thread holds
//! one), and every copy took one pthread key (of the process's 1,024) that is never deleted;
//! with these threads neither happens (docs/ROBUSTNESS.md section 8). For the same reason every call that reaches rayon code (the build, the balanced
//! states) goes through [`Workers::install`] or [`Workers::in_place_scope`], and the host's
//! thread only waits (rayon's lock latch, a mutex and a condition variable): no code of the
//! library leaves a thread-local destructor on a thread the host owns. A worker's own
//! destructors run when it exits, before the join returns.

use std::ffi::{c_void, CString};

/// Stack of a worker thread unless RAYON's builder asks for another [bytes]: glibc's default
/// (the usual 8 MiB stack limit); only the pages a thread touches are resident.
const STACK_SIZE: usize = 8 << 20;

/// The pool and the POSIX ids of its threads (none until first used).
#[derive(Default)]
pub struct Workers {
    pool: Option<rayon::ThreadPool>,
    threads: Vec<libc::pthread_t>,
}

/// Starts one POSIX thread that runs rayon's worker loop `thread`, named `name` (at most 15
/// bytes are kept, the kernel's limit).
fn spawn(thread: rayon::ThreadBuilder) -> std::io::Result<libc::pthread_t> {
    extern "C" fn run(data: *mut c_void) -> *mut c_void {
        // SAFETY: `data` is the Box that `spawn` leaked for this thread, taken back once.
        let thread = unsafe { Box::from_raw(data.cast::<rayon::ThreadBuilder>()) };
        // rayon catches the jobs' panics; a panic of its own loop aborts (it cannot unwind
        // out of this extern "C" function).
        thread.run();
        std::ptr::null_mut()
    }
    let stack = thread.stack_size().unwrap_or(STACK_SIZE);
    let name = thread.name().and_then(|n| CString::new(n.bytes().take(15).collect::<Vec<u8>>()).ok());
    let data = Box::into_raw(Box::new(thread)).cast::<c_void>();
    // SAFETY: plain libc calls on a local attribute object and id; `run` takes ownership of
    // `data` only when the thread was created, and it is freed here otherwise.
    unsafe {
        let mut attributes: libc::pthread_attr_t = std::mem::zeroed();
        let mut rc = libc::pthread_attr_init(&mut attributes);
        if rc == 0 {
            rc = libc::pthread_attr_setstacksize(&mut attributes, stack);
        }
        let mut id: libc::pthread_t = 0;
        if rc == 0 {
            rc = libc::pthread_create(&mut id, &attributes, run, data);
        }
        libc::pthread_attr_destroy(&mut attributes);
        if rc != 0 {
            drop(Box::from_raw(data.cast::<rayon::ThreadBuilder>()));
            return Err(std::io::Error::from_raw_os_error(rc));
        }
        if let Some(name) = name {
            // A name is a courtesy to whoever lists the host's threads; failing to set it
            // changes nothing.
            libc::pthread_setname_np(id, name.as_ptr());
        }
        Ok(id)
    }
}

impl Workers {
    /// The pool, started on first use with rayon's default size (RAYON_NUM_THREADS, else one
    /// thread per logical processor), as the global pool would have.
    fn pool(&mut self) -> Result<&rayon::ThreadPool, String> {
        if self.pool.is_none() {
            let threads = &mut self.threads;
            let built = rayon::ThreadPoolBuilder::new()
                .thread_name(|i| format!("GC worker {i}"))
                .spawn_handler(|thread| {
                    threads.push(spawn(thread)?);
                    Ok(())
                })
                .build();
            match built {
                Ok(pool) => self.pool = Some(pool),
                Err(e) => {
                    // rayon stops the threads it had started; wait for them.
                    self.join();
                    return Err(format!("the worker threads could not be started: {e}"));
                }
            }
        }
        // Set just above when it was None.
        self.pool.as_ref().ok_or_else(|| "the worker threads could not be started".to_string())
    }

    /// Runs `job` in the pool (the calling thread waits) and returns its result.
    pub fn install<R: Send>(&mut self, job: impl FnOnce() -> R + Send) -> Result<R, String> {
        Ok(self.pool()?.install(job))
    }

    /// rayon's `in_place_scope` on the pool: `body` runs on the calling thread and may spawn
    /// jobs into the pool; returns when they have all finished.
    pub fn in_place_scope<'scope, R>(
        &mut self,
        body: impl FnOnce(&rayon::Scope<'scope>) -> R,
    ) -> Result<R, String> {
        Ok(self.pool()?.in_place_scope(body))
    }

    /// The number of threads started (0 before the first use).
    #[cfg(test)]
    pub fn started(&self) -> usize {
        self.threads.len()
    }

    /// Stops the pool and waits for each of its threads to return.
    fn join(&mut self) {
        // Dropping the pool tells its threads to stop once they are out of work; nothing is
        // queued by then (every job of an instance is waited for inside the call that made it).
        drop(self.pool.take());
        let started = !self.threads.is_empty();
        for thread in self.threads.drain(..) {
            // SAFETY: a thread this module created and has not joined yet. Its return value is
            // null; an error (none is possible for a joinable thread joined once) leaves
            // nothing to do.
            unsafe { libc::pthread_join(thread, std::ptr::null_mut()) };
        }
        if started {
            // The threads allocated the model in malloc arenas of their own, which glibc keeps
            // for the next threads, free memory included: give the free pages back to the
            // system, or a host that loads fresh copies again and again would see its resident
            // memory grow by what the arenas hold.
            // SAFETY: malloc_trim only releases memory no allocation uses.
            unsafe { libc::malloc_trim(0) };
        }
    }
}

impl Drop for Workers {
    fn drop(&mut self) {
        self.join();
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Threads of this process named as the workers are (other tests run beside this one).
    fn worker_threads() -> usize {
        let Ok(tasks) = std::fs::read_dir("/proc/self/task") else { return 0 };
        tasks
            .filter_map(|t| std::fs::read_to_string(t.ok()?.path().join("comm")).ok())
            .filter(|name| name.starts_with("GC worker"))
            .count()
    }

    /// Held by every test of this crate that starts workers, so that the count of this
    /// process's worker threads is that of one test's.
    pub(crate) static STARTS_WORKERS: std::sync::Mutex<()> = std::sync::Mutex::new(());

    #[test]
    fn dropped_workers_have_joined_every_thread_they_started() {
        let _alone = STARTS_WORKERS.lock().unwrap_or_else(|e| e.into_inner());
        let mut workers = Workers::default();
        assert_eq!(workers.started(), 0);
        let sum: u64 = workers
            .install(|| {
                use rayon::prelude::*;
                (0..10_000u64).into_par_iter().sum()
            })
            .unwrap();
        assert_eq!(sum, 49_995_000);
        assert!(workers.started() >= 1);
        assert_eq!(worker_threads(), workers.started());
        drop(workers);
        // The threads have returned and been joined: none is left, not even exiting.
        assert_eq!(worker_threads(), 0);
    }
}
