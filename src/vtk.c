/* vtk.c: a packing as VTK XML PolyData (.vtp, ASCII), for ParaView: the
 * centres as points, one vertex cell per point (so that every view shows
 * them), and point data: `radius` (0.5, the particle diameter being the
 * unit) and the packing's integer columns under the names of packing.xyz.
 * Numbers as %.17g (exact when read back).
 */
#include "xyz.h"

#include <inttypes.h>

static void vtk_emit(void *arg, double x, double y, double z)
{
    fprintf((FILE *)arg, "%.17g %.17g %.17g\n", x, y, z);
}

/* One DataArray of n integers: the values of column k, or 0 .. n-1 plus base
 * (k < 0: the vertex connectivity and offsets). */
static void vtk_ints(FILE *f, const fs_packing_out *o, int k, const char *name, int64_t base)
{
    fprintf(f, "        <DataArray type=\"Int64\" Name=\"%s\" format=\"ascii\">\n", name);
    for (uint64_t i = 0; i < o->h.n; i++) {
        int64_t v = (int64_t)i + base;
        if (k >= 0)
            v = o->ints[k] ? (int64_t)o->ints[k][i] : o->fill[k];
        fprintf(f, "%" PRId64 "%c", v, i % 16 == 15 || i + 1 == o->h.n ? '\n' : ' ');
    }
    fputs("        </DataArray>\n", f);
}

fs_status fs_vtk_write_packing(FILE *f, const fs_packing_out *o)
{
    const uint64_t n = o->h.n;
    fprintf(f,
            "<?xml version=\"1.0\"?>\n"
            "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
            "  <PolyData>\n"
            "    <Piece NumberOfPoints=\"%" PRIu64 "\" NumberOfVerts=\"%" PRIu64
            "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
            "      <Points>\n"
            "        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n",
            n, n);
    o->each(o->ctx, vtk_emit, f);
    fputs("        </DataArray>\n      </Points>\n      <PointData Scalars=\"radius\">\n"
          "        <DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n",
          f);
    for (uint64_t i = 0; i < n; i++)
        fputs(i % 16 == 15 || i + 1 == n ? "0.5\n" : "0.5 ", f);
    fputs("        </DataArray>\n", f);
    for (int k = 0; k < o->h.nint; k++)
        vtk_ints(f, o, k, o->h.int_names[k], 0);
    fputs("      </PointData>\n      <Verts>\n", f);
    vtk_ints(f, o, -1, "connectivity", 0);
    vtk_ints(f, o, -1, "offsets", 1);
    fputs("      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n", f);
    return ferror(f) ? FS_EIO : FS_OK;
}
