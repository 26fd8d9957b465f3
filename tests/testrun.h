/* testrun.h: whole runs through the library API, for the tests. */
#ifndef FS_TESTRUN_H
#define FS_TESTRUN_H

#include "testutil.h"
#include "run_internal.h"

/* Create, step to the end and finish a run; any failure fails the test. */
static inline void fs_test_run_all(const fs_params *p)
{
    fs_run *r;
    fs_error e;
    if (fs_run_create(p, &r, &e))
        fail_msg("create: %s", e.msg);
    while (!fs_run_done(r))
        if (fs_run_step(r, &e))
            fail_msg("step: %s", e.msg);
    if (fs_run_finish(r, &e))
        fail_msg("finish: %s", e.msg);
    fs_run_destroy(r);
}

/* Two run directories hold the same results: fragments.csv and packing.xyz
 * byte for byte, cycles.csv apart from its seconds column. */
static inline void fs_test_same_results(const char *a, const char *b)
{
    const char *files[] = {"fragments.csv", "packing.xyz"};
    for (int i = 0; i < 2; i++) {
        char pa[4200], pb[4200];
        snprintf(pa, sizeof pa, "%s/%s", a, files[i]);
        snprintf(pb, sizeof pb, "%s/%s", b, files[i]);
        if (!fs_test_same_file(pa, pb))
            fail_msg("%s differs between %s and %s", files[i], a, b);
    }
    char *ca = fs_test_cycles_without_seconds(a), *cb = fs_test_cycles_without_seconds(b);
    assert_string_equal(ca, cb);
    free(ca);
    free(cb);
}

#endif
