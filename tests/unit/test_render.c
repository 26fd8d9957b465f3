/* test_render.c: the renderer on hand-made packings whose pictures are known:
 * expected colours at expected pixels (read back from the PNG with libpng),
 * depth ordering, fragment colouring, and the documented errors. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "analysis/render.h"

#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* snprintf into a fixed buffer, failing the test instead of truncating. */
#define PATHF(buf, ...)                                                                            \
    do {                                                                                           \
        if ((size_t)snprintf(buf, sizeof buf, __VA_ARGS__) >= sizeof buf)                          \
            fail_msg("path too long");                                                             \
    } while (0)

static char tmpdir[64];

static int setup(void **state)
{
    (void)state;
    strcpy(tmpdir, "/tmp/fs_test_render_XXXXXX");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[128];
    PATHF(cmd, "rm -rf '%s'", tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}

static void write_xyz(const char *path, const char *header, const char *body)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(header, f);
    fputs(body, f);
    fclose(f);
}

/* Read a PNG back as 8-bit RGB with libpng's simplified API. */
static unsigned char *read_png(const char *path, int *w, int *h)
{
    png_image im;
    memset(&im, 0, sizeof im);
    im.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&im, path))
        return NULL;
    im.format = PNG_FORMAT_RGB;
    unsigned char *buf = malloc(PNG_IMAGE_SIZE(im));
    if (!buf || !png_image_finish_read(&im, NULL, buf, 0, NULL)) {
        free(buf);
        png_image_free(&im);
        return NULL;
    }
    *w = (int)im.width;
    *h = (int)im.height;
    return buf;
}

static const unsigned char *px(const unsigned char *img, int w, int x, int y)
{
    return img + 3 * ((size_t)y * (size_t)w + (size_t)x);
}

static int near(const unsigned char *p, int r, int g, int b, int tol)
{
    return abs(p[0] - r) <= tol && abs(p[1] - g) <= tol && abs(p[2] - b) <= tol;
}

/* 2D lattice, L = 8, sites (0,0), (3,2), (7,5): at width 80 the scale is 10
 * pixels per site and the image 80 x 60 (top of the highest site at 6).  A
 * site's square is filled with the height colour: t = z_c / 6, viridis-like
 * ramp, so (0,0) at t = 1/12 is (65, 28, 102) and (7,5) at t = 11/12 is
 * (200, 221, 57) within 2; an empty site stays white. */
static void test_lattice2d_pixels(void **state)
{
    (void)state;
    char p[128], png[128];
    PATHF(p, "%s/l2.xyz", tmpdir);
    PATHF(png, "%s/l2.png", tmpdir);
    write_xyz(p,
              "3\nLattice=\"8 0 0 0 1 0 0 0 6\" Properties=species:S:1:pos:R:3 pbc=\"T F F\" "
              "model=lattice2d\n",
              "X 0.5 0 0.5\nX 3.5 0 2.5\nX 7.5 0 5.5\n");
    fs_rn_options o;
    fs_rn_options_default(&o);
    o.width = 80;
    fs_error e;
    assert_int_equal(fs_rn_render_file(p, png, &o, &e), FS_OK);
    int w, h;
    unsigned char *img = read_png(png, &w, &h);
    assert_non_null(img);
    assert_int_equal(w, 80);
    assert_int_equal(h, 60);
    /* site (0,0): columns 0..9, rows 50..59; its centre pixel (5, 55) */
    assert_true(near(px(img, w, 5, 55), 65, 28, 102, 2));
    /* site (7,5): columns 70..79, rows 0..9 */
    assert_true(near(px(img, w, 75, 5), 200, 221, 57, 2));
    /* site (3,2): columns 30..39, rows 30..39, colour at t = 2.5/6 */
    const unsigned char *q = px(img, w, 35, 35);
    assert_false(near(q, 255, 255, 255, 0));
    assert_true(q[1] > q[0]); /* teal: green above red */
    /* empty sites: (2,0) and (4,2) */
    assert_true(near(px(img, w, 25, 55), 255, 255, 255, 0));
    assert_true(near(px(img, w, 45, 35), 255, 255, 255, 0));
    /* the bevel: edge pixels of a site are darker than its centre */
    const unsigned char *edge = px(img, w, 0, 55), *ctr = px(img, w, 5, 55);
    assert_true(edge[2] < ctr[2]);
    free(img);
}

