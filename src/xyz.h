/* xyz.h: extended XYZ (OVITO, ASE), the one reader and the one writer of
 * every packing and cluster file: a count line, a comment line with
 * Lattice=, Properties= and pbc=, then one `species x y z ...` row per particle.
 */
#ifndef FS_XYZ_H
#define FS_XYZ_H

#include "fragsed.h"

#include <stdint.h>
#include <stdio.h>

/* ------------------------------------------------------------- reading */

/* What a caller accepts beyond the format itself. */
typedef struct fs_xyz_rules {
    uint64_t nmin, nmax;          /* the particle count on line 1 */
    const char *const *int_names; /* NULL-terminated names of an integer column
                                     * (count 1, type I) to read into prop; NULL: none */
} fs_xyz_rules;

/* A file as read: particle i is on line i + 3.  The reader checks the format
 * (count in range, a pos:R:3 column, every row with all the columns that
 * Properties announces, finite numbers); what the positions mean is the
 * caller's to check.  Only blank lines may follow the n-th row. */
typedef struct fs_xyz {
    uint64_t n;
    double *pos;    /* 3n: x, y, z of particle i at pos[3i .. 3i+2] */
    int64_t *prop;  /* n values of the rules' integer column, else NULL */
    char *comment;  /* line 2 without its line break */
    int has_cell;   /* Lattice= with 9 numbers */
    double cell[9]; /* its matrix, row-major (the cell vectors) */
    int has_pbc;    /* pbc= with 3 flags T or F */
    int pbc[3];
    int ncols; /* columns per row (Properties; 4 without it) */
} fs_xyz;

/* Read an open regular file (name: for the messages, which read
 * "NAME:LINE: ...").  Lines may be of any length.  The count is checked
 * against the bytes that follow it before anything is allocated, so a stream
 * without a length (a pipe) is refused.  On error nothing is left to free. */
fs_status fs_xyz_read(FILE *f, const char *name, const fs_xyz_rules *r, fs_xyz *x, fs_error *e);
/* Only line 1: the count, checked as fs_xyz_read checks it (also against the
 * file's length). */
fs_status fs_xyz_read_count(FILE *f, const char *name, uint64_t nmin, uint64_t nmax, uint64_t *n,
                            fs_error *e);
void fs_xyz_free(fs_xyz *x);
/* A file read for a packing of horizontal period L (x, and y when dim = 3):
 * FS_EINVAL when its Lattice= gives another period along an axis that pbc=
 * does not mark F (a file without Lattice= states none). */
fs_status fs_xyz_check_period(const fs_xyz *x, const char *name, int dim, double L, fs_error *e);

/* The value of key=... in a comment line (quoted or bare) copied into out;
 * 0 when the key is absent or its value does not fit. */
int fs_xyz_comment_value(const char *comment, const char *key, char *out, size_t n);

/* ------------------------------------------------------------- writing */

typedef struct fs_xyz_header {
    uint64_t n;
    int dim;                      /* 3: pbc="T T F"; 2 (the x-z plane, y = 0): pbc="T F F" */
    double cell[3];               /* the diagonal of Lattice= */
    int radius;                   /* 1: a radius column, 0.5 for every particle */
    const char *comment;          /* appended after a blank; NULL: nothing appended */
    int nint;                     /* integer columns after the positions (and radius), at most
                          * FS_XYZ_MAX_INT, each declared NAME:I:1 in Properties */
    const char *const *int_names; /* their names (nint of them) */
} fs_xyz_header;

#define FS_XYZ_MAX_INT 4

/* A buffered writer: numbers as their shortest text that reads back to the
 * same double (fs_fmt_double, src/dtoa.h; printf's %.17g was most of the cost
 * of a 10^7-particle file), with a faster path for integers and halves. */
typedef struct fs_xyz_writer {
    FILE *f;
    int radius, nint;
    size_t used;
    char buf[1 << 16];
} fs_xyz_writer;

fs_status fs_xyz_write_begin(fs_xyz_writer *w, FILE *f, const fs_xyz_header *h);
fs_status fs_xyz_write_row(fs_xyz_writer *w, double x, double y, double z);
/* A row with the header's nint integer columns, values iv[0 .. nint). */
fs_status fs_xyz_write_rowi(fs_xyz_writer *w, double x, double y, double z, const int64_t *iv);
/* Flush; FS_EIO when any write failed. */
fs_status fs_xyz_write_end(fs_xyz_writer *w);
/* All of it from positions pos[3n]. */
fs_status fs_xyz_write(FILE *f, const fs_xyz_header *h, const double *pos);

/* ------------------------------------------------------ packing files */

/* A packing as its writers (packing.xyz, packing.vtp) see it: the header, an
 * emitter that hands the centres over in the file's order (so that a lattice
 * packing needs no array of centres), and nint integer columns, each either
 * one value per particle or one value for all. */
typedef void fs_xyz_emit(void *arg, double x, double y, double z);
typedef struct fs_packing_out {
    fs_xyz_header h;
    /* calls emit(arg, ...) once per particle, in order */
    void (*each)(const void *ctx, fs_xyz_emit *emit, void *arg);
    const void *ctx;
    const double *pos;                   /* fs_packing_from_pos: 3n centres */
    const int32_t *ints[FS_XYZ_MAX_INT]; /* column k per particle; NULL: fill[k] for all */
    int64_t fill[FS_XYZ_MAX_INT];
} fs_packing_out;
/* Centres from an array of 3n doubles (o->each and o->ctx set to read it). */
void fs_packing_from_pos(fs_packing_out *o, const double *pos);
/* The integer columns of particle i into iv[0 .. h.nint). */
void fs_packing_ints(const fs_packing_out *o, uint64_t i, int64_t *iv);
fs_status fs_xyz_write_packing(FILE *f, const fs_packing_out *o);
/* The same packing as VTK XML PolyData (vtk.c, ASCII): the centres as points
 * and vertices, a radius array (0.5) and the integer columns as point data. */
fs_status fs_vtk_write_packing(FILE *f, const fs_packing_out *o);

#endif
