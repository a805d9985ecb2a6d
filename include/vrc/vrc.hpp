/* vrc/vrc.hpp - a header-only C++17 layer over the C API (since 0.2):
 * RAII handles, exceptions that carry the status and message, span-like
 * views of pixels and depths, and glm::mat4 / glm::dmat4 / glm::vec3 interop
 * when <glm/glm.hpp> is available (or VRC_HPP_GLM is defined to 1).
 * Nothing here is compiled into libvrc: it calls the C functions only. */
#ifndef VRC_VRC_HPP
#define VRC_VRC_HPP

#include "vrc.h"

#include <array>
#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#ifndef VRC_HPP_GLM
#  if defined(__has_include)
#    if __has_include(<glm/glm.hpp>)
#      define VRC_HPP_GLM 1
#    endif
#  endif
#endif
#if defined(VRC_HPP_GLM) && VRC_HPP_GLM
#  include <glm/glm.hpp>
#endif

namespace vrc {

/** A failed call: its vrc_result and the library's message. */
class error : public std::runtime_error {
public:
    error(vrc_result status, const std::string &message) : std::runtime_error(message), status_(status) {}
    vrc_result status() const noexcept { return status_; }

private:
    vrc_result status_;
};

/** Throw vrc::error unless rc is VRC_OK. */
inline void check(vrc_result rc, const char *what)
{
    if (rc != VRC_OK)
        throw error(rc, std::string(what) + ": " + vrc_result_string(rc) + ": " + vrc_error_message());
}

/** A contiguous view (pointer and size), as std::span for C++17. */
template <class T> class view {
public:
    constexpr view() noexcept = default;
    constexpr view(T *data, std::size_t size) noexcept : data_(data), size_(size) {}
    constexpr T *data() const noexcept { return data_; }
    constexpr std::size_t size() const noexcept { return size_; }
    constexpr bool empty() const noexcept { return size_ == 0; }
    constexpr T &operator[](std::size_t i) const noexcept { return data_[i]; }
    constexpr T *begin() const noexcept { return data_; }
    constexpr T *end() const noexcept { return data_ + size_; }

private:
    T *data_ = nullptr;
    std::size_t size_ = 0;
};

namespace detail {
template <class T, void (*Free)(T *)> struct deleter {
    void operator()(T *p) const noexcept { Free(p); }
};
template <class T, void (*Free)(T *)> using handle = std::unique_ptr<T, deleter<T, Free>>;
} // namespace detail

/** A 4x4 column-major matrix in doubles, as the C API takes it. */
using mat4 = std::array<double, 16>;

#if defined(VRC_HPP_GLM) && VRC_HPP_GLM
template <class M> inline mat4 to_mat4(const M &m)
{
    mat4 out{};
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) out[static_cast<std::size_t>(4 * c + r)] = static_cast<double>(m[c][r]);
    return out;
}
inline glm::dmat4 to_glm(const mat4 &m)
{
    glm::dmat4 out(1.0);
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) out[c][r] = m[static_cast<std::size_t>(4 * c + r)];
    return out;
}
#endif

class volume {
public:
    /** Voxels in memory (copied unless desc.flags has VRC_VOLUME_BORROW). */
    volume(const void *voxels, std::size_t bytes, const vrc_volume_desc &desc)
    {
        vrc_volume *v = nullptr;
        check(vrc_volume_create(&v, voxels, bytes, &desc), "vrc_volume_create");
        h_.reset(v);
    }
    /** A phantom of vrc/phantom.h. */
    static volume phantom(uint32_t kind, int32_t size, uint32_t voxel_type = VRC_VOXEL_U8)
    {
        vrc_volume *v = nullptr;
        check(vrc_volume_create_phantom(&v, kind, size, voxel_type), "vrc_volume_create_phantom");
        return volume(v);
    }
    /** A file (NRRD, MetaImage, ...); opts may be NULL. */
    static volume load(const std::string &path, const vrc_volume_load_options *opts = nullptr)
    {
        vrc_volume *v = nullptr;
        check(vrc_volume_load(&v, path.c_str(), opts), "vrc_volume_load");
        return volume(v);
    }
    void set_model_matrix(const mat4 &m) { check(vrc_volume_set_model_matrix(h_.get(), m.data()), "vrc_volume_set_model_matrix"); }
    void clear_model_matrix() { check(vrc_volume_set_model_matrix(h_.get(), nullptr), "vrc_volume_set_model_matrix"); }
#if defined(VRC_HPP_GLM) && VRC_HPP_GLM
    template <class M> void set_model_matrix(const M &m) { set_model_matrix(to_mat4(m)); }
#endif
    std::array<double, 3> center() const
    {
        std::array<double, 3> c{};
        vrc_volume_center(h_.get(), c.data());
        return c;
    }
    vrc_volume *get() const noexcept { return h_.get(); }

private:
    explicit volume(vrc_volume *v) { h_.reset(v); }
    detail::handle<vrc_volume, vrc_volume_free> h_;
};

