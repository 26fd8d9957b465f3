/* sweep.h: sweeps of many runs (issue 6), the library part shared by
 * `fragsed sweep` (src/cli/sweep_cmd.c) and `fragsed-mpi sweep`
 * (src/cli/sweep_mpi.c): reading and expanding a sweep file into jobs, the
 * sweep directory (layout, job list, status), what a job's run directory
 * says about it (finished, resumable, not started), starting a job as a child
 * process, and the progress text.  Like the rest of the library it never
 * prints and never exits; errors are an fs_status with an fs_error.
 *
 * Layout of a sweep directory DIR (docs/sweep.md):
 *   DIR/NAME/                 one run directory per job (the issue 2 contract)
 *   DIR/sweep/input.sweep     the sweep file, copied verbatim
 *   DIR/sweep/jobs.tsv        the expanded job list: index, name, axis values
 *   DIR/sweep/conf/NAME.conf  each job's parameters (a `fragsed run --config` file)
 *   DIR/sweep/log/NAME.log    each job's stdout and stderr
 *   DIR/sweep/status.tsv      state of every job, rewritten atomically
 *   DIR/sweep/lock            held while a sweep works on DIR
 * No file in DIR is called `params`, so `fragsed analyze DIR` sees only the runs.
 */
#ifndef FS_SWEEP_H
#define FS_SWEEP_H

#include "fragsed.h"

#include <stdint.h>
#include <stdio.h>
#include <sys/types.h>

#define FS_SWEEP_NAME_MAX 240 /* a job name is one path component */
#define FS_SWEEP_MAX_JOBS 100000
#define FS_SWEEP_MAX_AXES 32

/* Where a job stands in the sweep. */
typedef enum fs_sweep_state {
    FS_SWEEP_PENDING = 0, /* not started (or started, nothing to resume from) */
    FS_SWEEP_RUNNING,
    FS_SWEEP_DONE,
    FS_SWEEP_FAILED,     /* its process exited with an error or a signal */
    FS_SWEEP_INTERRUPTED /* stopped with a checkpoint (exit 130): resumable */
} fs_sweep_state;

typedef struct fs_sweep_job {
    char name[FS_SWEEP_NAME_MAX + 1];
    char *conf;  /* `key = value` text: the job's --config file */
    char *axes;  /* tab-separated axis values, for jobs.tsv */
    fs_params p; /* the job's parameters, validated */
    double work; /* N x cycles: the cost estimate (order, ETA) */
    /* Filled by the drivers. */
    fs_sweep_state state;
    int exit_code;  /* last exit status (-signal when killed by one) */
    double seconds; /* wall time of its process in this session */
    char where[96]; /* host and rank that ran it last */
    int recorded;   /* state status.tsv gave at the start (-1: none) */
} fs_sweep_job;

typedef struct fs_sweep {
    size_t njobs;
    fs_sweep_job *jobs;
    size_t naxes;
    char *axis_keys[FS_SWEEP_MAX_AXES];
    char *source;    /* the sweep file's text */
    int64_t threads; /* the file's `threads` key (0: not given) */
} fs_sweep;

/* Parse sweep text (origin names it in messages), expand the product of its
 * axes and validate every job (fs_params_set, fs_params_validate).  A
 * relative init path is made absolute (relative to the current directory). */
fs_status fs_sweep_parse(const char *text, const char *origin, fs_sweep *sw, fs_error *e);
fs_status fs_sweep_load(const char *path, fs_sweep *sw, fs_error *e);
void fs_sweep_free(fs_sweep *sw);

/* Create DIR (absent or empty, else FS_EINVAL) and write DIR/sweep/. */
fs_status fs_sweep_create_dir(const fs_sweep *sw, const char *dir, fs_error *e);
/* Read the jobs of an existing sweep directory (jobs.tsv and conf/). */
fs_status fs_sweep_open_dir(const char *dir, fs_sweep *sw, fs_error *e);
/* FS_OK when a and b have the same jobs with the same parameters. */
fs_status fs_sweep_same(const fs_sweep *a, const fs_sweep *b, fs_error *e);
/* Take DIR/sweep/lock (flock, inherited by the jobs so that a new sweep also
 * waits for the jobs of a killed one to stop), waiting up to wait_s seconds. */
fs_status fs_sweep_lock(const char *dir, double wait_s, int *fd, fs_error *e);

