/* vrc/volume.h - scalar volumes: voxels, spacing and the density window. */
#ifndef VRC_VOLUME_H
#define VRC_VOLUME_H

#include "common.h"

VRC_BEGIN_DECLS

/** A scalar volume. Opaque; created by vrc_volume_create, released by
 *  vrc_volume_free. Reference counted internally: a cache built with lazy
 *  shading keeps its volume alive (see vrc/cache.h).
 *  Threading: immutable once created; may be read from many threads. */
typedef struct vrc_volume vrc_volume;

/** Voxel types sampled natively. */
typedef enum vrc_voxel_type {
    VRC_VOXEL_U8  = 1, /**< uint8_t */
    VRC_VOXEL_U16 = 2, /**< uint16_t, host byte order */
    VRC_VOXEL_F32 = 3  /**< float, host byte order */
} vrc_voxel_type;

/** Flags of vrc_volume_desc. */
#define VRC_VOLUME_BORROW 0x1u /**< do not copy the voxels: see vrc_volume_create */

/** Describes voxels handed to vrc_volume_create.
 *
 *  Layout: x varies fastest, then y, then z; voxel (x, y, z) is at index
 *  x + dims[0] * (y + dims[1] * z), with no padding.
 *
 *  World space (the default convention): voxel centres lie on a grid with
 *  the given spacing, centred on the origin, so voxel (x, y, z) sits at
 *  ((x - (dims[0]-1)/2) * spacing[0], ...). vrc_volume_set_geometry
 *  places them otherwise (flipped, permuted, oblique, off the origin). The
 *  volume's box spans the voxel centres, where trilinear interpolation is
 *  defined.
 *
 *  Densities: a voxel value v maps to the density
 *  clamp((v - window[0]) / (window[1] - window[0]), 0, 1). The cache
 *  quantizes densities to its density bits (8 by default). */
typedef struct vrc_volume_desc {
    uint32_t version;     /**< VRC_VOLUME_DESC_VERSION */
    uint32_t flags;       /**< VRC_VOLUME_BORROW or 0 */
    uint32_t voxel_type;  /**< a vrc_voxel_type; required */
    int32_t  dims[3];     /**< voxels along x, y, z; each >= 2; required */
    double   spacing[3];  /**< world size of a voxel step; 0 means 1 */
    /** Voxel values mapped to densities 0 and 1. Both 0 means the type's
     *  range: 0..255 for u8, 0..65535 for u16, the data's min..max for f32.
     *  window[1] < window[0] inverts the mapping. */
    double   window[2];
} vrc_volume_desc;

#define VRC_VOLUME_DESC_VERSION 1
#define VRC_VOLUME_DESC_INIT { VRC_VOLUME_DESC_VERSION, 0, 0, { 0, 0, 0 }, { 0, 0, 0 }, { 0, 0 } }

/** Fill *desc with defaults (all zero but the version).
 *  Returns VRC_EVERSION if version is newer than this library knows,
 *  VRC_EINVAL for a NULL desc or version 0. Threading: any thread. */
VRC_API vrc_result vrc_volume_desc_init(vrc_volume_desc *desc, uint32_t version);

/** Create a volume from voxels in memory.
 *
 *  size_bytes must equal dims[0]*dims[1]*dims[2]*sizeof(voxel). The voxels
 *  are copied, unless desc->flags has VRC_VOLUME_BORROW: then the volume
 *  reads `voxels` directly, and the caller must keep that memory unchanged
 *  and alive until the volume and every cache that keeps it (lazy shading)
 *  are freed. Float voxels must be finite.
 *
 *  Errors: VRC_EINVAL (NULL, bad type, dims < 2, size mismatch, negative or
 *  non-finite spacing, empty window, non-finite float voxel), VRC_ELIMIT
 *  (more than 2^31 voxels along any axis product limit), VRC_ENOMEM.
 *  Threading: any thread. */
VRC_API vrc_result vrc_volume_create(vrc_volume **out, const void *voxels,
                                     size_t size_bytes, const vrc_volume_desc *desc);

/** Release a volume. NULL is fine. Memory lives on while a lazily shaded
 *  cache still holds the volume. Threading: one thread per handle. */
VRC_API void vrc_volume_free(vrc_volume *volume);

/** Dimensions (out may not be NULL). NULL handle: zeros (see
 *  vrc/errors.h). Threading: any thread. */
VRC_API void vrc_volume_dims(const vrc_volume *volume, int32_t dims[3]);

/** Spacing as used (defaults filled in). NULL handle: zeros.
 *  Threading: any thread. */
VRC_API void vrc_volume_spacing(const vrc_volume *volume, double spacing[3]);

/** Voxel type (a vrc_voxel_type). NULL handle: 0. Threading: any
 *  thread. */
VRC_API uint32_t vrc_volume_voxel_type(const vrc_volume *volume);

/** Density window as used (defaults filled in). NULL handle: zeros.
 *  Threading: any thread. */
VRC_API void vrc_volume_window(const vrc_volume *volume, double window[2]);

/** Borrowed pointer to the voxels, valid while the volume lives. NULL
 *  handle: NULL. Threading: any thread. */
VRC_API const void *vrc_volume_voxels(const vrc_volume *volume);

/* ---- orientation (since 0.2) ------------------------------------------- */

/** The anatomical meaning of a volume's world axes. */
typedef enum vrc_space {
    VRC_SPACE_UNKNOWN = 0, /**< none: the volume's own frame (see vrc_camera_orbit) */
    VRC_SPACE_RAS     = 1, /**< +x right, +y anterior, +z superior (3D Slicer's world) */
    VRC_SPACE_LPS     = 2  /**< +x left, +y posterior, +z superior (ITK, DICOM) */
} vrc_space;

