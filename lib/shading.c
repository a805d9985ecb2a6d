/* lib/shading.c - Blinn-Phong terms of a gradient, and their bytes. */
#include "internal.h"

#include <math.h>

#define U(i) ((float)(i) / 255.0f)
#define U4(i) U(i), U(i + 1), U(i + 2), U(i + 3)
#define U16(i) U4(i), U4(i + 4), U4(i + 8), U4(i + 12)
#define U64(i) U16(i), U16(i + 16), U16(i + 32), U16(i + 48)
const float vrc__unit_from_byte[256] = { U64(0), U64(64), U64(128), U64(192) };

/* The same as the SSE2 composite's lanes (composite_step.h, vrc__terms4):
 * a diffuse byte as (u, u, u, 1), a specular byte as (u, u, u, 0). */
#define LANES(i, w) { U(i), U(i), U(i), w }
#define LANES4(i, w) LANES(i, w), LANES(i + 1, w), LANES(i + 2, w), LANES(i + 3, w)
#define LANES16(i, w) LANES4(i, w), LANES4(i + 4, w), LANES4(i + 8, w), LANES4(i + 12, w)
#define LANES64(i, w) LANES16(i, w), LANES16(i + 16, w), LANES16(i + 32, w), LANES16(i + 48, w)
VRC__ALIGN16 const float vrc__diffuse_lanes[256][4] = { LANES64(0, 1.0f), LANES64(64, 1.0f), LANES64(128, 1.0f),
                                                       LANES64(192, 1.0f) };
VRC__ALIGN16 const float vrc__specular_lanes[256][4] = { LANES64(0, 0.0f), LANES64(64, 0.0f), LANES64(128, 0.0f),
                                                        LANES64(192, 0.0f) };

static void normalize3f(float v[3])
{
    float len = sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (len > 0) {
        v[0] /= len;
        v[1] /= len;
        v[2] /= len;
    }
}

void vrc__light_setup(vrc__light *light, const vrc_shading *s, const double forward[3])
{
    float v[3];
    int a;
    const double *ld = s->light_direction;
    int headlight = ld[0] == 0.0 && ld[1] == 0.0 && ld[2] == 0.0;
    for (a = 0; a < 3; a++) {
        v[a] = (float)-forward[a];
        light->l[a] = headlight ? v[a] : (float)ld[a];
    }
    normalize3f(light->l);
    for (a = 0; a < 3; a++) light->h[a] = light->l[a] + v[a];
    normalize3f(light->h); /* L = -V leaves H zero: no highlight */
    light->ambient = s->ambient;
    light->diffuse = s->diffuse;
    light->specular = s->specular;
    light->shininess = s->shininess;
    light->specular_floor = s->specular > 0.0 && s->shininess > 0.0
                                ? powf(0.25f / 255.0f / light->specular, 1.0f / light->shininess)
                                : 0.0f;
}

/* |N.L| and |N.H| of a gradient; 0 when it is too short to have a normal. */
static VRC__ALWAYS_INLINE int light_dots(const vrc__light *light, const float g[3], float *nl, float *nh)
{
    float len = sqrtf(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]), inv;
    if (!(len >= 1e-6f)) return 0;
    inv = 1.0f / len;
    *nl = fabsf((g[0] * light->l[0] + g[1] * light->l[1] + g[2] * light->l[2]) * inv);
    *nh = fabsf((g[0] * light->h[0] + g[1] * light->h[1] + g[2] * light->h[2]) * inv);
    return 1;
}

/* The terms; `quantized`: only their bytes matter, so below the specular
 * floor the specular term is 0 without powf (it would quantize to 0). */
static VRC__ALWAYS_INLINE void light_terms(const vrc__light *light, const float g[3], float *d, float *s,
                                           const int quantized)
{
    float nl, nh;
    if (!light_dots(light, g, &nl, &nh)) {
        *d = light->ambient + light->diffuse;
        *s = 0.0f;
    } else {
        *d = light->ambient + light->diffuse * nl;
        *s = light->specular > 0.0f && !(quantized && nh < light->specular_floor)
                 ? light->specular * powf(nh > 1.0f ? 1.0f : nh, light->shininess)
                 : 0.0f;
    }
    if (*d > 1.0f) *d = 1.0f;
    if (*s > 1.0f) *s = 1.0f;
}

void vrc__light_terms(const vrc__light *light, const float g[3], float *d, float *s)
{
    light_terms(light, g, d, s, 0);
}

void vrc__light_bytes(const vrc__light *light, const float g[3], uint8_t *db, uint8_t *sb)
{
    float d, s;
    light_terms(light, g, &d, &s, 1);
    *db = vrc__quantize_unit(d);
    *sb = vrc__quantize_unit(s);
}
