/* test_hopper.c: the hopper numbers of docs/model.md §12 against a hand
 * calculation, the range checks, alpha from a report, the table, and the
 * command's exit status for bad input. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "analysis/analysis.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

/* snprintf into a fixed buffer, failing the test instead of truncating. */
#define PATHF(buf, ...)                                                                            \
    do {                                                                                           \
        if ((size_t)snprintf(buf, sizeof buf, __VA_ARGS__) >= sizeof buf)                          \
            fail_msg("path too long");                                                             \
    } while (0)

static int close_rel(double a, double b, double tol) { return fabs(a - b) <= tol * fabs(b); }

/* A = 1e-19 J, rho = 2000 kg/m^3, a = 4e-10 m, d = 1 um, alpha = 0.79.
 * By hand: rho g a^2 = 2000 * 9.81 * 1.6e-19 = 3.1392e-15 kg/s^2;
 * times 2 pi (6.2831853): 1.972417e-14; A / that = K = 5.069925e-6 m^2;
 * Bo = K / d^2 = 5.069925e6; ell = d Bo = 5.069925 m;
 * d_c = sqrt(K) = 2.251649e-3 m; h/h(d >= d_c) = Bo^0.79
 * = exp(0.79 * 15.438837) = exp(12.196681) = 1.98131e5.
 * Agreement to 1e-5 relative (the hand values have 7 digits). */
static void test_hand_calculation(void **state)
{
    (void)state;
    fs_hop_in in = {1e-19, 2000, 4e-10, 1e-6, 0.79};
    fs_hop_out o;
    fs_error e;
    assert_int_equal(fs_hop_eval(&in, &o, &e), FS_OK);
    assert_true(close_rel(o.bo, 5.069925e6, 1e-5));
    assert_true(close_rel(o.ell, 5.069925, 1e-5));
    assert_true(close_rel(o.ell_over_d, 5.069925e6, 1e-5));
    assert_true(close_rel(o.dc, 2.251649e-3, 1e-5));
    assert_true(close_rel(o.rel_height, 1.98131e5, 1e-4));
    /* (d/d_c)^(-2 alpha) is the same number */
    assert_true(close_rel(o.rel_height, pow(1e-6 / o.dc, -2 * 0.79), 1e-12));
    /* above d_c: ell = d and the relative height is 1 */
    in.diameter = 1e-2;
    assert_int_equal(fs_hop_eval(&in, &o, &e), FS_OK);
    assert_true(close_rel(o.bo, 5.069925e-2, 1e-5));
    assert_true(o.ell == 1e-2 && o.ell_over_d == 1.0 && o.rel_height == 1.0);
    /* exactly at d_c: Bo = 1 */
    in.diameter = 2.251649e-3;
    assert_int_equal(fs_hop_eval(&in, &o, &e), FS_OK);
    assert_true(fabs(o.bo - 1) < 1e-5);
}

