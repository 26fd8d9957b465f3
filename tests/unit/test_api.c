/* test_api.c: what a program reads of a run through include/fragsed.h
 * (src/api.c): positions, the fragments of the last cut, the histogram,
 * snapshots, checkpoint and resume, sequential deposition, and the helpers
 * for bindings.  Values are checked against what the run writes itself
 * (packing.xyz, cycles.csv, fragments.csv) and against the physics
 * (mass conservation, connected fragments, h = 2 <z>). */
#include "testcmd.h"
#include "testrun.h"
#include "xyz.h"

#include <math.h>

/* |a - b| <= tol, with the values in the message */
#define assert_near(a, b, tol)                                                                     \
    do {                                                                                           \
        double a_ = (a), b_ = (b);                                                                 \
        if (!(fabs(a_ - b_) <= (tol)))                                                             \
            fail_msg("%s = %.17g, %s = %.17g: differ by more than %g", #a, a_, #b, b_,             \
                     (double)(tol));                                                               \
    } while (0)

FS_CMD_GROUP("api")

static void params(fs_params *p, const char *model, int64_t L, int64_t ell, int64_t N,
                   int64_t cycles, const char *out)
{
    fs_params_default(p);
    snprintf(p->model, sizeof p->model, "%s", model);
    p->L = L;
    p->ell = ell;
    p->N = N;
    p->cycles = cycles;
    p->seed = 5;
    p->threads = 1;
    p->knife_shift = 1;
    snprintf(p->out, sizeof p->out, "%s/%s", tmp, out);
}

static fs_run *create(const fs_params *p)
{
    fs_run *r;
    fs_error e;
    if (fs_run_create(p, &r, &e))
        fail_msg("create: %s", e.msg);
    return r;
}

static void step(fs_run *r, int n)
{
    fs_error e;
    for (int i = 0; i < n; i++)
        if (fs_run_step(r, &e))
            fail_msg("step: %s", e.msg);
}

static double *positions(const fs_run *r)
{
    size_t n = (size_t)fs_run_particles(r) * (size_t)fs_run_dim(r);
    double *q = malloc(n * sizeof *q);
    fs_error e;
    assert_non_null(q);
    assert_int_equal(fs_run_positions(r, q, n, &e), FS_OK);
    return q;
}

/* The centres of an extended XYZ file, 3 per particle. */
static fs_xyz read_xyz(const char *path)
{
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    fs_xyz x;
    fs_error e;
    const fs_xyz_rules rules = {1, 100000000, NULL};
    if (fs_xyz_read(f, path, &rules, &x, &e))
        fail_msg("%s", e.msg);
    fclose(f);
    return x;
}

/* Positions: N x D values, those of packing.xyz at the end, and the row's
 * h = 2 <z> (twice the mean centre height) at every cycle. */
static void positions_are_the_packing(void **st)
{
    (void)st;
    const char *models[] = {"lattice3d", "lattice2d", "offlattice2d"};
    const int64_t L[] = {16, 64, 24}, ell[] = {4, 8, 6}, N[] = {2000, 2000, 300};
    for (int m = 0; m < 3; m++) {
        fs_params p;
        params(&p, models[m], L[m], ell[m], N[m], 4, models[m]);
        fs_run *r = create(&p);
        const int D = fs_run_dim(r);
        assert_int_equal(D, m == 0 ? 3 : 2);
        assert_int_equal(fs_run_particles(r), N[m]);
        assert_string_equal(fs_run_model(r)->name, models[m]);
        assert_string_equal(fs_run_dir(r), p.out);
        for (int t = 0; t <= 4; t++) {
            double *q = positions(r), sz = 0;
            for (int64_t i = 0; i < N[m]; i++)
                sz += q[D * i + D - 1];
            int64_t nrows;
            const fs_row *rows = fs_run_rows(r, &nrows);
            assert_int_equal(nrows, t + 1);
            assert_near(2 * sz / (double)N[m], rows[t].h, 1e-9 * rows[t].h);
            free(q);
            if (t < 4)
                step(r, 1);
        }
        fs_error e;
        assert_int_equal(fs_run_finish(r, &e), FS_OK);
        double *q = positions(r);
        char path[8300];
        snprintf(path, sizeof path, "%s/packing.xyz", p.out);
        fs_xyz x = read_xyz(path);
        assert_int_equal(x.n, (uint64_t)N[m]);
        for (int64_t i = 0; i < N[m]; i++) {
            assert_true(q[D * i] == x.pos[3 * i]);
            if (D == 3)
                assert_true(q[D * i + 1] == x.pos[3 * i + 1]);
            assert_true(q[D * i + D - 1] == x.pos[3 * i + 2]);
        }
        /* too small a buffer: refused, naming the size, nothing written */
        q[0] = -7;
        assert_int_equal(fs_run_positions(r, q, (size_t)(N[m] * D - 1), &e), FS_EINVAL);
        assert_non_null(strstr(e.msg, "N x D"));
        assert_true(q[0] == -7);
        fs_xyz_free(&x);
        free(q);
        fs_run_destroy(r);
    }
}

