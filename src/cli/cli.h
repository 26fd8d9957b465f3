/* cli.h: what the command's files share. */
#ifndef FS_CLI_H
#define FS_CLI_H

#include "fragsed.h"

#include <stdint.h>
#include <stdio.h>

/* Exit status for a library status (bad input: 2). */
int fs_cli_exit_code(fs_status st);

/* Parse the command line of subcommand name by a (options.h).  -1: go on;
 * 0: --help was given and usage(stdout) printed; 2: the error was printed on
 * stderr as "fragsed NAME: MESSAGE (see fragsed NAME --help)". */
struct fs_opt_args;
int fs_cli_parse(struct fs_opt_args *a, int argc, char **argv, const char *name,
                 void (*usage)(FILE *));

/* Progress display on stderr: a bar with ETA on a terminal, plain lines otherwise. */
typedef struct fs_progress {
    int tty, quiet;
    double t0, last;
    int64_t total, first;
    int last_pct;
} fs_progress;
void fs_progress_start(fs_progress *pr, int64_t first, int64_t total, int quiet);
void fs_progress_update(fs_progress *pr, int64_t done, double h);
void fs_progress_end(fs_progress *pr);

/* The subcommands: argv[0] is the subcommand's name; the result is the exit
 * status.  analyze, render, hopper and compare are built only with the analysis
 * library (FS_HAVE_ANALYSIS). */
typedef int fs_cmd_fn(int argc, char **argv);
fs_cmd_fn fs_cmd_run, fs_cmd_deposit, fs_cmd_sweep, fs_cmd_analyze, fs_cmd_render, fs_cmd_hopper,
    fs_cmd_compare;

/* The option tables of a subcommand, in the order its --help lists them (at
 * most FS_CLI_MAX_TABLES, no base), for the completion and the man page. */
#define FS_CLI_MAX_TABLES 3
struct fs_opt_table;
typedef size_t fs_cmd_tables_fn(struct fs_opt_table *t);
fs_cmd_tables_fn fs_run_tables, fs_deposit_tables, fs_sweep_tables, fs_analyze_tables,
    fs_render_tables, fs_hopper_tables, fs_compare_tables;

/* A subcommand: its name, function, one line on what it does, its tables. */
typedef struct fs_cli_command {
    const char *name;
    fs_cmd_fn *fn;
    const char *what;
    fs_cmd_tables_fn *tables;
} fs_cli_command;
const fs_cli_command *fs_cli_commands(size_t *n);

/* The top-level usage text (main.c). */
void fs_cli_usage(FILE *f);
/* `fragsed completion bash` and `fragsed help [--man]` (manual.c): both
 * generated from the commands' option tables. */
fs_cmd_fn fs_cmd_completion, fs_cmd_help;

#endif
