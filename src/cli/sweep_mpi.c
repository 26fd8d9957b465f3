/* sweep_mpi.c: `fragsed-mpi sweep`: the sweep of `fragsed sweep` spread over
 * MPI ranks and nodes (docs/sweep.md).
 *
 * Rank 0 prepares the sweep (the same code as the local sweep: expansion,
 * validation, directory, lock, scan), keeps the queue, hands out jobs one at
 * a time to whichever rank asks (a rank asks whenever one of its --jobs slots
 * is free), records the results in DIR/sweep/status.tsv and shows the
 * progress.  Every rank, rank 0 included, runs its jobs as child processes of
 * the `fragsed` binary next to this one (fork/exec, as the local sweep does),
 * so a crashing job takes neither its rank nor the sweep down.  The sweep
 * directory must be on a file system that every rank sees.
 *
 * Messages (tags below) are small arrays of doubles; rank 0 never blocks in a
 * receive, it polls with MPI_Iprobe and waitpid every few milliseconds.
 */
#include "internal.h"
#include "sweep/sweep.h"

#include <errno.h>
#include <mpi.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

enum {
    TAG_REQ = 1, /* worker -> 0: a slot is free */
    TAG_JOB,     /* 0 -> worker: {job} or {-1}: no more jobs */
    TAG_DONE,    /* worker -> 0: {job, exit code, seconds, started} */
    TAG_ABORT,   /* 0 -> worker: stop: forward the signal to the jobs */
    TAG_BYE,     /* worker -> 0: nothing running, nothing more to ask */
    TAG_FIN      /* 0 -> worker: {exit code of the sweep} */
};

#define HOST_LEN 64
#define CODE_NOT_STARTED (-1000)

static volatile sig_atomic_t stop_sig;

static void on_signal(int sig) { stop_sig = sig; }

struct slot {
    pid_t pid;
    long job;
    double t0;
};

static void nap(void)
{
    struct timespec ts = {0, 3 * 1000 * 1000};
    nanosleep(&ts, NULL);
}

/* Reap the slots whose process ended; calls done(job, code, seconds) for each. */
typedef void (*done_fn)(void *ctx, long job, int code, double seconds);
static int reap(struct slot *slots, long nslots, done_fn done, void *ctx)
{
    int n = 0;
    for (long s = 0; s < nslots; s++) {
        int wst;
        if (!slots[s].pid || waitpid(slots[s].pid, &wst, WNOHANG) != slots[s].pid)
            continue;
        int code = WIFEXITED(wst) ? WEXITSTATUS(wst) : -WTERMSIG(wst);
        long job = slots[s].job;
        double secs = fs_now() - slots[s].t0;
        slots[s].pid = 0;
        done(ctx, job, code, secs);
        n++;
    }
    return n;
}

static void forward(struct slot *slots, long nslots, int sig)
{
    for (long s = 0; s < nslots; s++)
        if (slots[s].pid)
            kill(slots[s].pid, sig == SIGHUP ? SIGTERM : sig);
}

static long free_slot(const struct slot *slots, long nslots)
{
    for (long s = 0; s < nslots; s++)
        if (!slots[s].pid)
            return s;
    return -1;
}

/* ------------------------------------------------------------- workers */

struct worker {
    const char *dir, *bin;
    fs_sweep *sw;
    int64_t threads;
};

static void worker_done(void *ctx, long job, int code, double seconds)
{
    (void)ctx;
    double msg[4] = {(double)job, (double)code, seconds, 1};
    MPI_Send(msg, 4, MPI_DOUBLE, 0, TAG_DONE, MPI_COMM_WORLD);
}

