/* checkpoint.c: the restart file.  Layout (native little-endian):
 *   "FRAGSED\0"  u32 format version  u32 0
 *   u64 length + parameter text (fs_params_format_all)
 *   i64 t (cycles done)  i32 done  i32 0
 *   u64 rows + rows (11 x 8 bytes each: t, h, phi, fragments, mean_mass, coordination,
 *       dust_removed, chunks_duplicated, seconds, redrops, freezes; format 3)
 *   u64 bins + u64 histogram counts by mass
 *   u32 dust threshold in use (0: none yet)  u32 0  u64 bins + u64 warm-up histogram
 *   u64 length + the model's packing (its save function)
 *   u32 CRC-32 (zlib) of everything before it
 * Written atomically (temporary file, fsync, rename), so a kill leaves either
 * the old or the new checkpoint, never a torn one.
 */
#include "internal.h"
#include "fault.h"
#include "run_internal.h"

#include <errno.h>
#include <float.h>
#include <inttypes.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

static const char magic[8] = {'F', 'R', 'A', 'G', 'S', 'E', 'D', 0};
#define PARAMS_TEXT_MAX 65536 /* the longest parameter text a checkpoint holds */

static fs_status put_u64(fs_buf *b, uint64_t v) { return fs_buf_put(b, &v, sizeof v); }

fs_status fs_checkpoint_write(fs_run *r, fs_error *e)
{
    fs_buf b = {0};
    uint32_t ver[2] = {FS_CHECKPOINT_VERSION, 0};
    char text[16384];
    size_t tl = fs_params_format_all(&r->p, text, sizeof text);
    int32_t flags[2] = {r->done, 0};
    fs_status st = fs_buf_put(&b, magic, sizeof magic);
    st |= fs_buf_put(&b, ver, sizeof ver);
    st |= put_u64(&b, tl);
    st |= fs_buf_put(&b, text, tl);
    st |= fs_buf_put(&b, &r->t, sizeof r->t);
    st |= fs_buf_put(&b, flags, sizeof flags);
    st |= put_u64(&b, r->nrows);
    for (size_t i = 0; i < r->nrows && !st; i++) {
        const fs_row *w = &r->rows[i];
        double v[FS_CHECKPOINT_ROW] = {(double)w->t,
                                       w->h,
                                       w->phi,
                                       (double)w->fragments,
                                       w->mean_mass,
                                       w->coordination,
                                       (double)w->dust_removed,
                                       (double)w->chunks_duplicated,
                                       w->seconds,
                                       (double)w->redrops,
                                       (double)w->freezes};
        st |= fs_buf_put(&b, v, sizeof v);
    }
    st |= put_u64(&b, r->nhist);
    st |= fs_buf_put(&b, r->hist, r->nhist * sizeof *r->hist);
    uint32_t ms[2] = {r->mstar, 0};
    st |= fs_buf_put(&b, ms, sizeof ms);
    st |= put_u64(&b, r->nwhist);
    st |= fs_buf_put(&b, r->whist, r->nwhist * sizeof *r->whist);
    size_t at = b.len;
    st |= put_u64(&b, 0);
    if (!st)
        st = r->model->ops->save(r->state, &b);
    if (!st) {
        uint64_t ml = b.len - at - sizeof(uint64_t);
        memcpy(b.data + at, &ml, sizeof ml);
        uint32_t crc = (uint32_t)crc32(0L, b.data, (uInt)0);
        for (size_t off = 0; off < b.len;) {
            size_t chunk = b.len - off > (1u << 30) ? (1u << 30) : b.len - off;
            crc = (uint32_t)crc32(crc, b.data + off, (uInt)chunk);
            off += chunk;
        }
        st = fs_buf_put(&b, &crc, sizeof crc);
    }
    if (st) {
        fs_buf_free(&b);
        return fs_fail(e, FS_ENOMEM, "out of memory writing the checkpoint");
    }
    char path[FS_PATH_MAX + 32];
    fs_path_join(path, sizeof path, r->dir, FS_CHECKPOINT_NAME);
    fs_fault_torn_write("checkpoint.write", r->t, path, b.data, b.len);
    if (fs_fault_fails("checkpoint.write", r->t)) {
        fs_buf_free(&b);
        return fs_fail(e, FS_EIO, "cannot write %s: %s", path, strerror(ENOSPC));
    }
    st = fs_write_atomic(path, b.data, b.len, e);
    fs_buf_free(&b);
    return st;
}

/* ---------------------------------------------------------------- reading
 * A CRC-valid checkpoint is held to the rules of an initial packing
 * (issue 12): a size is bounded by the bytes left before anything is
 * allocated, a value is checked before it is converted, and the blocks must
 * agree with the parameters and with each other.  The CRC only says that the
 * file is as written, not that whoever wrote it was fragsed. */

