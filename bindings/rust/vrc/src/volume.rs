//! Scalar volumes.

use std::ffi::CString;
use std::fmt;
use std::marker::PhantomData;
use std::mem::MaybeUninit;
use std::path::{Path, PathBuf};
use std::ptr::{self, NonNull};

use vrc_sys as sys;

use crate::error::{check, Error, Result};
use crate::{path_to_cstring, to_i32};

mod sealed {
    pub trait Sealed {}
    impl Sealed for u8 {}
    impl Sealed for u16 {}
    impl Sealed for f32 {}
}

/// A voxel type the library samples natively: `u8`, `u16` or `f32`.
pub trait Voxel: sealed::Sealed + Copy + 'static {
    /// The matching [`VoxelType`].
    const TYPE: VoxelType;
}
impl Voxel for u8 {
    const TYPE: VoxelType = VoxelType::U8;
}
impl Voxel for u16 {
    const TYPE: VoxelType = VoxelType::U16;
}
impl Voxel for f32 {
    const TYPE: VoxelType = VoxelType::F32;
}

/// Voxel types (`vrc_voxel_type`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VoxelType {
    /// `uint8_t`; default window 0..255.
    U8,
    /// `uint16_t`, host byte order; default window 0..65535.
    U16,
    /// `float`, host byte order, finite; default window the data's min..max.
    F32,
}

impl VoxelType {
    pub(crate) fn raw(self) -> u32 {
        match self {
            VoxelType::U8 => sys::VRC_VOXEL_U8,
            VoxelType::U16 => sys::VRC_VOXEL_U16,
            VoxelType::F32 => sys::VRC_VOXEL_F32,
        }
    }
    fn from_raw(t: u32) -> Option<VoxelType> {
        match t {
            sys::VRC_VOXEL_U8 => Some(VoxelType::U8),
            sys::VRC_VOXEL_U16 => Some(VoxelType::U16),
            sys::VRC_VOXEL_F32 => Some(VoxelType::F32),
            _ => None,
        }
    }
}

/// Spacing and density window of a volume made from memory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VolumeOptions {
    /// World size of a voxel step along x, y, z. Default 1, 1, 1.
    pub spacing: [f64; 3],
    /// Voxel values mapped to densities 0 and 1; `None` = the type's range
    /// (u8 0..255, u16 0..65535, f32 the data's min..max). `[hi, lo]`
    /// inverts the mapping.
    pub window: Option<[f64; 2]>,
}

impl Default for VolumeOptions {
    fn default() -> Self {
        VolumeOptions { spacing: [1.0; 3], window: None }
    }
}

impl VolumeOptions {
    /// Sets the spacing.
    pub fn spacing(mut self, spacing: [f64; 3]) -> Self {
        self.spacing = spacing;
        self
    }
    /// Sets the density window.
    pub fn window(mut self, lo: f64, hi: f64) -> Self {
        self.window = Some([lo, hi]);
        self
    }
}

/// The built-in procedural volumes (`vrc_phantom`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Phantom {
    /// A 3D Shepp-Logan head.
    SheppLogan,
    /// Marschner-Lobb's test signal over [-1, 1]^3.
    MarschnerLobb,
    /// Air around a soft ellipsoid holding hard rods and a shell.
    Tissue,
}

/// A scalar volume: voxels, spacing and the density window (`vrc_volume`).
///
/// `Volume<'static>` owns a copy of its voxels (or loaded them from a
/// file); `Volume<'a>` from [`Volume::borrowed`] reads the caller's slice in
/// place, and the borrow checker keeps the slice alive and unchanged as long
/// as the volume and every [`Cache`](crate::Cache) built from it:
///
/// ```compile_fail
/// let cache = {
///     let voxels = vec![0u8; 8];
///     let volume = vrc::Volume::borrowed(&voxels[..], [2, 2, 2], &Default::default()).unwrap();
///     let camera = vrc::Camera::orbit(&volume, 0.0, 0.0, 1.0, &Default::default()).unwrap();
///     vrc::Cache::build(&volume, &camera, &Default::default()).unwrap()
/// }; // error: `voxels` does not live long enough
/// ```
///
/// Immutable once created: `Send` and `Sync`.
pub struct Volume<'a> {
    raw: NonNull<sys::vrc_volume>,
    _voxels: PhantomData<&'a [u8]>,
}

