/* util.c: byte buffers, whole-file reads, atomic writes, time, threads, large
 * arrays. */
#define _DEFAULT_SOURCE /* madvise */
#include "internal.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <libgen.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>
#ifdef FS_HAVE_OPENMP
#include <omp.h>
#endif

fs_status fs_buf_reserve(fs_buf *b, size_t total)
{
    if (total <= b->cap)
        return FS_OK;
    uint8_t *d = realloc(b->data, total);
    if (!d)
        return FS_ENOMEM;
    b->data = d;
    b->cap = total;
    return FS_OK;
}

fs_status fs_buf_put(fs_buf *b, const void *p, size_t n)
{
    if (b->len + n > b->cap) {
        size_t cap = b->cap ? b->cap : 4096;
        while (cap < b->len + n)
            cap *= 2;
        uint8_t *d = realloc(b->data, cap);
        if (!d)
            return FS_ENOMEM;
        b->data = d;
        b->cap = cap;
    }
    if (n)
        memcpy(b->data + b->len, p, n);
    b->len += n;
    return FS_OK;
}

void fs_buf_free(fs_buf *b)
{
    free(b->data);
    memset(b, 0, sizeof *b);
}

int fs_cursor_get(fs_cursor *c, void *out, size_t n)
{
    if (n > c->left)
        return -1;
    memcpy(out, c->p, n);
    c->p += n;
    c->left -= n;
    return 0;
}

FILE *fs_open_regular(const char *path, fs_error *e)
{
    /* O_NONBLOCK: opening a FIFO for reading would wait for a writer forever;
     * the check below refuses it (and devices such as /dev/zero, which never
     * end) before a byte is read. */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        fs_fail(e, FS_EINVAL, "cannot read %s: %s", path, strerror(errno));
        return NULL;
    }
    struct stat sb;
    if (fstat(fd, &sb) != 0) {
        fs_fail(e, FS_EINVAL, "cannot read %s: %s", path, strerror(errno));
        close(fd);
        return NULL;
    }
    if (!S_ISREG(sb.st_mode)) {
        close(fd);
        fs_fail(e, FS_EINVAL, "cannot read %s: %s", path,
                S_ISDIR(sb.st_mode) ? "it is a directory"
                                    : "not a regular file (a pipe, socket or device is not "
                                      "accepted)");
        return NULL;
    }
    int flags = fcntl(fd, F_GETFL);
    if (flags >= 0)
        fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
    FILE *f = fdopen(fd, "rb");
    if (!f) {
        fs_fail(e, FS_ENOMEM, "cannot read %s: %s", path, strerror(errno));
        close(fd);
    }
    return f;
}

fs_status fs_read_file(const char *path, char **text, size_t *n, size_t max, fs_error *e)
{
    FILE *f = fs_open_regular(path, e);
    if (!f)
        return FS_EINVAL;
    struct stat sb;
    if (fstat(fileno(f), &sb) == 0 && (uint64_t)sb.st_size > (uint64_t)max) {
        fclose(f);
        return fs_fail(e, FS_EINVAL, "%s is larger than %zu bytes", path, max);
    }
    char *buf = NULL;
    size_t len = 0, cap = 0;
    for (;;) {
        if (len + 65536 + 1 > cap) {
            cap = cap ? 2 * cap : 65536 * 2;
            char *nb = realloc(buf, cap);
            if (!nb) {
                free(buf);
                fclose(f);
                return fs_fail(e, FS_ENOMEM, "out of memory reading %s", path);
            }
            buf = nb;
        }
        size_t got = fread(buf + len, 1, 65536, f);
        len += got;
        if (len > max) {
            free(buf);
            fclose(f);
            return fs_fail(e, FS_EINVAL, "%s is larger than %zu bytes", path, max);
        }
        if (got < 65536)
            break;
    }
    int err = ferror(f) ? errno : 0;
    fclose(f);
    if (err) {
        free(buf);
        return fs_fail(e, FS_EINVAL, "cannot read %s: %s", path, strerror(err));
    }
    buf[len] = 0;
    *text = buf;
    *n = len;
    return FS_OK;
}

