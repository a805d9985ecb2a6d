//! Composites that follow an edit (`vrc/progressive.h`): a composite state
//! that recomposites only the rays a TF change touches, a coarse pass and
//! its refinement, and a coarse cache of a new view. Every call joins its
//! workers before it returns.

use std::fmt;
use std::marker::PhantomData;
use std::ptr::{self, NonNull};

use vrc_sys as sys;

use crate::cache::{BuildOptions, Cache, CompositeOptions, Shading};
use crate::error::{check, Error, ErrorCode, Result};
use crate::{Camera, Image, TransferFunction, Volume};

/// The last composite of a cache (`vrc_composite_state`): the next
/// [`CompositeState::update`] into the same image recomposites only the
/// rays whose levels, up to their termination, meet the levels the new TF
/// classifies differently; the image then equals [`Cache::composite`]'s,
/// bit for bit. `'c` covers the cache and the options' second TF and
/// pool. `Send`: a state may move to another thread, as the image does.
pub struct CompositeState<'c> {
    raw: NonNull<sys::vrc_composite_state>,
    // The stamp of the image as the last update left it (0: none).
    written: u64,
    _borrows: PhantomData<&'c ()>,
}

// SAFETY: vrc/progressive.h: "one thread at a time per state" (every call
// takes &mut self); what it borrows (cache, TFs, pool) is Sync.
unsafe impl Send for CompositeState<'_> {}

impl Drop for CompositeState<'_> {
    fn drop(&mut self) {
        // SAFETY: we own the handle.
        unsafe { sys::vrc_composite_state_free(self.raw.as_ptr()) }
    }
}

impl fmt::Debug for CompositeState<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("CompositeState").field("holds_an_image", &(self.written != 0)).finish()
    }
}

impl<'c> CompositeState<'c> {
    /// A state for composites of `cache` with `opts` (copied; a second TF
    /// of `opts` must outlive the state).
    pub fn new<'a: 'c>(cache: &'c Cache<'a>, opts: &CompositeOptions<'c>) -> Result<CompositeState<'c>> {
        let shading = opts.shading.map(Shading::to_raw);
        let o = opts.c_options(&shading)?;
        let mut out = ptr::null_mut();
        // SAFETY: the handle and options outlive the call; the state copies
        // the options and their shading.
        check(unsafe { sys::vrc_composite_state_create(&mut out, cache.as_ptr(), &o) })?;
        NonNull::new(out)
            .map(|raw| CompositeState { raw, written: 0, _borrows: PhantomData })
            .ok_or_else(|| Error::new(ErrorCode::Internal, "vrc returned success but no state"))
    }

    /// Composites `tf` into `image` (the cache's size): every ray the first
    /// time, with another image or after the image was written by anything
    /// else, else only those the change touches. Returns the rays
    /// composited.
    pub fn update(&mut self, image: &mut Image, tf: &TransferFunction) -> Result<u64> {
        self.write(image, |st, img, n| {
            // SAFETY: &mut self and &mut Image make both exclusively ours.
            unsafe { sys::vrc_composite_state_update(st, img, tf.as_ptr(), n) }
        })
    }

    /// The coarse pass of [`Cache::composite_coarse`] at k (2 ..= 16) for a
    /// drag's frames: where `image` holds this state's last coarse pass at
    /// k, only the grid rays the change touches are composited again and
    /// only their blocks written; the image equals the coarse pass's bit
    /// for bit. The next [`CompositeState::update`] composites every ray.
    /// Returns the rays composited.
    pub fn update_coarse(&mut self, image: &mut Image, tf: &TransferFunction, k: u32) -> Result<u64> {
        let k = k_i32(k)?;
        self.write(image, |st, img, n| {
            // SAFETY: &mut self and &mut Image make both exclusively ours.
            unsafe { sys::vrc_composite_state_update_coarse(st, img, tf.as_ptr(), k, n) }
        })
    }

    /// Runs one update. C takes the image it last wrote (a new image is
    /// another one to it) to hold that composite still, so pixels written
    /// meanwhile (data_mut, clear, another composite) would stay stale.
    fn write<F>(&mut self, image: &mut Image, call: F) -> Result<u64>
    where
        F: FnOnce(*mut sys::vrc_composite_state, *mut sys::vrc_image, &mut u64) -> sys::vrc_result,
    {
        if image.stamp() != self.written {
            self.reset();
        }
        let mut n = 0u64;
        let rc = call(self.raw.as_ptr(), image.as_mut_ptr(), &mut n);
        check(rc)?;
        self.written = image.stamp();
        Ok(n)
    }

    /// Forgets the last image: the next update composites every ray.
    pub fn reset(&mut self) {
        self.written = 0;
        // SAFETY: valid handle, exclusively ours.
        unsafe { sys::vrc_composite_state_reset(self.raw.as_ptr()) }
    }
}

type ProgressiveFn = unsafe extern "C" fn(
    *mut sys::vrc_image,
    *const sys::vrc_cache,
    *const sys::vrc_tf,
    i32,
    *const sys::vrc_composite_options,
) -> sys::vrc_result;

fn k_i32(k: u32) -> Result<i32> {
    i32::try_from(k).map_err(|_| Error::invalid(format!("k = {}: must be 2 ..= 16", k)))
}

impl<'a> Cache<'a> {
    fn progressive(
        &self,
        f: ProgressiveFn,
        image: &mut Image,
        tf: &TransferFunction,
        k: u32,
        opts: &CompositeOptions<'_>,
    ) -> Result<()> {
        let shading = opts.shading.map(Shading::to_raw);
        let o = opts.c_options(&shading)?;
        // SAFETY: handles and options outlive the call; &mut Image is ours.
        check(unsafe { f(image.as_mut_ptr(), self.as_ptr(), tf.as_ptr(), k_i32(k)?, &o) })
    }