/* Each parameter out of range: FS_EINVAL naming the option and the range. */
static void test_ranges(void **state)
{
    (void)state;
    fs_hop_out o;
    fs_error e;
    struct {
        fs_hop_in in;
        const char *expect;
    } cases[] = {
        {{-1e-19, 2000, 4e-10, 1e-6, 0.79}, "--hamaker"},
        {{1e-19, 0, 4e-10, 1e-6, 0.79}, "--density"},
        {{1e-19, 2000, NAN, 1e-6, 0.79}, "--gap"},
        {{1e-19, 2000, 4e-10, INFINITY, 0.79}, "--diameter"},
        {{1e-19, 2000, 4e-10, 1e-6, 3.5}, "--alpha: the exponent alpha must be in [0, 3]"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        assert_int_equal(fs_hop_eval(&cases[k].in, &o, &e), FS_EINVAL);
        if (!strstr(e.msg, cases[k].expect))
            fail_msg("message '%s' lacks '%s'", e.msg, cases[k].expect);
    }
    assert_non_null(strstr(cases[0].expect, "--hamaker"));
}

/* Inputs whose derived quantities leave the range of a double (d_c = inf
 * from A = 1e308, Bo = 0 from d = 1e308, Bo^alpha = inf): FS_EINVAL naming
 * the inputs and the range that keeps the results finite, for one diameter
 * and for a table (which then writes no file); extreme inputs whose results
 * are in range are computed exactly, not through an underflowing rho g a^2. */
static void test_overflow(void **state)
{
    (void)state;
    fs_hop_out o;
    fs_error e;
    struct {
        fs_hop_in in;
        const char *expect[2];
    } cases[] = {
        {{1e308, 2200, 4e-10, 1e-6, 0.79},
         {"--hamaker 1e+308, --density 2200, --gap 4e-10",
          "A/(rho a^2) is in [6.16e-299, 6.16e+301]"}},
        {{1e-19, 2200, 1e308, 1e-6, 0.79}, {"--gap 1e+308", "out of [1e-300, 1e+300]"}},
        {{1e-19, 1e-300, 1e-160, 1e-6, 0.79}, {"--density 1e-300", "d_c^2"}},
        {{1e-19, 2200, 4e-10, 1e308, 0.79}, {"--diameter 1e+308", "diameter must be in ["}},
        {{1e-19, 2200, 4e-10, 1e-300, 0.79}, {"--diameter 1e-300", "Bo = (d_c/d)^2"}},
        {{1e-19, 2200, 4e-10, 1e-100, 3}, {"--alpha 3", "must be at least"}},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        if (fs_hop_eval(&cases[k].in, &o, &e) != FS_EINVAL)
            fail_msg("case %zu accepted: d_c = %g, Bo = %g, h = %g", k, o.dc, o.bo, o.rel_height);
        for (int j = 0; j < 2; j++)
            if (!strstr(e.msg, cases[k].expect[j]))
                fail_msg("message '%s' lacks '%s'", e.msg, cases[k].expect[j]);
    }
    /* a = 1e-160: rho g a^2 underflows, d_c^2 = 7.3e295 m^2 does not */
    fs_hop_in in = {1e-19, 2200, 1e-160, 1e148, 0.79};
    assert_int_equal(fs_hop_eval(&in, &o, &e), FS_OK);
    double lk = -19 - log10(2 * 3.14159265358979323846 * 9.81 * 2200) + 320;
    assert_true(close_rel(log10(o.dc * o.dc), lk, 1e-13));
    assert_true(close_rel(o.bo, o.dc * o.dc / 1e148 / 1e148, 1e-13));
    /* the smallest and largest inputs that still give finite results */
    fs_hop_in lo = {1e-298, 1, 1, 1e-150, 0.79};
    assert_int_equal(fs_hop_eval(&lo, &o, &e), FS_OK);
    assert_true(isfinite(o.dc) && o.dc > 0 && isfinite(o.bo) && o.bo > 0);

    char dir[] = "/tmp/fs_test_hopper_XXXXXX";
    assert_non_null(mkdtemp(dir));
    char out[300], p[400];
    PATHF(out, "%s/t", dir);
    int plotted = 0;
    fs_hop_in ok = {1e-19, 2200, 4e-10, 1e-6, 0.79};
    assert_int_equal(fs_hop_table(&ok, 1e-6, 1e308, 5, out, &plotted, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "--diameter 1e+308"));
    PATHF(p, "%s/hopper.csv", out);
    assert_int_not_equal(access(p, F_OK), 0);
    PATHF(p, "rm -rf '%s'", dir);
    assert_int_equal(system(p), 0);
}

/* A table the OS refuses to store (here a file-size limit: EFBIG): FS_EIO
 * naming the file and the reason, and no part of the table left. */
static void test_write_error(void **state)
{
    (void)state;
    char dir[] = "/tmp/fs_test_hopper_XXXXXX";
    assert_non_null(mkdtemp(dir));
    fs_hop_in in = {1e-19, 2200, 4e-10, 1e-6, 0.79};
    struct rlimit old, lim;
    assert_int_equal(getrlimit(RLIMIT_FSIZE, &old), 0);
    void (*prev)(int) = signal(SIGXFSZ, SIG_IGN);
    lim = old;
    lim.rlim_cur = 1000;
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &lim), 0);
    int plotted = 0;
    fs_error e;
    setenv("FRAGSED_GNUPLOT", "none", 1);
    fs_status st = fs_hop_table(&in, 1e-8, 1e-2, 1000, dir, &plotted, &e);
    unsetenv("FRAGSED_GNUPLOT");
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &old), 0);
    signal(SIGXFSZ, prev);
    assert_int_equal(st, FS_EIO);
    if (!strstr(e.msg, "/hopper.csv: ") || !strstr(e.msg, strerror(EFBIG)))
        fail_msg("message '%s' lacks the file or the reason", e.msg);
    /* and nothing half-written: no table, no temporary file */
    const char *left[] = {"hopper.csv", "hopper.csv.tmp", "hopper.dat", "hopper.dat.tmp"};
    char p[400];
    for (size_t i = 0; i < sizeof left / sizeof left[0]; i++) {
        PATHF(p, "%s/%s", dir, left[i]);
        if (access(p, F_OK) == 0)
            fail_msg("%s left behind", left[i]);
    }
    char cmd[400];
    PATHF(cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
}

/* alpha from a report's summary.csv: offlattice3d preferred without --model,
 * the requested model with it, an error when none has a finite alpha. */
