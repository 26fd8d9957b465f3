/* test_offlattice.c: the off-lattice fragmentation engine against a brute-force
 * reference (random touching chains of spheres, shifted knives, threads), and
 * against the lattice engine on spheres placed at lattice sites; and whole
 * offlattice3d and offlattice2d runs: invariants (--check), determinism over
 * thread counts, crash and resume. */
#include "testrun.h"

#include <math.h>

static int cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return x < y ? -1 : x > y;
}

static uint32_t ufind(uint32_t *p, uint32_t a)
{
    while (p[a] != a)
        a = p[a] = p[p[a]];
    return a;
}

/* Brute force: pairs within 1 + eps whose centres lie in the same box. */
static void reference(const fs_off *pk, double ell, const double sh[3], double eps, uint32_t *root)
{
    for (uint32_t i = 0; i < pk->n; i++)
        root[i] = i;
    for (uint32_t i = 0; i < pk->n; i++)
        for (uint32_t j = i + 1; j < pk->n; j++) {
            double ui[3], uj[3];
            fs_off_local(pk, ell, sh, i, ui);
            fs_off_local(pk, ell, sh, j, uj);
            /* same box: same box indices, i.e. the unrolled positions differ
             * from the raw ones by the same box origin */
            double bi[3] = {pk->x[i] - ui[0], pk->y[i] - ui[1], pk->z[i] - ui[2]};
            double bj[3] = {pk->x[j] - uj[0], pk->y[j] - uj[1], pk->z[j] - uj[2]};
            int same = fabs(bi[2] - bj[2]) < 1e-6;
            for (int a = 0; a < 2; a++) {
                double d = fmod(fabs(bi[a] - bj[a]), pk->L);
                same &= d < 1e-6 || fabs(d - pk->L) < 1e-6;
            }
            if (!same)
                continue;
            double dx = ui[0] - uj[0], dy = ui[1] - uj[1], dz = ui[2] - uj[2];
            if (dx * dx + dy * dy + dz * dz <= (1 + eps) * (1 + eps)) {
                uint32_t a = ufind(root, i), b = ufind(root, j);
                if (a != b)
                    root[a > b ? a : b] = a < b ? a : b;
            }
        }
    for (uint32_t i = 0; i < pk->n; i++)
        root[i] = ufind(root, i);
}

/* Random chains of touching spheres, no overlaps, in an L x L cell. */
static void chains(fs_off *pk, double L, uint32_t n, uint64_t seed)
{
    pk->dim = 3;
    pk->L = L;
    pk->n = 0;
    pk->x = malloc(n * sizeof(double));
    pk->y = malloc(n * sizeof(double));
    pk->z = malloc(n * sizeof(double));
    fs_rng r = fs_rng_key(seed, 0, FS_RNG_TEST, 7);
    double p[3] = {0, 0, 0};
    int tries = 0;
    while (pk->n < n && tries < 200000) {
        tries++;
        double q[3];
        if (pk->n == 0 || fs_rng_uniform(&r) < 0.1) { /* start a new chain */
            q[0] = fs_rng_uniform(&r) * L;
            q[1] = fs_rng_uniform(&r) * L;
            q[2] = 0.5 + fs_rng_uniform(&r) * 12;
        } else { /* touch the previous sphere */
            double u = 2 * fs_rng_uniform(&r) - 1, phi = 6.283185307179586 * fs_rng_uniform(&r);
            double s = sqrt(1 - u * u);
            q[0] = fmod(p[0] + s * cos(phi) + L, L);
            q[1] = fmod(p[1] + s * sin(phi) + L, L);
            q[2] = p[2] + u;
            if (q[2] < 0.5)
                continue;
        }
        int ok = 1;
        for (uint32_t i = 0; i < pk->n && ok; i++) {
            double dx = fabs(pk->x[i] - q[0]), dy = fabs(pk->y[i] - q[1]), dz = pk->z[i] - q[2];
            dx = dx > L / 2 ? L - dx : dx;
            dy = dy > L / 2 ? L - dy : dy;
            ok = dx * dx + dy * dy + dz * dz >= 1 - 1e-12;
        }
        if (!ok)
            continue;
        pk->x[pk->n] = q[0];
        pk->y[pk->n] = q[1];
        pk->z[pk->n] = q[2];
        pk->n++;
        memcpy(p, q, sizeof p);
    }
}

