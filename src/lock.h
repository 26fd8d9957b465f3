/* lock.h: one writer per directory.
 *
 * A run directory (and a sweep directory) is written by one process at a
 * time: two `fragsed run --resume DIR` at once would interleave cycles.csv and
 * fight over the fixed names of the temporary files.  fs_lock_dir takes an
 * exclusive flock on DIR/lock for as long as the descriptor stays open (the
 * lock dies with the process, so a crash never leaves a stale lock) and
 * records the holder's pid and start time in it, so that a second writer is
 * told who holds the directory.
 */
#ifndef FS_LOCK_H
#define FS_LOCK_H

#include "fragsed.h"

/* Lock dir/lock; *fd is the descriptor to keep open (-1 on failure).  Held by
 * another process: FS_EINVAL with a message naming its pid. */
fs_status fs_lock_dir(const char *dir, int *fd, fs_error *e);
/* The same lock for a process that only reads the directory (a resume of a
 * finished run): the holder's record in dir/lock is left as it is. */
fs_status fs_lock_dir_quiet(const char *dir, int *fd, fs_error *e);
/* Release the lock (fd < 0: nothing). */
void fs_lock_release(int fd);

#endif
