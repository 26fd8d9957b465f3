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
    assert_int_equal(n, 23);
    assert_int_equal(fragsed("--help", out, sizeof out), 0);
    assert_non_null(strstr(out, "run"));
}

/* A packing file as this test reads it (not with the library's reader): the
 * Properties declaration, the rows' x y z and their integer columns. */
struct pfile {
    char props[256];
    long n;
    double *xyz;
    long *col[3]; /* the integer columns in order (at most three) */
    int nint;
};

static void pfile_read(const char *name, struct pfile *p)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", tmp, name);
    char *t = fs_test_slurp(path, NULL);
    assert_non_null(t);
    memset(p, 0, sizeof *p);
    char *line = strchr(t, '\n') + 1, *pr = strstr(line, "Properties=");
    assert_non_null(pr);
    sscanf(pr + 11, "%255s", p->props);
    p->n = atol(t);
    int ncols = 0, radius = strstr(p->props, "radius:R:1") != NULL;
    for (const char *q = p->props; (q = strstr(q, ":I:1")); q++)
        p->nint++;
    ncols = 4 + radius + p->nint;
    p->xyz = malloc(3 * (size_t)p->n * sizeof *p->xyz);
    for (int k = 0; k < p->nint; k++)
        p->col[k] = malloc((size_t)p->n * sizeof **p->col);
    char *r = strchr(line, '\n') + 1;
    for (long i = 0; i < p->n; i++) {
        char *save = NULL, *nl = strchr(r, '\n');
        *nl = 0;
        char *tok = strtok_r(r, " ", &save);
        for (int c = 0; c < ncols; c++, tok = strtok_r(NULL, " ", &save)) {
            assert_non_null(tok);
            if (c >= 1 && c <= 3)
                p->xyz[3 * i + c - 1] = strtod(tok, NULL);
            if (c >= 4 + radius)
                p->col[c - 4 - radius][i] = atol(tok);
        }
        assert_null(tok);
        r = nl + 1;
    }
    free(t);
}

static void pfile_free(struct pfile *p)
{
    free(p->xyz);
    for (int k = 0; k < p->nint; k++)
        free(p->col[k]);
}

/* Field f (1-based) of row t (0-based, after the header) of a run's cycles.csv. */
static double cycles_field(const char *dir, int t, int f)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s/cycles.csv", tmp, dir);
    char *text = fs_test_slurp(path, NULL), *p = text;
    for (int k = 0; k <= t; k++)
        p = strchr(p, '\n') + 1;
    for (int k = 1; k < f; k++)
        p = strchr(p, ',') + 1;
    double v = strtod(p, NULL);
    free(text);
    return v;
}

/* The fragment column: ids 0 .. F-1 by first appearance, F = the row's
 * fragment count and N / F its mean mass; the cycle column: cycle (all rows). */
static void check_columns(const struct pfile *p, const char *dir, int t, long cycle)
{
    long next = 0;
    for (long i = 0; i < p->n; i++) {
        if (p->col[0][i] == next)
            next++;
        else if (p->col[0][i] < 0 || p->col[0][i] > next)
            fail_msg("%s row %d: particle %ld has fragment %ld, the next new id is %ld", dir, t, i,
                     p->col[0][i], next);
        if (p->col[1][i] != cycle)
            fail_msg("%s: particle %ld has cycle %ld, expected %ld", dir, i, p->col[1][i], cycle);
    }
    assert_int_equal(next, (long)cycles_field(dir, t, 4));
    assert_float_equal((double)p->n / (double)next, cycles_field(dir, t, 5), 1e-9);
}

static void says(const char *args, int code, const char *const *want);

/* --init FILE: a file whose Lattice= gives another horizontal period than L is
 * refused (its packing is periodic in its own period); a matching one runs. */