/* The members of one fragment are connected: contacts (lattice: unit
 * distance; off-lattice: <= 1 + eps_c) between periodic images in x (and y). */
static int connected(const double *q, int D, double L, double reach, const int64_t *mem, int64_t m)
{
    if (m < 1)
        return 0;
    char *seen = calloc((size_t)m, 1);
    int64_t *stack = malloc((size_t)m * sizeof *stack), top = 0, found = 1;
    stack[top++] = 0;
    seen[0] = 1;
    while (top) {
        int64_t a = stack[--top];
        for (int64_t b = 0; b < m; b++) {
            if (seen[b])
                continue;
            double d2 = 0;
            for (int k = 0; k < D; k++) {
                double d = fabs(q[D * mem[a] + k] - q[D * mem[b] + k]);
                if (k < D - 1)
                    d = fmin(d, L - d); /* periodic horizontally */
                d2 += d * d;
            }
            if (d2 <= reach * reach) {
                seen[b] = 1;
                stack[top++] = b;
                found++;
            }
        }
    }
    free(seen);
    free(stack);
    return found == m;
}

/* Every particle in exactly one fragment, each fragment connected and no
 * wider than ell, the count that of the row; the histogram is the sum of
 * the size counts of the cuts t >= steady-from. */
static void check_cut(const fs_run *r, double ell, double reach, uint64_t *hist, size_t nh)
{
    const int64_t N = fs_run_particles(r), nf = fs_run_fragment_count(r);
    const int D = fs_run_dim(r);
    int64_t nrows;
    const fs_row *rows = fs_run_rows(r, &nrows);
    assert_int_equal(nf, rows[nrows - 1].fragments);
    int64_t *start = malloc((size_t)(nf + 1) * sizeof *start);
    int64_t *mem = malloc((size_t)N * sizeof *mem);
    char *hit = calloc((size_t)N, 1);
    fs_error e;
    assert_int_equal(fs_run_fragments(r, start, (size_t)nf + 1, mem, (size_t)N, &e), FS_OK);
    assert_int_equal(start[0], 0);
    assert_int_equal(start[nf], N);
    double *q = positions(r);
    for (int64_t f = 0; f < nf; f++) {
        const int64_t m = start[f + 1] - start[f];
        assert_true(m >= 1 && m <= (int64_t)(ell * ell * (D == 3 ? ell : 1) * 2));
        assert_true(connected(q, D, (double)fs_run_params(r)->L, reach, mem + start[f], m));
        if (rows[nrows - 1].t >= fs_params_steady_from(fs_run_params(r)) && (size_t)m < nh)
            hist[m]++;
    }
    for (int64_t i = 0; i < N; i++) {
        assert_true(mem[i] >= 0 && mem[i] < N);
        assert_int_equal(hit[mem[i]], 0);
        hit[mem[i]] = 1;
    }
    /* too small buffers are refused */
    assert_int_equal(fs_run_fragments(r, start, (size_t)nf, mem, (size_t)N, &e), FS_EINVAL);
    assert_int_equal(fs_run_fragments(r, start, (size_t)nf + 1, mem, (size_t)N - 1, &e), FS_EINVAL);
    free(q);
    free(hit);
    free(mem);
    free(start);
}

static void fragments_partition_the_packing(void **st)
{
    (void)st;
    const char *models[] = {"lattice3d", "lattice2d", "offlattice2d"};
    const int64_t L[] = {12, 48, 20}, ell[] = {4, 8, 5}, N[] = {1500, 1500, 250};
    for (int m = 0; m < 3; m++) {
        fs_params p;
        params(&p, models[m], L[m], ell[m], N[m], 6, models[m]);
        snprintf(p.out, sizeof p.out, "%s/frag-%s", tmp, models[m]);
        fs_run *r = create(&p);
        const size_t nh = (size_t)N[m] + 1;
        uint64_t *mine = calloc(nh, sizeof *mine), *theirs = calloc(nh, sizeof *theirs);
        const double reach = m < 2 ? 1 + 1e-9 : 1 + p.eps_c + 1e-9;
        for (int t = 0; t <= 6; t++) {
            check_cut(r, (double)ell[m], reach, mine, nh);
            if (t < 6)
                step(r, 1);
        }
        size_t len = fs_run_histogram(r, NULL, 0);
        assert_true(len >= 2 && len <= nh);
        assert_int_equal(fs_run_histogram(r, theirs, nh), len);
        uint64_t mass = 0;
        for (size_t k = 0; k < nh; k++) {
            assert_int_equal(theirs[k], mine[k]);
            mass += k * theirs[k];
        }
        /* steady state t = 3 .. 6: four cuts of N particles each */
        assert_int_equal(mass, 4 * (uint64_t)N[m]);
        free(mine);
        free(theirs);
        fs_run_destroy(r);
    }
}

