/* internal.h: what the library's modules share and the tests use; not part of
 * the public API (include/fragsed.h).
 */
#ifndef FS_INTERNAL_H
#define FS_INTERNAL_H

#include "fragsed.h"
#include "rng.h"

#include <stdint.h>
#include <stdio.h>

/* ------------------------------------------------------------ utilities */

/* A growable byte buffer (checkpoint serialisation). */
typedef struct fs_buf {
    uint8_t *data;
    size_t len, cap;
} fs_buf;
fs_status fs_buf_put(fs_buf *b, const void *p, size_t n);
fs_status fs_buf_reserve(fs_buf *b, size_t total); /* capacity for total bytes */
void fs_buf_free(fs_buf *b);

/* A reader over a byte range that fails cleanly at its end. */
typedef struct fs_cursor {
    const uint8_t *p;
    size_t left;
} fs_cursor;
int fs_cursor_get(fs_cursor *c, void *out, size_t n); /* 0 ok, -1 past the end */

/* Open a regular file for reading; a FIFO, socket, device or directory is
 * refused at once (never waited on or read forever).  NULL: e says why. */
FILE *fs_open_regular(const char *path, fs_error *e);
/* Whole-file read of a regular file (at most max bytes; NUL-terminated copy). */
fs_status fs_read_file(const char *path, char **text, size_t *n, size_t max, fs_error *e);
/* The bytes of a UTF-8 byte-order mark and what the readers say about one. */
#define FS_UTF8_BOM "\xEF\xBB\xBF"
#define FS_BOM_ADVICE "the file starts with a UTF-8 byte-order mark; save it without one"
/* FS_EINVAL naming path when text[0 .. n) is no `key = value` text file: a NUL
 * byte, or a byte-order mark at the start. */
fs_status fs_text_check(const char *path, const char *text, size_t n, fs_error *e);
/* A `key = value` file (config, sweep: at most 1 MiB, passing fs_text_check)
 * read whole into *text (NUL-terminated; FS_EINVAL "WHAT: ..." otherwise). */
fs_status fs_read_text(const char *path, const char *what, char **text, fs_error *e);
/* Write a file atomically: temporary file, fsync, rename, fsync of the directory. */
fs_status fs_write_atomic(const char *path, const void *data, size_t n, fs_error *e);
/* Streamed atomic write: open PATH.tmp, then commit (fsync + rename) or abort. */
typedef struct fs_atomic {
    FILE *f;
    char path[FS_PATH_MAX + 8], tmp[FS_PATH_MAX + 16];
} fs_atomic;
fs_status fs_atomic_open(fs_atomic *a, const char *path, fs_error *e);
/* 0 when every write to f so far reached the OS (f is flushed), else the
 * errno of the failure (EIO when it is no longer known), for the message. */
int fs_stream_error(FILE *f);
fs_status fs_atomic_commit(fs_atomic *a, fs_error *e);
void fs_atomic_abort(fs_atomic *a);
int fs_path_join(char *out, size_t n, const char *dir, const char *name);
/* The first look at an --out directory: *exists = 0 when dir is absent; FS_EINVAL
 * ("out: ...") when it cannot be looked at or is not a directory. */
fs_status fs_out_dir_exists(const char *dir, int *exists, fs_error *e);
/* Make directory dir and its missing parents; top[n]: the highest directory
 * this call made ("" when dir existed).  On failure what it made is removed
 * and e names the part that could not be made ("out: cannot create ..."). */
fs_status fs_mkdirs(const char *dir, char *top, size_t n, fs_error *e);
/* Remove dir and its parents up to top (the `top` of fs_mkdirs), each only
 * when empty; nothing when top is "". */
void fs_rmdirs(const char *dir, const char *top);
/* s seconds as M:SS, or H:MM:SS from an hour on (rounded to the second). */
void fs_hms(char *buf, size_t n, double s);
/* *empty = 1 when directory dir holds no entry (FS_EINVAL when it cannot be read). */
fs_status fs_dir_empty(const char *dir, int *empty, fs_error *e);
double fs_now(void); /* monotonic seconds */
/* malloc for an array that will be filled to its end (a sediment's centres, a
 * deposit's positions): from 2 MiB on, aligned to 2 MiB and offered to the
 * kernel as transparent huge pages (Linux's madvise; elsewhere, or when the
 * kernel declines, ordinary pages), so that filling it costs one page fault
 * per 2 MiB instead of one per 4 KiB.  Release it with free(). */