static void init_file_period(void **st)
{
    (void)st;
    char out[65536];
    assert_int_equal(fragsed("deposit --count 30 --L 30 --seed 4 --out dep30", out, sizeof out), 0);
    const char *off[] = {"init: dep30/packing.xyz:2", "horizontal period 30 along x, but L = 32",
                         "run it with L = 30", NULL};
    says("run --model offlattice3d --L 32 --ell 8 --init dep30/packing.xyz --cycles 1 --out o", 2,
         off);
    assert_false(exists("o"));
    assert_int_equal(fragsed("run --model offlattice3d --L 30 --ell 5 --init dep30/packing.xyz "
                             "--cycles 1 --quiet --out m30",
                             out, sizeof out),
                     0);
    assert_true(exists("m30/packing.xyz"));
    /* the lattice: 3D (x and y), 2D (x only: pbc="T F F") */
    assert_int_equal(fragsed("run --model lattice3d --L 16 --ell 4 --N 400 --cycles 1 --quiet "
                             "--out lat16",
                             out, sizeof out),
                     0);
    const char *lat[] = {"init: lat16/packing.xyz:2", "period 16 along x, but L = 32", NULL};
    says("run --model lattice3d --L 32 --ell 4 --init lat16/packing.xyz --cycles 1 --out o", 2,
         lat);
    assert_false(exists("o"));
    write_file("y8.xyz", "1\nLattice=\"16 0 0 0 8 0 0 0 1\" pbc=\"T T F\"\nX 0.5 0.5 0.5\n");
    const char *y[] = {"init: y8.xyz:2", "period 8 along y, but L = 16", NULL};
    says("run --model lattice3d --L 16 --ell 4 --init y8.xyz --cycles 1 --out o", 2, y);
    write_file("flat.xyz", "2\nLattice=\"12 0 0 0 1 0 0 0 1\" pbc=\"T F F\"\nX 0.5 0 0.5\n"
                           "X 1.5 0 0.5\n");
    assert_int_equal(fragsed("run --model lattice2d --L 12 --ell 4 --init flat.xyz --cycles 1 "
                             "--quiet --out flat12",
                             out, sizeof out),
                     0);
    const char *flat[] = {"period 12 along x, but L = 16", NULL};
    says("run --model lattice2d --L 16 --ell 4 --init flat.xyz --cycles 1 --out o", 2, flat);
    /* a file that states no period (no Lattice=) is taken as it is */
    write_file("noperiod.xyz", "2\ncomment\nX 0.5 0.5 0.5\nX 1.5 0.5 0.5\n");
    assert_int_equal(fragsed("run --model lattice3d --L 8 --ell 4 --init noperiod.xyz --cycles 1 "
                             "--quiet --out np8",
                             out, sizeof out),
                     0);
    assert_false(exists("o"));
}

static void packing_columns(void **st)
{
    (void)st;
    char out[65536];
    const char *runs[][3] = {{"lattice3d --L 16 --ell 4 --N 3000 --knife-shift 1",
                              "species:S:1:pos:R:3:fragment:I:1:cycle:I:1", "cl"},
                             {"offlattice2d --L 24 --ell 4 --N 500 --dust-free 1",
                              "species:S:1:pos:R:3:radius:R:1:fragment:I:1:cycle:I:1", "co"}};
    for (int k = 0; k < 2; k++) {
        char args[512];
        snprintf(args, sizeof args, "run --model %s --cycles 5 --seed 3 --quiet --out %s",
                 runs[k][0], runs[k][2]);
        assert_int_equal(fragsed(args, out, sizeof out), 0);
        struct pfile p0, p;
        snprintf(args, sizeof args, "%s/packing-0.xyz", runs[k][2]);
        pfile_read(args, &p0);
        snprintf(args, sizeof args, "%s/packing.xyz", runs[k][2]);
        pfile_read(args, &p);
        assert_string_equal(p.props, runs[k][1]);
        assert_string_equal(p0.props, runs[k][1]);
        check_columns(&p0, runs[k][2], 0, -1); /* the initial packing: no cycle placed it */
        check_columns(&p, runs[k][2], 5, 5);
        pfile_free(&p0);
        pfile_free(&p);
        /* A packing with the columns is read back as --init and by render. */
        snprintf(args, sizeof args,
                 "run --model %s --cycles 1 --init %s/packing.xyz --quiet --out %s-again",
                 runs[k][0], runs[k][2], runs[k][2]);
        if (fragsed(args, out, sizeof out) != 0)
            fail_msg("%s: %s", args, out);
#ifdef FS_HAVE_ANALYSIS
        snprintf(args, sizeof args, "render %s/packing.xyz --out %s.png", runs[k][2], runs[k][2]);
        if (fragsed(args, out, sizeof out) != 0)
            fail_msg("%s: %s", args, out);
#endif
    }
    /* deposit: the cluster column numbers the copies, 13 spheres each (hexapod:3). */
    assert_int_equal(
        fragsed("deposit --shape hexapod:3 --count 40 --L 20 --seed 2 --out dc", out, sizeof out),
        0);
    struct pfile d;
    pfile_read("dc/packing.xyz", &d);
    assert_string_equal(d.props, "species:S:1:pos:R:3:radius:R:1:cluster:I:1");
    assert_int_equal(d.n, 40 * 13);
    for (long i = 0; i < d.n; i++)
        assert_int_equal(d.col[0][i], i / 13);
    pfile_free(&d);
    /* A cluster file with an integer column is still a cluster file. */
    write_file("pair.xyz", "2\nProperties=species:S:1:pos:R:3:cluster:I:1\nX 0 0 0 7\nX 1 0 0 7\n");
    assert_int_equal(fragsed("deposit --shape pair.xyz --count 5 --L 10 --out dp", out, sizeof out),
                     0);
    assert_non_null(strstr(out, "spheres_per_cluster = 2"));
}

