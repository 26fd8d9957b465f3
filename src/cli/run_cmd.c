/* run_cmd.c: `fragsed run`: parse flags (and --config), create or resume a
 * run, loop over the cycles with a progress display, stop cleanly on SIGINT or
 * SIGTERM (checkpoint, exit 130), and print the summary. */
#include "cli.h"

#include <inttypes.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

static volatile sig_atomic_t stop_requested;

static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

static void help(void)
{
    printf("usage: fragsed run [--KEY VALUE | --KEY=VALUE]... [--config FILE]\n"
           "       fragsed run --resume DIR [--threads T] [--check]\n\n"
           "Runs fragmentation-sedimentation cycles (MODEL.md) and writes the run directory:\n"
           "params, cycles.csv, fragments.csv, packing.xyz, checkpoint.\n\n"
           "options (also accepted as 'key = value' lines in a --config file; flags win):\n");
    fs_params_help(stdout);
    printf("  --config FILE       read parameters from FILE ('key = value' lines, # comments)\n"
           "  --resume DIR        continue the run in DIR from its last checkpoint; gives the\n"
           "                      same bytes as an uninterrupted run\n"
           "  --quiet             no progress display\n"
           "  --help              this text\n\n"
           "With no options, runs the built-in default job (the demo).\n"
           "Exit status: 0 done, 2 bad input, 3 I/O error, 4 --check violation, 130 "
           "interrupted (a checkpoint was written; resume with --resume DIR).\n");
}

static int is_bool_key(const char *k)
{
    return !strcmp(k, "check") || !strcmp(k, "knife-shift") || !strcmp(k, "knife_shift") ||
           !strcmp(k, "dust-free") || !strcmp(k, "dust_free");
}

static void print_summary(fs_run *r)
{
    const fs_params *p = fs_run_params(r);
    fs_summary s;
    fs_run_summary(r, &s);
    int64_t from = fs_params_steady_from(p);
    double pc = (double)p->N * (double)p->cycles;
    printf("fragsed run: %s, L = %" PRId64 ", ell = %" PRId64 ", N = %" PRId64
           ", init = %s, seed = %" PRIu64 "\n",
           p->model, p->L, p->ell, p->N, p->init, p->seed);
    printf("  cycles:               %" PRId64 " in %.2f s (%.3g particle-cycles/s)\n",
           p->cycles, s.seconds, s.seconds > 0 ? pc / s.seconds : 0.0);
    if (s.rows) {
        printf("  steady state:         cycles %" PRId64 "..%" PRId64 " (%" PRId64 " rows)\n",
               from, p->cycles, s.rows);
        printf("  filling height h:     %.6g (sd %.3g over the rows)\n", s.h_mean, s.h_sd);
        printf("  solid fraction phi:   %.6g (sd %.3g)\n", s.phi_mean, s.phi_sd);
        printf("  fragments per cycle:  %.6g (mean mass %.4g)\n", s.fragments_mean,
               s.fragments_mean > 0 ? (double)p->N / s.fragments_mean : 0.0);
        printf("  coordination:         %.4f bonds per particle\n", s.coordination_mean);
    }
    if (p->dust_free)
        printf("  dust-free:            threshold m* = %u; %lld dust particles replaced by %lld "
               "duplicated chunks\n", s.mstar, (long long)s.dust_removed,
               (long long)s.chunks_duplicated);
    if (!fs_run_is_lattice(r))
        printf("  settling remedies:    %lld (frustrated steps, tilts, stalls, re-drops, "
               "freezes; sdd.md §4)\n", (long long)s.remedies);
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    double mib = (double)ru.ru_maxrss / 1024.0;
    printf("  peak memory:          %.1f MiB (%.1f bytes per particle)\n", mib,
           mib * 1048576.0 / (double)p->N);
    printf("  outputs:              %s/{params,cycles.csv,fragments.csv,%spacking.xyz,"
           "checkpoint}\n", p->out, p->save_initial ? "packing-0.xyz," : "");
}