static int worker(struct worker *w, long nslots)
{
    struct slot *slots = calloc((size_t)nslots, sizeof *slots);
    if (!slots)
        MPI_Abort(MPI_COMM_WORLD, 5);
    int nomore = 0, stop = 0, waiting = 0;
    for (;;) {
        int busy = reap(slots, nslots, worker_done, w);
        if (stop_sig && !stop) {
            stop = 1;
            forward(slots, nslots, stop_sig);
        }
        long s = free_slot(slots, nslots);
        if (!nomore && !stop && s >= 0 && !waiting) {
            double req = 0;
            MPI_Send(&req, 1, MPI_DOUBLE, 0, TAG_REQ, MPI_COMM_WORLD);
            waiting = 1;
        }
        int flag;
        MPI_Status ms;
        MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &ms);
        while (flag) {
            busy = 1;
            double msg[4];
            MPI_Recv(msg, 4, MPI_DOUBLE, 0, ms.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
            if (ms.MPI_TAG == TAG_JOB) {
                waiting = 0;
                long job = (long)msg[0];
                if (job < 0 || (size_t)job >= w->sw->njobs) {
                    nomore = 1;
                } else if (stop || (s = free_slot(slots, nslots)) < 0) {
                    double back[4] = {(double)job, CODE_NOT_STARTED, 0, 0};
                    MPI_Send(back, 4, MPI_DOUBLE, 0, TAG_DONE, MPI_COMM_WORLD);
                } else {
                    pid_t pid;
                    int resumed;
                    fs_error e;
                    if (fs_sweep_spawn(w->bin, w->dir, &w->sw->jobs[job], w->threads, &pid,
                                       &resumed, &e)) {
                        worker_done(w, job, 127, 0);
                    } else {
                        slots[s] = (struct slot){.pid = pid, .job = job, .t0 = fs_now()};
                    }
                }
            } else if (ms.MPI_TAG == TAG_ABORT) {
                if (!stop)
                    forward(slots, nslots, (int)msg[0]);
                stop = 1;
            }
            MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &ms);
        }
        int running = 0;
        for (long k = 0; k < nslots; k++)
            running += slots[k].pid != 0;
        if ((nomore || stop) && !running && !waiting)
            break;
        if (!busy)
            nap();
    }
    free(slots);
    double bye = 0;
    MPI_Send(&bye, 1, MPI_DOUBLE, 0, TAG_BYE, MPI_COMM_WORLD);
    for (;;) {
        double msg[4];
        MPI_Status ms;
        MPI_Recv(msg, 4, MPI_DOUBLE, 0, MPI_ANY_TAG, MPI_COMM_WORLD, &ms);
        if (ms.MPI_TAG == TAG_FIN)
            return (int)msg[0];
    }
}

/* -------------------------------------------------------------- rank 0 */

struct master {
    const char *dir;
    fs_sweep *sw;
    fs_sweep_rows *rows; /* per job, for the progress */
    int quiet, tty, dirty;
    char (*hosts)[HOST_LEN];
};

static void record(struct master *m, long job, int code, double seconds)
{
    fs_sweep_job *j = &m->sw->jobs[job];
    m->dirty = 1;
    if (code == CODE_NOT_STARTED) {
        j->state = FS_SWEEP_PENDING;
        return;
    }
    j->exit_code = code;
    j->seconds = seconds;
    if (code == 0 && fs_sweep_job_disk(m->dir, j) == FS_SWEEP_DISK_FINISHED) {
        j->state = FS_SWEEP_DONE;
        if (!m->quiet && !m->tty)
            fprintf(stderr, "fragsed-mpi sweep: done %s on %s (%.1f s)\n", j->name, j->where,
                    seconds);
    } else if (code == 130 || code == -SIGTERM || code == -SIGINT) {
        j->state = FS_SWEEP_INTERRUPTED;
    } else {
        j->state = FS_SWEEP_FAILED;
        char tail[512];
        fs_sweep_log_tail(m->dir, j, tail, sizeof tail);
        fprintf(stderr,
                "%sfragsed-mpi sweep: job %s on %s failed (%s %d); log %s/sweep/log/%s.log"
                "%s%s\n",
                m->tty ? "\r\033[K" : "", j->name, j->where, code < 0 ? "signal" : "exit",
                code < 0 ? -code : code, m->dir, j->name, tail[0] ? ": " : "", tail);
    }
}

static void master_done(void *ctx, long job, int code, double seconds)
{
    record(ctx, job, code, seconds);
}

static void progress(struct master *m, double elapsed, double work0)
{
    fs_sweep_tally t;
    memset(&t, 0, sizeof t);
    t.total = m->sw->njobs;
    for (size_t i = 0; i < m->sw->njobs; i++) {
        fs_sweep_job *j = &m->sw->jobs[i];
        t.work_total += j->work;
        t.done += j->state == FS_SWEEP_DONE;
        t.running += j->state == FS_SWEEP_RUNNING;
        t.failed += j->state == FS_SWEEP_FAILED;
        t.interrupted += j->state == FS_SWEEP_INTERRUPTED;
        if (j->state == FS_SWEEP_DONE)
            t.work_done += j->work;
        else if (j->state == FS_SWEEP_RUNNING)
            t.work_done += j->work * fs_sweep_job_fraction(m->dir, j, &m->rows[i]);
    }
    t.work_done0 = work0;
    t.elapsed = elapsed;
    char line[512];
    fs_sweep_progress_text(&t, line, sizeof line);
    fprintf(stderr, m->tty ? "\r%s-mpi\033[K" : "%s (mpi)\n", line);
}

