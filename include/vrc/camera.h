/* vrc/camera.h - pinhole and orthographic cameras that generate the rays. */
#ifndef VRC_CAMERA_H
#define VRC_CAMERA_H

#include "common.h"
#include "volume.h"

VRC_BEGIN_DECLS

/** A camera: a view, a projection and an image size. Opaque.
 *  Threading: immutable once created; may be read from many threads. */
typedef struct vrc_camera vrc_camera;

typedef enum vrc_projection {
    VRC_PROJECTION_PERSPECTIVE  = 0,
    VRC_PROJECTION_ORTHOGRAPHIC = 1
} vrc_projection;

/** Projection and image size of a camera. Zero fields take defaults. */
typedef struct vrc_camera_options {
    uint32_t version;      /**< VRC_CAMERA_OPTIONS_VERSION */
    uint32_t projection;   /**< a vrc_projection; 0 = perspective */
    int32_t  width;        /**< image width in pixels; 0 = 512 */
    int32_t  height;       /**< image height in pixels; 0 = width */
    double   fovy_degrees; /**< perspective: vertical field of view; 0 = 30 */
    /** Orthographic: world-space height of the view. 0 = with
     *  vrc_camera_orbit, the volume's bounding sphere fills the view; with
     *  vrc_camera_look_at, the eye-target distance times tan(15 deg) * 2. */
    double   ortho_height;
    /* ---- version 2 ---- */
    /** Turn the camera about its view direction by this many degrees
     *  (positive: its up vector turns toward its right), e.g. 180 for a
     *  volume whose slices run from the top down. 0 = none. */
    double   roll_degrees;
} vrc_camera_options;

/** Version 1 is the same struct without roll_degrees; the library accepts
 *  both and reads only the fields of the version it is given. */
#define VRC_CAMERA_OPTIONS_VERSION 2
#define VRC_CAMERA_OPTIONS_INIT { VRC_CAMERA_OPTIONS_VERSION, 0, 0, 0, 0.0, 0.0, 0.0 }

/** Fill *opts with defaults. VRC_EVERSION for a newer version.
 *  Threading: any thread. */
VRC_API vrc_result vrc_camera_options_init(vrc_camera_options *opts, uint32_t version);

/** Camera at `eye` looking at `target`, with `up` giving the image's up
 *  direction (as gluLookAt / glm::lookAt). opts may be NULL.
 *
 *  Rays: pixel (px, py), with row 0 at the top, gets the ray through its
 *  centre (px + 0.5, py + 0.5). Perspective rays start at the eye;
 *  orthographic rays start on the plane through the eye and run along the
 *  view direction.
 *
 *  Errors: VRC_EINVAL (NULL out, eye == target, up parallel to the view,
 *  non-finite values, fov outside (0, 180)), VRC_ELIMIT (width or height
 *  above 16384), VRC_ENOMEM. Threading: any thread. */
VRC_API vrc_result vrc_camera_look_at(vrc_camera **out, const double eye[3],
                                      const double target[3], const double up[3],
                                      const vrc_camera_options *opts);

/** Camera orbiting the centre of the volume's box (vrc_volume_center),
 *  in world space: +z is up. Azimuth 0 and elevation 0 look at the front:
 *  for a volume in RAS or LPS (vrc_volume_geometry.space), the eye is on
 *  the anterior side, as Slicer's default 3D view; for a volume without a
 *  space (raw voxels, the default convention), it is on the -y side
 *  looking along +y, as LPS would put the front. Positive azimuth turns
 *  the eye counter-clockwise around +z seen from above (toward the
 *  patient's left); positive elevation raises it toward +z (clamped to
 *  +-89.9). zoom 1 fits the sphere around the volume's box in the view; 2
 *  is twice as close. opts may be NULL. Errors as vrc_camera_look_at, and
 *  VRC_EINVAL for zoom outside [1e-6, 1e6]. Threading: any thread. */