static void against_reference(void **st)
{
    (void)st;
    for (uint64_t seed = 1; seed <= 3; seed++) {
        fs_off pk;
        chains(&pk, 12, 700, seed);
        assert_true(pk.n > 500);
        const double shifts[2][3] = {{0, 0, 0}, {1.37, 2.9, 0.61}};
        for (int k = 0; k < 2; k++) {
            fs_frags f1 = {0}, f2 = {0};
            fs_error e;
            assert_int_equal(fs_off_fragment(&pk, 4, shifts[k], 1e-8, 1, &f1, &e), FS_OK);
            assert_int_equal(fs_off_fragment(&pk, 4, shifts[k], 1e-8, 2, &f2, &e), FS_OK);
            assert_int_equal(f1.nfrag, f2.nfrag);
            assert_memory_equal(f1.start, f2.start, (f1.nfrag + 1) * sizeof *f1.start);
            assert_memory_equal(f1.member, f2.member, pk.n * sizeof *f1.member);
            uint32_t *root = malloc(pk.n * sizeof *root);
            reference(&pk, 4, shifts[k], 1e-8, root);
            /* Each fragment is exactly one reference component, and all are found. */
            uint32_t nroots = 0;
            for (uint32_t i = 0; i < pk.n; i++)
                nroots += root[i] == i;
            assert_int_equal(f1.nfrag, nroots);
            for (uint32_t f = 0; f < f1.nfrag; f++) {
                uint32_t a = f1.start[f], b = f1.start[f + 1];
                uint32_t want = root[f1.member[a]], size = 0;
                for (uint32_t q = a; q < b; q++) {
                    assert_int_equal(root[f1.member[q]], want);
                    /* breadth-first: each member touches an earlier one, so
                     * every leading part of the fragment is connected */
                    int touches = q == a;
                    for (uint32_t r = a; r < q && !touches; r++) {
                        double ui[3], uj[3];
                        fs_off_local(&pk, 4, shifts[k], f1.member[q], ui);
                        fs_off_local(&pk, 4, shifts[k], f1.member[r], uj);
                        double dx = ui[0] - uj[0], dy = ui[1] - uj[1], dz = ui[2] - uj[2];
                        touches = dx * dx + dy * dy + dz * dz <= (1 + 1e-8) * (1 + 1e-8);
                    }
                    assert_true(touches);
                }
                for (uint32_t i = 0; i < pk.n; i++)
                    size += root[i] == want;
                assert_int_equal(size, b - a);
            }
            free(root);
            fs_frags_free(&f1);
            fs_frags_free(&f2);
        }
        free(pk.x);
        free(pk.y);
        free(pk.z);
    }
}

