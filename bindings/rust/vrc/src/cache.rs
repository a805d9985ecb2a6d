//! The ray-sample cache, its build and composite options, and the direct
//! raycaster.

use std::any::Any;
use std::fmt;
use std::marker::PhantomData;
use std::mem::MaybeUninit;
use std::os::raw::{c_int, c_void};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::ptr::{self, NonNull};

use vrc_sys as sys;

use crate::error::{check, Error, ErrorCode, Result};
use crate::{path_to_cstring, to_i32, Camera, Image, ThreadPool, TransferFunction, Volume};

/// One directional light and a Blinn-Phong material (`vrc_shading`).
/// `Default` gives the library's defaults: a headlight, ambient 0.25,
/// diffuse 0.75, specular 0.35, shininess 24.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shading {
    /// World-space direction toward the light; all zero = headlight.
    pub light_direction: [f64; 3],
    /// Ambient term.
    pub ambient: f32,
    /// Diffuse coefficient.
    pub diffuse: f32,
    /// Specular coefficient.
    pub specular: f32,
    /// Specular exponent.
    pub shininess: f32,
}

impl Default for Shading {
    fn default() -> Self {
        let mut s = MaybeUninit::<sys::vrc_shading>::uninit();
        // SAFETY: init fills the whole struct; version 1 is always known.
        let rc = unsafe { sys::vrc_shading_init(s.as_mut_ptr(), sys::VRC_SHADING_VERSION) };
        assert_eq!(rc, sys::VRC_OK, "vrc_shading_init");
        let s = unsafe { s.assume_init() };
        Shading {
            light_direction: s.light_direction,
            ambient: s.ambient,
            diffuse: s.diffuse,
            specular: s.specular,
            shininess: s.shininess,
        }
    }
}

impl Shading {
    pub(crate) fn to_raw(self) -> sys::vrc_shading {
        sys::vrc_shading {
            version: sys::VRC_SHADING_VERSION,
            flags: 0,
            light_direction: self.light_direction,
            ambient: self.ambient,
            diffuse: self.diffuse,
            specular: self.specular,
            shininess: self.shininess,
        }
    }
}

/// How the shading terms are stored per sample (`vrc_storage`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Storage {
    /// Diffuse and specular terms, a byte each (the default).
    #[default]
    Preshade,
    /// A quantized normal; the light can change at composite time.
    ReflectionCube,
    /// Densities only: emission-absorption, unshaded (`VRC_STORAGE_NONE`).
    DensityOnly,
}

impl Storage {
    fn raw(self) -> u32 {
        match self {
            Storage::Preshade => sys::VRC_STORAGE_PRESHADE,
            Storage::ReflectionCube => sys::VRC_STORAGE_REFLECTION_CUBE,
            Storage::DensityOnly => sys::VRC_STORAGE_NONE,
        }
    }
    fn from_raw(v: u32) -> Option<Storage> {
        match v {
            sys::VRC_STORAGE_PRESHADE => Some(Storage::Preshade),
            sys::VRC_STORAGE_REFLECTION_CUBE => Some(Storage::ReflectionCube),
            sys::VRC_STORAGE_NONE => Some(Storage::DensityOnly),
            _ => None,
        }
    }
}

/// How runs of samples are laid out (`vrc_encoding`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Encoding {
    /// Fixed-width samples (the default).
    #[default]
    Plain,
    /// Compressed runs.
    Packed,
}

impl Encoding {
    fn raw(self) -> u32 {
        match self {
            Encoding::Plain => sys::VRC_ENCODING_PLAIN,
            Encoding::Packed => sys::VRC_ENCODING_PACKED,
        }
    }
    fn from_raw(v: u32) -> Option<Encoding> {
        match v {
            sys::VRC_ENCODING_PLAIN => Some(Encoding::Plain),
            sys::VRC_ENCODING_PACKED => Some(Encoding::Packed),
            _ => None,
        }
    }
}