void *fs_alloc_filled(size_t bytes);
/* Worker threads for --threads requested (0: one per core), at most
 * FS_THREADS_PER_CORE per core; 1 without OpenMP. */
#define FS_THREADS_PER_CORE 4
int fs_threads_resolve(int64_t requested);

/* ----------------------------------------------------------- parameters */

void fs_params_keys(char *buf, size_t n);
int fs_params_was_set(const fs_params *p, const char *key);
/* Parse `key = value` text; keys whose bit is in keep_mask are left alone. */
fs_status fs_params_parse_text(fs_params *p, const char *text, const char *origin,
                               unsigned keep_mask, fs_error *e);
/* Like fs_params_format, but every key (also threads, check, out, ...). */
size_t fs_params_format_all(const fs_params *p, char *buf, size_t n);

/* ------------------------------------------------------------ rotations */

/* The proper rotations of the cube (dim 3: 24) or of the square in the x-z
 * plane (dim 2: 4), as integer 3x3 matrices, row-major.  Index 0 is the identity. */
int fs_rot_lattice_count(int dim);
const int *fs_rot_lattice(int dim, int k);

/* ------------------------------------------------- the lattice packing */

/* A lattice packing in column form: columns (x, y) in x-fastest order, each
 * holding the heights of its occupied sites (in deposition order during a run;
 * sorted by fs_lat_sort_columns for output and checks).  Particles are
 * indistinguishable, so this is the whole state. */
typedef struct fs_lat {
    int dim;       /* 2 or 3 */
    int32_t L, ny; /* columns: L x ny (ny = L in 3D, 1 in 2D) */
    uint32_t ncol;
    uint32_t n;
    uint32_t *colstart; /* ncol + 1 offsets into z */
    int32_t *z;         /* n heights, strictly increasing within a column */
} fs_lat;

/* How much taller than N a packing of N particles may be (heights in
 * [0, N + FS_HEIGHT_SLACK) on the lattice, centres up to N + FS_HEIGHT_SLACK
 * off it): no cycle builds one taller than N, and the bound keeps the tables
 * of the fragmentation in proportion to N.  Init files and checkpoints are
 * held to it. */
#define FS_HEIGHT_SLACK 1024
fs_status fs_lat_alloc(fs_lat *pk, int dim, int32_t L, uint32_t n, fs_error *e);
void fs_lat_free(fs_lat *pk);
/* Build from sites (any order): counting sort by column, then by height.
 * Fails (FS_EINVAL) on a site outside [0,L) x [0,ny) x [0, inf) or occupied twice. */
fs_status fs_lat_from_sites(fs_lat *pk, const int32_t *x, const int32_t *y, const int32_t *z,
                            fs_error *e);
/* Rebuild pk (same dim, L, n) from deposited sites given as column and height
 * (a stable counting sort by column: the heights of a column stay in
 * deposition order).  Does not check occupancy.  threads > 1: the same
 * result, sorted on that many threads (at most 16). */
void fs_lat_from_columns(fs_lat *pk, const uint32_t *col, const int32_t *z, int threads);
/* Sort the heights within every column (canonical form). */
void fs_lat_sort_columns(fs_lat *pk, int threads);
void fs_lat_dense(fs_lat *pk);  /* fill the bottom layers row by row */
void fs_lat_needle(fs_lat *pk); /* all particles in column (0,0) */

/* Observables of a packing with sorted columns: sum of heights and number of
 * bonds (nearest-neighbour pairs, periodic in x and y), by merging neighbour
 * columns.  The reference count for tests: a cycle gets its bond count from
 * the fragmentation, which has the box occupancy at hand. */
void fs_lat_observe(const fs_lat *pk, int threads, int64_t *sumz, int64_t *bonds);
/* Sum of the heights. */
int64_t fs_lat_sum_heights(const fs_lat *pk);

/* A fragment list: what both fragmentation engines (fs_lat_fragment,
 * fs_off_fragment) produce and the dust-free variant and the sedimentation
 * consume.  The members of fragment f are member[start[f] .. start[f+1]) (its
 * mass is the difference): for a lattice model each is a site relative to the
 * corner of its box, packed by fs_lat_pack, listed depth-first over the bonds;
 * for an off-lattice model a particle index, listed breadth-first over the
 * contacts.  Either way every leading part of a fragment is connected. */
