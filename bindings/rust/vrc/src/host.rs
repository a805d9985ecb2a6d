//! Embedding in a host renderer (vrc/host.h): cameras from the host's
//! matrices, depth in and out, picking, and compositing into the host's
//! buffers. Matrices are column-major `[f64; 16]`, as glm and OpenGL store
//! them; depth images are `width * height` floats, row 0 at the top.

use std::ptr;

use vrc_sys as sys;

use crate::cache::{BuildOptions, Cache, CompositeOptions, Shading};
use crate::camera::Camera;
use crate::error::{check, Error, Result};
use crate::image::Image;
use crate::tf::TransferFunction;
use crate::volume::Volume;

/// The NDC depth range of a projection matrix.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DepthRange {
    /// OpenGL: NDC z in [-1, 1], depth buffer values (z + 1) / 2.
    NegativeOneToOne,
    /// Vulkan, Direct3D, reversed-Z: NDC z in [0, 1], the buffer holds z.
    ZeroToOne,
}

/// What the values of a depth image are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DepthConvention {
    /// The depth buffer values of a matrix camera's projection.
    Buffer,
    /// World distance along each pixel's ray.
    Distance,
}

impl DepthConvention {
    fn raw(self) -> u32 {
        match self {
            DepthConvention::Buffer => sys::VRC_DEPTH_BUFFER,
            DepthConvention::Distance => sys::VRC_DEPTH_DISTANCE,
        }
    }
}

/// What [`Cache::pick`] found on a pixel's ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pick {
    /// The sample's index along the ray.
    pub sample: u32,
    /// Its quantized density level.
    pub density: u32,
    /// Its world distance from the ray's origin.
    pub distance: f64,
    /// Its world position.
    pub world: [f64; 3],
    /// The voxel value of its level.
    pub voxel_value: f64,
}

/// Pixel formats of a [`HostBuffer`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BufferFormat {
    /// 4 bytes a pixel.
    Rgba8,
    /// 4 floats a pixel.
    Rgba32F,
}

/// How [`Cache::composite_to_rgba8`] and [`Cache::composite_to_f32`] lay
/// out the host's pixels.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct HostBuffer {
    /// Elements (bytes or floats) from one row to the next; 0 = 4 * width.
    pub stride: usize,
    /// Image row 0 goes to the buffer's last row (OpenGL textures).
    pub flip_y: bool,
    /// Colour divided by alpha instead of premultiplied.
    pub straight_alpha: bool,
}

impl Camera {
    /// A camera from the host's view and projection matrices
    /// (`vrc_camera_from_matrices`): any perspective or orthographic
    /// projection, off-axis too.
    pub fn from_matrices(
        view: &[f64; 16],
        projection: &[f64; 16],
        width: u32,
        height: u32,
        range: DepthRange,
    ) -> Result<Camera> {
        let mut o = sys::vrc_camera_matrix_options {
            version: sys::VRC_CAMERA_MATRIX_OPTIONS_VERSION,
            depth_range: 0,
            flags: 0,
            reserved: 0,
        };
        o.depth_range = match range {
            DepthRange::NegativeOneToOne => sys::VRC_DEPTH_RANGE_NEGATIVE_ONE_TO_ONE,
            DepthRange::ZeroToOne => sys::VRC_DEPTH_RANGE_ZERO_TO_ONE,
        };
        let w = crate::to_i32(width as usize, "width")?;
        let h = crate::to_i32(height as usize, "height")?;
        let mut out = ptr::null_mut();
        // SAFETY: the matrices and options outlive the call.
        check(unsafe { sys::vrc_camera_from_matrices(&mut out, view.as_ptr(), projection.as_ptr(), w, h, &o) })?;
        Camera::from_out(out)
    }

    /// Whether the camera came from [`Camera::from_matrices`].
    pub fn has_matrices(&self) -> bool {
        // SAFETY: a live handle.
        unsafe { sys::vrc_camera_has_matrices(self.as_ptr()) != 0 }
    }
}

fn pixels(width: i32, height: i32) -> usize {
    width.max(0) as usize * height.max(0) as usize
}