/* The loop state of rank 0. */
struct queue {
    const char *bin;
    int64_t threads;
    long nslots;
    int size;
    size_t *queue, nq, qi;
    struct slot *slots;
    char *bye, *aborted; /* per rank: said goodbye, was told to stop */
    int workers_left, stop, io_error;
};

/* A stop signal: forward it to the local jobs and tell every rank once. */
static void master_stop(struct master *m, struct queue *q)
{
    q->stop = stop_sig;
    if (!m->quiet)
        fprintf(stderr,
                "%sfragsed-mpi sweep: stopping: the running jobs write their "
                "checkpoints\n",
                m->tty ? "\r\033[K" : "");
    forward(q->slots, q->nslots, q->stop);
    for (int r = 1; r < q->size; r++)
        if (!q->bye[r] && !q->aborted[r]) {
            double msg[4] = {(double)q->stop, 0, 0, 0};
            MPI_Send(msg, 4, MPI_DOUBLE, r, TAG_ABORT, MPI_COMM_WORLD);
            q->aborted[r] = 1;
        }
}

/* Start queued jobs in rank 0's own free slots; 1 when one was taken. */
static int master_spawn(struct master *m, struct queue *q)
{
    fs_sweep *sw = m->sw;
    fs_error e;
    int busy = 0;
    long s;
    while (!q->stop && q->qi < q->nq && (s = free_slot(q->slots, q->nslots)) >= 0) {
        size_t k = q->queue[q->qi++];
        fs_sweep_job *j = &sw->jobs[k];
        pid_t pid;
        int resumed;
        snprintf(j->where, sizeof j->where, "%s:rank0", m->hosts[0]);
        m->dirty = busy = 1;
        if (fs_sweep_spawn(q->bin, m->dir, j, q->threads, &pid, &resumed, &e)) {
            fprintf(stderr, "fragsed-mpi sweep: job %s not started: %s\n", j->name, e.msg);
            j->state = FS_SWEEP_FAILED;
            j->exit_code = -1;
            continue;
        }
        q->slots[s] = (struct slot){.pid = pid, .job = (long)k, .t0 = fs_now()};
        j->state = FS_SWEEP_RUNNING;
    }
    return busy;
}

/* Answer the messages of the workers; 1 when there was one. */
static int master_messages(struct master *m, struct queue *q)
{
    fs_sweep *sw = m->sw;
    int flag, busy = 0;
    MPI_Status ms;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &ms);
    while (flag) {
        busy = 1;
        double msg[4];
        int r = ms.MPI_SOURCE;
        MPI_Recv(msg, 4, MPI_DOUBLE, r, ms.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        if (ms.MPI_TAG == TAG_REQ) {
            double job = -1;
            if (!q->stop && q->qi < q->nq) {
                size_t k = q->queue[q->qi++];
                job = (double)k;
                sw->jobs[k].state = FS_SWEEP_RUNNING;
                snprintf(sw->jobs[k].where, sizeof sw->jobs[k].where, "%s:rank%d", m->hosts[r], r);
                m->dirty = 1;
            }
            double out[4] = {job, 0, 0, 0};
            MPI_Send(out, 4, MPI_DOUBLE, r, TAG_JOB, MPI_COMM_WORLD);
        } else if (ms.MPI_TAG == TAG_DONE) {
            long job = (long)msg[0];
            if (job >= 0 && (size_t)job < sw->njobs)
                record(m, job, (int)msg[1], msg[2]);
        } else if (ms.MPI_TAG == TAG_BYE) {
            q->bye[r] = 1;
            q->workers_left--;
        }
        MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &ms);
    }
    return busy;
}

