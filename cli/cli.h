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

/* Print "vrc NAME: what: message" for a failed vrc call; returns the exit code. */
int cli_fail(const char *cmd, const char *what, vrc_result rc);
int cli_usage_error(const char *cmd, const char *fmt, ...);

/* Argument parsing: "--name value" or "--name=value". cli_arg_value
 * returns the value of argv[*i] if it is option `name` (advancing *i past a
 * separate value), else NULL; *missing is set when the value is absent. */
const char *cli_arg_value(int argc, char **argv, int *i, const char *name, int *missing);
int cli_is_flag(const char *arg, const char *name);
int cli_parse_int(const char *s, long lo, long hi, long *out);
int cli_parse_double(const char *s, double *out);
/* "A,B,C" -> n numbers. */
int cli_parse_doubles(const char *s, double *out, int n);
/* "WxH" */
int cli_parse_size(const char *s, int32_t *w, int32_t *h);

/* Camera flags shared by render and bench: --azimuth --elevation --zoom
 * --ortho --size. Returns 1 when argv[*i] was one of them, -1 on error. */
typedef struct cli_view {
    double azimuth, elevation, zoom;
    uint32_t projection;
    int32_t width, height;
} cli_view;
void cli_view_defaults(cli_view *v, int32_t w, int32_t h);
int cli_view_arg(const char *cmd, int argc, char **argv, int *i, cli_view *v);
vrc_result cli_view_camera(const cli_view *v, const vrc_volume *vol, vrc_camera **out);

/* A raw volume: --dims X,Y,Z --type u8|u16|f32 [--spacing a,b,c]. */
typedef struct cli_raw {
    const char *path;
    int32_t dims[3];
    uint32_t type;
    double spacing[3];
} cli_raw;
int cli_raw_arg(const char *cmd, int argc, char **argv, int *i, cli_raw *r);
/* Load a raw file; prints its own error and returns an exit code. */
int cli_load_raw(const char *cmd, const cli_raw *r, vrc_volume **out);

/* A TF from control points "x:r,g,b,a;x:r,g,b,a;..." (x in [0,1]). */
int cli_parse_tf_points(const char *cmd, const char *spec, vrc_tf **out);

/* Wall-clock milliseconds. */
double cli_now_ms(void);
int cli_mkdir(const char *path);

int cli_demo(int argc, char **argv);
int cli_render(int argc, char **argv);
int cli_bench(int argc, char **argv);

#endif
