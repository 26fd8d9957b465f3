/* sdd.h: the steepest-descent deposition (SDD) engine in 3D (docs/model.md §7) and the
 * rigid clusters it drops.
 *
 * A sediment (fs_sdd) holds fixed spheres of diameter 1 in a periodic L x L
 * cell above a hard ground (centres at z >= 1/2).  fs_sdd_drop releases one
 * rigid cluster above everything below it, settles it by the event-driven rules of
 * docs/model.md §7 (fall, roll on one or two supports, events E1-E4, steepest admissible
 * motion, remedies) and adds its spheres to the sediment.
 *
 * Guarantees: no two spheres overlap by more than 1e-9; a cluster moves by one
 * accumulated rigid transform (unit quaternion plus translation) applied to its
 * body-frame coordinates, so its internal distances are kept to rounding (a
 * single sphere, whose body is its centre, moves by the translation alone);
 * results depend only on the inputs and the rng stream (no globals, no
 * dependence on threads).  Functions never print and never exit.
 */
#ifndef FS_SDD_H
#define FS_SDD_H

#include "fragsed.h"
#include "rng.h"

#include <stddef.h>
#include <stdint.h>

typedef struct fs_sdd fs_sdd;

/* Tolerances of docs/model.md §7.7 and the remedies of section 4. */
typedef struct fs_sdd_params {
    double eps_c;         /* contact tolerance on the centre distance (1e-8) */
    double eps_open;      /* opening threshold on the cosine of velocity and normal (1e-6) */
    double eps_g;         /* descent threshold on the steepness (1e-12) */
    double dphi;          /* angle of one frustrated step, radians (0.01) */
    int64_t max_events;   /* events without descending by a diameter before a re-drop (1e6) */
    int64_t crawl_window; /* crawl check: every this many events (2000; 0: off) the COM */
    double crawl_descent; /* must have descended by this much, else re-drop (0.002) */
} fs_sdd_params;

/* Counters, accumulated over the drops given the same stats object. */
typedef struct fs_sdd_stats {
    int64_t drops;                 /* clusters settled */
    int64_t events;                /* motion segments (events) */
    int64_t falls, rolls1, rolls2; /* segments by motion M0, M1, M2 */
    int64_t frustrated_steps;      /* finite rotations by dphi (section 4) */
    int64_t tilts;                 /* tiny seeded tilts off an unstable balance */
    int64_t stalls;                /* events in which the centre of mass moved < 1e-10 */
    int64_t redrops;               /* re-drops (repeated stalls, no progress, crawling) */
    int64_t freezes;               /* clusters frozen (re-drops used up, or jammed) */
    int64_t crawls;  /* of which frozen while crawling (chattering between supports) */
    int64_t ground;  /* clusters that came to rest on the ground */
    double max_rise; /* largest rise of the centre of mass over one event */
    double min_dist; /* smallest contact distance seen at any event (1 ideally) */
} fs_sdd_stats;

void fs_sdd_params_default(fs_sdd_params *p);
/* Check the ranges of the parameters (message names the field). */
fs_status fs_sdd_params_check(const fs_sdd_params *p, fs_error *e);
void fs_sdd_stats_init(fs_sdd_stats *st);

/* ---------------------------------------------------------- sediment */

/* A sediment of dimension dim (3: spheres in an L x L cell; 2: disks in a
 * strip of width L, the x-z plane) on (x, y, z) always: in 2D y is 0 on output
 * and ignored on input.  An empty sediment of period L (2 <= L <= 1e6) with
 * room for capacity particles (it grows as needed). */
fs_status fs_sdd_create(int dim, double L, size_t capacity, fs_sdd **out, fs_error *e);
void fs_sdd_destroy(fs_sdd *s);
int fs_sdd_dim(const fs_sdd *s);
/* Back to the empty floor (keeps the memory). */
void fs_sdd_clear(fs_sdd *s);
size_t fs_sdd_count(const fs_sdd *s);
double fs_sdd_period(const fs_sdd *s);
/* Centre of fixed particle i, x (and y) in [0, L). */
void fs_sdd_position(const fs_sdd *s, size_t i, double p[3]);
/* Add one fixed particle (x, y wrapped into [0, L); z >= 1/2).  No overlap check. */
fs_status fs_sdd_add_fixed(fs_sdd *s, const double p[3], fs_error *e);

/* Drop one rigid cluster of m particles: body[3*m] are their centres relative
 * to its centre of mass, already rotated; (x, y) the horizontal position of the
 * centre of mass.  Releases it 1.5 above the highest particle within 1.5 of
 * its own (horizontally: docs/model.md §7.1), settles it by the rules of
 * docs/model.md §7, adds its particles to the sediment (indices count .. count+m-1, in
 * body order) and writes their final centres (x, y wrapped into [0, L)) into
 * out[3*m].  rng serves tie-breaking tilts and re-drops (a re-drop takes a new
 * random position and rotation).  st (may be NULL) accumulates the counters. */
