"""The C declarations the binding uses: a trimmed copy of include/vrc/*.h.

Layouts must match the headers exactly (ABI mode: cffi lays the structs out
itself). tests/test_abi.py compiles a small C program against the real
headers and compares every struct's size and field offsets with these.

CORE lists what every libvrc.so.0 exports (lib/vrc.map node VRC_0.1).
OPTIONAL lists declarations of later or optional modules; a function there
may be missing from the loaded library, so every use goes through
``_lib.has(name)`` first.
"""

CORE = r"""
typedef int32_t vrc_result;

typedef enum vrc_status {
    VRC_OK = 0, VRC_EINVAL = -1, VRC_ENOMEM = -2, VRC_ELIMIT = -3, VRC_EIO = -4,
    VRC_EFORMAT = -5, VRC_EUNSUPPORTED = -6, VRC_EVERSION = -7,
    VRC_ECANCELLED = -8, VRC_EBUFS = -9, VRC_EMISMATCH = -10, VRC_EINTERNAL = -11
} vrc_status;

void vrc_free(void *ptr);
const char *vrc_result_string(vrc_result rc);
const char *vrc_error_message(void);
void vrc_error_clear(void);
void vrc_version(int *major, int *minor, int *patch);
const char *vrc_version_string(void);

/* volume.h */
typedef struct vrc_volume vrc_volume;
typedef enum vrc_voxel_type { VRC_VOXEL_U8 = 1, VRC_VOXEL_U16 = 2, VRC_VOXEL_F32 = 3 } vrc_voxel_type;
#define VRC_VOLUME_BORROW 1
typedef struct vrc_volume_desc {
    uint32_t version;
    uint32_t flags;
    uint32_t voxel_type;
    int32_t  dims[3];
    double   spacing[3];
    double   window[2];
} vrc_volume_desc;
#define VRC_VOLUME_DESC_VERSION 1
vrc_result vrc_volume_desc_init(vrc_volume_desc *desc, uint32_t version);
vrc_result vrc_volume_create(vrc_volume **out, const void *voxels, size_t size_bytes,
                             const vrc_volume_desc *desc);
void vrc_volume_free(vrc_volume *volume);
void vrc_volume_dims(const vrc_volume *volume, int32_t dims[3]);
void vrc_volume_spacing(const vrc_volume *volume, double spacing[3]);
uint32_t vrc_volume_voxel_type(const vrc_volume *volume);
void vrc_volume_window(const vrc_volume *volume, double window[2]);
const void *vrc_volume_voxels(const vrc_volume *volume);
float vrc_volume_sample(const vrc_volume *volume, const double point[3]);

/* camera.h */
typedef struct vrc_camera vrc_camera;
typedef enum vrc_projection {
    VRC_PROJECTION_PERSPECTIVE = 0, VRC_PROJECTION_ORTHOGRAPHIC = 1
} vrc_projection;
typedef struct vrc_camera_options {
    uint32_t version;
    uint32_t projection;
    int32_t  width;
    int32_t  height;
    double   fovy_degrees;
    double   ortho_height;
    double   roll_degrees;
} vrc_camera_options;
#define VRC_CAMERA_OPTIONS_VERSION 2
vrc_result vrc_camera_options_init(vrc_camera_options *opts, uint32_t version);
vrc_result vrc_camera_look_at(vrc_camera **out, const double eye[3], const double target[3],
                              const double up[3], const vrc_camera_options *opts);
vrc_result vrc_camera_orbit(vrc_camera **out, const vrc_volume *volume,
                            double azimuth_degrees, double elevation_degrees,
                            double zoom, const vrc_camera_options *opts);
void vrc_camera_free(vrc_camera *camera);
int32_t vrc_camera_width(const vrc_camera *camera);
int32_t vrc_camera_height(const vrc_camera *camera);
uint32_t vrc_camera_projection(const vrc_camera *camera);
void vrc_camera_view_matrix(const vrc_camera *camera, double m[16]);
void vrc_camera_projection_matrix(const vrc_camera *camera, double near_distance,
                                  double far_distance, double m[16]);
void vrc_camera_ray(const vrc_camera *camera, double x, double y,
                    double origin[3], double direction[3]);
void vrc_camera_eye(const vrc_camera *camera, double eye[3], double forward[3]);

/* tf.h */
typedef struct vrc_tf vrc_tf;
#define VRC_TF_MAX_ENTRIES 65536
vrc_result vrc_tf_create(vrc_tf **out, const float *rgba, size_t entries);
vrc_result vrc_tf_from_points(vrc_tf **out, const float *color_xrgb, size_t n_color,
                              const float *opacity_xa, size_t n_opacity, size_t entries);
void vrc_tf_free(vrc_tf *tf);
size_t vrc_tf_entries(const vrc_tf *tf);
const float *vrc_tf_table(const vrc_tf *tf);
vrc_result vrc_tf_lookup(const vrc_tf *tf, size_t index, double step, float rgba[4]);
typedef enum vrc_tf_domain_kind {
    VRC_TF_DOMAIN_RELATIVE = 0, VRC_TF_DOMAIN_VOXEL = 1
} vrc_tf_domain_kind;
uint32_t vrc_tf_domain(const vrc_tf *tf, double range[2]);
vrc_result vrc_tf_with_domain(vrc_tf **out, const vrc_tf *tf, uint32_t domain, const double range[2]);

/* shading.h */
typedef struct vrc_shading {
    uint32_t version;
    uint32_t flags;
    double   light_direction[3];
    float    ambient;
    float    diffuse;
    float    specular;
    float    shininess;
} vrc_shading;
#define VRC_SHADING_VERSION 1
vrc_result vrc_shading_init(vrc_shading *shading, uint32_t version);

/* image.h */
typedef struct vrc_image vrc_image;
vrc_result vrc_image_create(vrc_image **out, int32_t width, int32_t height);
void vrc_image_free(vrc_image *image);
int32_t vrc_image_width(const vrc_image *image);
int32_t vrc_image_height(const vrc_image *image);
float *vrc_image_data(vrc_image *image);
const float *vrc_image_data_const(const vrc_image *image);
void vrc_image_clear(vrc_image *image, const float rgba[4]);
vrc_result vrc_image_to_rgba8(const vrc_image *image, uint8_t *buffer, size_t capacity,
                              const float background[3]);
vrc_result vrc_image_write_png(const vrc_image *image, const char *path,
                               const float background[3]);

/* cache.h */
typedef struct vrc_cache vrc_cache;
typedef enum vrc_storage {
    VRC_STORAGE_DEFAULT = 0, VRC_STORAGE_PRESHADE = 1,
    VRC_STORAGE_REFLECTION_CUBE = 2, VRC_STORAGE_NONE = 3
} vrc_storage;
typedef enum vrc_encoding {
    VRC_ENCODING_DEFAULT = 0, VRC_ENCODING_PLAIN = 1, VRC_ENCODING_PACKED = 2
} vrc_encoding;
#define VRC_BUILD_LAZY_SHADING 1
#define VRC_BUILD_JITTER 2
typedef int (*vrc_progress_cb)(double fraction, void *payload);
typedef struct vrc_build_options {
    uint32_t version;
    uint32_t flags;
    uint32_t storage;
    uint32_t encoding;
    double   step;
    double   air_threshold;
    uint32_t density_bits;
    uint32_t cube_resolution;
    int32_t  threads;
    uint32_t reserved;
    uint64_t max_bytes;
    const vrc_shading *shading;
    vrc_progress_cb progress;
    void    *progress_payload;
    const float *depth;
    uint32_t depth_convention;
    uint32_t depth_flags;
    int32_t  depth_stride;
    uint32_t reserved2;
    uint32_t jitter_seed;
    uint32_t reserved3;
} vrc_build_options;
#define VRC_BUILD_OPTIONS_VERSION 3
vrc_result vrc_build_options_init(vrc_build_options *opts, uint32_t version);
vrc_result vrc_cache_build(vrc_cache **out, const vrc_volume *volume,
                           const vrc_camera *camera, const vrc_build_options *opts);
void vrc_cache_free(vrc_cache *cache);
int32_t vrc_cache_width(const vrc_cache *cache);
int32_t vrc_cache_height(const vrc_cache *cache);
typedef struct vrc_cache_stats {
    uint32_t version;
    uint32_t storage;
    uint32_t encoding;
    uint32_t flags;
    int32_t  width, height;
    uint32_t density_bits;
    uint32_t cube_resolution;
    uint64_t rays;
    uint64_t samples;
    uint64_t runs;
    uint64_t bytes;
    double   bytes_per_sample;
    double   step;
    double   build_ms;
    double   window[2];
} vrc_cache_stats;
#define VRC_CACHE_STATS_VERSION 2
vrc_result vrc_cache_get_stats(vrc_cache_stats *stats, const vrc_cache *cache);
double vrc_jitter_fraction(uint32_t seed, int32_t px, int32_t py);
uint32_t vrc_cache_jitter_seed(const vrc_cache *cache);

/* composite.h */
#define VRC_COMPOSITE_PRE_INTEGRATED 1
typedef enum vrc_mix {
    VRC_MIX_NONE = 0, VRC_MIX_POST = 1, VRC_MIX_INTERMIX_SUM = 2, VRC_MIX_INTERMIX_MAX = 3
} vrc_mix;
typedef struct vrc_thread_pool vrc_thread_pool;
vrc_result vrc_thread_pool_create(vrc_thread_pool **out, int32_t threads);
int32_t vrc_thread_pool_threads(const vrc_thread_pool *pool);
void vrc_thread_pool_free(vrc_thread_pool *pool);
typedef struct vrc_composite_options {
    uint32_t version;
    uint32_t flags;
    double   termination;
    float    background[4];
    int32_t  threads;
    int32_t  rect[4];
    uint32_t mix;
    const vrc_tf *tf2;
    float    mix_weight;
    uint32_t reserved;
    const vrc_shading *shading;
    float   *depth_out;
    uint32_t depth_convention;
    uint32_t depth_flags;
    int32_t  depth_stride;
    float    depth_threshold;
    double   depth_no_hit;
    vrc_thread_pool *pool;
} vrc_composite_options;
#define VRC_COMPOSITE_OPTIONS_VERSION 3
vrc_result vrc_composite_options_init(vrc_composite_options *opts, uint32_t version);
vrc_result vrc_composite(vrc_image *image, const vrc_cache *cache, const vrc_tf *tf,
                         const vrc_composite_options *opts);
vrc_result vrc_render_direct(vrc_image *image, const vrc_volume *volume,
                             const vrc_camera *camera, const vrc_tf *tf,
                             const vrc_build_options *build_opts,
                             const vrc_composite_options *opts);
"""

