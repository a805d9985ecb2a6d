// Raw declarations of the public vrc API (include/vrc/*.h), written by hand
// in the shape bindgen gives (`--allowlist-function 'vrc_.*'
// --allowlist-type 'vrc_.*' --allowlist-var 'VRC_.*'`; see
// update_bindings.sh). The version constants come from the generated
// version.h and live in OUT_DIR/version.rs.
//
// build.rs checks this file against the headers: every function, struct,
// field and constant of the headers must be declared here with the same C
// types (a generated C program fails to compile otherwise), and the tests in
// tests/layout.rs compare every size, alignment, offset and constant value.

use std::os::raw::{c_char, c_int, c_uint, c_void};

// ---- common.h ---------------------------------------------------------------

/// Status of a fallible call: 0 (`VRC_OK`) on success, negative on failure.
pub type vrc_result = i32;

// ---- errors.h ---------------------------------------------------------------

/// Status codes (`enum vrc_status`).
pub type vrc_status = c_int;
pub const VRC_OK: vrc_status = 0;
pub const VRC_EINVAL: vrc_status = -1;
pub const VRC_ENOMEM: vrc_status = -2;
pub const VRC_ELIMIT: vrc_status = -3;
pub const VRC_EIO: vrc_status = -4;
pub const VRC_EFORMAT: vrc_status = -5;
pub const VRC_EUNSUPPORTED: vrc_status = -6;
pub const VRC_EVERSION: vrc_status = -7;
pub const VRC_ECANCELLED: vrc_status = -8;
pub const VRC_EBUFS: vrc_status = -9;
pub const VRC_EMISMATCH: vrc_status = -10;
pub const VRC_EINTERNAL: vrc_status = -11;

// ---- volume.h ---------------------------------------------------------------

/// A scalar volume (opaque).
#[repr(C)]
#[derive(Debug)]
pub struct vrc_volume {
    _unused: [u8; 0],
    _marker: ::std::marker::PhantomData<(*mut u8, ::std::marker::PhantomPinned)>,
}

/// Voxel types sampled natively (`enum vrc_voxel_type`).
pub type vrc_voxel_type = c_uint;
pub const VRC_VOXEL_U8: vrc_voxel_type = 1;
pub const VRC_VOXEL_U16: vrc_voxel_type = 2;
pub const VRC_VOXEL_F32: vrc_voxel_type = 3;

pub const VRC_VOLUME_BORROW: u32 = 1;

/// Describes voxels handed to `vrc_volume_create`.
#[repr(C)]
#[derive(Debug, Copy, Clone)]
pub struct vrc_volume_desc {
    pub version: u32,
    pub flags: u32,
    pub voxel_type: u32,
    pub dims: [i32; 3],
    pub spacing: [f64; 3],
    pub window: [f64; 2],
}

pub const VRC_VOLUME_DESC_VERSION: u32 = 1;

/// World spaces (`enum vrc_space`).
pub type vrc_space = c_uint;
pub const VRC_SPACE_UNKNOWN: vrc_space = 0;
pub const VRC_SPACE_RAS: vrc_space = 1;
pub const VRC_SPACE_LPS: vrc_space = 2;

/// Where a volume's voxels lie (`vrc_volume_set_geometry`): column a of
/// the index-to-world matrix is `directions[3a..3a+3]`.
#[repr(C)]
#[derive(Debug, Copy, Clone)]
pub struct vrc_volume_geometry {
    pub version: u32,
    pub space: u32,
    pub directions: [f64; 9],
    pub origin: [f64; 3],
}

pub const VRC_VOLUME_GEOMETRY_VERSION: u32 = 1;

// ---- camera.h ---------------------------------------------------------------

/// A camera (opaque).
#[repr(C)]
#[derive(Debug)]
pub struct vrc_camera {
    _unused: [u8; 0],
    _marker: ::std::marker::PhantomData<(*mut u8, ::std::marker::PhantomPinned)>,
}

/// `enum vrc_projection`.
pub type vrc_projection = c_uint;
pub const VRC_PROJECTION_PERSPECTIVE: vrc_projection = 0;
pub const VRC_PROJECTION_ORTHOGRAPHIC: vrc_projection = 1;

/// Named views (`enum vrc_view`).
pub type vrc_view = c_uint;
pub const VRC_VIEW_ANTERIOR: vrc_view = 1;
pub const VRC_VIEW_POSTERIOR: vrc_view = 2;
pub const VRC_VIEW_LEFT: vrc_view = 3;
pub const VRC_VIEW_RIGHT: vrc_view = 4;
pub const VRC_VIEW_SUPERIOR: vrc_view = 5;
pub const VRC_VIEW_INFERIOR: vrc_view = 6;

/// Projection and image size of a camera.
#[repr(C)]
#[derive(Debug, Copy, Clone)]
pub struct vrc_camera_options {
    pub version: u32,
    pub projection: u32,
    pub width: i32,
    pub height: i32,
    pub fovy_degrees: f64,
    pub ortho_height: f64,
    pub roll_degrees: f64,
}

pub const VRC_CAMERA_OPTIONS_VERSION: u32 = 2;

// ---- tf.h -------------------------------------------------------------------

/// A transfer function (opaque).
#[repr(C)]
#[derive(Debug)]
pub struct vrc_tf {
    _unused: [u8; 0],
    _marker: ::std::marker::PhantomData<(*mut u8, ::std::marker::PhantomPinned)>,
}

pub const VRC_TF_MAX_ENTRIES: u32 = 65536;

