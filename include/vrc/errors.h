/* vrc/errors.h - status codes and the per-thread error message. */
#ifndef VRC_ERRORS_H
#define VRC_ERRORS_H

#include "common.h"

VRC_BEGIN_DECLS

/* Getters. A function that reads a property of a handle and returns it
 * (rather than a vrc_result) accepts a NULL handle: it then returns 0,
 * 0.0 or NULL, fills its output arrays with zeros, and changes nothing
 * else. Output arrays themselves must be valid unless the getter says
 * otherwise. This holds for every getter of every header; each says what
 * it gives for NULL. Calls that return a vrc_result refuse a NULL handle
 * with VRC_EINVAL. */

/** Status codes. Success is 0, failures are negative. New codes are only
 *  ever added; a caller should treat an unknown negative code as failure. */
typedef enum vrc_status {
    VRC_OK           = 0,   /**< success */
    VRC_EINVAL       = -1,  /**< an argument is invalid (NULL, out of range) */
    VRC_ENOMEM       = -2,  /**< out of memory */
    VRC_ELIMIT       = -3,  /**< a size exceeds a documented limit */
    VRC_EIO          = -4,  /**< a file could not be opened, read or written */
    VRC_EFORMAT      = -5,  /**< a file or buffer is malformed or corrupt */
    VRC_EUNSUPPORTED = -6,  /**< valid, but not supported by this build */
    VRC_EVERSION     = -7,  /**< an options struct or file is of a newer version */
    VRC_ECANCELLED   = -8,  /**< a progress callback asked to stop */
    VRC_EBUFS        = -9,  /**< an output buffer is too small */
    VRC_EMISMATCH    = -10, /**< objects do not fit together (e.g. image size) */
    VRC_EINTERNAL    = -11  /**< a bug in vrc; please report it */
} vrc_status;

/** A static, human-readable name for a status code ("VRC_EINVAL: invalid
 *  argument"). Never NULL; unknown codes give "unknown status".
 *  Threading: any thread. */
VRC_API const char *vrc_result_string(vrc_result rc);

/** The detailed message of the last failure on the calling thread, or ""
 *  when the last call on this thread succeeded or none failed yet. The
 *  string is owned by the library and valid until the next vrc call on the
 *  same thread.
 *  Threading: per thread; each thread sees only its own failures. */
VRC_API const char *vrc_error_message(void);

/** Forget the calling thread's last error message.
 *  Threading: per thread. */
VRC_API void vrc_error_clear(void);

VRC_END_DECLS

#endif /* VRC_ERRORS_H */
