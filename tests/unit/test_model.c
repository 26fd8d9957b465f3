/* test_model.c: the model table's public lookup: every model's facts, an
 * unknown name as FS_EINVAL naming the models, the contact rule formatted
 * from the run's eps-c (and recorded so in DIR/params), and analyze refusing a
 * run whose params names an unknown model (exit 2 and a message, no NaN). */
#include "testutil.h"

#include "fragsed.h"

#include <sys/wait.h>

/* M_PI is not in C17; the volumes of docs/model.md §10. */
#define PI 3.14159265358979323846

static const char *fragsed_bin(void)
{
    const char *bin = getenv("FS_TEST_FRAGSED");
#ifdef FS_BIN
    if (!bin || !*bin)
        bin = FS_BIN;
#endif
    return bin && *bin && access(bin, X_OK) == 0 ? bin : NULL;
}

static void every_model(void **st)
{
    (void)st;
    const struct {
        const char *name;
        int dim, lattice;
        double v;
    } want[] = {
        {"lattice3d", 3, 1, 1.0},
        {"lattice2d", 2, 1, 1.0},
        {"offlattice3d", 3, 0, PI / 6},
        {"offlattice2d", 2, 0, PI / 4},
    };
    const size_t n = sizeof want / sizeof want[0];
    assert_int_equal(fs_model_count(), n);
    for (size_t i = 0; i < n; i++) {
        fs_model_info m;
        fs_error e;
        assert_int_equal(fs_model_info_get(want[i].name, &m, &e), FS_OK);
        assert_string_equal(m.name, want[i].name);
        assert_int_equal(m.dim, want[i].dim);
        assert_int_equal(m.lattice, want[i].lattice);
        assert_true(m.particle_volume == want[i].v); /* the same double, not just close */
        assert_true(m.rotation && *m.rotation && m.settle && *m.settle);
        /* by index: the table's order */
        const fs_model_info *at = fs_model_info_at(i);
        assert_non_null(at);
        assert_string_equal(at->name, want[i].name);
    }
    assert_null(fs_model_info_at(n));
}

static void unknown_model(void **st)
{
    (void)st;
    fs_model_info m;
    fs_error e;
    assert_int_equal(fs_model_info_get("marbles", &m, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "marbles"));
    for (size_t i = 0; i < fs_model_count(); i++)
        if (!strstr(e.msg, fs_model_info_at(i)->name))
            fail_msg("'%s' does not name model %s", e.msg, fs_model_info_at(i)->name);
    assert_int_equal(fs_model_info_get("", &m, &e), FS_EINVAL);
}

static void contact_rule(void **st)
{
    (void)st;
    fs_params p;
    fs_params_default(&p);
    fs_model_info m;
    fs_error e;
    char buf[256];
    assert_int_equal(fs_model_info_get("offlattice3d", &m, &e), FS_OK);
    /* the default is today's text, byte for byte */
    fs_model_contact_rule(&m, &p, buf, sizeof buf);
    assert_string_equal(buf, "centre distance <= 1 + 1e-8, periodic in x and y");
    const struct {
        double eps;
        const char *text;
    } cases[] = {{1e-6, "1e-6"},
                 {2.5e-7, "2.5e-7"},
                 {1e-12, "1e-12"},
                 {1e-3, "0.001"},
                 {1.25e-5, "1.25e-5"}};
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        p.eps_c = cases[i].eps;
        char expect[128];
        snprintf(expect, sizeof expect, "centre distance <= 1 + %s, periodic in x and y",
                 cases[i].text);
        size_t len = fs_model_contact_rule(&m, &p, buf, sizeof buf);
        assert_string_equal(buf, expect);
        assert_int_equal(len, strlen(expect));
    }
    /* truncated like snprintf: the length of the whole text comes back */
    p.eps_c = 1e-6;
    assert_int_equal(fs_model_contact_rule(&m, &p, buf, 10),
                     strlen("centre distance <= 1 + 1e-6, periodic in x and y"));
    assert_int_equal(strlen(buf), 9);
    assert_int_equal(fs_model_info_get("offlattice2d", &m, &e), FS_OK);
    fs_model_contact_rule(&m, &p, buf, sizeof buf);
    assert_string_equal(buf, "centre distance <= 1 + 1e-6, periodic in x");
    /* a lattice bond does not depend on eps-c */
    assert_int_equal(fs_model_info_get("lattice3d", &m, &e), FS_OK);
    fs_model_contact_rule(&m, &p, buf, sizeof buf);
    assert_string_equal(buf, "nearest-neighbour sites (6 in 3D), periodic in x and y");
}