/* 3D spheres seen from the top: of two spheres stacked in one column the
 * upper one is seen (the depth buffer); the centre pixel of the pair equals
 * the centre pixel of the upper sphere alone and differs from the lower one's.
 * From the side, sphere centres are coloured and the gap between is white. */
static void test_sphere_depth(void **state)
{
    (void)state;
    char p[128];
    PATHF(p, "%s/s3.xyz", tmpdir);
    const char *hdr2 = "2\nLattice=\"8 0 0 0 8 0 0 0 4\" Properties=species:S:1:pos:R:3 pbc=\"T T "
                       "F\" model=offlattice3d\n";
    const char *hdr1 = "1\nLattice=\"8 0 0 0 8 0 0 0 4\" Properties=species:S:1:pos:R:3 pbc=\"T T "
                       "F\" model=offlattice3d\n";
    fs_rn_options o;
    fs_rn_options_default(&o);
    o.width = 80;
    o.view = FS_RN_TOP;
    fs_error e;
    unsigned char both[3], upper[3], lower[3];
    struct {
        const char *hdr, *body;
        unsigned char *out;
    } cases[3] = {{hdr2, "X 2.5 2.5 0.5\nX 2.5 2.5 1.5\n", both},
                  {hdr2, "X 2.5 2.5 1.5\nX 6.5 6.5 0.5\n", upper},
                  {hdr1, "X 2.5 2.5 0.5\n", lower}};
    for (int k = 0; k < 3; k++) {
        write_xyz(p, cases[k].hdr, cases[k].body);
        fs_rn_packing pk;
        assert_int_equal(fs_rn_read_xyz(p, &pk, &e), FS_OK);
        assert_int_equal(pk.D, 3);
        fs_rn_image im;
        assert_int_equal(fs_rn_render(&pk, &o, &im, &e), FS_OK);
        assert_int_equal(im.w, 80);
        assert_int_equal(im.h, 80);
        /* centre (2.5, 2.5): pixel column 25, row (8 - 2.5) * 10 = 55 */
        memcpy(cases[k].out, px(im.rgb, im.w, 25, 55), 3);
        fs_rn_image_free(&im);
        fs_rn_packing_free(&pk);
    }
    /* 'upper' has a second sphere far away so that its height scale (top
     * at 2) is that of 'both' */
    assert_memory_equal(both, upper, 3);
    assert_memory_not_equal(both, lower, 3);
    /* side view: two spheres on the ground at x = 1.5 and 5.5 */
    write_xyz(p, hdr2, "X 1.5 4 0.5\nX 5.5 4 0.5\n");
    o.view = FS_RN_SIDE;
    char png[128];
    PATHF(png, "%s/s3.png", tmpdir);
    assert_int_equal(fs_rn_render_file(p, png, &o, &e), FS_OK);
    int w, h;
    unsigned char *img = read_png(png, &w, &h);
    assert_non_null(img);
    assert_int_equal(w, 80);
    assert_int_equal(h, 10);
    assert_false(near(px(img, w, 15, 5), 255, 255, 255, 0));
    assert_false(near(px(img, w, 55, 5), 255, 255, 255, 0));
    assert_true(near(px(img, w, 35, 5), 255, 255, 255, 0));
    /* outside the disk of radius 5 pixels: the corner of the sphere's square */
    assert_true(near(px(img, w, 10, 0), 255, 255, 255, 0));
    /* lit from the upper left: the upper-left part is brighter than the lower right */
    const unsigned char *ul = px(img, w, 13, 3), *lr = px(img, w, 18, 8);
    assert_true(ul[0] + ul[1] + ul[2] > lr[0] + lr[1] + lr[2]);
    /* a slab that excludes y = 4 leaves an empty (white) picture */
    o.slab = 1;
    o.slab0 = 0;
    o.slab1 = 3;
    fs_rn_packing pk;
    assert_int_equal(fs_rn_read_xyz(p, &pk, &e), FS_OK);
    fs_rn_image im;
    assert_int_equal(fs_rn_render(&pk, &o, &im, &e), FS_OK);
    for (int i = 0; i < im.w * im.h * 3; i++)
        assert_int_equal(im.rgb[i], 255);
    fs_rn_image_free(&im);
    fs_rn_packing_free(&pk);
    free(img);
}