typedef struct fs_frags {
    uint32_t nfrag, cap; /* cap: the particles the arrays have room for */
    uint32_t *start;     /* nfrag + 1 */
    uint32_t *member;
    uint32_t *sizebuf; /* engine scratch, one per particle: fragment sizes */
    uint32_t *local;   /* engine scratch, one per particle (off-lattice: by box column) */
} fs_frags;
/* Room for n particles: start and member, and the first nscratch (0, 1 or 2)
 * of the scratch arrays sizebuf and local.  Keeps what is big enough. */
fs_status fs_frags_reserve(fs_frags *fr, uint32_t n, int nscratch, fs_error *e);
void fs_frags_free(fs_frags *fr);

#define FS_PACK_BITS 10
static inline uint32_t fs_lat_pack(uint32_t i, uint32_t j, uint32_t k)
{
    return i | (j << FS_PACK_BITS) | (k << (2 * FS_PACK_BITS));
}
#define FS_PACK_MASK ((1u << FS_PACK_BITS) - 1)

/* Both engines: box column bc found nf[bc] fragments whose sizes are at
 * sizebuf[bcoff[bc] ...]; write the start offsets in canonical order and
 * return the number of fragments. */
uint32_t fs_frag_offsets(int32_t nbc, const uint32_t *bcoff, const uint32_t *nf,
                         const uint32_t *sizebuf, uint32_t *start);
/* Both models: the order in which cycle `cycle` of a run with this seed drops
 * its n fragments (order[r]: the fragment dropped r-th), a Fisher-Yates
 * shuffle with the cycle's ORDER stream. */
void fs_frag_drop_order(uint64_t seed, int64_t cycle, uint32_t n, uint32_t *order);
/* Cut the packing with knives of period ell whose planes pass through
 * shift[a] (mod ell) along each axis; the fragments are the connected
 * components inside each box.  Canonical order: boxes by (box column, height),
 * box columns y-major; inside a box, by first member in the order of the
 * columns and of the heights within them.  *bonds (if not NULL): the number of
 * bonds of the packing, the cut ones included. */
fs_status fs_lat_fragment(const fs_lat *pk, int32_t ell, const int32_t shift[3], int threads,
                          fs_frags *fr, int64_t *bonds, fs_error *e);

/* The fragment of every particle of a packing with sorted columns (particle
 * i: the i-th site in column order, x fastest, then by height) under the knives
 * of fs_lat_fragment: the connected components inside the boxes, found
 * afresh by union-find (not by the fragmentation engine, so that each checks
 * the other), numbered 0, 1, ... in the order of their first particle. */
void fs_lat_fragment_ids(const fs_lat *pk, int32_t ell, const int32_t shift[3], int32_t *id);
/* The same ids from a fragment list whose members are particle indices (an
 * off-lattice cut): id[i] for i < n, numbered by first particle; -1 for a
 * particle in no fragment. */
fs_status fs_frags_ids(const fs_frags *fr, uint32_t n, int32_t *id, fs_error *e);

/* Sediment the fragments onto an empty floor (docs/model.md §5, §6): random order,
 * random lattice rotation, random lattice translation, first vertical contact.
 * Writes the column and height of every particle in deposition order, and
 * order[r] = the fragment dropped r-th.  top: ncol scratch. */
/* Land one fragment (packed sites relative to its box) rotated by R and
 * translated by (tx, ty) (any 0 <= tx < L, 0 <= ty < ny) on columns of
 * heights top[] (raised in place).  Writes the column and height of each
 * member; returns the vertical offset added to the rotated heights. */
int32_t fs_lat_land(const uint32_t *member, uint32_t m, const int *R, int32_t tx, int32_t ty,
                    int32_t L, int32_t ny, int32_t *top, uint32_t *col, int32_t *z);
void fs_lat_sediment(const fs_frags *fr, int dim, int32_t L, uint64_t seed, int64_t cycle,
                     int32_t *top, uint32_t *order, uint32_t *dep_col, int32_t *dep_z);

