/* deposit_cmd.c: `fragsed deposit`, sequential deposition of K copies of one
 * rigid cluster onto the empty floor of an L x L periodic cell by the 3D
 * steepest-descent engine (sdd.md), each copy Haar-randomly rotated about its
 * centre of mass and placed at a uniformly random horizontal position; with
 * --dim 2, of disks in a periodic strip of width L by the 2D engine (sdd2.c),
 * each copy rotated by a uniform angle.
 * Writes DIR/packing.xyz and DIR/summary.txt (also printed on stdout). */
#include "fragsed.h"
#include "options.h"
#include "rng.h"
#include "sdd.h"
#include "sdd2.h"
#include "xyz.h"

#include <dirent.h>
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

int fs_cmd_deposit(int argc, char **argv);

#define DEP_PI 3.14159265358979323846

typedef struct dep_opts {
    const char *shape;
    int64_t count;
    double L;
    uint64_t seed;
    const char *out;
    int64_t threads;
    double dphi;
    int64_t dim;
} dep_opts;

/* The options; their defaults are applied from the table (dep_parse). */
#define DO(f) offsetof(dep_opts, f)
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
     .def = "1", .metavar = "T", .help = "threads (0 = all cores); deposition is sequential,\n"
                                        "so T changes neither the results nor the speed"},
    {.name = "dphi", .kind = FS_OPT_F64, .offset = DO(dphi), .flo = 1e-6, .fhi = 1,
     .def = "0.01", .metavar = "X", .help = "angle of one frustrated step, radians"},
};
#define DEP_NOPTS (sizeof dep_table / sizeof dep_table[0])