/* Spheres smaller than the pixels: a block of 64 x 8 touching spheres at
 * heights 0.5 .. 7.5 in one colour (by cluster), drawn 63 pixels wide (0.98
 * pixels per d), is one colour without gaps; sampling the disks and their
 * shading at the drifting offsets of the centres made a moire of bright and
 * dark bands and white gaps that looked like a few large spheres. */
static void test_small_spheres_flat(void **state)
{
    (void)state;
    char p[128];
    PATHF(p, "%s/row.xyz", tmpdir);
    FILE *f = fopen(p, "w");
    assert_non_null(f);
    fprintf(f, "512\nLattice=\"64 0 0 0 1 0 0 0 8\" Properties=species:S:1:pos:R:3:cluster:I:1 "
               "pbc=\"T T F\" model=offlattice3d\n");
    for (int k = 0; k < 8; k++)
        for (int i = 0; i < 64; i++)
            fprintf(f, "X %d.5 0.5 %d.5 0\n", i, k);
    fclose(f);
    fs_rn_packing pk;
    fs_error e;
    assert_int_equal(fs_rn_read_xyz_column(p, "cluster", &pk, &e), FS_OK);
    fs_rn_options o;
    fs_rn_options_default(&o);
    o.width = 63;
    o.color = FS_RN_CLUSTER;
    fs_rn_image im;
    assert_int_equal(fs_rn_render(&pk, &o, &im, &e), FS_OK);
    assert_int_equal(im.w, 63);
    const unsigned char *c0 = px(im.rgb, im.w, 0, 0);
    assert_false(near(c0, 255, 255, 255, 0));
    for (int y = 0; y < im.h; y++)
        for (int x = 0; x < im.w; x++)
            if (!near(px(im.rgb, im.w, x, y), c0[0], c0[1], c0[2], 0))
                fail_msg("pixel (%d, %d) of %dx%d differs from pixel (0, 0)", x, y, im.w, im.h);
    fs_rn_image_free(&im);
    fs_rn_packing_free(&pk);
}

/* Fragment colouring cuts at the knives: a row of 8 sites with ell = 4 is two
 * fragments (ids 0 and 4), a diagonal neighbour is not a contact, and a
 * fragment column in the file is used as given. */