/* Invariant checks (independent of the code that moves particles). */
fs_status fs_lat_check_packing(const fs_lat *pk, uint32_t n_expected, fs_error *e);
/* Every fragment (in deposition order, sizes given) rests on the ground or
 * directly above a site of a fragment dropped before it, and overlaps nothing. */
fs_status fs_lat_check_support(int dim, int32_t L, uint32_t n, const uint32_t *dep_col,
                               const int32_t *dep_z, const uint32_t *dep_size, uint32_t nfrag,
                               fs_error *e);

/* ------------------------------------------- off-lattice packings (spheres, disks) */

/* Centres of N spheres (3D) or disks (2D, y = 0) of diameter 1; x, y in [0, L). */
typedef struct fs_off {
    int dim;
    double L;
    uint32_t n;
    double *x, *y, *z;
} fs_off;

/* Cut with knives of period ell (planes through shift[a] mod ell); contacts are
 * centre distances <= 1 + eps_c inside a box.  Canonical order: box columns
 * y-major, boxes by height, fragments by their first particle in the box's
 * particle order (increasing index). */
fs_status fs_off_fragment(const fs_off *pk, double ell, const double shift[3], double eps_c,
                          int threads, fs_frags *fr, fs_error *e);
/* Position of particle i in the unrolled coordinates of its box. */
void fs_off_local(const fs_off *pk, double ell, const double shift[3], uint32_t i, double u[3]);
/* Fragment f of fr (cut from pk on ell, knives at shift) as cycle `cycle` of
 * a run with this seed drops it: body[3 m] its centres in the box's unrolled
 * coordinates less their mean, turned by its random rotation; (x, y) its
 * horizontal position; settle its settling stream (all keyed by f, not by
 * when it is dropped). */
void fs_off_drop_body(const fs_off *pk, double ell, const double shift[3], const fs_frags *fr,
                      uint32_t f, uint64_t seed, int64_t cycle, double *body, double *x, double *y,
                      fs_rng *settle);

/* -------------------------------------------------------- dust-free variant */

typedef struct fs_dust_out {
    fs_frags fr;         /* the fragments to sediment (no scratch arrays) */
    uint64_t removed;    /* dust particles removed */
    uint64_t duplicated; /* chunks duplicated */
} fs_dust_out;
/* Apply docs/model.md §9 with threshold mstar to a fragment list (dustfree.c). */
fs_status fs_dustfree(const fs_frags *in, uint32_t mstar, fs_rng *rng, fs_dust_out *o, fs_error *e);
void fs_dust_out_free(fs_dust_out *o);
/* fs_dustfree, with the result copied back over the list (it fits: at most
 * one fragment per particle, n members): what the models call. */
fs_status fs_dustfree_in_place(fs_frags *fr, uint32_t mstar, fs_rng *rng, fs_dust_out *o,
                               fs_error *e);
/* The automatic threshold from a fragment-size histogram (counts by mass):
 * with 10 logarithmic bins per decade and f(m) the density per unit mass, the
 * chunk peak is the bin of largest m^2 f(m) (most mass); m* is the lower edge
 * of the bin of smallest f(m) between the first bin and that peak.  At least 2. */
uint32_t fs_dust_threshold(const uint64_t *hist, size_t nhist);

/* ---------------------------------------------------------------- models */

/* What one fragmentation tells the run. */
typedef struct fs_cut {
    uint32_t nfrag;
    const uint32_t *start; /* nfrag + 1 offsets: masses are differences */
    double h;              /* filling height of the packing that was cut */
    double coordination;   /* mean bonds per particle of it */
    int64_t remedies;      /* settling remedies so far in the run (off-lattice) */
    int64_t redrops;       /* of which re-drops (docs/model.md §7.6) */
    int64_t freezes;       /* of which fragments frozen, not at rest (ideally 0) */
    /* the parallel deposition since the process started (fs_sdd_pstats) */
    int64_t par_rounds, par_computed, par_recomputed;
    double par_cpu, par_critical; /* its CPU seconds, all threads and critical path */
} fs_cut;

/* What the API layer (api.c) reads of a model's state: the current packing
 * and the fragments of its last cut, never changed through the view. */