/// Options of [`Cache::build`] and of [`render_direct`]'s sampling
/// (`vrc_build_options`). Every field has the library's default.
///
/// ```
/// let opts = vrc::BuildOptions::default().step(0.5).storage(vrc::Storage::DensityOnly);
/// assert_eq!(opts.step, 0.5);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BuildOptions {
    /// Shading store.
    pub storage: Storage,
    /// Run encoding.
    pub encoding: Encoding,
    /// Shade samples on first composite instead of at build.
    pub lazy_shading: bool,
    /// Distance between samples in units of the smallest spacing (>= 1/64).
    /// Default 1.
    pub step: f64,
    /// Densities at or below this (in [0, 1], after quantization) are air.
    /// Default 0.
    pub air_threshold: f64,
    /// Density bits: 8, 12 or 16 (2^bits levels). 0 (the default) = by
    /// the volume's voxel type: 8 for u8; 12 for wider integers whose
    /// window spans at most 4095 values, else 16; 16 for f32.
    pub density_bits: u32,
    /// Reflection-cube texels per edge; 0 = 32.
    pub cube_resolution: u32,
    /// Worker threads; 0 (default) = [`crate::default_threads`].
    pub threads: u32,
    /// Most bytes the cache may take (else `Limit`); 0 = 8 GiB.
    pub max_bytes: u64,
    /// Light and material fixed at build (Preshade); `None` = defaults.
    pub shading: Option<Shading>,
    /// Store each sample's gradient magnitude (1 byte more a sample), for
    /// gradient opacity and 2D TFs (vrc/gradient.h). Default false.
    pub gradient_magnitude: bool,
    /// Jittered sampling with this seed (`VRC_BUILD_JITTER`): each ray's
    /// first sample moves by [`jitter_fraction`] of a step. `None` = off.
    pub jitter: Option<u32>,
}

impl Default for BuildOptions {
    fn default() -> Self {
        BuildOptions {
            storage: Storage::Preshade,
            encoding: Encoding::Plain,
            lazy_shading: false,
            step: 1.0,
            air_threshold: 0.0,
            density_bits: 0,
            cube_resolution: 0,
            threads: 0,
            max_bytes: 0,
            shading: None,
            gradient_magnitude: false,
            jitter: None,
        }
    }
}

impl BuildOptions {
    /// Sets the storage.
    pub fn storage(mut self, storage: Storage) -> Self {
        self.storage = storage;
        self
    }
    /// Sets the encoding.
    pub fn encoding(mut self, encoding: Encoding) -> Self {
        self.encoding = encoding;
        self
    }
    /// Turns lazy shading on or off.
    pub fn lazy_shading(mut self, on: bool) -> Self {
        self.lazy_shading = on;
        self
    }
    /// Sets the step.
    pub fn step(mut self, step: f64) -> Self {
        self.step = step;
        self
    }
    /// Sets the density bits (8, 12 or 16; 0 = by voxel type).
    pub fn density_bits(mut self, bits: u32) -> Self {
        self.density_bits = bits;
        self
    }
    /// Sets the air threshold.
    pub fn air_threshold(mut self, t: f64) -> Self {
        self.air_threshold = t;
        self
    }
    /// Sets the worker threads (0 = [`crate::default_threads`]).
    pub fn threads(mut self, n: u32) -> Self {
        self.threads = n;
        self
    }
    /// Sets the memory limit.
    pub fn max_bytes(mut self, n: u64) -> Self {
        self.max_bytes = n;
        self
    }
    /// Sets the light and material.
    pub fn shading(mut self, s: Shading) -> Self {
        self.shading = Some(s);
        self
    }
    /// Turns stored gradient magnitudes on or off.
    pub fn gradient_magnitude(mut self, on: bool) -> Self {
        self.gradient_magnitude = on;
        self
    }
    /// Turns jittered sampling on with this seed.
    pub fn jitter(mut self, seed: u32) -> Self {
        self.jitter = Some(seed);
        self
    }