# vrc/volume_file.h
VOLUME_FILE = r"""
typedef enum vrc_file_voxel_type {
    VRC_FILE_VOXEL_NONE = 0, VRC_FILE_VOXEL_U8 = 1, VRC_FILE_VOXEL_I8 = 2,
    VRC_FILE_VOXEL_U16 = 3, VRC_FILE_VOXEL_I16 = 4, VRC_FILE_VOXEL_U32 = 5,
    VRC_FILE_VOXEL_I32 = 6, VRC_FILE_VOXEL_F32 = 7, VRC_FILE_VOXEL_F64 = 8
} vrc_file_voxel_type;
typedef enum vrc_volume_format {
    VRC_VOLUME_FORMAT_AUTO = 0, VRC_VOLUME_FORMAT_NRRD = 1,
    VRC_VOLUME_FORMAT_METAIMAGE = 2, VRC_VOLUME_FORMAT_RAW = 3
} vrc_volume_format;
typedef enum vrc_endian {
    VRC_ENDIAN_DEFAULT = 0, VRC_ENDIAN_LITTLE = 1, VRC_ENDIAN_BIG = 2
} vrc_endian;
typedef struct vrc_volume_load_options {
    uint32_t version;
    uint32_t flags;
    uint32_t format;
    uint32_t raw_type;
    uint32_t raw_endian;
    int32_t  raw_dims[3];
    uint64_t raw_header_bytes;
    double   spacing[3];
    double   window[2];
    uint64_t max_voxels;
    const char *base_dir;
} vrc_volume_load_options;
#define VRC_VOLUME_LOAD_OPTIONS_VERSION 1
vrc_result vrc_volume_load_options_init(vrc_volume_load_options *opts, uint32_t version);
vrc_result vrc_volume_load(vrc_volume **out, const char *path,
                           const vrc_volume_load_options *opts);
vrc_result vrc_volume_load_memory(vrc_volume **out, const void *data, size_t size,
                                  const vrc_volume_load_options *opts);
const char *vrc_file_voxel_type_name(uint32_t type);
uint32_t vrc_file_voxel_type_from_name(const char *name);
"""

