//! Float RGBA images and their writers.

use std::fmt;
use std::mem::MaybeUninit;
use std::path::Path;
use std::ptr::{self, NonNull};
use std::sync::atomic::{AtomicU64, Ordering};

use vrc_sys as sys;

use crate::error::{check, Error, ErrorCode, Result};
use crate::{path_to_cstring, to_i32};

/// An image of float RGBA pixels, premultiplied by alpha, row 0 at the top,
/// no row padding (`vrc_image`).
///
/// `Send` but not `Sync`: the C library lets one thread at a time use an
/// image, so sharing `&Image` across threads is not allowed:
///
/// ```compile_fail
/// fn needs_sync<T: Sync>() {}
/// needs_sync::<vrc::Image>();
/// ```
pub struct Image {
    raw: NonNull<sys::vrc_image>,
    // New on every access that may write the pixels; a composite state
    // keys on it, since C cannot see writes between its updates.
    stamp: u64,
}

fn next_stamp() -> u64 {
    static NEXT: AtomicU64 = AtomicU64::new(1);
    NEXT.fetch_add(1, Ordering::Relaxed)
}

// SAFETY: vrc/image.h: "one thread per handle"; the handle may move between
// threads. Not Sync: no concurrent access through &Image.
unsafe impl Send for Image {}

impl Drop for Image {
    fn drop(&mut self) {
        // SAFETY: we own the handle.
        unsafe { sys::vrc_image_free(self.raw.as_ptr()) }
    }
}

impl fmt::Debug for Image {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Image").field("width", &self.width()).field("height", &self.height()).finish()
    }
}

impl Clone for Image {
    fn clone(&self) -> Image {
        let mut copy = Image::new(self.width(), self.height()).expect("allocating an image of an existing size");
        copy.data_mut().copy_from_slice(self.data());
        copy
    }
}

/// Pixel type of EXR files (`vrc_exr_pixel_type`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum ExrPixelType {
    /// 16-bit float (the default).
    #[default]
    Half,
    /// 32-bit float.
    Float,
}

/// Compression of EXR files (`vrc_exr_compression`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[allow(missing_docs)]
pub enum ExrCompression {
    None,
    Rle,
    Zips,
    /// zlib, 16 scanlines per block (the default).
    #[default]
    Zip,
    Piz,
}

/// Options of the EXR writers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct ExrOptions {
    /// Pixel type.
    pub pixel_type: ExrPixelType,
    /// Compression.
    pub compression: ExrCompression,
}

impl ExrOptions {
    pub(crate) fn to_raw(self) -> Result<sys::vrc_exr_options> {
        let mut o = MaybeUninit::<sys::vrc_exr_options>::uninit();
        // SAFETY: init fills the whole struct.
        check(unsafe { sys::vrc_exr_options_init(o.as_mut_ptr(), sys::VRC_EXR_OPTIONS_VERSION) })?;
        let mut o = unsafe { o.assume_init() };
        o.pixel_type = match self.pixel_type {
            ExrPixelType::Half => sys::VRC_EXR_PIXEL_HALF,
            ExrPixelType::Float => sys::VRC_EXR_PIXEL_FLOAT,
        };
        o.compression = match self.compression {
            ExrCompression::None => sys::VRC_EXR_COMPRESSION_NONE,
            ExrCompression::Rle => sys::VRC_EXR_COMPRESSION_RLE,
            ExrCompression::Zips => sys::VRC_EXR_COMPRESSION_ZIPS,
            ExrCompression::Zip => sys::VRC_EXR_COMPRESSION_ZIP,
            ExrCompression::Piz => sys::VRC_EXR_COMPRESSION_PIZ,
        };
        Ok(o)
    }
}

/// Speed/size trade-off of [`Image::encode_png`] (`vrc_png_preset`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum PngPreset {
    /// zlib level 6, adaptive filters.
    #[default]
    Default,
    /// zlib level 1, filter none: interactive frames.
    Fast,
    /// zlib level 9, adaptive filters.
    Small,
}

impl Image {
    /// A new image cleared to transparent black. Errors: `InvalidArgument`
    /// (a side of 0), `Limit` (a side above 16384), `OutOfMemory`.
    pub fn new(width: u32, height: u32) -> Result<Image> {
        let mut out = ptr::null_mut();
        // SAFETY: plain values in, a new handle out.
        check(unsafe {
            sys::vrc_image_create(&mut out, to_i32(width as usize, "width")?, to_i32(height as usize, "height")?)
        })?;
        NonNull::new(out)
            .map(|raw| Image { raw, stamp: next_stamp() })
            .ok_or_else(|| Error::new(ErrorCode::Internal, "vrc returned success but no image"))
    }

    /// The raw handle, for calls into vrc-sys; stays owned by `self`.
    pub fn as_ptr(&self) -> *const sys::vrc_image {
        self.raw.as_ptr()
    }

    /// The raw handle for writing.
    pub fn as_mut_ptr(&mut self) -> *mut sys::vrc_image {
        self.stamp = next_stamp();
        self.raw.as_ptr()
    }

    /// Changes whenever the pixels may have been written.
    pub(crate) fn stamp(&self) -> u64 {
        self.stamp
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        // SAFETY: valid handle.
        unsafe { sys::vrc_image_width(self.raw.as_ptr()) as u32 }
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        // SAFETY: valid handle.
        unsafe { sys::vrc_image_height(self.raw.as_ptr()) as u32 }
    }

    fn len(&self) -> usize {
        self.width() as usize * self.height() as usize * 4
    }

