//! Cameras: the view, the projection and the image size.

use std::fmt;
use std::mem::MaybeUninit;
use std::ptr::{self, NonNull};

use vrc_sys as sys;

use crate::error::{check, Error, ErrorCode, Result};
use crate::{to_i32, Volume};

/// The projection of a camera (`vrc_projection`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Projection {
    /// Pinhole camera with a vertical field of view.
    #[default]
    Perspective,
    /// Parallel rays; the view has a world-space height.
    Orthographic,
}

/// Projection and image size (`vrc_camera_options`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraOptions {
    /// Perspective (default) or orthographic.
    pub projection: Projection,
    /// Image width in pixels (1..=16384). Default 512.
    pub width: u32,
    /// Image height in pixels (1..=16384). Default 512.
    pub height: u32,
    /// Perspective: vertical field of view in degrees, in (0, 180). Default 30.
    pub fovy_degrees: f64,
    /// Orthographic: world-space height of the view; 0 (default) = the
    /// volume's bounding sphere fills the view ([`Camera::orbit`]) or the
    /// eye-target distance * 2 tan(15 deg) ([`Camera::look_at`]).
    pub ortho_height: f64,
    /// Turn the camera about its view direction, in degrees (positive: its
    /// up turns toward its right); 180 shows a volume upside down. Default 0.
    pub roll_degrees: f64,
}

impl Default for CameraOptions {
    fn default() -> Self {
        CameraOptions {
            projection: Projection::Perspective,
            width: 512,
            height: 512,
            fovy_degrees: 30.0,
            ortho_height: 0.0,
            roll_degrees: 0.0,
        }
    }
}

impl CameraOptions {
    /// The image size.
    pub fn size(mut self, width: u32, height: u32) -> Self {
        self.width = width;
        self.height = height;
        self
    }
    /// Orthographic projection with the given view height (0 = automatic).
    pub fn orthographic(mut self, height: f64) -> Self {
        self.projection = Projection::Orthographic;
        self.ortho_height = height;
        self
    }
    /// Turn the camera about its view direction by `degrees`.
    pub fn roll(mut self, degrees: f64) -> Self {
        self.roll_degrees = degrees;
        self
    }
    /// Perspective projection with the given vertical field of view.
    pub fn perspective(mut self, fovy_degrees: f64) -> Self {
        self.projection = Projection::Perspective;
        self.fovy_degrees = fovy_degrees;
        self
    }

    fn c_options(&self) -> Result<sys::vrc_camera_options> {
        let mut o = MaybeUninit::<sys::vrc_camera_options>::uninit();
        // SAFETY: init fills the whole struct.
        check(unsafe { sys::vrc_camera_options_init(o.as_mut_ptr(), sys::VRC_CAMERA_OPTIONS_VERSION) })?;
        let mut o = unsafe { o.assume_init() };
        // Zero means "default" in C; a zero size here is an error instead.
        if self.width == 0 || self.height == 0 {
            return Err(Error::invalid(format!(
                "camera size {} x {}: width and height must be at least 1",
                self.width, self.height
            )));
        }
        if self.fovy_degrees.is_nan() || self.fovy_degrees <= 0.0 || self.fovy_degrees >= 180.0 {
            return Err(Error::invalid(format!("fovy_degrees {}: must be in (0, 180)", self.fovy_degrees)));
        }
        o.projection = match self.projection {
            Projection::Perspective => sys::VRC_PROJECTION_PERSPECTIVE,
            Projection::Orthographic => sys::VRC_PROJECTION_ORTHOGRAPHIC,
        };
        o.width = to_i32(self.width as usize, "width")?;
        o.height = to_i32(self.height as usize, "height")?;
        o.fovy_degrees = self.fovy_degrees;
        o.ortho_height = self.ortho_height;
        o.roll_degrees = self.roll_degrees;
        Ok(o)
    }
}

/// Named views of [`Camera::view`] (`vrc_view`), as 3D Slicer's presets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum View {
    /// From the front, up superior: the face.
    Anterior,
    /// From behind, up superior.
    Posterior,
    /// From the patient's left, up superior.
    Left,
    /// From the patient's right, up superior.
    Right,
    /// From above, looking down, posterior up.
    Superior,
    /// From below, looking up, anterior up.
    Inferior,
}

/// A camera (`vrc_camera`). Immutable once created: `Send` and `Sync`.
pub struct Camera {
    raw: NonNull<sys::vrc_camera>,
}

// SAFETY: vrc/camera.h: "immutable once created; may be read from many threads".
unsafe impl Send for Camera {}
unsafe impl Sync for Camera {}

impl Drop for Camera {
    fn drop(&mut self) {
        // SAFETY: we own the handle.
        unsafe { sys::vrc_camera_free(self.raw.as_ptr()) }
    }
}

impl fmt::Debug for Camera {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Camera")
            .field("width", &self.width())
            .field("height", &self.height())
            .field("projection", &self.projection())
            .finish()
    }
}

impl Camera {
    pub(crate) fn from_out(out: *mut sys::vrc_camera) -> Result<Camera> {
        NonNull::new(out)
            .map(|raw| Camera { raw })
            .ok_or_else(|| Error::new(ErrorCode::Internal, "vrc returned success but no camera"))
    }

