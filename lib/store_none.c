/* lib/store_none.c - NONE: densities only, emission-absorption. */
#include "internal.h"

#define VRC__STORE_RECORD_BYTES 0
#include "composite_loop.h"
#include "composite_loop_preint.h"
#include "composite_loop_gm.h"

/* gradient opacity or a 2D TF take their own loop (composite_loop_gm.h);
 * pre-integration and the plain loop composite_rows_any picks */
static void store_rows(const vrc__composite_job *job, int32_t y0, int32_t y1)
{
    if (job->gm) composite_rows_gm(job, y0, y1);
    else composite_rows_any(job, y0, y1);
}

const vrc__store vrc__store_none = { VRC_STORAGE_NONE, 0, 0, { 0, 0 }, NULL, store_rows };

const vrc__store *vrc__store_for(uint32_t kind)
{
    switch (kind) {
    case VRC_STORAGE_PRESHADE: return &vrc__store_preshade;
    case VRC_STORAGE_REFLECTION_CUBE: return &vrc__store_cube;
    case VRC_STORAGE_NONE: return &vrc__store_none;
    default: return NULL;
    }
}
