/* fragsed.h: the public C API of fragsed.
 *
 * fragsed runs fragmentation-sedimentation cycles of packings of equal
 * particles (docs/model.md).  All state of one simulation lives in a struct fs_run;
 * there are no global variables, so several runs may live side by side.
 * Functions return an fs_status and fill an fs_error with a sentence that
 * names what is wrong; the library never prints and never exits.
 */
#ifndef FRAGSED_H
#define FRAGSED_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Status codes.  FS_EINVAL (bad input) maps to exit status 2 in the command. */
typedef enum fs_status {
    FS_OK = 0,
    FS_EINVAL = 2,    /* bad parameter, file or checkpoint: nothing was run */
    FS_EIO = 3,       /* the operating system refused a read or write */
    FS_ECHECK = 4,    /* --check found a violated invariant */
    FS_ENOMEM = 5,    /* out of memory */
    FS_EINTERRUPT = 6 /* stopped on request (signal); a checkpoint was written */
} fs_status;

typedef struct fs_error {
    char msg[1024];
} fs_error;

/* Fill e with a printf-style message and return code (e may be NULL). */
fs_status fs_fail(fs_error *e, fs_status code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* ------------------------------------------------------------------ params */

#define FS_NAME_MAX 64
#define FS_PATH_MAX 4096

/* Every parameter of a run.  Keys, defaults and ranges: fs_params_help(). */
typedef struct fs_params {
    char model[FS_NAME_MAX]; /* lattice3d, lattice2d, ... */
    int64_t L;               /* horizontal period, a multiple of ell */
    int64_t ell;             /* fragmentation length */
    int64_t N;               /* number of particles (taken from the file for --init PATH) */
    int64_t cycles;          /* number of cycles T */
    uint64_t seed;
    char init[FS_PATH_MAX];      /* dense, needle or a path */
    char out[FS_PATH_MAX];       /* run directory */
    int64_t threads;             /* 0: all cores */
    int64_t save_initial;        /* 1: write packing-0.xyz */
    int64_t check;               /* 1: verify invariants after every cycle */
    int64_t checkpoint_every;    /* cycles between checkpoints */
    int64_t steady_from;         /* first cycle of the steady state; -1: T/2 */
    int64_t knife_shift;         /* 1: shift the knife mesh randomly every cycle */
    double eps_c;                /* off-lattice contact tolerance */
    double dphi;                 /* off-lattice frustrated-step angle */
    int64_t dust_free;           /* 1: the dust-free variant (docs/model.md §9) */
    int64_t dust_threshold;      /* m*; 0: automatic */
    int64_t dust_warmup;         /* automatic m*: normal cycles first; -1: T/4 */
    char dust_from[FS_PATH_MAX]; /* automatic m* from this run directory, or "none" */
    unsigned set_mask;           /* which keys were given explicitly (bit per key) */
} fs_params;

void fs_params_default(fs_params *p);
/* Set one key ("L", "checkpoint-every", ...) from its text value, checking its range. */
fs_status fs_params_set(fs_params *p, const char *key, const char *value, fs_error *e);
/* Read `key = value` lines (# comments) from a file. */
fs_status fs_params_load(fs_params *p, const char *path, fs_error *e);
/* Check the relations between parameters (L a multiple of ell, ...). */
fs_status fs_params_validate(const fs_params *p, fs_error *e);
/* The canonical `key = value` text of the parameters that determine the results. */
size_t fs_params_format(const fs_params *p, char *buf, size_t n);
/* Print every option with its default and allowed range. */
void fs_params_help(FILE *f);
/* The steady-state start cycle after resolving the default (-1 -> T/2). */
int64_t fs_params_steady_from(const fs_params *p);
/* First cycle whose fragments go through the dust-free variant (INT64_MAX: never). */
int64_t fs_params_dust_warmup(const fs_params *p);

/* ------------------------------------------------------------------ models */

/* What a model is (docs/model.md): the facts that every part of fragsed (the run,
 * params, analysis, render, hopper) takes from the model table and from
 * nowhere else. */
typedef struct fs_model_info {
    const char *name;       /* lattice3d, lattice2d, offlattice3d, offlattice2d */
    int dim;                /* 3, or 2 (the x-z plane) */
    int lattice;            /* 1: particles on the sites of the cubic or square lattice */
    double particle_volume; /* v of docs/model.md §10: 1 (a site), pi/6 (a sphere), pi/4 (a disk) */
    const char *rotation;   /* how a fragment is rotated before it settles */
    const char *settle;     /* how it settles */
    const char *contact;    /* what a bond is; "{eps-c}" stands for the run's contact
                                * tolerance, which fs_model_contact_rule fills in */
} fs_model_info;

/* The models of this build: fs_model_info_at(i) for 0 <= i < fs_model_count()
 * (NULL beyond), in the order of the table. */
size_t fs_model_count(void);
const fs_model_info *fs_model_info_at(size_t i);
/* Copy the facts of the model called name into *out; FS_EINVAL, with a
 * message naming the models, when there is no such model. */
fs_status fs_model_info_get(const char *name, fs_model_info *out, fs_error *e);
/* The contact rule of model m for the parameters p (p->eps_c in the shortest
 * text that reads back to the same double, e.g. 1e-8), NUL-terminated in buf
 * (truncated to n bytes); returns the length of the whole text, like snprintf. */
size_t fs_model_contact_rule(const fs_model_info *m, const fs_params *p, char *buf, size_t n);

/* ----------------------------------------------------------------- the run */

/* One row of cycles.csv. */
typedef struct fs_row {
    int64_t t;
    double h, phi;
    int64_t fragments;
    double mean_mass;
    double coordination;
    int64_t dust_removed;      /* dust-free: dust particles removed from this cut */
    int64_t chunks_duplicated; /* dust-free: chunks duplicated */
    int64_t redrops;           /* off-lattice: re-drops in the deposition that made this packing */
    int64_t freezes;           /* off-lattice: fragments frozen in it (ideally 0) */
    double seconds;            /* wall time of the cycle that produced this packing */
} fs_row;

typedef struct fs_run fs_run;

/* Create the run directory p->out, write `params` and the initial packing's row.
 * Fails with FS_EINVAL, writing nothing, when a parameter or the directory is bad. */
fs_status fs_run_create(const fs_params *p, fs_run **out, fs_error *e);
/* What may be changed when a run is continued: only keys that do not
 * determine the results (the rest comes from the checkpoint). */
typedef struct fs_resume_opts {
    int64_t threads; /* 1 .. 1024: worker threads; 0: the checkpoint's setting */
    int64_t check;   /* 0 or 1: --check off or on from now; -1: the checkpoint's setting */
} fs_resume_opts;
void fs_resume_opts_default(fs_resume_opts *o); /* threads 0, check -1: change nothing */
/* Continue the run in directory dir from its last checkpoint, with the
 * overrides o (NULL: none); FS_EINVAL for an override out of its range. */
fs_status fs_run_resume_with(const char *dir, const fs_resume_opts *o, fs_run **out, fs_error *e);
/* fs_run_resume_with with only threads overridden (when threads > 0). */
fs_status fs_run_resume(const char *dir, int64_t threads, fs_run **out, fs_error *e);
/* Do one cycle (fragment, sediment, observe; checkpoint when due). */
fs_status fs_run_step(fs_run *r, fs_error *e);
/* 1 when all cycles are done. */
int fs_run_done(const fs_run *r);
/* Write the final outputs (fragments.csv, packing.xyz, final checkpoint). */
fs_status fs_run_finish(fs_run *r, fs_error *e);
/* Write a checkpoint now (used when the run is interrupted). */
fs_status fs_run_checkpoint(fs_run *r, fs_error *e);
void fs_run_destroy(fs_run *r);

const fs_params *fs_run_params(const fs_run *r);
int64_t fs_run_cycle(const fs_run *r); /* cycles done so far */
int fs_run_is_lattice(const fs_run *r);
const fs_row *fs_run_rows(const fs_run *r, int64_t *nrows);

/* Summary over the steady state (rows t >= steady_from). */
typedef struct fs_summary {
    int64_t rows;        /* rows in the steady state */
    double h_mean, h_sd; /* mean and standard deviation of h over those rows */
    double phi_mean, phi_sd;
    double fragments_mean; /* fragments per cycle */
    double coordination_mean;
    double seconds;   /* wall time of all cycles of this run */
    int64_t remedies; /* settling remedies (off-lattice models) */
    int64_t redrops;  /* of which re-drops of a fragment that stalled, crawled
                                * or made no progress (docs/model.md §7.6) */
    int64_t freezes;  /* of which fragments frozen after their re-drops were
                                * used up: the only way a fragment ends not at rest */
    uint32_t mstar;   /* dust-free: the threshold used (0: none yet) */
    int64_t dust_removed, chunks_duplicated; /* dust-free: totals over the rows */
    /* off-lattice, parallel deposition in this process (0 on one thread):
     * rounds of fragments settled at once, fragments settled in them, and of
     * those the ones settled again because an earlier one changed what they
     * read (the conflicts) */
    int64_t parallel_rounds, parallel_computed, parallel_recomputed;
    /* off-lattice: CPU seconds of the deposition in this process, all threads,
     * and on its critical path (the time it takes with a free core per
     * thread: measured per thread, so independent of the machine's load) */
    double deposit_cpu, deposit_critical;
} fs_summary;
void fs_run_summary(const fs_run *r, fs_summary *s);

#ifdef __cplusplus
}
#endif
#endif