// SAFETY: vrc/volume.h: "immutable once created; may be read from many
// threads"; borrowed voxels are shared immutable memory (&'a [T]).
unsafe impl Send for Volume<'_> {}
unsafe impl Sync for Volume<'_> {}

impl Drop for Volume<'_> {
    fn drop(&mut self) {
        // SAFETY: we own the handle; caches keep their own reference.
        unsafe { sys::vrc_volume_free(self.raw.as_ptr()) }
    }
}

impl fmt::Debug for Volume<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Volume")
            .field("dims", &self.dims())
            .field("voxel_type", &self.voxel_type())
            .field("spacing", &self.spacing())
            .field("window", &self.window())
            .finish()
    }
}

fn create<'a, T: Voxel>(voxels: &[T], dims: [usize; 3], opts: &VolumeOptions, flags: u32) -> Result<Volume<'a>> {
    let mut desc = MaybeUninit::<sys::vrc_volume_desc>::uninit();
    // SAFETY: init fills the whole struct.
    check(unsafe { sys::vrc_volume_desc_init(desc.as_mut_ptr(), sys::VRC_VOLUME_DESC_VERSION) })?;
    let mut desc = unsafe { desc.assume_init() };
    desc.flags = flags;
    desc.voxel_type = T::TYPE.raw();
    desc.dims = [to_i32(dims[0], "dims[0]")?, to_i32(dims[1], "dims[1]")?, to_i32(dims[2], "dims[2]")?];
    desc.spacing = opts.spacing;
    desc.window = opts.window.unwrap_or([0.0, 0.0]);
    let mut out = ptr::null_mut();
    // SAFETY: the slice is valid for its byte length; with BORROW the caller
    // ties its lifetime to the returned Volume<'a>.
    check(unsafe { sys::vrc_volume_create(&mut out, voxels.as_ptr().cast(), std::mem::size_of_val(voxels), &desc) })?;
    Volume::from_out(out)
}