int fs_cmd_run(int argc, char **argv)
{
    fs_params p;
    fs_params_default(&p);
    fs_error e;
    const char *config = NULL, *resume = NULL;
    int quiet = 0;
    int64_t threads_override = 0;
    int check_override = -1;
    int nflags = 0;

    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            help();
            return 0;
        }
        if (strncmp(a, "--", 2) != 0) {
            fprintf(stderr, "fragsed run: error: unexpected argument '%s' (options are "
                            "--KEY VALUE; fragsed run --help)\n", a);
            return 2;
        }
        char key[128];
        const char *val = NULL;
        const char *eq = strchr(a + 2, '=');
        size_t kl = eq ? (size_t)(eq - a - 2) : strlen(a + 2);
        if (kl >= sizeof key) {
            fprintf(stderr, "fragsed run: error: unknown option '%s'\n", a);
            return 2;
        }
        memcpy(key, a + 2, kl);
        key[kl] = 0;
        if (eq)
            val = eq + 1;
        if (!strcmp(key, "quiet")) {
            quiet = 1;
            continue;
        }
        if (!val) {
            if (is_bool_key(key) &&
                (i + 1 >= argc || (strcmp(argv[i + 1], "0") && strcmp(argv[i + 1], "1"))))
                val = "1";
            else if (i + 1 < argc)
                val = argv[++i];
            else {
                fprintf(stderr, "fragsed run: error: option --%s needs a value\n", key);
                return 2;
            }
        }
        if (!strcmp(key, "config")) {
            config = val;
            continue;
        }
        if (!strcmp(key, "resume")) {
            resume = val;
            continue;
        }
        if (fs_params_set(&p, key, val, &e)) {
            fprintf(stderr, "fragsed run: error: %s\n", e.msg);
            return 2;
        }
        /* on resume only --threads and --check may be given: count the others */
        if (!strcmp(key, "threads"))
            threads_override = p.threads;
        else if (!strcmp(key, "check"))
            check_override = (int)p.check;
        else
            nflags++;
    }

    fs_run *r = NULL;
    fs_status st;
    if (resume) {
        if (nflags > 0 || config) {
            fprintf(stderr, "fragsed run: error: --resume takes its parameters from the "
                            "checkpoint; only --threads and --check may be given with it\n");
            return 2;
        }
        fs_resume_opts ro;
        fs_resume_opts_default(&ro);
        ro.threads = threads_override;
        ro.check = check_override;
        st = fs_run_resume_with(resume, &ro, &r, &e);
    } else {
        if (config && fs_params_load(&p, config, &e)) {
            fprintf(stderr, "fragsed run: error: %s\n", e.msg);
            return 2;
        }
        st = fs_run_create(&p, &r, &e);
    }
    if (st) {
        fprintf(stderr, "fragsed run: error: %s\n", e.msg);
        return fs_cli_exit_code(st);
    }

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);

    const fs_params *rp = fs_run_params(r);
    fs_progress pr;
    fs_progress_start(&pr, fs_run_cycle(r), rp->cycles, quiet);
    while (!fs_run_done(r)) {
        if ((st = fs_run_step(r, &e)))
            break;
        int64_t nrows;
        const fs_row *rows = fs_run_rows(r, &nrows);
        fs_progress_update(&pr, fs_run_cycle(r), rows[nrows - 1].h);
        if (stop_requested && !fs_run_done(r)) {
            fs_progress_end(&pr);
            st = fs_run_checkpoint(r, &e);
            if (!st) {
                fprintf(stderr, "fragsed run: interrupted after cycle %" PRId64
                                "; checkpoint written; continue with: fragsed run --resume "
                                "%s\n", fs_run_cycle(r), rp->out);
                st = FS_EINTERRUPT;
            } else {
                fprintf(stderr, "fragsed run: error: %s\n", e.msg);
            }
            fs_run_destroy(r);
            return fs_cli_exit_code(st);
        }
    }
    fs_progress_end(&pr);
    if (!st)
        st = fs_run_finish(r, &e);
    if (st) {
        fprintf(stderr, "fragsed run: error: %s\n", e.msg);
        fs_run_destroy(r);
        return fs_cli_exit_code(st);
    }
    print_summary(r);
    fs_run_destroy(r);
    return 0;
}