VRC_API vrc_result vrc_camera_orbit(vrc_camera **out, const vrc_volume *volume,
                                    double azimuth_degrees, double elevation_degrees,
                                    double zoom, const vrc_camera_options *opts);

/** Named views (since 0.2), as 3D Slicer's view presets. */
typedef enum vrc_view {
    VRC_VIEW_ANTERIOR  = 1, /**< eye in front (anterior), up superior: the face */
    VRC_VIEW_POSTERIOR = 2, /**< eye behind, up superior */
    VRC_VIEW_LEFT      = 3, /**< eye on the patient's left, up superior */
    VRC_VIEW_RIGHT     = 4, /**< eye on the patient's right, up superior */
    VRC_VIEW_SUPERIOR  = 5, /**< eye above, looking down, posterior up */
    VRC_VIEW_INFERIOR  = 6  /**< eye below, looking up, anterior up */
} vrc_view;

/** Camera looking at the centre of the volume's box from one of the named
 *  sides, at the distance of vrc_camera_orbit with this zoom. The sides
 *  are anatomical: for RAS data anterior is +y, for LPS data -y; a volume
 *  without a space is taken as LPS, so its anterior view is the orbit's
 *  azimuth 0. opts (may be NULL) gives the projection, size and roll.
 *  Errors: VRC_EINVAL (NULL, unknown view, zoom outside [1e-6, 1e6]), and those of
 *  vrc_camera_look_at. Threading: any thread. */
VRC_API vrc_result vrc_camera_view(vrc_camera **out, const vrc_volume *volume, uint32_t view,
                                   double zoom, const vrc_camera_options *opts);

/** "anterior", "posterior", "left", "right", "superior", "inferior", or
 *  "none" for another value. Threading: any thread. */
VRC_API const char *vrc_view_name(uint32_t view);

/** The vrc_view of a name (case-insensitive), 0 for NULL or an unknown
 *  name. Threading: any thread. */
VRC_API uint32_t vrc_view_from_name(const char *name);

/** Release a camera. NULL is fine. Threading: one thread per handle. */
VRC_API void vrc_camera_free(vrc_camera *camera);

/** Image width / height in pixels. NULL handle: 0 (see vrc/errors.h).
 *  Threading: any thread. */
VRC_API int32_t vrc_camera_width(const vrc_camera *camera);
VRC_API int32_t vrc_camera_height(const vrc_camera *camera);

/** The projection (a vrc_projection). NULL handle: 0. Threading: any
 *  thread. */
VRC_API uint32_t vrc_camera_projection(const vrc_camera *camera);

/** The world-to-eye matrix, column-major as OpenGL and GLM store it
 *  (equal to glm::lookAt(eye, target, up)). NULL handle: all zeros.
 *  Threading: any thread. */
VRC_API void vrc_camera_view_matrix(const vrc_camera *camera, double m[16]);

/** The projection matrix, column-major, for the given near and far
 *  distances (equal to glm::perspective(fovy, w/h, near, far) or
 *  glm::ortho(-w/2, w/2, -h/2, h/2, near, far) in world units). The
 *  raycaster itself needs no near or far plane. NULL handle: all zeros.
 *  Threading: any thread. */
VRC_API void vrc_camera_projection_matrix(const vrc_camera *camera, double near_distance,
                                          double far_distance, double m[16]);

/** The ray of the image point (x, y) in pixels, where (px + 0.5, py + 0.5)
 *  is the centre of pixel (px, py). `direction` has unit length.
 *  NULL handle: both zero. Threading: any thread. */
VRC_API void vrc_camera_ray(const vrc_camera *camera, double x, double y,
                            double origin[3], double direction[3]);

/** The eye position and unit view direction. NULL handle: both zero.
 *  Threading: any thread. */
VRC_API void vrc_camera_eye(const vrc_camera *camera, double eye[3], double forward[3]);

VRC_END_DECLS

#endif /* VRC_CAMERA_H */