/// `enum vrc_tf_domain_kind`.
pub type vrc_tf_domain_kind = c_uint;
pub const VRC_TF_DOMAIN_RELATIVE: vrc_tf_domain_kind = 0;
pub const VRC_TF_DOMAIN_VOXEL: vrc_tf_domain_kind = 1;

// ---- shading.h --------------------------------------------------------------

/// One directional light and a Blinn-Phong material.
#[repr(C)]
#[derive(Debug, Copy, Clone)]
pub struct vrc_shading {
    pub version: u32,
    pub flags: u32,
    pub light_direction: [f64; 3],
    pub ambient: f32,
    pub diffuse: f32,
    pub specular: f32,
    pub shininess: f32,
}

pub const VRC_SHADING_VERSION: u32 = 1;

// ---- image.h ----------------------------------------------------------------

/// A float RGBA image, premultiplied (opaque).
#[repr(C)]
#[derive(Debug)]
pub struct vrc_image {
    _unused: [u8; 0],
    _marker: ::std::marker::PhantomData<(*mut u8, ::std::marker::PhantomPinned)>,
}

// ---- thread_pool.h ----------------------------------------------------------

/// Worker threads a host keeps between composites (opaque).
#[repr(C)]
#[derive(Debug)]
pub struct vrc_thread_pool {
    _unused: [u8; 0],
    _marker: ::std::marker::PhantomData<(*mut u8, ::std::marker::PhantomPinned)>,
}

extern "C" {
    pub fn vrc_thread_pool_create(out: *mut *mut vrc_thread_pool, threads: i32) -> vrc_result;
    pub fn vrc_thread_pool_threads(pool: *const vrc_thread_pool) -> i32;
    pub fn vrc_thread_pool_free(pool: *mut vrc_thread_pool);
}

// ---- cache.h ----------------------------------------------------------------

/// The ray-sample cache of one view (opaque).
#[repr(C)]
#[derive(Debug)]
pub struct vrc_cache {
    _unused: [u8; 0],
    _marker: ::std::marker::PhantomData<(*mut u8, ::std::marker::PhantomPinned)>,
}
/// `vrc_composite_state` (progressive.h): opaque.
#[repr(C)]
pub struct vrc_composite_state {
    _unused: [u8; 0],
    _marker: ::std::marker::PhantomData<(*mut u8, ::std::marker::PhantomPinned)>,
}

/// `enum vrc_storage`.
pub type vrc_storage = c_uint;
pub const VRC_STORAGE_DEFAULT: vrc_storage = 0;
pub const VRC_STORAGE_PRESHADE: vrc_storage = 1;
pub const VRC_STORAGE_REFLECTION_CUBE: vrc_storage = 2;
pub const VRC_STORAGE_NONE: vrc_storage = 3;

/// `enum vrc_encoding`.
pub type vrc_encoding = c_uint;
pub const VRC_ENCODING_DEFAULT: vrc_encoding = 0;
pub const VRC_ENCODING_PLAIN: vrc_encoding = 1;
pub const VRC_ENCODING_PACKED: vrc_encoding = 2;

pub const VRC_BUILD_LAZY_SHADING: u32 = 1;
/// Jittered sampling: each ray's first sample moves by a per-pixel fraction of a step.
pub const VRC_BUILD_JITTER: u32 = 2;

/// Progress of a long call: fraction in [0, 1]; non-zero cancels.
pub type vrc_progress_cb = ::std::option::Option<unsafe extern "C" fn(fraction: f64, payload: *mut c_void) -> c_int>;

/// Options of `vrc_cache_build` and of `vrc_render_direct`'s sampling.
#[repr(C)]
#[derive(Debug, Copy, Clone)]
pub struct vrc_build_options {
    pub version: u32,
    pub flags: u32,
    pub storage: u32,
    pub encoding: u32,
    pub step: f64,
    pub air_threshold: f64,
    pub density_bits: u32,
    pub cube_resolution: u32,
    pub threads: i32,
    pub reserved: u32,
    pub max_bytes: u64,
    pub shading: *const vrc_shading,
    pub progress: vrc_progress_cb,
    pub progress_payload: *mut c_void,
    pub depth: *const f32,
    pub depth_convention: u32,
    pub depth_flags: u32,
    pub depth_stride: i32,
    pub reserved2: u32,
    pub jitter_seed: u32,
    pub reserved3: u32,
}

pub const VRC_BUILD_OPTIONS_VERSION: u32 = 3;

/// Figures about a cache.
#[repr(C)]
#[derive(Debug, Copy, Clone)]
pub struct vrc_cache_stats {
    pub version: u32,
    pub storage: u32,
    pub encoding: u32,
    pub flags: u32,
    pub width: i32,
    pub height: i32,
    pub density_bits: u32,
    pub cube_resolution: u32,
    pub rays: u64,
    pub samples: u64,
    pub runs: u64,
    pub bytes: u64,
    pub bytes_per_sample: f64,
    pub step: f64,
    pub build_ms: f64,
    // version 2
    pub window: [f64; 2],
}

pub const VRC_CACHE_STATS_VERSION: u32 = 2;

// ---- composite.h ------------------------------------------------------------

/// `enum vrc_mix`.
pub type vrc_mix = c_uint;
pub const VRC_MIX_NONE: vrc_mix = 0;
/// `vrc_composite_options.flags`: pre-integrated classification.
pub const VRC_COMPOSITE_PRE_INTEGRATED: u32 = 1;
pub const VRC_MIX_POST: vrc_mix = 1;
pub const VRC_MIX_INTERMIX_SUM: vrc_mix = 2;
pub const VRC_MIX_INTERMIX_MAX: vrc_mix = 3;