impl Volume<'static> {
    /// A volume from a copy of `voxels` (x fastest, then y, then z;
    /// `voxels.len()` must be `dims[0] * dims[1] * dims[2]`, each dim >= 2).
    ///
    /// Errors: [`InvalidArgument`](crate::ErrorCode::InvalidArgument) for
    /// bad dims, a size mismatch, bad spacing or window, non-finite float
    /// voxels; [`Limit`](crate::ErrorCode::Limit); `OutOfMemory`.
    pub fn new<T: Voxel>(voxels: &[T], dims: [usize; 3], opts: &VolumeOptions) -> Result<Volume<'static>> {
        create(voxels, dims, opts, 0)
    }

    /// [`Volume::new`] for 8-bit voxels with the given spacing.
    pub fn from_u8(voxels: &[u8], dims: [usize; 3], spacing: [f64; 3]) -> Result<Volume<'static>> {
        Volume::new(voxels, dims, &VolumeOptions { spacing, window: None })
    }

    /// [`Volume::new`] for 16-bit voxels with the given spacing.
    pub fn from_u16(voxels: &[u16], dims: [usize; 3], spacing: [f64; 3]) -> Result<Volume<'static>> {
        Volume::new(voxels, dims, &VolumeOptions { spacing, window: None })
    }

    /// [`Volume::new`] for float voxels with the given spacing (window: the
    /// data's min..max).
    pub fn from_f32(voxels: &[f32], dims: [usize; 3], spacing: [f64; 3]) -> Result<Volume<'static>> {
        Volume::new(voxels, dims, &VolumeOptions { spacing, window: None })
    }

    /// A `size`^3 built-in phantom (`vrc_volume_create_phantom`): unit
    /// spacing, the type's full range as window (f32: 0..1).
    pub fn phantom(phantom: Phantom, size: usize, voxel_type: VoxelType) -> Result<Volume<'static>> {
        let p = match phantom {
            Phantom::SheppLogan => sys::VRC_PHANTOM_SHEPP_LOGAN,
            Phantom::MarschnerLobb => sys::VRC_PHANTOM_MARSCHNER_LOBB,
            Phantom::Tissue => sys::VRC_PHANTOM_TISSUE,
        };
        let mut out = ptr::null_mut();
        // SAFETY: plain values in, a new handle out.
        check(unsafe { sys::vrc_volume_create_phantom(&mut out, p, to_i32(size, "size")?, voxel_type.raw()) })?;
        Volume::from_out(out)
    }

    /// Loads a NRRD, MetaImage or raw file (see vrc/volume_file.h).
    pub fn load(path: impl AsRef<Path>, opts: &VolumeLoadOptions) -> Result<Volume<'static>> {
        let path = path_to_cstring(path.as_ref())?;
        let (raw, _base) = opts.to_raw()?;
        let mut out = ptr::null_mut();
        // SAFETY: path and options outlive the call.
        check(unsafe { sys::vrc_volume_load(&mut out, path.as_ptr(), &raw) })?;
        Volume::from_out(out)
    }

    /// Parses a volume file held in memory. A detached header's data file
    /// is read from `opts.base_dir` only; without it no file is opened.
    pub fn load_memory(data: &[u8], opts: &VolumeLoadOptions) -> Result<Volume<'static>> {
        let (raw, _base) = opts.to_raw()?;
        let mut out = ptr::null_mut();
        // SAFETY: data and options outlive the call.
        check(unsafe { sys::vrc_volume_load_memory(&mut out, data.as_ptr().cast(), data.len(), &raw) })?;
        Volume::from_out(out)
    }
}

impl<'a> Volume<'a> {
    /// A volume that reads `voxels` in place (`VRC_VOLUME_BORROW`): no
    /// copy. The returned volume, and any cache built from it, borrow the
    /// slice. Errors as [`Volume::new`].
    pub fn borrowed<T: Voxel>(voxels: &'a [T], dims: [usize; 3], opts: &VolumeOptions) -> Result<Volume<'a>> {
        create(voxels, dims, opts, sys::VRC_VOLUME_BORROW)
    }

    fn from_out(out: *mut sys::vrc_volume) -> Result<Volume<'a>> {
        match NonNull::new(out) {
            Some(raw) => Ok(Volume { raw, _voxels: PhantomData }),
            None => Err(Error::new(crate::ErrorCode::Internal, "vrc returned success but no volume")),
        }
    }

    /// The raw handle, for calls into vrc-sys; stays owned by `self`.
    pub fn as_ptr(&self) -> *const sys::vrc_volume {
        self.raw.as_ptr()
    }

    /// Voxels along x, y, z.
    pub fn dims(&self) -> [usize; 3] {
        let mut d = [0i32; 3];
        // SAFETY: valid handle, 3 ints out.
        unsafe { sys::vrc_volume_dims(self.raw.as_ptr(), d.as_mut_ptr()) };
        [d[0] as usize, d[1] as usize, d[2] as usize]
    }

    /// Spacing as used (defaults filled in).
    pub fn spacing(&self) -> [f64; 3] {
        let mut s = [0.0; 3];
        // SAFETY: valid handle, 3 doubles out.
        unsafe { sys::vrc_volume_spacing(self.raw.as_ptr(), s.as_mut_ptr()) };
        s
    }

    /// Density window as used (defaults filled in).
    pub fn window(&self) -> [f64; 2] {
        let mut w = [0.0; 2];
        // SAFETY: valid handle, 2 doubles out.
        unsafe { sys::vrc_volume_window(self.raw.as_ptr(), w.as_mut_ptr()) };
        w
    }