    /// The C struct; `shading` must outlive its use.
    pub(crate) fn c_options(&self, shading: &Option<sys::vrc_shading>) -> Result<sys::vrc_build_options> {
        let mut o = MaybeUninit::<sys::vrc_build_options>::uninit();
        // SAFETY: init fills the whole struct.
        check(unsafe { sys::vrc_build_options_init(o.as_mut_ptr(), sys::VRC_BUILD_OPTIONS_VERSION) })?;
        let mut o = unsafe { o.assume_init() };
        // 0 means "default" in C; here a step of 0 is an error.
        if self.step.is_nan() || self.step <= 0.0 {
            return Err(Error::invalid(format!("step {}: must be positive (at least 1/64)", self.step)));
        }
        o.flags = if self.lazy_shading { sys::VRC_BUILD_LAZY_SHADING } else { 0 };
        if self.gradient_magnitude {
            o.flags |= sys::VRC_BUILD_GRADIENT_MAGNITUDE;
        }
        o.storage = self.storage.raw();
        o.encoding = self.encoding.raw();
        o.step = self.step;
        o.air_threshold = self.air_threshold;
        o.density_bits = self.density_bits;
        o.cube_resolution = self.cube_resolution;
        o.threads = to_i32(self.threads as usize, "threads")?;
        o.max_bytes = self.max_bytes;
        o.shading = shading.as_ref().map_or(ptr::null(), |s| s as *const _);
        if let Some(seed) = self.jitter {
            o.flags |= sys::VRC_BUILD_JITTER;
            o.jitter_seed = seed;
        }
        Ok(o)
    }
}

/// The fraction of a step, in [0, 1), by which a jittered build with
/// `seed` moves the first sample of pixel (x, y) (`vrc_jitter_fraction`).
pub fn jitter_fraction(seed: u32, x: i32, y: i32) -> f64 {
    // SAFETY: a pure function of its arguments.
    unsafe { sys::vrc_jitter_fraction(seed, x, y) }
}

/// A rectangle of pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[allow(missing_docs)]
pub struct Rect {
    pub x: u32,
    pub y: u32,
    pub width: u32,
    pub height: u32,
}

/// A second transfer function and how it combines with the first
/// (`vrc_mix`).
#[derive(Clone, Copy, Debug)]
pub enum Mix<'t> {
    /// Two images blended: (1 - weight) * A + weight * B.
    Post {
        /// The second TF.
        tf: &'t TransferFunction,
        /// Weight of the second TF's image, in (0, 1]; 0 is taken by the
        /// library as its default, 0.5.
        weight: f32,
    },
    /// Per sample: opacity-weighted colour, summed opacity (clamped).
    IntermixSum(&'t TransferFunction),
    /// Per sample: the classification with the larger opacity.
    IntermixMax(&'t TransferFunction),
}

/// Options of [`Cache::composite`] and [`render_direct`]
/// (`vrc_composite_options`). Every field has the library's default.
#[derive(Clone, Copy, Debug)]
pub struct CompositeOptions<'t> {
    /// Stop a ray once its opacity reaches this, in (0, 1]. Default 0.99.
    pub termination: f64,
    /// Premultiplied RGBA behind each ray. Default transparent.
    pub background: [f32; 4],
    /// Worker threads; 0 (default) = [`crate::default_threads`], or with
    /// a pool the pool's count.
    pub threads: u32,
    /// Run on a [`ThreadPool`]'s threads, kept between calls, instead of
    /// threads started and joined by each call; `None` (default) = the
    /// latter.
    pub pool: Option<&'t ThreadPool>,
    /// Only this rectangle of the image is written; `None` = all.
    pub rect: Option<Rect>,
    /// A second transfer function; `None` = one TF.
    pub mix: Option<Mix<'t>>,
    /// ReflectionCube storage: the light and material; `None` = the build's.
    pub shading: Option<Shading>,
    /// Pre-integrated classification (`VRC_COMPOSITE_PRE_INTEGRATED`): each
    /// pair of samples classified by the TF integrated between them. One
    /// TF only (no mix).
    pub pre_integrated: bool,
}

impl Default for CompositeOptions<'_> {
    fn default() -> Self {
        CompositeOptions {
            termination: 0.99,
            background: [0.0; 4],
            threads: 0,
            pool: None,
            rect: None,
            mix: None,
            shading: None,
            pre_integrated: false,
        }
    }
}

