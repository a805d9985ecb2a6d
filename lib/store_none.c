/* lib/store_none.c - NONE: densities only, emission-absorption. */
#include "internal.h"

#define VRC__STORE_RECORD_BYTES 0
#include "composite_loop.h"
#include "composite_loop_preint.h"

const vrc__store vrc__store_none = { VRC_STORAGE_NONE, 0, 0, { 0, 0 }, NULL, composite_rows_any };

const vrc__store *vrc__store_for(uint32_t kind)
{
    switch (kind) {
    case VRC_STORAGE_PRESHADE: return &vrc__store_preshade;
    case VRC_STORAGE_REFLECTION_CUBE: return &vrc__store_cube;
    case VRC_STORAGE_NONE: return &vrc__store_none;
    default: return NULL;
    }
}