# volume.h, camera.h and volume_file.h: orientation, named views,
# percentiles, load warnings (0.2)
ORIENTATION = r"""
typedef enum vrc_space { VRC_SPACE_UNKNOWN = 0, VRC_SPACE_RAS = 1, VRC_SPACE_LPS = 2 } vrc_space;
typedef struct vrc_volume_geometry {
    uint32_t version;
    uint32_t space;
    double   directions[9];
    double   origin[3];
} vrc_volume_geometry;
#define VRC_VOLUME_GEOMETRY_VERSION 1
vrc_result vrc_volume_geometry_init(vrc_volume_geometry *geometry, uint32_t version);
vrc_result vrc_volume_set_geometry(vrc_volume *volume, const vrc_volume_geometry *geometry);
vrc_result vrc_volume_get_geometry(const vrc_volume *volume, vrc_volume_geometry *geometry);
void vrc_volume_center(const vrc_volume *volume, double center[3]);
uint64_t vrc_volume_kept_bytes(const vrc_volume *volume);
const char *vrc_space_name(uint32_t space);
vrc_result vrc_volume_percentiles(const vrc_volume *volume, const double *fractions, size_t n,
                                  double *values);
typedef enum vrc_view {
    VRC_VIEW_ANTERIOR = 1, VRC_VIEW_POSTERIOR = 2, VRC_VIEW_LEFT = 3, VRC_VIEW_RIGHT = 4,
    VRC_VIEW_SUPERIOR = 5, VRC_VIEW_INFERIOR = 6
} vrc_view;
vrc_result vrc_camera_view(vrc_camera **out, const vrc_volume *volume, uint32_t view,
                           double zoom, const vrc_camera_options *opts);
const char *vrc_view_name(uint32_t view);
uint32_t vrc_view_from_name(const char *name);
#define VRC_VOLUME_LOAD_AUTO_WINDOW 1
const char *vrc_volume_load_warning(void);
"""