/* --vtk 1: packing.vtp beside packing.xyz, the same points and columns. */
static void vtk_output(void **st)
{
    (void)st;
    char out[65536];
    assert_int_equal(fragsed("run --model offlattice3d --L 8 --ell 4 --N 300 --cycles 3 --vtk 1 "
                             "--quiet --out vt",
                             out, sizeof out),
                     0);
    assert_int_equal(
        fragsed("deposit --shape sphere --count 50 --L 10 --vtk 1 --out vd", out, sizeof out), 0);
    const char *dirs[] = {"vt", "vd"};
    for (int k = 0; k < 2; k++) {
        char path[512];
        struct pfile p;
        snprintf(path, sizeof path, "%s/packing.xyz", dirs[k]);
        pfile_read(path, &p);
        snprintf(path, sizeof path, "%s/%s/packing.vtp", tmp, dirs[k]);
        char *v = fs_test_slurp(path, NULL);
        assert_non_null(v);
        assert_non_null(strstr(v, "<VTKFile type=\"PolyData\""));
        long np = -1, nv = -1;
        assert_int_equal(sscanf(strstr(v, "NumberOfPoints="),
                                "NumberOfPoints=\"%ld\" NumberOfVerts=\"%ld\"", &np, &nv),
                         2);
        assert_int_equal(np, p.n);
        assert_int_equal(nv, p.n);
        /* the first point: the first row of packing.xyz, exactly */
        const char *pts = strchr(strstr(v, "NumberOfComponents=\"3\""), '\n') + 1;
        double x, y, z;
        assert_int_equal(sscanf(pts, "%lf %lf %lf", &x, &y, &z), 3);
        assert_true(x == p.xyz[0] && y == p.xyz[1] && z == p.xyz[2]);
        /* radius: n values 0.5; the integer columns: the values of packing.xyz */
        const char *names[] = {"radius", k ? "cluster" : "fragment", k ? NULL : "cycle"};
        for (int a = 0; a < 3 && names[a]; a++) {
            char tag[64];
            snprintf(tag, sizeof tag, "Name=\"%s\"", names[a]);
            const char *q = strstr(v, tag);
            if (!q)
                fail_msg("%s/packing.vtp has no %s array", dirs[k], names[a]);
            q = strchr(q, '\n') + 1;
            for (long i = 0; i < p.n; i++) {
                char *end;
                double val = strtod(q, &end);
                assert_true(end != q);
                if (a == 0)
                    assert_true(val == 0.5);
                else
                    assert_true(val == (double)p.col[a - 1][i]);
                q = end;
            }
            while (*q == ' ' || *q == '\n')
                q++;
            assert_true(!strncmp(q, "</DataArray>", 12));
        }
        free(v);
        pfile_free(&p);
    }
    assert_false(exists("vt/packing.vtp.tmp"));
    /* well-formed XML of the PolyData layout (when python3 is there to say so) */
    if (system("command -v python3 >/dev/null 2>&1") == 0) {
        write_file("vtp.py",
                   "import sys, xml.etree.ElementTree as E\n"
                   "p = E.parse(sys.argv[1]).getroot().find('PolyData/Piece')\n"
                   "n = int(p.get('NumberOfPoints'))\n"
                   "a = p.find('Points/DataArray').text.split()\n"
                   "names = [d.get('Name') for d in p.find('PointData')]\n"
                   "c = p.find('Verts/DataArray[@Name=\"offsets\"]').text.split()\n"
                   "assert len(a) == 3 * n and len(c) == n and int(c[-1]) == n, 'counts'\n"
                   "print(' '.join(names))\n");
        char cmd[1024], names[256] = "";
        snprintf(cmd, sizeof cmd, "cd '%s' && python3 vtp.py vt/packing.vtp", tmp);
        FILE *p = popen(cmd, "r");
        assert_non_null(p);
        if (!fgets(names, sizeof names, p))
            names[0] = 0;
        assert_int_equal(pclose(p), 0);
        assert_string_equal(names, "radius fragment cycle\n");
    }
    /* without --vtk: none */
    assert_false(exists("co/packing.vtp"));
}