/* Spheres on lattice sites: the same fragments as the lattice engine. */
static void agrees_with_lattice_engine(void **st)
{
    (void)st;
    const int32_t L = 12, H = 10;
    int32_t *x = malloc(L * L * H * sizeof *x), *y = malloc(L * L * H * 4),
            *z = malloc(L * L * H * 4);
    fs_off pk = {3, L, 0, malloc(L * L * H * 8), malloc(L * L * H * 8), malloc(L * L * H * 8)};
    fs_rng r = fs_rng_key(9, 0, FS_RNG_TEST, 0);
    uint32_t n = 0;
    for (int32_t k = 0; k < H; k++)
        for (int32_t j = 0; j < L; j++)
            for (int32_t i = 0; i < L; i++)
                if (fs_rng_uniform(&r) < 0.5) {
                    x[n] = i, y[n] = j, z[n] = k;
                    pk.x[n] = i + 0.5, pk.y[n] = j + 0.5, pk.z[n] = k + 0.5;
                    n++;
                }
    pk.n = n;
    fs_lat lat;
    fs_error e;
    assert_int_equal(fs_lat_alloc(&lat, 3, L, n, &e), FS_OK);
    assert_int_equal(fs_lat_from_sites(&lat, x, y, z, &e), FS_OK);
    for (int32_t s = 0; s < 4; s++) {
        int32_t ls[3] = {s, (s + 1) % 4, (s + 2) % 4};
        double os[3] = {s + 0.5, (s + 1) % 4 + 0.5, (s + 2) % 4 + 0.5};
        fs_frags lf = {0};
        fs_frags of = {0};
        assert_int_equal(fs_lat_fragment(&lat, 4, ls, 1, &lf, NULL, &e), FS_OK);
        assert_int_equal(fs_off_fragment(&pk, 4, os, 1e-8, 1, &of, &e), FS_OK);
        assert_int_equal(lf.nfrag, of.nfrag);
        uint32_t *ma = malloc(lf.nfrag * 4), *mb = malloc(of.nfrag * 4);
        for (uint32_t f = 0; f < lf.nfrag; f++) {
            ma[f] = lf.start[f + 1] - lf.start[f];
            mb[f] = of.start[f + 1] - of.start[f];
        }
        qsort(ma, lf.nfrag, 4, cmp_u32);
        qsort(mb, of.nfrag, 4, cmp_u32);
        assert_memory_equal(ma, mb, lf.nfrag * 4);
        free(ma);
        free(mb);
        fs_frags_free(&lf);
        fs_frags_free(&of);
    }
    fs_lat_free(&lat);
    free(x), free(y), free(z), free(pk.x), free(pk.y), free(pk.z);
}

static void params(fs_params *p, const char *model, const char *out)
{
    fs_params_default(p);
    snprintf(p->model, sizeof p->model, "%s", model);
    p->L = strcmp(model, "offlattice2d") ? 12 : 96;
    p->ell = 4;
    p->N = 1500;
    p->cycles = 6;
    p->seed = 3;
    p->threads = 1;
    p->checkpoint_every = 2;
    snprintf(p->out, sizeof p->out, "%s", out);
}

static void runs_of(const char *model)
{
    char a[256], b[256], c[256];
    fs_test_tmpdir(a, sizeof a, "offA");
    fs_test_tmpdir(b, sizeof b, "offB");
    fs_test_tmpdir(c, sizeof c, "offC");
    fs_params p;
    params(&p, model, a);
    p.check = 1; /* no overlap, mass, every fragment at rest: a violation fails the step */
    p.knife_shift = 1;
    fs_test_run_all(&p);
    /* 2 threads, no check: the same bytes */
    snprintf(p.out, sizeof p.out, "%s", b);
    p.check = 0;
    p.threads = 2;
    fs_test_run_all(&p);
    fs_test_same_results(a, b);
    /* killed after 3 cycles (checkpoint at 2), resumed */
    snprintf(p.out, sizeof p.out, "%s", c);
    fs_run *r;
    fs_error e;
    assert_int_equal(fs_run_create(&p, &r, &e), FS_OK);
    for (int i = 0; i < 3; i++)
        assert_int_equal(fs_run_step(r, &e), FS_OK);
    fs_run_destroy(r);
    if (fs_run_resume(c, 1, &r, &e))
        fail_msg("resume: %s", e.msg);
    assert_int_equal(fs_run_cycle(r), 2);
    while (!fs_run_done(r))
        assert_int_equal(fs_run_step(r, &e), FS_OK);
    assert_int_equal(fs_run_finish(r, &e), FS_OK);
    fs_run_destroy(r);
    fs_test_same_results(a, c);
    /* The dense start is a random deposit: phi of row 0 between 0.45 and 0.62 in
     * 3D (a thin layer of 1500 spheres on 12 x 12, floor and surface included),
     * between 0.70 and 0.86 in 2D (disks, near-triangular patches). */
    int64_t nrows;
    assert_int_equal(fs_run_resume(a, 1, &r, &e), FS_OK);
    const fs_row *rows = fs_run_rows(r, &nrows);
    if (!strcmp(model, "offlattice3d"))
        assert_true(rows[0].phi > 0.45 && rows[0].phi < 0.62);
    else
        assert_true(rows[0].phi > 0.70 && rows[0].phi < 0.86);
    /* cycling opens the packing: phi falls */
    assert_true(rows[nrows - 1].phi < rows[0].phi - 0.1);
    fs_run_destroy(r);
    fs_test_rmrf(a);
    fs_test_rmrf(b);
    fs_test_rmrf(c);
}

