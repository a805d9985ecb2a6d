/* cli/cmd_demo.c - `vrc demo`: procedural volumes, one cache each, several
 * TFs composited from it, PNGs and timings. Needs no files. */
#include "cli.h"

#include <string.h>

typedef struct demo_tf {
    const char *name;
    const char *points; /* the text form of tf_file.h: x:r,g,b,a;... */
    uint32_t flags;     /* vrc_composite_options.flags: VRC_COMPOSITE_PRE_INTEGRATED */
} demo_tf;

/* Two of the volume's TFs at once (vrc_composite_options.tf2 and mix). */
typedef struct demo_mix {
    const char *name;
    int tf1, tf2;
    uint32_t mix;
} demo_mix;

typedef struct demo_volume {
    const char *name;
    uint32_t phantom;
    int32_t size;
    uint32_t type;
    double azimuth, elevation, zoom;
    double step; /* voxels between samples: finer for hard edges, against rings */
    demo_tf tfs[4];
    demo_mix mixes[2];
} demo_volume;

static const demo_volume volumes[] = {
    { "shepp-logan", VRC_PHANTOM_SHEPP_LOGAN, 128, VRC_VOXEL_U8, 35, 15, 1.15, 0.5,
      { { "skin", "0:0,0,0,0; 0.2:0.9,0.65,0.5,0; 0.3:0.95,0.72,0.6,0.35; 0.4:0.95,0.72,0.6,0; 1:1,1,1,0", 0 },
        { "skull", "0:0,0,0,0; 0.6:0.9,0.9,0.8,0; 0.9:1,0.98,0.9,0.3; 1:1,1,0.95,0.6", 0 },
        { "brain", "0:0,0,0,0; 0.38:0.2,0.3,0.9,0; 0.5:0.3,0.8,0.6,0.05; 0.65:1,0.3,0.2,0.6; 0.75:1,0.3,0.2,0; 1:0,0,0,0", 0 },
        { "layers", "0:0,0,0,0; 0.25:0.9,0.6,0.5,0.02; 0.45:0.5,0.6,0.9,0.02; 0.9:1,1,0.9,0.3; 1:1,1,1,0.9", 0 } },
      { { "skin+skull-post", 0, 1, VRC_MIX_POST }, { "skin+skull-intermix", 0, 1, VRC_MIX_INTERMIX_SUM } } },
    { "marschner-lobb", VRC_PHANTOM_MARSCHNER_LOBB, 64, VRC_VOXEL_F32, 20, 35, 1.1, 1.0,
      { { "iso-0.5", "0:0,0,0,0; 0.47:0.9,0.6,0.2,0; 0.5:0.95,0.7,0.3,0.9; 0.53:0.95,0.7,0.3,0; 1:0,0,0,0", 0 },
        { "bands", "0:0.1,0.2,0.8,0; 0.3:0.1,0.4,0.9,0.05; 0.6:0.9,0.9,0.3,0.08; 1:1,0.3,0.1,0.3", 0 },
        { NULL, NULL, 0 }, { NULL, NULL, 0 } },
      { { NULL, 0, 0, 0 }, { NULL, 0, 0, 0 } } },
    { "tissue", VRC_PHANTOM_TISSUE, 128, VRC_VOXEL_U16, 50, 25, 1.2, 1.0,
      { { "soft+hard", "0:0,0,0,0; 0.2:0.8,0.3,0.3,0; 0.3:0.85,0.4,0.35,0.04; 0.5:0.85,0.4,0.35,0; 0.75:1,1,0.9,0; 0.85:1,1,0.95,0.9; 1:1,1,1,1", 0 },
        { "hard", "0:0,0,0,0; 0.7:0.9,0.9,0.8,0; 0.85:1,1,0.95,0.95; 1:1,1,1,1", 0 },
        { NULL, NULL, 0 }, { NULL, NULL, 0 } },
      { { NULL, 0, 0, 0 }, { NULL, 0, 0, 0 } } },
    /* the head's skin at one sample per voxel: rings, and the same TF pre-integrated without them */
    { "step-1", VRC_PHANTOM_SHEPP_LOGAN, 128, VRC_VOXEL_U8, 35, 15, 1.15, 1.0,
      { { "skin-plain", "0:0,0,0,0; 0.2:0.9,0.65,0.5,0; 0.3:0.95,0.72,0.6,0.35; 0.4:0.95,0.72,0.6,0; 1:1,1,1,0", 0 },
        { "skin-pre-integrated", "0:0,0,0,0; 0.2:0.9,0.65,0.5,0; 0.3:0.95,0.72,0.6,0.35; 0.4:0.95,0.72,0.6,0; 1:1,1,1,0",
          VRC_COMPOSITE_PRE_INTEGRATED },
        { NULL, NULL, 0 }, { NULL, NULL, 0 } },
      { { NULL, 0, 0, 0 }, { NULL, 0, 0, 0 } } },
};