/* out must say every text of want (NULL-terminated) after running args with status code. */
static void says(const char *args, int code, const char *const *want)
{
    char out[65536];
    int got = fragsed(args, out, sizeof out);
    if (got != code)
        fail_msg("'%s': exit %d, expected %d: %s", args, got, code, out);
    for (; *want; want++)
        if (!strstr(out, *want))
            fail_msg("'%s': output lacks '%s': %s", args, *want, out);
}

/* --out makes missing parents (run, deposit, sweep: the README's commands). */
static void out_makes_parents(void **st)
{
    (void)st;
    char out[65536];
    assert_int_equal(fragsed("run --model lattice2d --L 32 --ell 8 --N 300 --cycles 2 --quiet "
                             "--out runs/deep/l8",
                             out, sizeof out),
                     0);
    assert_true(exists("runs/deep/l8/packing.xyz"));
    assert_int_equal(fragsed("deposit --count 20 --L 10 --out deps/d1", out, sizeof out), 0);
    assert_true(exists("deps/d1/packing.xyz"));
    write_file("s.sweep", "model = lattice2d\nL = 32\nell = 4,8\nN = 200\ncycles = 2\n");
    if (fragsed("sweep s.sweep --out sweeps/s1 --jobs 1", out, sizeof out) != 0)
        fail_msg("sweep: %s", out);
    assert_true(exists("sweeps/s1"));
    /* a parent that is a file: refused, nothing made */
    write_file("plain", "x\n");
    const char *nd[] = {"Not a directory", NULL};
    says("run --model lattice2d --L 32 --ell 8 --out plain/sub", 2, nd);
    says("deposit --count 2 --L 10 --out plain/sub", 2, nd);
    /* a failed run removes the parents it made */
    const char *init[] = {"init", NULL};
    says("run --model lattice3d --init missing.xyz --out made/for/nothing", 2, init);
    assert_false(exists("made"));
#ifdef FS_HAVE_ANALYSIS
    /* render and analyze make the missing parents of their --out too */
    assert_int_equal(
        fragsed("render runs/deep/l8/packing.xyz --out figs/deep/l8.png", out, sizeof out), 0);
    assert_true(exists("figs/deep/l8.png"));
    if (fragsed("analyze runs/deep --no-gnuplot --no-snapshots --quiet --out reports/deep/r1", out,
                sizeof out) != 0)
        fail_msg("analyze: %s", out);
    assert_true(exists("reports/deep/r1/report.md"));
    says("render runs/deep/l8/packing.xyz --out plain/sub/x.png", 2, nd);
    /* an image that cannot be written (the name is a directory) leaves no parent behind */
    assert_int_equal(fragsed("render runs/deep/l8/packing.xyz --out made/sub/", out, sizeof out),
                     3);
    assert_false(exists("made"));
#endif
}

/* Integers in exact scientific notation; the rule is in the message. */
static void integers_in_scientific_notation(void **st)
{
    (void)st;
    char out[65536];
    assert_int_equal(
        fragsed("run --model lattice2d --L 32 --ell 8 --N 2.5e3 --cycles 1e0 --seed 1E1 --quiet "
                "--out sci",
                out, sizeof out),
        0);
    char path[512];
    snprintf(path, sizeof path, "%s/sci/params", tmp);
    char *t = fs_test_slurp(path, NULL);
    assert_non_null(strstr(t, "N = 2500\n"));
    assert_non_null(strstr(t, "cycles = 1\n"));
    assert_non_null(strstr(t, "seed = 10\n"));
    free(t);
    const char *bad[] = {"1.5e0", "1e-3", "2.5e0"};
    for (int k = 0; k < 3; k++) {
        char args[256];
        snprintf(args, sizeof args, "run --model lattice2d --L 32 --ell 8 --N %s --out o", bad[k]);
        const char *want[] = {"--N must be an integer in [1, 1000000000]", bad[k],
                              "exact integer, as 1e6 or 2.5e3", NULL};
        says(args, 2, want);
    }
    /* 1e10 is an exact integer, only out of range: the message says the range
     * and not the rule, which 1e10 obeys */
    const char *range[] = {"--N must be an integer in [1, 1000000000], got '1e10'", NULL};
    says("run --model lattice2d --L 32 --ell 8 --N 1e10 --out o", 2, range);
    assert_int_equal(
        fragsed("run --model lattice2d --L 32 --ell 8 --N 1e10 --out o", out, sizeof out), 2);
    assert_null(strstr(out, "exact integer"));
    assert_false(exists("o"));
}

