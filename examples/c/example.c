/* example.c: a model run through the fragsed C API (fragsed.h).
 *
 * Runs the 2D lattice model for a few cycles into the run directory given
 * as the first argument, and after every cycle reads what a program needs:
 * the row of cycles.csv, the positions of the packing, the fragments of the
 * cut.  It checks the physics as it goes (mass is conserved, h is twice the
 * mean centre height, the fragments hold every particle once) and prints
 * `key = value` lines; the exit status is 0 when every check holds.
 *
 *   example DIR [cycles]
 */
#include <fragsed.h>

#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static int set(fs_params *p, const char *key, const char *value)
{
    fs_error e;
    if (fs_params_set(p, key, value, &e) == FS_OK)
        return 0;
    fprintf(stderr, "example: %s\n", e.msg);
    return 1;
}

/* The checks on the current packing; 0 when they hold. */
static int inspect(const fs_run *r)
{
    fs_error e;
    const int64_t N = fs_run_particles(r), nf = fs_run_fragment_count(r);
    const int D = fs_run_dim(r);
    int64_t nrows;
    const fs_row *row = &fs_run_rows(r, &nrows)[nrows - 1];
    double *pos = malloc((size_t)(N * D) * sizeof *pos);
    int64_t *start = malloc((size_t)(nf + 1) * sizeof *start);
    int64_t *member = malloc((size_t)N * sizeof *member);
    char *seen = calloc((size_t)N, 1);
    int bad = !pos || !start || !member || !seen;
    if (!bad && (fs_run_positions(r, pos, (size_t)(N * D), &e) ||
                 fs_run_fragments(r, start, (size_t)nf + 1, member, (size_t)N, &e))) {
        fprintf(stderr, "example: %s\n", e.msg);
        bad = 1;
    }
    double sumz = 0;
    int64_t largest = 0, once = 0;
    for (int64_t i = 0; !bad && i < N; i++) {
        sumz += pos[D * i + D - 1]; /* the height is the last coordinate */
        if (member[i] >= 0 && member[i] < N && !seen[member[i]]++)
            once++;
    }
    for (int64_t f = 0; !bad && f < nf; f++)
        if (start[f + 1] - start[f] > largest)
            largest = start[f + 1] - start[f];
    const double h = 2 * sumz / (double)N;
    if (!bad)
        printf("t = %" PRId64 "  h = %.12g  h_positions = %.12g  fragments = %" PRId64
               "  largest = %" PRId64 "  members = %" PRId64 "\n",
               row->t, row->h, h, nf, largest, start[nf]);
    bad = bad || fabs(h - row->h) > 1e-9 * row->h || once != N || start[nf] != N ||
          nf != row->fragments;
    free(pos);
    free(start);
    free(member);
    free(seen);
    return bad;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: example DIR [cycles]\n");
        return 2;
    }
    fs_params *p = fs_params_new();
    if (!p || set(p, "model", "lattice2d") || set(p, "L", "128") || set(p, "ell", "8") ||
        set(p, "N", "20000") || set(p, "cycles", argc > 2 ? argv[2] : "10") ||
        set(p, "seed", "1") || set(p, "threads", "1") || set(p, "out", argv[1]))
        return 2;
    fs_run *r;
    fs_error e;
    if (fs_run_create(p, &r, &e)) {
        fprintf(stderr, "example: %s\n", e.msg);
        return 2;
    }
    printf("fragsed %s, model %s (D = %d), N = %" PRId64 "\n", fs_version(), fs_run_model(r)->name,
           fs_run_dim(r), fs_run_particles(r));
    int bad = inspect(r);
    while (!bad && !fs_run_done(r)) {
        if (fs_run_step(r, &e)) {
            fprintf(stderr, "example: %s\n", e.msg);
            bad = 1;
        } else {
            bad = inspect(r);
        }
    }
    size_t nh = fs_run_histogram(r, NULL, 0);
    uint64_t *hist = calloc(nh ? nh : 1, sizeof *hist), mass = 0, count = 0;
    fs_run_histogram(r, hist, nh);
    for (size_t m = 0; m < nh; m++) {
        mass += m * hist[m];
        count += hist[m];
    }
    printf("histogram: %" PRIu64 " fragments, %" PRIu64 " particles\n", count, mass);
    if (!bad && fs_run_finish(r, &e)) {
        fprintf(stderr, "example: %s\n", e.msg);
        bad = 1;
    }
    printf("N conserved = %s\n", !bad && fs_run_particles(r) == p->N ? "yes" : "no");
    free(hist);
    fs_run_destroy(r);
    fs_params_free(p);
    return bad;
}
