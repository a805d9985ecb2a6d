/* lib/volume_data_file.c - what a failure to read a header's detached data
 * file may say.
 *
 * A NRRD `data file:` or MetaImage `ElementDataFile` may name any file
 * (absolute paths and ".." are allowed, as the formats say). A header from
 * an untrusted source could so probe files it may not read: the size of
 * the file, or a voxel value, in the message would tell it. So once the
 * file is open, a failure names the header, its line and the data file,
 * and why in general terms, but never a size or a value. */
#include "volume_read.h"

vrc_result vrc__data_file_error(vrc_result rc, const char *header, const char *format, int line,
                                const char *path)
{
    const char *why;
    switch (rc) {
    case VRC_OK: return VRC_OK;
    case VRC_EIO: return rc; /* cannot open, not a regular file: no size in those */
    case VRC_EUNSUPPORTED: return rc; /* a feature of the header (compression without zlib) */
    case VRC_ELIMIT: why = "is larger than the header's voxels allow"; break;
    case VRC_ENOMEM: why = "cannot be read: out of memory"; break;
    default: why = "does not hold the voxels the header describes"; break;
    }
    return vrc__error(rc, "%s: %s line %d: data file '%s' %s (its size and contents are not reported)", header,
                      format, line, path, why);
}
