/* fault.h: test-only fault injection at named points.
 *
 * Tests that kill or interrupt fragsed must do it at an exact point, never
 * after a sleep or a poll (a loaded CI machine turns timing into flakes).  The
 * code calls fs_fault_point(NAME, K) at the points below; when the environment
 * variable FRAGSED_FAULT is `NAME:K:ACTION` and both match, the process acts
 * there and then.  Unset (every real run), a point costs one getenv.
 *
 * Points:
 *   run.after-cycle       K = the cycle just finished (its row and, when due,
 *                         its checkpoint are written)
 *   run.before-final      K = 1: packing.xyz is written, the final checkpoint
 *                         not yet
 *   checkpoint.write      K = the cycle the checkpoint is for: its temporary
 *                         file is half written, not yet renamed
 *   sweep.job-done        K = the K-th job this sweep process records as done
 * Actions:
 *   kill        SIGKILL to this process (a crash or power cut)
 *   int, term   SIGINT / SIGTERM to this process (Ctrl-C, a scheduler)
 *   kill-group  SIGKILL to this process's group (a sweep and all its jobs)
 *   int-parent  SIGINT to the parent process (a job interrupting its sweep)
 *   kill-parent SIGKILL to the parent process (a sweep killed under its jobs)
 *               (both only while the parent is a fragsed process)
 *   enospc      (where the point can fail) fail as a full disk would
 */
#ifndef FS_FAULT_H
#define FS_FAULT_H

#include <stdint.h>

#include <stddef.h>

void fs_fault_point(const char *name, int64_t k);
/* 1 when the point is armed with the action enospc: the caller then fails
 * with ENOSPC as if the disk were full. */
int fs_fault_fails(const char *name, int64_t k);
/* At a point inside an atomic write of data[n] to path: when armed, leave the
 * first half of it in path.tmp (the temporary file, as a crash mid-write
 * would), then act. */
void fs_fault_torn_write(const char *name, int64_t k, const char *path, const void *data, size_t n);

#endif
