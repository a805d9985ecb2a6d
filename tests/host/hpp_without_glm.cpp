// vrc/vrc.hpp without GLM (VRC_HPP_GLM=0), C++17, -Wall -Wextra -pedantic
// -Werror: the C++ layer alone, on a phantom; exits 1 on a wrong result.
#include <vrc/vrc.hpp>

#include <cstdio>
#include <vector>

int main()
{
    try {
        vrc::volume v = vrc::volume::phantom(VRC_PHANTOM_SHEPP_LOGAN, 24);
        vrc::camera c = vrc::camera::orbit(v, 30.0, 10.0);
        std::vector<float> rgba(4 * 16, 0.5f);
        vrc::tf t(vrc::view<const float>(rgba.data(), rgba.size()));
        vrc::cache k(v, c);
        std::vector<unsigned char> px(size_t(4) * size_t(k.width()) * size_t(k.height()));
        k.composite(vrc::host_buffer(px.data(), k.width(), k.height(), VRC_BUFFER_RGBA8), t);
        unsigned char most = 0;
        for (unsigned char b : px) most = b > most ? b : most;
        return most > 0 ? 0 : 1;
    } catch (const vrc::error &e) {
        std::fprintf(stderr, "%s (%d)\n", e.what(), int(e.status()));
        return 1;
    }
}
