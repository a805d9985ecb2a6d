//! Safe Rust API of **vrc**, the volume ray-sample cache.
//!
//! Build a [`Cache`] once per view, then [`composite`](Cache::composite)
//! it through a [`TransferFunction`] on every TF change: no interpolation,
//! no gradients, a streaming pass over bytes. The result equals the direct
//! raycaster ([`render_direct`]) bit for bit.
//!
//! ```no_run
//! use vrc::{BuildOptions, Cache, Camera, CameraOptions, CompositeOptions, TransferFunction, Volume};
//!
//! # fn main() -> vrc::Result<()> {
//! // A 32^3 ball: density falls off from the centre.
//! let n = 32usize;
//! let mut voxels = vec![0u8; n * n * n];
//! for z in 0..n {
//!     for y in 0..n {
//!         for x in 0..n {
//!             let c = (n as f64 - 1.0) / 2.0;
//!             let r = ((x as f64 - c).powi(2) + (y as f64 - c).powi(2) + (z as f64 - c).powi(2)).sqrt();
//!             voxels[x + n * (y + n * z)] = (255.0 * (1.0 - r / c).max(0.0)) as u8;
//!         }
//!     }
//! }
//! let volume = Volume::from_u8(&voxels, [n, n, n], [1.0, 1.0, 1.0])?;
//! let camera = Camera::orbit(&volume, 30.0, 20.0, 1.0, &CameraOptions::default().size(256, 256))?;
//! let cache = Cache::build(&volume, &camera, &BuildOptions::default())?;
//!
//! let tf = TransferFunction::from_points(&[[0.0, 1.0, 0.5, 0.2], [1.0, 1.0, 1.0, 1.0]], &[[0.2, 0.0], [1.0, 0.3]], 0)?;
//! let image = cache.composite_new(&tf, &CompositeOptions::default())?;
//! image.write_png("ball.png", Some([0.0, 0.0, 0.0]))?;
//! # Ok(())
//! # }
//! ```
//!
//! Every fallible call returns [`Result`]; an [`Error`] carries the C
//! status as an [`ErrorCode`] and the library's message.
//!
//! Threading follows the C library: [`Volume`], [`Camera`],
//! [`TransferFunction`] and [`Cache`] are immutable once created, so they
//! are `Send + Sync` (many threads may composite one cache at once);
//! [`Image`] is `Send` but not `Sync`.
#![deny(missing_docs, missing_debug_implementations)]
#![deny(rustdoc::broken_intra_doc_links)]

mod cache;
mod camera;
mod error;
mod gradient;
mod host;
mod image;
mod progressive;
mod tf;
mod thread_pool;
mod volume;

pub use cache::{
    jitter_fraction, render_direct, BuildOptions, Cache, CacheLoadOptions, CacheStats, CompositeOptions, Encoding, Mix, RaySamples,
    Rect, Shading, Storage,
};
pub use camera::{Camera, CameraOptions, Projection, View};
pub use error::{Error, ErrorCode, Result};
pub use gradient::{render_direct_tf2d, Tf2d, Tf2dAxes, Tf2dKind, Tf2dWidget};
pub use host::{BufferFormat, DepthConvention, DepthRange, HostBuffer, Pick};
pub use progressive::CompositeState;
pub use image::{ExrCompression, ExrOptions, ExrPixelType, Image, PngPreset};
pub use tf::{TfDomain, TfFormat, TfLoadOptions, TransferFunction};
pub use thread_pool::ThreadPool;
pub use volume::{
    volume_load_warning, Endian, FileVoxelType, Geometry, Phantom, RawLayout, Space, Volume, VolumeFormat,
    VolumeLoadOptions, VolumeOptions, Voxel, VoxelType,
};

/// The raw declarations, for what this crate does not wrap.
pub use vrc_sys as sys;

use std::ffi::CString;
use std::path::Path;

/// The version of the library loaded at run time: (major, minor, patch).
///
/// ```
/// let (major, minor, patch) = vrc::version();
/// assert_eq!(vrc::version_string(), format!("{}.{}.{}", major, minor, patch));
/// ```
pub fn version() -> (u32, u32, u32) {
    let (mut a, mut b, mut c) = (0, 0, 0);
    // SAFETY: three ints out.
    unsafe { sys::vrc_version(&mut a, &mut b, &mut c) };
    (a as u32, b as u32, c as u32)
}

/// The run-time version as a string, e.g. `"0.1.0"`.
pub fn version_string() -> &'static str {
    // SAFETY: a static NUL-terminated string.
    unsafe { std::ffi::CStr::from_ptr(sys::vrc_version_string()) }.to_str().unwrap_or("")
}

/// The composite's inner loop in this process: `"avx2"` (the SSE2 loop built
/// for AVX2 and BMI2 CPUs), `"sse2"` (on other x86-64 CPUs, or with the
/// environment variable `VRC_NO_AVX2` set), or `"scalar"` when the library
/// lacks SSE2 or `VRC_SCALAR` is set (either variable to anything but `""` or
/// `"0"`). All give the same bits.
pub fn composite_path() -> &'static str {
    // SAFETY: a static NUL-terminated string.
    unsafe { std::ffi::CStr::from_ptr(sys::vrc_composite_path()) }.to_str().unwrap_or("")
}

/// The workers a thread count of 0 stands for: the CPUs this thread may run
/// on (its affinity, on Linux), at most 256.
pub fn default_threads() -> i32 {
    // SAFETY: no arguments, no state.
    unsafe { sys::vrc_default_threads() }
}

pub(crate) fn to_i32(v: usize, what: &str) -> Result<i32> {
    i32::try_from(v)
        .map_err(|_| Error::new(ErrorCode::Limit, format!("{} = {} does not fit the library's int32", what, v)))
}

pub(crate) fn path_to_cstring(path: &Path) -> Result<CString> {
    #[cfg(unix)]
    let bytes = {
        use std::os::unix::ffi::OsStrExt;
        path.as_os_str().as_bytes().to_vec()
    };
    #[cfg(not(unix))]
    let bytes = match path.to_str() {
        Some(s) => s.as_bytes().to_vec(),
        None => return Err(Error::invalid(format!("path {:?} is not valid UTF-8", path))),
    };
    CString::new(bytes).map_err(|_| Error::invalid(format!("path {:?} contains a NUL byte", path)))
}
