/* run.c: the life of a run: create (validate everything, then make the run
 * directory), step (one fragmentation-sedimentation cycle), checkpoint,
 * resume, finish.  The cycle itself is the model's (model table); this file
 * owns the run directory contract: params, cycles.csv, fragments.csv,
 * packing.xyz, checkpoint.
 */
#include "fs_version.h"
#include "fault.h"
#include "lock.h"
#include "run_internal.h"

#include <dirent.h>
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

static fs_status write_packing(fs_run *r, const char *name, fs_error *e);

/* The columns: the six of every run, then the dust-free variant's counts,
 * then (off-lattice) the re-drops and freezes of the deposition that made the
 * packing (docs/model.md §7.6), then the wall time. */
static const char *cycles_header(const fs_run *r)
{
    static const char *const h[2][2] = {
        {"t,h,phi,fragments,mean_mass,coordination,seconds\n",
         "t,h,phi,fragments,mean_mass,coordination,redrops,freezes,seconds\n"},
        {"t,h,phi,fragments,mean_mass,coordination,dust_removed,chunks_duplicated,seconds\n",
         "t,h,phi,fragments,mean_mass,coordination,dust_removed,chunks_duplicated,redrops,freezes,"
         "seconds\n"}};
    return h[r->p.dust_free != 0][!r->model->info.lattice];
}

static int format_row(const fs_run *r, char *buf, size_t n, const fs_row *w)
{
    int k = snprintf(buf, n, "%" PRId64 ",%.12g,%.12g,%" PRId64 ",%.12g,%.12g", w->t, w->h, w->phi,
                     w->fragments, w->mean_mass, w->coordination);
    if (r->p.dust_free && k >= 0 && (size_t)k < n)
        k += snprintf(buf + k, n - (size_t)k, ",%" PRId64 ",%" PRId64, w->dust_removed,
                      w->chunks_duplicated);
    if (!r->model->info.lattice && k >= 0 && (size_t)k < n)
        k += snprintf(buf + k, n - (size_t)k, ",%" PRId64 ",%" PRId64, w->redrops, w->freezes);
    if (k >= 0 && (size_t)k < n)
        k += snprintf(buf + k, n - (size_t)k, ",%.4f\n", w->seconds);
    return k;
}

/* Add the fragment masses of a cut to a histogram (counts by mass). */
static fs_status hist_add(uint64_t **hist, size_t *nhist, const fs_cut *cut, fs_error *e)
{
    uint32_t mmax = 0;
    for (uint32_t f = 0; f < cut->nfrag; f++) {
        uint32_t m = cut->start[f + 1] - cut->start[f];
        if (m > mmax)
            mmax = m;
    }
    if (mmax + 1 > *nhist) {
        uint64_t *nh = realloc(*hist, ((size_t)mmax + 1) * sizeof *nh);
        if (!nh)
            return fs_fail(e, FS_ENOMEM, "out of memory");
        memset(nh + *nhist, 0, ((size_t)mmax + 1 - *nhist) * sizeof *nh);
        *hist = nh;
        *nhist = (size_t)mmax + 1;
    }
    for (uint32_t f = 0; f < cut->nfrag; f++)
        (*hist)[cut->start[f + 1] - cut->start[f]]++;
    return FS_OK;
}

/* The dust-free variant on the fragments just cut (from the warm-up on). */
static fs_status apply_dust(fs_run *r, fs_row *w, fs_error *e)
{
    const int64_t from = fs_params_dust_warmup(&r->p);
    if (r->t < from)
        return FS_OK;
    if (!r->mstar)
        r->mstar = fs_dust_threshold(r->whist, r->nwhist);
    fs_rng rng = fs_rng_key(r->p.seed, (uint64_t)r->t, FS_RNG_DUST, 0);
    fs_status st = r->model->ops->dustfree(r->state, r->mstar, &rng, &r->dust, e);
    if (!st && w) {
        w->dust_removed = (int64_t)r->dust.removed;
        w->chunks_duplicated = (int64_t)r->dust.duplicated;
    }
    return st;
}

static double h0_of(const fs_run *r)
{
    return fs_model_h0(&r->model->info, (double)r->p.N, (double)r->p.L);
}