impl<'t> CompositeOptions<'t> {
    /// Sets the termination opacity (above 1: none, as for a brick's
    /// partial image).
    pub fn termination(mut self, t: f64) -> Self {
        self.termination = t;
        self
    }
    /// Sets the premultiplied background.
    pub fn background(mut self, rgba: [f32; 4]) -> Self {
        self.background = rgba;
        self
    }
    /// Sets the worker threads (0 = [`crate::default_threads`]).
    pub fn threads(mut self, n: u32) -> Self {
        self.threads = n;
        self
    }
    /// Runs on a pool's threads.
    pub fn pool(mut self, pool: &'t ThreadPool) -> Self {
        self.pool = Some(pool);
        self
    }
    /// Restricts the composite to a rectangle.
    pub fn rect(mut self, r: Rect) -> Self {
        self.rect = Some(r);
        self
    }
    /// Adds a second TF.
    pub fn mix(mut self, m: Mix<'t>) -> Self {
        self.mix = Some(m);
        self
    }
    /// Sets the composite-time shading (ReflectionCube only).
    pub fn shading(mut self, s: Shading) -> Self {
        self.shading = Some(s);
        self
    }
    /// Turns pre-integrated classification on or off.
    pub fn pre_integrated(mut self, on: bool) -> Self {
        self.pre_integrated = on;
        self
    }

    pub(crate) fn c_options(&self, shading: &Option<sys::vrc_shading>) -> Result<sys::vrc_composite_options> {
        let mut o = MaybeUninit::<sys::vrc_composite_options>::uninit();
        // SAFETY: init fills the whole struct.
        check(unsafe { sys::vrc_composite_options_init(o.as_mut_ptr(), sys::VRC_COMPOSITE_OPTIONS_VERSION) })?;
        let mut o = unsafe { o.assume_init() };
        // 0 means "default" in C; here it is out of range.
        if self.termination.is_nan() || self.termination <= 0.0 {
            return Err(Error::invalid(format!("termination {}: must be in (0, 1]", self.termination)));
        }
        o.termination = self.termination;
        o.background = self.background;
        o.flags = if self.pre_integrated { sys::VRC_COMPOSITE_PRE_INTEGRATED } else { 0 };
        o.threads = to_i32(self.threads as usize, "threads")?;
        o.pool = self.pool.map_or(ptr::null_mut(), |p| p.as_ptr());
        if let Some(r) = self.rect {
            if r.width == 0 || r.height == 0 {
                return Err(Error::invalid(format!("rect {:?}: width and height must be at least 1", r)));
            }
            o.rect = [
                to_i32(r.x as usize, "rect.x")?,
                to_i32(r.y as usize, "rect.y")?,
                to_i32(r.width as usize, "rect.width")?,
                to_i32(r.height as usize, "rect.height")?,
            ];
        }
        match self.mix {
            None => o.mix = sys::VRC_MIX_NONE,
            Some(Mix::Post { tf, weight }) => {
                o.mix = sys::VRC_MIX_POST;
                o.tf2 = tf.as_ptr();
                o.mix_weight = weight;
            }
            Some(Mix::IntermixSum(tf)) => {
                o.mix = sys::VRC_MIX_INTERMIX_SUM;
                o.tf2 = tf.as_ptr();
            }
            Some(Mix::IntermixMax(tf)) => {
                o.mix = sys::VRC_MIX_INTERMIX_MAX;
                o.tf2 = tf.as_ptr();
            }
        }
        o.shading = shading.as_ref().map_or(ptr::null(), |s| s as *const _);
        Ok(o)
    }
}

/// Figures about a cache (`vrc_cache_stats`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CacheStats {
    /// The storage used.
    pub storage: Storage,
    /// The encoding used.
    pub encoding: Encoding,
    /// Built with lazy shading.
    pub lazy_shading: bool,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Density bits: 8, 12 or 16.
    pub density_bits: u32,
    /// Reflection-cube texels per edge (0 unless ReflectionCube).
    pub cube_resolution: u32,
    /// width * height.
    pub rays: u64,
    /// Stored (non-air) samples.
    pub samples: u64,
    /// Runs of consecutive stored samples.
    pub runs: u64,
    /// All memory the cache holds.
    pub bytes: u64,
    /// bytes / samples (0 when empty).
    pub bytes_per_sample: f64,
    /// The step, in units of the smallest spacing.
    pub step: f64,
    /// Wall time of the build in milliseconds.
    pub build_ms: f64,
    /// The voxel values of densities 0 and 1 (the built volume's window;
    /// `[0, 0]`, unknown, for a cache from a format 1 file: a TF in voxel
    /// values is refused on it with `Mismatch`).
    pub window: [f64; 2],
}

