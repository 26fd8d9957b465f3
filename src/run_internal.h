/* run_internal.h: the run object (one per simulation; no globals). */
#ifndef FS_RUN_INTERNAL_H
#define FS_RUN_INTERNAL_H

#include "internal.h"

struct fs_run {
    fs_params p; /* every parameter; p.N is the actual particle count */
    const fs_model *model;
    void *state; /* the model's packing and buffers */
    char dir[FS_PATH_MAX];
    int64_t t;    /* cycles done: the current packing is that of row t */
    int done;     /* final outputs written */
    fs_row *rows; /* rows 0 .. t */
    size_t nrows, caprows;
    uint64_t *hist; /* steady-state fragment counts by mass */
    size_t nhist;
    FILE *cycles;             /* cycles.csv, open for appending */
    double seconds;           /* wall time of the cycles run in this process */
    int64_t remedies;         /* settling remedies so far (from the last cut) */
    int64_t redrops, freezes; /* of which re-drops and freezes: the sums over the rows */
    int64_t par_rounds, par_computed, par_recomputed; /* parallel deposition (fs_cut) */
    double par_cpu, par_critical;
    uint32_t mstar;  /* dust threshold in use (0: not yet known) */
    uint64_t *whist; /* dust-free, automatic: histogram of the warm-up cuts */
    size_t nwhist;
    fs_dust_out dust; /* scratch of the dust-free variant */
    int lock_fd;      /* DIR/lock, held for the life of the run (-1: none) */
};

fs_status fs_checkpoint_write(fs_run *r, fs_error *e);
/* The current packing, atomically, as extended XYZ at path (NAME.xyz) and,
 * when vtk, as VTK PolyData beside it (NAME.vtp): the writer of packing.xyz,
 * the snapshots and fs_run_write_packing.  The state is only read (the
 * lattice model sorts its columns, which the later cycles do not depend on). */
fs_status fs_run_packing_to(const fs_run *r, const char *path, int vtk, fs_error *e);
/* Read dir's checkpoint into r (params, t, rows, histogram); *model is left
 * at the packing block inside *blob, which the caller frees. */
fs_status fs_checkpoint_read(const char *dir, fs_run *r, fs_cursor *model, uint8_t **blob,
                             fs_error *e);

#endif
