/* vrc/vrc.h - the umbrella header of vrc, the volume ray-sample cache.
 *
 * Build a cache once per view (vrc_cache_build), then composite it on
 * every transfer-function change (vrc_composite). See README.md. */
#ifndef VRC_VRC_H
#define VRC_VRC_H

#include "common.h"
#include "errors.h"
#include "version.h"
#include "volume.h"
#include "camera.h"
#include "tf.h"
#include "shading.h"
#include "image.h"
#include "cache.h"
#include "thread_pool.h"
#include "composite.h"
#include "progressive.h"
#include "cache_file.h"
#include "exr.h"
#include "phantom.h"
#include "volume_file.h"
#include "tf_file.h"
#include "host.h"
#include "distributed.h"
#include "gradient.h"

#endif /* VRC_VRC_H */