/* The line of DIR/params that starts with prefix, without its newline. */
static void params_line(const char *dir, const char *prefix, char *out, size_t n)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/params", dir);
    char *text = fs_test_slurp(path, NULL);
    assert_non_null(text);
    char *at = strstr(text, prefix);
    if (!at)
        fail_msg("%s has no line '%s'", path, prefix);
    size_t len = strcspn(at, "\n");
    snprintf(out, n, "%.*s", (int)len, at);
    free(text);
}

/* `fragsed run --eps-c 1e-6` records the tolerance it ran with. */
static void params_records_eps_c(void **st)
{
    (void)st;
    const char *bin = fragsed_bin();
    if (!bin)
        skip();
    char root[256], cmd[9000], line[512];
    fs_test_tmpdir(root, sizeof root, "model");
    snprintf(cmd, sizeof cmd,
             "%s run --quiet --threads 1 --model offlattice2d --L 16 --ell 4 "
             "--N 40 --cycles 1 --eps-c 1e-6 --out %s/eps > /dev/null",
             bin, root);
    assert_int_equal(system(cmd), 0);
    snprintf(cmd, sizeof cmd, "%s/eps", root);
    params_line(cmd, "# model-contact = ", line, sizeof line);
    assert_string_equal(line, "# model-contact = centre distance <= 1 + 1e-6, periodic in x");
    snprintf(cmd, sizeof cmd,
             "%s run --quiet --threads 1 --model offlattice3d --L 8 --ell 4 "
             "--N 40 --cycles 1 --out %s/default > /dev/null",
             bin, root);
    assert_int_equal(system(cmd), 0);
    snprintf(cmd, sizeof cmd, "%s/default", root);
    params_line(cmd, "# model-contact = ", line, sizeof line);
    assert_string_equal(line, "# model-contact = centre distance <= 1 + 1e-8, periodic in x and y");
    fs_test_rmrf(root);
}

/* A run directory whose params names a model the table does not know:
 * analyze exits 2 with a message naming it, and prints no NaN. */
static void analyze_unknown_model(void **st)
{
    (void)st;
    const char *bin = fragsed_bin();
    if (!bin)
        skip();
    char cmd[9000];
    snprintf(cmd, sizeof cmd, "%s analyze --help > /dev/null 2>&1", bin);
    if (system(cmd) != 0)
        skip(); /* built without the analysis */
    char root[256], run[300], path[400];
    fs_test_tmpdir(root, sizeof root, "model");
    snprintf(run, sizeof run, "%s/runs/r1", root);
    snprintf(cmd, sizeof cmd,
             "mkdir -p %s/runs && %s run --quiet --threads 1 --model lattice2d "
             "--L 16 --ell 4 --N 200 --cycles 6 --out %s > /dev/null",
             root, bin, run);
    assert_int_equal(system(cmd), 0);
    snprintf(path, sizeof path, "%s/params", run);
    char *text = fs_test_slurp(path, NULL);
    assert_non_null(text);
    char *at = strstr(text, "model = lattice2d\n");
    assert_non_null(at);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "%.*smodel = marbles\n%s", (int)(at - text), text,
            at + strlen("model = lattice2d\n"));
    fclose(f);
    free(text);
    snprintf(cmd, sizeof cmd,
             "%s analyze %s/runs --out %s/report --no-gnuplot --no-snapshots "
             "--quiet > %s/out.txt 2> %s/err.txt",
             bin, root, root, root, root);
    int rc = system(cmd);
    assert_true(WIFEXITED(rc));
    assert_int_equal(WEXITSTATUS(rc), 2);
    snprintf(path, sizeof path, "%s/err.txt", root);
    char *err = fs_test_slurp(path, NULL);
    assert_non_null(err);
    if (!strstr(err, "unknown model 'marbles'") || !strstr(err, "lattice2d"))
        fail_msg("analyze's message lacks the model: %s", err);
    snprintf(path, sizeof path, "%s/out.txt", root);
    char *out = fs_test_slurp(path, NULL);
    assert_non_null(out);
    assert_null(strstr(err, "nan"));
    assert_null(strstr(out, "nan"));
    free(err);
    free(out);
    fs_test_rmrf(root);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_model),           cmocka_unit_test(unknown_model),
        cmocka_unit_test(contact_rule),          cmocka_unit_test(params_records_eps_c),
        cmocka_unit_test(analyze_unknown_model),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
