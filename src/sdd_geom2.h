/* sdd_geom2.h: what the 2D instance of the SDD core (sdd_core.inc) does not
 * share with 3D: disks in the x-z plane, the pose as one angle, the roll as a
 * rotation in the plane in the sense om = +-1, the tilt as a random sense.
 * Coordinates are (x, z); a roll maps p = a + w to a + w cos + uw sin with
 * uw = om (-w_z, w_x), the 3D formulas with no component along the axis. */
#ifndef FS_SDD_GEOM2_H
#define FS_SDD_GEOM2_H

#include "rng.h"
#include "sdd_common.h"

#define SDD_D 2
#define SDD_NOUN "disk"
#define SDD_MAXG 64 /* support groups: every contact may be one (no M2) */
/* The neighbour grid's columns are at least this wide (diameters); wider ones
 * made the 2D jobs slower (bench/README.md). */
#define SDD_CELLW 1.0
#define SDD_MAX_NC 262144 /* columns of the neighbour grid at most */

enum { MO_FALL = 0, MO_ROLL1 = 1 };

typedef struct sdd_motion {
    int type;
    int ga, gb;  /* support group (-1 for the fall); gb is always -1 */
    double om;   /* sense of the roll: +1 counter-clockwise in (x, z) */
    double a[2]; /* pivot */
    double g;    /* steepness of the centre of mass */
    int tilt;
} sdd_motion;

/* The orientation of the cluster: one angle. */
typedef struct sdd_pose {
    double psi;
} sdd_pose;

static inline double geom_dot(const double a[2], const double b[2])
{
    return a[0] * b[0] + a[1] * b[1];
}

static inline void geom_pose_identity(sdd_pose *po) { po->psi = 0; }

/* rel_k = R(psi) b_k; a single disk needs no trigonometry. */
static inline void geom_pose_rel(const sdd_pose *po, const double *body, int m, double *rel)
{
    if (m == 1 && body[0] == 0 && body[1] == 0) {
        rel[0] = rel[1] = 0;
        return;
    }
    double c, sn;
    fs_sincos(po->psi, &sn, &c);
    for (int k = 0; k < m; k++) {
        double bx = body[2 * k], bz = body[2 * k + 1];
        rel[2 * k] = c * bx - sn * bz;
        rel[2 * k + 1] = sn * bx + c * bz;
    }
}

/* Rotate the centre of mass t by th about the motion's pivot; (sn, c):
 * fs_sincos of th. */
static inline void geom_rotate_com(double t[2], const sdd_motion *mo, double sn, double c)
{
    double wx = t[0] - mo->a[0], wz = t[1] - mo->a[1];
    sn *= mo->om;
    t[0] = mo->a[0] + (c * wx - sn * wz);
    t[1] = mo->a[1] + (sn * wx + c * wz);
}

/* Rotate the centre of mass t by th about the pivot, and the pose. */
static inline void geom_rotate(sdd_pose *po, double t[2], const sdd_motion *mo, double th,
                               double sn, double c)
{
    geom_rotate_com(t, mo, sn, c);
    po->psi = fs_sdd_wrap(po->psi + mo->om * th, FS_SDD_TWO_PI);
}

/* A point at w from the pivot: wp = w and uw = om (-w_z, w_x), so that it
 * moves on a + w cos + uw sin. */
static inline void geom_perp(const sdd_motion *mo, const double w[2], double *wpar, double wp[2],
                             double uw[2])
{
    *wpar = 0;
    wp[0] = w[0];
    wp[1] = w[1];
    uw[0] = -mo->om * wp[1];
    uw[1] = mo->om * wp[0];
}

/* Height of the circle's centre: the pivot's. */
static inline double geom_axis_z(const sdd_motion *mo, double wpar)
{
    (void)wpar;
    return mo->a[1];
}

static inline void geom_arc_point(const sdd_motion *mo, double wpar, const double wp[2],
                                  const double uw[2], double c, double s, double p[2])
{
    (void)wpar;
    p[0] = mo->a[0] + (wp[0] * c + uw[0] * s);
    p[1] = mo->a[1] + (wp[1] * c + uw[1] * s);
}

