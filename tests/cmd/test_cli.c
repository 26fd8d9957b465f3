/* test_cli.c: the command's contract: every bad input gives a message that
 * names the parameter and what is allowed, exit status 2, and writes nothing;
 * --help lists every option with its default and range. */
#include "testcmd.h"

#include <sys/wait.h>

FS_CMD_GROUP("cli")


struct bad {
    const char *args;
    const char *must_say[3];
};

static void bad_inputs(void **st)
{
    (void)st;
    write_file("bad.conf", "L = 64\nell 8\n");
    write_file("unknown.conf", "L = 64\ncolour = blue\n");
    write_file("bad.xyz", "3\ncomment\nX 0.5 0.5 0.5\nX 0.5 0.5 0.5\nX 1.5 0.5 0.5\n");
    write_file("short.xyz", "2\ncomment\nX 0.5 0.5 0.5\n");
    write_file("offsite.xyz", "1\ncomment\nX 0.3 0.5 0.5\n");
    write_file("overlap.xyz", "2\ncomment\nX 1 1 0.5\nX 1.5 1 0.5\n");
    write_file("sunk.xyz", "1\ncomment\nX 1 1 0.2\n");
    {
        char path[512];
        snprintf(path, sizeof path, "%s/negdust", tmp);
        mkdir(path, 0777);
        write_file("negdust/fragments.csv", "m,count\n1,5\n2,-7\n");
    }
    const struct bad cases[] = {
        {"run --L 100 --ell 16 --out o", {"L must be a multiple of ell", "100", "16"}},
        {"run --N 0 --out o", {"N must be", "[1, ", "'0'"}},
        {"run --N -5 --out o", {"N must be", "[1, "}},
        {"run --L abc --out o", {"L must be an integer", "'abc'"}},
        {"run --model sphere4d --out o", {"model must be one of", "lattice3d", "sphere4d"}},
        {"run --colour blue --out o", {"unknown parameter 'colour'", "known:"}},
        {"run --ell 0 --out o", {"ell must be", "[1, "}},
        {"run --model lattice3d --L 1024 --ell 512 --out o", {"ell must be in [1, 256]"}},
        {"run --cycles -1 --out o", {"cycles must be"}},
        {"run --seed -3 --out o", {"seed must be", "[0, "}},
        {"run --steady-from 50 --cycles 10 --out o", {"steady-from", "cycles"}},
        {"run --config missing.conf --out o", {"config", "missing.conf"}},
        {"run --config bad.conf --out o", {"bad.conf:2", "key = value"}},
        {"run --config unknown.conf --out o", {"unknown.conf:2", "colour"}},
        {"run --model lattice3d --init bad.xyz --L 8 --ell 4 --out o",
         {"init", "double occupancy"}},
        {"run --model lattice3d --init short.xyz --L 8 --ell 4 --out o", {"init", "short.xyz:4"}},
        {"run --model lattice3d --init offsite.xyz --L 8 --ell 4 --out o",
         {"init", "integer + 0.5"}},
        {"run --model lattice3d --init nothere.xyz --L 8 --ell 4 --out o", {"init", "nothere.xyz"}},
        {"run --model offlattice3d --init overlap.xyz --L 8 --ell 4 --out o",
         {"init", "overlap", "0.5"}},
        {"run --model offlattice3d --init sunk.xyz --L 8 --ell 4 --out o", {"init", "1/2 <= z"}},
        {"run --model offlattice3d --L 4 --ell 4 --out o", {"L must be at least 2 ell"}},
        {"run --model offlattice3d --dphi 5 --out o",
         {"dphi must be a number in [1e-06, 1]", "'5'"}},
        {"run --model offlattice3d --eps-c abc --out o", {"eps-c must be a number", "'abc'"}},
        {"run --model lattice3d --dust-free --dust-from negdust --out o",
         {"dust-from", "malformed"}},
        {"run --model offlattice3d --ell 128 --L 256 --out o", {"ell must be in [1, 64]"}},
        {"run --model lattice3d --dust-warmup 50 --cycles 10 --out o", {"dust-warmup", "cycles"}},
        {"run --model lattice3d --dust-free --dust-from nowhere --out o", {"dust-from", "nowhere"}},
        {"run --resume nowhere", {"resume", "nowhere"}},
        {"run stray --out o", {"unexpected argument 'stray'"}},
        {"run --out", {"--out needs a value"}},
        {"frobnicate", {"unknown command 'frobnicate'"}},
    };
    char out[65536];
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        int code = fragsed(cases[i].args, out, sizeof out);
        if (code != 2)
            fail_msg("'%s': exit %d, expected 2; output: %s", cases[i].args, code, out);
        for (int k = 0; k < 3 && cases[i].must_say[k]; k++)
            if (!strstr(out, cases[i].must_say[k]))
                fail_msg("'%s': message lacks '%s': %s", cases[i].args, cases[i].must_say[k], out);
        if (exists("o"))
            fail_msg("'%s' wrote the output directory", cases[i].args);
    }
}