fs_status fs_text_check(const char *path, const char *text, size_t n, fs_error *e)
{
    if (memchr(text, 0, n))
        return fs_fail(e, FS_EINVAL, "%s is not a text file", path);
    /* Rejected, not skipped: the readers take ASCII `key = value` lines, and
     * a mark some editors add unseen is better named once than tolerated by
     * some readers and not by others. */
    if (n >= 3 && !memcmp(text, FS_UTF8_BOM, 3))
        return fs_fail(e, FS_EINVAL, "%s: %s", path, FS_BOM_ADVICE);
    return FS_OK;
}

int fs_stream_error(FILE *f)
{
    /* A flush that fails gives its reason; a write that failed earlier has
     * lost its data and left only the flag, and its errno if no later call
     * changed it (the callers write and check nothing else in between). */
    int seen = errno;
    if (fflush(f) != 0)
        return errno ? errno : EIO;
    if (!ferror(f))
        return 0;
    return seen ? seen : EIO;
}

fs_status fs_read_text(const char *path, const char *what, char **text, fs_error *e)
{
    size_t n;
    fs_status st = fs_read_file(path, text, &n, 1 << 20, e);
    if (st)
        return fs_fail(e, FS_EINVAL, "%s: %s", what, e->msg);
    if ((st = fs_text_check(path, *text, n, e))) {
        free(*text);
        *text = NULL;
        return fs_fail(e, FS_EINVAL, "%s: %s", what, e->msg);
    }
    return FS_OK;
}

static void fsync_dir_of(const char *path)
{
    char tmp[FS_PATH_MAX + 16];
    snprintf(tmp, sizeof tmp, "%s", path);
    int fd = open(dirname(tmp), O_RDONLY);
    if (fd >= 0) {
        fsync(fd);
        close(fd);
    }
}

fs_status fs_atomic_open(fs_atomic *a, const char *path, fs_error *e)
{
    if (strlen(path) >= FS_PATH_MAX)
        return fs_fail(e, FS_EINVAL, "path too long: %s", path);
    snprintf(a->path, sizeof a->path, "%s", path);
    snprintf(a->tmp, sizeof a->tmp, "%s.tmp", path);
    a->f = fopen(a->tmp, "wb");
    if (!a->f)
        return fs_fail(e, FS_EIO, "cannot write %s: %s", a->tmp, strerror(errno));
    return FS_OK;
}

fs_status fs_atomic_commit(fs_atomic *a, fs_error *e)
{
    /* errno is taken at the first failing call: unlink and fclose would
     * overwrite the reason with their own (or with none). */
    int seen = errno, err = fflush(a->f) != 0 ? errno : 0;
    if (!err && ferror(a->f)) {
        /* A write failed earlier and its data is gone: one byte more at the
         * end, in the file that is removed anyway, fails again for the same
         * reason (EFBIG, EIO, mostly ENOSPC) and so tells it for sure. */
        off_t end = lseek(fileno(a->f), 0, SEEK_END);
        err = end >= 0 && pwrite(fileno(a->f), "", 1, end) < 0 ? errno : seen ? seen : EIO;
    }
    if (!err && fsync(fileno(a->f)) != 0)
        err = errno;
    if (fclose(a->f) != 0 && !err)
        err = errno;
    a->f = NULL;
    if (err) {
        unlink(a->tmp);
        return fs_fail(e, FS_EIO, "cannot write %s: %s", a->path, strerror(err));
    }
    if (rename(a->tmp, a->path) != 0) {
        err = errno;
        unlink(a->tmp);
        return fs_fail(e, FS_EIO, "cannot rename %s to %s: %s", a->tmp, a->path, strerror(err));
    }
    fsync_dir_of(a->path);
    return FS_OK;
}

void fs_atomic_abort(fs_atomic *a)
{
    if (a->f)
        fclose(a->f);
    a->f = NULL;
    unlink(a->tmp);
}

fs_status fs_write_atomic(const char *path, const void *data, size_t n, fs_error *e)
{
    fs_atomic a;
    fs_status st = fs_atomic_open(&a, path, e);
    if (st)
        return st;
    if (n && fwrite(data, 1, n, a.f) != n) {
        int err = errno;
        fs_atomic_abort(&a);
        return fs_fail(e, FS_EIO, "cannot write %s: %s", path, strerror(err));
    }
    return fs_atomic_commit(&a, e);
}

