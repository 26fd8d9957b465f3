/* fault.c: test-only fault injection at named points (fault.h). */
#include "fault.h"

#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* The action named by FRAGSED_FAULT when it is NAME:K for this name and k. */
static const char *armed(const char *name, int64_t k)
{
    const char *spec = getenv("FRAGSED_FAULT");
    if (!spec || !*spec)
        return NULL;
    size_t n = strlen(name);
    if (strncmp(spec, name, n) != 0 || spec[n] != ':')
        return NULL;
    char *end = NULL;
    long long want = strtoll(spec + n + 1, &end, 10);
    if (end == spec + n + 1 || *end != ':' || want != k)
        return NULL;
    return end + 1;
}

/* The *-parent actions are for a job of a sweep: act only while the parent
 * is still the fragsed that started us (an orphaned job's parent is some
 * reaper, which must never be signalled). */
static int parent_is_fragsed(void)
{
    char path[64], comm[64] = "";
    snprintf(path, sizeof path, "/proc/%ld/comm", (long)getppid());
    FILE *f = fopen(path, "r");
    if (!f)
        return 0;
    int ok = fgets(comm, sizeof comm, f) && !strcmp(comm, "fragsed\n");
    fclose(f);
    return ok && getppid() != 1;
}

static void act(const char *action)
{
    if (!strcmp(action, "kill"))
        raise(SIGKILL);
    else if (!strcmp(action, "int"))
        raise(SIGINT);
    else if (!strcmp(action, "term"))
        raise(SIGTERM);
    else if (!strcmp(action, "kill-group"))
        kill(0, SIGKILL);
    else if (!strcmp(action, "int-parent") && parent_is_fragsed())
        kill(getppid(), SIGINT);
    else if (!strcmp(action, "kill-parent") && parent_is_fragsed())
        kill(getppid(), SIGKILL);
}

void fs_fault_point(const char *name, int64_t k)
{
    const char *action = armed(name, k);
    if (action)
        act(action);
}

int fs_fault_fails(const char *name, int64_t k)
{
    const char *action = armed(name, k);
    return action && !strcmp(action, "enospc");
}

void fs_fault_torn_write(const char *name, int64_t k, const char *path, const void *data, size_t n)
{
    const char *action = armed(name, k);
    if (!action)
        return;
    char tmp[8192];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "wb");
    if (f) {
        fwrite(data, 1, n / 2, f);
        fflush(f);
        fsync(fileno(f));
        fclose(f);
    }
    act(action);
}