static void output_directory_rules(void **st)
{
    (void)st;
    char out[65536];
    const char *small = "--model lattice3d --L 16 --ell 4 --N 500 --cycles 3 --quiet";
    char args[8192];
    /* An existing non-empty directory that is not a run is refused. */
    assert_int_equal(system("true"), 0);
    char path[512];
    snprintf(path, sizeof path, "%s/full", tmp);
    mkdir(path, 0777);
    write_file("full/notes.txt", "mine\n");
    snprintf(args, sizeof args, "run %s --out full", small);
    assert_int_equal(fragsed(args, out, sizeof out), 2);
    assert_non_null(strstr(out, "not empty"));
    assert_false(exists("full/params"));
    /* An empty directory is used. */
    snprintf(path, sizeof path, "%s/empty", tmp);
    mkdir(path, 0777);
    snprintf(args, sizeof args, "run %s --out empty", small);
    assert_int_equal(fragsed(args, out, sizeof out), 0);
    assert_true(exists("empty/packing.xyz"));
    /* A directory that holds a run is refused, with a hint to resume it. */
    assert_int_equal(fragsed(args, out, sizeof out), 2);
    assert_non_null(strstr(out, "--resume"));
    /* A damaged checkpoint is refused on resume. */
    snprintf(path, sizeof path, "%s/empty/checkpoint", tmp);
    FILE *f = fopen(path, "r+b");
    assert_non_null(f);
    fseek(f, 40, SEEK_SET);
    int c = fgetc(f);
    fseek(f, 40, SEEK_SET);
    fputc(c ^ 0x5a, f);
    fclose(f);
    assert_int_equal(fragsed("run --resume empty", out, sizeof out), 2);
    assert_non_null(strstr(out, "damaged"));
    /* --resume with result parameters is refused; --threads 0 (all cores) is not. */
    assert_int_equal(fragsed("run --resume empty --L 32", out, sizeof out), 2);
    assert_non_null(strstr(out, "only --threads and --check"));
    /* An --out too long for the files inside it is refused before anything is made. */
    char longdir[4200];
    memset(longdir, 'd', 4090);
    longdir[4090] = 0;
    snprintf(args, sizeof args, "run %s --out %s", small, longdir);
    assert_int_equal(fragsed(args, out, sizeof out), 2);
    assert_non_null(strstr(out, "out must be a path of at most"));
    assert_false(exists(longdir));
}

static void check_from_an_init_file(void **st)
{
    (void)st;
    /* --check counts the particles against the file's N, not the --N default */
    char out[65536];
    const char *models[2][2] = {{"lattice3d", "--L 16 --ell 4 --N 3000"},
                                {"offlattice3d", "--L 8 --ell 4 --N 400"}};
    for (int k = 0; k < 2; k++) {
        char args[512];
        snprintf(args, sizeof args, "run --model %s %s --cycles 2 --quiet --out src%d",
                 models[k][0], models[k][1], k);
        assert_int_equal(fragsed(args, out, sizeof out), 0);
        snprintf(args, sizeof args,
                 "run --model %s %s --init src%d/packing.xyz --cycles 3 --check --quiet "
                 "--out fromfile%d",
                 models[k][0], models[k][1], k, k);
        if (fragsed(args, out, sizeof out) != 0)
            fail_msg("%s: %s", args, out);
    }
}

static void config_and_flags(void **st)
{
    (void)st;
    char out[65536];
    write_file("job.conf", "# a job\nmodel = lattice2d\nL = 32\nell = 8\nN = 300\n"
                           "cycles = 4\nseed = 9\n");
    /* The flag wins over the file. */
    assert_int_equal(fragsed("run --config job.conf --seed 10 --quiet --out cj", out, sizeof out),
                     0);
    char path[512];
    snprintf(path, sizeof path, "%s/cj/params", tmp);
    char *t = fs_test_slurp(path, NULL);
    assert_non_null(strstr(t, "model = lattice2d\n"));
    assert_non_null(strstr(t, "L = 32\n"));
    assert_non_null(strstr(t, "seed = 10\n"));
    free(t);
    /* The params file of a run is itself a config that reruns the job. */
    assert_int_equal(fragsed("run --config cj/params --out cj2 --quiet", out, sizeof out), 0);
    char a[512], b[512];
    snprintf(a, sizeof a, "%s/cj/packing.xyz", tmp);
    snprintf(b, sizeof b, "%s/cj2/packing.xyz", tmp);
    assert_true(fs_test_same_file(a, b));
    /* The summary names h, phi, fragments and the output place. */
    assert_non_null(strstr(out, "filling height h"));
    assert_non_null(strstr(out, "solid fraction phi"));
    assert_non_null(strstr(out, "fragments per cycle"));
    assert_non_null(strstr(out, "cj2/"));
}

static void help_lists_every_option(void **st)
{
    (void)st;
    char out[65536];
    assert_int_equal(fragsed("run --help", out, sizeof out), 0);
    const char *keys[] = {
        "--model",      "--L ",     "--ell",         "--N ",          "--cycles",
        "--seed",       "--init",   "--knife-shift", "--steady-from", "--checkpoint-every",
        "--threads",    "--check",  "--out",         "--config",      "--resume",
        "--save-every", "--save-at"};
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++)
        if (!strstr(out, keys[i]))
            fail_msg("run --help lacks %s", keys[i]);
    /* each parameter line is followed by its default and allowed range */
    int n = 0;
    for (const char *p = out; (p = strstr(p, ", allowed ")); p++)
        n++;
    assert_int_equal(n, 22);
    assert_int_equal(fragsed("--help", out, sizeof out), 0);
    assert_non_null(strstr(out, "run"));
}

static void check_mode_runs_clean(void **st)
{
    (void)st;
    char out[65536];
    assert_int_equal(
        fragsed("run --model lattice3d --L 32 --ell 8 --N 5000 --cycles 12 --check --knife-shift "
                "--quiet --out ck",
                out, sizeof out),
        0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(bad_inputs),
        cmocka_unit_test(output_directory_rules),
        cmocka_unit_test(config_and_flags),
        cmocka_unit_test(help_lists_every_option),
        cmocka_unit_test(check_mode_runs_clean),
        cmocka_unit_test(check_from_an_init_file),
    };
    return cmocka_run_group_tests(tests, cmd_setup, cmd_teardown);
}