    /// The voxel type.
    pub fn voxel_type(&self) -> VoxelType {
        // SAFETY: valid handle.
        let t = unsafe { sys::vrc_volume_voxel_type(self.raw.as_ptr()) };
        VoxelType::from_raw(t).unwrap_or(VoxelType::F32)
    }

    /// The voxels, if they are of type `T`.
    pub fn voxels<T: Voxel>(&self) -> Option<&[T]> {
        // The raw type, not voxel_type(): that reads a type this binding
        // does not know (a newer library's) as F32, of another size.
        // SAFETY: valid handle.
        if unsafe { sys::vrc_volume_voxel_type(self.raw.as_ptr()) } != T::TYPE.raw() {
            return None;
        }
        let d = self.dims();
        // SAFETY: the library keeps dims[0]*dims[1]*dims[2] voxels of this
        // type alive and unchanged while the volume lives.
        unsafe {
            let p = sys::vrc_volume_voxels(self.raw.as_ptr()) as *const T;
            Some(std::slice::from_raw_parts(p, d[0] * d[1] * d[2]))
        }
    }

    /// Where the voxels lie in the world (`vrc_volume_get_geometry`): for a
    /// volume that never had one, diag(spacing) with the box centred on 0.
    pub fn geometry(&self) -> Geometry {
        let mut g = MaybeUninit::<sys::vrc_volume_geometry>::uninit();
        // SAFETY: init fills the struct; get only writes it.
        let g = unsafe {
            sys::vrc_volume_geometry_init(g.as_mut_ptr(), sys::VRC_VOLUME_GEOMETRY_VERSION);
            sys::vrc_volume_get_geometry(self.raw.as_ptr(), g.as_mut_ptr());
            g.assume_init()
        };
        let d = g.directions;
        Geometry {
            space: Space::from_raw(g.space),
            directions: [[d[0], d[1], d[2]], [d[3], d[4], d[5]], [d[6], d[7], d[8]]],
            origin: g.origin,
        }
    }

    /// Places the voxels in the world (`vrc_volume_set_geometry`); before
    /// any camera or cache is made from the volume. Errors:
    /// `InvalidArgument` (a singular or non-finite matrix, or a volume that
    /// a lazily shaded cache still holds: such a cache does not borrow the
    /// volume, so only this check stops the change).
    pub fn set_geometry(&mut self, geometry: &Geometry) -> Result<()> {
        let mut g = MaybeUninit::<sys::vrc_volume_geometry>::uninit();
        // SAFETY: init fills the whole struct.
        check(unsafe { sys::vrc_volume_geometry_init(g.as_mut_ptr(), sys::VRC_VOLUME_GEOMETRY_VERSION) })?;
        let mut g = unsafe { g.assume_init() };
        g.space = geometry.space.raw();
        for a in 0..3 {
            g.directions[3 * a..3 * a + 3].copy_from_slice(&geometry.directions[a]);
        }
        g.origin = geometry.origin;
        // SAFETY: &mut self: no camera or cache reads the volume meanwhile.
        check(unsafe { sys::vrc_volume_set_geometry(self.raw.as_ptr(), &g) })
    }

    /// Places the volume in the host's world with a column-major 4x4
    /// affine model matrix (as glm and OpenGL store it), applied after its
    /// own geometry; `None` removes it (`vrc_volume_set_model_matrix`).
    /// Errors as [`Volume::set_geometry`].
    pub fn set_model_matrix(&mut self, model: Option<&[f64; 16]>) -> Result<()> {
        let m = model.map_or(ptr::null(), |m| m.as_ptr());
        // SAFETY: &mut self, as set_geometry; the matrix outlives the call.
        check(unsafe { sys::vrc_volume_set_model_matrix(self.raw.as_ptr(), m) })
    }