impl<'a> Cache<'a> {
    /// [`Cache::build`] with the host's depth: each ray keeps only the
    /// samples at or in front of it. `depth` has a float per pixel.
    pub fn build_with_depth(
        volume: &Volume<'a>,
        camera: &Camera,
        opts: &BuildOptions,
        depth: &[f32],
        convention: DepthConvention,
    ) -> Result<Cache<'a>> {
        if depth.len() < pixels(camera.width() as i32, camera.height() as i32) {
            return Err(Error::invalid("depth: fewer floats than the camera has pixels"));
        }
        let shading = opts.shading.map(Shading::to_raw);
        let mut o = opts.c_options(&shading)?;
        o.depth = depth.as_ptr();
        o.depth_convention = convention.raw();
        let mut out = ptr::null_mut();
        // SAFETY: handles, options and the depth outlive the call.
        check(unsafe { sys::vrc_cache_build(&mut out, volume.as_ptr(), camera.as_ptr(), &o) })?;
        Cache::from_out(out)
    }

    /// [`Cache::composite`] that also writes, per pixel, the depth where
    /// the opacity first reaches `threshold` (0 = 0.5), or the no-hit value
    /// (the far plane, or infinity for distances).
    pub fn composite_with_depth(
        &self,
        image: &mut Image,
        tf: &TransferFunction,
        opts: &CompositeOptions<'_>,
        depth_out: &mut [f32],
        convention: DepthConvention,
        threshold: f32,
    ) -> Result<()> {
        if depth_out.len() < pixels(self.width() as i32, self.height() as i32) {
            return Err(Error::invalid("depth_out: fewer floats than the cache has pixels"));
        }
        let shading = opts.shading.map(Shading::to_raw);
        let mut o = opts.c_options(&shading)?;
        o.depth_out = depth_out.as_mut_ptr();
        o.depth_convention = convention.raw();
        o.depth_threshold = threshold;
        // SAFETY: as composite; depth_out is exclusively ours.
        check(unsafe { sys::vrc_composite(image.as_mut_ptr(), self.as_ptr(), tf.as_ptr(), &o) })
    }

    /// The first sample of pixel (x, y)'s ray where the opacity reaches
    /// `threshold` (0 = 0.5), `vrc_cache_pick`; `None` if it never does.
    pub fn pick(&self, tf: &TransferFunction, x: u32, y: u32, threshold: f32) -> Result<Option<Pick>> {
        let opts = CompositeOptions::default();
        let mut o = opts.c_options(&None)?;
        o.depth_threshold = threshold;
        let mut p = sys::vrc_pick {
            version: sys::VRC_PICK_VERSION,
            hit: 0,
            sample: 0,
            density: 0,
            distance: 0.0,
            world: [0.0; 3],
            voxel_value: 0.0,
        };
        let (xi, yi) = (crate::to_i32(x as usize, "x")?, crate::to_i32(y as usize, "y")?);
        // SAFETY: handles, options and the output outlive the call.
        check(unsafe { sys::vrc_cache_pick(self.as_ptr(), tf.as_ptr(), xi, yi, &o, &mut p) })?;
        Ok(if p.hit != 0 {
            Some(Pick {
                sample: p.sample,
                density: p.density,
                distance: p.distance,
                world: p.world,
                voxel_value: p.voxel_value,
            })
        } else {
            None
        })
    }

    fn composite_to(
        &self,
        pixels: *mut u8,
        len_bytes: usize,
        pixel_bytes: usize,
        format: u32,
        layout: &HostBuffer,
        tf: &TransferFunction,
        opts: &CompositeOptions<'_>,
    ) -> Result<()> {
        let (w, h) = (self.width() as usize, self.height() as usize);
        let elem = if format == sys::VRC_BUFFER_RGBA8 { 1 } else { 4 };
        let row = pixel_bytes * w;
        // Checked: a stride whose rows wrap past usize::MAX would pass a
        // wrapping check and send C's writes far outside the buffer.
        let stride = if layout.stride == 0 { Some(row) } else { layout.stride.checked_mul(elem) };
        let need = stride.and_then(|s| s.checked_mul(h.saturating_sub(1))).and_then(|n| n.checked_add(row));
        let stride = match (stride, need) {
            (Some(s), Some(n)) if h == 0 || (s >= row && len_bytes >= n) => s,
            _ => {
                let (have, given) = (len_bytes / elem, layout.stride);
                let msg = format!("host buffer: {} elements at stride {} do not hold {}x{} pixels", have, given, w, h);
                return Err(Error::invalid(msg));
            }
        };
        let b = sys::vrc_host_buffer {
            version: sys::VRC_HOST_BUFFER_VERSION,
            format,
            flags: (if layout.flip_y { sys::VRC_BUFFER_FLIP_Y } else { 0 })
                | (if layout.straight_alpha { sys::VRC_BUFFER_STRAIGHT_ALPHA } else { 0 }),
            width: w as i32,
            height: h as i32,
            reserved: 0,
            stride,
            pixels: pixels.cast(),
        };
        let shading = opts.shading.map(Shading::to_raw);
        let o = opts.c_options(&shading)?;
        // SAFETY: the buffer is exclusively ours and large enough (checked).
        check(unsafe { sys::vrc_composite_to_buffer(&b, self.as_ptr(), tf.as_ptr(), &o) })
    }

    /// Composite straight into the caller's RGBA8 pixels
    /// (`vrc_composite_to_buffer`); `layout.stride` in bytes.
    pub fn composite_to_rgba8(
        &self,
        buffer: &mut [u8],
        layout: &HostBuffer,
        tf: &TransferFunction,
        opts: &CompositeOptions<'_>,
    ) -> Result<()> {
        self.composite_to(buffer.as_mut_ptr(), buffer.len(), 4, sys::VRC_BUFFER_RGBA8, layout, tf, opts)
    }

    /// Composite straight into the caller's float RGBA pixels;
    /// `layout.stride` in floats.
    pub fn composite_to_f32(
        &self,
        buffer: &mut [f32],
        layout: &HostBuffer,
        tf: &TransferFunction,
        opts: &CompositeOptions<'_>,
    ) -> Result<()> {
        self.composite_to(buffer.as_mut_ptr().cast(), buffer.len() * 4, 16, sys::VRC_BUFFER_RGBA32F, layout, tf, opts)
    }
}