class camera {
public:
    /** From the host's view and projection matrices (vrc/host.h). */
    camera(const mat4 &view, const mat4 &projection, int32_t width, int32_t height,
           uint32_t depth_range = VRC_DEPTH_RANGE_NEGATIVE_ONE_TO_ONE, uint32_t flags = 0)
    {
        vrc_camera_matrix_options o = VRC_CAMERA_MATRIX_OPTIONS_INIT;
        vrc_camera *c = nullptr;
        o.depth_range = depth_range;
        o.flags = flags;
        check(vrc_camera_from_matrices(&c, view.data(), projection.data(), width, height, &o), "vrc_camera_from_matrices");
        h_.reset(c);
    }
#if defined(VRC_HPP_GLM) && VRC_HPP_GLM
    template <class M>
    camera(const M &view, const M &projection, int32_t width, int32_t height,
           uint32_t depth_range = VRC_DEPTH_RANGE_NEGATIVE_ONE_TO_ONE, uint32_t flags = 0)
        : camera(to_mat4(view), to_mat4(projection), width, height, depth_range, flags)
    {
    }
#endif
    static camera look_at(const std::array<double, 3> &eye, const std::array<double, 3> &target,
                          const std::array<double, 3> &up, const vrc_camera_options *opts = nullptr)
    {
        vrc_camera *c = nullptr;
        check(vrc_camera_look_at(&c, eye.data(), target.data(), up.data(), opts), "vrc_camera_look_at");
        return camera(c);
    }
    static camera orbit(const volume &v, double azimuth, double elevation, double zoom = 1.0,
                        const vrc_camera_options *opts = nullptr)
    {
        vrc_camera *c = nullptr;
        check(vrc_camera_orbit(&c, v.get(), azimuth, elevation, zoom, opts), "vrc_camera_orbit");
        return camera(c);
    }
    int32_t width() const noexcept { return vrc_camera_width(h_.get()); }
    int32_t height() const noexcept { return vrc_camera_height(h_.get()); }
    /** The ray of image point (x, y) (pixel centres at + 0.5): origin, unit direction. */
    std::pair<std::array<double, 3>, std::array<double, 3>> ray(double x, double y) const
    {
        std::pair<std::array<double, 3>, std::array<double, 3>> r{};
        vrc_camera_ray(h_.get(), x, y, r.first.data(), r.second.data());
        return r;
    }
    vrc_camera *get() const noexcept { return h_.get(); }

private:
    explicit camera(vrc_camera *c) { h_.reset(c); }
    detail::handle<vrc_camera, vrc_camera_free> h_;
};

class tf {
public:
    /** From `entries` RGBA quadruples (straight colour, opacity per unit length). */
    explicit tf(view<const float> rgba)
    {
        vrc_tf *t = nullptr;
        check(vrc_tf_create(&t, rgba.data(), rgba.size() / 4), "vrc_tf_create");
        h_.reset(t);
    }
    static tf load(const std::string &path, const vrc_tf_load_options *opts = nullptr)
    {
        vrc_tf *t = nullptr;
        check(vrc_tf_load(&t, path.c_str(), opts), "vrc_tf_load");
        return tf(t);
    }
    vrc_tf *get() const noexcept { return h_.get(); }

private:
    explicit tf(vrc_tf *t) { h_.reset(t); }
    detail::handle<vrc_tf, vrc_tf_free> h_;
};

class image {
public:
    image(int32_t width, int32_t height)
    {
        vrc_image *i = nullptr;
        check(vrc_image_create(&i, width, height), "vrc_image_create");
        h_.reset(i);
    }
    int32_t width() const noexcept { return vrc_image_width(h_.get()); }
    int32_t height() const noexcept { return vrc_image_height(h_.get()); }
    /** Premultiplied RGBA floats, row 0 at the top. */
    view<float> pixels() noexcept { return view<float>(vrc_image_data(h_.get()), 4 * count()); }
    view<const float> pixels() const noexcept { return view<const float>(vrc_image_data_const(h_.get()), 4 * count()); }
    void write_png(const std::string &path) const { check(vrc_image_write_png(h_.get(), path.c_str(), nullptr), "vrc_image_write_png"); }
    vrc_image *get() const noexcept { return h_.get(); }

private:
    std::size_t count() const noexcept { return static_cast<std::size_t>(width()) * static_cast<std::size_t>(height()); }
    detail::handle<vrc_image, vrc_image_free> h_;
};