    /// The world position of the centre of the volume's box.
    pub fn center(&self) -> [f64; 3] {
        let mut c = [0.0; 3];
        // SAFETY: valid handle, 3 doubles out.
        unsafe { sys::vrc_volume_center(self.raw.as_ptr(), c.as_mut_ptr()) };
        c
    }

    /// Voxel values at these fractions of the sorted voxels (0.5: the
    /// median), in the voxels' units (`vrc_volume_percentiles`).
    pub fn percentiles(&self, fractions: &[f64]) -> Result<Vec<f64>> {
        let mut v = vec![0.0; fractions.len()];
        // SAFETY: n doubles in and out.
        check(unsafe {
            sys::vrc_volume_percentiles(self.raw.as_ptr(), fractions.as_ptr(), fractions.len(), v.as_mut_ptr())
        })?;
        Ok(v)
    }

    /// The unquantized density in [0, 1] at a world-space point, sampled
    /// exactly as the cache build does (points outside are clamped).
    pub fn sample(&self, point: [f64; 3]) -> f32 {
        // SAFETY: valid handle, 3 doubles in.
        unsafe { sys::vrc_volume_sample(self.raw.as_ptr(), point.as_ptr()) }
    }
}

/// The anatomical meaning of a volume's world axes (`vrc_space`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Space {
    /// None: the volume's own frame.
    Unknown,
    /// +x right, +y anterior, +z superior (3D Slicer's world).
    Ras,
    /// +x left, +y posterior, +z superior (ITK, DICOM).
    Lps,
}

impl Space {
    fn raw(self) -> u32 {
        match self {
            Space::Unknown => sys::VRC_SPACE_UNKNOWN,
            Space::Ras => sys::VRC_SPACE_RAS,
            Space::Lps => sys::VRC_SPACE_LPS,
        }
    }

    fn from_raw(v: u32) -> Space {
        match v {
            sys::VRC_SPACE_RAS => Space::Ras,
            sys::VRC_SPACE_LPS => Space::Lps,
            _ => Space::Unknown,
        }
    }
}

/// Where a volume's voxels lie: world = origin + sum over a of
/// `index[a] * directions[a]`, so `directions[a]` is the world step of one
/// voxel along index axis a (spacing included).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometry {
    /// The space of the world coordinates.
    pub space: Space,
    /// The world step of index axes x, y and z.
    pub directions: [[f64; 3]; 3],
    /// The world position of voxel (0, 0, 0).
    pub origin: [f64; 3],
}

/// What the last [`Volume::load`] or [`Volume::load_memory`] on this
/// thread read although the file got it wrong (one warning a line), or ""
/// (`vrc_volume_load_warning`).
pub fn volume_load_warning() -> String {
    // SAFETY: a NUL-terminated per-thread string, valid until the next load.
    unsafe { std::ffi::CStr::from_ptr(sys::vrc_volume_load_warning()) }
        .to_string_lossy()
        .into_owned()
}

/// File formats of [`Volume::load`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VolumeFormat {
    /// By extension, then by content (then raw, if a raw layout is given).
    Auto,
    /// `.nrrd` / `.nhdr`.
    Nrrd,
    /// `.mha` / `.mhd`.
    MetaImage,
    /// Headerless voxels: needs [`VolumeLoadOptions::raw`].
    Raw,
}

/// Voxel types as stored in a file (`vrc_file_voxel_type`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[allow(missing_docs)]
pub enum FileVoxelType {
    U8,
    I8,
    U16,
    I16,
    U32,
    I32,
    F32,
    F64,
}

impl FileVoxelType {
    fn raw(self) -> u32 {
        match self {
            FileVoxelType::U8 => sys::VRC_FILE_VOXEL_U8,
            FileVoxelType::I8 => sys::VRC_FILE_VOXEL_I8,
            FileVoxelType::U16 => sys::VRC_FILE_VOXEL_U16,
            FileVoxelType::I16 => sys::VRC_FILE_VOXEL_I16,
            FileVoxelType::U32 => sys::VRC_FILE_VOXEL_U32,
            FileVoxelType::I32 => sys::VRC_FILE_VOXEL_I32,
            FileVoxelType::F32 => sys::VRC_FILE_VOXEL_F32,
            FileVoxelType::F64 => sys::VRC_FILE_VOXEL_F64,
        }
    }
}

