/* checkpoint.c: the restart file.  Layout (native little-endian):
 *   "FRAGSED\0"  u32 format version  u32 0
 *   u64 length + parameter text (fs_params_format_all)
 *   i64 t (cycles done)  i32 done  i32 0
 *   u64 rows + rows (9 x 8 bytes each: t, h, phi, fragments, mean_mass, coordination,
 *       dust_removed, chunks_duplicated, seconds)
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

#include <stdlib.h>
#include <errno.h>
#include <string.h>
#include <zlib.h>

static const char magic[8] = {'F', 'R', 'A', 'G', 'S', 'E', 'D', 0};

static fs_status put_u64(fs_buf *b, uint64_t v)
{
    return fs_buf_put(b, &v, sizeof v);
}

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
        double v[9] = {(double)w->t, w->h, w->phi, (double)w->fragments, w->mean_mass,
                       w->coordination, (double)w->dust_removed, (double)w->chunks_duplicated,
                       w->seconds};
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

fs_status fs_checkpoint_read(const char *dir, fs_run *r, fs_cursor *model, uint8_t **blob,
                             fs_error *e)
{
    char path[FS_PATH_MAX + 32];
    if (fs_path_join(path, sizeof path, dir, FS_CHECKPOINT_NAME))
        return fs_fail(e, FS_EINVAL, "resume: path too long");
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
    fs_cursor c = {d + sizeof magic, n - sizeof magic - 4};
    uint32_t ver[2];
    uint64_t len;
    if (fs_cursor_get(&c, ver, sizeof ver) || ver[0] != FS_CHECKPOINT_VERSION)
        return fs_fail(e, FS_EINVAL, "resume: %s has format version %u; this fragsed reads %u",
                       path, ver[0], FS_CHECKPOINT_VERSION);
    if (fs_cursor_get(&c, &len, sizeof len) || len > c.left || len > 65536)
        return fs_fail(e, FS_EINVAL, "resume: %s: corrupt parameter block", path);
    char text[65537];
    memcpy(text, c.p, len);
    text[len] = 0;
    c.p += len;
    c.left -= len;
    fs_params_default(&r->p);
    if (fs_params_parse_text(&r->p, text, path, 0, &sub))
        return fs_fail(e, FS_EINVAL, "resume: %s", sub.msg);
    int32_t flags[2];
    uint64_t nrows, nhist;
    if (fs_cursor_get(&c, &r->t, sizeof r->t) || fs_cursor_get(&c, flags, sizeof flags) ||
        fs_cursor_get(&c, &nrows, sizeof nrows) || nrows > c.left / 72 ||
        nrows != (uint64_t)r->t + 1)
        return fs_fail(e, FS_EINVAL, "resume: %s: corrupt cycle table", path);
    r->done = flags[0];
    r->rows = calloc(nrows + 1, sizeof *r->rows);
    if (!r->rows)
        return fs_fail(e, FS_ENOMEM, "out of memory");
    r->caprows = nrows + 1;
    for (uint64_t i = 0; i < nrows; i++) {
        double v[9];
        fs_cursor_get(&c, v, sizeof v);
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
    }
    r->nrows = nrows;
    if (fs_cursor_get(&c, &nhist, sizeof nhist) || nhist > c.left / 8)
        return fs_fail(e, FS_EINVAL, "resume: %s: corrupt histogram", path);
    r->hist = calloc(nhist + 1, sizeof *r->hist);
    if (!r->hist)
        return fs_fail(e, FS_ENOMEM, "out of memory");
    fs_cursor_get(&c, r->hist, nhist * sizeof *r->hist);
    r->nhist = nhist;
    uint32_t ms[2];
    uint64_t nw;
    if (fs_cursor_get(&c, ms, sizeof ms) || fs_cursor_get(&c, &nw, sizeof nw) ||
        nw > c.left / 8)
        return fs_fail(e, FS_EINVAL, "resume: %s: corrupt dust-free block", path);
    r->mstar = ms[0];
    r->whist = calloc(nw + 1, sizeof *r->whist);
    if (!r->whist)
        return fs_fail(e, FS_ENOMEM, "out of memory");
    fs_cursor_get(&c, r->whist, nw * sizeof *r->whist);
    r->nwhist = nw;
    if (fs_cursor_get(&c, &len, sizeof len) || len != c.left)
        return fs_fail(e, FS_EINVAL, "resume: %s: corrupt packing block", path);
    *model = c;
    return FS_OK;
}
