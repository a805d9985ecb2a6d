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

/** Camera orbiting the volume's centre (the origin). The volume's +z axis
 *  is up. Azimuth 0 and elevation 0 look along +y (from the -y side);
 *  positive azimuth turns the eye counter-clockwise around +z seen from
 *  above; positive elevation raises it toward +z (clamped to +-89.9).
 *  zoom 1 fits the volume's bounding sphere in the view; 2 is twice as
 *  close. opts may be NULL. Errors as vrc_camera_look_at, and VRC_EINVAL
 *  for zoom <= 0. Threading: any thread. */
VRC_API vrc_result vrc_camera_orbit(vrc_camera **out, const vrc_volume *volume,
                                    double azimuth_degrees, double elevation_degrees,
                                    double zoom, const vrc_camera_options *opts);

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