# composite.h, later additions
COMPOSITE_EXTRA = r"""
vrc_result vrc_composite_count_samples(uint64_t *samples, const vrc_cache *cache,
                                       const vrc_tf *tf, const vrc_composite_options *opts);
void vrc_cache_stream_bytes(const vrc_cache *cache, double *per_sample, double *per_ray);
vrc_result vrc_composite_count_bytes(uint64_t *bytes, const vrc_cache *cache,
                                     const vrc_tf *tf, const vrc_composite_options *opts);
"""

# cache.h, later additions
CACHE_EXTRA = r"""
uint32_t vrc_cache_record_bytes(const vrc_cache *cache);
vrc_result vrc_cache_read_ray(const vrc_cache *cache, int32_t x, int32_t y, uint32_t *index,
                              uint8_t *density, uint8_t *record, size_t capacity, size_t *count);
vrc_result vrc_cache_read_ray16(const vrc_cache *cache, int32_t x, int32_t y, uint32_t *index,
                                uint16_t *density, uint8_t *record, size_t capacity, size_t *count);
uint32_t vrc_volume_default_density_bits(const vrc_volume *volume);
"""

# vrc/phantom.h
PHANTOM = r"""
typedef enum vrc_phantom {
    VRC_PHANTOM_SHEPP_LOGAN = 1, VRC_PHANTOM_MARSCHNER_LOBB = 2, VRC_PHANTOM_TISSUE = 3
} vrc_phantom;
vrc_result vrc_volume_create_phantom(vrc_volume **out, uint32_t phantom, int32_t size,
                                     uint32_t voxel_type);
"""