/// Options of `vrc_composite` and `vrc_render_direct`.
#[repr(C)]
#[derive(Debug, Copy, Clone)]
pub struct vrc_composite_options {
    pub version: u32,
    pub flags: u32,
    pub termination: f64,
    pub background: [f32; 4],
    pub threads: i32,
    pub rect: [i32; 4],
    pub mix: u32,
    pub tf2: *const vrc_tf,
    pub mix_weight: f32,
    pub reserved: u32,
    pub shading: *const vrc_shading,
    pub depth_out: *mut f32,
    pub depth_convention: u32,
    pub depth_flags: u32,
    pub depth_stride: i32,
    pub depth_threshold: f32,
    pub depth_no_hit: f64,
    pub pool: *mut vrc_thread_pool,
}

pub const VRC_COMPOSITE_OPTIONS_VERSION: u32 = 3;

// ---- host.h -----------------------------------------------------------------

/// `enum vrc_depth_range`.
pub type vrc_depth_range = c_uint;
pub const VRC_DEPTH_RANGE_NEGATIVE_ONE_TO_ONE: vrc_depth_range = 0;
pub const VRC_DEPTH_RANGE_ZERO_TO_ONE: vrc_depth_range = 1;
pub const VRC_CAMERA_NDC_Y_DOWN: u32 = 1;

/// How to read the matrices of `vrc_camera_from_matrices`.
#[repr(C)]
#[derive(Debug, Copy, Clone)]
pub struct vrc_camera_matrix_options {
    pub version: u32,
    pub depth_range: u32,
    pub flags: u32,
    pub reserved: u32,
}

pub const VRC_CAMERA_MATRIX_OPTIONS_VERSION: u32 = 1;

/// `enum vrc_depth_convention`.
pub type vrc_depth_convention = c_uint;
pub const VRC_DEPTH_BUFFER: vrc_depth_convention = 0;
pub const VRC_DEPTH_DISTANCE: vrc_depth_convention = 1;
pub const VRC_DEPTH_BOTTOM_UP: u32 = 1;
pub const VRC_DEPTH_NO_HIT_SET: u32 = 2;

/// What `vrc_cache_pick` found.
#[repr(C)]
#[derive(Debug, Copy, Clone)]
pub struct vrc_pick {
    pub version: u32,
    pub hit: u32,
    pub sample: u32,
    pub density: u32,
    pub distance: f64,
    pub world: [f64; 3],
    pub voxel_value: f64,
}

pub const VRC_PICK_VERSION: u32 = 1;

/// `enum vrc_buffer_format`.
pub type vrc_buffer_format = c_uint;
pub const VRC_BUFFER_RGBA8: vrc_buffer_format = 1;
pub const VRC_BUFFER_RGBA32F: vrc_buffer_format = 2;
pub const VRC_BUFFER_FLIP_Y: u32 = 1;
pub const VRC_BUFFER_STRAIGHT_ALPHA: u32 = 2;

/// A caller's pixel buffer.
#[repr(C)]
#[derive(Debug, Copy, Clone)]
pub struct vrc_host_buffer {
    pub version: u32,
    pub format: u32,
    pub flags: u32,
    pub width: i32,
    pub height: i32,
    pub reserved: u32,
    pub stride: usize,
    pub pixels: *mut c_void,
}

pub const VRC_HOST_BUFFER_VERSION: u32 = 1;

/// Where a volume sits in a larger one, and its brick (vrc/distributed.h).
#[repr(C)]
#[derive(Debug, Copy, Clone)]
pub struct vrc_volume_region {
    pub version: u32,
    pub flags: u32,
    pub whole_dims: [i32; 3],
    pub offset: [i32; 3],
    pub box_lo: [i32; 3],
    pub box_hi: [i32; 3],
}

pub const VRC_VOLUME_REGION_VERSION: u32 = 1;

// ---- phantom.h --------------------------------------------------------------

/// `enum vrc_phantom`.
pub type vrc_phantom = c_uint;
pub const VRC_PHANTOM_SHEPP_LOGAN: vrc_phantom = 1;
pub const VRC_PHANTOM_MARSCHNER_LOBB: vrc_phantom = 2;
pub const VRC_PHANTOM_TISSUE: vrc_phantom = 3;

// ---- volume_file.h ----------------------------------------------------------

/// Voxel types as stored in a file (`enum vrc_file_voxel_type`).
pub type vrc_file_voxel_type = c_uint;
pub const VRC_FILE_VOXEL_NONE: vrc_file_voxel_type = 0;
pub const VRC_FILE_VOXEL_U8: vrc_file_voxel_type = 1;
pub const VRC_FILE_VOXEL_I8: vrc_file_voxel_type = 2;
pub const VRC_FILE_VOXEL_U16: vrc_file_voxel_type = 3;
pub const VRC_FILE_VOXEL_I16: vrc_file_voxel_type = 4;
pub const VRC_FILE_VOXEL_U32: vrc_file_voxel_type = 5;
pub const VRC_FILE_VOXEL_I32: vrc_file_voxel_type = 6;
pub const VRC_FILE_VOXEL_F32: vrc_file_voxel_type = 7;
pub const VRC_FILE_VOXEL_F64: vrc_file_voxel_type = 8;