typedef struct fs_model_view {
    const fs_lat *lat;    /* lattice models, else NULL */
    const fs_off *off;    /* off-lattice models, else NULL */
    const fs_frags *fr;   /* the fragments of the last cut of this packing */
    int32_t lat_shift[3]; /* lattice: the knife offsets of that cut (0 <= s < ell) */
} fs_model_view;

/* A model is an entry in this table; a new model is a new entry.  Its facts
 * (info) are what fs_model_info_get hands out: nothing else restates them. */
/* What a family of models does (one per file: model_lattice.c,
 * model_offlattice.c), shared by its entries of every dimension. */
typedef struct fs_model_ops {
    fs_status (*validate)(const fs_params *p, fs_error *e);
    /* The state of a model of dimension dim (its info.dim). */
    fs_status (*create)(const fs_params *p, int dim, void **state, fs_error *e);
    fs_status (*load)(const fs_params *p, int dim, fs_cursor *c, void **state, fs_error *e);
    fs_status (*save)(void *state, fs_buf *b);
    /* Cut the current packing for cycle t and measure it. */
    fs_status (*fragment)(void *state, int64_t t, fs_cut *cut, fs_error *e);
    /* Sediment the fragments of the last cut: the packing of cycle t + 1. */
    fs_status (*sediment)(void *state, int64_t t, fs_error *e);
    /* Replace the fragments of the last cut by their dust-free set (docs/model.md
     * §7, threshold mstar, random numbers from rng); NULL: not available. */
    fs_status (*dustfree)(void *state, uint32_t mstar, fs_rng *rng, fs_dust_out *o, fs_error *e);
    /* Verify the invariants of the packing just sedimented. */
    fs_status (*check)(void *state, fs_error *e);
    /* The packing of cycle t (cut for the fragment ids as the fragmentation of
     * cycle t cuts it) as extended XYZ into xyz and, when vtk is not NULL, as
     * VTK PolyData into vtk; comment goes on the XYZ comment line. */
    fs_status (*write_packing)(void *state, int64_t t, FILE *xyz, FILE *vtk, const char *comment);
    void (*set_threads)(void *state, int threads);
    int64_t (*count)(void *state);
    void (*view)(void *state, fs_model_view *v);
    void (*destroy)(void *state);
} fs_model_ops;

/* The per-particle columns of a run's packing files (docs/design.md): the
 * fragment of the cut of packing t, and the cycle whose sedimentation placed
 * the particle (t, or -1 for the initial packing, which no sedimentation made). */
#define FS_PACKING_INTS 2
extern const char *const fs_packing_int_names[FS_PACKING_INTS];
/* Fill o's integer columns from ids (n values) and the cycle t; then write
 * xyz and, when vtk is not NULL, vtk. */
/* Open --init PATH (a packing file); NULL with a message naming
 * dense|needle|FILE (and a suggestion for a slip such as 'dens'). */
FILE *fs_init_open(const char *path, fs_error *e);
struct fs_packing_out;
fs_status fs_packing_write_run(struct fs_packing_out *o, const int32_t *ids, int64_t t, FILE *xyz,
                               FILE *vtk);

/* An entry of the model table: what the model is, and its family's calls. */
typedef struct fs_model {
    fs_model_info info;
    const fs_model_ops *ops;
} fs_model;

/* The entry called name, or NULL. */
const fs_model *fs_model_find(const char *name);
/* The dense reference height h0 = N v / L^(D-1) (docs/model.md §10). */
double fs_model_h0(const fs_model_info *m, double N, double L);
/* The names of the models, comma-separated, for messages and help. */
void fs_model_names(char *buf, size_t n);
extern const fs_model fs_model_lattice3d, fs_model_lattice2d, fs_model_offlattice3d,
    fs_model_offlattice2d;

/* ------------------------------------------------------------ checkpoint */

#define FS_CHECKPOINT_VERSION 3u
/* Doubles per row of the cycle table: t, h, phi, fragments, mean_mass,
 * coordination, dust_removed, chunks_duplicated, seconds, redrops, freezes. */
#define FS_CHECKPOINT_ROW 11
#define FS_CHECKPOINT_NAME "checkpoint"
/* The cycle and done flag of dir's checkpoint from its header alone (no CRC,
 * no packing: cheap, for the sweep's view of its jobs); -1 when the file is
 * missing, not a regular file, or not of this format version. */
int fs_checkpoint_peek(const char *dir, int64_t *t, int *done);

#endif