/// Byte order of raw voxels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Endian {
    /// Little endian (the default).
    #[default]
    Little,
    /// Big endian.
    Big,
}

/// The layout of a headerless raw file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RawLayout {
    /// Voxel type as stored.
    pub voxel_type: FileVoxelType,
    /// Byte order.
    pub endian: Endian,
    /// Voxels along x, y, z (each >= 2).
    pub dims: [usize; 3],
    /// Bytes before the voxels.
    pub header_bytes: u64,
}

/// Options of [`Volume::load`] and [`Volume::load_memory`].
#[derive(Clone, Debug, PartialEq, Default)]
pub struct VolumeLoadOptions {
    /// The format; [`VolumeFormat::Auto`] by default.
    pub format: Option<VolumeFormat>,
    /// The raw layout (raw files only).
    pub raw: Option<RawLayout>,
    /// Spacing: a non-zero component replaces the file's (raw: 0 = 1).
    pub spacing: [f64; 3],
    /// Window in the file's voxel units; `None` = the default (u8 0..255,
    /// every other type the data's min..max).
    pub window: Option<[f64; 2]>,
    /// Most voxels a file may have; 0 = 2^31.
    pub max_voxels: u64,
    /// [`Volume::load_memory`]: the folder for a detached header's data file.
    pub base_dir: Option<PathBuf>,
    /// With `window` `None`: the window from the 1st and 99th percentiles
    /// of the voxel values (`VRC_VOLUME_LOAD_AUTO_WINDOW`).
    pub auto_window: bool,
}

impl VolumeLoadOptions {
    fn to_raw(&self) -> Result<(sys::vrc_volume_load_options, Option<CString>)> {
        let mut o = MaybeUninit::<sys::vrc_volume_load_options>::uninit();
        // SAFETY: init fills the whole struct.
        check(unsafe { sys::vrc_volume_load_options_init(o.as_mut_ptr(), sys::VRC_VOLUME_LOAD_OPTIONS_VERSION) })?;
        let mut o = unsafe { o.assume_init() };
        o.format = match self.format.unwrap_or(VolumeFormat::Auto) {
            VolumeFormat::Auto => sys::VRC_VOLUME_FORMAT_AUTO,
            VolumeFormat::Nrrd => sys::VRC_VOLUME_FORMAT_NRRD,
            VolumeFormat::MetaImage => sys::VRC_VOLUME_FORMAT_METAIMAGE,
            VolumeFormat::Raw => sys::VRC_VOLUME_FORMAT_RAW,
        };
        if let Some(r) = &self.raw {
            o.raw_type = r.voxel_type.raw();
            o.raw_endian = match r.endian {
                Endian::Little => sys::VRC_ENDIAN_LITTLE,
                Endian::Big => sys::VRC_ENDIAN_BIG,
            };
            o.raw_dims = [
                to_i32(r.dims[0], "raw dims[0]")?,
                to_i32(r.dims[1], "raw dims[1]")?,
                to_i32(r.dims[2], "raw dims[2]")?,
            ];
            o.raw_header_bytes = r.header_bytes;
        }
        o.spacing = self.spacing;
        o.window = self.window.unwrap_or([0.0, 0.0]);
        o.max_voxels = self.max_voxels;
        if self.auto_window {
            o.flags |= sys::VRC_VOLUME_LOAD_AUTO_WINDOW;
        }
        let base = match &self.base_dir {
            Some(d) => Some(path_to_cstring(d)?),
            None => None,
        };
        o.base_dir = base.as_ref().map_or(ptr::null(), |c| c.as_ptr());
        Ok((o, base))
    }
}
