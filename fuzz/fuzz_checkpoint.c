/* fuzz_checkpoint.c: the checkpoint reader and the model loaders behind
 * `fragsed run --resume`.  The input's last 4 bytes are replaced by the CRC-32
 * of the rest, so that the fuzzer explores the contents instead of stopping at
 * the checksum: a CRC-valid checkpoint must be held to the same rules as an
 * initial packing (issue 12). */
#include "fuzz.h"
#include "fragsed.h"

#include <stdlib.h>
#include <string.h>
#include <zlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 16 || size > ((size_t)1 << 24))
        return 0;
    uint8_t *buf = malloc(size);
    if (!buf)
        return 0;
    memcpy(buf, data, size);
    uint32_t crc = (uint32_t)crc32(0L, buf, (uInt)(size - 4));
    memcpy(buf + size - 4, &crc, 4);
    fs_fuzz_file("checkpoint", buf, size);
    free(buf);
    fs_run *r = NULL;
    fs_error e;
    if (fs_run_resume(fs_fuzz_dir(), 1, &r, &e) == FS_OK)
        fs_run_destroy(r);
    return 0;
}
