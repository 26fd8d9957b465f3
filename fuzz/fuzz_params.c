/* fuzz_params.c: the `key = value` parameter reader (--config files and the
 * params file of a run directory), then validation and formatting. */
#include "fuzz.h"
#include "internal.h"

#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = fs_fuzz_text(data, size);
    if (!text)
        return 0;
    fs_params p;
    fs_error e;
    fs_params_default(&p);
    if (fs_params_parse_text(&p, text, "fuzz", 0, &e) == FS_OK &&
        fs_params_validate(&p, &e) == FS_OK) {
        char buf[16384];
        fs_params_format_all(&p, buf, sizeof buf);
    }
    free(text);
    return 0;
}
