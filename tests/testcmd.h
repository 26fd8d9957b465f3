/* testcmd.h: the harness of the tests that run the fragsed command: one
 * scratch directory per test group (tmp, made by cmd_setup and removed by
 * cmd_teardown), the command run in it, and files in it.  Each test file that
 * includes it gets its own copy (static), so groups never share a directory. */
#ifndef FS_TESTCMD_H
#define FS_TESTCMD_H

#include "testutil.h"

#include <sys/wait.h>

static char tmp[256];

/* Run the command with args in tmp (a shell fragment; prefix: run before it,
 * e.g. a ulimit); the exit status, stdout and stderr in out[n]. */
static inline int fragsed_in(const char *prefix, const char *args, char *out, size_t n)
{
    static char cmd[32768];
    int len = snprintf(cmd, sizeof cmd, "cd '%s' && %s '%s' %s 2>&1", tmp, prefix, FS_BIN, args);
    assert_true(len > 0 && (size_t)len < sizeof cmd);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    size_t got = fread(out, 1, n - 1, p);
    out[got] = 0;
    int st = pclose(p);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static inline int fragsed(const char *args, char *out, size_t n)
{
    return fragsed_in("", args, out, n);
}

static inline void write_file(const char *name, const char *text)
{
    char path[8192];
    snprintf(path, sizeof path, "%s/%s", tmp, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static inline int exists(const char *name)
{
    char path[8192];
    snprintf(path, sizeof path, "%s/%s", tmp, name);
    struct stat sb;
    return stat(path, &sb) == 0;
}

/* cmocka group setup and teardown: a fresh tmp named after the group. */
#define FS_CMD_GROUP(tag)                                                                          \
    static int cmd_setup(void **st)                                                                \
    {                                                                                              \
        (void)st;                                                                                  \
        fs_test_tmpdir(tmp, sizeof tmp, tag);                                                      \
        return 0;                                                                                  \
    }                                                                                              \
    static int cmd_teardown(void **st)                                                             \
    {                                                                                              \
        (void)st;                                                                                  \
        fs_test_rmrf(tmp);                                                                         \
        return 0;                                                                                  \
    }

#endif
