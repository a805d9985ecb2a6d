/* tests/cpp/test_util.hpp - small helpers shared by the C++ tests. */
#ifndef VRC_TESTS_CPP_TEST_UTIL_HPP
#define VRC_TESTS_CPP_TEST_UTIL_HPP

#include <vrc/vrc.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

namespace vt {

inline int &failures()
{
    static int n = 0;
    return n;
}
inline int &checks()
{
    static int n = 0;
    return n;
}

#define VT_CHECK(cond, ...)                                                     \
    do {                                                                        \
        ++vt::checks();                                                         \
        if (!(cond)) {                                                          \
            ++vt::failures();                                                   \
            std::fprintf(stderr, "FAIL %s:%d: %s: ", __FILE__, __LINE__, #cond); \
            std::fprintf(stderr, __VA_ARGS__);                                  \
            std::fprintf(stderr, "\n");                                         \
        }                                                                       \
    } while (0)

/* A vrc call that must succeed; on failure report it and its message. */
#define VT_OK(call)                                                              \
    do {                                                                         \
        ++vt::checks();                                                          \
        vrc_result vt_rc_ = (call);                                              \
        if (vt_rc_ != VRC_OK) {                                                  \
            ++vt::failures();                                                    \
            std::fprintf(stderr, "FAIL %s:%d: %s -> %s (%s)\n", __FILE__, __LINE__, \
                         #call, vrc_result_string(vt_rc_), vrc_error_message());  \
        }                                                                        \
    } while (0)

inline int finish(const char *name)
{
    std::printf("%s: %d checks, %d failures\n", name, checks(), failures());
    return failures() ? 1 : 0;
}

struct VolumeFree { void operator()(vrc_volume *v) const { vrc_volume_free(v); } };
struct CameraFree { void operator()(vrc_camera *c) const { vrc_camera_free(c); } };
struct TfFree { void operator()(vrc_tf *t) const { vrc_tf_free(t); } };
struct ImageFree { void operator()(vrc_image *i) const { vrc_image_free(i); } };
struct CacheFree { void operator()(vrc_cache *c) const { vrc_cache_free(c); } };
using VolumePtr = std::unique_ptr<vrc_volume, VolumeFree>;
using CameraPtr = std::unique_ptr<vrc_camera, CameraFree>;
using TfPtr = std::unique_ptr<vrc_tf, TfFree>;
using ImagePtr = std::unique_ptr<vrc_image, ImageFree>;
using CachePtr = std::unique_ptr<vrc_cache, CacheFree>;

/* A vrc volume over `bytes` (copied by vrc). NULL on failure (reported). */
inline VolumePtr make_volume(const void *voxels, size_t bytes, uint32_t type, const int dims[3],
                             const double spacing[3], const double window[2])
{
    vrc_volume_desc desc = VRC_VOLUME_DESC_INIT;
    desc.voxel_type = type;
    for (int a = 0; a < 3; ++a) {
        desc.dims[a] = dims[a];
        desc.spacing[a] = spacing ? spacing[a] : 0.0;
    }
    if (window) {
        desc.window[0] = window[0];
        desc.window[1] = window[1];
    }
    vrc_volume *v = nullptr;
    VT_OK(vrc_volume_create(&v, voxels, bytes, &desc));
    return VolumePtr(v);
}

/* Tiny deterministic generator (xorshift64*), so runs are reproducible. */
struct Rng {
    uint64_t s;
    explicit Rng(uint64_t seed) : s(seed ? seed : 0x9E3779B97F4A7C15ull) {}
    uint64_t next()
    {
        s ^= s >> 12;
        s ^= s << 25;
        s ^= s >> 27;
        return s * 0x2545F4914F6CDD1Dull;
    }
    double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
};

} // namespace vt

#endif
