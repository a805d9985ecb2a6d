"""Exceptions: one class per vrc status code, all derived from VrcError.

Every failing C call goes through :func:`check`, which raises the class of
the status with the library's detailed message (``vrc_error_message()``,
read on the same thread right after the call). Each class also derives from
the closest built-in exception, so ``except ValueError`` catches an invalid
argument and ``except OSError`` a file that cannot be read.
"""

from ._lib import ffi, lib


class VrcError(Exception):
    """A vrc call failed. ``status`` is the (negative) vrc_result code,
    ``name`` its static name and ``message`` the library's detailed text."""

    status = None

    def __init__(self, status, message="", name=None):
        self.status = status
        self.message = message
        self.name = name if name is not None else _result_string(status)
        Exception.__init__(self, message or self.name)

    def __str__(self):
        if self.message:
            return "%s (%s)" % (self.message, self.name)
        return self.name

    def __reduce__(self):
        return (type(self), (self.status, self.message, self.name))


class InvalidArgument(VrcError, ValueError):
    """VRC_EINVAL: an argument is invalid (NULL, out of range)."""


class OutOfMemory(VrcError, MemoryError):
    """VRC_ENOMEM."""


class LimitExceeded(VrcError, ValueError):
    """VRC_ELIMIT: a size exceeds a documented limit."""


class VrcIOError(VrcError, OSError):
    """VRC_EIO: a file could not be opened, read or written."""

    def __init__(self, status, message="", name=None):
        VrcError.__init__(self, status, message, name)

    def __str__(self):
        return VrcError.__str__(self)


class FormatError(VrcError, ValueError):
    """VRC_EFORMAT: a file or buffer is malformed or corrupt."""


class Unsupported(VrcError, NotImplementedError):
    """VRC_EUNSUPPORTED: valid, but not supported by this build."""


class VersionError(VrcError):
    """VRC_EVERSION: an options struct or file is of a newer version."""


class Cancelled(VrcError):
    """VRC_ECANCELLED: a progress callback asked to stop."""


class BufferTooSmall(VrcError, ValueError):
    """VRC_EBUFS: an output buffer is too small."""


class Mismatch(VrcError, ValueError):
    """VRC_EMISMATCH: objects do not fit together (e.g. image size)."""


class InternalError(VrcError, RuntimeError):
    """VRC_EINTERNAL: a bug in vrc."""


_CLASSES = {
    lib.VRC_EINVAL: InvalidArgument,
    lib.VRC_ENOMEM: OutOfMemory,
    lib.VRC_ELIMIT: LimitExceeded,
    lib.VRC_EIO: VrcIOError,
    lib.VRC_EFORMAT: FormatError,
    lib.VRC_EUNSUPPORTED: Unsupported,
    lib.VRC_EVERSION: VersionError,
    lib.VRC_ECANCELLED: Cancelled,
    lib.VRC_EBUFS: BufferTooSmall,
    lib.VRC_EMISMATCH: Mismatch,
    lib.VRC_EINTERNAL: InternalError,
}


def _result_string(rc):
    return ffi.string(lib.vrc_result_string(rc)).decode("utf-8", "replace")


def error_class(rc):
    """The exception class of status `rc` (VrcError for unknown codes)."""
    return _CLASSES.get(rc, VrcError)


def check(rc):
    """Return `rc` when it is not negative, else raise its exception class
    with the calling thread's vrc_error_message()."""
    if rc >= 0:
        return rc
    message = ffi.string(lib.vrc_error_message()).decode("utf-8", "replace")
    raise error_class(rc)(rc, message)