/* Record the cut of the current packing as row t (then, for the dust-free
 * variant, transform the fragments; the row describes the cut itself). */
static fs_status add_row(fs_run *r, const fs_cut *cut, double seconds, fs_error *e)
{
    if (r->nrows == r->caprows) {
        size_t cap = r->caprows ? 2 * r->caprows : 256;
        fs_row *nr = realloc(r->rows, cap * sizeof *nr);
        if (!nr)
            return fs_fail(e, FS_ENOMEM, "out of memory");
        r->rows = nr;
        r->caprows = cap;
    }
    fs_row *w = &r->rows[r->nrows++];
    memset(w, 0, sizeof *w);
    w->t = r->t;
    w->h = cut->h;
    w->phi = h0_of(r) / cut->h;
    w->fragments = cut->nfrag;
    w->mean_mass = (double)r->p.N / (double)cut->nfrag;
    w->coordination = cut->coordination;
    w->seconds = seconds;
    /* the cut carries the run's totals; a row holds what this deposition added */
    w->redrops = cut->redrops - r->redrops;
    w->freezes = cut->freezes - r->freezes;
    r->redrops = cut->redrops;
    r->freezes = cut->freezes;
    fs_status st;
    if (r->t >= fs_params_steady_from(&r->p) && (st = hist_add(&r->hist, &r->nhist, cut, e)))
        return st;
    const int64_t warm = fs_params_dust_warmup(&r->p);
    if (r->p.dust_free && !r->mstar && r->t < warm && r->t >= warm / 2 &&
        (st = hist_add(&r->whist, &r->nwhist, cut, e)))
        return st;
    if ((st = apply_dust(r, w, e)))
        return st;
    if (r->cycles) {
        char line[256];
        int n = format_row(r, line, sizeof line, w);
        if (fwrite(line, 1, (size_t)n, r->cycles) != (size_t)n || fflush(r->cycles))
            return fs_fail(e, FS_EIO, "cannot write %s/cycles.csv: %s", r->dir, strerror(errno));
    }
    return FS_OK;
}

/* 1 when f goes on with the bytes of s. */
static int file_has(FILE *f, const char *s)
{
    for (size_t n = strlen(s); n > 0;) {
        char buf[256];
        size_t k = n < sizeof buf ? n : sizeof buf;
        if (fread(buf, 1, k, f) != k || memcmp(buf, s, k))
            return 0;
        s += k;
        n -= k;
    }
    return 1;
}

/* The text of cycles.csv from the rows held in memory. */
static void put_cycles(const fs_run *r, FILE *f)
{
    fputs(cycles_header(r), f);
    for (size_t i = 0; i < r->nrows; i++) {
        char line[256];
        format_row(r, line, sizeof line, &r->rows[i]);
        fputs(line, f);
    }
}

/* The text of fragments.csv from the histogram in memory. */
static void put_fragments(const fs_run *r, FILE *f)
{
    fputs("m,count\n", f);
    for (size_t m = 1; m < r->nhist; m++)
        if (r->hist[m])
            fprintf(f, "%zu,%" PRIu64 "\n", m, r->hist[m]);
}

/* 1 when DIR/name holds exactly the text put writes: a finished run's file,
 * which a resume then leaves as it is. */
static int file_intact(const fs_run *r, const char *name, void (*put)(const fs_run *, FILE *))
{
    char *text = NULL;
    size_t n = 0;
    FILE *m = open_memstream(&text, &n);
    if (!m)
        return 0;
    put(r, m);
    int same = fclose(m) == 0;
    char path[FS_PATH_MAX + 32];
    fs_path_join(path, sizeof path, r->dir, name);
    FILE *f = same ? fopen(path, "rb") : NULL;
    same = f && file_has(f, text) && fgetc(f) == EOF;
    if (f)
        fclose(f);
    free(text);
    return same;
}