/* Unknown flags, keys and values: a suggestion from the tables. */
static void did_you_mean(void **st)
{
    (void)st;
    write_file("typo.conf", "model = lattice2d\nseeed = 3\n");
    const struct {
        const char *args, *want[3];
    } cases[] = {
        {"run --modle lattice3d --out o", {"'modle'", "did you mean --model?"}},
        {"run --cycle 3 --out o", {"did you mean --cycles?"}},
        {"run --model latice2d --out o", {"did you mean 'lattice2d'?"}},
        {"run --config typo.conf --out o", {"typo.conf:2", "did you mean 'seed'?"}},
        {"run --init dens --out o", {"dense|needle|FILE", "'dens'", "did you mean 'dense'?"}},
        {"run --model lattice3d --init nofile.xyz --out o", {"dense|needle|FILE", "nofile.xyz"}},
        {"deposit --cuont 3 --out o", {"did you mean --count?"}},
#ifdef FS_HAVE_ANALYSIS
        {"analyze x --no-gnplot", {"did you mean --no-gnuplot?"}},
        {"render x.xyz --out x.png --color hieght", {"did you mean 'height'?"}},
#endif
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const char *w[4] = {cases[i].want[0], cases[i].want[1], cases[i].want[2], NULL};
        says(cases[i].args, 2, w);
    }
    /* far from every name: no suggestion */
    char out[65536];
    assert_int_equal(fragsed("run --zzzzzz 1 --out o", out, sizeof out), 2);
    assert_null(strstr(out, "did you mean"));
    assert_false(exists("o"));
}

/* The names and bytes of every file under tmp/dir, as one text. */
static void dir_digest(const char *dir, char *out, size_t n)
{
    char cmd[1024];
    snprintf(cmd, sizeof cmd,
             "cd '%s/%s' && find . | LC_ALL=C sort && find . -type f | LC_ALL=C sort | "
             "xargs sha256sum",
             tmp, dir);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    size_t got = fread(out, 1, n - 1, p);
    out[got] = 0;
    assert_int_equal(pclose(p), 0);
    assert_non_null(strstr(out, "summary.txt"));
}

/* --resume of a finished run has nothing to do and writes nothing: every file
 * (summary.txt with its peak memory, the lock's record) stays byte for byte. */
static void resume_of_a_finished_run(void **st)
{
    (void)st;
    char out[65536], before[16384], after[16384];
    const char *runs[][2] = {
        {"lattice2d --L 32 --ell 8 --N 300 --save-every 1", "fin-l"},
        {"offlattice2d --L 24 --ell 6 --N 150 --dust-free 1 --dust-threshold 2", "fin-o"}};
    for (int k = 0; k < 2; k++) {
        char args[512];
        snprintf(args, sizeof args, "run --model %s --cycles 3 --quiet --out %s", runs[k][0],
                 runs[k][1]);
        assert_int_equal(fragsed(args, out, sizeof out), 0);
        dir_digest(runs[k][1], before, sizeof before);
        snprintf(args, sizeof args, "run --resume %s --threads 2 --check", runs[k][1]);
        if (fragsed(args, out, sizeof out) != 0)
            fail_msg("%s: %s", args, out);
        dir_digest(runs[k][1], after, sizeof after);
        assert_string_equal(before, after);
        assert_non_null(strstr(out, "nothing to do"));
        /* what it prints is the stored summary */
        char path[512];
        snprintf(path, sizeof path, "%s/%s/summary.txt", tmp, runs[k][1]);
        char *sum = fs_test_slurp(path, NULL);
        assert_non_null(sum);
        assert_non_null(strstr(out, sum));
        free(sum);
    }
    /* a run killed before its summary was written gets it on resume */
    snprintf(before, sizeof before, "%s/fin-l/summary.txt", tmp);
    assert_int_equal(unlink(before), 0);
    assert_int_equal(fragsed("run --resume fin-l --quiet", out, sizeof out), 0);
    assert_true(exists("fin-l/summary.txt"));
    assert_null(strstr(out, "nothing to do"));
}