/// The stored samples of one ray ([`Cache::read_ray`]).
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct RaySamples {
    /// Index of each sample along the ray (distance t0 + index * step).
    pub index: Vec<u32>,
    /// Quantized density of each sample: its level, 0 .. 2^density_bits - 1.
    pub density: Vec<u16>,
    /// The shading records, `record_bytes` per sample.
    pub record: Vec<u8>,
    /// Bytes of one record.
    pub record_bytes: usize,
}

/// Options of [`Cache::load`] and [`Cache::load_memory`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct CacheLoadOptions {
    /// Read the file instead of mapping it (see [`Cache::load`]).
    pub no_mmap: bool,
    /// Skip verifying the checksums.
    pub skip_checksums: bool,
    /// Most bytes the loaded cache may take; 0 = 8 GiB.
    pub max_bytes: u64,
}

impl CacheLoadOptions {
    fn to_raw(self) -> Result<sys::vrc_cache_load_options> {
        let mut o = MaybeUninit::<sys::vrc_cache_load_options>::uninit();
        // SAFETY: init fills the whole struct.
        check(unsafe { sys::vrc_cache_load_options_init(o.as_mut_ptr(), sys::VRC_CACHE_LOAD_OPTIONS_VERSION) })?;
        let mut o = unsafe { o.assume_init() };
        o.flags = (if self.no_mmap { sys::VRC_CACHE_LOAD_NO_MMAP } else { 0 })
            | (if self.skip_checksums { sys::VRC_CACHE_LOAD_SKIP_CHECKSUMS } else { 0 });
        o.max_bytes = self.max_bytes;
        Ok(o)
    }
}

/// The samples of every ray of one view (`vrc_cache`): quantized densities
/// and shading terms, uncoloured, air left out. Build once per view, then
/// [`composite`](Cache::composite) on every transfer-function change.
///
/// `'a` is the lifetime of the voxels of the volume it was built from: a
/// lazily shaded cache reads them after the build.
///
/// Immutable once built: `Send` and `Sync`; many threads may composite one
/// cache at once.
pub struct Cache<'a> {
    raw: NonNull<sys::vrc_cache>,
    _voxels: PhantomData<&'a [u8]>,
}

// SAFETY: vrc/cache.h: "immutable once built; may be read (composited) from
// many threads at once".
unsafe impl Send for Cache<'_> {}
unsafe impl Sync for Cache<'_> {}

impl Drop for Cache<'_> {
    fn drop(&mut self) {
        // SAFETY: we own the handle; no composite can be running (&mut self).
        unsafe { sys::vrc_cache_free(self.raw.as_ptr()) }
    }
}

impl fmt::Debug for Cache<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Cache").field("width", &self.width()).field("height", &self.height()).finish()
    }
}

struct Progress<'f> {
    callback: &'f mut dyn FnMut(f64) -> bool,
    panic: Option<Box<dyn Any + Send + 'static>>,
}