/* cycles.csv from the rows held in memory (atomic), then open it for appending. */
static fs_status rewrite_cycles(fs_run *r, fs_error *e)
{
    char path[FS_PATH_MAX + 32];
    fs_path_join(path, sizeof path, r->dir, "cycles.csv");
    fs_atomic a;
    fs_status st = fs_atomic_open(&a, path, e);
    if (st)
        return st;
    put_cycles(r, a.f);
    if ((st = fs_atomic_commit(&a, e)))
        return st;
    r->cycles = fopen(path, "ab");
    if (!r->cycles)
        return fs_fail(e, FS_EIO, "cannot append to %s: %s", path, strerror(errno));
    return FS_OK;
}

/* 0: usable (absent or empty); otherwise fills e. */
static fs_status check_out_dir(const char *dir, fs_error *e)
{
    /* the longest name a run writes: a snapshot of the last possible cycle */
    if (strlen(dir) + sizeof "/packing-100000000.xyz.tmp" > FS_PATH_MAX)
        return fs_fail(e, FS_EINVAL, "out must be a path of at most %zu characters",
                       (size_t)FS_PATH_MAX - sizeof "/packing-100000000.xyz.tmp");
    int exists, empty;
    fs_status st = fs_out_dir_exists(dir, &exists, e);
    if (st || !exists)
        return st;
    char ck[FS_PATH_MAX + 32];
    fs_path_join(ck, sizeof ck, dir, FS_CHECKPOINT_NAME);
    if (access(ck, F_OK) == 0)
        return fs_fail(e, FS_EINVAL,
                       "out: %s already holds a run; continue it with 'fragsed run --resume "
                       "%s' or choose another --out",
                       dir, dir);
    if ((st = fs_dir_empty(dir, &empty, e)))
        return st;
    if (!empty)
        return fs_fail(e, FS_EINVAL,
                       "out: %s exists and is not empty (and is not a resumable run); "
                       "choose a new directory",
                       dir);
    return FS_OK;
}

static fs_status write_params(fs_run *r, fs_error *e)
{
    char text[16384];
    size_t n = fs_params_format_all(&r->p, text, sizeof text);
    char host[256] = "unknown";
    gethostname(host, sizeof host - 1);
    time_t now = time(NULL);
    struct tm tmv;
    char when[64];
    strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", gmtime_r(&now, &tmv));
    /* The model's description as this run uses it (its contact rule holds eps-c). */
    const fs_model_info *m = &r->model->info;
    char contact[512];
    fs_model_contact_rule(m, &r->p, contact, sizeof contact);
    n += (size_t)snprintf(text + n, sizeof text - n,
                          "# version = %s\n# commit = %s\n# host = %s\n# start = %s\n"
                          "# model-rotation = %s\n# model-settle = %s\n# model-contact = %s\n",
                          FS_VERSION, FS_GIT_COMMIT, host, when, m->rotation, m->settle, contact);
    char path[FS_PATH_MAX + 32];
    fs_path_join(path, sizeof path, r->dir, "params");
    return fs_write_atomic(path, text, n, e);
}

static fs_status cut_current(fs_run *r, fs_cut *cut, fs_error *e)
{
    fs_status st = r->model->ops->fragment(r->state, r->t, cut, e);
    if (!st) {
        r->remedies = cut->remedies;
        r->par_rounds = cut->par_rounds;
        r->par_computed = cut->par_computed;
        r->par_recomputed = cut->par_recomputed;
        r->par_cpu = cut->par_cpu;
        r->par_critical = cut->par_critical;
    }
    return st;
}

/* The dust threshold when it is given, or taken from a normal run's
 * fragments.csv (dust-from); otherwise it is found after the warm-up. */