/* A snapshot between cycles changes nothing (the lattice columns keep their
 * order), and at the end it is packing.xyz byte for byte. */
static void snapshots_change_nothing(void **st)
{
    (void)st;
    const char *models[] = {"lattice3d", "offlattice2d"};
    const int64_t L[] = {16, 24}, ell[] = {4, 6}, N[] = {3000, 300};
    for (int m = 0; m < 2; m++) {
        fs_params p, q;
        params(&p, models[m], L[m], ell[m], N[m], 6, "plain");
        snprintf(p.out, sizeof p.out, "%s/plain-%s", tmp, models[m]);
        q = p;
        snprintf(q.out, sizeof q.out, "%s/snap-%s", tmp, models[m]);
        fs_test_run_all(&p);
        fs_run *r = create(&q);
        fs_error e;
        char path[8300];
        while (!fs_run_done(r)) {
            snprintf(path, sizeof path, "%s/snap-%d.xyz", q.out, (int)fs_run_cycle(r));
            assert_int_equal(fs_run_write_packing(r, path, &e), FS_OK);
            step(r, 1);
        }
        snprintf(path, sizeof path, "%s/snap-3.xyz", q.out);
        fs_xyz x = read_xyz(path);
        assert_int_equal(x.n, (uint64_t)N[m]);
        assert_non_null(strstr(x.comment, "cycle=3"));
        fs_xyz_free(&x);
        assert_int_equal(fs_run_finish(r, &e), FS_OK);
        snprintf(path, sizeof path, "%s/final.xyz", q.out);
        assert_int_equal(fs_run_write_packing(r, path, &e), FS_OK);
        char pk[8300];
        snprintf(pk, sizeof pk, "%s/packing.xyz", q.out);
        assert_true(fs_test_same_file(path, pk));
        /* errors: an empty path, a directory that does not exist (nothing left) */
        assert_int_equal(fs_run_write_packing(r, "", &e), FS_EINVAL);
        assert_non_null(strstr(e.msg, "path"));
        snprintf(path, sizeof path, "%s/no/such/dir/x.xyz", tmp);
        assert_int_equal(fs_run_write_packing(r, path, &e), FS_EIO);
        assert_true(access(path, F_OK) != 0);
        fs_run_destroy(r);
        for (int i = 0; i <= 5; i++) { /* the run directories match apart from them */
            snprintf(path, sizeof path, "%s/snap-%d.xyz", q.out, i);
            assert_int_equal(unlink(path), 0);
        }
        fs_test_same_results(p.out, q.out);
    }
}

/* Checkpoint, destroy, resume: the same packing and fragments as before,
 * and the same results as a run that never stopped. */
static void checkpoint_and_resume(void **st)
{
    (void)st;
    fs_params p, q;
    params(&p, "lattice2d", 64, 8, 2500, 8, "whole");
    q = p;
    snprintf(q.out, sizeof q.out, "%s/parts", tmp);
    fs_test_run_all(&p);
    fs_run *r = create(&q);
    step(r, 5);
    fs_error e;
    assert_int_equal(fs_run_checkpoint(r, &e), FS_OK);
    double *before = positions(r);
    const int64_t nf = fs_run_fragment_count(r), N = fs_run_particles(r);
    fs_run_destroy(r);
    assert_int_equal(fs_run_resume(q.out, 0, &r, &e), FS_OK);
    assert_int_equal(fs_run_cycle(r), 5);
    assert_int_equal(fs_run_fragment_count(r), nf);
    double *after = positions(r);
    assert_memory_equal(before, after, (size_t)N * 2 * sizeof *before);
    while (!fs_run_done(r))
        step(r, 1);
    assert_int_equal(fs_run_finish(r, &e), FS_OK);
    fs_run_destroy(r);
    fs_test_same_results(p.out, q.out);
    free(before);
    free(after);
}

/* The dust-free variant replaces the cut's fragments from its warm-up on:
 * refused then, with a message that says why; available before. */