#define DEMO_TILE 256
#define DEMO_COLS 6

static void usage(FILE *f)
{
    fprintf(f, "usage: vrc demo [--out DIR] [--size WxH] [--threads N]\n\n"
               "Makes procedural volumes (a Shepp-Logan head phantom, Marschner-Lobb, a tissue body),\n"
               "builds one ray-sample cache per volume, composites several transfer functions from it\n"
               "(and, for the head, skin and skull at once: blended after compositing, 'post', and\n"
               "intermixed per sample; and its skin at one sample per voxel, plain and pre-integrated)\n"
               "and writes DIR/<volume>-<tf>.png and DIR/montage.png\n"
               "(default DIR: demo-out).\n"
               "Prints the build time, each composite's time and a direct render's time.\n");
}

/* Paste `img` scaled down to DEMO_TILE wide into the montage at tile k. */
static void paste(vrc_image *montage, const vrc_image *img, int k)
{
    int32_t w = vrc_image_width(img), h = vrc_image_height(img), mw = vrc_image_width(montage);
    int32_t ox = (k % DEMO_COLS) * DEMO_TILE, oy = (k / DEMO_COLS) * DEMO_TILE, x, y;
    const float *src = vrc_image_data_const(img);
    float *dst = vrc_image_data(montage);
    for (y = 0; y < DEMO_TILE; y++)
        for (x = 0; x < DEMO_TILE; x++) {
            /* nearest pixel of a box filter over the source area */
            int32_t sx0 = x * w / DEMO_TILE, sx1 = (x + 1) * w / DEMO_TILE;
            int32_t sy0 = y * h / DEMO_TILE, sy1 = (y + 1) * h / DEMO_TILE, sx, sy, c;
            float acc[4] = { 0, 0, 0, 0 };
            int n = 0;
            if (sx1 <= sx0) sx1 = sx0 + 1;
            if (sy1 <= sy0) sy1 = sy0 + 1;
            for (sy = sy0; sy < sy1; sy++)
                for (sx = sx0; sx < sx1; sx++, n++)
                    for (c = 0; c < 4; c++) acc[c] += src[4 * ((size_t)sy * (size_t)w + (size_t)sx) + c];
            for (c = 0; c < 4; c++)
                dst[4 * ((size_t)(oy + y) * (size_t)mw + (size_t)(ox + x)) + c] = acc[c] / (float)n;
        }
}