/// File formats (`enum vrc_volume_format`).
pub type vrc_volume_format = c_uint;
pub const VRC_VOLUME_FORMAT_AUTO: vrc_volume_format = 0;
pub const VRC_VOLUME_FORMAT_NRRD: vrc_volume_format = 1;
pub const VRC_VOLUME_FORMAT_METAIMAGE: vrc_volume_format = 2;
pub const VRC_VOLUME_FORMAT_RAW: vrc_volume_format = 3;

/// Byte order of raw voxels (`enum vrc_endian`).
pub type vrc_endian = c_uint;
pub const VRC_ENDIAN_DEFAULT: vrc_endian = 0;
pub const VRC_ENDIAN_LITTLE: vrc_endian = 1;
pub const VRC_ENDIAN_BIG: vrc_endian = 2;

pub const VRC_VOLUME_LOAD_DEFAULT_MAX_VOXELS: u64 = 1 << 31;

/// Options of `vrc_volume_load` and `vrc_volume_load_memory`.
#[repr(C)]
#[derive(Debug, Copy, Clone)]
pub struct vrc_volume_load_options {
    pub version: u32,
    pub flags: u32,
    pub format: u32,
    pub raw_type: u32,
    pub raw_endian: u32,
    pub raw_dims: [i32; 3],
    pub raw_header_bytes: u64,
    pub spacing: [f64; 3],
    pub window: [f64; 2],
    pub max_voxels: u64,
    pub base_dir: *const c_char,
}

pub const VRC_VOLUME_LOAD_OPTIONS_VERSION: u32 = 1;
pub const VRC_VOLUME_LOAD_AUTO_WINDOW: u32 = 1;

// ---- cache_file.h -----------------------------------------------------------

pub const VRC_CACHE_FILE_VERSION: u32 = 3;

/// Options of `vrc_cache_save`.
#[repr(C)]
#[derive(Debug, Copy, Clone)]
pub struct vrc_cache_save_options {
    pub version: u32,
    pub flags: u32,
}

pub const VRC_CACHE_SAVE_OPTIONS_VERSION: u32 = 1;

pub const VRC_CACHE_LOAD_NO_MMAP: u32 = 1;
pub const VRC_CACHE_LOAD_SKIP_CHECKSUMS: u32 = 2;

/// Options of `vrc_cache_load` and `vrc_cache_load_memory`.
#[repr(C)]
#[derive(Debug, Copy, Clone)]
pub struct vrc_cache_load_options {
    pub version: u32,
    pub flags: u32,
    pub max_bytes: u64,
}

pub const VRC_CACHE_LOAD_OPTIONS_VERSION: u32 = 1;

// ---- exr.h ------------------------------------------------------------------

/// `enum vrc_exr_pixel_type`.
pub type vrc_exr_pixel_type = c_uint;
pub const VRC_EXR_PIXEL_DEFAULT: vrc_exr_pixel_type = 0;
pub const VRC_EXR_PIXEL_HALF: vrc_exr_pixel_type = 1;
pub const VRC_EXR_PIXEL_FLOAT: vrc_exr_pixel_type = 2;

/// `enum vrc_exr_compression`.
pub type vrc_exr_compression = c_uint;
pub const VRC_EXR_COMPRESSION_DEFAULT: vrc_exr_compression = 0;
pub const VRC_EXR_COMPRESSION_NONE: vrc_exr_compression = 1;
pub const VRC_EXR_COMPRESSION_RLE: vrc_exr_compression = 2;
pub const VRC_EXR_COMPRESSION_ZIPS: vrc_exr_compression = 3;
pub const VRC_EXR_COMPRESSION_ZIP: vrc_exr_compression = 4;
pub const VRC_EXR_COMPRESSION_PIZ: vrc_exr_compression = 5;

/// Options of the EXR writers.
#[repr(C)]
#[derive(Debug, Copy, Clone)]
pub struct vrc_exr_options {
    pub version: u32,
    pub flags: u32,
    pub pixel_type: u32,
    pub compression: u32,
}

pub const VRC_EXR_OPTIONS_VERSION: u32 = 1;

// ---- image.h: in-memory PNG (0.2) --------------------------------------------

/// `enum vrc_png_preset`.
pub type vrc_png_preset = c_uint;
pub const VRC_PNG_PRESET_DEFAULT: vrc_png_preset = 0;
pub const VRC_PNG_PRESET_FAST: vrc_png_preset = 1;
pub const VRC_PNG_PRESET_SMALL: vrc_png_preset = 2;

/// Options of `vrc_image_encode_png`.
#[repr(C)]
#[derive(Debug, Copy, Clone)]
pub struct vrc_png_options {
    pub version: u32,
    pub flags: u32,
    pub preset: u32,
    pub zlib_level: i32,
}

pub const VRC_PNG_OPTIONS_VERSION: u32 = 1;

// ---- tf_file.h --------------------------------------------------------------

/// `enum vrc_tf_format`.
pub type vrc_tf_format = c_uint;
pub const VRC_TF_FORMAT_AUTO: vrc_tf_format = 0;
pub const VRC_TF_FORMAT_VRC_JSON: vrc_tf_format = 1;
pub const VRC_TF_FORMAT_TEXT: vrc_tf_format = 2;
pub const VRC_TF_FORMAT_PARAVIEW: vrc_tf_format = 3;
pub const VRC_TF_FORMAT_SLICER: vrc_tf_format = 4;
pub const VRC_TF_FORMAT_VOREEN: vrc_tf_format = 5;
pub const VRC_TF_FORMAT_INVIWO: vrc_tf_format = 6;
pub const VRC_TF_FORMAT_SLICER_PRESETS: vrc_tf_format = 7;
pub const VRC_TF_FORMAT_SLICER_JSON: vrc_tf_format = 8;
pub const VRC_TF_FORMAT_LAST: vrc_tf_format = 8;

