/* fuzz/fuzz_volume_nrrd.c - NRRD headers and data from memory. Detached
 * data files are refused (no base_dir), so no file is opened; the voxel
 * limit keeps every input small. */
#include "vrc.h"

#include <stddef.h>
#include <stdint.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    vrc_volume_load_options o = VRC_VOLUME_LOAD_OPTIONS_INIT;
    vrc_volume *v = NULL;
    o.format = VRC_VOLUME_FORMAT_NRRD;
    o.max_voxels = (uint64_t)1 << 20;
    if (vrc_volume_load_memory(&v, data, size, &o) == VRC_OK) {
        int32_t dims[3];
        double w[2];
        vrc_volume_dims(v, dims);
        vrc_volume_window(v, w);
        if (dims[0] < 2 || dims[1] < 2 || dims[2] < 2 || w[0] == w[1]) __builtin_trap();
    } else if (v != NULL) {
        __builtin_trap();
    }
    vrc_volume_free(v);
    return 0;
}