/* Lines of a summary without its measurements (time, memory) and its directory. */
static char *summary_results(const char *text)
{
    char *r = malloc(strlen(text) + 1), *w = r;
    for (const char *l = text; *l;) {
        const char *nl = strchr(l, '\n');
        size_t n = nl ? (size_t)(nl - l + 1) : strlen(l);
        if (!strstr(l, "  cycles: ") && !strstr(l, "peak memory") && !strstr(l, "outputs:"))
            w = (char *)memcpy(w, l, n) + n;
        l += n;
    }
    *w = 0;
    return r;
}

/* The summary names the snapshots that the run wrote. */
static void summary_names_snapshots(void **st)
{
    (void)st;
    char out[65536];
    assert_int_equal(fragsed("run --model lattice2d --L 32 --ell 8 --N 400 --cycles 6 --quiet "
                             "--save-at 5,1 --save-every 3 --out snapsum",
                             out, sizeof out),
                     0);
    assert_non_null(strstr(out, "  snapshots:            snapsum/packing-T.xyz for T = 0, 3, 6, "
                                "... <= 6 and 1,5\n"));
    assert_int_equal(fragsed("run --model lattice2d --L 32 --ell 8 --N 400 --cycles 6 --quiet "
                             "--save-at 2 --vtk 1 --out snapsum2",
                             out, sizeof out),
                     0);
    assert_non_null(strstr(out, "snapsum2/packing-T.xyz (and .vtp) for T = 2\n"));
    assert_true(exists("snapsum2/packing-2.vtp"));
    assert_int_equal(fragsed("run --model lattice2d --L 32 --ell 8 --N 400 --cycles 2 --quiet "
                             "--out snapsum3",
                             out, sizeof out),
                     0);
    assert_null(strstr(out, "snapshots:"));
}

/* DIR/summary.txt: the printed summary, also after an interruption and resume. */
static void summary_file(void **st)
{
    (void)st;
    char out[65536];
    const char *job = "run --model lattice2d --L 32 --ell 8 --N 400 --cycles 6 --quiet";
    char args[512];
    snprintf(args, sizeof args, "%s --out sa", job);
    assert_int_equal(fragsed(args, out, sizeof out), 0);
    char path[512];
    snprintf(path, sizeof path, "%s/sa/summary.txt", tmp);
    char *a = fs_test_slurp(path, NULL);
    assert_non_null(a);
    assert_string_equal(a, out);
    assert_non_null(strstr(a, "filling height h"));
    /* interrupted after cycle 3: no summary yet; the resume writes the whole run's */
    snprintf(args, sizeof args, "%s --out sb", job);
    assert_int_equal(fragsed_in("FRAGSED_FAULT=run.after-cycle:3:int", args, out, sizeof out), 130);
    assert_false(exists("sb/summary.txt"));
    assert_int_equal(fragsed("run --resume sb --quiet", out, sizeof out), 0);
    snprintf(path, sizeof path, "%s/sb/summary.txt", tmp);
    char *b = fs_test_slurp(path, NULL);
    assert_non_null(b);
    assert_string_equal(b, out);
    char *ra = summary_results(a), *rb = summary_results(b);
    assert_string_equal(ra, rb);
    free(ra);
    free(rb);
    free(a);
    free(b);
    assert_false(exists("sb/summary.txt.tmp"));
}

/* --config DIR/params reruns the job into a fresh default directory. */
static void config_rerun(void **st)
{
    (void)st;
    char out[65536], path[512];
    snprintf(path, sizeof path, "%s/rerun", tmp);
    mkdir(path, 0777);
    assert_int_equal(fragsed("run --model lattice2d --L 32 --ell 8 --N 300 --cycles 3 --quiet "
                             "--out rerun/first",
                             out, sizeof out),
                     0);
    /* in rerun/: no --out, the params' out = rerun/first is not used */
    assert_int_equal(
        fragsed_in("cd rerun &&", "run --config first/params --quiet", out, sizeof out), 0);
    assert_non_null(strstr(out, "fragsed-run/"));
    assert_int_equal(
        fragsed_in("cd rerun &&", "run --config first/params --quiet", out, sizeof out), 0);
    assert_non_null(strstr(out, "fragsed-run-2/"));
    char a[600], b[600];
    snprintf(a, sizeof a, "%s/rerun/first/packing.xyz", tmp);
    snprintf(b, sizeof b, "%s/rerun/fragsed-run-2/packing.xyz", tmp);
    assert_true(fs_test_same_file(a, b));
    snprintf(a, sizeof a, "%s/rerun/fragsed-run-2/params", tmp);
    char *t = fs_test_slurp(a, NULL);
    assert_non_null(strstr(t, "out = fragsed-run-2\n"));
    free(t);
}

