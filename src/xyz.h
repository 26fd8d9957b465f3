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

/* The value of key=... in a comment line (quoted or bare) copied into out;
 * 0 when the key is absent or its value does not fit. */
int fs_xyz_comment_value(const char *comment, const char *key, char *out, size_t n);

/* ------------------------------------------------------------- writing */

typedef struct fs_xyz_header {
    uint64_t n;
    int dim;             /* 3: pbc="T T F"; 2 (the x-z plane, y = 0): pbc="T F F" */
    double cell[3];      /* the diagonal of Lattice= */
    int radius;          /* 1: a radius column, 0.5 for every particle */
    const char *comment; /* appended after a blank; NULL: nothing appended */
} fs_xyz_header;

/* A buffered writer: numbers as their shortest text that reads back to the
 * same double (fs_fmt_double, src/dtoa.h; printf's %.17g was most of the cost
 * of a 10^7-particle file), with a faster path for integers and halves. */
typedef struct fs_xyz_writer {
    FILE *f;
    int radius;
    size_t used;
    char buf[1 << 16];
} fs_xyz_writer;

fs_status fs_xyz_write_begin(fs_xyz_writer *w, FILE *f, const fs_xyz_header *h);
fs_status fs_xyz_write_row(fs_xyz_writer *w, double x, double y, double z);
/* Flush; FS_EIO when any write failed. */
fs_status fs_xyz_write_end(fs_xyz_writer *w);
/* All of it from positions pos[3n]. */
fs_status fs_xyz_write(FILE *f, const fs_xyz_header *h, const double *pos);

#endif