/* The whole file, its CRC-32 checked; *c is left after the magic. */
static fs_status read_verified(const char *dir, const char *path, uint8_t **blob, fs_cursor *c,
                               fs_error *e)
{
    char *data;
    size_t n;
    fs_error sub;
    if (fs_read_file(path, &data, &n, (size_t)1 << 40, &sub))
        return fs_fail(e, FS_EINVAL, "resume: %s is not a resumable run (%s)", dir, sub.msg);
    *blob = (uint8_t *)data;
    const uint8_t *d = (const uint8_t *)data;
    if (n < sizeof magic + 12 || memcmp(d, magic, sizeof magic) != 0)
        return fs_fail(e, FS_EINVAL, "resume: %s is not a fragsed checkpoint", path);
    uint32_t crc_stored, crc = (uint32_t)crc32(0L, d, 0);
    memcpy(&crc_stored, d + n - 4, 4);
    for (size_t off = 0; off < n - 4;) {
        size_t chunk = n - 4 - off > (1u << 30) ? (1u << 30) : n - 4 - off;
        crc = (uint32_t)crc32(crc, d + off, (uInt)chunk);
        off += chunk;
    }
    if (crc != crc_stored)
        return fs_fail(e, FS_EINVAL, "resume: %s is damaged (checksum mismatch)", path);
    c->p = d + sizeof magic;
    c->left = n - sizeof magic - 4;
    return FS_OK;
}

static fs_status read_params(fs_cursor *c, fs_run *r, const char *path, fs_error *e)
{
    uint32_t ver[2];
    uint64_t len;
    if (fs_cursor_get(c, ver, sizeof ver) || ver[0] != FS_CHECKPOINT_VERSION)
        return fs_fail(e, FS_EINVAL, "resume: %s has format version %u; this fragsed reads %u",
                       path, ver[0], FS_CHECKPOINT_VERSION);
    if (ver[1] != 0)
        return fs_fail(e, FS_EINVAL, "resume: %s: corrupt header (reserved word %u, not 0)", path,
                       ver[1]);
    if (fs_cursor_get(c, &len, sizeof len) || len > c->left || len > PARAMS_TEXT_MAX)
        return fs_fail(e, FS_EINVAL, "resume: %s: corrupt parameter block", path);
    char text[PARAMS_TEXT_MAX + 1];
    memcpy(text, c->p, len);
    text[len] = 0;
    c->p += len;
    c->left -= len;
    fs_error sub;
    fs_params_default(&r->p);
    if (fs_params_parse_text(&r->p, text, path, 0, &sub))
        return fs_fail(e, FS_EINVAL, "resume: %s", sub.msg);
    return FS_OK;
}

/* t, the flags and the size of the cycle table: 0 <= t <= cycles, rows 0..t. */
static fs_status read_head(fs_cursor *c, fs_run *r, uint64_t *nrows, const char *path, fs_error *e)
{
    int32_t flags[2];
    if (fs_cursor_get(c, &r->t, sizeof r->t) || fs_cursor_get(c, flags, sizeof flags) ||
        fs_cursor_get(c, nrows, sizeof *nrows))
        return fs_fail(e, FS_EINVAL, "resume: %s: truncated", path);
    if (r->t < 0 || r->t > r->p.cycles)
        return fs_fail(e, FS_EINVAL,
                       "resume: %s: t = %" PRId64 " cycles done, outside [0, cycles = %" PRId64 "]",
                       path, r->t, r->p.cycles);
    if ((flags[0] != 0 && flags[0] != 1) || flags[1] != 0 || (flags[0] == 1 && r->t != r->p.cycles))
        return fs_fail(e, FS_EINVAL, "resume: %s: corrupt flags (%d, %d) at t = %" PRId64, path,
                       flags[0], flags[1], r->t);
    r->done = flags[0];
    if (*nrows > c->left / (8 * FS_CHECKPOINT_ROW) || *nrows != (uint64_t)r->t + 1)
        return fs_fail(e, FS_EINVAL,
                       "resume: %s: corrupt cycle table (%" PRIu64 " rows, t + 1 = %" PRId64
                       " expected)",
                       path, *nrows, r->t + 1);
    return FS_OK;
}

/* The rows, each value checked before it is converted: a cast of NaN, an
 * infinity or 1e300 to an integer is undefined, and a NaN row would reach
 * cycles.csv.  Counts are whole numbers of at most N (N <= 10^9 < 2^53), so
 * that no sum of them over the rows overflows. */
