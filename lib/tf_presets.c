/* lib/tf_presets.c - built-in transfer functions, written as control
 * points in the text form of tf_file.h over densities 0..1. */
#include "tf_file_internal.h"

#include <stdio.h>
#include <string.h>

static const struct { const char *name, *points; } presets[] = {
    /* A plain ramp: dark and clear to white and fairly opaque. */
    { "grayscale", "0:0,0,0,0; 1:1,1,1,0.6" },
    /* Skin from 8-bit CT (density ~0.14 up), bone a little denser. */
    { "skin", "0:0,0,0,0; 0.12:0.75,0.45,0.35,0; 0.2:0.93,0.7,0.58,0.3; "
              "0.45:0.96,0.8,0.7,0.35; 0.6:1,0.95,0.88,0.6; 1:1,1,1,0.8" },
    /* Bone only: clear below ~0.42, ivory and opaque above. */
    { "bone", "0:0,0,0,0; 0.42:0.85,0.75,0.6,0; 0.52:0.95,0.9,0.8,0.5; 1:1,1,1,0.9" },
    /* Moreland's diverging blue-grey-red colour map, opacity ramp. */
    { "cool-warm", "0:0.230,0.299,0.754,0; 0.5:0.865,0.865,0.865,0.25; 1:0.706,0.016,0.150,0.5" },
    /* Black body: black, red, yellow, white. */
    { "hot", "0:0,0,0,0; 0.375:0.9,0,0,0.15; 0.75:1,0.9,0,0.4; 1:1,1,1,0.7" },
    /* A hue sweep, for seeing every density band apart. */
    { "rainbow", "0:0.2,0,0.6,0; 0.2:0,0.2,1,0.1; 0.4:0,0.9,0.9,0.2; 0.6:0.1,0.9,0.1,0.3; "
                 "0.8:1,0.85,0,0.45; 1:1,0.1,0,0.6" },
};

#define N_PRESETS (sizeof presets / sizeof presets[0])

const char *vrc_tf_preset_name(size_t i)
{
    return i < N_PRESETS ? presets[i].name : NULL;
}

const char *vrc_tf_preset_text(size_t i)
{
    return i < N_PRESETS ? presets[i].points : NULL;
}

vrc_result vrc_tf_preset(vrc_tf **out, const char *name)
{
    size_t i;
    char list[256] = "";
    VRC__CHECK_ARG(out != NULL, "out");
    *out = NULL;
    VRC__CHECK_ARG(name != NULL, "name");
    for (i = 0; i < N_PRESETS; i++)
        if (strcmp(name, presets[i].name) == 0)
            return vrc_tf_parse(out, presets[i].points, strlen(presets[i].points),
                                VRC_TF_FORMAT_TEXT, NULL);
    for (i = 0; i < N_PRESETS; i++) {
        size_t n = strlen(list);
        snprintf(list + n, sizeof list - n, "%s%s", i ? ", " : "", presets[i].name);
    }
    return vrc__error(VRC_EINVAL, "vrc_tf_preset: unknown preset \"%.60s\" (known: %s)", name, list);
}
