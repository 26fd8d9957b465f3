/* render.h: shaded pictures of packings (extended XYZ) as PNG images.
 *
 * One pass over the particles with a depth buffer: each sphere (disk, site)
 * is drawn as a screen-space impostor whose depth and shading come from the
 * sphere equation, so the cost is O(N + pixels covered) and 10^6 particles
 * take well under a second.  Library code: returns fs_status, never prints.
 */
#ifndef FS_RENDER_H
#define FS_RENDER_H

#include "fragsed.h"

#include <stddef.h>
#include <stdint.h>

/* A packing read from extended XYZ.  prop is the per-particle integer column
 * named fragment, cluster or frag when the file has one (else NULL). */
typedef struct fs_rn_packing {
    size_t n;
    double *x, *y, *z;
    int64_t *prop;
    double Lx, Ly, Lz;
    char model[FS_NAME_MAX];
    int D;       /* 2 when the model is 2D or every y is equal, else 3 */
    int lattice; /* 1 for lattice models */
    int64_t ell; /* ell=... in the comment line, else from a `params` file
                       * beside the packing, else 0 */
} fs_rn_packing;

fs_status fs_rn_read_xyz(const char *path, fs_rn_packing *p, fs_error *e);
void fs_rn_packing_free(fs_rn_packing *p);

typedef enum fs_rn_color { FS_RN_HEIGHT = 0, FS_RN_FRAGMENT = 1 } fs_rn_color;
typedef enum fs_rn_view { FS_RN_SIDE = 0, FS_RN_TOP = 1, FS_RN_PERSPECTIVE = 2 } fs_rn_view;

typedef struct fs_rn_options {
    fs_rn_color color;
    fs_rn_view view;
    int slab;            /* 1: keep only particles with depth coordinate in [slab0, slab1] */
    double slab0, slab1; /* side: y, top: z, perspective: y */
    int width;           /* image width in pixels (height follows the packing) */
    int max_height;      /* cap on the image height; the scale shrinks to fit */
    int64_t ell;         /* knife period for --color fragment; 0: from the file */
} fs_rn_options;
void fs_rn_options_default(fs_rn_options *o);

typedef struct fs_rn_image {
    int w, h;
    unsigned char *rgb; /* w*h*3 bytes, row 0 at the top */
} fs_rn_image;

/* Fragment colouring: the fragments the knife mesh of period ell would cut
 * from this packing (connected components of contacts, distance <= 1 + 1e-8,
 * inside each box ell^D); id[i] = smallest particle index of i's fragment. */
fs_status fs_rn_fragments(const fs_rn_packing *p, int64_t ell, int64_t *id, fs_error *e);

fs_status fs_rn_render(const fs_rn_packing *p, const fs_rn_options *o, fs_rn_image *img,
                       fs_error *e);
fs_status fs_rn_write_png(const fs_rn_image *img, const char *path, fs_error *e);
void fs_rn_image_free(fs_rn_image *img);

/* Read, render and write in one call. */
fs_status fs_rn_render_file(const char *xyz, const char *png, const fs_rn_options *o, fs_error *e);

#endif