# vrc/tf_file.h
TF_FILE = r"""
typedef enum vrc_tf_format {
    VRC_TF_FORMAT_AUTO = 0, VRC_TF_FORMAT_VRC_JSON = 1, VRC_TF_FORMAT_TEXT = 2,
    VRC_TF_FORMAT_PARAVIEW = 3, VRC_TF_FORMAT_SLICER = 4, VRC_TF_FORMAT_VOREEN = 5,
    VRC_TF_FORMAT_INVIWO = 6, VRC_TF_FORMAT_SLICER_PRESETS = 7, VRC_TF_FORMAT_SLICER_JSON = 8,
    VRC_TF_FORMAT_LAST = 8
} vrc_tf_format;
typedef struct vrc_tf_load_options {
    uint32_t version;
    uint32_t flags;
    uint32_t format;
    uint32_t entries;
    double   range[2];
    const char *preset;
} vrc_tf_load_options;
#define VRC_TF_LOAD_OPTIONS_VERSION 1
vrc_result vrc_tf_load_options_init(vrc_tf_load_options *opts, uint32_t version);
vrc_result vrc_tf_load(vrc_tf **out, const char *path, const vrc_tf_load_options *opts);
vrc_result vrc_tf_parse(vrc_tf **out, const char *text, size_t len, uint32_t format,
                        const vrc_tf_load_options *opts);
vrc_result vrc_tf_preset(vrc_tf **out, const char *name);
const char *vrc_tf_preset_name(size_t i);
const char *vrc_tf_preset_text(size_t i);
"""

# vrc/cache_file.h
CACHE_FILE = r"""
#define VRC_CACHE_FILE_VERSION 3
typedef struct vrc_cache_save_options {
    uint32_t version;
    uint32_t flags;
} vrc_cache_save_options;
#define VRC_CACHE_SAVE_OPTIONS_VERSION 1
#define VRC_CACHE_LOAD_NO_MMAP 1
#define VRC_CACHE_LOAD_SKIP_CHECKSUMS 2
typedef struct vrc_cache_load_options {
    uint32_t version;
    uint32_t flags;
    uint64_t max_bytes;
} vrc_cache_load_options;
#define VRC_CACHE_LOAD_OPTIONS_VERSION 1
vrc_result vrc_cache_save_options_init(vrc_cache_save_options *opts, uint32_t version);
vrc_result vrc_cache_load_options_init(vrc_cache_load_options *opts, uint32_t version);
vrc_result vrc_cache_save(const vrc_cache *cache, const char *path,
                          const vrc_cache_save_options *opts);
vrc_result vrc_cache_load(vrc_cache **out, const char *path, const vrc_cache_load_options *opts);
vrc_result vrc_cache_load_memory(vrc_cache **out, const void *data, size_t size,
                                 const vrc_cache_load_options *opts);
"""