pub const VRC_TF_MAX_FILE_BYTES: u32 = 16 << 20;
pub const VRC_TF_MAX_POINTS: u32 = 65536;

/// Options of `vrc_tf_load` and `vrc_tf_parse`.
#[repr(C)]
#[derive(Debug, Copy, Clone)]
pub struct vrc_tf_load_options {
    pub version: u32,
    pub flags: u32,
    pub format: u32,
    pub entries: u32,
    pub range: [f64; 2],
    pub preset: *const c_char,
}

pub const VRC_TF_LOAD_OPTIONS_VERSION: u32 = 1;

// ---- functions ----------------------------------------------------------------

extern "C" {
    // common.h
    pub fn vrc_free(ptr: *mut c_void);

    // errors.h
    pub fn vrc_result_string(rc: vrc_result) -> *const c_char;
    pub fn vrc_error_message() -> *const c_char;
    pub fn vrc_error_clear();

    // version.h
    pub fn vrc_version(major: *mut c_int, minor: *mut c_int, patch: *mut c_int);
    pub fn vrc_version_string() -> *const c_char;

    // volume.h
    pub fn vrc_volume_desc_init(desc: *mut vrc_volume_desc, version: u32) -> vrc_result;
    pub fn vrc_volume_create(
        out: *mut *mut vrc_volume,
        voxels: *const c_void,
        size_bytes: usize,
        desc: *const vrc_volume_desc,
    ) -> vrc_result;
    pub fn vrc_volume_free(volume: *mut vrc_volume);
    pub fn vrc_volume_dims(volume: *const vrc_volume, dims: *mut i32);
    pub fn vrc_volume_spacing(volume: *const vrc_volume, spacing: *mut f64);
    pub fn vrc_volume_voxel_type(volume: *const vrc_volume) -> u32;
    pub fn vrc_volume_window(volume: *const vrc_volume, window: *mut f64);
    pub fn vrc_volume_voxels(volume: *const vrc_volume) -> *const c_void;
    pub fn vrc_volume_sample(volume: *const vrc_volume, point: *const f64) -> f32;
    pub fn vrc_volume_geometry_init(geometry: *mut vrc_volume_geometry, version: u32) -> vrc_result;
    pub fn vrc_volume_set_geometry(volume: *mut vrc_volume, geometry: *const vrc_volume_geometry) -> vrc_result;
    pub fn vrc_volume_get_geometry(volume: *const vrc_volume, geometry: *mut vrc_volume_geometry) -> vrc_result;
    pub fn vrc_volume_center(volume: *const vrc_volume, center: *mut f64);
    pub fn vrc_volume_kept_bytes(volume: *const vrc_volume) -> u64;
    pub fn vrc_space_name(space: u32) -> *const c_char;
    pub fn vrc_volume_percentiles(
        volume: *const vrc_volume,
        fractions: *const f64,
        n: usize,
        values: *mut f64,
    ) -> vrc_result;

    // camera.h
    pub fn vrc_camera_options_init(opts: *mut vrc_camera_options, version: u32) -> vrc_result;
    pub fn vrc_camera_look_at(
        out: *mut *mut vrc_camera,
        eye: *const f64,
        target: *const f64,
        up: *const f64,
        opts: *const vrc_camera_options,
    ) -> vrc_result;
    pub fn vrc_camera_orbit(
        out: *mut *mut vrc_camera,
        volume: *const vrc_volume,
        azimuth_degrees: f64,
        elevation_degrees: f64,
        zoom: f64,
        opts: *const vrc_camera_options,
    ) -> vrc_result;
    pub fn vrc_camera_free(camera: *mut vrc_camera);
    pub fn vrc_camera_width(camera: *const vrc_camera) -> i32;
    pub fn vrc_camera_height(camera: *const vrc_camera) -> i32;
    pub fn vrc_camera_projection(camera: *const vrc_camera) -> u32;
    pub fn vrc_camera_view_matrix(camera: *const vrc_camera, m: *mut f64);
    pub fn vrc_camera_projection_matrix(camera: *const vrc_camera, near_distance: f64, far_distance: f64, m: *mut f64);
    pub fn vrc_camera_ray(camera: *const vrc_camera, x: f64, y: f64, origin: *mut f64, direction: *mut f64);
    pub fn vrc_camera_eye(camera: *const vrc_camera, eye: *mut f64, forward: *mut f64);
    pub fn vrc_camera_view(
        out: *mut *mut vrc_camera,
        volume: *const vrc_volume,
        view: u32,
        zoom: f64,
        opts: *const vrc_camera_options,
    ) -> vrc_result;
    pub fn vrc_view_name(view: u32) -> *const c_char;
    pub fn vrc_view_from_name(name: *const c_char) -> u32;

    // tf.h
    pub fn vrc_tf_create(out: *mut *mut vrc_tf, rgba: *const f32, entries: usize) -> vrc_result;
    pub fn vrc_tf_from_points(
        out: *mut *mut vrc_tf,
        color_xrgb: *const f32,
        n_color: usize,
        opacity_xa: *const f32,
        n_opacity: usize,
        entries: usize,
    ) -> vrc_result;
    pub fn vrc_tf_free(tf: *mut vrc_tf);
    pub fn vrc_tf_entries(tf: *const vrc_tf) -> usize;
    pub fn vrc_tf_table(tf: *const vrc_tf) -> *const f32;
    pub fn vrc_tf_lookup(tf: *const vrc_tf, index: usize, step: f64, rgba: *mut f32) -> vrc_result;
    pub fn vrc_tf_domain(tf: *const vrc_tf, range: *mut f64) -> u32;
    pub fn vrc_tf_with_domain(out: *mut *mut vrc_tf, tf: *const vrc_tf, domain: u32, range: *const f64) -> vrc_result;

    // shading.h
    pub fn vrc_shading_init(shading: *mut vrc_shading, version: u32) -> vrc_result;

    // image.h
    pub fn vrc_image_create(out: *mut *mut vrc_image, width: i32, height: i32) -> vrc_result;
    pub fn vrc_image_free(image: *mut vrc_image);
    pub fn vrc_image_width(image: *const vrc_image) -> i32;
    pub fn vrc_image_height(image: *const vrc_image) -> i32;
    pub fn vrc_image_data(image: *mut vrc_image) -> *mut f32;
    pub fn vrc_image_data_const(image: *const vrc_image) -> *const f32;
    pub fn vrc_image_clear(image: *mut vrc_image, rgba: *const f32);
    pub fn vrc_image_to_rgba8(
        image: *const vrc_image,
        buffer: *mut u8,
        capacity: usize,
        background: *const f32,
    ) -> vrc_result;
    pub fn vrc_image_write_png(image: *const vrc_image, path: *const c_char, background: *const f32) -> vrc_result;
    pub fn vrc_png_options_init(opts: *mut vrc_png_options, version: u32) -> vrc_result;
    pub fn vrc_image_encode_png(
        image: *const vrc_image,
        background: *const f32,
        opts: *const vrc_png_options,
        buffer: *mut u8,
        capacity: usize,
        size: *mut usize,
    ) -> vrc_result;
    pub fn vrc_image_encode_png_alloc(
        image: *const vrc_image,
        background: *const f32,
        opts: *const vrc_png_options,
        out: *mut *mut u8,
        size: *mut usize,
    ) -> vrc_result;

    // cache.h
    pub fn vrc_build_options_init(opts: *mut vrc_build_options, version: u32) -> vrc_result;
    pub fn vrc_cache_build(
        out: *mut *mut vrc_cache,
        volume: *const vrc_volume,
        camera: *const vrc_camera,
        opts: *const vrc_build_options,
    ) -> vrc_result;
    pub fn vrc_cache_free(cache: *mut vrc_cache);
    pub fn vrc_cache_width(cache: *const vrc_cache) -> i32;
    pub fn vrc_cache_height(cache: *const vrc_cache) -> i32;
    pub fn vrc_cache_get_stats(stats: *mut vrc_cache_stats, cache: *const vrc_cache) -> vrc_result;
    pub fn vrc_cache_record_bytes(cache: *const vrc_cache) -> u32;
    pub fn vrc_jitter_fraction(seed: u32, px: i32, py: i32) -> f64;
    pub fn vrc_cache_jitter_seed(cache: *const vrc_cache) -> u32;
    pub fn vrc_cache_read_ray(
        cache: *const vrc_cache,
        x: i32,
        y: i32,
        index: *mut u32,
        density: *mut u8,
        record: *mut u8,
        capacity: usize,
        count: *mut usize,
    ) -> vrc_result;
    pub fn vrc_cache_read_ray16(
        cache: *const vrc_cache,
        x: i32,
        y: i32,
        index: *mut u32,
        density: *mut u16,
        record: *mut u8,
        capacity: usize,
        count: *mut usize,
    ) -> vrc_result;
    pub fn vrc_volume_default_density_bits(volume: *const vrc_volume) -> u32;

    // composite.h
    pub fn vrc_composite_options_init(opts: *mut vrc_composite_options, version: u32) -> vrc_result;
    pub fn vrc_composite(
        image: *mut vrc_image,
        cache: *const vrc_cache,
        tf: *const vrc_tf,
        opts: *const vrc_composite_options,
    ) -> vrc_result;
    pub fn vrc_composite_count_samples(
        samples: *mut u64,
        cache: *const vrc_cache,
        tf: *const vrc_tf,
        opts: *const vrc_composite_options,
    ) -> vrc_result;
    pub fn vrc_cache_stream_bytes(cache: *const vrc_cache, per_sample: *mut f64, per_ray: *mut f64);
    pub fn vrc_composite_count_bytes(
        bytes: *mut u64,
        cache: *const vrc_cache,
        tf: *const vrc_tf,
        opts: *const vrc_composite_options,
    ) -> vrc_result;
    // progressive.h
    pub fn vrc_composite_state_create(
        out: *mut *mut vrc_composite_state,
        cache: *const vrc_cache,
        opts: *const vrc_composite_options,
    ) -> vrc_result;
    pub fn vrc_composite_state_update(
        state: *mut vrc_composite_state,
        image: *mut vrc_image,
        tf: *const vrc_tf,
        changed: *mut u64,
    ) -> vrc_result;
    pub fn vrc_composite_state_update_coarse(
        state: *mut vrc_composite_state,
        image: *mut vrc_image,
        tf: *const vrc_tf,
        k: i32,
        changed: *mut u64,
    ) -> vrc_result;
    pub fn vrc_composite_state_reset(state: *mut vrc_composite_state);
    pub fn vrc_composite_state_free(state: *mut vrc_composite_state);
    pub fn vrc_composite_coarse(
        image: *mut vrc_image,
        cache: *const vrc_cache,
        tf: *const vrc_tf,
        k: i32,
        opts: *const vrc_composite_options,
    ) -> vrc_result;
    pub fn vrc_composite_refine(
        image: *mut vrc_image,
        cache: *const vrc_cache,
        tf: *const vrc_tf,
        k: i32,
        opts: *const vrc_composite_options,
    ) -> vrc_result;
    pub fn vrc_cache_build_coarse(
        out: *mut *mut vrc_cache,
        volume: *const vrc_volume,
        camera: *const vrc_camera,
        k: i32,
        opts: *const vrc_build_options,
    ) -> vrc_result;
    pub fn vrc_composite_coarse_view(
        image: *mut vrc_image,
        coarse: *const vrc_cache,
        tf: *const vrc_tf,
        k: i32,
        opts: *const vrc_composite_options,
    ) -> vrc_result;
    pub fn vrc_composite_coarse_grid(
        grid: *mut vrc_image,
        cache: *const vrc_cache,
        tf: *const vrc_tf,
        k: i32,
        opts: *const vrc_composite_options,
    ) -> vrc_result;
    pub fn vrc_render_direct(
        image: *mut vrc_image,
        volume: *const vrc_volume,
        camera: *const vrc_camera,
        tf: *const vrc_tf,
        build_opts: *const vrc_build_options,
        opts: *const vrc_composite_options,
    ) -> vrc_result;

    // phantom.h
    pub fn vrc_volume_create_phantom(out: *mut *mut vrc_volume, phantom: u32, size: i32, voxel_type: u32)
        -> vrc_result;

    // volume_file.h
    pub fn vrc_volume_load_options_init(opts: *mut vrc_volume_load_options, version: u32) -> vrc_result;
    pub fn vrc_volume_load(
        out: *mut *mut vrc_volume,
        path: *const c_char,
        opts: *const vrc_volume_load_options,
    ) -> vrc_result;
    pub fn vrc_volume_load_memory(
        out: *mut *mut vrc_volume,
        data: *const c_void,
        size: usize,
        opts: *const vrc_volume_load_options,
    ) -> vrc_result;
    pub fn vrc_file_voxel_type_name(type_: u32) -> *const c_char;
    pub fn vrc_file_voxel_type_from_name(name: *const c_char) -> u32;
    pub fn vrc_volume_load_warning() -> *const c_char;

    // cache_file.h
    pub fn vrc_cache_save_options_init(opts: *mut vrc_cache_save_options, version: u32) -> vrc_result;
    pub fn vrc_cache_load_options_init(opts: *mut vrc_cache_load_options, version: u32) -> vrc_result;
    pub fn vrc_cache_save(
        cache: *const vrc_cache,
        path: *const c_char,
        opts: *const vrc_cache_save_options,
    ) -> vrc_result;
    pub fn vrc_cache_load(
        out: *mut *mut vrc_cache,
        path: *const c_char,
        opts: *const vrc_cache_load_options,
    ) -> vrc_result;
    pub fn vrc_cache_load_memory(
        out: *mut *mut vrc_cache,
        data: *const c_void,
        size: usize,
        opts: *const vrc_cache_load_options,
    ) -> vrc_result;

    // exr.h
    pub fn vrc_exr_options_init(opts: *mut vrc_exr_options, version: u32) -> vrc_result;
    pub fn vrc_image_write_exr(
        image: *const vrc_image,
        path: *const c_char,
        opts: *const vrc_exr_options,
    ) -> vrc_result;
    pub fn vrc_export_deep_exr(
        cache: *const vrc_cache,
        tf: *const vrc_tf,
        path: *const c_char,
        opts: *const vrc_composite_options,
    ) -> vrc_result;

    // tf_file.h
    pub fn vrc_tf_load_options_init(opts: *mut vrc_tf_load_options, version: u32) -> vrc_result;
    pub fn vrc_tf_load(out: *mut *mut vrc_tf, path: *const c_char, opts: *const vrc_tf_load_options) -> vrc_result;
    pub fn vrc_tf_parse(
        out: *mut *mut vrc_tf,
        text: *const c_char,
        len: usize,
        format: u32,
        opts: *const vrc_tf_load_options,
    ) -> vrc_result;
    pub fn vrc_tf_preset(out: *mut *mut vrc_tf, name: *const c_char) -> vrc_result;
    pub fn vrc_tf_preset_name(i: usize) -> *const c_char;
    pub fn vrc_tf_preset_text(i: usize) -> *const c_char;

    // host.h
    pub fn vrc_camera_matrix_options_init(opts: *mut vrc_camera_matrix_options, version: u32) -> vrc_result;
    pub fn vrc_camera_from_matrices(
        out: *mut *mut vrc_camera,
        view: *const f64,
        projection: *const f64,
        width: i32,
        height: i32,
        opts: *const vrc_camera_matrix_options,
    ) -> vrc_result;
    pub fn vrc_camera_has_matrices(camera: *const vrc_camera) -> c_int;
    pub fn vrc_volume_set_model_matrix(volume: *mut vrc_volume, model: *const f64) -> vrc_result;
    pub fn vrc_cache_pick(
        cache: *const vrc_cache,
        tf: *const vrc_tf,
        x: i32,
        y: i32,
        opts: *const vrc_composite_options,
        pick: *mut vrc_pick,
    ) -> vrc_result;
    pub fn vrc_host_buffer_init(buffer: *mut vrc_host_buffer, version: u32) -> vrc_result;
    pub fn vrc_composite_to_buffer(
        buffer: *const vrc_host_buffer,
        cache: *const vrc_cache,
        tf: *const vrc_tf,
        opts: *const vrc_composite_options,
    ) -> vrc_result;

    // distributed.h
    pub fn vrc_camera_crop(out: *mut *mut vrc_camera, camera: *const vrc_camera, rect: *const i32) -> vrc_result;
    pub fn vrc_camera_crop_rect(camera: *const vrc_camera, rect: *mut i32, full: *mut i32) -> c_int;
    pub fn vrc_volume_region_init(region: *mut vrc_volume_region, version: u32) -> vrc_result;
    pub fn vrc_volume_set_region(volume: *mut vrc_volume, region: *const vrc_volume_region) -> vrc_result;
    pub fn vrc_brick_entry(
        entry: *mut f64,
        stride: i32,
        brick: *const vrc_volume,
        camera: *const vrc_camera,
        opts: *const vrc_build_options,
    ) -> vrc_result;
    pub fn vrc_partials_merge(
        out: *mut vrc_image,
        partials: *const *const vrc_image,
        entries: *const *const f64,
        n: usize,
        background: *const f32,
    ) -> vrc_result;
}

