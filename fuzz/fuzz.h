/* fuzz.h: what every fuzz target shares.  A target defines
 * LLVMFuzzerTestOneInput; under libFuzzer (make fuzz, clang) the fuzzer calls
 * it, and in every other build replay.c calls it on each file of the corpus,
 * so the corpus and every crash input found so far run as a regression test. */
#ifndef FS_FUZZ_H
#define FS_FUZZ_H

#include <stddef.h>
#include <stdint.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* A private scratch directory for targets that read files (created once per
 * process, removed at exit). */
const char *fs_fuzz_dir(void);
/* data[size] as a NUL-terminated string (malloc'd; NULL when out of memory). */
char *fs_fuzz_text(const uint8_t *data, size_t size);
/* Write data[size] to fs_fuzz_dir()/name; returns the path (static storage). */
const char *fs_fuzz_file(const char *name, const uint8_t *data, size_t size);

#endif