# vrc/exr.h
EXR = r"""
typedef enum vrc_exr_pixel_type {
    VRC_EXR_PIXEL_DEFAULT = 0, VRC_EXR_PIXEL_HALF = 1, VRC_EXR_PIXEL_FLOAT = 2
} vrc_exr_pixel_type;
typedef enum vrc_exr_compression {
    VRC_EXR_COMPRESSION_DEFAULT = 0, VRC_EXR_COMPRESSION_NONE = 1, VRC_EXR_COMPRESSION_RLE = 2,
    VRC_EXR_COMPRESSION_ZIPS = 3, VRC_EXR_COMPRESSION_ZIP = 4, VRC_EXR_COMPRESSION_PIZ = 5
} vrc_exr_compression;
typedef struct vrc_exr_options {
    uint32_t version;
    uint32_t flags;
    uint32_t pixel_type;
    uint32_t compression;
} vrc_exr_options;
#define VRC_EXR_OPTIONS_VERSION 1
vrc_result vrc_exr_options_init(vrc_exr_options *opts, uint32_t version);
vrc_result vrc_image_write_exr(const vrc_image *image, const char *path,
                               const vrc_exr_options *opts);
vrc_result vrc_export_deep_exr(const vrc_cache *cache, const vrc_tf *tf, const char *path,
                               const vrc_composite_options *opts);
"""

# vrc/image.h, 0.2: in-memory PNG
PNG_ENCODE = r"""
typedef enum vrc_png_preset {
    VRC_PNG_PRESET_DEFAULT = 0, VRC_PNG_PRESET_FAST = 1, VRC_PNG_PRESET_SMALL = 2
} vrc_png_preset;
typedef struct vrc_png_options {
    uint32_t version;
    uint32_t flags;
    uint32_t preset;
    int32_t zlib_level;
} vrc_png_options;
#define VRC_PNG_OPTIONS_VERSION 1
vrc_result vrc_png_options_init(vrc_png_options *opts, uint32_t version);
vrc_result vrc_image_encode_png(const vrc_image *image, const float background[3],
                                const vrc_png_options *opts, uint8_t *buffer,
                                size_t capacity, size_t *size);
vrc_result vrc_image_encode_png_alloc(const vrc_image *image, const float background[3],
                                      const vrc_png_options *opts, uint8_t **out,
                                      size_t *size);
"""

# vrc/progressive.h
PROGRESSIVE = r"""
typedef struct vrc_composite_state vrc_composite_state;
vrc_result vrc_composite_state_create(vrc_composite_state **out, const vrc_cache *cache,
                                      const vrc_composite_options *opts);
vrc_result vrc_composite_state_update(vrc_composite_state *state, vrc_image *image, const vrc_tf *tf,
                                      uint64_t *changed);
vrc_result vrc_composite_state_update_coarse(vrc_composite_state *state, vrc_image *image, const vrc_tf *tf,
                                             int32_t k, uint64_t *changed);
void vrc_composite_state_reset(vrc_composite_state *state);
void vrc_composite_state_free(vrc_composite_state *state);
vrc_result vrc_composite_coarse(vrc_image *image, const vrc_cache *cache, const vrc_tf *tf, int32_t k,
                                const vrc_composite_options *opts);
vrc_result vrc_composite_refine(vrc_image *image, const vrc_cache *cache, const vrc_tf *tf, int32_t k,
                                const vrc_composite_options *opts);
vrc_result vrc_cache_build_coarse(vrc_cache **out, const vrc_volume *volume, const vrc_camera *camera,
                                  int32_t k, const vrc_build_options *opts);
vrc_result vrc_composite_coarse_view(vrc_image *image, const vrc_cache *coarse, const vrc_tf *tf,
                                     int32_t k, const vrc_composite_options *opts);
vrc_result vrc_composite_coarse_grid(vrc_image *grid, const vrc_cache *cache, const vrc_tf *tf, int32_t k,
                                     const vrc_composite_options *opts);
"""