static void runs_checked_deterministic_resumable(void **st)
{
    (void)st;
    runs_of("offlattice3d");
    runs_of("offlattice2d");
}

/* Issue 12, item 1: fragments that crawl (a chatter of tiny segments between
 * four supports, descending by ~1e-7 per event) were frozen where they were, so
 * that --check found a descending admissible motion ("fragment dropped 219-th
 * (mass 32) is not at rest" after cycle 13 of seed 7, when the engine still
 * used glibc's trigonometry).  docs/model.md §7.6: a crawl re-drops the
 * fragment; the checked run must pass.  The seeds are runs of this size whose
 * drops need a re-drop with the engine as it is (found by scanning seeds
 * 1-40 with the neighbour grid's 2-wide columns: plain 4, 7, 9, 25, 33;
 * knife-shifted 21, 36, and 24 too since the crawl check's window of 2000
 * events; with the 1-wide columns before they were plain 6, 27 and
 * knife-shifted 2, 7, 37). */
static void crawling_fragment_is_redropped(void **st)
{
    (void)st;
    static const struct {
        uint64_t seed;
        int knife;
    } cases[] = {{4, 0}, {21, 1}};
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char a[256];
        fs_test_tmpdir(a, sizeof a, "offCrawl");
        fs_params p;
        fs_params_default(&p);
        snprintf(p.model, sizeof p.model, "%s", "offlattice3d");
        p.L = 16;
        p.ell = 4;
        p.N = 2000;
        p.cycles = 15;
        p.seed = cases[i].seed;
        p.knife_shift = cases[i].knife;
        p.threads = 1;
        p.check = 1;
        snprintf(p.out, sizeof p.out, "%s", a);
        fs_test_run_all(&p);
        /* cycles.csv reports the re-drops and freezes per cycle, and they add up
         * to the run's totals (read back through a resume of the finished run) */
        char path[300];
        snprintf(path, sizeof path, "%s/cycles.csv", a);
        char *t = fs_test_slurp(path, NULL);
        assert_non_null(t);
        const char *head = "t,h,phi,fragments,mean_mass,coordination,redrops,freezes,seconds\n";
        assert_true(strncmp(t, head, strlen(head)) == 0);
        long redrops = 0, freezes = 0, rows = 0;
        for (char *line = strchr(t, '\n') + 1; *line; line = strchr(line, '\n') + 1) {
            long tt, rd, fz;
            double h, phi, mm, co, sec;
            long fr;
            assert_int_equal(sscanf(line, "%ld,%lf,%lf,%ld,%lf,%lf,%ld,%ld,%lf", &tt, &h, &phi, &fr,
                                    &mm, &co, &rd, &fz, &sec),
                             9);
            assert_true(rd >= 0 && fz == 0);
            redrops += rd;
            freezes += fz;
            rows++;
        }
        free(t);
        assert_int_equal(rows, 16);
        fs_run *r = NULL;
        fs_error e;
        assert_int_equal(fs_run_resume(a, 1, &r, &e), FS_OK);
        fs_summary s;
        fs_run_summary(r, &s);
        assert_int_equal(s.redrops, redrops);
        assert_int_equal(s.freezes, freezes);
        assert_true(redrops >= 1); /* the seeds were chosen for this */
        fs_run_destroy(r);
        fs_test_rmrf(a);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(against_reference),
        cmocka_unit_test(agrees_with_lattice_engine),
        cmocka_unit_test(runs_checked_deterministic_resumable),
        cmocka_unit_test(crawling_fragment_is_redropped),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