#ifdef FS_HAVE_ANALYSIS
/* hopper states its assumptions and warns about an implausible ell and a 2D alpha. */
static void hopper_cautions(void **st)
{
    (void)st;
    const char *hop = "hopper --hamaker 1e-19 --density 2200 --gap 4e-10";
    char args[512];
    snprintf(args, sizeof args, "%s --diameter 1e-8", hop);
    const char *nano[] = {"assumptions:", "the hopper is 3D", "warning: ell = 461 m is beyond",
                          "warning: ell/d = 4.61e+10", NULL};
    says(args, 0, nano);
    char out[65536];
    snprintf(args, sizeof args, "%s --diameter 1e-3", hop);
    assert_int_equal(fragsed(args, out, sizeof out), 0);
    assert_null(strstr(out, "warning"));
    char path[512];
    snprintf(path, sizeof path, "%s/rep2d", tmp);
    mkdir(path, 0777);
    write_file("rep2d/summary.csv", "model,alpha,alpha_err\nofflattice2d,0.33,0.03\n");
    snprintf(args, sizeof args, "%s --diameter 1e-3 --report rep2d", hop);
    const char *two[] = {"alpha = 0.33", "warning: alpha = 0.33 is from offlattice2d, a 2D model",
                         NULL};
    says(args, 0, two);
}

/* render without a packing or without --out says which is missing (exit 2). */
static void render_says_what_is_missing(void **st)
{
    (void)st;
    const char *none[] = {"fragsed render: no packing given", "name one or more PACKING.xyz files",
                          NULL};
    says("render", 2, none);
    says("render --out nothing.png", 2, none);
    assert_false(exists("nothing.png"));
    write_file("one.xyz", "1\ncomment\nX 0.5 0.5 0.5\n");
    const char *noout[] = {"fragsed render: --out FILE.png is required", NULL};
    says("render one.xyz", 2, noout);
}
#endif

/* The options a command's --help lists ("  --NAME" at the start of a line). */
static size_t help_options(const char *cmd, char names[][64], size_t max)
{
    static char out[65536];
    char args[128];
    snprintf(args, sizeof args, "%s --help", cmd);
    assert_int_equal(fragsed(args, out, sizeof out), 0);
    size_t n = 0;
    for (const char *l = out; l && *l; l = strchr(l, '\n') ? strchr(l, '\n') + 1 : NULL)
        if (!strncmp(l, "  --", 4) && n < max) {
            size_t k = strcspn(l + 4, " \n");
            snprintf(names[n++], 64, "%.*s", (int)k, l + 4);
        }
    return n;
}

/* The bash completion and the man page name every option of every command's
 * --help; the completion completes as bash runs it. */
