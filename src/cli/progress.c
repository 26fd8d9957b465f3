/* progress.c: progress on stderr.  On a terminal, one line redrawn in place
 * (bar, cycle, h, ETA), at most ten times a second; otherwise a plain line
 * at every 10% and at least every 30 s, so logs stay short. */
#include "cli.h"
#include "internal.h"

#include <stdio.h>
#include <unistd.h>

void fs_progress_start(fs_progress *pr, int64_t first, int64_t total, int quiet)
{
    pr->tty = isatty(2);
    pr->quiet = quiet;
    pr->t0 = pr->last = fs_now();
    pr->first = first;
    pr->total = total;
    pr->last_pct = -1;
}

void fs_progress_update(fs_progress *pr, int64_t done, double h)
{
    if (pr->quiet || pr->total <= 0)
        return;
    double now = fs_now();
    double el = now - pr->t0;
    double rate = done > pr->first ? el / (double)(done - pr->first) : 0;
    double eta = rate * (double)(pr->total - done);
    char e1[32], e2[32];
    fs_hms(e1, sizeof e1, el);
    fs_hms(e2, sizeof e2, eta);
    int pct = (int)(100 * done / pr->total);
    if (pr->tty) {
        if (now - pr->last < 0.1 && done < pr->total)
            return;
        pr->last = now;
        char bar[41];
        int fill = (int)(40 * done / pr->total);
        for (int i = 0; i < 40; i++)
            bar[i] = i < fill ? '#' : '.';
        bar[40] = 0;
        fprintf(stderr, "\r[%s] %3d%% cycle %lld/%lld  h=%-9.4g elapsed %s  ETA %s  ", bar, pct,
                (long long)done, (long long)pr->total, h, e1, e2);
    } else {
        if (pct / 10 == pr->last_pct / 10 && now - pr->last < 30 && done < pr->total)
            return;
        pr->last = now;
        pr->last_pct = pct;
        fprintf(stderr, "fragsed: cycle %lld/%lld (%d%%) h=%.6g elapsed %s ETA %s\n",
                (long long)done, (long long)pr->total, pct, h, e1, e2);
    }
    fflush(stderr);
}

void fs_progress_end(fs_progress *pr)
{
    if (!pr->quiet && pr->tty)
        fputc('\n', stderr);
}
