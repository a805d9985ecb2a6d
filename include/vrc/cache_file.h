/* vrc/cache_file.h - saving a built cache to a file and loading it back.
 *
 * The format (doc/cache-format.md) is little-endian, versioned and
 * checksummed (CRC-32 of the header and of every section), with each
 * array in its own 64-byte-aligned section so that a loaded file can be
 * memory-mapped and composited in place. A loaded cache composites to the
 * same image, bit for bit, as the cache that was saved.
 *
 * Loading never trusts a size, an offset or a count it has not checked:
 * a truncated, corrupt or inconsistent file is refused with VRC_EFORMAT,
 * and one that needs a newer vrc with VRC_EVERSION, before anything
 * reaches vrc_composite. */
#ifndef VRC_CACHE_FILE_H
#define VRC_CACHE_FILE_H

#include "common.h"
#include "cache.h"

VRC_BEGIN_DECLS

/** The cache file format version this library writes (and the newest it
 *  reads; format 1 files of vrc 0.1 still load, with window [0, 1], and
 *  format 2 files too; their PACKED streams are packed anew on load). */
#define VRC_CACHE_FILE_VERSION 3

/** Options of vrc_cache_save. NULL options mean all defaults. */
typedef struct vrc_cache_save_options {
    uint32_t version; /**< VRC_CACHE_SAVE_OPTIONS_VERSION */
    uint32_t flags;   /**< none defined yet; 0 */
} vrc_cache_save_options;

#define VRC_CACHE_SAVE_OPTIONS_VERSION 1
#define VRC_CACHE_SAVE_OPTIONS_INIT { VRC_CACHE_SAVE_OPTIONS_VERSION, 0 }

/** Flags of vrc_cache_load_options. */
/** Read the file into memory instead of mapping it. */
#define VRC_CACHE_LOAD_NO_MMAP        0x1u
/** Do not verify the CRC-32 checksums (every size, offset and count is
 *  still checked, so the cache stays safe to composite; only silent
 *  changes to densities or shading terms go unnoticed). */
#define VRC_CACHE_LOAD_SKIP_CHECKSUMS 0x2u

/** Options of vrc_cache_load and vrc_cache_load_memory. Zero fields take
 *  the defaults given; NULL options mean all defaults. */
typedef struct vrc_cache_load_options {
    uint32_t version;   /**< VRC_CACHE_LOAD_OPTIONS_VERSION */
    uint32_t flags;     /**< VRC_CACHE_LOAD_* flags */
    /** Most bytes the loaded cache may take; a file asking for more is
     *  refused with VRC_ELIMIT before anything is allocated. 0 = 8 GiB. */
    uint64_t max_bytes;
} vrc_cache_load_options;

#define VRC_CACHE_LOAD_OPTIONS_VERSION 1
#define VRC_CACHE_LOAD_OPTIONS_INIT { VRC_CACHE_LOAD_OPTIONS_VERSION, 0, 0 }

/** Fill *opts with defaults (all zero but the version).
 *  Errors: VRC_EINVAL (NULL, version 0), VRC_EVERSION.
 *  Threading: any thread. */
VRC_API vrc_result vrc_cache_save_options_init(vrc_cache_save_options *opts, uint32_t version);
VRC_API vrc_result vrc_cache_load_options_init(vrc_cache_load_options *opts, uint32_t version);

/** Write `cache` to `path` (opts may be NULL). The file is written under
 *  a temporary name beside `path`, synced and renamed into place, so
 *  `path` is either the whole new file or untouched, and no temporary
 *  file is left behind on failure.
 *
 *  What stands at `path` is respected, by this and every vrc writer (PNG,
 *  EXR, deep EXR): a replaced regular file keeps its mode and, where the
 *  process may set it, its owner and group; a symlink (or a chain of
 *  them, dangling or not) stays a link while the file it leads to is
 *  replaced as above; a character device or FIFO is written through, not
 *  replaced (a FIFO without a reader fails at once with VRC_EIO rather
 *  than waiting; a device or FIFO cannot be written atomically); a
 *  directory, socket or block device is refused with VRC_EIO.
 *
 *  Every storage kind and encoding is saved. A lazily shaded cache is
 *  shaded completely first (its records then live in the file, which needs
 *  no volume); it loads as a shaded cache.
 *
 *  Errors: VRC_EINVAL (NULL, bad options), VRC_EVERSION, VRC_EIO (with
 *  the file name and reason), VRC_ENOMEM. Every density depth is saved
 *  (format 2; 8-bit caches stay readable by format 1 readers). Threading: any thread; composites may run on the cache
 *  meanwhile (a lazy cache's shading is safe to share, as in composites). */
VRC_API vrc_result vrc_cache_save(const vrc_cache *cache, const char *path,
                                  const vrc_cache_save_options *opts);

/** Load a cache saved by vrc_cache_save. On success *out is a new cache
 *  the caller releases with vrc_cache_free; on failure *out is NULL and
 *  vrc_error_message() names the file and what is wrong.
 *
 *  By default the file is memory-mapped (read-only, private) where the
 *  host allows it, and the cache's arrays point into the mapping, so
 *  loading costs little more than the checks. The file must then not be
 *  changed or truncated while the cache lives (a change made after the
 *  checks is not seen by them); pass VRC_CACHE_LOAD_NO_MMAP to copy the
 *  file instead.
 *
 *  Errors: VRC_EINVAL (NULL, bad options), VRC_EVERSION (bad options
 *  version, or a file that needs a newer vrc: a newer format or an
 *  unknown required section), VRC_EIO (cannot open or read, or not a
 *  regular file: a FIFO is refused at once), VRC_EFORMAT (not a cache
 *  file, truncated, bad checksum, inconsistent sizes or counts, a camera
 *  whose forward, right or up is not a unit vector), VRC_EUNSUPPORTED (a valid cache of a kind this build cannot
 *  composite), VRC_ELIMIT (max_bytes), VRC_ENOMEM.
 *  Threading: any thread. */
VRC_API vrc_result vrc_cache_load(vrc_cache **out, const char *path,
                                  const vrc_cache_load_options *opts);

/** Load a cache from `size` bytes at `data` (borrowed for the call; the
 *  cache copies what it needs, so VRC_CACHE_LOAD_NO_MMAP is implied).
 *  Checks and errors as vrc_cache_load; messages name "<memory>".
 *  Threading: any thread. */
VRC_API vrc_result vrc_cache_load_memory(vrc_cache **out, const void *data, size_t size,
                                         const vrc_cache_load_options *opts);

VRC_END_DECLS

#endif /* VRC_CACHE_FILE_H */