/* Offset b of the circle's centre from q. */
static inline void geom_offset(const sdd_motion *mo, double wpar, const double q[2], double b[2])
{
    (void)wpar;
    b[0] = mo->a[0] - q[0];
    b[1] = mo->a[1] - q[1];
}

/* Squared distance of q from the circle of radius r (bb = |b|^2). */
static inline double geom_approach2(const sdd_motion *mo, const double b[2], double bb, double r)
{
    (void)mo, (void)b;
    double bq = sqrt(bb) - r;
    return bq * bq;
}

/* Velocity v of the disk at w from the pivot, and the term the acceleration of
 * the rotation (-w at unit rate) adds to the second order of |n|^2. */
static inline void geom_velocity(const sdd_motion *mo, const double w[2], double v[2])
{
    v[0] = -mo->om * w[1];
    v[1] = mo->om * w[0];
}

static inline double geom_accel_n(const sdd_motion *mo, const double w[2], const double v[2],
                                  const double n[2])
{
    (void)mo, (void)v;
    return -geom_dot(w, n);
}

/* Does the fixed centre q lie on the rotation's axis?  In the plane the axis
 * is the pivot, whose contacts are the roll's support. */
static inline int geom_on_axis(const sdd_motion *mo, const double q[2])
{
    (void)mo, (void)q;
    return 0;
}

/* M1 about the fixed disk at mo->a for the centre of mass t: 0 ok,
 * 1 degenerate (t above the pivot), -1 unusable. */
static inline int geom_roll1(const double t[2], sdd_motion *mo)
{
    const double *q = mo->a;
    double cx = t[0] - q[0], cz = t[1] - q[1];
    double cn = sqrt(cx * cx + cz * cz);
    if (!(fabs(cx) > 1e-11 * cn)) {
        mo->g = 0;
        mo->om = 1;
        return cz > 0 ? 1 : -1;
    }
    mo->om = cx > 0 ? -1 : 1;
    mo->g = -fabs(cx) / cn;
    return 0;
}

/* A centre of mass balanced exactly above its pivot: a seeded sense. */
static inline void geom_tilt(sdd_motion *mo, fs_rng *rng)
{
    mo->om = (fs_rng_next(rng) >> 63) ? 1 : -1;
}

/* The region a single disk at p rolling on the pivot q can reach, or touch at
 * its end: within 1 of its arc from p down to the level of q (E4 ends it there),
 * on the side of p, with a margin mg; the whole ball of radius R about q when
 * it is not above q or the sense is undecided (a tilt).  level: the roll ends
 * at the level event.  b: low and high end per axis. */
static inline void geom_single_box(const double p[2], const double q[2], double R, double mg,
                                   int level, double b[4])
{
    double dx = p[0] - q[0];
    if (level && p[1] >= q[1] && fabs(dx) > 1e-9) {
        if (dx > 0) {
            b[0] = p[0] - 1 - mg;
            b[1] = q[0] + 2 + mg;
        } else {
            b[0] = q[0] - 2 - mg;
            b[1] = p[0] + 1 + mg;
        }
        b[2] = q[1] - 1 - mg;
        b[3] = p[1] + 1 + mg;
    } else {
        b[0] = q[0] - R;
        b[1] = q[0] + R;
        b[2] = q[1] - R;
        b[3] = q[1] + R;
    }
}

/* A re-drop: a new uniform angle for the body, then a new position. */
static inline void geom_redraw(double *body, int m, fs_rng *rng, double L, double h[1])
{
    double ang = FS_SDD_TWO_PI * fs_rng_uniform(rng);
    double c, sn;
    fs_sincos(ang, &sn, &c);
    for (int k = 0; k < m; k++) {
        double x = body[2 * k], z = body[2 * k + 1];
        body[2 * k] = c * x - sn * z;
        body[2 * k + 1] = sn * x + c * z;
    }
    h[0] = L * fs_rng_uniform(rng);
}

#endif
