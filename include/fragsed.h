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

/* FS_API marks what libfragsed.so exports: the library is built with hidden
 * visibility, so the functions declared here are its whole ABI. */
#if defined(__GNUC__) || defined(__clang__)
#define FS_API __attribute__((visibility("default")))
#else
#define FS_API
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
FS_API fs_status fs_fail(fs_error *e, fs_status code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* ------------------------------------------------------------------ params */

#define FS_NAME_MAX 64
#define FS_PATH_MAX 4096
#define FS_SAVE_AT_MAX 1024 /* bytes of the save-at list, with its NUL */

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
    int64_t vtk;                 /* 1: also write packing.vtp (and packing-0.vtp) */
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
    int64_t save_every;          /* snapshot packing-T.xyz every K cycles; 0: never */
    unsigned set_mask;           /* which keys were given explicitly (bit per key) */
    /* snapshot cycles, sorted without repeats ("0,1,2,50"), or "none" */
    char save_at[FS_SAVE_AT_MAX];
} fs_params;

/* Every key at its default (`fragsed run --help`). */
FS_API void fs_params_default(fs_params *p);
/* Set one key ("L", "checkpoint-every", ...) from its text value, checking its range. */
FS_API fs_status fs_params_set(fs_params *p, const char *key, const char *value, fs_error *e);
/* Read `key = value` lines (# comments) from a file. */
FS_API fs_status fs_params_load(fs_params *p, const char *path, fs_error *e);
/* Check the relations between parameters (L a multiple of ell, ...). */
FS_API fs_status fs_params_validate(const fs_params *p, fs_error *e);
/* The canonical `key = value` text of the parameters that determine the results. */
FS_API size_t fs_params_format(const fs_params *p, char *buf, size_t n);
/* Print every option with its default and allowed range. */
FS_API void fs_params_help(FILE *f);
/* The steady-state start cycle after resolving the default (-1 -> T/2). */
FS_API int64_t fs_params_steady_from(const fs_params *p);
/* First cycle whose fragments go through the dust-free variant (INT64_MAX: never). */
FS_API int64_t fs_params_dust_warmup(const fs_params *p);
/* 1 when packing t is kept as the snapshot packing-t.xyz (save-every, save-at). */
FS_API int fs_params_snapshot_due(const fs_params *p, int64_t t);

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
FS_API size_t fs_model_count(void);
FS_API const fs_model_info *fs_model_info_at(size_t i);
/* Copy the facts of the model called name into *out; FS_EINVAL, with a
 * message naming the models, when there is no such model. */
FS_API fs_status fs_model_info_get(const char *name, fs_model_info *out, fs_error *e);
/* The contact rule of model m for the parameters p (p->eps_c in the shortest
 * text that reads back to the same double, e.g. 1e-8), NUL-terminated in buf
 * (truncated to n bytes); returns the length of the whole text, like snprintf. */
FS_API size_t fs_model_contact_rule(const fs_model_info *m, const fs_params *p, char *buf,
                                    size_t n);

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
FS_API fs_status fs_run_create(const fs_params *p, fs_run **out, fs_error *e);
/* What may be changed when a run is continued: only keys that do not
 * determine the results (the rest comes from the checkpoint). */
typedef struct fs_resume_opts {
    int64_t threads; /* 1 .. 1024: worker threads; 0: the checkpoint's setting */
    int64_t check;   /* 0 or 1: --check off or on from now; -1: the checkpoint's setting */
} fs_resume_opts;
FS_API void fs_resume_opts_default(fs_resume_opts *o); /* threads 0, check -1: change nothing */
/* Continue the run in directory dir from its last checkpoint, with the
 * overrides o (NULL: none); FS_EINVAL for an override out of its range. */
FS_API fs_status fs_run_resume_with(const char *dir, const fs_resume_opts *o, fs_run **out,
                                    fs_error *e);
