//! Worker threads a host keeps between composites (`vrc/thread_pool.h`).

use std::ptr::{self, NonNull};

use vrc_sys as sys;

use crate::error::{check, Result};
use crate::to_i32;

/// Worker threads kept between composites (`vrc_thread_pool`). Without
/// one, each composite starts its threads and joins them before it
/// returns; a pool's workers instead wait, blocked and taking no CPU, from
/// one call to the next, which saves some 60 to 90 µs a call on a small VM.
/// Name it in [`crate::CompositeOptions::pool`]; images are the same bit for
/// bit. A pool serves one call at a time: a call from another thread
/// meanwhile starts threads of its own. Dropping it joins the workers (the
/// borrow checker keeps it alive while options borrow it).
#[derive(Debug)]
pub struct ThreadPool {
    raw: NonNull<sys::vrc_thread_pool>,
}

// SAFETY: vrc/thread_pool.h: created, used and freed from any thread; calls
// from many threads at once are served one at a time, the others on threads
// of their own.
unsafe impl Send for ThreadPool {}
unsafe impl Sync for ThreadPool {}

impl ThreadPool {
    /// Starts a pool of `threads` threads in all, the calling thread of each
    /// composite counted as one (0 = [`crate::default_threads`]).
    pub fn new(threads: u32) -> Result<ThreadPool> {
        let mut out = ptr::null_mut();
        // SAFETY: `out` is a valid place for the handle.
        check(unsafe { sys::vrc_thread_pool_create(&mut out, to_i32(threads as usize, "threads")?) })?;
        Ok(ThreadPool { raw: NonNull::new(out).expect("vrc_thread_pool_create returned OK and NULL") })
    }

    /// The pool's thread count, the caller's included.
    pub fn threads(&self) -> u32 {
        // SAFETY: a live handle.
        unsafe { sys::vrc_thread_pool_threads(self.raw.as_ptr()) as u32 }
    }

    pub(crate) fn as_ptr(&self) -> *mut sys::vrc_thread_pool {
        self.raw.as_ptr()
    }
}

impl Drop for ThreadPool {
    fn drop(&mut self) {
        // SAFETY: we own the handle, and no call borrows it any more.
        unsafe { sys::vrc_thread_pool_free(self.raw.as_ptr()) }
    }
}
