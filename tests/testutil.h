/* testutil.h: cmocka includes and small helpers shared by the tests. */
#ifndef FS_TESTUTIL_H
#define FS_TESTUTIL_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* A fresh empty directory under /tmp (the caller removes it). */
static inline void fs_test_tmpdir(char *buf, size_t n, const char *tag)
{
    snprintf(buf, n, "/tmp/fragsed-test-%s-XXXXXX", tag);
    assert_non_null(mkdtemp(buf));
}

static inline void fs_test_rmrf(const char *dir)
{
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
}

/* Whole file into a malloc'd NUL-terminated buffer (NULL if absent). */
static inline char *fs_test_slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc((size_t)n + 1);
    assert_non_null(b);
    assert_int_equal(fread(b, 1, (size_t)n, f), (size_t)n);
    b[n] = 0;
    fclose(f);
    if (len)
        *len = (size_t)n;
    return b;
}

/* cycles.csv without its last column (seconds: a measurement, not a result). */
static inline char *fs_test_cycles_without_seconds(const char *dir)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/cycles.csv", dir);
    char *t = fs_test_slurp(path, NULL);
    assert_non_null(t);
    char *out = malloc(strlen(t) + 1), *o = out;
    for (char *line = t; *line;) {
        char *nl = strchr(line, '\n');
        size_t len = nl ? (size_t)(nl - line) : strlen(line);
        char *comma = NULL;
        for (size_t i = 0; i < len; i++)
            if (line[i] == ',')
                comma = line + i;
        size_t keep = comma ? (size_t)(comma - line) : len;
        memcpy(o, line, keep);
        o += keep;
        *o++ = '\n';
        line += len + (nl ? 1 : 0);
    }
    *o = 0;
    free(t);
    return out;
}

static inline int fs_test_same_file(const char *a, const char *b)
{
    size_t na = 0, nb = 0;
    char *x = fs_test_slurp(a, &na), *y = fs_test_slurp(b, &nb);
    int same = x && y && na == nb && memcmp(x, y, na) == 0;
    free(x);
    free(y);
    return same;
}

#endif
