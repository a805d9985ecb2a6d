/* cli/cli.h - shared pieces of the vrc command-line tool. The tool uses
 * only vrc's public API. */
#ifndef VRC_CLI_H
#define VRC_CLI_H

#include <stdint.h>
#include <stdio.h>

#include "vrc.h"

/* Exit codes, documented in the README. */
enum {
    CLI_OK = 0,
    CLI_FAILED = 1, /* vrc reported an error (message printed) */
    CLI_USAGE = 2,  /* bad command line */
    CLI_IO = 3      /* a file could not be read or written */
};

/* A subcommand: runs with argv[0] = its name. */
typedef struct cli_command {
    const char *name;
    const char *summary;
    int (*run)(int argc, char **argv);
} cli_command;

/* Print "vrc CMD: what: code: message" for a failed vrc call; returns the
 * exit code (CLI_IO for VRC_EIO, else CLI_FAILED). */
int cli_fail(const char *cmd, const char *what, vrc_result rc);
/* Print "vrc CMD: <message>" and a pointer to --help; returns CLI_USAGE. */
int cli_usage_error(const char *cmd, const char *fmt, ...);

/* Argument parsing: "--name value" or "--name=value". cli_arg_value
 * returns the value of argv[*i] if it is option `name` (advancing *i past a
 * separate value), else NULL; *missing is set when the value is absent. */
const char *cli_arg_value(int argc, char **argv, int *i, const char *name, int *missing);
int cli_is_flag(const char *arg, const char *name);
int cli_is_help(const char *arg);
int cli_parse_int(const char *s, long lo, long hi, long *out);
int cli_parse_double(const char *s, double *out);
/* "A,B,C" -> n numbers. */
int cli_parse_doubles(const char *s, double *out, int n);
/* A count with an optional binary suffix K, M, G or T ("8G"). */
int cli_parse_u64(const char *s, uint64_t *out);
/* "WxH" */
int cli_parse_size(const char *s, int32_t *w, int32_t *h);
/* Case-insensitive "path ends with ext" (ext with its dot). */
int cli_has_ext(const char *path, const char *ext);

/* The option parsers below return 1 when argv[*i] was one of theirs (and
 * advance *i past its value), 0 when not, and -CLI_USAGE after printing a
 * usage error. */

/* Camera flags: --azimuth --elevation --view --zoom --roll --ortho --size. */
typedef struct cli_view {
    double azimuth, elevation, zoom, roll;
    uint32_t view;           /* a vrc_view from --view, 0 = orbit */
    int orbit_given;         /* --azimuth or --elevation seen */
    uint32_t projection;
    int32_t width, height;
} cli_view;
void cli_view_defaults(cli_view *v, int32_t w, int32_t h);
int cli_view_arg(const char *cmd, int argc, char **argv, int *i, cli_view *v);
vrc_result cli_view_camera(const cli_view *v, const vrc_volume *vol, vrc_camera **out);

/* A volume: a file vrc_volume_load reads (NRRD, MetaImage), or raw with
 * --dims X,Y,Z --type T [--endian little|big] [--header-bytes N]; for all:
 * [--spacing SX,SY,SZ] [--window LO,HI] [--max-voxels N]. */
typedef struct cli_volume_src {
    const char *path;
    vrc_volume_load_options opts;
} cli_volume_src;
void cli_volume_defaults(cli_volume_src *s);
int cli_volume_arg(const char *cmd, int argc, char **argv, int *i, cli_volume_src *s);
/* Is any raw flag (--dims, --type) given? */
int cli_volume_is_raw(const cli_volume_src *s);
/* Load the volume; prints its own error and returns an exit code. */
int cli_load_volume(const char *cmd, const cli_volume_src *s, vrc_volume **out);

/* How TFs are picked and placed: --tf-name NAME (a preset of a file that
 * holds several; FILE#NAME says the same for one --tf) and --tf-range
 * LO,HI (the TF's table spans voxel values LO..HI). */
typedef struct cli_tf_opts {
    const char *name;
    int has_range;
    double range[2];
} cli_tf_opts;
/* --tf-name and --tf-range; returns as the option parsers below. */
int cli_tf_opts_arg(const char *cmd, int argc, char **argv, int *i, cli_tf_opts *o);

/* A TF from a file (any vrc_tf_load format; FILE#NAME picks a preset), a
 * preset name (vrc_tf_preset) or the inline text form "x:r,g,b,a; ...",
 * then placed by `o` (may be NULL). Prints its own error and returns an
 * exit code. */
int cli_load_tf(const char *cmd, const char *spec, const cli_tf_opts *o, vrc_tf **out);
/* Whether cli_load_tf takes `spec` as a preset or as inline points rather
 * than as a file: a preset name (which wins over a file of that name), or
 * inline points where no file of that name exists (FILE#NAME aside). */
int cli_tf_spec_is_not_file(const char *spec);

/* The voxels' min and max. */
void cli_volume_value_range(const vrc_volume *vol, double range[2]);
/* The grey ramp used without --tf: the "grayscale" preset over voxel
 * values range[0]..range[1], or over the window when range is NULL. */
int cli_default_tf(const char *cmd, const double range[2], vrc_tf **out);
/* Print how a TF lands on a volume: "tf LABEL: voxel domain A..B; volume
 * window C..D (N bits); covers levels P..Q (R%)". `window` may be NULL
 * when it is not known. */
void cli_print_tf_landing(const char *label, const vrc_tf *tf, const double *window, uint32_t density_bits);

/* Shading flags: --light X,Y,Z --ambient A --diffuse D --specular S
 * --shininess N, applied to *sh (start from VRC_SHADING_INIT); *set is
 * raised when one was given. */