/** A host depth image for a build (depth in). */
struct depth_in {
    view<const float> values;                 /**< width * height (or stride * height) */
    uint32_t convention = VRC_DEPTH_BUFFER;
    uint32_t flags = 0;
    int32_t stride = 0;
};

class cache {
public:
    cache(const volume &v, const camera &c, vrc_build_options opts = default_build())
    {
        vrc_cache *k = nullptr;
        check(vrc_cache_build(&k, v.get(), c.get(), &opts), "vrc_cache_build");
        h_.reset(k);
    }
    /** Built with the host's depth: rays stop there. */
    cache(const volume &v, const camera &c, const depth_in &depth, vrc_build_options opts = default_build())
    {
        vrc_cache *k = nullptr;
        opts.depth = depth.values.data();
        opts.depth_convention = depth.convention;
        opts.depth_flags = depth.flags;
        opts.depth_stride = depth.stride;
        check(vrc_cache_build(&k, v.get(), c.get(), &opts), "vrc_cache_build");
        h_.reset(k);
    }
    static vrc_build_options default_build() noexcept
    {
        vrc_build_options o = VRC_BUILD_OPTIONS_INIT;
        return o;
    }
    static vrc_composite_options default_composite() noexcept
    {
        vrc_composite_options o = VRC_COMPOSITE_OPTIONS_INIT;
        return o;
    }
    int32_t width() const noexcept { return vrc_cache_width(h_.get()); }
    int32_t height() const noexcept { return vrc_cache_height(h_.get()); }
    void composite(image &out, const tf &t, const vrc_composite_options &opts = default_composite()) const
    {
        check(vrc_composite(out.get(), h_.get(), t.get(), &opts), "vrc_composite");
    }
    /** Straight into a host buffer (vrc/host.h). */
    void composite(const vrc_host_buffer &buffer, const tf &t, const vrc_composite_options &opts = default_composite()) const
    {
        check(vrc_composite_to_buffer(&buffer, h_.get(), t.get(), &opts), "vrc_composite_to_buffer");
    }
    /** The image and a depth out of the given convention into `depth` (width * height floats). */
    void composite(image &out, const tf &t, view<float> depth, uint32_t convention,
                   vrc_composite_options opts = default_composite()) const
    {
        if (depth.size() < static_cast<std::size_t>(width()) * static_cast<std::size_t>(height()))
            throw error(VRC_EINVAL, "vrc::cache::composite: the depth view is smaller than the image");
        opts.depth_out = depth.data();
        opts.depth_convention = convention;
        composite(out, t, opts);
    }
    vrc_pick pick(const tf &t, int32_t x, int32_t y, const vrc_composite_options *opts = nullptr) const
    {
        vrc_pick p = VRC_PICK_INIT;
        check(vrc_cache_pick(h_.get(), t.get(), x, y, opts, &p), "vrc_cache_pick");
        return p;
    }
    vrc_cache *get() const noexcept { return h_.get(); }

private:
    detail::handle<vrc_cache, vrc_cache_free> h_;
};

/** A host buffer descriptor for pixels the caller owns. */
inline vrc_host_buffer host_buffer(void *pixels, int32_t width, int32_t height, uint32_t format, uint32_t flags = 0,
                                   std::size_t stride = 0) noexcept
{
    vrc_host_buffer b = VRC_HOST_BUFFER_INIT;
    b.pixels = pixels;
    b.width = width;
    b.height = height;
    b.format = format;
    b.flags = flags;
    b.stride = stride;
    return b;
}

/** The direct raycaster (the contract's other side). */
inline void render_direct(image &out, const volume &v, const camera &c, const tf &t,
                          const vrc_build_options &build = cache::default_build(),
                          const vrc_composite_options &opts = cache::default_composite())
{
    check(vrc_render_direct(out.get(), v.get(), c.get(), t.get(), &build, &opts), "vrc_render_direct");
}

} // namespace vrc

#endif /* VRC_VRC_HPP */
