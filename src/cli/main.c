/* main.c: the fragsed command: dispatch to the subcommands, and the exit
 * codes and argument parsing they share. */
#include "cli.h"
#include "fs_version.h"
#include "options.h"

#include <stdio.h>
#include <string.h>

/* What usage lists and main dispatches to, in the order of the usage text. */
static const fs_cli_command commands[] = {
    {"run", fs_cmd_run, "run fragmentation-sedimentation cycles (fragsed run --help)",
     fs_run_tables},
    {"deposit", fs_cmd_deposit, "sequential deposition of rigid clusters", fs_deposit_tables},
#ifdef FS_HAVE_ANALYSIS
    {"analyze", fs_cmd_analyze, "exponents, fits and figures from run directories",
     fs_analyze_tables},
    {"render", fs_cmd_render, "render a packing as a PNG image", fs_render_tables},
    {"hopper", fs_cmd_hopper, "hopper prediction: Bond number, ell, filling height",
     fs_hopper_tables},
    {"compare", fs_cmd_compare, "compare a report with the chapter's values (expected.tsv)",
     fs_compare_tables},
#endif
    {"sweep", fs_cmd_sweep, "run the product of parameter axes as jobs (fragsed sweep --help)",
     fs_sweep_tables},
    {"completion", fs_cmd_completion, "print a bash completion script (fragsed completion bash)",
     NULL},
    {"help", fs_cmd_help, "this text; help --man prints the manual page (fragsed.1)", NULL},
};
#define NCOMMANDS (sizeof commands / sizeof commands[0])

const fs_cli_command *fs_cli_commands(size_t *n)
{
    *n = NCOMMANDS;
    return commands;
}

int fs_cli_exit_code(fs_status st)
{
    switch (st) {
    case FS_OK: return 0;
    case FS_EINVAL: return 2;
    case FS_EIO: return 3;
    case FS_ECHECK: return 4;
    case FS_ENOMEM: return 5;
    case FS_EINTERRUPT: return 130;
    }
    return 1;
}

int fs_cli_parse(fs_opt_args *a, int argc, char **argv, const char *name, void (*usage)(FILE *))
{
    fs_error e;
    if (fs_opt_parse(a, argc, argv, &e)) {
        fprintf(stderr, "fragsed %s: %s (see fragsed %s --help)\n", name, e.msg, name);
        return 2;
    }
    if (a->help) {
        usage(stdout);
        return 0;
    }
    return -1;
}

void fs_cli_usage(FILE *f)
{
    fprintf(f,
            "fragsed %s (commit %s): fractal packings from repeated fragmentation and "
            "sedimentation\n\nusage: fragsed COMMAND [options]\n\ncommands:\n",
            FS_VERSION, FS_GIT_COMMIT);
    for (size_t i = 0; i < NCOMMANDS; i++)
        fprintf(f, "  %-10s %s\n", commands[i].name, commands[i].what);
    fprintf(f, "\n'fragsed COMMAND --help' lists the options of a command, each with its "
               "default and allowed range.\nExit status: 0 done, 2 bad input, 3 I/O error, "
               "4 --check found a violation, 5 out of memory, 130 interrupted.\n");
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fs_cli_usage(stderr);
        return 2;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        fs_cli_usage(stdout);
        return 0;
    }
    if (!strcmp(argv[1], "--version")) {
        printf("fragsed %s (commit %s)\n", FS_VERSION, FS_GIT_COMMIT);
        return 0;
    }
    for (size_t i = 0; i < NCOMMANDS; i++)
        if (!strcmp(argv[1], commands[i].name))
            return commands[i].fn(argc - 1, argv + 1);
    fprintf(stderr, "fragsed: error: unknown command '%s'; commands:", argv[1]);
    for (size_t i = 0; i < NCOMMANDS; i++)
        fprintf(stderr, " %s", commands[i].name);
    fprintf(stderr, " (fragsed --help)\n");
    return 2;
}