/* The closing message, the exit status, and the FIN message to every rank. */
static int master_finish(struct master *m, const struct queue *q, double t0)
{
    fs_sweep *sw = m->sw;
    if (m->tty)
        fputc('\n', stderr);
    size_t done = 0, failed = 0, inter = 0;
    for (size_t i = 0; i < sw->njobs; i++) {
        done += sw->jobs[i].state == FS_SWEEP_DONE;
        failed += sw->jobs[i].state == FS_SWEEP_FAILED;
        inter += sw->jobs[i].state == FS_SWEEP_INTERRUPTED;
    }
    int code;
    if (q->stop || inter) {
        fprintf(stderr,
                "fragsed-mpi sweep: interrupted: %zu of %zu jobs done, %zu interrupted "
                "(checkpoints written), %zu failed; continue with: fragsed-mpi sweep "
                "--resume %s\n",
                done, sw->njobs, inter, failed, m->dir);
        code = 130;
    } else if (failed) {
        fprintf(stderr,
                "fragsed-mpi sweep: %zu of %zu jobs failed (%s/sweep/status.tsv); "
                "'--resume %s' reruns them\n",
                failed, sw->njobs, m->dir, m->dir);
        code = 1;
    } else {
        if (!m->quiet)
            fprintf(stderr,
                    "fragsed-mpi sweep: all %zu jobs done in %.1f s on %d ranks (%ld "
                    "at a time each, %lld threads per job); run directories %s/NAME\n",
                    sw->njobs, fs_now() - t0, q->size, q->nslots, (long long)q->threads, m->dir);
        code = q->io_error ? 3 : 0;
    }
    for (int r = 1; r < q->size; r++) {
        double msg[4] = {(double)code, 0, 0, 0};
        MPI_Send(msg, 4, MPI_DOUBLE, r, TAG_FIN, MPI_COMM_WORLD);
    }
    return code;
}

static int master(struct master *m, const char *bin, int64_t threads, long nslots, int size)
{
    fs_sweep *sw = m->sw;
    struct queue q = {
        .bin = bin, .threads = threads, .nslots = nslots, .size = size, .workers_left = size - 1};
    q.queue = malloc((sw->njobs ? sw->njobs : 1) * sizeof *q.queue);
    q.slots = calloc((size_t)nslots, sizeof *q.slots);
    q.bye = calloc((size_t)size, 1);
    q.aborted = calloc((size_t)size, 1);
    if (!q.queue || !q.slots || !q.bye || !q.aborted)
        MPI_Abort(MPI_COMM_WORLD, 5);
    q.nq = fs_sweep_queue(sw, q.queue);
    double work0 = 0;
    for (size_t i = 0; i < sw->njobs; i++) {
        if (sw->jobs[i].state == FS_SWEEP_DONE)
            work0 += sw->jobs[i].work;
        else
            work0 += sw->jobs[i].work * fs_sweep_job_fraction(m->dir, &sw->jobs[i], &m->rows[i]);
    }
    double t0 = fs_now(), last = 0;
    fs_error e;
    for (;;) {
        int busy = reap(q.slots, nslots, master_done, m);
        if (stop_sig && !q.stop)
            master_stop(m, &q);
        busy |= master_spawn(m, &q);
        busy |= master_messages(m, &q);
        if (m->dirty) {
            if (fs_sweep_write_status(m->dir, sw, &e) && !q.io_error) {
                fprintf(stderr, "fragsed-mpi sweep: error: %s\n", e.msg);
                q.io_error = 1;
            }
            m->dirty = 0;
        }
        int running = 0;
        for (long k = 0; k < nslots; k++)
            running += q.slots[k].pid != 0;
        if (!q.workers_left && !running && (q.stop || q.qi >= q.nq))
            break;
        double now = fs_now();
        if (!m->quiet && now - last >= (m->tty ? 0.5 : 30)) {
            progress(m, now - t0, work0);
            last = now;
        }
        if (!busy)
            nap();
    }
    int code = master_finish(m, &q, t0);
    free(q.queue);
    free(q.slots);
    free(q.bye);
    free(q.aborted);
    return code;
}

/* ---------------------------------------------------------------- main */

struct setup {
    double code, jobs, threads, quiet;
    char dir[FS_PATH_MAX];
};

/* Rank 0: parse, prepare the sweep (sw, *lock_fd) and fill su for the
 * others; su->code: 0 go on, -1 done (help), else the exit status. */