static void dep_help(FILE *f)
{
    fprintf(f,
            "usage: fragsed deposit --out DIR [options]\n"
            "\n"
            "Sequential deposition of K copies of one rigid cluster onto the empty floor\n"
            "of an L x L periodic cell by steepest descent (sdd.md): each copy is rotated\n"
            "Haar-randomly about its centre of mass, placed at a uniformly random\n"
            "horizontal position, released above everything and settled.  Writes\n"
            "DIR/packing.xyz (extended XYZ) and DIR/summary.txt (also on stdout).\n"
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

static double dep_clock(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* packing.xyz: 3D centres pos[3n]; the cell is as tall as the highest sphere
 * top (not rounded, unlike a run's packing.xyz) and there is no comment. */
static int dep_write_xyz(const char *path, const double *pos, size_t n, double L)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return 0;
    double H = 1;
    for (size_t i = 0; i < n; i++)
        if (pos[3 * i + 2] + 0.5 > H)
            H = pos[3 * i + 2] + 0.5;
    const fs_xyz_header h = {n, 3, {L, L, H}, 1, NULL};
    int ok = fs_xyz_write(f, &h, pos) == FS_OK;
    ok = (fclose(f) == 0) && ok;
    return ok;
}

/* The same for --dim 2: disks pos[2n] as (x, z), written with y = 0. */
static int dep_write_xyz2(const char *path, const double *pos, size_t n, double L)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return 0;
    double H = 1;
    for (size_t i = 0; i < n; i++)
        if (pos[2 * i + 1] + 0.5 > H)
            H = pos[2 * i + 1] + 0.5;
    const fs_xyz_header h = {n, 2, {L, 1, H}, 1, NULL};
    fs_xyz_writer w;
    fs_status st = fs_xyz_write_begin(&w, f, &h);
    for (size_t i = 0; i < n && !st; i++)
        st = fs_xyz_write_row(&w, pos[2 * i], 0, pos[2 * i + 1]);
    int ok = (st ? st : fs_xyz_write_end(&w)) == FS_OK;
    ok = (fclose(f) == 0) && ok;
    return ok;
}

/* --dim 2: the same deposition with the 2D engine (disks in a strip). */
static int dep_deposit2(const dep_opts *o)
{
    fs_error e;
    fs_sdd_cluster cl;
    fs_status st = fs_sdd2_cluster_parse(o->shape, &cl, &e);
    if (st)
        return st == FS_EINVAL ? dep_bad("%s", e.msg)
                               : (fprintf(stderr, "fragsed deposit: %s\n", e.msg), 5);
    double rad = fs_sdd_cluster_radius(&cl);
    int m = cl.m;
    if (o->L < 2 * rad + 1) {
        fs_sdd_cluster_free(&cl);
        return dep_bad("--L %.17g: a cluster of radius %.6g (--shape %s) needs L >= %.6g so "
                       "that it never touches its own periodic image", o->L, rad, o->shape,
                       2 * rad + 1);
    }
    if ((double)o->count * m > 2147483647.0) {
        fs_sdd_cluster_free(&cl);
        return dep_bad("--count %" PRId64 ": K times %d disks exceeds 2^31 - 1", o->count, m);
    }
    int exists = 0;
    if (dep_dir_unusable(o->out, &exists)) {
        fs_sdd_cluster_free(&cl);
        return dep_bad("--out %s: exists and is not an empty directory", o->out);
    }
    if (!exists && mkdir(o->out, 0777) != 0) {
        int err = errno;
        fs_sdd_cluster_free(&cl);
        if (err == ENOENT || err == ENOTDIR)
            return dep_bad("--out %s: cannot create the directory: %s", o->out, strerror(err));
        fprintf(stderr, "fragsed deposit: cannot create directory %s: %s\n", o->out,
                strerror(err));
        return 3;
    }
    size_t N = (size_t)o->count * (size_t)m;
    fs_sdd2 *s = NULL;
    double *pos = malloc(sizeof(double) * 2 * N);
    double *rot = malloc(sizeof(double) * 2 * (size_t)m);
    int *cnt = malloc(sizeof(int) * N);
    if (!pos || !rot || !cnt || fs_sdd2_create(o->L, N, &s, &e)) {
        fprintf(stderr, "fragsed deposit: out of memory for %zu disks\n", N);
        free(pos);
        free(rot);
        free(cnt);
        fs_sdd2_destroy(s);
        fs_sdd_cluster_free(&cl);
        return 5;
    }
    /* touch the output memory before the clock starts: its page faults are not
     * deposition work */
    memset(pos, 0, sizeof(double) * 2 * N);
    fs_sdd_params par;
    fs_sdd_params_default(&par);
    par.dphi = o->dphi;
    fs_sdd_stats stats;
    fs_sdd_stats_init(&stats);
    int code = 0;
    double t0 = dep_clock(CLOCK_MONOTONIC), c0 = dep_clock(CLOCK_PROCESS_CPUTIME_ID);
    for (int64_t i = 0; i < o->count; i++) {
        fs_rng pr = fs_rng_key(o->seed, 0, FS_RNG_PLACE, (uint64_t)i);
        double R[4];
        if (m == 1) {
            (void)fs_rng_uniform(&pr); /* the angle of a disk: drawn, not needed */
            rot[0] = rot[1] = 0;
        } else {
            fs_sdd2_rotation(&pr, R);
            fs_sdd2_rotate(R, cl.xyz, m, rot);
        }
        double x = o->L * fs_rng_uniform(&pr);
        fs_rng sr = fs_rng_key(o->seed, 0, FS_RNG_SETTLE, (uint64_t)i);
        st = fs_sdd2_drop(s, &par, rot, m, x, &sr, pos + 2 * (size_t)i * (size_t)m, &stats,
                          &e);
        if (st) {
            fprintf(stderr, "fragsed deposit: cluster %" PRId64 ": %s\n", i, e.msg);
            code = st == FS_ENOMEM ? 5 : 4;
            break;
        }
    }
    double secs = dep_clock(CLOCK_MONOTONIC) - t0;
    double csecs = dep_clock(CLOCK_PROCESS_CPUTIME_ID) - c0;
    if (code == 0 && fs_sdd2_contacts(s, par.eps_c, cnt, &e)) {
        fprintf(stderr, "fragsed deposit: %s\n", e.msg);
        code = 5;
    }
    if (code == 0) {
        double zs = 0, cs = 0;
        for (size_t i = 0; i < N; i++) {
            zs += pos[2 * i + 1];
            cs += cnt[i];
        }
        double h = 2 * zs / (double)N;
        double h0 = (double)N * (DEP_PI / 4) / o->L;
        double dmin = 0;
        fs_sdd2_min_distance(s, &dmin, &e);
        char sum[4096];
        snprintf(
            sum, sizeof sum,
            "dim = 2\nshape = %s\ndisks_per_cluster = %d\ncount = %" PRId64 "\nN = %zu\n"
            "L = %.17g\nseed = %" PRIu64 "\ndphi = %.17g\nthreads = %" PRId64 "\n"
            "h = %.10g\nh0 = %.10g\nphi = %.10g\ncoordination = %.6g\n"
            "events = %" PRId64 "\nevents_per_cluster = %.6g\n"
            "segments_fall = %" PRId64 "\nsegments_roll1 = %" PRId64
            "\nfrustrated_steps = %" PRId64 "\ntilts = %" PRId64 "\nstalls = %" PRId64
            "\nredrops = %" PRId64 "\nfreezes = %" PRId64 "\ncrawl_freezes = %" PRId64
            "\nclusters_on_ground = %" PRId64
            "\nmax_com_rise = %.3g\nmin_distance = %.17g\n"
            "seconds = %.6g\ndisks_per_second = %.6g\ncpu_seconds = %.6g\n"
            "disks_per_cpu_second = %.6g\n",
            o->shape, m, o->count, N, o->L, o->seed, o->dphi, o->threads, h, h0, h0 / h,
            cs / (double)N, stats.events, (double)stats.events / (double)o->count,
            stats.falls, stats.rolls1, stats.frustrated_steps, stats.tilts, stats.stalls,
            stats.redrops, stats.freezes, stats.crawls, stats.ground, stats.max_rise, dmin,
            secs, secs > 0 ? (double)N / secs : 0.0, csecs,
            csecs > 0 ? (double)N / csecs : 0.0);
        char path[FS_PATH_MAX + 32];
        snprintf(path, sizeof path, "%s/packing.xyz", o->out);
        if (!dep_write_xyz2(path, pos, N, o->L)) {
            fprintf(stderr, "fragsed deposit: cannot write %s: %s\n", path, strerror(errno));
            code = 3;
        } else {
            snprintf(path, sizeof path, "%s/summary.txt", o->out);
            FILE *f = fopen(path, "w");
            if (!f || fputs(sum, f) < 0 || fclose(f) != 0) {
                fprintf(stderr, "fragsed deposit: cannot write %s: %s\n", path,
                        strerror(errno));
                code = 3;
            } else {
                fputs(sum, stdout);
            }
        }
    }
    free(pos);
    free(rot);
    free(cnt);
    fs_sdd2_destroy(s);
    fs_sdd_cluster_free(&cl);
    return code;
}

int fs_cmd_deposit(int argc, char **argv)
{
    dep_opts o = {NULL, 1000, 30, 1, NULL, 1, 0.01, 3};
    int parsed = dep_parse(argc, argv, &o);
    if (parsed >= 0)
        return parsed;
    if (!o.out)
        return dep_bad("--out DIR is required (a directory that does not exist or is empty)");
    if (!o.shape)
        o.shape = o.dim == 2 ? "disk" : "sphere";
    if (o.dim == 2)
        return dep_deposit2(&o);

    fs_error e;
    fs_sdd_cluster cl;
    fs_status st = fs_sdd_cluster_parse(o.shape, &cl, &e);
    if (st)
        return st == FS_EINVAL ? dep_bad("%s", e.msg)
                               : (fprintf(stderr, "fragsed deposit: %s\n", e.msg), 5);
    double rad = fs_sdd_cluster_radius(&cl);
    int m = cl.m;
    if (o.L < 2 * rad + 1) {
        fs_sdd_cluster_free(&cl);
        return dep_bad("--L %.17g: a cluster of radius %.6g (--shape %s) needs L >= %.6g so "
                       "that it never touches its own periodic image", o.L, rad, o.shape,
                       2 * rad + 1);
    }
    if ((double)o.count * m > 2147483647.0) {
        fs_sdd_cluster_free(&cl);
        return dep_bad("--count %" PRId64 ": K times %d spheres exceeds 2^31 - 1", o.count, m);
    }
    int exists = 0;
    if (dep_dir_unusable(o.out, &exists)) {
        fs_sdd_cluster_free(&cl);
        return dep_bad("--out %s: exists and is not an empty directory", o.out);
    }

    if (!exists && mkdir(o.out, 0777) != 0) {
        int err = errno;
        fs_sdd_cluster_free(&cl);
        if (err == ENOENT || err == ENOTDIR)
            return dep_bad("--out %s: cannot create the directory: %s", o.out, strerror(err));
        fprintf(stderr, "fragsed deposit: cannot create directory %s: %s\n", o.out,
                strerror(err));
        return 3;
    }

    size_t N = (size_t)o.count * (size_t)m;
    fs_sdd *s = NULL;
    double *pos = malloc(sizeof(double) * 3 * N);
    double *rot = malloc(sizeof(double) * 3 * (size_t)m);
    int *cnt = malloc(sizeof(int) * N);
    if (!pos || !rot || !cnt || fs_sdd_create(3, o.L, N, &s, &e)) {
        fprintf(stderr, "fragsed deposit: out of memory for %zu spheres\n", N);
        free(pos);
        free(rot);
        free(cnt);
        fs_sdd_destroy(s);
        fs_sdd_cluster_free(&cl);
        return 5;
    }
    fs_sdd_params par;
    fs_sdd_params_default(&par);
    par.dphi = o.dphi;
    fs_sdd_stats stats;
    fs_sdd_stats_init(&stats);

    int code = 0;
    double t0 = dep_clock(CLOCK_MONOTONIC), c0 = dep_clock(CLOCK_PROCESS_CPUTIME_ID);
    for (int64_t i = 0; i < o.count; i++) {
        fs_rng pr = fs_rng_key(o.seed, 0, FS_RNG_PLACE, (uint64_t)i);
        double R[9];
        fs_sdd_haar_rotation(&pr, R);
        fs_sdd_rotate(R, cl.xyz, m, rot);
        double x = o.L * fs_rng_uniform(&pr), y = o.L * fs_rng_uniform(&pr);
        fs_rng sr = fs_rng_key(o.seed, 0, FS_RNG_SETTLE, (uint64_t)i);
        st = fs_sdd_drop(s, &par, rot, m, x, y, &sr, pos + 3 * (size_t)i * (size_t)m, &stats,
                         &e);
        if (st) {
            fprintf(stderr, "fragsed deposit: cluster %" PRId64 ": %s\n", i, e.msg);
            code = st == FS_ENOMEM ? 5 : 4;
            break;
        }
    }
    double secs = dep_clock(CLOCK_MONOTONIC) - t0;
    double csecs = dep_clock(CLOCK_PROCESS_CPUTIME_ID) - c0;
    if (code == 0 && fs_sdd_contacts(s, par.eps_c, cnt, &e)) {
        fprintf(stderr, "fragsed deposit: %s\n", e.msg);
        code = 5;
    }
    if (code == 0) {
        double zs = 0, cs = 0;
        for (size_t i = 0; i < N; i++) {
            zs += pos[3 * i + 2];
            cs += cnt[i];
        }
        double h = 2 * zs / (double)N;
        double h0 = (double)N * (DEP_PI / 6) / (o.L * o.L);
        double dmin = 0;
        fs_sdd_min_distance(s, &dmin, &e);
        char sum[4096];
        int len = snprintf(
            sum, sizeof sum,
            "shape = %s\nspheres_per_cluster = %d\ncount = %" PRId64 "\nN = %zu\nL = %.17g\n"
            "seed = %" PRIu64 "\ndphi = %.17g\nthreads = %" PRId64 "\n"
            "h = %.10g\nh0 = %.10g\nphi = %.10g\ncoordination = %.6g\n"
            "events = %" PRId64 "\nevents_per_cluster = %.6g\n"
            "segments_fall = %" PRId64 "\nsegments_roll1 = %" PRId64 "\nsegments_roll2 = %" PRId64
            "\nfrustrated_steps = %" PRId64 "\ntilts = %" PRId64 "\nstalls = %" PRId64
            "\nredrops = %" PRId64 "\nfreezes = %" PRId64 "\ncrawl_freezes = %" PRId64
            "\nclusters_on_ground = %" PRId64
            "\nmax_com_rise = %.3g\nmin_distance = %.17g\n"
            "seconds = %.6g\nspheres_per_second = %.6g\ncpu_seconds = %.6g\n"
            "spheres_per_cpu_second = %.6g\n",
            o.shape, m, o.count, N, o.L, o.seed, o.dphi, o.threads, h, h0, h0 / h,
            cs / (double)N, stats.events, (double)stats.events / (double)o.count, stats.falls,
            stats.rolls1, stats.rolls2, stats.frustrated_steps, stats.tilts, stats.stalls,
            stats.redrops, stats.freezes, stats.crawls, stats.ground, stats.max_rise, dmin, secs,
            secs > 0 ? (double)N / secs : 0.0, csecs, csecs > 0 ? (double)N / csecs : 0.0);
        (void)len;
        {
            char path[FS_PATH_MAX + 32];
            snprintf(path, sizeof path, "%s/packing.xyz", o.out);
            if (!dep_write_xyz(path, pos, N, o.L)) {
                fprintf(stderr, "fragsed deposit: cannot write %s: %s\n", path,
                        strerror(errno));
                code = 3;
            } else {
                snprintf(path, sizeof path, "%s/summary.txt", o.out);
                FILE *f = fopen(path, "w");
                if (!f || fputs(sum, f) < 0 || fclose(f) != 0) {
                    fprintf(stderr, "fragsed deposit: cannot write %s: %s\n", path,
                            strerror(errno));
                    code = 3;
                } else {
                    fputs(sum, stdout);
                }
            }
        }
    }
    free(pos);
    free(rot);
    free(cnt);
    fs_sdd_destroy(s);
    fs_sdd_cluster_free(&cl);
    return code;
}
