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
 * that was asked for (fs_rn_read_xyz_column) when the file has it, else NULL. */
typedef struct fs_rn_packing {
    size_t n;
    double *x, *y, *z;
    int64_t *prop;
    char prop_name[16]; /* the column read into prop ("" when none was asked for) */
    double Lx, Ly, Lz;
    char model[FS_NAME_MAX];
    int D;                /* 2 when the model is 2D or every y is equal, else 3 */
    int lattice;          /* 1 for lattice models */
    int64_t ell;          /* ell=... in the comment line, else from a `params` file
                    * beside the packing, else 0 */
    int64_t cycle;        /* cycle=... in the comment line (the packing's t), else -1 */
    char name[256];       /* the file's name without its directory, for messages */
    char properties[256]; /* the Properties= value ("" when absent; cut to fit) */
} fs_rn_packing;

/* Read a packing with the integer column `fragment` (or `frag`) when it has one. */
fs_status fs_rn_read_xyz(const char *path, fs_rn_packing *p, fs_error *e);
/* Read a packing and the integer column (type I, count 1 in Properties) called
 * column: "fragment" (also accepts "frag"), "cluster", or NULL for none. */
fs_status fs_rn_read_xyz_column(const char *path, const char *column, fs_rn_packing *p,
                                fs_error *e);
void fs_rn_packing_free(fs_rn_packing *p);

typedef enum fs_rn_color { FS_RN_HEIGHT = 0, FS_RN_FRAGMENT = 1, FS_RN_CLUSTER = 2 } fs_rn_color;
typedef enum fs_rn_view { FS_RN_SIDE = 0, FS_RN_TOP = 1, FS_RN_PERSPECTIVE = 2 } fs_rn_view;

typedef struct fs_rn_options {
    fs_rn_color color;
    fs_rn_view view;
    int slab;            /* 1: keep only particles with depth coordinate in [slab0, slab1] */
    double slab0, slab1; /* side: y, top: z, perspective: y */
    int width;           /* image width in pixels (height follows the packing) */
    int max_height;      /* cap on the image height; the scale shrinks to fit */
    int64_t ell;         /* knife period for --color fragment; 0: from the file */
    int zrange;          /* 1: height colours over [zlo, zhi] (d) instead of [0, the top] */
    double zlo, zhi;
    double frame_top;    /* side view: the frame's top (d); 0: the packing's own top */
    double scale_bar;    /* side and top views: a bar this long (d) below; 0: none */
    const char *caption; /* text below the picture ({model}, {ell}, {t}, {file} are
                          * replaced by the packing's); NULL: none */
} fs_rn_options;
void fs_rn_options_default(fs_rn_options *o);

typedef struct fs_rn_image {
    int w, h;
    unsigned char *rgb; /* w*h*3 bytes, row 0 at the top */
    size_t drawn;       /* particles drawn (in the slab, in front of the camera) */
    double scale;       /* pixels per particle diameter d (0: perspective) */
    int picture_h;      /* rows of the picture; the caption and scale bar lie below */
} fs_rn_image;

/* The caption template with the packing's values in place of {model},
 * {ell}, {t} and {file} ("?" for a value the file does not tell). */
void fs_rn_caption(const fs_rn_packing *p, const char *tmpl, char *out, size_t n);

/* Fragment colouring: the fragments the knife mesh of period ell would cut
 * from this packing (connected components of contacts, distance <= 1 + 1e-8,
 * inside each box ell^D); id[i] = smallest particle index of i's fragment. */
fs_status fs_rn_fragments(const fs_rn_packing *p, int64_t ell, int64_t *id, fs_error *e);

fs_status fs_rn_render(const fs_rn_packing *p, const fs_rn_options *o, fs_rn_image *img,
                       fs_error *e);
fs_status fs_rn_write_png(const fs_rn_image *img, const char *path, fs_error *e);
void fs_rn_image_free(fs_rn_image *img);

/* Panels side by side: n packings drawn with the options o, on a shared
 * frame (the highest top) and, unless o sets zrange, a shared height scale
 * [0, highest top]; cols panels per row (0: all in one row), gap pixels
 * between them.  drawn adds up the panels'. */
fs_status fs_rn_render_panels(const fs_rn_packing *p, size_t n, const fs_rn_options *o, int cols,
                              fs_rn_image *img, fs_error *e);

/* The 5 x 7 font (text.c) at magnification k: printable ASCII and ell. */
int fs_rn_text_width(const char *s, int k);
int fs_rn_text_height(int k);
void fs_rn_text(fs_rn_image *img, int x, int y, int k, const char *s, const unsigned char rgb[3]);

/* Read, render and write in one call. */
fs_status fs_rn_render_file(const char *xyz, const char *png, const fs_rn_options *o, fs_error *e);

#endif