static void setup(int argc, char **argv, struct setup *su, fs_sweep *sw, int *lock_fd)
{
    fs_sweep_opts o;
    fs_error e;
    su->code = 0;
    if (argc < 2 || strcmp(argv[1], "sweep") != 0) {
        if (argc >= 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h"))) {
            fs_sweep_help(stdout, "fragsed-mpi");
            su->code = -1;
        } else {
            fprintf(stderr, "fragsed-mpi: error: usage: mpirun -n RANKS fragsed-mpi sweep "
                            "SWEEPFILE --out DIR (fragsed-mpi sweep --help)\n");
            su->code = 2;
        }
        return;
    }
    if (fs_sweep_opts_parse(argc - 1, argv + 1, &o, &e)) {
        fprintf(stderr, "fragsed-mpi sweep: error: %s\n", e.msg);
        su->code = 2;
        return;
    }
    if (o.help) {
        fs_sweep_help(stdout, "fragsed-mpi");
        su->code = -1;
        return;
    }
    char bin[FS_PATH_MAX];
    fs_status st = fs_sweep_self_bin("fragsed", bin, sizeof bin, &e);
    if (!st)
        st = fs_sweep_prepare(&o, sw, lock_fd, &e);
    if (st) {
        fprintf(stderr, "fragsed-mpi sweep: error: %s\n", e.msg);
        su->code = st == FS_EINVAL ? 2 : st == FS_EIO ? 3 : 5;
        return;
    }
    snprintf(su->dir, sizeof su->dir, "%s", o.out);
    su->threads = (double)(o.threads ? o.threads : (sw->threads ? sw->threads : 1));
    su->jobs = (double)(o.jobs ? o.jobs : 1);
    su->quiet = o.quiet;
    for (size_t i = 0; i < sw->njobs; i++)
        if (sw->jobs[i].state != FS_SWEEP_DONE && sw->jobs[i].recorded == FS_SWEEP_RUNNING)
            fprintf(stderr,
                    "fragsed-mpi sweep: job %s was running%s%s when the "
                    "sweep stopped (its rank or process died, or the sweep "
                    "was killed); it is resumed\n",
                    sw->jobs[i].name, sw->jobs[i].where[0] ? " on " : "", sw->jobs[i].where);
}

int main(int argc, char **argv)
{
    MPI_Init(&argc, &argv);
    int rank, size;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);

    char host[HOST_LEN] = "unknown";
    gethostname(host, sizeof host - 1);
    char(*hosts)[HOST_LEN] = rank == 0 ? calloc((size_t)size, HOST_LEN) : NULL;
    MPI_Gather(host, HOST_LEN, MPI_CHAR, hosts, HOST_LEN, MPI_CHAR, 0, MPI_COMM_WORLD);

    struct setup su;
    memset(&su, 0, sizeof su);
    fs_sweep sw;
    memset(&sw, 0, sizeof sw);
    int lock_fd = -1;
    fs_error e;
    if (rank == 0)
        setup(argc, argv, &su, &sw, &lock_fd);
    MPI_Bcast(&su, (int)sizeof su, MPI_BYTE, 0, MPI_COMM_WORLD);
    if (su.code != 0) {
        free(hosts);
        MPI_Finalize();
        return su.code < 0 ? 0 : (int)su.code;
    }
    char bin[FS_PATH_MAX];
    int code;
    if (rank == 0) {
        if (fs_sweep_self_bin("fragsed", bin, sizeof bin, &e))
            MPI_Abort(MPI_COMM_WORLD, 2);
        fs_sweep_rows *rows = calloc(sw.njobs, sizeof *rows);
        if (!rows)
            MPI_Abort(MPI_COMM_WORLD, 5);
        struct master m = {.dir = su.dir,
                           .sw = &sw,
                           .rows = rows,
                           .quiet = (int)su.quiet,
                           .tty = isatty(2) && !su.quiet,
                           .hosts = hosts};
        code = master(&m, bin, (int64_t)su.threads, (long)su.jobs, size);
        free(rows);
        close(lock_fd);
    } else {
        /* The workers read the job list that rank 0 has written. */
        if (fs_sweep_self_bin("fragsed", bin, sizeof bin, &e) ||
            fs_sweep_open_dir(su.dir, &sw, &e)) {
            fprintf(stderr, "fragsed-mpi sweep: rank %d on %s: error: %s\n", rank, host, e.msg);
            MPI_Abort(MPI_COMM_WORLD, 2);
        }
        struct worker w = {.dir = su.dir, .bin = bin, .sw = &sw, .threads = (int64_t)su.threads};
        code = worker(&w, (long)su.jobs);
    }
    fs_sweep_free(&sw);
    free(hosts);
    MPI_Finalize();
    return code;
}
