/* vrc/volume_file.h - loading volumes from NRRD, MetaImage and raw files.
 *
 * Supported files (strictly parsed; anything else is refused with a clear
 * error rather than guessed at):
 *
 * - NRRD (`.nrrd` with attached data, `.nhdr` with `data file:`), magics
 *   NRRD0001..NRRD0005. Fields: `type` (uint8/uchar/unsigned char,
 *   int8/signed char, uint16/ushort/unsigned short, int16/short,
 *   uint32/uint/unsigned int, int32/int, float, double and their other
 *   spellings), `dimension` (3 only; 2-D and 4-D files are refused saying
 *   what would work), `sizes`, `endian` (required for multi-byte types in
 *   binary encodings), `encoding` (raw, gzip/gz, bzip2/bz2 through libbz2,
 *   ascii/text/txt: numbers separated by blanks, line ends or commas),
 *   `spacings` (nan = 1), `space` (right-anterior-superior/RAS,
 *   left-anterior-superior/LAS (read as RAS, x negated),
 *   left-posterior-superior/LPS, scanner-xyz, 3D-right-handed,
 *   3D-left-handed), `space dimension` (3), `space directions` (the
 *   index-to-world matrix, kept whole: see vrc_volume_geometry; each
 *   vector's length is also the axis spacing), `space origin`, `byte skip`
 *   (-1 = data ends the file, raw only; for gzip and bzip2 it skips
 *   decompressed bytes), `line skip`, `data file` in its three forms: one
 *   file name (relative to the header's folder, or absolute; when it fails
 *   to parse, the message never reports its size or values), `LIST
 *   [subdim]` with the names on the lines that follow, and the printf form
 *   `name%03d.raw min max step [subdim]` (exactly one %d conversion, %0Nd
 *   and %Nd allowed, %% a literal %; step may be negative). subdim is the
 *   dimension each file holds (default 2: one slice a file, or 3 for a
 *   single file); line skip, byte skip and the encoding apply to each
 *   file. Other standard fields are accepted and ignored; an unknown
 *   field, a repeated field or a malformed value is an error naming the
 *   line.
 * - MetaImage (`.mha` with `ElementDataFile = LOCAL`, `.mhd` with a data
 *   file name). Keys: ObjectType (Image), NDims (3), DimSize, ElementType
 *   (MET_UCHAR, MET_CHAR, MET_USHORT, MET_SHORT, MET_UINT, MET_INT,
 *   MET_FLOAT, MET_DOUBLE), ElementSpacing (ElementSize if no spacing),
 *   TransformMatrix (also Rotation, Orientation: values 3a..3a+2 are the
 *   direction of index axis a, as ITK reads them), Offset (also Position,
 *   Origin: voxel (0, 0, 0)), AnatomicalOrientation (ITK's code of the
 *   side each axis runs from, RAI = the identity: it gives the axes when
 *   there is no TransformMatrix; with one, the matrix places the voxels, as
 *   in ITK, and a disagreement is a warning), BinaryDataByteOrderMSB /
 *   ElementByteOrderMSB, BinaryData (True only), CompressedData (zlib)
 *   with optional CompressedDataSize (when it disagrees with the bytes
 *   that follow, the stream is decoded to its end with a warning, see
 *   vrc_volume_load_warning), HeaderSize (-1 = data ends the file),
 *   ElementNumberOfChannels (1 only), ElementDataFile (LOCAL or one file
 *   name; lists are refused). The world is LPS (ITK's). Other keys are
 *   ignored.
 * - raw: headerless voxels, x fastest; the options give dims, type,
 *   byte order, header offset and spacing. The file size must equal
 *   header offset + voxel bytes exactly.
 *
 * Conversion: vrc samples u8, u16 and f32 (vrc/volume.h). u8, u16 and
 * f32 files keep their type. i8, i16, u32, i32 and f64 voxels are
 * converted to f32 with their values unchanged (u32/i32 above 2^24 and
 * f64 lose precision; an f64 outside the float range or a NaN/infinite
 * float voxel is an error). So the window stays in the file's units.
 *
 * Default window (when opts->window is 0, 0): 0..255 for u8 files, the
 * data's min..max for every other type (u16 included: 16-bit scans rarely
 * fill 0..65535). A constant volume gets min..min+1. With
 * VRC_VOLUME_LOAD_AUTO_WINDOW: the 1st..99th percentiles.
 *
 * Orientation: NRRD `space directions`/`space origin` and MetaImage
 * TransformMatrix/Offset become the volume's geometry
 * (vrc_volume_get_geometry), in the file's space (RAS, LPS or unknown); a
 * MetaImage without them keeps the centred default box, in LPS. A raw file
 * has no orientation: the default convention of vrc_volume_desc.
 */