static void completion_and_man_page(void **st)
{
    (void)st;
    static char comp[65536], man[131072];
    assert_int_equal(fragsed("completion bash", comp, sizeof comp), 0);
    assert_int_equal(fragsed("help --man", man, sizeof man), 0);
    assert_non_null(strstr(man, ".TH FRAGSED 1"));
    const char *cmds[] = {"run",     "deposit",
                          "sweep",
#ifdef FS_HAVE_ANALYSIS
                          "analyze", "render",
                          "hopper"
#endif
    };
    for (size_t c = 0; c < sizeof cmds / sizeof *cmds; c++) {
        static char names[128][64];
        size_t n = help_options(cmds[c], names, 128);
        assert_true(n >= 2);
        char tag[64];
        snprintf(tag, sizeof tag, "    %s)\n        opts=\"", cmds[c]);
        const char *block = strstr(comp, tag);
        if (!block)
            fail_msg("the completion has no case for %s", cmds[c]);
        const char *opts = block + strlen(tag), *end = strchr(opts, '"');
        snprintf(tag, sizeof tag, ".SH OPTIONS OF fragsed %s\n", cmds[c]);
        const char *sec = strstr(man, tag);
        if (!sec)
            fail_msg("the man page has no section for %s", cmds[c]);
        const char *send = strstr(sec + 1, ".SH ");
        for (size_t i = 0; i < n; i++) {
            char want[80];
            snprintf(want, sizeof want, " --%.60s ", names[i]);
            char line[4096]; /* the list between its quotes, blank-padded */
            snprintf(line, sizeof line, " %.*s ", (int)(end - opts), opts);
            if (!strstr(line, want))
                fail_msg("completion of %s lacks --%s", cmds[c], names[i]);
            if (!strcmp(names[i], "help"))
                continue;
            char roff[160] = ".B \\-\\-";
            size_t u = strlen(roff);
            for (const char *q = names[i]; *q && u < sizeof roff - 3; q++) {
                if (*q == '-')
                    roff[u++] = '\\';
                roff[u++] = *q;
            }
            roff[u] = 0;
            const char *hit = strstr(sec, roff);
            if (!hit || hit > send)
                fail_msg("man page section of %s lacks --%s (%s)", cmds[c], names[i], roff);
        }
    }
    /* bash: source it and complete */
    write_file("comp.bash", comp);
    write_file("try.sh", "source ./comp.bash\n"
                         "t() { COMP_WORDS=(\"$@\"); COMP_CWORD=$((${#COMP_WORDS[@]} - 1)); "
                         "COMPREPLY=(); _fragsed; echo \"${COMPREPLY[*]}\"; }\n"
                         "t fragsed ru; t fragsed run --mod; t fragsed run --model lattice3;\n"
                         "t fragsed run --check --ou; t fragsed deposit --cou\n");
    char out[4096], cmd[1024];
    snprintf(cmd, sizeof cmd, "cd '%s' && bash try.sh", tmp);
    FILE *p = popen(cmd, "r");
    assert_non_null(p);
    size_t got = fread(out, 1, sizeof out - 1, p);
    out[got] = 0;
    assert_int_equal(pclose(p), 0);
    assert_string_equal(out, "run\n--model\nlattice3d\n--out\n--count\n");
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
    /* Thin 2D off-lattice packings, whose fragments may reach the ground:
     * the check of each fragment's rest must see all its contacts (a mark
     * left by the last settling once hid one, and the first of these runs
     * failed its check after cycle 1). */
    for (int seed = 1; seed <= 4; seed++) {
        char args[256];
        snprintf(args, sizeof args,
                 "run --model offlattice2d --L 32 --ell 8 --N 50 --cycles 6 --seed %d --check "
                 "--quiet --out ck2d-%d",
                 seed, seed);
        assert_int_equal(fragsed(args, out, sizeof out), 0);
    }
    /* A wide contact tolerance: a roll's 'alone' mark must allow for it
     * (the checking builds assert that a marked disk has no contact; a
     * margin without eps_c fails here, found by a review). */
    assert_int_equal(
        fragsed("run --model offlattice2d --L 6 --ell 2 --N 1000 --cycles 3 --seed "
                "145831444 --eps-c 1e-3 --knife-shift 1 --check --quiet --out ck2d-eps",
                out, sizeof out),
        0);
    /* Rods of a needle start that come to lie along rods (four collinear
     * contacts): the contacts between the two pivots of the roll about the
     * fixed rod are held exactly, and their second order was rounding noise,
     * so the settling could stop where --check found the roll admissible
     * (cycle 1 of this run failed, found by a review; 6 of 60 seeds at this
     * size did). */
    assert_int_equal(fragsed("run --model offlattice3d --L 32 --ell 8 --N 20000 --cycles 2 "
                             "--seed 214890063 --init needle --check --quiet --out ck3d-rods",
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
        cmocka_unit_test(init_file_period),
        cmocka_unit_test(packing_columns),
        cmocka_unit_test(vtk_output),
        cmocka_unit_test(out_makes_parents),
        cmocka_unit_test(integers_in_scientific_notation),
        cmocka_unit_test(did_you_mean),
        cmocka_unit_test(summary_names_snapshots),
        cmocka_unit_test(summary_file),
        cmocka_unit_test(resume_of_a_finished_run),
        cmocka_unit_test(config_rerun),
        cmocka_unit_test(completion_and_man_page),
#ifdef FS_HAVE_ANALYSIS
        cmocka_unit_test(hopper_cautions),
        cmocka_unit_test(render_says_what_is_missing),
#endif
    };
    return cmocka_run_group_tests(tests, cmd_setup, cmd_teardown);
}
