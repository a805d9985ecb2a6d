/* fuzz/fuzz_tf_file.c - every transfer-function format from memory. The
 * first byte picks the format (0 = detection) and the table size, the
 * rest is the text. */
#include "vrc.h"

#include <stddef.h>
#include <stdint.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    vrc_tf_load_options o = VRC_TF_LOAD_OPTIONS_INIT;
    vrc_tf *tf = NULL;
    uint32_t format;
    vrc_result rc;
    if (size < 1) return 0;
    format = (data[0] & 0x3fu) % (VRC_TF_FORMAT_LAST + 1u); /* every format, AUTO included */
    o.entries = (data[0] & 0x80) ? 7 : 0;
    if (data[0] & 0x40) o.preset = "Cool to Warm";
    rc = vrc_tf_parse(&tf, (const char *)data + 1, size - 1, format, &o);
    if (rc == VRC_OK) {
        size_t i, n = vrc_tf_entries(tf);
        const float *t = vrc_tf_table(tf);
        if (n != (o.entries ? o.entries : 256)) __builtin_trap();
        for (i = 0; i < 4 * n; i++)
            if (!(t[i] >= 0.0f && t[i] <= 1.0f)) __builtin_trap();
    } else if (tf != NULL) {
        __builtin_trap();
    }
    vrc_tf_free(tf);
    return 0;
}