int cli_demo(int argc, char **argv)
{
    const char *out_dir = "demo-out";
    int32_t w = 512, h = 512;
    long threads = 0;
    static const float bg[3] = { 0.06f, 0.07f, 0.09f };
    vrc_image *montage = NULL;
    int i, k, tiles = 0, rc = CLI_OK;
    size_t v;
    char path[4096];

    for (i = 1; i < argc; i++) {
        const char *val;
        int missing;
        if (cli_is_help(argv[i])) {
            usage(stdout);
            return CLI_OK;
        } else if ((val = cli_arg_value(argc, argv, &i, "--out", &missing)) != NULL) {
            out_dir = val;
        } else if ((val = cli_arg_value(argc, argv, &i, "--size", &missing)) != NULL) {
            if (!cli_parse_size(val, &w, &h)) return cli_usage_error("demo", "bad --size '%s'", val);
        } else if ((val = cli_arg_value(argc, argv, &i, "--threads", &missing)) != NULL) {
            if (!cli_parse_int(val, 0, 256, &threads)) return cli_usage_error("demo", "bad --threads '%s'", val);
        } else {
            return cli_usage_error("demo", missing ? "%s needs a value" : "unknown option '%s'", argv[i]);
        }
    }
    if (cli_mkdir(out_dir) != 0) {
        fprintf(stderr, "vrc demo: cannot create the folder '%s'\n", out_dir);
        return CLI_IO;
    }
    for (v = 0; v < sizeof volumes / sizeof volumes[0]; v++)
        for (k = 0; k < 6; k++)
            if (k < 4 ? volumes[v].tfs[k].name != NULL : volumes[v].mixes[k - 4].name != NULL) tiles++;
    if (vrc_image_create(&montage, DEMO_COLS * DEMO_TILE, ((tiles + DEMO_COLS - 1) / DEMO_COLS) * DEMO_TILE) != VRC_OK)
        return cli_fail("demo", "montage", VRC_ENOMEM);

    printf("vrc %s demo: %dx%d images into %s/\n\n", vrc_version_string(), (int)w, (int)h, out_dir);
    printf("%-15s %-20s %10s %12s %12s %9s\n", "volume", "tf", "build ms", "composite ms", "direct ms",
           "speedup");
    tiles = 0;
    for (v = 0; v < sizeof volumes / sizeof volumes[0] && rc == CLI_OK; v++) {
        const demo_volume *dv = &volumes[v];
        vrc_volume *vol = NULL;
        vrc_camera *cam = NULL;
        vrc_cache *cache = NULL;
        vrc_image *img = NULL;
        vrc_build_options bo = VRC_BUILD_OPTIONS_INIT;
        vrc_composite_options co = VRC_COMPOSITE_OPTIONS_INIT;
        vrc_cache_stats st = VRC_CACHE_STATS_INIT;
        vrc_tf *tfs[4] = { NULL, NULL, NULL, NULL };
        cli_view view;
        vrc_result r;
        double t0, build_ms = 0;

        cli_view_defaults(&view, w, h);
        view.azimuth = dv->azimuth;
        view.elevation = dv->elevation;
        view.zoom = dv->zoom;
        bo.step = dv->step;
        bo.threads = (int32_t)threads;
        co.threads = (int32_t)threads;
        if ((r = vrc_volume_create_phantom(&vol, dv->phantom, dv->size, dv->type)) != VRC_OK ||
            (r = cli_view_camera(&view, vol, &cam)) != VRC_OK || (r = vrc_image_create(&img, w, h)) != VRC_OK) {
            rc = cli_fail("demo", dv->name, r);
        } else {
            t0 = cli_now_ms();
            r = vrc_cache_build(&cache, vol, cam, &bo);
            build_ms = cli_now_ms() - t0;
            if (r != VRC_OK) rc = cli_fail("demo", "cache build", r);
            else vrc_cache_get_stats(&st, cache);
        }
        for (k = 0; k < 4 && rc == CLI_OK && dv->tfs[k].name; k++) {
            const char *text = dv->tfs[k].points;
            if ((r = vrc_tf_parse(&tfs[k], text, strlen(text), VRC_TF_FORMAT_TEXT, NULL)) != VRC_OK)
                rc = cli_fail("demo", dv->tfs[k].name, r);
        }
        /* images 0..3 are one TF each, 4..5 two TFs mixed */
        for (k = 0; k < 6 && rc == CLI_OK; k++) {
            const demo_mix *m = k < 4 ? NULL : &dv->mixes[k - 4];
            const char *name = m ? m->name : dv->tfs[k].name;
            const vrc_tf *tf = m ? tfs[m->tf1] : tfs[k];
            double comp_ms, direct_ms = 0;
            if (!name) continue;
            co.mix = m ? m->mix : VRC_MIX_NONE;
            co.flags = m ? 0 : dv->tfs[k].flags;
            co.tf2 = m ? tfs[m->tf2] : NULL;
            t0 = cli_now_ms();
            r = vrc_composite(img, cache, tf, &co);
            comp_ms = cli_now_ms() - t0;
            if (r == VRC_OK && k == 0) {
                /* the baseline, once per volume: same image, no cache */
                vrc_image *direct = NULL;
                r = vrc_image_create(&direct, w, h);
                t0 = cli_now_ms();
                if (r == VRC_OK) r = vrc_render_direct(direct, vol, cam, tf, &bo, &co);
                direct_ms = cli_now_ms() - t0;
                if (r == VRC_OK && memcmp(vrc_image_data(direct), vrc_image_data(img),
                                          (size_t)w * (size_t)h * 4 * sizeof(float)) != 0) {
                    fprintf(stderr, "vrc demo: composite and direct render differ for %s (a bug)\n", dv->name);
                    rc = CLI_FAILED;
                }
                vrc_image_free(direct);
            }
            snprintf(path, sizeof path, "%s/%s-%s.png", out_dir, dv->name, name);
            if (r == VRC_OK) r = vrc_image_write_png(img, path, bg);
            if (r != VRC_OK) rc = cli_fail("demo", path, r);
            else {
                paste(montage, img, tiles++);
                if (k == 0)
                    printf("%-15s %-20s %10.1f %12.2f %12.1f %8.0fx\n", dv->name, name, build_ms, comp_ms,
                           direct_ms, direct_ms / (comp_ms > 0.001 ? comp_ms : 0.001));
                else
                    printf("%-15s %-20s %10s %12.2f %12s %9s\n", "", name, "", comp_ms, "", "");
            }
        }
        for (k = 0; k < 4; k++) vrc_tf_free(tfs[k]);
        if (rc == CLI_OK)
            printf("%-15s %llu samples stored, %.2f bytes/sample, %.1f MB\n\n", "",
                   (unsigned long long)st.samples, st.bytes_per_sample, (double)st.bytes / 1e6);
        vrc_image_free(img);
        vrc_cache_free(cache);
        vrc_camera_free(cam);
        vrc_volume_free(vol);
    }
    if (rc == CLI_OK) {
        vrc_result r;
        snprintf(path, sizeof path, "%s/montage.png", out_dir);
        r = vrc_image_write_png(montage, path, bg);
        if (r != VRC_OK) rc = cli_fail("demo", path, r);
        else printf("wrote %d images and %s\n", tiles, path);
    }
    vrc_image_free(montage);
    return rc;
}
