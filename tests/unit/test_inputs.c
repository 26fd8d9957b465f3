/* test_inputs.c: the smaller promises of issue 12 on bad input: a key given
 * twice and a byte-order mark in a config or sweep file, the 3D limits of L
 * in the help and the error, a thread count capped before OpenMP is asked
 * for it, and I/O errors that name the file and the OS reason. */
#include "testcmd.h"
#include "internal.h"
#include "sweep/sweep.h"

#include <errno.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#ifdef FS_HAVE_OPENMP
#include <omp.h>
#endif

FS_CMD_GROUP("inputs")

static void must_say(const char *msg, const char *what)
{
    if (!strstr(msg, what))
        fail_msg("message '%s' lacks '%s'", msg, what);
}

/* A key given twice: FS_EINVAL with the key and both lines, also when the
 * two spellings differ ('_' for '-') or the command line overrides it. */
static void duplicate_key(void **st)
{
    (void)st;
    fs_params p;
    fs_error e;
    fs_params_default(&p);
    assert_int_equal(fs_params_parse_text(&p, "L = 16\nell = 4\n\n# c\nL = 32\n", "f", 0, &e),
                     FS_EINVAL);
    must_say(e.msg, "f:5: key 'L' given twice (first on line 1)");
    fs_params_default(&p);
    assert_int_equal(fs_params_parse_text(&p, "dust-free = 1\ndust_free = 0\n", "f", 0, &e),
                     FS_EINVAL);
    must_say(e.msg, "f:2: key 'dust-free' given twice (first on line 1)");
    fs_params_default(&p);
    assert_int_equal(fs_params_parse_text(&p, "seed = 1\nseed = 2\n", "f", ~0u, &e), FS_EINVAL);
    must_say(e.msg, "key 'seed' given twice");

    char out[65536];
    write_file("twice.conf", "model = lattice2d\nL = 16\nell = 4\nN = 50\ncycles = 1\nL = 32\n");
    assert_int_equal(fragsed("run --config twice.conf --out o1 --quiet", out, sizeof out), 2);
    must_say(out, "twice.conf:6: key 'L' given twice (first on line 2)");
    assert_false(exists("o1"));
    /* a params file written by fragsed names every key once and reruns the job */
    write_file("once.conf", "model = lattice2d\nL = 16\nell = 4\nN = 50\ncycles = 1\n");
    assert_int_equal(fragsed("run --config once.conf --out o2 --quiet", out, sizeof out), 0);
    assert_int_equal(fragsed("run --config o2/params --out o3 --quiet", out, sizeof out), 0);
    assert_int_equal(fragsed("run --config o3/params --L 32 --out o4 --quiet", out, sizeof out), 0);
}

/* A byte-order mark at the start: the error names it. */
static void byte_order_mark(void **st)
{
    (void)st;
    char out[65536];
    write_file("bom.conf", "\xEF\xBB\xBFmodel = lattice2d\nL = 16\nell = 4\nN = 50\n");
    assert_int_equal(fragsed("run --config bom.conf --out o5 --quiet", out, sizeof out), 2);
    must_say(out, "bom.conf: the file starts with a UTF-8 byte-order mark; save it without one");
    assert_false(exists("o5"));

    char path[512];
    snprintf(path, sizeof path, "%s/bom.sweep", tmp);
    write_file("bom.sweep", "\xEF\xBB\xBFmodel = lattice2d\nL = 16\nell = 4\nseed = 1, 2\n");
    fs_sweep sw;
    fs_error e;
    assert_int_equal(fs_sweep_load(path, &sw, &e), FS_EINVAL);
    must_say(e.msg, "sweep file: ");
    must_say(e.msg, "bom.sweep: the file starts with a UTF-8 byte-order mark");
    /* the same text without the mark is a good sweep file */
    write_file("bom.sweep", "model = lattice2d\nL = 16\nell = 4\nseed = 1, 2\n");
    assert_int_equal(fs_sweep_load(path, &sw, &e), FS_OK);
    fs_sweep_free(&sw);
}

/* run --help states the 3D limit of L; a 3D run past it names that limit. */
static void three_d_limits(void **st)
{
    (void)st;
    char out[65536];
    assert_int_equal(fragsed("run --help", out, sizeof out), 0);
    must_say(out, "allowed [1, 65536] in 2D, [1, 16384] in 3D");
    must_say(out, "allowed [1, 512] in 2D, [1, 256] in 3D, [1, 64] off-lattice");
    assert_int_equal(
        fragsed("run --model lattice3d --L 20000 --ell 8 --N 10 --out o6 --quiet", out, sizeof out),
        2);
    must_say(out, "L must be in [1, 16384] for a 3D model (lattice3d), got 20000");
    assert_false(exists("o6"));
    assert_int_equal(
        fragsed("run --model lattice2d --L 20000 --ell 8 --N 10 --cycles 0 --save-initial 0 "
                "--out o7 --quiet",
                out, sizeof out),
        0);
}