int cli_shading_arg(const char *cmd, int argc, char **argv, int *i, vrc_shading *sh, int *set);

/* Build flags: --step --air --storage preshade|cube|none --encoding
 * plain|packed --lazy --cube-res N --threads N --max-bytes N and the
 * shading flags. */
typedef struct cli_build {
    vrc_build_options opts;
    vrc_shading shading;
    int shading_set;
} cli_build;
void cli_build_defaults(cli_build *b);
int cli_build_arg(const char *cmd, int argc, char **argv, int *i, cli_build *b);
/* Build the cache of `vol` seen through `view`, with a progress bar on a
 * terminal. Prints its own error and returns an exit code. */
int cli_build_cache(const char *cmd, cli_build *b, const vrc_volume *vol, const cli_view *view,
                    vrc_cache **out);

/* Composite flags: --tf2 SPEC --mix post|sum|max --mix-weight W
 * --background R,G,B --termination T --threads N. */
typedef struct cli_comp {
    vrc_composite_options opts;
    const char *tf2_spec;
    int mix_given, weight_given;
} cli_comp;
void cli_comp_defaults(cli_comp *c);
int cli_comp_arg(const char *cmd, int argc, char **argv, int *i, cli_comp *c);
/* Check the combination of flags, load the --tf2 into *tf2 (NULL when
 * none) and point c->opts at it. Returns an exit code. */
int cli_comp_finish(const char *cmd, cli_comp *c, vrc_tf **tf2);

/* Up to CLI_MAX_OUTPUTS pairs of --tf SPEC and -o OUT, and the
 * --tf-name / --tf-range that apply to every --tf. */
#define CLI_MAX_OUTPUTS 64
typedef struct cli_outputs {
    const char *tf[CLI_MAX_OUTPUTS];
    const char *out[CLI_MAX_OUTPUTS];
    vrc_tf *tfs[CLI_MAX_OUTPUTS]; /* loaded by cli_outputs_load */
    int n_tf, n_out;
    cli_tf_opts tf_opts;
    int default_tf;               /* no --tf, one -o: tfs[0] is left to the command */
    /* gradient_args.c: --gradient-opacity on every --tf, --tf2d instead of --tf */
    const char *gop_spec, *tf2d_spec;
    const float *gop_points;
    size_t gop_n;
    vrc_tf2d *tf2d;
} cli_outputs;
void cli_outputs_init(cli_outputs *o);
int cli_outputs_arg(const char *cmd, int argc, char **argv, int *i, cli_outputs *o);
/* Check that there are as many --tf as -o (at least one output) and that
 * every output ends in .png or .exr, then load the TFs. No --tf with one
 * output sets default_tf: the command then makes tfs[0] with
 * cli_default_tf. Returns an exit code. */
int cli_outputs_load(const char *cmd, cli_outputs *o);
/* Print the landing of each TF (cli_print_tf_landing). */
void cli_outputs_print_landing(const cli_outputs *o, const double *window, uint32_t density_bits);
void cli_outputs_free(cli_outputs *o);
/* Composite each TF of `o` into its output and print the composite time
 * of each. Returns an exit code. */
int cli_composite_outputs(const char *cmd, const vrc_cache *cache, const cli_outputs *o,
                          const vrc_composite_options *co);

/* gradient_args.c: --gradient-opacity FILE|POINTS and --tf2d FILE (parsed
 * by cli_outputs_arg), attached or loaded by cli_outputs_load, the 2D TF
 * composited by cli_composite_outputs. cli_gradient_wanted: the outputs
 * need a cache with gradient magnitudes. */
int cli_gradient_arg(const char *cmd, int argc, char **argv, int *i, cli_outputs *o);
int cli_gradient_load(const char *cmd, cli_outputs *o);
int cli_gradient_wanted(const cli_outputs *o);
int cli_gradient_composite(const char *cmd, const vrc_cache *cache, const cli_outputs *o,
                           const vrc_composite_options *co);

/* Write `img` as PNG or EXR, by the extension of `path`. Returns an exit
 * code after printing any error. */
int cli_write_image(const char *cmd, const vrc_image *img, const char *path);

/* Names of storage kinds and encodings. */
const char *cli_storage_name(uint32_t storage);
const char *cli_encoding_name(uint32_t encoding);

/* Wall-clock milliseconds. */
double cli_now_ms(void);
int cli_mkdir(const char *path);
/* Size of a file in bytes, or -1. */
long long cli_file_size(const char *path);
/* Open `path` for reading as libvrc opens its files: without blocking (a
 * FIFO would wait for a writer for ever), then refused unless a regular
 * file. NULL with errno set, or with *not_regular set to 1; else the FILE
 * and, when size is not NULL, the file's size. */
FILE *cli_open_regular(const char *path, int *not_regular, long long *size);
/* Where the summary line about a written output goes: stderr when that output
 * is this process's stdout (`-o /dev/stdout | ...`), so that the line does not
 * land after the data in the stream; else stdout. */
FILE *cli_summary_stream(const char *out);
/* "file N bytes" for a regular file, else what the output is ("a pipe", "a
 * character device"), whose size says nothing; into buf. */
const char *cli_output_size(char *buf, size_t n, const char *out);

int cli_demo(int argc, char **argv);
int cli_info(int argc, char **argv);
int cli_build_cmd(int argc, char **argv);
int cli_composite(int argc, char **argv);
int cli_render(int argc, char **argv);
int cli_export_deep(int argc, char **argv);
int cli_bench(int argc, char **argv);

#endif