    /// The coarse pass: every k-th ray each way (k = 2 ..= 16), the other
    /// pixels filled from the nearest composited ray.
    pub fn composite_coarse(&self, image: &mut Image, tf: &TransferFunction, k: u32, opts: &CompositeOptions<'_>) -> Result<()> {
        self.progressive(sys::vrc_composite_coarse, image, tf, k, opts)
    }

    /// Completes a coarse pass with the same arguments: `image` then equals
    /// [`Cache::composite`]'s, bit for bit.
    pub fn composite_refine(&self, image: &mut Image, tf: &TransferFunction, k: u32, opts: &CompositeOptions<'_>) -> Result<()> {
        self.progressive(sys::vrc_composite_refine, image, tf, k, opts)
    }

    /// The coarse pass's rays only, for a host that scales the small image
    /// up itself: `grid` must be ceil(w / k) x ceil(h / k) for the options'
    /// rect (w x h; the whole image without one), and its pixel (i, j) gets
    /// the ray (x + i k, y + j k), equal to [`Cache::composite`]'s pixel
    /// there bit for bit. k = 2 ..= 16; a grid of another size is
    /// [`ErrorCode::Mismatch`](crate::ErrorCode::Mismatch).
    pub fn composite_coarse_grid(&self, grid: &mut Image, tf: &TransferFunction, k: u32, opts: &CompositeOptions<'_>) -> Result<()> {
        self.progressive(sys::vrc_composite_coarse_grid, grid, tf, k, opts)
    }

    /// A coarse cache of a new view: the rays of `camera` at 1/k of its
    /// size (rounded up), for a first image while the camera moves.
    pub fn build_coarse(volume: &Volume<'a>, camera: &Camera, k: u32, opts: &BuildOptions) -> Result<Cache<'a>> {
        let shading = opts.shading.map(Shading::to_raw);
        let o = opts.c_options(&shading)?;
        let mut out = ptr::null_mut();
        // SAFETY: handles and options outlive the call.
        check(unsafe { sys::vrc_cache_build_coarse(&mut out, volume.as_ptr(), camera.as_ptr(), k_i32(k)?, &o) })?;
        Cache::from_out(out)
    }

    /// Composites this coarse cache (built with the same k) into `image`
    /// of the full view's size, each ray filling its k x k block.
    pub fn composite_coarse_view(&self, image: &mut Image, tf: &TransferFunction, k: u32, opts: &CompositeOptions<'_>) -> Result<()> {
        self.progressive(sys::vrc_composite_coarse_view, image, tf, k, opts)
    }
}
