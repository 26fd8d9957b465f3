/* deposit_cmd.c: `fragsed deposit`, its option table and a short body: the
 * cluster of --shape, the checks, the deposition of the library (deposit.c:
 * K copies dropped by the steepest-descent engine, docs/model.md §7, in 3D or in the x-z
 * plane), then DIR/packing.xyz and DIR/summary.txt (also printed on stdout). */
#include "cli.h"
#include "deposit.h"
#include "fragsed.h"
#include "internal.h"
#include "options.h"
#include "sdd.h"
#include "xyz.h"

#include <dirent.h>
#include <errno.h>
#include <inttypes.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int fs_cmd_deposit(int argc, char **argv);

typedef struct dep_opts {
    const char *shape;
    int64_t count;
    double L;
    uint64_t seed;
    const char *out;
    int64_t threads;
    double dphi;
    int64_t dim;
    int64_t vtk;
} dep_opts;

/* The options; their defaults are applied from the table (dep_parse). */
#define DO(f) offsetof(dep_opts, f)
/* Kept as a table, one option to an entry (clang-format would put every field
 * on a line of its own). */
/* clang-format off */
static const fs_opt dep_table[] = {
    {.name = "dim", .kind = FS_OPT_I64, .offset = DO(dim), .lo = 2, .hi = 3, .def = "3",
     .metavar = "D", .help = "dimension"},
    {.name = "shape", .kind = FS_OPT_STR, .offset = DO(shape), .metavar = "SHAPE",
     .help = "cluster (default sphere; disk with --dim 2):\n"
             "3D: sphere | hexapod:n (n in [1, 1000], a centre sphere and\n"
             "n-1 touching spheres along each of +-x, +-y, +-z) |\n"
             "shell:n (n in [1, 100], the n^3-(n-2)^3 surface spheres of an\n"
             "n x n x n simple-cubic block) | PATH of an extended XYZ file\n"
             "(count, comment, then `S x y z` lines; <= 100000 spheres)\n"
             "2D: disk | chain:n (n in [1, 100000] touching disks in a row\n"
             "along x) | PATH of an extended XYZ file with every y = 0"},
    {.name = "count", .kind = FS_OPT_I64, .offset = DO(count), .lo = 1, .hi = 100000000,
     .def = "1000", .metavar = "K", .help = "number of clusters (K * spheres <= 2^31)"},
    {.name = "L", .kind = FS_OPT_F64, .offset = DO(L), .flo = 2, .fhi = 100000, .def = "30",
     .metavar = "L", .help = "horizontal period (and L >= 2 r + 1 for a cluster of\n"
                             "radius r so that it never touches its own image)"},
    {.name = "seed", .kind = FS_OPT_U64, .offset = DO(seed), .def = "1", .metavar = "S",
     .help = "random seed"},
    {.name = "out", .kind = FS_OPT_STR, .offset = DO(out), .metavar = "DIR",
     .help = "output directory (required; must not exist or be empty)"},
    {.name = "threads", .kind = FS_OPT_I64, .offset = DO(threads), .lo = 0, .hi = 1024,
     .def = "1", .metavar = "T", .help = "threads (0 = all cores): clusters settle in parallel,\n"
                                        "with the same results on any T"},
    {.name = "dphi", .kind = FS_OPT_F64, .offset = DO(dphi), .flo = 1e-6, .fhi = 1,
     .def = "0.01", .metavar = "X", .help = "angle of one frustrated step, radians"},
    {.name = "vtk", .kind = FS_OPT_BOOL, .offset = DO(vtk), .def = "0",
     .help = "1: also write DIR/packing.vtp (VTK PolyData, ParaView)"},
};
/* clang-format on */
#define DEP_NOPTS (sizeof dep_table / sizeof dep_table[0])

size_t fs_deposit_tables(fs_opt_table *t)
{
    t[0] = (fs_opt_table){.opt = dep_table, .n = DEP_NOPTS};
    return 1;
}

static void dep_help(FILE *f)
{
    fprintf(
        f,
        "usage: fragsed deposit --out DIR [options]\n"
        "\n"
        "Sequential deposition of K copies of one rigid cluster onto the empty floor\n"
        "of an L x L periodic cell by steepest descent (docs/model.md §7): each copy is rotated\n"
        "Haar-randomly about its centre of mass, placed at a uniformly random\n"
        "horizontal position, released above everything below it and settled.\n"
        "With --threads T several copies settle at once where they cannot meet,\n"
        "with the sequential result bit for bit.  Writes DIR/packing.xyz (extended\n"
        "XYZ; the column `cluster` numbers the copies 0 .. K-1 in the order they\n"
        "were dropped; with --vtk 1 also DIR/packing.vtp) and DIR/summary.txt (also\n"
        "on stdout).  DIR is made with its missing parents.\n"
        "\n"
        "With --dim 2 the clusters are rigid sets of disks in the x-z plane, dropped\n"
        "into a periodic strip of width L (uniform random angle and position);\n"
        "packing.xyz then has y = 0 and pbc=\"T F F\".\n"
        "\n"
        "options:\n");
    fs_opt_table t = {.opt = dep_table, .n = DEP_NOPTS};
    fs_opt_help_all(f, &t, 1);
}

