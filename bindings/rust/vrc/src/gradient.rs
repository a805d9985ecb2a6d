//! Gradient magnitude in the cache, gradient opacity and 2D transfer
//! functions (vrc/gradient.h).

use std::fmt;
use std::path::Path;
use std::ptr::{self, NonNull};

use vrc_sys as sys;

use crate::cache::{BuildOptions, Cache, CompositeOptions, Shading};
use crate::error::{check, Error, ErrorCode, Result};
use crate::path_to_cstring;
use crate::{Camera, Image, TfDomain, TransferFunction, Volume};

impl TransferFunction {
    /// A copy whose opacity is multiplied by a function of the gradient
    /// magnitude (`vrc_tf_with_gradient_opacity`, VTK's
    /// SetGradientOpacity): points `[magnitude, opacity]`, magnitude in the
    /// TF's units per world unit. Empty (or all opacity 1) removes it.
    /// Caches need [`BuildOptions::gradient_magnitude`].
    pub fn with_gradient_opacity(&self, points: &[[f32; 2]]) -> Result<TransferFunction> {
        let mut out = ptr::null_mut();
        let p = if points.is_empty() { ptr::null() } else { points.as_ptr().cast() };
        // SAFETY: 2 * len contiguous floats for the call.
        check(unsafe { sys::vrc_tf_with_gradient_opacity(&mut out, self.as_ptr(), p, points.len()) })?;
        TransferFunction::from_out(out)
    }

    /// The gradient opacity points the TF carries (a Slicer .vp's second
    /// function); empty for none.
    pub fn gradient_opacity(&self) -> Vec<[f32; 2]> {
        let mut p: *const f32 = ptr::null();
        // SAFETY: valid handle; the points live as long as the TF.
        let n = unsafe { sys::vrc_tf_gradient_opacity(self.as_ptr(), &mut p) };
        (0..n).map(|i| unsafe { [*p.add(2 * i), *p.add(2 * i + 1)] }).collect()
    }
}

/// The shape of a 2D TF widget.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tf2dKind {
    /// density in [a, b], magnitude in [lo, hi]
    Rectangle,
    /// Kniss's boundary triangle: apex at density a, half-width b at
    /// magnitude hi, cut to [lo, hi]
    Triangle,
}

/// A widget of a 2D TF (`vrc_tf2d_widget`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tf2dWidget {
    /// Rectangle or triangle.
    pub kind: Tf2dKind,
    /// Rectangle: [a, b]; triangle: [apex, half-width at magnitude hi].
    pub density: [f64; 2],
    /// [lo, hi], 0 <= lo < hi.
    pub magnitude: [f64; 2],
    /// Straight colour and opacity per unit length, in [0, 1].
    pub rgba: [f32; 4],
    /// Soft edge: the outer fraction of the half-width that fades, in [0, 1].
    pub falloff: f32,
}

/// The axes of a 2D TF's table (`vrc_tf2d_axes`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tf2dAxes {
    /// Relative (the window, densities 0..1) or voxel values lo..hi.
    pub domain: TfDomain,
    /// 2..4096; 0 = 256.
    pub density_bins: u32,
    /// 2..256; 0 = 64.
    pub magnitude_bins: u32,
    /// The magnitude of the last magnitude bin (domain units per world unit).
    pub magnitude_max: f64,
}

/// A 2D transfer function over (density, gradient magnitude). Immutable:
/// `Send` and `Sync`.
pub struct Tf2d {
    raw: NonNull<sys::vrc_tf2d>,
}

// SAFETY: vrc/gradient.h: immutable; any thread may read it.
unsafe impl Send for Tf2d {}
unsafe impl Sync for Tf2d {}

impl Drop for Tf2d {
    fn drop(&mut self) {
        // SAFETY: we own the handle.
        unsafe { sys::vrc_tf2d_free(self.raw.as_ptr()) }
    }
}

impl fmt::Debug for Tf2d {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Tf2d").field("axes", &self.table().0).finish()
    }
}

impl Tf2d {
    fn from_out(out: *mut sys::vrc_tf2d) -> Result<Tf2d> {
        NonNull::new(out)
            .map(|raw| Tf2d { raw })
            .ok_or_else(|| Error::new(ErrorCode::Internal, "vrc returned success but no 2D TF"))
    }

    /// A table sampled from widgets (`vrc_tf2d_from_widgets`).
    pub fn from_widgets(axes: &Tf2dAxes, widgets: &[Tf2dWidget]) -> Result<Tf2d> {
        let (domain, range) = match axes.domain {
            TfDomain::Relative => (sys::VRC_TF_DOMAIN_RELATIVE, [0.0, 1.0]),
            TfDomain::Voxel(r) => (sys::VRC_TF_DOMAIN_VOXEL, r),
        };
        let a = sys::vrc_tf2d_axes {
            domain,
            density_bins: axes.density_bins,
            magnitude_bins: axes.magnitude_bins,
            reserved: 0,
            density_range: range,
            magnitude_max: axes.magnitude_max,
        };
        let w: Vec<sys::vrc_tf2d_widget> = widgets
            .iter()
            .map(|w| sys::vrc_tf2d_widget {
                kind: match w.kind {
                    Tf2dKind::Rectangle => sys::VRC_TF2D_RECTANGLE,
                    Tf2dKind::Triangle => sys::VRC_TF2D_TRIANGLE,
                },
                reserved: 0,
                density: w.density,
                magnitude: w.magnitude,
                rgba: w.rgba,
                falloff: w.falloff,
                reserved2: 0.0,
            })
            .collect();
        let mut out = ptr::null_mut();
        let wp = if w.is_empty() { ptr::null() } else { w.as_ptr() };
        // SAFETY: axes and widgets outlive the call.
        check(unsafe { sys::vrc_tf2d_from_widgets(&mut out, &a, wp, w.len()) })?;
        Tf2d::from_out(out)
    }