    /// A camera at `eye` looking at `target`, `up` giving the image's up
    /// direction (as glm::lookAt). Errors: `InvalidArgument` (eye ==
    /// target, up parallel to the view, non-finite values, bad fov),
    /// `Limit` (a side above 16384).
    pub fn look_at(eye: [f64; 3], target: [f64; 3], up: [f64; 3], opts: &CameraOptions) -> Result<Camera> {
        let o = opts.c_options()?;
        let mut out = ptr::null_mut();
        // SAFETY: three arrays of 3 doubles and the options outlive the call.
        check(unsafe { sys::vrc_camera_look_at(&mut out, eye.as_ptr(), target.as_ptr(), up.as_ptr(), &o) })?;
        Camera::from_out(out)
    }

    /// A camera orbiting the centre of the volume's box, +z up: azimuth 0
    /// and elevation 0 look at the front (from anterior for RAS and LPS
    /// volumes, from -y along +y for a volume without a space); positive
    /// azimuth turns toward the patient's left; zoom 1 fits the bounding
    /// sphere. Errors as [`Camera::look_at`], and `InvalidArgument` for
    /// zoom <= 0.
    pub fn orbit(
        volume: &Volume<'_>,
        azimuth_degrees: f64,
        elevation_degrees: f64,
        zoom: f64,
        opts: &CameraOptions,
    ) -> Result<Camera> {
        let o = opts.c_options()?;
        let mut out = ptr::null_mut();
        // SAFETY: the volume is only read during the call.
        check(unsafe {
            sys::vrc_camera_orbit(&mut out, volume.as_ptr(), azimuth_degrees, elevation_degrees, zoom, &o)
        })?;
        Camera::from_out(out)
    }

    /// A named view (`vrc_camera_view`), as 3D Slicer's presets, read in
    /// the volume's space (RAS or LPS; none is taken as LPS), at the
    /// distance of [`Camera::orbit`] with this zoom.
    pub fn view(volume: &Volume<'_>, view: View, zoom: f64, opts: &CameraOptions) -> Result<Camera> {
        let o = opts.c_options()?;
        let v = match view {
            View::Anterior => sys::VRC_VIEW_ANTERIOR,
            View::Posterior => sys::VRC_VIEW_POSTERIOR,
            View::Left => sys::VRC_VIEW_LEFT,
            View::Right => sys::VRC_VIEW_RIGHT,
            View::Superior => sys::VRC_VIEW_SUPERIOR,
            View::Inferior => sys::VRC_VIEW_INFERIOR,
        };
        let mut out = ptr::null_mut();
        // SAFETY: the volume is only read during the call.
        check(unsafe { sys::vrc_camera_view(&mut out, volume.as_ptr(), v, zoom, &o) })?;
        Camera::from_out(out)
    }

    /// The raw handle, for calls into vrc-sys; stays owned by `self`.
    pub fn as_ptr(&self) -> *const sys::vrc_camera {
        self.raw.as_ptr()
    }

    /// Image width in pixels.
    pub fn width(&self) -> u32 {
        // SAFETY: valid handle.
        unsafe { sys::vrc_camera_width(self.raw.as_ptr()) as u32 }
    }

    /// Image height in pixels.
    pub fn height(&self) -> u32 {
        // SAFETY: valid handle.
        unsafe { sys::vrc_camera_height(self.raw.as_ptr()) as u32 }
    }

    /// The projection.
    pub fn projection(&self) -> Projection {
        // SAFETY: valid handle.
        match unsafe { sys::vrc_camera_projection(self.raw.as_ptr()) } {
            sys::VRC_PROJECTION_ORTHOGRAPHIC => Projection::Orthographic,
            _ => Projection::Perspective,
        }
    }

    /// The world-to-eye matrix, column-major (glm::lookAt).
    pub fn view_matrix(&self) -> [f64; 16] {
        let mut m = [0.0; 16];
        // SAFETY: 16 doubles out.
        unsafe { sys::vrc_camera_view_matrix(self.raw.as_ptr(), m.as_mut_ptr()) };
        m
    }

    /// The projection matrix, column-major, for the given near and far
    /// distances (glm::perspective or glm::ortho).
    pub fn projection_matrix(&self, near: f64, far: f64) -> [f64; 16] {
        let mut m = [0.0; 16];
        // SAFETY: 16 doubles out.
        unsafe { sys::vrc_camera_projection_matrix(self.raw.as_ptr(), near, far, m.as_mut_ptr()) };
        m
    }

    /// The ray (origin, unit direction) through image point (x, y) in
    /// pixels; pixel (px, py) has its centre at (px + 0.5, py + 0.5).
    pub fn ray(&self, x: f64, y: f64) -> ([f64; 3], [f64; 3]) {
        let (mut o, mut d) = ([0.0; 3], [0.0; 3]);
        // SAFETY: two arrays of 3 doubles out.
        unsafe { sys::vrc_camera_ray(self.raw.as_ptr(), x, y, o.as_mut_ptr(), d.as_mut_ptr()) };
        (o, d)
    }

    /// The eye position and the unit view direction.
    pub fn eye(&self) -> ([f64; 3], [f64; 3]) {
        let (mut e, mut f) = ([0.0; 3], [0.0; 3]);
        // SAFETY: two arrays of 3 doubles out.
        unsafe { sys::vrc_camera_eye(self.raw.as_ptr(), e.as_mut_ptr(), f.as_mut_ptr()) };
        (e, f)
    }
}
