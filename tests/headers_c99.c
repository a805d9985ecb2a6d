/* Built with -std=c99 -pedantic -Werror: the public headers are plain C99. */
#include <vrc/vrc.h>

int main(void)
{
    vrc_build_options o = VRC_BUILD_OPTIONS_INIT;
    vrc_composite_options c = VRC_COMPOSITE_OPTIONS_INIT;
    return (int)(o.version != VRC_BUILD_OPTIONS_VERSION) + (int)(c.version != VRC_COMPOSITE_OPTIONS_VERSION);
}
