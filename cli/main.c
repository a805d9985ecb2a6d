/* cli/main.c - `vrc`: preview volumes and measure the ray-sample cache. */
#include "cli.h"

#include <string.h>

static const cli_command commands[] = {
    { "demo", "render procedural volumes with several TFs from one cache each", cli_demo },
    { "info", "describe a volume, cache or transfer-function file", cli_info },
    { "build", "build the ray-sample cache of one view of a volume and save it", cli_build_cmd },
    { "composite", "composite TFs from a saved cache into PNG or EXR images", cli_composite },
    { "render", "build a cache of a volume and composite TFs into images", cli_render },
    { "export-deep", "write a cache's classified samples as a deep EXR image", cli_export_deep },
    { "bench", "measure build, composite and direct rendering in one run", cli_bench },
};

static void usage(FILE *f)
{
    size_t i;
    fprintf(f, "vrc %s - volume ray-sample cache\n\nusage: vrc COMMAND [OPTIONS]\n\ncommands:\n",
            vrc_version_string());
    for (i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(f, "  %-12s %s\n", commands[i].name, commands[i].summary);
    fprintf(f, "\n'vrc COMMAND --help' describes a command's options.\n");
}

int main(int argc, char **argv)
{
    size_t i;
    if (argc < 2 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 ||
        strcmp(argv[1], "help") == 0) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? CLI_USAGE : CLI_OK;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("vrc %s\n", vrc_version_string());
        return CLI_OK;
    }
    for (i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(argv[1], commands[i].name) == 0) return commands[i].run(argc - 1, argv + 1);
    fprintf(stderr, "vrc: unknown command '%s'\n\n", argv[1]);
    usage(stderr);
    return CLI_USAGE;
}