/* fs_run_resume_with with only threads overridden (when threads > 0). */
FS_API fs_status fs_run_resume(const char *dir, int64_t threads, fs_run **out, fs_error *e);
/* Do one cycle (fragment, sediment, observe; checkpoint when due). */
FS_API fs_status fs_run_step(fs_run *r, fs_error *e);
/* 1 when all cycles are done. */
FS_API int fs_run_done(const fs_run *r);
/* Write the final outputs (fragments.csv, packing.xyz, final checkpoint). */
FS_API fs_status fs_run_finish(fs_run *r, fs_error *e);
/* Write a checkpoint now (used when the run is interrupted). */
FS_API fs_status fs_run_checkpoint(fs_run *r, fs_error *e);
/* Free the run and release its directory's lock (NULL: nothing).  Does not
 * write anything: call fs_run_finish or fs_run_checkpoint first to keep it. */
FS_API void fs_run_destroy(fs_run *r);

/* The run's parameters, with N the actual particle count; owned by r. */
FS_API const fs_params *fs_run_params(const fs_run *r);
FS_API int64_t fs_run_cycle(const fs_run *r);  /* cycles done so far */
FS_API int fs_run_is_lattice(const fs_run *r); /* 1: a lattice model */
/* The rows t = 0 .. fs_run_cycle(r) (*nrows of them), at full precision;
 * owned by r, valid until the next fs_run_step or fs_run_destroy. */
FS_API const fs_row *fs_run_rows(const fs_run *r, int64_t *nrows);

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
FS_API void fs_run_summary(const fs_run *r, fs_summary *s);

/* ------------------------------------------- what a program reads of a run
 *
 * The current packing is the one of row t = fs_run_cycle(r): after
 * fs_run_create the initial packing, after each fs_run_step the packing that
 * cycle made.  None of these functions changes the run: calling them between
 * cycles leaves every byte the run writes as it would have been. */

/* The run directory (p->out of fs_run_create, or the directory resumed);
 * owned by r. */
FS_API const char *fs_run_dir(const fs_run *r);
/* The facts of the run's model (static storage, never freed). */
FS_API const fs_model_info *fs_run_model(const fs_run *r);
/* D: 3, or 2 for the models in the x-z plane. */
FS_API int fs_run_dim(const fs_run *r);
/* N: the number of particles (constant over the run). */
FS_API int64_t fs_run_particles(const fs_run *r);

/* The centres of the current packing, in units of the particle diameter
 * (lattice: site centres x + 1/2, ...), copied into the caller's pos, which
 * holds n doubles: particle i at pos[D i .. D i + D - 1] as (x, y, z), or (x, z)
 * when D = 2.  The order is that of packing.xyz: lattice sites column by
 * column (x fastest, then y), upwards within a column; off-lattice particles
 * in the engine's order.  FS_EINVAL when n < N D (nothing written), FS_ENOMEM. */
FS_API fs_status fs_run_positions(const fs_run *r, double *pos, size_t n, fs_error *e);

/* The number of fragments of the cut of the current packing (the
 * `fragments` of its row), or -1 when they are not available (a dust-free
 * run from its warm-up on: the variant replaces the cut's fragments). */
FS_API int64_t fs_run_fragment_count(const fs_run *r);
/* The fragments of that cut in its canonical order (docs/design.md), as CSR
 * arrays in the caller's buffers: the members of fragment f are
 * member[start[f] .. start[f+1]), particle indices into fs_run_positions;
 * start holds nstart >= nfrag + 1 values (start[0] = 0, start[nfrag] = N),
 * member nmember >= N (every particle appears exactly once).  FS_EINVAL when
 * a buffer is too small or the fragments are not available (see above). */
FS_API fs_status fs_run_fragments(const fs_run *r, int64_t *start, size_t nstart, int64_t *member,
                                  size_t nmember, fs_error *e);