static void test_fragments(void **state)
{
    (void)state;
    char p[128];
    PATHF(p, "%s/f.xyz", tmpdir);
    write_xyz(
        p,
        "10\nLattice=\"8 0 0 0 1 0 0 0 3\" Properties=species:S:1:pos:R:3 model=lattice2d ell=4\n",
        "X 0.5 0 0.5\nX 1.5 0 0.5\nX 2.5 0 0.5\nX 3.5 0 0.5\nX 4.5 0 0.5\nX 5.5 0 0.5\n"
        "X 6.5 0 0.5\nX 7.5 0 0.5\nX 1.5 0 1.5\nX 2.5 0 2.5\n");
    fs_rn_packing pk;
    fs_error e;
    assert_int_equal(fs_rn_read_xyz(p, &pk, &e), FS_OK);
    assert_int_equal(pk.ell, 4);
    assert_int_equal(pk.lattice, 1);
    int64_t id[10];
    assert_int_equal(fs_rn_fragments(&pk, pk.ell, id, &e), FS_OK);
    const int64_t want[10] = {0, 0, 0, 0, 4, 4, 4, 4, 0, 9};
    for (int i = 0; i < 10; i++)
        assert_int_equal(id[i], want[i]);
    /* ell = 2: boxes [0,2) and [2,4) in x and z */
    assert_int_equal(fs_rn_fragments(&pk, 2, id, &e), FS_OK);
    const int64_t want2[10] = {0, 0, 2, 2, 4, 4, 6, 6, 0, 9};
    for (int i = 0; i < 10; i++)
        assert_int_equal(id[i], want2[i]);
    assert_int_equal(fs_rn_fragments(&pk, 0, id, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "--ell"));
    /* two sites of different fragments get different colours */
    fs_rn_options o;
    fs_rn_options_default(&o);
    o.width = 80;
    o.color = FS_RN_FRAGMENT;
    fs_rn_image im;
    assert_int_equal(fs_rn_render(&pk, &o, &im, &e), FS_OK);
    assert_memory_equal(px(im.rgb, im.w, 5, 25), px(im.rgb, im.w, 35, 25), 3);
    assert_memory_not_equal(px(im.rgb, im.w, 35, 25), px(im.rgb, im.w, 45, 25), 3);
    fs_rn_image_free(&im);
    fs_rn_packing_free(&pk);
    /* a per-particle fragment column is used as is */
    write_xyz(p,
              "2\nLattice=\"4 0 0 0 1 0 0 0 1\" Properties=species:S:1:pos:R:3:fragment:I:1 "
              "model=lattice2d\n",
              "X 0.5 0 0.5 17\nX 1.5 0 0.5 17\n");
    assert_int_equal(fs_rn_read_xyz(p, &pk, &e), FS_OK);
    assert_non_null(pk.prop);
    assert_int_equal(pk.prop[1], 17);
    fs_rn_packing_free(&pk);
}

/* Bad files and options: FS_EINVAL with a message naming the problem. */
static void test_errors(void **state)
{
    (void)state;
    char p[128];
    PATHF(p, "%s/bad.xyz", tmpdir);
    fs_rn_packing pk;
    fs_error e;
    write_xyz(p, "3\nProperties=species:S:1:pos:R:3 model=lattice2d\n", "X 0.5 0 0.5\n");
    assert_int_equal(fs_rn_read_xyz(p, &pk, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "1 particle lines, the header says 3"));
    write_xyz(p, "x\n\n", "");
    assert_int_equal(fs_rn_read_xyz(p, &pk, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "line 1"));
    write_xyz(p, "1\nmodel=lattice2d\n", "X 0.5 zz 0.5\n");
    assert_int_equal(fs_rn_read_xyz(p, &pk, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "line 3"));
    write_xyz(p, "1\nmodel=marbles3d\n", "X 0.5 0.5 0.5\n"); /* the table's models only */
    assert_int_equal(fs_rn_read_xyz(p, &pk, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "unknown model 'marbles3d'"));
    PATHF(p, "%s/none.xyz", tmpdir);
    assert_int_equal(fs_rn_read_xyz(p, &pk, &e), FS_EINVAL);
    /* top view of a 2D packing */
    PATHF(p, "%s/ok.xyz", tmpdir);
    write_xyz(p, "1\nLattice=\"4 0 0 0 1 0 0 0 1\" model=lattice2d\n", "X 0.5 0 0.5\n");
    assert_int_equal(fs_rn_read_xyz(p, &pk, &e), FS_OK);
    fs_rn_options o;
    fs_rn_options_default(&o);
    o.view = FS_RN_TOP;
    fs_rn_image im;
    assert_int_equal(fs_rn_render(&pk, &o, &im, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "--view"));
    o.view = FS_RN_SIDE;
    o.width = 3;
    assert_int_equal(fs_rn_render(&pk, &o, &im, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "--width must be in 16..32768"));
    fs_rn_packing_free(&pk);
}

/* Perspective view of a 3D lattice block: an image of the requested width
 * with particles near the middle and white corners. */
