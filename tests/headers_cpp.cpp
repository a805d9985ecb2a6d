// Built as C++ with -pedantic -Werror: the public headers work from C++.
#include <vrc/vrc.h>

int main()
{
    vrc_build_options o = VRC_BUILD_OPTIONS_INIT;
    vrc_shading s = VRC_SHADING_INIT;
    const char *v = vrc_version_string();
    return (o.version == VRC_BUILD_OPTIONS_VERSION && s.version == VRC_SHADING_VERSION && v) ? 0 : 1;
}