/* The fragment-size histogram accumulated so far over the cuts of the
 * packings t >= steady-from (what fragments.csv holds at the end):
 * counts[m] = fragments of m particles, for 0 <= m < n (counts[0] = 0; sizes
 * beyond the histogram are 0).  Returns its length, the largest size + 1
 * (0 before the steady state); call with counts NULL to learn it. */
FS_API size_t fs_run_histogram(const fs_run *r, uint64_t *counts, size_t n);

/* Write the current packing as extended XYZ to path (atomically: a
 * temporary file, then rename), in the format and order of packing.xyz, with
 * the cycle in its comment line: a snapshot.  At the end of the run it is the
 * same file as packing.xyz.  FS_EINVAL for an empty or too long path, FS_EIO
 * when it cannot be written (nothing is left at path then). */
FS_API fs_status fs_run_write_packing(const fs_run *r, const char *path, fs_error *e);

/* ------------------------------------------------ sequential deposition */

/* What `fragsed deposit` does, as an object: count copies of one rigid
 * cluster, each randomly rotated and placed, dropped one after the other on
 * the empty floor (docs/model.md §7).  The same arguments give the same bits
 * as the command. */
typedef struct fs_deposition fs_deposition;
typedef struct fs_deposition_stats {
    int64_t n;           /* particles: count x cluster size */
    double h;            /* twice the mean centre height */
    double h0;           /* N v / L^(D-1) */
    double phi;          /* h0 / h */
    double coordination; /* mean contacts per particle */
    double min_distance; /* smallest centre distance (periodic) */
    int64_t events;      /* motion segments of the engine */
    int64_t redrops;     /* re-drops (docs/model.md §7.6) */
    int64_t freezes;     /* clusters frozen, not at rest (ideally 0) */
    double seconds;      /* wall time of the drops */
} fs_deposition_stats;
/* Run a deposition: shape as `fragsed deposit --shape` (NULL: sphere, or disk
 * when dim = 2), dim 2 or 3, count in [1, 10^8], period L in [2, 10^5],
 * dphi in [1e-6, 1] radians (0: the default 0.01).  FS_EINVAL naming the
 * argument when one is out of range or the shape is unknown; *out is NULL on
 * any failure.  Free the result with fs_deposition_destroy. */
FS_API fs_status fs_deposition_run(const char *shape, int dim, int64_t count, double L,
                                   uint64_t seed, double dphi, fs_deposition **out, fs_error *e);
FS_API int64_t fs_deposition_particles(const fs_deposition *d);
FS_API int fs_deposition_dim(const fs_deposition *d);
/* The centres as fs_run_positions gives them (n >= N D doubles; copy i of
 * the cluster at rows i m .. i m + m - 1, in the cluster's order). */
FS_API fs_status fs_deposition_positions(const fs_deposition *d, double *pos, size_t n,
                                         fs_error *e);
FS_API void fs_deposition_stats_get(const fs_deposition *d, fs_deposition_stats *s);
/* The packing.xyz that `fragsed deposit` writes, atomically, to path. */
FS_API fs_status fs_deposition_write(const fs_deposition *d, const char *path, fs_error *e);
FS_API void fs_deposition_destroy(fs_deposition *d); /* NULL: nothing */

/* ------------------------------------------------------- for bindings */

/* The library's version, "MAJOR.MINOR.PATCH" (static storage). */
FS_API const char *fs_version(void);
/* sizeof the named struct of this header ("fs_row", "fs_params", "fs_error",
 * "fs_summary", "fs_model_info", "fs_resume_opts", "fs_deposition_stats"), 0
 * for another name: bindings that mirror a struct check it at load time. */
FS_API size_t fs_api_sizeof(const char *type);
/* A parameter set with the defaults (fs_params_default), for callers that
 * do not know the size of fs_params; NULL when out of memory.  Free it with
 * fs_params_free (NULL: nothing). */
FS_API fs_params *fs_params_new(void);
FS_API void fs_params_free(fs_params *p);

#ifdef __cplusplus
}
#endif
#endif