static void test_perspective(void **state)
{
    (void)state;
    char p[128];
    PATHF(p, "%s/blk.xyz", tmpdir);
    FILE *f = fopen(p, "w");
    assert_non_null(f);
    fprintf(f,
            "512\nLattice=\"8 0 0 0 8 0 0 0 8\" Properties=species:S:1:pos:R:3 model=lattice3d\n");
    for (int z = 0; z < 8; z++)
        for (int y = 0; y < 8; y++)
            for (int x = 0; x < 8; x++)
                fprintf(f, "X %d.5 %d.5 %d.5\n", x, y, z);
    fclose(f);
    fs_rn_packing pk;
    fs_error e;
    assert_int_equal(fs_rn_read_xyz(p, &pk, &e), FS_OK);
    fs_rn_options o;
    fs_rn_options_default(&o);
    o.view = FS_RN_PERSPECTIVE;
    o.width = 200;
    fs_rn_image im;
    assert_int_equal(fs_rn_render(&pk, &o, &im, &e), FS_OK);
    assert_int_equal(im.w, 200);
    assert_false(near(px(im.rgb, im.w, im.w / 2, im.h / 2), 255, 255, 255, 0));
    assert_true(near(px(im.rgb, im.w, 0, 0), 255, 255, 255, 0));
    fs_rn_image_free(&im);
    fs_rn_packing_free(&pk);
}

/* Two 2D lattice packings of different tops (6 and 3): alone, the site at
 * z = 0.5 gets a different colour in each (its height over each top);
 * side by side (shared scale by default) or with the same explicit zrange
 * it gets the same one, and the frame is the higher top's in both panels. */
static void test_zrange_panels(void **state)
{
    (void)state;
    char pa[128], pb[128];
    PATHF(pa, "%s/za.xyz", tmpdir);
    PATHF(pb, "%s/zb.xyz", tmpdir);
    const char *hdr = "2\nLattice=\"8 0 0 0 1 0 0 0 6\" Properties=species:S:1:pos:R:3 "
                      "model=lattice2d\n";
    write_xyz(pa, hdr, "X 0.5 0 0.5\nX 7.5 0 5.5\n");
    write_xyz(pb, hdr, "X 0.5 0 0.5\nX 7.5 0 2.5\n");
    fs_rn_packing pk[2];
    fs_error e;
    assert_int_equal(fs_rn_read_xyz(pa, &pk[0], &e), FS_OK);
    assert_int_equal(fs_rn_read_xyz(pb, &pk[1], &e), FS_OK);
    fs_rn_options o;
    fs_rn_options_default(&o);
    o.width = 80;
    fs_rn_image a, b;
    assert_int_equal(fs_rn_render(&pk[0], &o, &a, &e), FS_OK);
    assert_int_equal(fs_rn_render(&pk[1], &o, &b, &e), FS_OK);
    assert_int_equal(a.h, 60);
    assert_int_equal(b.h, 30); /* its own top */
    assert_memory_not_equal(px(a.rgb, a.w, 5, 55), px(b.rgb, b.w, 5, 25), 3);
    fs_rn_image_free(&b);
    /* one row: 80 + 8 + 80 wide, the frame of the higher top (60) */
    fs_rn_image pan;
    assert_int_equal(fs_rn_render_panels(pk, 2, &o, 0, &pan, &e), FS_OK);
    assert_int_equal(pan.w, 168);
    assert_int_equal(pan.h, 60);
    assert_int_equal(pan.drawn, 4);
    assert_memory_equal(px(pan.rgb, pan.w, 5, 55), px(pan.rgb, pan.w, 88 + 5, 55), 3);
    /* panel A is A alone (its top is the shared one) */
    assert_memory_equal(px(pan.rgb, pan.w, 5, 55), px(a.rgb, a.w, 5, 55), 3);
    assert_memory_equal(px(pan.rgb, pan.w, 75, 5), px(a.rgb, a.w, 75, 5), 3);
    /* the gap is white; B's second site (z = 2.5) sits at rows 30..39 */
    assert_true(near(px(pan.rgb, pan.w, 84, 55), 255, 255, 255, 0));
    assert_false(near(px(pan.rgb, pan.w, 88 + 75, 35), 255, 255, 255, 0));
    fs_rn_image_free(&pan);
    fs_rn_image_free(&a);
    /* one column: 80 wide, 60 + 8 + 60 high; the same pixels, through a PNG */
    char png[128];
    PATHF(png, "%s/pan.png", tmpdir);
    assert_int_equal(fs_rn_render_panels(pk, 2, &o, 1, &pan, &e), FS_OK);
    assert_int_equal(fs_rn_write_png(&pan, png, &e), FS_OK);
    fs_rn_image_free(&pan);
    int w, h;
    unsigned char *img = read_png(png, &w, &h);
    assert_non_null(img);
    assert_int_equal(w, 80);
    assert_int_equal(h, 128);
    assert_memory_equal(px(img, w, 5, 55), px(img, w, 5, 68 + 55), 3);
    free(img);
    /* an explicit range: the same colour for the same height in separate
     * renders, and a different one from the default scale */
    o.zrange = 1;
    o.zlo = 0;
    o.zhi = 12;
    assert_int_equal(fs_rn_render(&pk[0], &o, &a, &e), FS_OK);
    assert_int_equal(fs_rn_render(&pk[1], &o, &b, &e), FS_OK);
    assert_memory_equal(px(a.rgb, a.w, 5, 55), px(b.rgb, b.w, 5, 25), 3);
    assert_int_equal(fs_rn_render_panels(pk, 2, &o, 0, &pan, &e), FS_OK);
    assert_memory_equal(px(pan.rgb, pan.w, 88 + 5, 55), px(b.rgb, b.w, 5, 25), 3);
    assert_memory_not_equal(px(pan.rgb, pan.w, 75, 5), px(a.rgb, a.w, 5, 55), 3);
    fs_rn_image_free(&pan);
    fs_rn_image_free(&a);
    fs_rn_image_free(&b);
    o.zlo = 3;
    o.zhi = 3;
    assert_int_equal(fs_rn_render(&pk[0], &o, &a, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "--zrange LO:HI needs LO < HI"));
    fs_rn_packing_free(&pk[0]);
    fs_rn_packing_free(&pk[1]);
}