static fs_status read_rows(fs_cursor *c, fs_run *r, uint64_t nrows, const char *path, fs_error *e)
{
    r->rows = calloc(nrows + 1, sizeof *r->rows);
    if (!r->rows)
        return fs_fail(e, FS_ENOMEM, "out of memory");
    r->caprows = nrows + 1;
    const double N = (double)r->p.N, dust = r->p.dust_free ? N : 0;
    for (uint64_t i = 0; i < nrows; i++) {
        double v[FS_CHECKPOINT_ROW];
        fs_cursor_get(c, v, sizeof v); /* read_head bounded nrows by the bytes left */
        /* phi = h0 / h is 1 for a dense lattice packing, up to rounding */
        const struct {
            const char *name, *rule;
            double lo, hi;
            int whole;
        } k[FS_CHECKPOINT_ROW] = {
            {"t", "must equal the row's index", (double)i, (double)i, 1},
            {"h", "must be finite and > 0", DBL_MIN, DBL_MAX, 0},
            {"phi", "must be in (0, 1]", DBL_MIN, 1 + 1e-9, 0},
            {"fragments", "must be an integer in [1, N]", 1, N, 1},
            {"mean_mass", "must be in [1, N]", 1, N, 0},
            {"coordination", "must be finite and >= 0", 0, DBL_MAX, 0},
            {"dust_removed", "must be an integer in [0, N] (0 unless dust-free)", 0, dust, 1},
            {"chunks_duplicated", "must be an integer in [0, N] (0 unless dust-free)", 0, dust, 1},
            {"seconds", "must be finite and >= 0", 0, DBL_MAX, 0},
            {"redrops", "must be an integer in [0, 2^53)", 0, 9007199254740991.0, 1},
            {"freezes", "must be an integer in [0, N]", 0, N, 1},
        };
        for (int j = 0; j < FS_CHECKPOINT_ROW; j++)
            if (!(v[j] >= k[j].lo && v[j] <= k[j].hi) || (k[j].whole && v[j] != floor(v[j])))
                return fs_fail(e, FS_EINVAL,
                               "resume: %s: row %" PRIu64 " of the cycle table: %s = %g %s", path,
                               i, k[j].name, v[j], k[j].rule);
        fs_row *w = &r->rows[i];
        w->t = (int64_t)v[0];
        w->h = v[1];
        w->phi = v[2];
        w->fragments = (int64_t)v[3];
        w->mean_mass = v[4];
        w->coordination = v[5];
        w->dust_removed = (int64_t)v[6];
        w->chunks_duplicated = (int64_t)v[7];
        w->seconds = v[8];
        w->redrops = (int64_t)v[9];
        w->freezes = (int64_t)v[10];
    }
    r->nrows = nrows;
    return FS_OK;
}

/* A histogram by mass (u64 bins + counts): at most N + 1 bins (a fragment
 * weighs at most N), and no more than the bytes left, before it is allocated. */
static fs_status read_hist(fs_cursor *c, const fs_run *r, uint64_t **h, size_t *nh,
                           const char *what, const char *path, fs_error *e)
{
    uint64_t n;
    if (fs_cursor_get(c, &n, sizeof n) || n > c->left / 8 || n > (uint64_t)r->p.N + 1)
        return fs_fail(e, FS_EINVAL,
                       "resume: %s: corrupt %s (length %" PRIu64 ", %zu bytes left, N = %" PRId64
                       ")",
                       path, what, n, c->left, r->p.N);
    *h = calloc(n + 1, sizeof **h);
    if (!*h)
        return fs_fail(e, FS_ENOMEM, "out of memory");
    fs_cursor_get(c, *h, n * sizeof **h);
    *nh = n;
    return FS_OK;
}

/* What is wrong with a histogram of `cuts` cuts of N particles whose cycle
 * table rows count `frags` fragments (NULL: nothing): no mass 0, the masses
 * adding up to N per cut, the counts to frags.  Every step is bounded by
 * N * cuts <= 10^17, so that no sum overflows whatever the counts are. */
static const char *hist_fault(const uint64_t *h, size_t nh, uint64_t N, uint64_t cuts,
                              uint64_t frags)
{
    if (nh && h[0])
        return "fragments of mass 0";
    uint64_t mass = 0, count = 0;
    const uint64_t want = N * cuts;
    for (size_t m = 1; m < nh; m++) {
        if (h[m] > (want - mass) / m)
            return "more mass than N per cycle counted";
        mass += (uint64_t)m * h[m];
        count += h[m];
    }
    if (mass != want)
        return "less mass than N per cycle counted";
    if (count != frags)
        return "a number of fragments other than the cycle table's";
    return NULL;
}

/* Cuts and fragments of the rows from..to (clipped to 0..t). */
static void rows_span(const fs_run *r, int64_t from, int64_t to, uint64_t *cuts, uint64_t *frags)
{
    *cuts = *frags = 0;
    for (int64_t i = from < 0 ? 0 : from; i <= to && i <= r->t; i++) {
        (*cuts)++;
        *frags += (uint64_t)r->rows[i].fragments;
    }
}