static int dep_bad(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int dep_bad(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "fragsed deposit: ");
    vfprintf(stderr, fmt, ap);
    fprintf(stderr, "\n(see fragsed deposit --help)\n");
    va_end(ap);
    return 2;
}

/* Set o to the defaults, then read the command line into it.  -1: go on;
 * else the exit status (help printed, or the message). */
static int dep_parse(int argc, char **argv, dep_opts *o)
{
    fs_error e;
    fs_status st = fs_opt_defaults(dep_table, DEP_NOPTS, o, &e);
    (void)st; /* the defaults are values of their kind */
    fs_opt_table t = {.opt = dep_table, .n = DEP_NOPTS, .base = o};
    fs_opt_args a = {.tables = &t, .ntables = 1};
    if (fs_opt_parse(&a, argc, argv, &e))
        return dep_bad("%s", e.msg);
    if (a.help) {
        dep_help(stdout);
        return 0;
    }
    return -1;
}

/* 1 when path exists and is a non-empty directory or not a directory at all. */
static int dep_dir_unusable(const char *path, int *exists)
{
    struct stat sb;
    *exists = 0;
    if (stat(path, &sb) != 0)
        return 0;
    *exists = 1;
    if (!S_ISDIR(sb.st_mode))
        return 1;
    DIR *d = opendir(path);
    if (!d)
        return 1;
    struct dirent *de;
    int nonempty = 0;
    while ((de = readdir(d))) {
        if (strcmp(de->d_name, ".") && strcmp(de->d_name, "..")) {
            nonempty = 1;
            break;
        }
    }
    closedir(d);
    return nonempty;
}

/* packing.xyz (and packing.vtp with --vtk 1), atomically: the cell is as tall
 * as the highest particle top (not rounded, unlike a run's packing.xyz), one
 * unit deep in 2D, there is no comment, and the column `cluster` is the index
 * of the copy (drop) each particle belongs to.  0: errno says why. */
static int dep_write_files(const dep_opts *o, int m, const fs_deposit_result *r)
{
    int ok = 1;
    for (int k = 0; k < 1 + (o->vtk != 0) && ok; k++) {
        char path[FS_PATH_MAX + 32];
        snprintf(path, sizeof path, "%s/packing.%s", o->out, k ? "vtp" : "xyz");
        fs_atomic a;
        fs_error e;
        ok = fs_atomic_open(&a, path, &e) == FS_OK;
        fs_status st = ok ? fs_deposit_write(a.f, k, (int)o->dim, o->L, m, r) : FS_OK;
        if (ok && st) {
            int err = st == FS_ENOMEM ? ENOMEM : fs_stream_error(a.f);
            fs_atomic_abort(&a);
            errno = err ? err : EIO;
            ok = 0;
        } else if (ok) {
            ok = fs_atomic_commit(&a, &e) == FS_OK;
        }
    }
    return ok;
}

/* summary.txt, key by key; the 2D file opens with its dimension, counts disks
 * and has no M2 segments. */
static void dep_summary(char *buf, size_t n, const dep_opts *o, int m, const fs_deposit_result *r)
{
    const char *w = o->dim == 2 ? "disks" : "spheres";
    const fs_sdd_stats *st = &r->stats;
    size_t u = 0;
#define PUT(...) (u += (size_t)snprintf(buf + (u < n ? u : n), u < n ? n - u : 0, __VA_ARGS__))
    if (o->dim == 2)
        PUT("dim = 2\n");
    PUT("shape = %s\n%s_per_cluster = %d\ncount = %" PRId64 "\nN = %zu\n", o->shape, w, m, o->count,
        r->n);
    PUT("L = %.17g\nseed = %" PRIu64 "\ndphi = %.17g\nthreads = %" PRId64 "\n", o->L, o->seed,
        o->dphi, o->threads);
    PUT("h = %.10g\nh0 = %.10g\nphi = %.10g\ncoordination = %.6g\n", r->h, r->h0, r->phi,
        r->coordination);
    PUT("events = %" PRId64 "\nevents_per_cluster = %.6g\n", st->events,
        (double)st->events / (double)o->count);
    PUT("segments_fall = %" PRId64 "\nsegments_roll1 = %" PRId64 "\n", st->falls, st->rolls1);
    if (o->dim == 3)
        PUT("segments_roll2 = %" PRId64 "\n", st->rolls2);
    PUT("frustrated_steps = %" PRId64 "\ntilts = %" PRId64 "\nstalls = %" PRId64 "\n",
        st->frustrated_steps, st->tilts, st->stalls);
    PUT("redrops = %" PRId64 "\nfreezes = %" PRId64 "\ncrawl_freezes = %" PRId64 "\n", st->redrops,
        st->freezes, st->crawls);
    PUT("clusters_on_ground = %" PRId64 "\nmax_com_rise = %.3g\nmin_distance = %.17g\n", st->ground,
        st->max_rise, r->min_distance);
    if (r->par.rounds > 0)
        PUT("in_flight_per_round = %.6g\nrecomputed = %" PRId64 "\n",
            (double)r->par.computed / (double)r->par.rounds, r->par.recomputed);
    double N = (double)r->n, s = r->seconds, c = r->cpu_seconds;
    PUT("seconds = %.6g\n%s_per_second = %.6g\ncpu_seconds = %.6g\n%s_per_cpu_second = %.6g\n", s,
        w, s > 0 ? N / s : 0.0, c, w, c > 0 ? N / c : 0.0);
#undef PUT
}