// ---- gradient.h -------------------------------------------------------------

pub const VRC_BUILD_GRADIENT_MAGNITUDE: u32 = 16;
pub const VRC_GRADIENT_OPACITY_MAX_POINTS: u32 = 4096;
pub const VRC_TF2D_MAX_WIDGETS: u32 = 64;

/// `enum vrc_tf2d_widget_kind`.
pub type vrc_tf2d_widget_kind = c_uint;
pub const VRC_TF2D_RECTANGLE: vrc_tf2d_widget_kind = 1;
pub const VRC_TF2D_TRIANGLE: vrc_tf2d_widget_kind = 2;

/// A 2D transfer function (opaque).
#[repr(C)]
#[derive(Debug)]
pub struct vrc_tf2d {
    _unused: [u8; 0],
    _marker: ::std::marker::PhantomData<(*mut u8, ::std::marker::PhantomPinned)>,
}

/// One widget of a 2D TF.
#[repr(C)]
#[derive(Debug, Copy, Clone)]
pub struct vrc_tf2d_widget {
    pub kind: u32,
    pub reserved: u32,
    pub density: [f64; 2],
    pub magnitude: [f64; 2],
    pub rgba: [f32; 4],
    pub falloff: f32,
    pub reserved2: f32,
}

/// The axes of a 2D TF's table.
#[repr(C)]
#[derive(Debug, Copy, Clone)]
pub struct vrc_tf2d_axes {
    pub domain: u32,
    pub density_bins: u32,
    pub magnitude_bins: u32,
    pub reserved: u32,
    pub density_range: [f64; 2],
    pub magnitude_max: f64,
}