fs_status fs_dir_empty(const char *dir, int *empty, fs_error *e)
{
    DIR *d = opendir(dir);
    if (!d)
        return fs_fail(e, FS_EINVAL, "out: cannot read %s: %s", dir, strerror(errno));
    struct dirent *de;
    *empty = 1;
    while ((de = readdir(d)))
        if (strcmp(de->d_name, ".") && strcmp(de->d_name, ".."))
            *empty = 0;
    closedir(d);
    return FS_OK;
}

fs_status fs_out_dir_exists(const char *dir, int *exists, fs_error *e)
{
    struct stat sb;
    *exists = 0;
    if (stat(dir, &sb) != 0)
        return errno == ENOENT
                   ? FS_OK
                   : fs_fail(e, FS_EINVAL, "out: cannot use %s: %s", dir, strerror(errno));
    if (!S_ISDIR(sb.st_mode))
        return fs_fail(e, FS_EINVAL, "out: %s exists and is not a directory", dir);
    *exists = 1;
    return FS_OK;
}

fs_status fs_mkdirs(const char *dir, char *top, size_t n, fs_error *e)
{
    char buf[FS_PATH_MAX];
    top[0] = '\0';
    if (strlen(dir) >= sizeof buf)
        return fs_fail(e, FS_EINVAL, "out must be a path of at most %zu characters",
                       sizeof buf - 1);
    strcpy(buf, dir);
    size_t len = strlen(buf);
    for (size_t i = 1; i <= len; i++) {
        if (buf[i] != '/' && buf[i] != '\0')
            continue;
        if (buf[i - 1] == '/')
            continue; /* "a//b" */
        char c = buf[i];
        buf[i] = '\0';
        if (mkdir(buf, 0777) == 0) {
            if (!top[0])
                snprintf(top, n, "%s", buf);
        } else if (errno != EEXIST) {
            int err = errno;
            if (top[0])
                fs_rmdirs(buf, top);
            return fs_fail(e, err == ENOENT || err == ENOTDIR || err == EACCES ? FS_EINVAL : FS_EIO,
                           "out: cannot create %s: %s", buf, strerror(err));
        }
        buf[i] = c;
    }
    return FS_OK;
}

void fs_rmdirs(const char *dir, const char *top)
{
    if (!top[0])
        return;
    char buf[FS_PATH_MAX];
    snprintf(buf, sizeof buf, "%s", dir);
    size_t tl = strlen(top);
    for (;;) {
        size_t len = strlen(buf);
        while (len > 1 && buf[len - 1] == '/')
            buf[--len] = '\0';
        if (len < tl || rmdir(buf) != 0 || len == tl)
            return;
        char *slash = strrchr(buf, '/');
        if (!slash)
            return;
        *slash = '\0';
    }
}

int fs_path_join(char *out, size_t n, const char *dir, const char *name)
{
    int w = snprintf(out, n, "%s/%s", dir, name);
    return w < 0 || (size_t)w >= n ? -1 : 0;
}

void fs_hms(char *buf, size_t n, double s)
{
    long t = (long)(s + 0.5);
    if (t >= 3600)
        snprintf(buf, n, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
    else
        snprintf(buf, n, "%ld:%02ld", t / 60, t % 60);
}

double fs_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int fs_threads_resolve(int64_t requested)
{
#ifdef FS_HAVE_OPENMP
    /* More workers than a few per core only cost memory (a stack and a malloc
     * arena each): with --threads 1024 under a memory limit libgomp could not
     * create them and ended the process itself.  The results do not depend on
     * the count, so capping it changes nothing but the footprint. */
    int procs = omp_get_num_procs();
    int64_t cap = (int64_t)FS_THREADS_PER_CORE * (procs > 0 ? procs : 1);
    if (requested <= 0)
        return procs > 0 ? procs : 1;
    return (int)(requested < cap ? requested : cap);
#else
    (void)requested;
    return 1;
#endif
}

void *fs_alloc_filled(size_t bytes)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    const size_t huge = (size_t)2 << 20;
    if (bytes >= huge) {
        void *p = NULL;
        if (posix_memalign(&p, huge, bytes))
            return NULL;
        (void)madvise(p, bytes & ~(size_t)4095, MADV_HUGEPAGE); /* (advice only) */
        return p;
    }
#endif
    return malloc(bytes);
}