# host.h: embedding in a host renderer
HOST = r"""
typedef enum vrc_depth_range {
    VRC_DEPTH_RANGE_NEGATIVE_ONE_TO_ONE = 0, VRC_DEPTH_RANGE_ZERO_TO_ONE = 1
} vrc_depth_range;
#define VRC_CAMERA_NDC_Y_DOWN 1
typedef struct vrc_camera_matrix_options {
    uint32_t version;
    uint32_t depth_range;
    uint32_t flags;
    uint32_t reserved;
} vrc_camera_matrix_options;
#define VRC_CAMERA_MATRIX_OPTIONS_VERSION 1
vrc_result vrc_camera_matrix_options_init(vrc_camera_matrix_options *opts, uint32_t version);
vrc_result vrc_camera_from_matrices(vrc_camera **out, const double view[16], const double projection[16],
                                    int32_t width, int32_t height, const vrc_camera_matrix_options *opts);
int vrc_camera_has_matrices(const vrc_camera *camera);
typedef enum vrc_depth_convention { VRC_DEPTH_BUFFER = 0, VRC_DEPTH_DISTANCE = 1 } vrc_depth_convention;
#define VRC_DEPTH_BOTTOM_UP 1
#define VRC_DEPTH_NO_HIT_SET 2
vrc_result vrc_volume_set_model_matrix(vrc_volume *volume, const double model[16]);
typedef struct vrc_pick {
    uint32_t version;
    uint32_t hit;
    uint32_t sample;
    uint32_t density;
    double   distance;
    double   world[3];
    double   voxel_value;
} vrc_pick;
#define VRC_PICK_VERSION 1
vrc_result vrc_cache_pick(const vrc_cache *cache, const vrc_tf *tf, int32_t x, int32_t y,
                          const vrc_composite_options *opts, vrc_pick *pick);
typedef enum vrc_buffer_format { VRC_BUFFER_RGBA8 = 1, VRC_BUFFER_RGBA32F = 2 } vrc_buffer_format;
#define VRC_BUFFER_FLIP_Y 1
#define VRC_BUFFER_STRAIGHT_ALPHA 2
typedef struct vrc_host_buffer {
    uint32_t version;
    uint32_t format;
    uint32_t flags;
    int32_t  width;
    int32_t  height;
    uint32_t reserved;
    size_t   stride;
    void    *pixels;
} vrc_host_buffer;
#define VRC_HOST_BUFFER_VERSION 1
vrc_result vrc_host_buffer_init(vrc_host_buffer *buffer, uint32_t version);
vrc_result vrc_composite_to_buffer(const vrc_host_buffer *buffer, const vrc_cache *cache, const vrc_tf *tf,
                                   const vrc_composite_options *opts);
"""

# vrc/distributed.h (since 0.2): tiles, bricks, partial images
DISTRIBUTED = """
vrc_result vrc_camera_crop(vrc_camera **out, const vrc_camera *camera, const int32_t rect[4]);
int vrc_camera_crop_rect(const vrc_camera *camera, int32_t rect[4], int32_t full[2]);
typedef struct vrc_volume_region {
    uint32_t version;
    uint32_t flags;
    int32_t  whole_dims[3];
    int32_t  offset[3];
    int32_t  box_lo[3];
    int32_t  box_hi[3];
} vrc_volume_region;
#define VRC_VOLUME_REGION_VERSION 1
vrc_result vrc_volume_region_init(vrc_volume_region *region, uint32_t version);
vrc_result vrc_volume_set_region(vrc_volume *volume, const vrc_volume_region *region);
vrc_result vrc_brick_entry(double *entry, int32_t stride, const vrc_volume *brick,
                           const vrc_camera *camera, const vrc_build_options *opts);
vrc_result vrc_partials_merge(vrc_image *out, const vrc_image *const *partials,
                              const double *const *entries, size_t n, const float background[4]);
"""