static fs_status dust_threshold_given(fs_run *r, fs_error *e)
{
    if (r->p.dust_threshold > 0) {
        r->mstar = (uint32_t)r->p.dust_threshold;
        return FS_OK;
    }
    if (!strcmp(r->p.dust_from, "none"))
        return FS_OK;
    char path[FS_PATH_MAX + 32], *text;
    size_t n;
    fs_error sub;
    fs_path_join(path, sizeof path, r->p.dust_from, "fragments.csv");
    if (fs_read_file(path, &text, &n, (size_t)1 << 30, &sub))
        return fs_fail(e, FS_EINVAL, "dust-from: %s", sub.msg);
    uint64_t *h = NULL;
    size_t nh = 0;
    fs_status st = FS_OK;
    char *line = strchr(text, '\n');
    if (strncmp(text, "m,count", 7) || !line)
        st = fs_fail(e, FS_EINVAL, "dust-from: %s does not start with 'm,count'", path);
    for (line = line ? line + 1 : NULL; !st && line && *line;) {
        unsigned long long m, c;
        const char *nl = strchr(line, '\n');
        if (memchr(line, '-', nl ? (size_t)(nl - line) : strlen(line)) ||
            sscanf(line, "%llu,%llu", &m, &c) != 2 || m < 1 || m > 100000000) {
            st = fs_fail(e, FS_EINVAL, "dust-from: %s: malformed line '%.40s'", path, line);
            break;
        }
        if (m + 1 > nh) {
            uint64_t *g = realloc(h, (m + 1) * sizeof *g);
            if (!g) {
                st = fs_fail(e, FS_ENOMEM, "out of memory");
                break;
            }
            memset(g + nh, 0, (m + 1 - nh) * sizeof *g);
            h = g;
            nh = m + 1;
        }
        h[m] += c;
        line = strchr(line, '\n');
        line = line ? line + 1 : NULL;
    }
    if (!st && nh == 0)
        st = fs_fail(e, FS_EINVAL, "dust-from: %s holds no fragments", path);
    if (!st)
        r->mstar = fs_dust_threshold(h, nh);
    free(h);
    free(text);
    return st;
}

/* Remove what a failed fs_run_create wrote into dir (which it found empty),
 * and dir itself and the parents it made (up to top; "" for none). */
static void remove_partial(const char *dir, const char *top)
{
    static const char *const names[] = {"params",
                                        "cycles.csv",
                                        "packing-0.xyz",
                                        "packing-0.vtp",
                                        "params.tmp",
                                        "cycles.csv.tmp",
                                        "packing-0.xyz.tmp",
                                        "packing-0.vtp.tmp",
                                        "checkpoint",
                                        "checkpoint.tmp",
                                        "lock"};
    char path[FS_PATH_MAX + 32];
    for (size_t i = 0; i < sizeof names / sizeof *names; i++) {
        fs_path_join(path, sizeof path, dir, names[i]);
        unlink(path);
    }
    fs_rmdirs(dir, top);
}

fs_status fs_run_create(const fs_params *pin, fs_run **out, fs_error *e)
{
    *out = NULL;
    fs_status st = fs_params_validate(pin, e);
    if (st)
        return st;
    if ((st = check_out_dir(pin->out, e)))
        return st;
    fs_run *r = calloc(1, sizeof *r);
    if (!r)
        return fs_fail(e, FS_ENOMEM, "out of memory");
    r->lock_fd = -1;
    char made[FS_PATH_MAX] = ""; /* the highest directory this call created */
    double t0 = fs_now();
    r->p = *pin;
    r->model = fs_model_find(pin->model);
    snprintf(r->dir, sizeof r->dir, "%s", pin->out);
    /* Build the initial packing before touching the disk: a bad init file
     * must leave nothing behind. */
    if ((st = r->model->ops->create(&r->p, r->model->info.dim, &r->state, e)))
        goto fail;
    r->p.N = r->model->ops->count(r->state);
    if (r->p.dust_free && (st = dust_threshold_given(r, e)))
        goto fail;
    if ((st = fs_mkdirs(r->dir, made, sizeof made, e)))
        goto fail;
    if ((st = fs_lock_dir(r->dir, &r->lock_fd, e)))
        goto fail;
    if ((st = write_params(r, e)) || (st = rewrite_cycles(r, e)) ||
        ((r->p.save_initial || fs_params_snapshot_due(&r->p, 0)) &&
         (st = write_packing(r, "packing-0.xyz", e))))
        goto fail;
    fs_cut cut;
    if ((st = cut_current(r, &cut, e)))
        goto fail;
    double dt = fs_now() - t0;
    r->seconds += dt;
    if ((st = add_row(r, &cut, dt, e)) || (st = fs_checkpoint_write(r, e)))
        goto fail;
    *out = r;
    return FS_OK;
fail:
    /* Nothing half-written: before the first checkpoint the directory is not
     * a run, and a rerun must find it as it was (empty, or not there). */
    if (r->lock_fd >= 0)
        remove_partial(r->dir, made);
    else
        fs_rmdirs(r->dir, made);
    fs_run_destroy(r);
    return st;
}