static void dust_free_fragments_refused(void **st)
{
    (void)st;
    fs_params p;
    params(&p, "lattice2d", 64, 8, 2000, 6, "dust");
    p.dust_free = 1;
    p.dust_warmup = 2; /* automatic threshold: normal cuts at t = 0, 1 */
    fs_run *r = create(&p);
    assert_true(fs_run_fragment_count(r) > 0);
    step(r, 2);
    assert_int_equal(fs_run_fragment_count(r), -1);
    int64_t s[2], mem[1];
    fs_error e;
    assert_int_equal(fs_run_fragments(r, s, 2, mem, 1, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "dust-free"));
    fs_run_destroy(r);
}

/* A deposition through the API is the command's, bit for bit; its values
 * are consistent (phi = h0 / h, N = count x cluster size); bad arguments are
 * refused with their names. */
static void deposition_is_the_command(void **st)
{
    (void)st;
    fs_deposition *d;
    fs_error e;
    assert_int_equal(fs_deposition_run("hexapod:2", 3, 60, 12, 3, 0, &d, &e), FS_OK);
    assert_int_equal(fs_deposition_particles(d), 60 * 7);
    assert_int_equal(fs_deposition_dim(d), 3);
    fs_deposition_stats s;
    fs_deposition_stats_get(d, &s);
    assert_int_equal(s.n, 420);
    assert_near(s.phi, s.h0 / s.h, 1e-12);
    assert_true(s.min_distance > 1 - 1e-9 && s.freezes == 0);
    double *q = malloc(420 * 3 * sizeof *q), sz = 0;
    assert_int_equal(fs_deposition_positions(d, q, 420 * 3, &e), FS_OK);
    for (int i = 0; i < 420; i++)
        sz += q[3 * i + 2];
    assert_near(2 * sz / 420, s.h, 1e-9 * s.h);
    assert_int_equal(fs_deposition_positions(d, q, 420 * 3 - 1, &e), FS_EINVAL);
    char out[4096], path[8300], cmd[8300];
    snprintf(path, sizeof path, "%s/api-dep.xyz", tmp);
    assert_int_equal(fs_deposition_write(d, path, &e), FS_OK);
    assert_int_equal(
        fragsed("deposit --shape hexapod:2 --count 60 --L 12 --seed 3 --out dep", out, sizeof out),
        0);
    snprintf(cmd, sizeof cmd, "%s/dep/packing.xyz", tmp);
    assert_true(fs_test_same_file(path, cmd));
    fs_deposition_destroy(d);
    free(q);
    assert_int_equal(fs_deposition_run(NULL, 4, 10, 12, 1, 0, &d, &e), FS_EINVAL);
    assert_null(d);
    assert_non_null(strstr(e.msg, "dim"));
    assert_int_equal(fs_deposition_run(NULL, 2, 0, 12, 1, 0, &d, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "count"));
    assert_int_equal(fs_deposition_run("blob:3", 3, 10, 12, 1, 0, &d, &e), FS_EINVAL);
    assert_null(d);
    fs_deposition_destroy(NULL);
}

/* The helpers of bindings. */
static void binding_helpers(void **st)
{
    (void)st;
    assert_int_equal(fs_api_sizeof("fs_row"), sizeof(fs_row));
    assert_int_equal(fs_api_sizeof("fs_params"), sizeof(fs_params));
    assert_int_equal(fs_api_sizeof("fs_error"), sizeof(fs_error));
    assert_int_equal(fs_api_sizeof("fs_deposition_stats"), sizeof(fs_deposition_stats));
    assert_int_equal(fs_api_sizeof("fs_nothing"), 0);
    assert_int_equal(fs_api_sizeof(NULL), 0);
    int maj, min, pat;
    assert_int_equal(sscanf(fs_version(), "%d.%d.%d", &maj, &min, &pat), 3);
    fs_params *p = fs_params_new(), d;
    assert_non_null(p);
    fs_params_default(&d);
    assert_memory_equal(p, &d, sizeof d);
    fs_error e;
    assert_int_equal(fs_params_set(p, "L", "96", &e), FS_OK);
    assert_int_equal(p->L, 96);
    fs_params_free(p);
    fs_params_free(NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(positions_are_the_packing),
        cmocka_unit_test(fragments_partition_the_packing),
        cmocka_unit_test(snapshots_change_nothing),
        cmocka_unit_test(checkpoint_and_resume),
        cmocka_unit_test(dust_free_fragments_refused),
        cmocka_unit_test(deposition_is_the_command),
        cmocka_unit_test(binding_helpers),
    };
    return cmocka_run_group_tests(tests, cmd_setup, cmd_teardown);
}
