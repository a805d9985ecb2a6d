//! Transfer functions: density -> colour and opacity.

use std::ffi::CStr;
use std::fmt;
use std::mem::MaybeUninit;
use std::path::Path;
use std::ptr::{self, NonNull};

use vrc_sys as sys;

use crate::error::{check, Error, ErrorCode, Result};
use crate::path_to_cstring;

/// A transfer function (`vrc_tf`): a table of straight RGBA entries evenly
/// spaced over densities [0, 1], opacity per unit length (one voxel of the
/// smallest spacing). Immutable once created: `Send` and `Sync`.
pub struct TransferFunction {
    raw: NonNull<sys::vrc_tf>,
}

// SAFETY: vrc/tf.h: "immutable once created; may be read from many threads".
unsafe impl Send for TransferFunction {}
unsafe impl Sync for TransferFunction {}

impl Drop for TransferFunction {
    fn drop(&mut self) {
        // SAFETY: we own the handle.
        unsafe { sys::vrc_tf_free(self.raw.as_ptr()) }
    }
}

impl fmt::Debug for TransferFunction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("TransferFunction").field("entries", &self.entries()).field("domain", &self.domain()).finish()
    }
}

/// Formats of transfer-function files (`vrc_tf_format`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[allow(missing_docs)]
pub enum TfFormat {
    /// Detect from the extension and content.
    Auto,
    VrcJson,
    Text,
    ParaView,
    Slicer,
    Voreen,
    Inviwo,
    /// Slicer's `presets.xml` (MRML VolumeProperty elements).
    SlicerPresets,
    /// Slicer's `.vp.json`.
    SlicerJson,
}

/// Where a TF's table lies on the volume's values (`vrc_tf_domain_kind`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TfDomain {
    /// The table spans the volume's window (densities 0..1).
    Relative,
    /// The table spans voxel values `[lo, hi]`.
    Voxel([f64; 2]),
}

impl TfFormat {
    fn raw(self) -> u32 {
        match self {
            TfFormat::Auto => sys::VRC_TF_FORMAT_AUTO,
            TfFormat::VrcJson => sys::VRC_TF_FORMAT_VRC_JSON,
            TfFormat::Text => sys::VRC_TF_FORMAT_TEXT,
            TfFormat::ParaView => sys::VRC_TF_FORMAT_PARAVIEW,
            TfFormat::Slicer => sys::VRC_TF_FORMAT_SLICER,
            TfFormat::Voreen => sys::VRC_TF_FORMAT_VOREEN,
            TfFormat::Inviwo => sys::VRC_TF_FORMAT_INVIWO,
            TfFormat::SlicerPresets => sys::VRC_TF_FORMAT_SLICER_PRESETS,
            TfFormat::SlicerJson => sys::VRC_TF_FORMAT_SLICER_JSON,
        }
    }
}

/// Options of [`TransferFunction::load`] and [`TransferFunction::parse`].
#[derive(Clone, Debug, PartialEq, Default)]
pub struct TfLoadOptions {
    /// Table entries, 2..=65536; 0 = 256.
    pub entries: u32,
    /// The x interval of the file the table spans; `None` = the format's
    /// default.
    pub range: Option<[f64; 2]>,
    /// The name of the preset to use from a file that holds several
    /// (ParaView lists, Slicer presets.xml); `None` = the first. A name not
    /// there is an `InvalidArgument` error listing the names.
    pub preset: Option<String>,
}

impl TransferFunction {
    pub(crate) fn from_out(out: *mut sys::vrc_tf) -> Result<TransferFunction> {
        NonNull::new(out)
            .map(|raw| TransferFunction { raw })
            .ok_or_else(|| Error::new(ErrorCode::Internal, "vrc returned success but no transfer function"))
    }

    /// A table from RGBA entries (copied; 2..=65536 entries, values in
    /// [0, 1]). Errors: `InvalidArgument`.
    pub fn from_table(rgba: &[[f32; 4]]) -> Result<TransferFunction> {
        let mut out = ptr::null_mut();
        // SAFETY: 4 * len floats, contiguous ([f32; 4] has no padding).
        check(unsafe { sys::vrc_tf_create(&mut out, rgba.as_ptr().cast(), rgba.len()) })?;
        TransferFunction::from_out(out)
    }

    /// A table from piecewise-linear control points: colour points
    /// `[x, r, g, b]` (may be empty: white), opacity points `[x, a]` (may
    /// be empty: opaque), x in [0, 1] non-decreasing; `entries` 0 = 256.
    pub fn from_points(color: &[[f32; 4]], opacity: &[[f32; 2]], entries: usize) -> Result<TransferFunction> {
        let mut out = ptr::null_mut();
        let cp = if color.is_empty() { ptr::null() } else { color.as_ptr().cast() };
        let op = if opacity.is_empty() { ptr::null() } else { opacity.as_ptr().cast() };
        // SAFETY: the point arrays are contiguous floats of the given counts.
        check(unsafe { sys::vrc_tf_from_points(&mut out, cp, color.len(), op, opacity.len(), entries) })?;
        TransferFunction::from_out(out)
    }

    /// Loads a transfer-function file (see vrc/tf_file.h for the formats).
    pub fn load(path: impl AsRef<Path>, format: TfFormat, opts: &TfLoadOptions) -> Result<TransferFunction> {
        let path = path_to_cstring(path.as_ref())?;
        let (mut o, _preset) = tf_load_options(opts)?;
        o.format = format.raw();
        let mut out = ptr::null_mut();
        // SAFETY: path and options outlive the call.
        check(unsafe { sys::vrc_tf_load(&mut out, path.as_ptr(), &o) })?;
        TransferFunction::from_out(out)
    }