/* The strip below the picture: a scale bar of 4 d at 10 pixels per d is a
 * black run of 40 pixels; the caption template takes the comment line's
 * model, ell and cycle, and is drawn as that text. */
static void test_scale_bar_caption(void **state)
{
    (void)state;
    char p[128];
    PATHF(p, "%s/cap.xyz", tmpdir);
    write_xyz(p,
              "1\nLattice=\"8 0 0 0 1 0 0 0 6\" Properties=species:S:1:pos:R:3 "
              "model=lattice2d cycle=7 ell=4\n",
              "X 0.5 0 5.5\n");
    fs_rn_packing pk;
    fs_error e;
    assert_int_equal(fs_rn_read_xyz(p, &pk, &e), FS_OK);
    assert_int_equal(pk.cycle, 7);
    char cap[128];
    fs_rn_caption(&pk, "{model}, ell = {ell}, t = {t} ({file}) {x}", cap, sizeof cap);
    assert_string_equal(cap, "lattice2d, ell = 4, t = 7 (cap.xyz) {x}");
    fs_rn_options o;
    fs_rn_options_default(&o);
    o.width = 80;
    o.scale_bar = 4;
    fs_rn_image im;
    assert_int_equal(fs_rn_render(&pk, &o, &im, &e), FS_OK);
    /* magnification 1: pad 3, text 7 rows: 60 + 3 + 7 + 3 */
    assert_int_equal(im.picture_h, 60);
    assert_int_equal(im.h, 73);
    assert_true(fabs(im.scale - 10) < 1e-12);
    int row = 60 + 3 + 3 - 1, run = 0;
    assert_true(near(px(im.rgb, im.w, 2, row), 255, 255, 255, 0));
    while (near(px(im.rgb, im.w, 3 + run, row), 0, 0, 0, 0))
        run++;
    assert_int_equal(run, 40);
    /* the picture above is unchanged: the site at (0, 5) */
    assert_false(near(px(im.rgb, im.w, 5, 5), 255, 255, 255, 0));
    fs_rn_image_free(&im);
    /* too long for the picture */
    o.scale_bar = 9;
    assert_int_equal(fs_rn_render(&pk, &o, &im, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "--scale-bar 9"));
    /* far too long: the message gives its true length, 10^10 pixels, not a
     * wrapped int */
    o.scale_bar = 1e9;
    assert_int_equal(fs_rn_render(&pk, &o, &im, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "10000000000 pixels"));
    /* the caption: the strip equals the expected text drawn on white */
    o.scale_bar = 0;
    o.caption = "{model} t={t}";
    assert_int_equal(fs_rn_render(&pk, &o, &im, &e), FS_OK);
    assert_int_equal(im.h, 73);
    fs_rn_image want = {.w = im.w, .h = im.h};
    want.rgb = malloc((size_t)im.w * (size_t)im.h * 3);
    assert_non_null(want.rgb);
    memset(want.rgb, 255, (size_t)im.w * (size_t)im.h * 3);
    const unsigned char black[3] = {0, 0, 0};
    fs_rn_text(&want, 3, 63, 1, "lattice2d t=7", black);
    size_t strip = (size_t)60 * (size_t)im.w * 3, dark = 0;
    assert_memory_equal(im.rgb + strip, want.rgb + strip, (size_t)im.w * 13 * 3);
    for (size_t i = strip; i < (size_t)im.w * (size_t)im.h * 3; i++)
        dark += im.rgb[i] == 0;
    assert_true(dark > 30); /* there is text */
    assert_int_equal(fs_rn_text_width("lattice2d t=7", 1), 13 * 6 - 1);
    free(want.rgb);
    fs_rn_image_free(&im);
    fs_rn_packing_free(&pk);
    /* no cycle= and no params beside: '?' */
    write_xyz(p, "1\nLattice=\"8 0 0 0 1 0 0 0 6\" model=lattice2d\n", "X 0.5 0 5.5\n");
    assert_int_equal(fs_rn_read_xyz(p, &pk, &e), FS_OK);
    fs_rn_caption(&pk, "t = {t}, ell = {ell}", cap, sizeof cap);
    assert_string_equal(cap, "t = ?, ell = ?");
    fs_rn_packing_free(&pk);
}

