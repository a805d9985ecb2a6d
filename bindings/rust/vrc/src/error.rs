//! Errors: the status code of the C call and the library's message.

use std::ffi::CStr;
use std::fmt;

use vrc_sys as sys;

/// The status code of a failed call (`vrc_status` in vrc/errors.h).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ErrorCode {
    /// `VRC_EINVAL`: an argument is invalid (out of range, mismatched).
    InvalidArgument,
    /// `VRC_ENOMEM`: out of memory.
    OutOfMemory,
    /// `VRC_ELIMIT`: a size exceeds a documented limit.
    Limit,
    /// `VRC_EIO`: a file could not be opened, read or written.
    Io,
    /// `VRC_EFORMAT`: a file or buffer is malformed or corrupt.
    Format,
    /// `VRC_EUNSUPPORTED`: valid, but not supported by this build.
    Unsupported,
    /// `VRC_EVERSION`: an options struct or file is of a newer version.
    Version,
    /// `VRC_ECANCELLED`: a progress callback asked to stop (or panicked).
    Cancelled,
    /// `VRC_EBUFS`: an output buffer is too small.
    BufferTooSmall,
    /// `VRC_EMISMATCH`: objects do not fit together (e.g. image size).
    Mismatch,
    /// `VRC_EINTERNAL`: a bug in vrc.
    Internal,
    /// A code this binding does not know (from a newer library).
    Other(i32),
}

impl ErrorCode {
    /// The code for a C status value.
    pub fn from_raw(rc: i32) -> ErrorCode {
        match rc {
            sys::VRC_EINVAL => ErrorCode::InvalidArgument,
            sys::VRC_ENOMEM => ErrorCode::OutOfMemory,
            sys::VRC_ELIMIT => ErrorCode::Limit,
            sys::VRC_EIO => ErrorCode::Io,
            sys::VRC_EFORMAT => ErrorCode::Format,
            sys::VRC_EUNSUPPORTED => ErrorCode::Unsupported,
            sys::VRC_EVERSION => ErrorCode::Version,
            sys::VRC_ECANCELLED => ErrorCode::Cancelled,
            sys::VRC_EBUFS => ErrorCode::BufferTooSmall,
            sys::VRC_EMISMATCH => ErrorCode::Mismatch,
            sys::VRC_EINTERNAL => ErrorCode::Internal,
            other => ErrorCode::Other(other),
        }
    }

    /// The C status value.
    pub fn raw(self) -> i32 {
        match self {
            ErrorCode::InvalidArgument => sys::VRC_EINVAL,
            ErrorCode::OutOfMemory => sys::VRC_ENOMEM,
            ErrorCode::Limit => sys::VRC_ELIMIT,
            ErrorCode::Io => sys::VRC_EIO,
            ErrorCode::Format => sys::VRC_EFORMAT,
            ErrorCode::Unsupported => sys::VRC_EUNSUPPORTED,
            ErrorCode::Version => sys::VRC_EVERSION,
            ErrorCode::Cancelled => sys::VRC_ECANCELLED,
            ErrorCode::BufferTooSmall => sys::VRC_EBUFS,
            ErrorCode::Mismatch => sys::VRC_EMISMATCH,
            ErrorCode::Internal => sys::VRC_EINTERNAL,
            ErrorCode::Other(rc) => rc,
        }
    }

    /// The library's static name of the code, e.g.
    /// `"VRC_EINVAL: invalid argument"` (`vrc_result_string`).
    pub fn name(self) -> &'static str {
        // SAFETY: vrc_result_string returns a static string, never NULL.
        let s = unsafe { CStr::from_ptr(sys::vrc_result_string(self.raw())) };
        s.to_str().unwrap_or("unknown status")
    }
}

/// A failed vrc call: its [`ErrorCode`] and the detailed message the
/// library recorded for it (`vrc_error_message`), which names the argument,
/// file or key at fault.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Error {
    code: ErrorCode,
    message: String,
}

/// `Result<T, vrc::Error>`.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// An error with the given code and message.
    pub fn new(code: ErrorCode, message: impl Into<String>) -> Error {
        Error { code, message: message.into() }
    }

    /// The error of a C call that returned `rc`, with this thread's last
    /// message (or the code's name when the library left none).
    pub(crate) fn from_last(rc: i32) -> Error {
        // SAFETY: the message is a NUL-terminated string owned by the
        // library, valid until the next vrc call on this thread; copied now.
        let msg = unsafe {
            let p = sys::vrc_error_message();
            if p.is_null() {
                String::new()
            } else {
                CStr::from_ptr(p).to_string_lossy().into_owned()
            }
        };
        let code = ErrorCode::from_raw(rc);
        let message = if msg.is_empty() { code.name().to_string() } else { msg };
        Error { code, message }
    }

    pub(crate) fn invalid(message: impl Into<String>) -> Error {
        Error::new(ErrorCode::InvalidArgument, message)
    }

    /// The status code.
    pub fn code(&self) -> ErrorCode {
        self.code
    }

    /// The detailed message.
    pub fn message(&self) -> &str {
        &self.message
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} ({})", self.message, self.code.name())
    }
}

impl std::error::Error for Error {}

/// `Ok(())` for VRC_OK, else the error with this thread's message.
pub(crate) fn check(rc: i32) -> Result<()> {
    if rc == sys::VRC_OK {
        Ok(())
    } else {
        Err(Error::from_last(rc))
    }
}