    /// Parses transfer-function text in the given format (`Auto` detects).
    pub fn parse(text: &str, format: TfFormat, opts: &TfLoadOptions) -> Result<TransferFunction> {
        let (o, _preset) = tf_load_options(opts)?;
        let mut out = ptr::null_mut();
        // SAFETY: text is borrowed for the call with its length.
        check(unsafe { sys::vrc_tf_parse(&mut out, text.as_ptr().cast(), text.len(), format.raw(), &o) })?;
        TransferFunction::from_out(out)
    }

    /// A built-in preset by name (see [`TransferFunction::preset_names`]).
    pub fn preset(name: &str) -> Result<TransferFunction> {
        let name = std::ffi::CString::new(name).map_err(|_| Error::invalid("preset name contains a NUL byte"))?;
        let mut out = ptr::null_mut();
        // SAFETY: name outlives the call.
        check(unsafe { sys::vrc_tf_preset(&mut out, name.as_ptr()) })?;
        TransferFunction::from_out(out)
    }

    /// The names of the built-in presets.
    pub fn preset_names() -> Vec<&'static str> {
        let mut names = Vec::new();
        for i in 0.. {
            // SAFETY: returns a static string, or NULL past the end.
            let p = unsafe { sys::vrc_tf_preset_name(i) };
            if p.is_null() {
                break;
            }
            // SAFETY: static NUL-terminated string.
            names.push(unsafe { CStr::from_ptr(p) }.to_str().unwrap_or(""));
        }
        names
    }

    /// The raw handle, for calls into vrc-sys; stays owned by `self`.
    pub fn as_ptr(&self) -> *const sys::vrc_tf {
        self.raw.as_ptr()
    }

    /// Number of entries.
    pub fn entries(&self) -> usize {
        // SAFETY: valid handle.
        unsafe { sys::vrc_tf_entries(self.raw.as_ptr()) }
    }

    /// The table: straight RGBA, opacity per unit length.
    pub fn table(&self) -> &[[f32; 4]] {
        // SAFETY: 4 * entries floats that live as long as the TF.
        unsafe { std::slice::from_raw_parts(sys::vrc_tf_table(self.raw.as_ptr()).cast(), self.entries()) }
    }

    /// The TF's domain (`vrc_tf_domain`).
    pub fn domain(&self) -> TfDomain {
        let mut r = [0.0f64; 2];
        // SAFETY: valid handle, 2 doubles out.
        let kind = unsafe { sys::vrc_tf_domain(self.raw.as_ptr(), r.as_mut_ptr()) };
        if kind == sys::VRC_TF_DOMAIN_VOXEL {
            TfDomain::Voxel(r)
        } else {
            TfDomain::Relative
        }
    }

    /// A new TF with this table placed by `domain` (`vrc_tf_with_domain`):
    /// `TfDomain::Voxel([lo, hi])` spans voxel values lo..hi (the CLI's
    /// `--tf-range`), `TfDomain::Relative` the window. Errors:
    /// `InvalidArgument` (an empty or non-finite range).
    pub fn with_domain(&self, domain: TfDomain) -> Result<TransferFunction> {
        let mut out = ptr::null_mut();
        let (kind, range) = match domain {
            TfDomain::Relative => (sys::VRC_TF_DOMAIN_RELATIVE, [0.0, 1.0]),
            TfDomain::Voxel(r) => (sys::VRC_TF_DOMAIN_VOXEL, r),
        };
        // SAFETY: valid handle; range is 2 doubles for the call.
        check(unsafe { sys::vrc_tf_with_domain(&mut out, self.raw.as_ptr(), kind, range.as_ptr()) })?;
        TransferFunction::from_out(out)
    }

    /// Entry `index` with its opacity corrected for a step of `step` units
    /// (a' = 1 - (1 - a)^step). Errors: `InvalidArgument`.
    pub fn lookup(&self, index: usize, step: f64) -> Result<[f32; 4]> {
        let mut rgba = [0.0f32; 4];
        // SAFETY: 4 floats out.
        check(unsafe { sys::vrc_tf_lookup(self.raw.as_ptr(), index, step, rgba.as_mut_ptr()) })?;
        Ok(rgba)
    }
}

fn tf_load_options(opts: &TfLoadOptions) -> Result<(sys::vrc_tf_load_options, Option<std::ffi::CString>)> {
    let mut o = MaybeUninit::<sys::vrc_tf_load_options>::uninit();
    // SAFETY: init fills the whole struct.
    check(unsafe { sys::vrc_tf_load_options_init(o.as_mut_ptr(), sys::VRC_TF_LOAD_OPTIONS_VERSION) })?;
    let mut o = unsafe { o.assume_init() };
    o.entries = opts.entries;
    o.range = opts.range.unwrap_or([0.0, 0.0]);
    let preset = match &opts.preset {
        Some(p) => Some(std::ffi::CString::new(p.as_str()).map_err(|_| Error::invalid("preset contains a NUL byte"))?),
        None => None,
    };
    o.preset = preset.as_ref().map_or(ptr::null(), |c| c.as_ptr());
    Ok((o, preset))
}