/* The slab keeps 2 of 3 spheres (y = 2.5 and 4.5 in [2, 5]): drawn counts them. */
static void test_slab_count(void **state)
{
    (void)state;
    char p[128];
    PATHF(p, "%s/slab.xyz", tmpdir);
    write_xyz(p,
              "3\nLattice=\"8 0 0 0 8 0 0 0 4\" Properties=species:S:1:pos:R:3 "
              "model=offlattice3d\n",
              "X 1.5 0.5 0.5\nX 3.5 2.5 0.5\nX 5.5 4.5 0.5\n");
    fs_rn_packing pk;
    fs_error e;
    assert_int_equal(fs_rn_read_xyz(p, &pk, &e), FS_OK);
    fs_rn_options o;
    fs_rn_options_default(&o);
    o.width = 80;
    fs_rn_image im;
    assert_int_equal(fs_rn_render(&pk, &o, &im, &e), FS_OK);
    assert_int_equal(im.drawn, 3);
    fs_rn_image_free(&im);
    o.slab = 1;
    o.slab0 = 2;
    o.slab1 = 5;
    assert_int_equal(fs_rn_render(&pk, &o, &im, &e), FS_OK);
    assert_int_equal(im.drawn, 2);
    assert_true(near(px(im.rgb, im.w, 15, 5), 255, 255, 255, 0)); /* x = 1.5 left out */
    assert_false(near(px(im.rgb, im.w, 35, 5), 255, 255, 255, 0));
    fs_rn_image_free(&im);
    fs_rn_packing_free(&pk);
}

/* --color cluster reads the column cluster (not fragment), and refuses a
 * file without it, naming the column and the file's Properties. */