#ifndef VRC_VOLUME_FILE_H
#define VRC_VOLUME_FILE_H

#include "common.h"
#include "volume.h"

VRC_BEGIN_DECLS

/** Voxel types as stored in a file (a superset of vrc_voxel_type). */
typedef enum vrc_file_voxel_type {
    VRC_FILE_VOXEL_NONE = 0, /**< not given */
    VRC_FILE_VOXEL_U8   = 1, /**< uint8 */
    VRC_FILE_VOXEL_I8   = 2, /**< int8, converted to f32 */
    VRC_FILE_VOXEL_U16  = 3, /**< uint16 */
    VRC_FILE_VOXEL_I16  = 4, /**< int16, converted to f32 */
    VRC_FILE_VOXEL_U32  = 5, /**< uint32, converted to f32 */
    VRC_FILE_VOXEL_I32  = 6, /**< int32, converted to f32 */
    VRC_FILE_VOXEL_F32  = 7, /**< float */
    VRC_FILE_VOXEL_F64  = 8  /**< double, converted to f32 */
} vrc_file_voxel_type;

/** File formats. */
typedef enum vrc_volume_format {
    VRC_VOLUME_FORMAT_AUTO      = 0, /**< by extension, then by content */
    VRC_VOLUME_FORMAT_NRRD      = 1,
    VRC_VOLUME_FORMAT_METAIMAGE = 2,
    VRC_VOLUME_FORMAT_RAW       = 3
} vrc_volume_format;

/** Byte order of raw voxels. */
typedef enum vrc_endian {
    VRC_ENDIAN_DEFAULT = 0, /**< little */
    VRC_ENDIAN_LITTLE  = 1,
    VRC_ENDIAN_BIG     = 2
} vrc_endian;

/** Default of vrc_volume_load_options.max_voxels: 2^31. */
#define VRC_VOLUME_LOAD_DEFAULT_MAX_VOXELS (UINT64_C(1) << 31)

/** Flag of vrc_volume_load_options (since 0.2): when window is 0, 0, take
 *  the window from the data's 1st and 99th percentiles (see
 *  vrc_volume_percentiles), so a few outliers (metal in CT, hot pixels)
 *  do not squeeze the tissue into a few density levels. A volume whose
 *  1st and 99th percentiles coincide gets the default window instead. */
#define VRC_VOLUME_LOAD_AUTO_WINDOW 0x1u

/** Options of vrc_volume_load and vrc_volume_load_memory. Zero fields take
 *  the defaults given; NULL options mean all defaults. */
typedef struct vrc_volume_load_options {
    uint32_t version;     /**< VRC_VOLUME_LOAD_OPTIONS_VERSION */
    uint32_t flags;       /**< VRC_VOLUME_LOAD_AUTO_WINDOW or 0 */
    /** A vrc_volume_format; 0 = by extension (.nrrd .nhdr .mhd .mha),
     *  else raw when raw_type is set, else by content (NRRD magic,
     *  MetaImage keys). */
    uint32_t format;
    /** Raw files only: a vrc_file_voxel_type (required), the byte order
     *  (a vrc_endian), the dims (each >= 2; required) and the bytes to
     *  skip before the voxels. */
    uint32_t raw_type;
    uint32_t raw_endian;
    int32_t  raw_dims[3];
    uint64_t raw_header_bytes;
    /** Spacing. For raw files 0 means 1. For NRRD and MetaImage, a
     *  non-zero component replaces the file's spacing on that axis. */
    double   spacing[3];
    /** Window (see vrc_volume_desc), in the file's voxel units. Both 0 =
     *  the default described at the top of this header. */
    double   window[2];
    /** Most voxels a file may have; a header asking for more is refused
     *  with VRC_ELIMIT before anything is allocated (any value up to
     *  UINT64_MAX; the count is computed with overflow checks). A small
     *  compressed file may declare many voxels: the limit, not the file
     *  size, bounds the memory.
     *  0 = VRC_VOLUME_LOAD_DEFAULT_MAX_VOXELS. */
    uint64_t max_voxels;
    /** vrc_volume_load_memory only: the folder against which a detached
     *  header's data file name is resolved. NULL = a header naming a data
     *  file is refused with VRC_EUNSUPPORTED (no file is ever opened).
     *  Borrowed for the call. vrc_volume_load ignores it and uses the
     *  header's own folder. */
    const char *base_dir;
} vrc_volume_load_options;