/* The histograms and the dust threshold agree with the rows and the
 * parameters: hist counts the cuts t >= steady-from; the warm-up histogram
 * the cuts t in [warm-up / 2, warm-up) of an automatic threshold, which is
 * found from it at t = warm-up; a given threshold is in use from the start. */
static fs_status check_dust(const fs_run *r, const char *path, fs_error *e)
{
    const uint64_t N = (uint64_t)r->p.N;
    uint64_t cuts, frags;
    rows_span(r, fs_params_steady_from(&r->p), r->t, &cuts, &frags);
    const char *bad = hist_fault(r->hist, r->nhist, N, cuts, frags);
    if (bad)
        return fs_fail(e, FS_EINVAL, "resume: %s: the fragment histogram holds %s", path, bad);
    const int64_t warm = fs_params_dust_warmup(&r->p);
    const int automatic = r->p.dust_free && !(r->p.dust_threshold > 0) &&
                          !strcmp(r->p.dust_from, "none");
    if (automatic)
        rows_span(r, warm / 2, warm - 1, &cuts, &frags);
    else
        cuts = frags = 0;
    if ((bad = hist_fault(r->whist, r->nwhist, N, cuts, frags)))
        return fs_fail(e, FS_EINVAL, "resume: %s: the warm-up histogram holds %s", path, bad);
    uint32_t want = 0; /* not dust-free, or before the warm-up's end */
    if (r->p.dust_free && r->p.dust_threshold > 0)
        want = (uint32_t)r->p.dust_threshold;
    else if (automatic && r->t >= warm)
        want = fs_dust_threshold(r->whist, r->nwhist);
    else if (r->p.dust_free && !automatic && r->mstar < 2) /* from dust-from's run */
        return fs_fail(e, FS_EINVAL,
                       "resume: %s: dust threshold m* = %u; one found from dust-from's run is "
                       ">= 2",
                       path, r->mstar);
    else if (r->p.dust_free && !automatic)
        want = r->mstar; /* that run's fragments.csv is not ours to read again */
    if (r->mstar != want)
        return fs_fail(e, FS_EINVAL,
                       "resume: %s: dust threshold m* = %u, expected %u at t = %" PRId64
                       " for these parameters",
                       path, r->mstar, want, r->t);
    return FS_OK;
}

fs_status fs_checkpoint_read(const char *dir, fs_run *r, fs_cursor *model, uint8_t **blob,
                             fs_error *e)
{
    char path[FS_PATH_MAX + 32];
    if (fs_path_join(path, sizeof path, dir, FS_CHECKPOINT_NAME))
        return fs_fail(e, FS_EINVAL, "resume: path too long");
    fs_cursor c;
    uint64_t nrows, len;
    uint32_t ms[2];
    fs_status st;
    if ((st = read_verified(dir, path, blob, &c, e)) || (st = read_params(&c, r, path, e)) ||
        (st = read_head(&c, r, &nrows, path, e)) || (st = read_rows(&c, r, nrows, path, e)) ||
        (st = read_hist(&c, r, &r->hist, &r->nhist, "histogram", path, e)))
        return st;
    if (fs_cursor_get(&c, ms, sizeof ms) || ms[1] != 0)
        return fs_fail(e, FS_EINVAL, "resume: %s: corrupt dust-free block", path);
    r->mstar = ms[0];
    if ((st = read_hist(&c, r, &r->whist, &r->nwhist, "dust-free block", path, e)) ||
        (st = check_dust(r, path, e)))
        return st;
    if (fs_cursor_get(&c, &len, sizeof len) || len != c.left)
        return fs_fail(e, FS_EINVAL, "resume: %s: corrupt packing block", path);
    *model = c;
    return FS_OK;
}

int fs_checkpoint_peek(const char *dir, int64_t *t, int *done)
{
    char path[FS_PATH_MAX + 32];
    fs_error e;
    if (fs_path_join(path, sizeof path, dir, FS_CHECKPOINT_NAME))
        return -1;
    FILE *f = fs_open_regular(path, &e);
    if (!f)
        return -1;
    char m[sizeof magic];
    uint32_t ver[2];
    uint64_t tl;
    int32_t flags[2];
    int r = -1;
    if (fread(m, 1, sizeof m, f) == sizeof m && !memcmp(m, magic, sizeof m) &&
        fread(ver, sizeof ver, 1, f) == 1 && ver[0] == FS_CHECKPOINT_VERSION &&
        fread(&tl, sizeof tl, 1, f) == 1 && tl <= PARAMS_TEXT_MAX &&
        fseek(f, (long)tl, SEEK_CUR) == 0 && fread(t, sizeof *t, 1, f) == 1 &&
        fread(flags, sizeof flags, 1, f) == 1) {
        *done = flags[0];
        r = 0;
    }
    fclose(f);
    return r;
}