void fs_resume_opts_default(fs_resume_opts *o)
{
    o->threads = 0;
    o->check = -1;
}

fs_status fs_run_resume(const char *dir, int64_t threads, fs_run **out, fs_error *e)
{
    fs_resume_opts o;
    fs_resume_opts_default(&o);
    o.threads = threads > 0 ? threads : 0;
    return fs_run_resume_with(dir, &o, out, e);
}

/* The lock of a directory to resume; one that is not a directory is reported
 * as the checkpoint reader would report it. */
static fs_status lock_for_resume(const char *dir, int *fd, fs_error *e)
{
    struct stat sb;
    if (stat(dir, &sb) != 0)
        return fs_fail(e, FS_EINVAL, "resume: %s is not a resumable run (%s)", dir,
                       strerror(errno));
    if (!S_ISDIR(sb.st_mode))
        return fs_fail(e, FS_EINVAL, "resume: %s is not a resumable run (not a directory)", dir);
    /* A finished run is only read: its lock keeps the record of the process
     * that wrote it, so the directory stays byte for byte as it was. */
    int64_t t;
    int done = 0;
    if (fs_checkpoint_peek(dir, &t, &done) == 0 && done)
        return fs_lock_dir_quiet(dir, fd, e);
    return fs_lock_dir(dir, fd, e);
}

fs_status fs_run_resume_with(const char *dir, const fs_resume_opts *o, fs_run **out, fs_error *e)
{
    *out = NULL;
    fs_resume_opts none;
    fs_resume_opts_default(&none);
    if (!o)
        o = &none;
    if (o->threads < 0 || o->threads > 1024)
        return fs_fail(e, FS_EINVAL, "resume: threads must be in [0, 1024], got %" PRId64,
                       o->threads);
    if (o->check < -1 || o->check > 1)
        return fs_fail(e, FS_EINVAL, "resume: check must be -1, 0 or 1, got %" PRId64, o->check);
    fs_run *r = calloc(1, sizeof *r);
    if (!r)
        return fs_fail(e, FS_ENOMEM, "out of memory");
    r->lock_fd = -1;
    uint8_t *blob = NULL;
    fs_cursor c;
    fs_status st = lock_for_resume(dir, &r->lock_fd, e);
    if (!st)
        st = fs_checkpoint_read(dir, r, &c, &blob, e);
    if (st)
        goto fail;
    snprintf(r->p.out, sizeof r->p.out, "%s", dir);
    snprintf(r->dir, sizeof r->dir, "%s", dir);
    /* The overrides change how the run goes on, never its results. */
    if (o->threads > 0)
        r->p.threads = o->threads;
    if (o->check >= 0)
        r->p.check = o->check;
    r->model = fs_model_find(r->p.model);
    if (!r->model || fs_params_validate(&r->p, e)) {
        st = fs_fail(e, FS_EINVAL, "resume: %s: the checkpoint's parameters are invalid", dir);
        goto fail;
    }
    fs_error sub;
    if ((st = r->model->ops->load(&r->p, r->model->info.dim, &c, &r->state, &sub))) {
        fs_fail(e, st, "resume: %s/%s: %s", dir, FS_CHECKPOINT_NAME, sub.msg);
        goto fail;
    }
    for (size_t i = 0; i < r->nrows; i++) {
        r->redrops += r->rows[i].redrops;
        r->freezes += r->rows[i].freezes;
    }
    /* The packing block's length is declared; what the model did not read
     * was not written by fragsed. */
    if (c.left) {
        st = fs_fail(e, FS_EINVAL, "resume: %s/%s: %zu trailing bytes after the packing", dir,
                     FS_CHECKPOINT_NAME, c.left);
        goto fail;
    }
    free(blob);
    blob = NULL;
    /* The fragments of the current packing are needed for the next cycle;
     * they are a function of the packing and the cycle, so cut again. */
    fs_cut cut;
    if ((st = cut_current(r, &cut, e)) || (st = apply_dust(r, NULL, e)) ||
        (!(r->done && file_intact(r, "cycles.csv", put_cycles)) && (st = rewrite_cycles(r, e))))
        goto fail;
    *out = r;
    return FS_OK;
fail:
    free(blob);
    fs_run_destroy(r);
    return st;
}