/* --threads is capped at FS_THREADS_PER_CORE per core before OpenMP is asked
 * for the workers; below the cap the request is kept (the tests that compare
 * 1 and 2 threads stay meaningful on one core). */
static void threads_capped(void **st)
{
    (void)st;
#ifdef FS_HAVE_OPENMP
    int procs = omp_get_num_procs();
    assert_int_equal(fs_threads_resolve(0), procs);
    assert_int_equal(fs_threads_resolve(2), 2);
    assert_int_equal(fs_threads_resolve(1024),
                     1024 < FS_THREADS_PER_CORE * procs ? 1024 : FS_THREADS_PER_CORE * procs);
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
    /* Under 2 GB of address space 1024 workers cannot be created (libgomp
     * used to end the run with exit 1); the capped count can.  Run only where
     * the capped workers' stacks (glibc: the stack limit, 32 MiB when it is
     * unlimited) take at most a quarter of it, and not under the sanitizers,
     * whose shadow memory needs more address space than any such limit. */
    struct rlimit sl;
    assert_int_equal(getrlimit(RLIMIT_STACK, &sl), 0);
    double stack = sl.rlim_cur == RLIM_INFINITY ? 32.0 * (1 << 20) : (double)sl.rlim_cur;
    if ((double)FS_THREADS_PER_CORE * procs * stack <= 0.5e9) {
        char out[65536];
        assert_int_equal(fragsed_in("ulimit -v 2000000 &&",
                                    "run --model lattice3d --L 16 --ell 4 --N 2000 --cycles 2 "
                                    "--threads 1024 --out o8 --quiet",
                                    out, sizeof out),
                         0);
    }
#endif
#else
    assert_int_equal(fs_threads_resolve(1024), 1);
#endif
}

/* A write refused by the OS (here a file-size limit: EFBIG) is FS_EIO with
 * the file and the reason, and leaves neither the file nor its .tmp. */
static void io_errors_name_the_reason(void **st)
{
    (void)st;
    char path[512];
    snprintf(path, sizeof path, "%s/big", tmp);
    static char data[1 << 16];
    memset(data, 'x', sizeof data);
    struct rlimit old, lim;
    assert_int_equal(getrlimit(RLIMIT_FSIZE, &old), 0);
    void (*prev)(int) = signal(SIGXFSZ, SIG_IGN);
    lim = old;
    lim.rlim_cur = 1000;
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &lim), 0);
    fs_error e;
    fs_status s1 = fs_write_atomic(path, data, sizeof data, &e);
    char m1[sizeof e.msg];
    snprintf(m1, sizeof m1, "%s", e.msg);
    /* the same through the buffered path: the failure shows at the commit */
    fs_atomic a;
    snprintf(path, sizeof path, "%s/big2", tmp);
    fs_status s2 = fs_atomic_open(&a, path, &e);
    if (!s2) {
        for (int i = 0; i < 100; i++)
            fputs("0123456789012345678901234567890123456789\n", a.f);
        s2 = fs_atomic_commit(&a, &e);
    }
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &old), 0);
    signal(SIGXFSZ, prev);
    assert_int_equal(s1, FS_EIO);
    must_say(m1, "cannot write ");
    must_say(m1, "/big: ");
    must_say(m1, strerror(EFBIG));
    assert_int_equal(s2, FS_EIO);
    must_say(e.msg, "/big2: ");
    must_say(e.msg, strerror(EFBIG));
    assert_false(exists("big"));
    assert_false(exists("big.tmp"));
    assert_false(exists("big2"));
    assert_false(exists("big2.tmp"));
    /* the run's packing through the model's writer (exit 3 is FS_EIO) */
    char out[65536];
    assert_int_equal(fragsed_in("trap '' XFSZ; ulimit -f 8;",
                                "run --model lattice2d --L 32 --ell 8 --N 2000 --cycles 3 "
                                "--out o9 --quiet",
                                out, sizeof out),
                     3);
    must_say(out, "cannot write o9/packing-0.xyz: ");
    must_say(out, strerror(EFBIG));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(duplicate_key),
        cmocka_unit_test(byte_order_mark),
        cmocka_unit_test(three_d_limits),
        cmocka_unit_test(threads_capped),
        cmocka_unit_test(io_errors_name_the_reason),
    };
    return cmocka_run_group_tests(tests, cmd_setup, cmd_teardown);
}