#define VRC_VOLUME_LOAD_OPTIONS_VERSION 1
#define VRC_VOLUME_LOAD_OPTIONS_INIT \
    { VRC_VOLUME_LOAD_OPTIONS_VERSION, 0, 0, 0, 0, { 0, 0, 0 }, 0, { 0, 0, 0 }, { 0, 0 }, 0, NULL }

/** Fill *opts with defaults (all zero but the version).
 *  Errors: VRC_EINVAL (NULL, version 0), VRC_EVERSION (newer than this
 *  library). Threading: any thread. */
VRC_API vrc_result vrc_volume_load_options_init(vrc_volume_load_options *opts,
                                                uint32_t version);

/** Load a volume from a file; see the top of this header for formats and
 *  conversions. On success *out is a new volume the caller releases with
 *  vrc_volume_free; on failure *out is NULL and vrc_error_message() names
 *  the file, the line or key, and what is wrong.
 *
 *  Compressed data is decoded into a buffer of the declared size and no
 *  more: a stream holding more is an error once the buffer is full.
 *
 *  Errors: VRC_EINVAL (NULL, bad options, raw without type or dims),
 *  VRC_EVERSION, VRC_EIO (a file cannot be opened or read, or is not a
 *  regular file: a FIFO, device or folder is refused at once, never
 *  waited on; a raw_header_bytes whose sum with the voxel bytes
 *  overflows is VRC_ELIMIT), VRC_EFORMAT
 *  (malformed header, truncated or surplus data, corrupt compressed data,
 *  non-finite voxels, a singular orientation matrix, data files that do
 *  not add up to the sizes), VRC_EUNSUPPORTED (valid but not handled:
 *  dimension other than 3, an axis of 1 voxel, 64-bit integers, hex
 *  encoding, MetaImage file lists, compressed data in a build without
 *  zlib or libbz2), VRC_ELIMIT (more than max_voxels), VRC_ENOMEM.
 *  Threading: any thread. */
VRC_API vrc_result vrc_volume_load(vrc_volume **out, const char *path,
                                   const vrc_volume_load_options *opts);

/** Parse a volume file held in memory (data, size bytes; borrowed for the
 *  call). The format comes from opts->format, else raw when
 *  opts->raw_type is set, else the content. A detached
 *  header's data file is read from opts->base_dir, and refused with
 *  VRC_EUNSUPPORTED when base_dir is NULL, so parsing untrusted bytes
 *  opens no file. Errors as vrc_volume_load; messages name "<memory>".
 *  Threading: any thread. */
VRC_API vrc_result vrc_volume_load_memory(vrc_volume **out, const void *data, size_t size,
                                          const vrc_volume_load_options *opts);

/** What the last vrc_volume_load or vrc_volume_load_memory on this thread
 *  read although the file got it wrong, one warning a line (since 0.2), or
 *  "" when there was nothing to say. A successful load may warn, e.g. of a
 *  MetaImage CompressedDataSize that disagrees with the data (the zlib
 *  stream is decoded to its end, as VTK and ITK do). Valid until the next
 *  load on this thread. Threading: per thread. */
VRC_API const char *vrc_volume_load_warning(void);

/** The name of a vrc_file_voxel_type ("u8", "i16", ...), or "none" for an
 *  unknown value. Threading: any thread. */
VRC_API const char *vrc_file_voxel_type_name(uint32_t type);

/** The vrc_file_voxel_type named `name`: "u8", "i8", "u16", "i16", "u32",
 *  "i32", "f32", "f64", or "uint8", "int8", ..., "float", "double"
 *  (case-insensitive). VRC_FILE_VOXEL_NONE for NULL or an unknown name.
 *  Threading: any thread. */
VRC_API uint32_t vrc_file_voxel_type_from_name(const char *name);

VRC_END_DECLS

#endif /* VRC_VOLUME_FILE_H */
