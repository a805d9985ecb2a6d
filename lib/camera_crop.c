/* lib/camera_crop.c - a camera cut to a rectangle of its pixels
 * (vrc/distributed.h): a tile's build casts only its own rays, each the
 * whole view's ray of the same pixel, bit for bit (camera.c adds the
 * crop's offset to the pixel and divides by the whole view's size). */
#include "internal.h"

#include <string.h>

vrc_result vrc_camera_crop(vrc_camera **out, const vrc_camera *camera, const int32_t rect[4])
{
    vrc_camera *c;
    int32_t fw, fh;
    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(camera != NULL, "camera");
    VRC__CHECK_ARG(rect != NULL, "rect");
    if (rect[0] < 0 || rect[1] < 0 || rect[2] < 1 || rect[3] < 1 || rect[2] > camera->width - rect[0] ||
        rect[3] > camera->height - rect[1])
        return vrc__error(VRC_EINVAL, "vrc_camera_crop: rectangle (%d, %d, %d, %d) is empty or outside the %dx%d image",
                          (int)rect[0], (int)rect[1], (int)rect[2], (int)rect[3], (int)camera->width,
                          (int)camera->height);
    c = (vrc_camera *)vrc__malloc(sizeof *c);
    if (!c) return vrc__error(VRC_ENOMEM, "vrc_camera_crop: out of memory");
    memcpy(c, camera, sizeof *c);
    fw = camera->full_width ? camera->full_width : camera->width;
    fh = camera->full_width ? camera->full_height : camera->height;
    c->crop_x = camera->crop_x + rect[0]; /* a crop of a crop: of the original */
    c->crop_y = camera->crop_y + rect[1];
    c->full_width = fw;
    c->full_height = fh;
    c->width = rect[2];
    c->height = rect[3];
    *out = c;
    vrc__clear_error();
    return VRC_OK;
}

int vrc_camera_crop_rect(const vrc_camera *camera, int32_t rect[4], int32_t full[2])
{
    if (!camera || !camera->full_width) return 0;
    if (rect) {
        rect[0] = camera->crop_x;
        rect[1] = camera->crop_y;
        rect[2] = camera->width;
        rect[3] = camera->height;
    }
    if (full) {
        full[0] = camera->full_width;
        full[1] = camera->full_height;
    }
    return 1;
}
