/* lib/version.c - the run-time version. */
#include "internal.h"

void vrc_version(int *major, int *minor, int *patch)
{
    if (major) *major = VRC_VERSION_MAJOR;
    if (minor) *minor = VRC_VERSION_MINOR;
    if (patch) *patch = VRC_VERSION_PATCH;
}

const char *vrc_version_string(void)
{
    return VRC_VERSION_STRING;
}