unsafe extern "C" fn progress_trampoline(fraction: f64, payload: *mut c_void) -> c_int {
    // SAFETY: payload is the &mut Progress of the running call, used only on
    // the calling thread and never concurrently (vrc/cache.h).
    let state = &mut *(payload as *mut Progress<'_>);
    if state.panic.is_some() {
        return 1;
    }
    let callback = &mut state.callback;
    match catch_unwind(AssertUnwindSafe(|| callback(fraction))) {
        Ok(true) => 0,
        Ok(false) => 1,
        Err(p) => {
            state.panic = Some(p);
            1
        }
    }
}

fn panic_message(p: &(dyn Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "(non-string payload)".to_string()
    }
}

impl<'a> Cache<'a> {
    pub(crate) fn from_out(out: *mut sys::vrc_cache) -> Result<Cache<'a>> {
        NonNull::new(out)
            .map(|raw| Cache { raw, _voxels: PhantomData })
            .ok_or_else(|| Error::new(ErrorCode::Internal, "vrc returned success but no cache"))
    }

    /// Casts every ray of `camera` through `volume` once and keeps each
    /// ray's non-air samples.
    ///
    /// Errors: `InvalidArgument` (options out of range), `Unsupported`,
    /// `Limit` (max_bytes), `OutOfMemory`.
    pub fn build(volume: &Volume<'a>, camera: &Camera, opts: &BuildOptions) -> Result<Cache<'a>> {
        let shading = opts.shading.map(Shading::to_raw);
        let o = opts.c_options(&shading)?;
        let mut out = ptr::null_mut();
        // SAFETY: handles and options outlive the call.
        check(unsafe { sys::vrc_cache_build(&mut out, volume.as_ptr(), camera.as_ptr(), &o) })?;
        Cache::from_out(out)
    }

    /// [`Cache::build`] reporting progress: `progress(fraction)` is called
    /// on this thread with a fraction in [0, 1]; return `false` to cancel
    /// (the build then fails with [`ErrorCode::Cancelled`]). A panic in the
    /// callback cancels the build too and comes back as a `Cancelled` error
    /// whose message holds the panic's.
    pub fn build_with_progress<F>(
        volume: &Volume<'a>,
        camera: &Camera,
        opts: &BuildOptions,
        mut progress: F,
    ) -> Result<Cache<'a>>
    where
        F: FnMut(f64) -> bool,
    {
        let shading = opts.shading.map(Shading::to_raw);
        let mut o = opts.c_options(&shading)?;
        let mut state = Progress { callback: &mut progress, panic: None };
        o.progress = Some(progress_trampoline);
        o.progress_payload = &mut state as *mut Progress<'_> as *mut c_void;
        let mut out = ptr::null_mut();
        // SAFETY: state outlives the call; the callback runs on this thread.
        let rc = unsafe { sys::vrc_cache_build(&mut out, volume.as_ptr(), camera.as_ptr(), &o) };
        let result = check(rc).and_then(|_| Cache::from_out(out));
        match state.panic {
            Some(p) => {
                drop(result);
                Err(Error::new(ErrorCode::Cancelled, format!("the progress callback panicked: {}", panic_message(&*p))))
            }
            None => result,
        }
    }

    /// The raw handle, for calls into vrc-sys; stays owned by `self`.
    pub fn as_ptr(&self) -> *const sys::vrc_cache {
        self.raw.as_ptr()
    }

    /// Image width of the view.
    pub fn width(&self) -> u32 {
        // SAFETY: valid handle.
        unsafe { sys::vrc_cache_width(self.raw.as_ptr()) as u32 }
    }

    /// Image height of the view.
    pub fn height(&self) -> u32 {
        // SAFETY: valid handle.
        unsafe { sys::vrc_cache_height(self.raw.as_ptr()) as u32 }
    }

    /// Figures about the cache.
    pub fn stats(&self) -> Result<CacheStats> {
        let s = MaybeUninit::<sys::vrc_cache_stats>::zeroed();
        // SAFETY: all-zero is a valid vrc_cache_stats; the caller sets version.
        let mut s = unsafe { s.assume_init() };
        s.version = sys::VRC_CACHE_STATS_VERSION;
        check(unsafe { sys::vrc_cache_get_stats(&mut s, self.raw.as_ptr()) })?;
        Ok(CacheStats {
            storage: Storage::from_raw(s.storage).unwrap_or_default(),
            encoding: Encoding::from_raw(s.encoding).unwrap_or_default(),
            lazy_shading: s.flags & sys::VRC_BUILD_LAZY_SHADING != 0,
            width: s.width as u32,
            height: s.height as u32,
            density_bits: s.density_bits,
            cube_resolution: s.cube_resolution,
            rays: s.rays,
            samples: s.samples,
            runs: s.runs,
            bytes: s.bytes,
            bytes_per_sample: s.bytes_per_sample,
            step: s.step,
            build_ms: s.build_ms,
            window: s.window,
        })
    }

    /// Colours every stored sample through `tf`, applies its shading and
    /// composites front to back into `image` (which must have the cache's
    /// size). Bit-identical whatever the thread count or tiling.
    ///
    /// Errors: `InvalidArgument` (bad rect or options), `Mismatch` (image
    /// size differs from the cache's), `OutOfMemory`.
    pub fn composite(&self, image: &mut Image, tf: &TransferFunction, opts: &CompositeOptions<'_>) -> Result<()> {
        let shading = opts.shading.map(Shading::to_raw);
        let o = opts.c_options(&shading)?;
        // SAFETY: handles and options outlive the call; &mut Image makes the
        // image exclusively ours.
        check(unsafe { sys::vrc_composite(image.as_mut_ptr(), self.raw.as_ptr(), tf.as_ptr(), &o) })
    }

    /// [`Cache::composite`] into a new image of the cache's size.
    pub fn composite_new(&self, tf: &TransferFunction, opts: &CompositeOptions<'_>) -> Result<Image> {
        let mut image = Image::new(self.width(), self.height())?;
        self.composite(&mut image, tf, opts)?;
        Ok(image)
    }

    /// The stored samples a composite with these arguments reads (each
    /// ray's prefix up to early termination).
    pub fn count_samples(&self, tf: &TransferFunction, opts: &CompositeOptions<'_>) -> Result<u64> {
        let shading = opts.shading.map(Shading::to_raw);
        let o = opts.c_options(&shading)?;
        let mut n = 0u64;
        // SAFETY: handles and options outlive the call.
        check(unsafe { sys::vrc_composite_count_samples(&mut n, self.raw.as_ptr(), tf.as_ptr(), &o) })?;
        Ok(n)
    }

    /// The bytes a composite with these arguments reads from the cache:
    /// offsets, segment ranges, densities of the samples it visits and
    /// records of those it composites.
    pub fn count_bytes(&self, tf: &TransferFunction, opts: &CompositeOptions<'_>) -> Result<u64> {
        let shading = opts.shading.map(Shading::to_raw);
        let o = opts.c_options(&shading)?;
        let mut n = 0u64;
        // SAFETY: handles and options outlive the call.
        check(unsafe { sys::vrc_composite_count_bytes(&mut n, self.raw.as_ptr(), tf.as_ptr(), &o) })?;
        Ok(n)
    }

    /// Bytes of one sample's shading record: 2 for Preshade (diffuse and
    /// specular bytes), 2 for ReflectionCube (a little-endian texel index),
    /// 0 for DensityOnly.
    pub fn record_bytes(&self) -> usize {
        // SAFETY: valid handle.
        unsafe { sys::vrc_cache_record_bytes(self.raw.as_ptr()) as usize }
    }

    /// The seed of a jittered build (`vrc_cache_jitter_seed`), `None`
    /// without jitter.
    pub fn jitter_seed(&self) -> Result<Option<u32>> {
        let s = MaybeUninit::<sys::vrc_cache_stats>::zeroed();
        // SAFETY: all-zero is a valid vrc_cache_stats; the caller sets version.
        let mut s = unsafe { s.assume_init() };
        s.version = sys::VRC_CACHE_STATS_VERSION;
        check(unsafe { sys::vrc_cache_get_stats(&mut s, self.raw.as_ptr()) })?;
        let jittered = s.flags & sys::VRC_BUILD_JITTER != 0;
        // SAFETY: valid handle.
        Ok(if jittered { Some(unsafe { sys::vrc_cache_jitter_seed(self.raw.as_ptr()) }) } else { None })
    }

    /// The stored samples of the ray of pixel (x, y), front to back,
    /// decoded whatever the encoding and density depth
    /// (`vrc_cache_read_ray16`). Errors: `InvalidArgument` (pixel outside
    /// the image).
    pub fn read_ray(&self, x: u32, y: u32) -> Result<RaySamples> {
        let (xi, yi) = (to_i32(x as usize, "x")?, to_i32(y as usize, "y")?);
        let mut count = 0usize;
        // SAFETY: NULL outputs with capacity 0 only ask for the count.
        let rc = unsafe {
            sys::vrc_cache_read_ray16(
                self.raw.as_ptr(),
                xi,
                yi,
                ptr::null_mut(),
                ptr::null_mut(),
                ptr::null_mut(),
                0,
                &mut count,
            )
        };
        if rc != sys::VRC_EBUFS {
            check(rc)?;
        }
        let rb = self.record_bytes();
        let mut out = RaySamples {
            index: vec![0; count],
            density: vec![0; count],
            record: vec![0; count * rb],
            record_bytes: rb,
        };
        let rec = if rb == 0 { ptr::null_mut() } else { out.record.as_mut_ptr() };
        // SAFETY: each buffer holds `count` samples.
        check(unsafe {
            sys::vrc_cache_read_ray16(
                self.raw.as_ptr(),
                xi,
                yi,
                out.index.as_mut_ptr(),
                out.density.as_mut_ptr(),
                rec,
                count,
                &mut count,
            )
        })?;
        Ok(out)
    }

    /// Bytes a composite reads per visited sample and per ray.
    pub fn stream_bytes(&self) -> (f64, f64) {
        let (mut s, mut r) = (0.0, 0.0);
        // SAFETY: two doubles out.
        unsafe { sys::vrc_cache_stream_bytes(self.raw.as_ptr(), &mut s, &mut r) };
        (s, r)
    }

    /// Saves the cache to a file (written whole or not at all).
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path_to_cstring(path.as_ref())?;
        let mut o = MaybeUninit::<sys::vrc_cache_save_options>::uninit();
        // SAFETY: init fills the whole struct.
        check(unsafe { sys::vrc_cache_save_options_init(o.as_mut_ptr(), sys::VRC_CACHE_SAVE_OPTIONS_VERSION) })?;
        let o = unsafe { o.assume_init() };
        // SAFETY: path and options outlive the call.
        check(unsafe { sys::vrc_cache_save(self.raw.as_ptr(), path.as_ptr(), &o) })
    }

    /// Writes a deep OpenEXR image of the classified samples.
    pub fn export_deep_exr(
        &self,
        tf: &TransferFunction,
        path: impl AsRef<Path>,
        opts: &CompositeOptions<'_>,
    ) -> Result<()> {
        let path = path_to_cstring(path.as_ref())?;
        let shading = opts.shading.map(Shading::to_raw);
        let o = opts.c_options(&shading)?;
        // SAFETY: handles, path and options outlive the call.
        check(unsafe { sys::vrc_export_deep_exr(self.raw.as_ptr(), tf.as_ptr(), path.as_ptr(), &o) })
    }
}