/* packing-T.xyz when packing T is due (save-every, save-at); before the
 * checkpoint of cycle T, so that a resume from that checkpoint never lacks it. */
static fs_status write_snapshot(fs_run *r, fs_error *e)
{
    if (!fs_params_snapshot_due(&r->p, r->t))
        return FS_OK;
    char name[64];
    snprintf(name, sizeof name, "packing-%" PRId64 ".xyz", r->t);
    return write_packing(r, name, e);
}

fs_status fs_run_step(fs_run *r, fs_error *e)
{
    if (fs_run_done(r))
        return FS_OK;
    double t0 = fs_now();
    fs_status st = r->model->ops->sediment(r->state, r->t, e);
    if (st)
        return st;
    if (r->p.check && (st = r->model->ops->check(r->state, e)))
        return fs_fail(e, FS_ECHECK, "check failed after cycle %" PRId64 ": %s", r->t + 1, e->msg);
    r->t++;
    fs_cut cut;
    if ((st = cut_current(r, &cut, e)))
        return st;
    double dt = fs_now() - t0;
    r->seconds += dt;
    if ((st = add_row(r, &cut, dt, e)) || (st = write_snapshot(r, e)))
        return st;
    if (r->t % r->p.checkpoint_every == 0 && r->t < r->p.cycles && (st = fs_run_checkpoint(r, e)))
        return st;
    fs_fault_point("run.after-cycle", r->t);
    return FS_OK;
}

fs_status fs_run_checkpoint(fs_run *r, fs_error *e)
{
    /* cycles.csv must be on disk before the checkpoint that vouches for it. */
    if (r->cycles && (fflush(r->cycles) || fsync(fileno(r->cycles))))
        return fs_fail(e, FS_EIO, "cannot write %s/cycles.csv: %s", r->dir, strerror(errno));
    return fs_checkpoint_write(r, e);
}

int fs_run_done(const fs_run *r) { return r->t >= r->p.cycles; }

fs_status fs_run_packing_to(const fs_run *r, const char *path, int vtk, fs_error *e)
{
    char vpath[FS_PATH_MAX + 32];
    fs_atomic a, v;
    fs_status st;
    if ((st = fs_atomic_open(&a, path, e)))
        return st;
    size_t k = strlen(path);
    if (vtk) {
        /* NAME.xyz -> NAME.vtp (the callers' names end in .xyz) */
        memcpy(vpath, path, k - 3);
        memcpy(vpath + k - 3, "vtp", 4);
        if ((st = fs_atomic_open(&v, vpath, e))) {
            fs_atomic_abort(&a);
            return st;
        }
    }
    char comment[256];
    snprintf(comment, sizeof comment, "model=%s cycle=%" PRId64 " seed=%" PRIu64 " ell=%" PRId64,
             r->p.model, r->t, r->p.seed, r->p.ell);
    if (r->model->ops->write_packing(r->state, r->t, a.f, vtk ? v.f : NULL, comment)) {
        /* before the abort's fclose and unlink */
        int err = errno == ENOMEM ? ENOMEM : fs_stream_error(a.f);
        if (!err && vtk)
            err = fs_stream_error(v.f);
        fs_atomic_abort(&a);
        if (vtk)
            fs_atomic_abort(&v);
        return fs_fail(e, FS_EIO, "cannot write %s: %s", path, strerror(err ? err : EIO));
    }
    if (vtk && (st = fs_atomic_commit(&v, e))) {
        fs_atomic_abort(&a);
        return st;
    }
    return fs_atomic_commit(&a, e);
}

