/* lock.c: one writer per directory (lock.h). */
#define _GNU_SOURCE /* flock */
#include "lock.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/file.h>
#include <time.h>
#include <unistd.h>

/* The holder's record: "pid P, since YYYY-MM-DDTHH:MM:SSZ" (or "unknown"). */
static void holder(int fd, char *buf, size_t n)
{
    ssize_t got = pread(fd, buf, n - 1, 0);
    buf[got > 0 ? got : 0] = 0;
    buf[strcspn(buf, "\n")] = 0;
    if (!buf[0])
        snprintf(buf, n, "unknown");
}

static fs_status lock_dir(const char *dir, int record, int *fd, fs_error *e)
{
    char path[FS_PATH_MAX + 8];
    *fd = -1;
    if ((size_t)snprintf(path, sizeof path, "%s/lock", dir) >= sizeof path)
        return fs_fail(e, FS_EINVAL, "path too long: %s/lock", dir);
    int f = open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (f < 0)
        return fs_fail(e, FS_EIO, "cannot open %s: %s", path, strerror(errno));
    if (flock(f, LOCK_EX | LOCK_NB) != 0) {
        int err = errno;
        char who[256];
        holder(f, who, sizeof who);
        close(f);
        if (err == EWOULDBLOCK)
            return fs_fail(e, FS_EINVAL,
                           "%s is being written by another fragsed process (%s): a directory "
                           "has one writer; wait for it to end or stop it",
                           dir, who);
        return fs_fail(e, FS_EIO, "cannot lock %s: %s", path, strerror(err));
    }
    if (!record) {
        *fd = f;
        return FS_OK;
    }
    char rec[128];
    time_t now = time(NULL);
    struct tm tm;
    gmtime_r(&now, &tm);
    int len = snprintf(rec, sizeof rec, "pid %ld, since ", (long)getpid());
    len += (int)strftime(rec + len, sizeof rec - (size_t)len, "%Y-%m-%dT%H:%M:%SZ\n", &tm);
    if (ftruncate(f, 0) != 0 || pwrite(f, rec, (size_t)len, 0) != len) {
        int err = errno;
        close(f);
        return fs_fail(e, FS_EIO, "cannot write %s: %s", path, strerror(err));
    }
    *fd = f;
    return FS_OK;
}

fs_status fs_lock_dir(const char *dir, int *fd, fs_error *e) { return lock_dir(dir, 1, fd, e); }

fs_status fs_lock_dir_quiet(const char *dir, int *fd, fs_error *e)
{
    return lock_dir(dir, 0, fd, e);
}

void fs_lock_release(int fd)
{
    if (fd >= 0)
        close(fd);
}