impl Cache<'static> {
    /// Loads a cache saved by [`Cache::save`]; every size and offset is
    /// checked. Errors: `Io`, `Format`, `Version`, `Limit`.
    ///
    /// By default the file is memory-mapped and the cache reads it in
    /// place: it must then not be changed or truncated while the cache
    /// lives (the checks do not see a later change; a truncation faults).
    /// For a file another process may write, set
    /// [`CacheLoadOptions::no_mmap`].
    pub fn load(path: impl AsRef<Path>, opts: &CacheLoadOptions) -> Result<Cache<'static>> {
        let path = path_to_cstring(path.as_ref())?;
        let o = opts.to_raw()?;
        let mut out = ptr::null_mut();
        // SAFETY: path and options outlive the call.
        check(unsafe { sys::vrc_cache_load(&mut out, path.as_ptr(), &o) })?;
        Cache::from_out(out)
    }

    /// Loads a cache file held in memory (copied).
    pub fn load_memory(data: &[u8], opts: &CacheLoadOptions) -> Result<Cache<'static>> {
        let o = opts.to_raw()?;
        let mut out = ptr::null_mut();
        // SAFETY: data and options outlive the call.
        check(unsafe { sys::vrc_cache_load_memory(&mut out, data.as_ptr().cast(), data.len(), &o) })?;
        Cache::from_out(out)
    }
}

/// The baseline raycaster: the same rays, samples, quantization and
/// shading as [`Cache::build`] with `build`, composited as
/// [`Cache::composite`] with `opts`, with no cache.
/// `composite(build(volume))` equals this image bit for bit.
pub fn render_direct(
    image: &mut Image,
    volume: &Volume<'_>,
    camera: &Camera,
    tf: &TransferFunction,
    build: &BuildOptions,
    opts: &CompositeOptions<'_>,
) -> Result<()> {
    let bshading = build.shading.map(Shading::to_raw);
    let b = build.c_options(&bshading)?;
    let cshading = opts.shading.map(Shading::to_raw);
    let o = opts.c_options(&cshading)?;
    // SAFETY: handles and options outlive the call.
    check(unsafe { sys::vrc_render_direct(image.as_mut_ptr(), volume.as_ptr(), camera.as_ptr(), tf.as_ptr(), &b, &o) })
}