static void test_cluster_column(void **state)
{
    (void)state;
    char p[128];
    PATHF(p, "%s/cl.xyz", tmpdir);
    write_xyz(p,
              "3\nLattice=\"4 0 0 0 1 0 0 0 1\" "
              "Properties=species:S:1:pos:R:3:fragment:I:1:cluster:I:1 model=lattice2d\n",
              "X 0.5 0 0.5 5 9\nX 1.5 0 0.5 6 9\nX 2.5 0 0.5 6 2\n");
    fs_rn_packing pk;
    fs_error e;
    assert_int_equal(fs_rn_read_xyz_column(p, "cluster", &pk, &e), FS_OK);
    assert_string_equal(pk.prop_name, "cluster");
    assert_int_equal(pk.prop[0], 9);
    assert_int_equal(pk.prop[2], 2);
    fs_rn_options o;
    fs_rn_options_default(&o);
    o.width = 40;
    o.color = FS_RN_CLUSTER;
    fs_rn_image im;
    assert_int_equal(fs_rn_render(&pk, &o, &im, &e), FS_OK);
    assert_memory_equal(px(im.rgb, im.w, 5, 5), px(im.rgb, im.w, 15, 5), 3);
    assert_memory_not_equal(px(im.rgb, im.w, 15, 5), px(im.rgb, im.w, 25, 5), 3);
    fs_rn_image_free(&im);
    fs_rn_packing_free(&pk);
    assert_int_equal(fs_rn_read_xyz_column(p, "fragment", &pk, &e), FS_OK);
    assert_int_equal(pk.prop[0], 5);
    /* fragment colours by the fragment column: 0 and 1 now differ */
    o.color = FS_RN_FRAGMENT;
    assert_int_equal(fs_rn_render(&pk, &o, &im, &e), FS_OK);
    assert_memory_not_equal(px(im.rgb, im.w, 5, 5), px(im.rgb, im.w, 15, 5), 3);
    fs_rn_image_free(&im);
    fs_rn_packing_free(&pk);
    /* no cluster column: the file is named, not --ell or any other option */
    write_xyz(p,
              "1\nLattice=\"4 0 0 0 1 0 0 0 1\" Properties=species:S:1:pos:R:3:fragment:I:1 "
              "model=lattice2d ell=2\n",
              "X 0.5 0 0.5 5\n");
    assert_int_equal(fs_rn_read_xyz_column(p, "cluster", &pk, &e), FS_OK);
    assert_null(pk.prop);
    o.color = FS_RN_CLUSTER;
    assert_int_equal(fs_rn_render(&pk, &o, &im, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "--color cluster: cl.xyz has no per-particle integer column "
                                  "'cluster' (its Properties are "
                                  "species:S:1:pos:R:3:fragment:I:1;"));
    assert_null(strstr(e.msg, "--ell"));
    fs_rn_packing_free(&pk);
    /* no fragment column and no ell: says both, and how to give ell */
    write_xyz(p, "1\nLattice=\"4 0 0 0 1 0 0 0 1\" model=lattice2d\n", "X 0.5 0 0.5\n");
    assert_int_equal(fs_rn_read_xyz_column(p, "fragment", &pk, &e), FS_OK);
    o.color = FS_RN_FRAGMENT;
    assert_int_equal(fs_rn_render(&pk, &o, &im, &e), FS_EINVAL);
    assert_non_null(strstr(e.msg, "--color fragment: cl.xyz has no per-particle integer column "
                                  "'fragment' (its Properties are not given)"));
    fs_rn_packing_free(&pk);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lattice2d_pixels),  cmocka_unit_test(test_sphere_depth),
        cmocka_unit_test(test_fragments),         cmocka_unit_test(test_errors),
        cmocka_unit_test(test_perspective),       cmocka_unit_test(test_zrange_panels),
        cmocka_unit_test(test_scale_bar_caption), cmocka_unit_test(test_small_spheres_flat),
        cmocka_unit_test(test_slab_count),        cmocka_unit_test(test_cluster_column),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