    /// The pixels: `width * height * 4` floats, premultiplied RGBA.
    pub fn data(&self) -> &[f32] {
        // SAFETY: the image owns len() floats for its lifetime; &self
        // excludes writers.
        unsafe { std::slice::from_raw_parts(sys::vrc_image_data_const(self.raw.as_ptr()), self.len()) }
    }

    /// The pixels, writable.
    pub fn data_mut(&mut self) -> &mut [f32] {
        let len = self.len();
        // SAFETY: as data(), and &mut self makes the access unique.
        unsafe { std::slice::from_raw_parts_mut(sys::vrc_image_data(self.as_mut_ptr()), len) }
    }

    /// A copy of the pixels.
    pub fn to_vec(&self) -> Vec<f32> {
        self.data().to_vec()
    }

    /// The premultiplied RGBA of pixel (x, y), row 0 at the top.
    pub fn pixel(&self, x: u32, y: u32) -> [f32; 4] {
        assert!(x < self.width() && y < self.height(), "pixel ({}, {}) outside the image", x, y);
        let i = (y as usize * self.width() as usize + x as usize) * 4;
        let d = self.data();
        [d[i], d[i + 1], d[i + 2], d[i + 3]]
    }

    /// Sets every pixel to the premultiplied colour (`None` = transparent).
    pub fn clear(&mut self, rgba: Option<[f32; 4]>) {
        let p = rgba.as_ref().map_or(ptr::null(), |c| c.as_ptr());
        // SAFETY: valid handle, optional 4 floats in.
        unsafe { sys::vrc_image_clear(self.as_mut_ptr(), p) }
    }

    /// 8-bit RGBA into `buffer` (at least `width * height * 4` bytes). With
    /// a straight-RGB `background` the pixels are composited over it and
    /// come out opaque; without, the colour is un-premultiplied. Errors:
    /// `BufferTooSmall`.
    pub fn to_rgba8_into(&self, buffer: &mut [u8], background: Option<[f32; 3]>) -> Result<()> {
        let bg = background.as_ref().map_or(ptr::null(), |c| c.as_ptr());
        // SAFETY: buffer of the given capacity out.
        check(unsafe { sys::vrc_image_to_rgba8(self.raw.as_ptr(), buffer.as_mut_ptr(), buffer.len(), bg) })
    }

    /// 8-bit RGBA as a new vector; see [`Image::to_rgba8_into`].
    pub fn to_rgba8(&self, background: Option<[f32; 3]>) -> Result<Vec<u8>> {
        let mut v = vec![0u8; self.len()];
        self.to_rgba8_into(&mut v, background)?;
        Ok(v)
    }

    /// Writes an 8-bit RGBA PNG (as [`Image::to_rgba8`]). The file appears
    /// whole or not at all. Errors: `Io`, `Unsupported` (no libpng).
    pub fn write_png(&self, path: impl AsRef<Path>, background: Option<[f32; 3]>) -> Result<()> {
        let path = path_to_cstring(path.as_ref())?;
        let bg = background.as_ref().map_or(ptr::null(), |c| c.as_ptr());
        // SAFETY: path and background outlive the call.
        check(unsafe { sys::vrc_image_write_png(self.raw.as_ptr(), path.as_ptr(), bg) })
    }

    /// The image as 8-bit RGBA PNG bytes in memory (pixels as
    /// [`Image::to_rgba8`]). `zlib_level` 1..=9 overrides the preset's
    /// level, 0 keeps it. Errors: `InvalidArgument`, `Unsupported` (no libpng).
    pub fn encode_png(&self, background: Option<[f32; 3]>, preset: PngPreset, zlib_level: i32) -> Result<Vec<u8>> {
        let mut o = MaybeUninit::<sys::vrc_png_options>::uninit();
        // SAFETY: init fills the whole struct.
        check(unsafe { sys::vrc_png_options_init(o.as_mut_ptr(), sys::VRC_PNG_OPTIONS_VERSION) })?;
        let mut o = unsafe { o.assume_init() };
        o.preset = match preset {
            PngPreset::Default => sys::VRC_PNG_PRESET_DEFAULT,
            PngPreset::Fast => sys::VRC_PNG_PRESET_FAST,
            PngPreset::Small => sys::VRC_PNG_PRESET_SMALL,
        };
        o.zlib_level = zlib_level;
        let bg = background.as_ref().map_or(ptr::null(), |c| c.as_ptr());
        let mut data: *mut u8 = ptr::null_mut();
        let mut size = 0usize;
        // SAFETY: the options and background outlive the call; on success
        // the library hands over `size` bytes at `data`, freed below.
        check(unsafe { sys::vrc_image_encode_png_alloc(self.raw.as_ptr(), bg, &o, &mut data, &mut size) })?;
        let bytes = unsafe { std::slice::from_raw_parts(data, size) }.to_vec();
        unsafe { sys::vrc_free(data.cast()) };
        Ok(bytes)
    }

    /// Writes a flat RGBA OpenEXR file. Errors: `Io`, `Unsupported` (a
    /// build without OpenEXR).
    pub fn write_exr(&self, path: impl AsRef<Path>, opts: &ExrOptions) -> Result<()> {
        let path = path_to_cstring(path.as_ref())?;
        let o = opts.to_raw()?;
        // SAFETY: path and options outlive the call.
        check(unsafe { sys::vrc_image_write_exr(self.raw.as_ptr(), path.as_ptr(), &o) })
    }
}