/* The current packing as extended XYZ, atomically, into dir/NAME.xyz, and
 * with --vtk 1 as VTK PolyData into dir/NAME.vtp. */
static fs_status write_packing(fs_run *r, const char *name, fs_error *e)
{
    char path[FS_PATH_MAX + 32];
    fs_path_join(path, sizeof path, r->dir, name);
    return fs_run_packing_to(r, path, (int)r->p.vtk, e);
}

/* A resumed run that was finished: its outputs are there as it wrote them
 * (the final packing.xyz, fragments.csv, checkpoint). */
static int finished_before(const fs_run *r)
{
    char path[FS_PATH_MAX + 32];
    struct stat sb;
    fs_path_join(path, sizeof path, r->dir, "packing.xyz");
    return r->done && stat(path, &sb) == 0 && S_ISREG(sb.st_mode) &&
           file_intact(r, "fragments.csv", put_fragments);
}

fs_status fs_run_finish(fs_run *r, fs_error *e)
{
    char path[FS_PATH_MAX + 32];
    fs_atomic a;
    fs_status st;
    if (finished_before(r))
        return FS_OK; /* nothing to do: nothing is written */
    fs_path_join(path, sizeof path, r->dir, "fragments.csv");
    if ((st = fs_atomic_open(&a, path, e)))
        return st;
    put_fragments(r, a.f);
    if ((st = fs_atomic_commit(&a, e)))
        return st;
    if ((st = write_packing(r, "packing.xyz", e)))
        return st;
    fs_fault_point("run.before-final", 1);
    r->done = 1;
    return fs_run_checkpoint(r, e);
}

void fs_run_destroy(fs_run *r)
{
    if (!r)
        return;
    if (r->state)
        r->model->ops->destroy(r->state);
    if (r->cycles)
        fclose(r->cycles);
    free(r->rows);
    free(r->hist);
    free(r->whist);
    fs_dust_out_free(&r->dust);
    fs_lock_release(r->lock_fd);
    free(r);
}

const fs_params *fs_run_params(const fs_run *r) { return &r->p; }

int fs_run_is_lattice(const fs_run *r) { return r->model->info.lattice; }

int64_t fs_run_cycle(const fs_run *r) { return r->t; }

const fs_row *fs_run_rows(const fs_run *r, int64_t *nrows)
{
    *nrows = (int64_t)r->nrows;
    return r->rows;
}

void fs_run_summary(const fs_run *r, fs_summary *s)
{
    memset(s, 0, sizeof *s);
    int64_t from = fs_params_steady_from(&r->p);
    double sh = 0, shh = 0, sp = 0, spp = 0, sf = 0, sc = 0;
    for (size_t i = 0; i < r->nrows; i++) {
        const fs_row *w = &r->rows[i];
        if (w->t < from)
            continue;
        s->rows++;
        sh += w->h;
        shh += w->h * w->h;
        sp += w->phi;
        spp += w->phi * w->phi;
        sf += (double)w->fragments;
        sc += w->coordination;
    }
    if (s->rows) {
        double n = (double)s->rows;
        s->h_mean = sh / n;
        s->phi_mean = sp / n;
        s->h_sd = s->rows > 1 ? sqrt(fmax(0, (shh - sh * sh / n) / (n - 1))) : 0;
        s->phi_sd = s->rows > 1 ? sqrt(fmax(0, (spp - sp * sp / n) / (n - 1))) : 0;
        s->fragments_mean = sf / n;
        s->coordination_mean = sc / n;
    }
    for (size_t i = 0; i < r->nrows; i++)
        s->seconds += r->rows[i].seconds;
    s->remedies = r->remedies;
    s->redrops = r->redrops;
    s->freezes = r->freezes;
    s->mstar = r->mstar;
    s->parallel_rounds = r->par_rounds;
    s->parallel_computed = r->par_computed;
    s->parallel_recomputed = r->par_recomputed;
    s->deposit_cpu = r->par_cpu;
    s->deposit_critical = r->par_critical;
    for (size_t i = 0; i < r->nrows; i++) {
        s->dust_removed += r->rows[i].dust_removed;
        s->chunks_duplicated += r->rows[i].chunks_duplicated;
    }
}