fs_status fs_sdd_drop(fs_sdd *s, const fs_sdd_params *p, const double *body, int m, double x,
                      double y, fs_rng *rng, double *out, fs_sdd_stats *st, fs_error *e);

/* The stability rule of docs/model.md §7.4 for a cluster whose particle centres
 * are pos[3*m] (any periodic images), against the fixed particles with index
 * < n_below only: *stable = 1 when it touches the ground or no admissible
 * descending motion exists. */
fs_status fs_sdd_check_rest(fs_sdd *s, const fs_sdd_params *p, const double *pos, int m,
                            size_t n_below, int *stable, fs_error *e);

/* Number of contacts (centre distance <= 1 + eps_c, ground excluded) of every
 * fixed particle into count[fs_sdd_count(s)]. */
fs_status fs_sdd_contacts(fs_sdd *s, double eps_c, int *count, fs_error *e);
/* Smallest centre distance between two fixed particles (periodic), or +inf. */
fs_status fs_sdd_min_distance(fs_sdd *s, double *dmin, fs_error *e);
/* Threads of fs_sdd_contacts and fs_sdd_min_distance (1 at creation; the
 * results do not depend on it). */
void fs_sdd_set_threads(fs_sdd *s, int threads);

/* ------------------------------------------------ parallel deposition */

/* The columns of the neighbour grid that one settling read (each once), for
 * the parallel deposition (sdd_parallel.c); overflow: the list could not grow
 * (the settling then counts as conflicting); zlow: the lowest bottom of the
 * searches it left out as lying wholly above the sediment's top when it
 * began (INFINITY: none), so that it stays valid while fs_sdd_top stays
 * below zlow. */
typedef struct fs_sdd_reads {
    uint32_t *col;
    size_t n, cap;
    int overflow;
    double zlow;
} fs_sdd_reads;

/* A worker settles clusters on a sediment as it is, without adding them, and
 * records what each settling read (fs_sdd_reads): several workers may settle at
 * once on one sediment while nothing adds to it.  Its results are those of
 * fs_sdd_drop on the same sediment. */
typedef struct fs_sdd_worker fs_sdd_worker;
fs_status fs_sdd_worker_create(const fs_sdd *s, fs_sdd_worker **out, fs_error *e);
void fs_sdd_worker_destroy(fs_sdd_worker *w);
/* fs_sdd_drop's settling on s (read only), the final centres into out[3*m],
 * the columns read and the lowest search left out above the top into rd
 * (emptied first); nothing is added. */
fs_status fs_sdd_worker_settle(fs_sdd_worker *w, const fs_sdd *s, const fs_sdd_params *p,
                               const double *body, int m, double x, double y, fs_rng *rng,
                               double *out, fs_sdd_stats *st, fs_sdd_reads *rd, fs_error *e);
/* Fix the m particles settled at pos[3*m] (as fs_sdd_worker_settle wrote
 * them): indices count .. count+m-1; all of them or none. */
fs_status fs_sdd_add_cluster(fs_sdd *s, const double *pos, int m, fs_error *e);
/* The neighbour-grid column of a wrapped centre p[3], and the number of read
 * ids: what fs_sdd_reads.col can hold, the columns (0 .. columns - 1, the
 * ids of fs_sdd_column) and in 3D, after them, each column's highest top of
 * the 3 x 3 columns about it. */
size_t fs_sdd_column(const fs_sdd *s, const double p[3]);
size_t fs_sdd_columns(const fs_sdd *s);
/* The height of the highest fixed centre (-INFINITY when none); while shared,
 * readable while a commit runs. */
double fs_sdd_top(const fs_sdd *s);
/* Sharing (the stream of sdd_parallel.c): while on, workers may settle on s
 * while its commits (fs_sdd_add_cluster, fs_sdd_drop) run on one thread,
 * each on the particles fixed when it began (fs_sdd_worker_limit); a
 * column array a commit replaces is kept, tagged with the last
 * fs_sdd_retire_tag, until fs_sdd_reclaim(s, safe) with safe >= its tag (no
 * reader started before that commit still runs).  Off frees all of them. */
void fs_sdd_share(fs_sdd *s, int on);
void fs_sdd_retire_tag(fs_sdd *s, uint64_t tag);
/* Versions of the read ids beyond the columns: a commit that raises one
 * stores the last fs_sdd_retire_tag into ver[id] (ver: fs_sdd_columns
 * entries; the caller sets those of the columns it commits into).  NULL:
 * not kept. */
void fs_sdd_versions(fs_sdd *s, uint64_t *ver);
void fs_sdd_reclaim(fs_sdd *s, uint64_t safe);
/* A worker on a shared sediment settles on its first n particles only (those
 * fixed when the settling began: the columns may hold more by then). */
void fs_sdd_worker_limit(fs_sdd_worker *w, size_t n);