extern "C" {
    pub fn vrc_volume_gradient_max(volume: *const vrc_volume, gmax: *mut f64) -> vrc_result;
    pub fn vrc_volume_set_gradient_max(volume: *mut vrc_volume, gmax: f64) -> vrc_result;
    pub fn vrc_composite_path() -> *const c_char;
    pub fn vrc_default_threads() -> i32;
    pub fn vrc_cache_gradient_max(cache: *const vrc_cache, gmax: *mut f64) -> vrc_result;
    pub fn vrc_cache_read_ray_gm(
        cache: *const vrc_cache,
        x: i32,
        y: i32,
        index: *mut u32,
        density: *mut u16,
        record: *mut u8,
        gmag: *mut u8,
        capacity: usize,
        count: *mut usize,
    ) -> vrc_result;
    pub fn vrc_tf_with_gradient_opacity(
        out: *mut *mut vrc_tf,
        tf: *const vrc_tf,
        points_xa: *const f32,
        n: usize,
    ) -> vrc_result;
    pub fn vrc_tf_gradient_opacity(tf: *const vrc_tf, points_xa: *mut *const f32) -> usize;
    pub fn vrc_tf2d_from_widgets(
        out: *mut *mut vrc_tf2d,
        axes: *const vrc_tf2d_axes,
        widgets: *const vrc_tf2d_widget,
        n: usize,
    ) -> vrc_result;
    pub fn vrc_tf2d_parse(out: *mut *mut vrc_tf2d, text: *const c_char, len: usize) -> vrc_result;
    pub fn vrc_tf2d_load(out: *mut *mut vrc_tf2d, path: *const c_char) -> vrc_result;
    pub fn vrc_tf2d_free(tf: *mut vrc_tf2d);
    pub fn vrc_tf2d_table(tf: *const vrc_tf2d, axes: *mut vrc_tf2d_axes) -> *const f32;
    pub fn vrc_composite_tf2d(
        image: *mut vrc_image,
        cache: *const vrc_cache,
        tf: *const vrc_tf2d,
        opts: *const vrc_composite_options,
    ) -> vrc_result;
    pub fn vrc_render_direct_tf2d(
        image: *mut vrc_image,
        volume: *const vrc_volume,
        camera: *const vrc_camera,
        tf: *const vrc_tf2d,
        build_opts: *const vrc_build_options,
        opts: *const vrc_composite_options,
    ) -> vrc_result;
}