/** Where the voxels lie in the world: the index-to-world map
 *  world = origin + D * (x, y, z) for voxel (x, y, z), with D the 3x3
 *  matrix whose column a is directions[3a .. 3a+2], the world step of
 *  one voxel along index axis a (spacing included, as NRRD's `space
 *  directions` and MetaImage's TransformMatrix times ElementSpacing).
 *  Axis flips (negative entries), permutations and oblique (non-axis-
 *  aligned, sheared) matrices are all rendered; D must be invertible.
 *
 *  A volume whose geometry was never set keeps the default convention of
 *  vrc_volume_desc: D = diag(spacing), the box centred on the origin, space
 *  VRC_SPACE_UNKNOWN. */
typedef struct vrc_volume_geometry {
    uint32_t version;       /**< VRC_VOLUME_GEOMETRY_VERSION */
    uint32_t space;         /**< a vrc_space */
    double   directions[9]; /**< column a = directions[3a .. 3a+2] */
    double   origin[3];     /**< world position of voxel (0, 0, 0) */
} vrc_volume_geometry;

#define VRC_VOLUME_GEOMETRY_VERSION 1
#define VRC_VOLUME_GEOMETRY_INIT \
    { VRC_VOLUME_GEOMETRY_VERSION, 0, { 0, 0, 0, 0, 0, 0, 0, 0, 0 }, { 0, 0, 0 } }

/** Fill *geometry with defaults (all zero but the version). VRC_EVERSION
 *  for a newer version, VRC_EINVAL for NULL or version 0.
 *  Threading: any thread. */
VRC_API vrc_result vrc_volume_geometry_init(vrc_volume_geometry *geometry, uint32_t version);

/** Place the volume in the world (vrc_volume_load does this from the
 *  file). Set it right after vrc_volume_create, before any camera, cache
 *  or other thread uses the volume: it changes what they see.
 *  vrc_volume_spacing then reports the length of each column.
 *  Errors: VRC_EINVAL (NULL, unknown space, non-finite values, a column
 *  of zero length or over 1e30, a singular matrix, a volume already held
 *  by a lazily shaded cache), VRC_EVERSION. Threading: one thread. */
VRC_API vrc_result vrc_volume_set_geometry(vrc_volume *volume, const vrc_volume_geometry *geometry);

/** The volume's geometry as used (for a volume that never had one, the
 *  default convention above written out). geometry->version must be set
 *  (VRC_VOLUME_GEOMETRY_INIT). Errors: VRC_EINVAL, VRC_EVERSION.
 *  Threading: any thread. */
VRC_API vrc_result vrc_volume_get_geometry(const vrc_volume *volume, vrc_volume_geometry *geometry);

/** The world position of the centre of the volume's box (the origin for
 *  the default convention); cameras orbit around it. NULL gives (0, 0, 0). Threading: any. */
VRC_API void vrc_volume_center(const vrc_volume *volume, double center[3]);

/** "unknown", "RAS" or "LPS" ("unknown" for any other value).
 *  Threading: any thread. */
VRC_API const char *vrc_space_name(uint32_t space);

/** Voxel values at the given fractions of the sorted voxels (0.5 = the
 *  median, 0.01 = the 1st percentile): value k is the smallest voxel value
 *  with at least fractions[k] * count voxels at or below it. Exact for u8
 *  and u16 voxels; for f32 found by two histogram passes of 65536 bins,
 *  exact unless distinct values lie closer than 2^-32 of the data's range
 *  (then the smallest value of that narrow interval).
 *  Errors: VRC_EINVAL (NULL, a fraction outside [0, 1]), VRC_ENOMEM.
 *  Threading: any thread (since 0.2). */
VRC_API vrc_result vrc_volume_percentiles(const vrc_volume *volume, const double *fractions, size_t n,
                                          double *values);

/** The density in [0, 1] at a world-space point, trilinearly interpolated
 *  exactly as the cache build samples it (unquantized). Points outside the
 *  box are clamped to it. NULL handle: 0. Threading: any thread. */
VRC_API float vrc_volume_sample(const vrc_volume *volume, const double point[3]);

/* ---- what a volume keeps for faster builds (since 0.2) ------------------ */

/** Bytes the volume keeps, beyond its voxels, to sample every view faster,
 *  as VTK keeps its normals. The first shaded build or direct render
 *  computes the central differences of the densities at every voxel
 *  (12 bytes a voxel, computed on the build's threads) and keeps them until
 *  the volume is freed, so later views read them instead of 32 voxels a
 *  sample; the first build of any kind keeps the highest density of each
 *  block of 16^3 cells (4 bytes a block), so samples in air blocks cost
 *  nothing, and a bound of each cell's corner densities (1 byte a voxel),
 *  so the air cells of other blocks are not interpolated. The differences
 *  and the cell bounds are each kept only while they take at most
 *  VRC_GRADIENT_CACHE_MB MiB (environment, read when the volume is
 *  created; default 1024, 0 = never): past it gradients are computed on
 *  the fly and every cell is interpolated, with the same results bit for
 *  bit. NULL handle: 0.
 *  Threading: any thread; builds from one volume may run at once. */
VRC_API uint64_t vrc_volume_kept_bytes(const vrc_volume *volume);

VRC_END_DECLS

#endif /* VRC_VOLUME_H */
