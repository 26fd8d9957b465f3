/* compare_cmd.c: `fragsed compare REPORT EXPECTED.tsv`, the front end of
 * compare.c: prints one line per row of EXPECTED.tsv (measured value, the
 * chapter's, the tolerance, the distance in standard deviations, PASS or
 * MISS) and exits 1 when a row misses. */
#include "analysis/analysis.h"
#include "cli.h"
#include "options.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

int fs_cmd_compare(int argc, char **argv);

struct cmp_cmd {
    int size; /* 0 quick, 1 full */
    int markdown;
};

static const char *const size_words[] = {"quick", "full", NULL};

#define CO(f) offsetof(struct cmp_cmd, f)
static const fs_opt cmp_table[] = {
    {.name = "size",
     .kind = FS_OPT_ENUM,
     .offset = CO(size),
     .words = size_words,
     .def = "quick",
     .metavar = "SIZE",
     .help = "which tolerance column of EXPECTED.tsv applies:\n"
             "tolerance_quick or tolerance_full"},
    {.name = "markdown",
     .kind = FS_OPT_FLAG,
     .offset = CO(markdown),
     .help = "print the table as a Markdown table (for docs/results.md)"},
};
#define CMP_NOPTS (sizeof cmp_table / sizeof cmp_table[0])

size_t fs_compare_tables(fs_opt_table *t)
{
    t[0] = (fs_opt_table){.opt = cmp_table, .n = CMP_NOPTS};
    return 1;
}

static void usage(FILE *f)
{
    fprintf(f, "usage: fragsed compare REPORT EXPECTED.tsv [--size quick|full] [--markdown]\n"
               "\n"
               "Compares the numbers of a `fragsed analyze` report (REPORT: its --out directory,\n"
               "or its summary.csv) with the chapter's values in EXPECTED.tsv, one line per row:\n"
               "measured +- error, chapter +- error, tolerance, distance in combined standard\n"
               "deviations, PASS when |measured - chapter| <= tolerance, else MISS.\n"
               "\n"
               "EXPECTED.tsv: tab-separated, '#' comment lines, a header naming the columns\n"
               "  series  quantity  chapter_value  chapter_err  tolerance_quick  tolerance_full  "
               "source\n"
               "series: MODEL/VARIANT/INIT[/L] ('*' for any part; several L: the largest);\n"
               "quantity: a column of summary.csv (alpha, d_f, tau, relation, ...; its error from\n"
               "QUANTITY_err), or needle_over_dense, ts_exponent or large_over_small_L (from\n"
               "groups.csv: docs/analysis.md).\n"
               "Exit status: 0 every row passes, 1 a row misses, 2 bad input.\n"
               "\n"
               "options:\n");
    fs_opt_table t = {.opt = cmp_table, .n = CMP_NOPTS};
    fs_opt_help_all(f, &t, 1);
}

/* "v +- e" with a precision that shows the error's two leading digits. */
static void fmt_pm(char *buf, size_t n, double v, double e)
{
    if (!isfinite(v)) {
        snprintf(buf, n, "-");
        return;
    }
    if (!(e > 0) || !isfinite(e)) {
        snprintf(buf, n, "%.4g", v);
        return;
    }
    int digits = (int)ceil(-log10(e)) + 1;
    digits = digits < 1 ? 1 : digits > 8 ? 8 : digits;
    snprintf(buf, n, "%.*f ± %.*f", digits, v, digits, e);
}

static void print_table(const fs_cmp *c, int markdown)
{
    const char *fmt = markdown ? "| %s | %s | %s | %s | %s | %s | %s | %s |\n"
                               : "%-34s %-20s %-20s %-18s %9s %7s %-7s %s\n";
    printf(fmt, "series", "quantity", "measured", "chapter", "tolerance", "sigma", "verdict",
           "note");
    if (markdown)
        printf("|---|---|---|---|---|---|---|---|\n");
    for (size_t i = 0; i < c->n; i++) {
        const fs_cmp_row *r = &c->row[i];
        char m[64], ch[64], tol[32], z[32];
        fmt_pm(m, sizeof m, r->value, r->err);
        fmt_pm(ch, sizeof ch, r->chapter, r->chapter_err);
        snprintf(tol, sizeof tol, "%.3g", r->tol);
        if (isfinite(r->z))
            snprintf(z, sizeof z, "%.1f", r->z);
        else
            snprintf(z, sizeof z, "-");
        printf(fmt, r->matched[0] ? r->matched : r->series, r->quantity, m, ch, tol, z,
               r->pass ? "PASS" : "MISS", r->note);
    }
}

int fs_cmd_compare(int argc, char **argv)
{
    struct cmp_cmd c = {0};
    fs_error e;
    fs_status st = fs_opt_defaults(cmp_table, CMP_NOPTS, &c, &e);
    (void)st; /* the defaults are values of their kind */
    fs_opt_table t = {.opt = cmp_table, .n = CMP_NOPTS, .base = &c};
    const char *pos[2];
    fs_opt_args a = {.tables = &t, .ntables = 1, .pos = pos, .maxpos = 2};
    int rc = fs_cli_parse(&a, argc, argv, "compare", usage);
    if (rc >= 0)
        return rc;
    if (a.npos != 2) {
        fprintf(stderr, "fragsed compare: needs REPORT and EXPECTED.tsv (see fragsed compare "
                        "--help)\n");
        return 2;
    }
    fs_cmp cmp;
    if ((st = fs_cmp_read_expected(pos[1], c.size, &cmp, &e))) {
        fprintf(stderr, "fragsed compare: %s\n", e.msg);
        return fs_cli_exit_code(st);
    }
    if ((st = fs_cmp_eval(pos[0], pos[1], &cmp, &e))) {
        fprintf(stderr, "fragsed compare: %s\n", e.msg);
        fs_cmp_free(&cmp);
        return fs_cli_exit_code(st);
    }
    print_table(&cmp, c.markdown);
    printf("%s%zu of %zu rows pass (%s size)%s\n", c.markdown ? "\n" : "", cmp.npass, cmp.n,
           size_words[c.size], cmp.nmiss ? "; MISS above" : "");
    int code = cmp.nmiss ? 1 : 0;
    fs_cmp_free(&cmp);
    return code;
}