/* What a job's run directory says. */
typedef enum fs_sweep_disk {
    FS_SWEEP_DISK_NONE = 0,  /* nothing to resume from: start it fresh */
    FS_SWEEP_DISK_RESUMABLE, /* a checkpoint, not finished */
    FS_SWEEP_DISK_FINISHED   /* packing.xyz and a checkpoint that says done */
} fs_sweep_disk;
fs_sweep_disk fs_sweep_job_disk(const char *dir, const fs_sweep_job *j);
/* Remove a half-made run directory (regular files only, then the directory). */
fs_status fs_sweep_job_clean(const char *dir, const fs_sweep_job *j, fs_error *e);
/* Set every job's state from its run directory (DONE or PENDING), and its
 * `recorded` and `where` from status.tsv, so that the drivers can report the
 * jobs whose process or rank died while they ran. */
fs_status fs_sweep_scan(const char *dir, fs_sweep *sw, fs_error *e);

/* Rewrite DIR/sweep/status.tsv. */
fs_status fs_sweep_write_status(const char *dir, const fs_sweep *sw, fs_error *e);
const char *fs_sweep_state_name(fs_sweep_state s);

/* Job order for the drivers: the indices of the jobs not DONE, largest
 * estimated work first (stable), so that the long jobs do not start last. */
size_t fs_sweep_queue(const fs_sweep *sw, size_t *queue);

/* Start job j as a child process: `BIN run --resume JOBDIR --threads T --quiet`
 * when its run directory has a checkpoint, else (after removing a half-made
 * directory) `BIN run --config CONF --out JOBDIR --threads T --quiet`; its
 * output is appended to its log.  *resumed tells which.  The child gets
 * SIGTERM if the caller dies (Linux), so that a killed sweep leaves no job
 * running unsupervised. */
fs_status fs_sweep_spawn(const char *bin, const char *dir, const fs_sweep_job *j, int64_t threads,
                         pid_t *pid, int *resumed, fs_error *e);
/* The fragsed binary: this executable (local), or `fragsed` next to it (MPI). */
fs_status fs_sweep_self_bin(const char *sibling, char *out, size_t n, fs_error *e);
/* The last non-empty line of a job's log (for failure messages). */
void fs_sweep_log_tail(const char *dir, const fs_sweep_job *j, char *out, size_t n);

/* Progress of a running job from its cycles.csv, read incrementally. */
typedef struct fs_sweep_rows {
    dev_t dev;
    ino_t ino;
    off_t off;
    int64_t lines;
} fs_sweep_rows;
/* Fraction of job j's cycles done (0..1), updating rc. */
double fs_sweep_job_fraction(const char *dir, const fs_sweep_job *j, fs_sweep_rows *rc);

/* One line of progress: counts, percent of the work, elapsed, ETA. */
typedef struct fs_sweep_tally {
    size_t total, done, running, failed, interrupted;
    double work_total, work_done, work_done0; /* work_done0: at the session start */
    double elapsed;
} fs_sweep_tally;
void fs_sweep_progress_text(const fs_sweep_tally *t, char *buf, size_t n);

/* Command-line options shared by both drivers. */
typedef struct fs_sweep_opts {
    const char *file; /* SWEEPFILE (NULL with --resume DIR alone) */
    const char *out;  /* DIR */
    int64_t jobs;     /* concurrent jobs (per rank under MPI); 0: default */
    int64_t threads;  /* threads per job; 0: the file's `threads`, else 1 */
    int resume, quiet, help;
} fs_sweep_opts;
fs_status fs_sweep_opts_parse(int argc, char **argv, fs_sweep_opts *o, fs_error *e);
void fs_sweep_help(FILE *f, const char *prog);
/* The options of `fragsed sweep` (for the completion and the man page). */
struct fs_opt;
const struct fs_opt *fs_sweep_options(size_t *n);
/* The preparation both drivers share: load the sweep file or reopen DIR,
 * check, create the directory, take the lock (*lock_fd), scan the jobs.  A
 * new sweep that fails writes nothing.  With --resume and a SWEEPFILE, a DIR
 * that holds no sweep yet is started fresh (one command for batch scripts). */
fs_status fs_sweep_prepare(const fs_sweep_opts *o, fs_sweep *sw, int *lock_fd, fs_error *e);
/* Cores this process may use (affinity mask), at least 1. */
int fs_sweep_cores(void);

#endif