# vrc/gradient.h (issue 11): gradient magnitude, gradient opacity, 2D TFs
GRADIENT = r"""
#define VRC_BUILD_GRADIENT_MAGNITUDE 16
#define VRC_GRADIENT_OPACITY_MAX_POINTS 4096
#define VRC_TF2D_MAX_WIDGETS 64
typedef enum vrc_tf2d_widget_kind { VRC_TF2D_RECTANGLE = 1, VRC_TF2D_TRIANGLE = 2 } vrc_tf2d_widget_kind;
typedef struct vrc_tf2d vrc_tf2d;
typedef struct vrc_tf2d_widget {
    uint32_t kind; uint32_t reserved; double density[2]; double magnitude[2];
    float rgba[4]; float falloff; float reserved2;
} vrc_tf2d_widget;
typedef struct vrc_tf2d_axes {
    uint32_t domain; uint32_t density_bins; uint32_t magnitude_bins; uint32_t reserved;
    double density_range[2]; double magnitude_max;
} vrc_tf2d_axes;
vrc_result vrc_volume_gradient_max(const vrc_volume *volume, double *gmax);
vrc_result vrc_volume_set_gradient_max(vrc_volume *volume, double gmax);
const char *vrc_composite_path(void);
int32_t vrc_default_threads(void);
vrc_result vrc_cache_gradient_max(const vrc_cache *cache, double *gmax);
vrc_result vrc_cache_read_ray_gm(const vrc_cache *cache, int32_t x, int32_t y, uint32_t *index,
                                 uint16_t *density, uint8_t *record, uint8_t *gmag, size_t capacity,
                                 size_t *count);
vrc_result vrc_tf_with_gradient_opacity(vrc_tf **out, const vrc_tf *tf, const float *points_xa, size_t n);
size_t vrc_tf_gradient_opacity(const vrc_tf *tf, const float **points_xa);
vrc_result vrc_tf2d_from_widgets(vrc_tf2d **out, const vrc_tf2d_axes *axes, const vrc_tf2d_widget *widgets,
                                 size_t n);
vrc_result vrc_tf2d_parse(vrc_tf2d **out, const char *text, size_t len);
vrc_result vrc_tf2d_load(vrc_tf2d **out, const char *path);
void vrc_tf2d_free(vrc_tf2d *tf);
const float *vrc_tf2d_table(const vrc_tf2d *tf, vrc_tf2d_axes *axes);
vrc_result vrc_composite_tf2d(vrc_image *image, const vrc_cache *cache, const vrc_tf2d *tf,
                              const vrc_composite_options *opts);
vrc_result vrc_render_direct_tf2d(vrc_image *image, const vrc_volume *volume, const vrc_camera *camera,
                                  const vrc_tf2d *tf, const vrc_build_options *build_opts,
                                  const vrc_composite_options *opts);
"""

OPTIONAL = [DISTRIBUTED, HOST, PROGRESSIVE, CACHE_EXTRA, COMPOSITE_EXTRA, PHANTOM, VOLUME_FILE, TF_FILE, CACHE_FILE, EXR,
            ORIENTATION, PNG_ENCODE, GRADIENT]

# Structs whose layout tests/test_abi.py checks against the real headers,
# with the header that declares each.
STRUCTS = {
    "vrc_volume_desc": "vrc/volume.h",
    "vrc_volume_geometry": "vrc/volume.h",
    "vrc_camera_options": "vrc/camera.h",
    "vrc_shading": "vrc/shading.h",
    "vrc_build_options": "vrc/cache.h",
    "vrc_cache_stats": "vrc/cache.h",
    "vrc_composite_options": "vrc/composite.h",
    "vrc_volume_load_options": "vrc/volume_file.h",
    "vrc_tf_load_options": "vrc/tf_file.h",
    "vrc_cache_save_options": "vrc/cache_file.h",
    "vrc_cache_load_options": "vrc/cache_file.h",
    "vrc_exr_options": "vrc/exr.h",
    "vrc_png_options": "vrc/image.h",
    "vrc_camera_matrix_options": "vrc/host.h",
    "vrc_pick": "vrc/host.h",
    "vrc_host_buffer": "vrc/host.h",
    "vrc_volume_region": "vrc/distributed.h",
    "vrc_tf2d_widget": "vrc/gradient.h",
    "vrc_tf2d_axes": "vrc/gradient.h",
}
