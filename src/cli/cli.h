/* cli.h: what the command's files share. */
#ifndef FS_CLI_H
#define FS_CLI_H

#include "fragsed.h"

#include <stdint.h>

/* Exit status for a library status (bad input: 2). */
int fs_cli_exit_code(fs_status st);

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

int fs_cmd_run(int argc, char **argv);
#ifdef FS_HAVE_DEPOSIT
int fs_cmd_deposit(int argc, char **argv);
#endif
#ifdef FS_HAVE_ANALYZE
int fs_cmd_analyze(int argc, char **argv);
#endif
#ifdef FS_HAVE_RENDER
int fs_cmd_render(int argc, char **argv);
#endif
#ifdef FS_HAVE_HOPPER
int fs_cmd_hopper(int argc, char **argv);
#endif
#ifdef FS_HAVE_SWEEP
int fs_cmd_sweep(int argc, char **argv);
#endif

#endif