/* The cluster of --shape in --dim; -1: go on, else the exit status. */
static int dep_cluster(const dep_opts *o, fs_sdd_cluster *cl)
{
    fs_error e;
    fs_status st = o->dim == 2 ? fs_sdd2_cluster_parse(o->shape, cl, &e)
                               : fs_sdd_cluster_parse(o->shape, cl, &e);
    if (!st)
        return -1;
    if (st == FS_EINVAL)
        return dep_bad("%s", e.msg);
    fprintf(stderr, "fragsed deposit: %s\n", e.msg);
    return 5;
}

/* --out: an empty directory, made (with its missing parents) when absent; -1:
 * go on, else the exit status. */
static int dep_outdir(const char *out)
{
    int exists = 0;
    if (dep_dir_unusable(out, &exists))
        return dep_bad("--out %s: exists and is not an empty directory", out);
    char top[FS_PATH_MAX];
    fs_error e;
    fs_status st = exists ? FS_OK : fs_mkdirs(out, top, sizeof top, &e);
    if (!st)
        return -1;
    if (st == FS_EINVAL)
        return dep_bad("--%s", e.msg);
    fprintf(stderr, "fragsed deposit: %s\n", e.msg);
    return 3;
}

/* packing.xyz, then summary.txt (also on stdout); the exit status. */
static int dep_write(const dep_opts *o, int m, const fs_deposit_result *r)
{
    char sum[FS_PATH_MAX + 4096], path[FS_PATH_MAX + 32]; /* room for a --shape path */
    dep_summary(sum, sizeof sum, o, m, r);
    if (!dep_write_files(o, m, r)) {
        fprintf(stderr, "fragsed deposit: cannot write %s/packing.%s: %s\n", o->out,
                o->vtk ? "{xyz,vtp}" : "xyz", strerror(errno));
        return 3;
    }
    snprintf(path, sizeof path, "%s/summary.txt", o->out);
    FILE *f = fopen(path, "w");
    if (!f || fputs(sum, f) < 0 || fclose(f) != 0) {
        fprintf(stderr, "fragsed deposit: cannot write %s: %s\n", path, strerror(errno));
        return 3;
    }
    fputs(sum, stdout);
    return 0;
}

int fs_cmd_deposit(int argc, char **argv)
{
    dep_opts o = {0};
    int code = dep_parse(argc, argv, &o);
    if (code >= 0)
        return code;
    if (!o.out)
        return dep_bad("--out DIR is required (a directory that does not exist or is empty)");
    if (!o.shape)
        o.shape = o.dim == 2 ? "disk" : "sphere";
    fs_sdd_cluster cl;
    if ((code = dep_cluster(&o, &cl)) >= 0)
        return code;
    const fs_deposit_params p = {.dim = (int)o.dim,
                                 .cluster = &cl,
                                 .shape = o.shape,
                                 .count = o.count,
                                 .L = o.L,
                                 .seed = o.seed,
                                 .dphi = o.dphi,
                                 .threads = fs_threads_resolve(o.threads)};
    fs_error e;
    fs_deposit_result r;
    if (fs_deposit_check(&p, &e))
        code = dep_bad("%s", e.msg);
    else
        code = dep_outdir(o.out);
    if (code < 0) {
        fs_status st = fs_deposit_run(&p, &r, &e);
        if (st)
            fprintf(stderr, "fragsed deposit: %s\n", e.msg);
        code = st ? (st == FS_ENOMEM ? 5 : 4) : dep_write(&o, cl.m, &r);
        fs_deposit_result_free(&r);
    }
    fs_sdd_cluster_free(&cl);
    return code;
}
