/* fuzz_sweep.c: the sweep-file reader (axes, ranges, lists, job expansion). */
#include "fuzz.h"
#include "sweep/sweep.h"

#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = fs_fuzz_text(data, size);
    if (!text)
        return 0;
    fs_sweep sw;
    fs_error e;
    if (fs_sweep_parse(text, "fuzz", &sw, &e) == FS_OK)
        fs_sweep_free(&sw);
    free(text);
    return 0;
}