    /// Reads vrc's 2D TF JSON from a file (`vrc_tf2d_load`).
    pub fn load(path: impl AsRef<Path>) -> Result<Tf2d> {
        let path = path_to_cstring(path.as_ref())?;
        let mut out = ptr::null_mut();
        // SAFETY: the path outlives the call.
        check(unsafe { sys::vrc_tf2d_load(&mut out, path.as_ptr()) })?;
        Tf2d::from_out(out)
    }

    /// Parses vrc's 2D TF JSON (`vrc_tf2d_parse`).
    pub fn parse(text: &str) -> Result<Tf2d> {
        let mut out = ptr::null_mut();
        // SAFETY: text is borrowed for the call with its length.
        check(unsafe { sys::vrc_tf2d_parse(&mut out, text.as_ptr().cast(), text.len()) })?;
        Tf2d::from_out(out)
    }

    /// The raw handle.
    pub fn as_ptr(&self) -> *const sys::vrc_tf2d {
        self.raw.as_ptr()
    }

    /// The axes, defaults filled in, and the straight RGBA table, density
    /// bin i and magnitude bin j at `i * magnitude_bins + j`.
    pub fn table(&self) -> (Tf2dAxes, &[[f32; 4]]) {
        let mut a = sys::vrc_tf2d_axes {
            domain: 0,
            density_bins: 0,
            magnitude_bins: 0,
            reserved: 0,
            density_range: [0.0; 2],
            magnitude_max: 0.0,
        };
        // SAFETY: valid handle; the table lives as long as self.
        let p = unsafe { sys::vrc_tf2d_table(self.raw.as_ptr(), &mut a) };
        let n = a.density_bins as usize * a.magnitude_bins as usize;
        let axes = Tf2dAxes {
            domain: if a.domain == sys::VRC_TF_DOMAIN_VOXEL { TfDomain::Voxel(a.density_range) } else { TfDomain::Relative },
            density_bins: a.density_bins,
            magnitude_bins: a.magnitude_bins,
            magnitude_max: a.magnitude_max,
        };
        // SAFETY: n RGBA quadruples, immutable.
        (axes, unsafe { std::slice::from_raw_parts(p.cast(), n) })
    }
}

impl Cache<'_> {
    /// Composites the cache through a 2D TF (`vrc_composite_tf2d`); the
    /// cache needs [`BuildOptions::gradient_magnitude`] (else `Mismatch`).
    pub fn composite_tf2d(&self, image: &mut Image, tf: &Tf2d, opts: &CompositeOptions<'_>) -> Result<()> {
        let shading = opts.shading.map(Shading::to_raw);
        let o = opts.c_options(&shading)?;
        // SAFETY: handles and options outlive the call.
        check(unsafe { sys::vrc_composite_tf2d(image.as_mut_ptr(), self.as_ptr(), tf.as_ptr(), &o) })
    }

    /// The magnitude of code 255 (density per world unit), or `None` for a
    /// cache built without gradient magnitudes.
    pub fn gradient_max(&self) -> Option<f64> {
        let mut g = 0.0;
        // SAFETY: valid handle.
        let rc = unsafe { sys::vrc_cache_gradient_max(self.as_ptr(), &mut g) };
        if rc == 0 {
            Some(g)
        } else {
            None
        }
    }

    /// The gradient magnitude codes of the ray of pixel (x, y), front to
    /// back (`vrc_cache_read_ray_gm`).
    pub fn read_gradient(&self, x: i32, y: i32) -> Result<Vec<u8>> {
        let mut n = 0usize;
        let mut codes = Vec::new();
        loop {
            codes.resize(n, 0u8);
            let cap = n;
            // SAFETY: codes holds cap bytes.
            let rc = unsafe {
                sys::vrc_cache_read_ray_gm(
                    self.as_ptr(),
                    x,
                    y,
                    ptr::null_mut(),
                    ptr::null_mut(),
                    ptr::null_mut(),
                    codes.as_mut_ptr(),
                    cap,
                    &mut n,
                )
            };
            if rc == sys::VRC_EBUFS && n > cap {
                continue;
            }
            check(rc)?;
            codes.truncate(n);
            return Ok(codes);
        }
    }
}

/// [`crate::render_direct`] with a 2D TF: the image of
/// [`Cache::composite_tf2d`] of a cache built with `build` (which needs
/// `gradient_magnitude`), bit for bit.
pub fn render_direct_tf2d(
    image: &mut Image,
    volume: &Volume<'_>,
    camera: &Camera,
    tf: &Tf2d,
    build: &BuildOptions,
    opts: &CompositeOptions<'_>,
) -> Result<()> {
    let bshading = build.shading.map(Shading::to_raw);
    let b = build.c_options(&bshading)?;
    let cshading = opts.shading.map(Shading::to_raw);
    let o = opts.c_options(&cshading)?;
    // SAFETY: handles and options outlive the call.
    check(unsafe {
        sys::vrc_render_direct_tf2d(image.as_mut_ptr(), volume.as_ptr(), camera.as_ptr(), tf.as_ptr(), &b, &o)
    })
}