static void test_alpha_from_report(void **state)
{
    (void)state;
    char dir[] = "/tmp/fs_test_hopper_XXXXXX";
    assert_non_null(mkdtemp(dir));
    char p[256];
    PATHF(p, "%s/summary.csv", dir);
    FILE *f = fopen(p, "w");
    assert_non_null(f);
    fprintf(f, "model,variant,init,D,alpha,alpha_err\n"
               "lattice2d,standard,dense,2,0.41,0.01\n"
               "offlattice3d,standard,needle,3,0.80,0.03\n"
               "offlattice3d,standard,dense,3,0.78,0.02\n"
               "lattice3d,standard,dense,3,nan,nan\n");
    fclose(f);
    double a, ae;
    char src[4200];
    fs_error e;
    assert_int_equal(fs_hop_alpha_from_report(dir, NULL, &a, &ae, src, sizeof src, &e), FS_OK);
    assert_true(a == 0.78 && ae == 0.02);
    assert_non_null(strstr(src, "offlattice3d"));
    assert_int_equal(fs_hop_alpha_from_report(dir, "lattice2d", &a, &ae, src, sizeof src, &e),
                     FS_OK);
    assert_true(a == 0.41);
    assert_int_equal(fs_hop_alpha_from_report(dir, "lattice3d", &a, &ae, src, sizeof src, &e),
                     FS_EINVAL);
    assert_non_null(strstr(e.msg, "no row with a measured alpha"));
    assert_int_equal(fs_hop_alpha_from_report(dir, "marbles", &a, &ae, src, sizeof src, &e),
                     FS_EINVAL);
    assert_non_null(strstr(e.msg, "unknown model 'marbles'"));
    char missing[300];
    PATHF(missing, "%s/nothing", dir);
    assert_int_equal(fs_hop_alpha_from_report(missing, NULL, &a, &ae, src, sizeof src, &e),
                     FS_EINVAL);
    assert_non_null(strstr(e.msg, "--report"));

    /* the table: points log-spaced from d1 to d2, the plot script beside it */
    fs_hop_in in = {1e-19, 2000, 4e-10, 1e-6, 0.79};
    int plotted = -1;
    setenv("FRAGSED_GNUPLOT", "none", 1);
    assert_int_equal(fs_hop_table(&in, 1e-8, 1e-2, 7, dir, &plotted, &e), FS_OK);
    unsetenv("FRAGSED_GNUPLOT");
    assert_int_equal(plotted, 0);
    PATHF(p, "%s/hopper.csv", dir);
    f = fopen(p, "r");
    assert_non_null(f);
    char line[512];
    assert_non_null(fgets(line, sizeof line, f));
    assert_non_null(strstr(line, "d_m,bond_number,ell_m,ell_over_d,dc_m,rel_height"));
    int rows = 0;
    double d, bo, ell, eod, dc, rel, dfirst = 0, rlast = 0;
    while (fscanf(f, "%lf,%lf,%lf,%lf,%lf,%lf", &d, &bo, &ell, &eod, &dc, &rel) == 6) {
        if (rows == 0)
            dfirst = d;
        if (rows == 2)
            assert_true(close_rel(d, 1e-6, 1e-6) && close_rel(bo, 5.069925e6, 1e-5));
        rlast = rel;
        rows++;
    }
    fclose(f);
    assert_int_equal(rows, 7);
    assert_true(close_rel(dfirst, 1e-8, 1e-6));
    assert_true(rlast == 1.0);
    PATHF(p, "%s/hopper.gp", dir);
    assert_int_equal(access(p, R_OK), 0);
    assert_int_equal(fs_hop_table(&in, 1e-2, 1e-8, 7, dir, &plotted, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "0 < D1 < D2"));
    char cmd[400];
    PATHF(cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
}

/* The command: exit status 2 and a message naming the option for bad input;
 * 0 and the Bond number on stdout for good input.  Needs the binary. */
/* The cautions: a 10 nm powder (ell = 461 m, ell/d = 4.6e10) gets both of
 * ell; 1 mm (ell = 4.6 mm, ell/d = 4.6) none; alpha of a 2D model one more. */
static void test_cautions(void **state)
{
    (void)state;
    fs_hop_in in = {1e-19, 2200, 4e-10, 1e-8, 0.79};
    fs_hop_out o;
    fs_error e;
    char buf[4096];
    assert_int_equal(fs_hop_eval(&in, &o, &e), FS_OK);
    assert_true(close_rel(o.ell, 460.902, 1e-5));
    assert_int_equal(
        fs_hop_cautions(&in, &o, FS_HOP_ELL_MAX_DEFAULT, "offlattice3d", buf, sizeof buf), 2);
    assert_non_null(strstr(buf, "ell = 461 m is beyond the plausible range ell <= 0.01 m"));
    assert_non_null(strstr(buf, "ell/d = 4.61e+10 is beyond the ell/d <= 128"));
    /* a larger --ell-max lifts the first */
    assert_int_equal(fs_hop_cautions(&in, &o, 1000, NULL, buf, sizeof buf), 1);
    in.diameter = 1e-3;
    assert_int_equal(fs_hop_eval(&in, &o, &e), FS_OK);
    assert_true(o.ell < FS_HOP_ELL_MAX_DEFAULT && o.ell_over_d < FS_HOP_ELL_SIMULATED);
    assert_int_equal(fs_hop_cautions(&in, &o, FS_HOP_ELL_MAX_DEFAULT, "lattice3d", buf, sizeof buf),
                     0);
    assert_string_equal(buf, "");
    in.alpha = 0.33;
    assert_int_equal(
        fs_hop_cautions(&in, &o, FS_HOP_ELL_MAX_DEFAULT, "offlattice2d", buf, sizeof buf), 1);
    assert_non_null(strstr(buf, "from offlattice2d, a 2D model; a hopper is three-dimensional"));
    char m[64];
    assert_int_equal(fs_hop_source_model("r/summary.csv (model lattice2d, variant standard, init "
                                         "dense)",
                                         m, sizeof m),
                     1);
    assert_string_equal(m, "lattice2d");
    assert_int_equal(fs_hop_source_model("--alpha", m, sizeof m), 0);
}

static void test_command(void **state)
{
    (void)state;
#ifdef FS_BIN
    const char *bin = FS_BIN;
#else
    const char *bin = "../fragsed";
#endif
    if (access(bin, X_OK) != 0)
        skip();
    char cmd[1200];
    PATHF(
        cmd,
        "%s hopper --hamaker 1e-19 --density -5 --gap 4e-10 --diameter 1e-6 2>/tmp/fs_hop_err.txt",
        bin);
    int st = system(cmd);
    assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 2);
    FILE *f = fopen("/tmp/fs_hop_err.txt", "r");
    assert_non_null(f);
    char line[1024] = "";
    assert_non_null(fgets(line, sizeof line, f));
    fclose(f);
    assert_non_null(strstr(line, "--density"));
    assert_non_null(strstr(line, "> 0"));
    PATHF(cmd,
          "%s hopper --hamaker 1e-19 --density 2000 --gap 4e-10 --diameter 1e-6 > "
          "/tmp/fs_hop_out.txt",
          bin);
    st = system(cmd);
    assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);
    f = fopen("/tmp/fs_hop_out.txt", "r");
    assert_non_null(f);
    static char text[8192];
    size_t n = fread(text, 1, sizeof text - 1, f);
    text[n] = 0;
    fclose(f);
    assert_non_null(strstr(text, "Bond number Bo                 = 5.06992e+06"));
    /* d_c = inf and a denormal A: exit 2, the range named, nothing on stdout */
    const char *bad[][2] = {
        {"--hamaker 1e308 --diameter 1e-6", "A/(rho a^2) is in [6.16e-299, 6.16e+301]"},
        {"--hamaker 1e-308 --diameter 1e-6", "--hamaker must be a number, 0 or of magnitude in "
                                             "[2.22507e-308, 1.79769e+308]"},
        {"--hamaker 1e-19 --diameter 1e-6:1e308", "--diameter 1e+308"},
    };
    assert_int_equal(system("rm -rf /tmp/fs_hop_dir"), 0); /* a stale one would fool the check */
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        PATHF(cmd,
              "%s hopper --density 2200 --gap 4e-10 %s --out /tmp/fs_hop_dir "
              ">/tmp/fs_hop_out.txt 2>/tmp/fs_hop_err.txt",
              bin, bad[k][0]);
        st = system(cmd);
        assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 2);
        f = fopen("/tmp/fs_hop_err.txt", "r");
        assert_non_null(f);
        line[0] = 0;
        assert_non_null(fgets(line, sizeof line, f));
        fclose(f);
        if (!strstr(line, bad[k][1]))
            fail_msg("hopper %s: '%s' lacks '%s'", bad[k][0], line, bad[k][1]);
        struct stat sb;
        assert_int_equal(stat("/tmp/fs_hop_out.txt", &sb), 0);
        assert_int_equal(sb.st_size, 0);
        assert_int_not_equal(access("/tmp/fs_hop_dir", F_OK), 0);
    }
    unlink("/tmp/fs_hop_err.txt");
    unlink("/tmp/fs_hop_out.txt");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hand_calculation), cmocka_unit_test(test_ranges),
        cmocka_unit_test(test_overflow),         cmocka_unit_test(test_alpha_from_report),
        cmocka_unit_test(test_write_error),      cmocka_unit_test(test_command),
        cmocka_unit_test(test_cautions),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