/* Add the counters of a to those of to (sums; max_rise and min_dist the extremes). */
void fs_sdd_stats_add(fs_sdd_stats *to, const fs_sdd_stats *a);

/* count clusters dropped in index order (sdd_parallel.c): cluster i has
 * mass(ctx, i) particles; prepare(ctx, i, ...) writes its rotated body
 * (3 mass doubles), horizontal position and settling stream; its final
 * centres go to output(ctx, i) when output is set and returns non-NULL.  All
 * three must be safe to call from several threads at once (functions of i). */
typedef struct fs_sdd_batch {
    uint64_t count;
    int (*mass)(void *ctx, uint64_t i);
    void (*prepare)(void *ctx, uint64_t i, double *body, double *x, double *y, fs_rng *settle);
    double *(*output)(void *ctx, uint64_t i);
    void *ctx;
    int threads;  /* workers; 1: the sequential loop */
    int inflight; /* the clusters in flight at most (the window); 0: adapted
                   * to the conflicts */
} fs_sdd_batch;

/* What the parallel deposition did (the counts are 0 on the sequential loop).
 * On more than one thread they depend on the timing of the workers; the
 * result never does. */
typedef struct fs_sdd_pstats {
    /* there are no rounds: the settlings over the mean number of clusters in
     * flight (so that computed / rounds is that mean) */
    int64_t rounds;
    int64_t computed;   /* settlings, the drops again of stale ones included */
    int64_t recomputed; /* of which drops again: an earlier cluster changed what they read */
    int64_t deferred;   /* clusters that waited to be the head (far heavier than the mean) */
    /* CPU seconds of all threads (their settlings and commits, not their
     * waits), and of the busiest thread: about what the deposition takes with
     * a free core per thread, whatever the load */
    double cpu_seconds, critical_seconds;
} fs_sdd_pstats;

/* Drop the clusters of b onto s as fs_sdd_drop would one after the other,
 * with the same result bit for bit on any number of threads (sdd_parallel.c
 * says how).  st accumulates the counters; ps (may be NULL) the parallel
 * ones; on failure *failed (may be NULL) is the cluster at fault, and s holds
 * the clusters before it, as after the sequential loop. */
fs_status fs_sdd_drop_batch(fs_sdd *s, const fs_sdd_params *p, const fs_sdd_batch *b,
                            fs_sdd_stats *st, fs_sdd_pstats *ps, uint64_t *failed, fs_error *e);

/* A uniformly random rotation of body[3*m] in place: Haar on SO(3) in 3D, a
 * uniform angle in the x-z plane in 2D. */
void fs_sdd_random_rotation(int dim, fs_rng *r, double *body, int m);

/* ------------------------------------------------------------- clusters */

/* A rigid cluster in its body frame: m sphere centres, centre of mass at 0. */
typedef struct fs_sdd_cluster {
    int m;
    double *xyz; /* 3*m */
} fs_sdd_cluster;

/* "sphere", "hexapod:n" (1 <= n <= 1000), "shell:n" (1 <= n <= 100), or the
 * path of an extended XYZ file (count, comment, then `S x y z` lines;
 * at most 100000 spheres, none overlapping another by more than 1e-9). */
fs_status fs_sdd_cluster_parse(const char *spec, fs_sdd_cluster *c, fs_error *e);
fs_status fs_sdd_cluster_read_xyz(const char *path, fs_sdd_cluster *c, fs_error *e);
/* Take ownership of a copy of xyz[3*m], moved so that its centre of mass is 0. */
fs_status fs_sdd_cluster_from(const double *xyz, int m, fs_sdd_cluster *c, fs_error *e);
void fs_sdd_cluster_free(fs_sdd_cluster *c);
/* Largest distance of a sphere centre from the centre of mass. */
double fs_sdd_cluster_radius(const fs_sdd_cluster *c);

/* A Haar-random (uniform on SO(3)) rotation matrix, row major, from a uniform
 * unit quaternion (Shoemake's method). */
void fs_sdd_haar_rotation(fs_rng *r, double R[9]);
/* out[3*m] = R * in[3*m] (out may equal in). */
void fs_sdd_rotate(const double R[9], const double *in, int m, double *out);

/* 2D shapes: "disk", "chain:n" (1 <= n <= 100000 touching disks in a row along
 * x), or the path of an extended XYZ file (count, comment, `S x y z` lines with
 * y = 0; x and z are used).  c->xyz holds (x, 0, z) triples, centre of mass 0. */
fs_status fs_sdd2_cluster_parse(const char *spec, fs_sdd_cluster *c, fs_error *e);

/* A uniform rotation angle in [0, 2 pi): R = [[cos, -sin], [sin, cos]] acting on
 * (x, z), row major. */
void fs_sdd2_rotation(fs_rng *r, double R[4]);
/* out[2*m] = R * (x, z) of the cluster's triples xyz[3*m]. */
void fs_sdd2_rotate(const double R[4], const double *xyz, int m, double *out);

#endif
