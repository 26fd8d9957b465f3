/* sdd_geom3.h: what the 3D instance of the SDD core (sdd_core.inc) does not
 * share with 2D: the pose as a unit quaternion, the rotation about an axis of
 * any direction (so a component w_par along it), the roll on two supports M2
 * with its disconnect event, and the tilt as a random horizontal axis. */
#ifndef FS_SDD_GEOM3_H
#define FS_SDD_GEOM3_H

#include "rng.h"
#include "sdd.h"
#include "sdd_common.h"

#include <string.h>

#define SDD_D 3
#define SDD_NOUN "sphere"
#define SDD_MAXG 16 /* support groups used for M2 pairs */
/* The neighbour grid's columns are at least this wide (diameters).  Wider
 * than a particle: a query then visits a few columns, each with more
 * particles, and the cost per column visited (its search by height) is what
 * dominated.  The steady cycles gain most at 2.5 to 3, a deposit of single
 * spheres loses beyond 2 (bench/README.md). */
#define SDD_CELLW 2.0
#define SDD_MAX_NC 4096 /* columns of the neighbour grid at most, per axis */

enum { MO_FALL = 0, MO_ROLL1 = 1, MO_ROLL2 = 2 };

typedef struct sdd_motion {
    int type;
    int ga, gb;  /* support groups (-1 when absent) */
    double u[3]; /* rotation axis (unit) */
    double a[3]; /* a point of the axis (a fixed centre) */
    double g;    /* steepness of the centre of mass */
    int tilt;
} sdd_motion;

/* The orientation of the cluster: a unit quaternion (w, x, y, z). */
typedef struct sdd_pose {
    double qt[4];
} sdd_pose;

static inline double geom_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void geom_cross(const double a[3], const double b[3], double c[3])
{
    double x = a[1] * b[2] - a[2] * b[1];
    double y = a[2] * b[0] - a[0] * b[2];
    double z = a[0] * b[1] - a[1] * b[0];
    c[0] = x;
    c[1] = y;
    c[2] = z;
}

static inline double geom_norm(const double a[3]) { return sqrt(geom_dot(a, a)); }

static inline void geom_pose_identity(sdd_pose *po)
{
    po->qt[0] = 1;
    po->qt[1] = po->qt[2] = po->qt[3] = 0;
}

/* rel_k = R(q) b_k. */
static inline void geom_pose_rel(const sdd_pose *po, const double *body, int m, double *rel)
{
    double w = po->qt[0], x = po->qt[1], y = po->qt[2], z = po->qt[3];
    double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
                   2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                   2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
    fs_sdd_rotate(R, body, m, rel);
}

/* Rotate the centre of mass t by th about the axis (u through a); (sn, c):
 * fs_sincos of th. */
static inline void geom_rotate_com(double t[3], const sdd_motion *mo, double sn, double c)
{
    const double *u = mo->u, *a = mo->a;
    double w[3] = {t[0] - a[0], t[1] - a[1], t[2] - a[2]};
    double uw[3];
    geom_cross(u, w, uw);
    double ud = geom_dot(u, w);
    for (int i = 0; i < 3; i++)
        t[i] = a[i] + (w[i] * c + uw[i] * sn + u[i] * ud * (1 - c));
}

/* Rotate the centre of mass t by th about the axis, and the pose. */
static inline void geom_rotate(sdd_pose *po, double t[3], const sdd_motion *mo, double th,
                               double sn, double c)
{
    const double *u = mo->u;
    geom_rotate_com(t, mo, sn, c);
    double ch, sh;
    fs_sincos(0.5 * th, &sh, &ch);
    double dq[4] = {ch, u[0] * sh, u[1] * sh, u[2] * sh};
    const double *q = po->qt;
    double r[4];
    r[0] = dq[0] * q[0] - dq[1] * q[1] - dq[2] * q[2] - dq[3] * q[3];
    r[1] = dq[0] * q[1] + dq[1] * q[0] + dq[2] * q[3] - dq[3] * q[2];
    r[2] = dq[0] * q[2] - dq[1] * q[3] + dq[2] * q[0] + dq[3] * q[1];
    r[3] = dq[0] * q[3] + dq[1] * q[2] - dq[2] * q[1] + dq[3] * q[0];
    double rn = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3]);
    for (int i = 0; i < 4; i++)
        po->qt[i] = r[i] / rn;
}

/* A point at w from the axis point a: w_par along the axis, wp perpendicular
 * to it, uw = u x wp, so that it moves on a + w_par u + wp cos + uw sin. */
static inline void geom_perp(const sdd_motion *mo, const double w[3], double *wpar, double wp[3],
                             double uw[3])
{
    *wpar = geom_dot(w, mo->u);
    for (int a = 0; a < 3; a++)
        wp[a] = w[a] - *wpar * mo->u[a];
    geom_cross(mo->u, wp, uw);
}

/* Height of the centre of the circle of a point with axial component wpar. */
static inline double geom_axis_z(const sdd_motion *mo, double wpar)
{
    return mo->a[2] + wpar * mo->u[2];
}

static inline void geom_arc_point(const sdd_motion *mo, double wpar, const double wp[3],
                                  const double uw[3], double c, double s, double p[3])
{
    for (int a = 0; a < 3; a++)
        p[a] = mo->a[a] + (wpar * mo->u[a] + wp[a] * c + uw[a] * s);
}

/* Offset b of the circle's centre from q. */
static inline void geom_offset(const sdd_motion *mo, double wpar, const double q[3], double b[3])
{
    for (int a = 0; a < 3; a++)
        b[a] = (mo->a[a] - q[a]) + wpar * mo->u[a];
}

/* Squared distance of q from the circle of radius r (bb = |b|^2):
 * b_par^2 + (|b_perp| - r)^2. */
static inline double geom_approach2(const sdd_motion *mo, const double b[3], double bb, double r)
{
    /* (max with 0 by a branch: fmax is a library call; the two differ at
     * most in the sign of a zero, which sqrt keeps and "- r" removes) */
    double bp = geom_dot(b, mo->u), b2 = bb - bp * bp;
    double bq = sqrt(b2 > 0 ? b2 : 0) - r;
    return bp * bp + bq * bq;
}

/* Velocity v = u x w of the sphere at w from the axis point, and the term the
 * acceleration u x v adds to the second order of |n|^2. */
static inline void geom_velocity(const sdd_motion *mo, const double w[3], double v[3])
{
    geom_cross(mo->u, w, v);
}

static inline double geom_accel_n(const sdd_motion *mo, const double w[3], const double v[3],
                                  const double n[3])
{
    (void)w;
    double acc[3];
    geom_cross(mo->u, v, acc);
    return geom_dot(acc, n);
}

/* Does the fixed centre q lie on the rotation's axis (within 1e-9)?  Then
 * the rotation keeps its distance to every point.  (By |e x u|, e = q - a:
 * |e|^2 - (e.u)^2 would lose it to rounding, about 1e-16 for |e| ~ 1.) */
static inline int geom_on_axis(const sdd_motion *mo, const double q[3])
{
    double e[3] = {q[0] - mo->a[0], q[1] - mo->a[1], q[2] - mo->a[2]}, x[3];
    geom_cross(e, mo->u, x);
    return geom_dot(x, x) < 1e-18;
}

/* M1 about the fixed sphere at mo->a for the centre of mass t: 0 ok,
 * 1 degenerate (t above the pivot), -1 unusable. */
static inline int geom_roll1(const double t[3], sdd_motion *mo)
{
    const double *q = mo->a;
    double c[3] = {t[0] - q[0], t[1] - q[1], t[2] - q[2]};
    double rho = sqrt(c[0] * c[0] + c[1] * c[1]);
    double cn = geom_norm(c);
    if (!(rho > 1e-11 * cn)) {
        mo->g = 0;
        return c[2] > 0 ? 1 : -1;
    }
    mo->u[0] = -c[1] / rho;
    mo->u[1] = c[0] / rho;
    mo->u[2] = 0;
    mo->g = -rho / cn;
    return 0;
}

/* M2 about the fixed spheres at qa = mo->a and qb: 0 ok, 1 degenerate (t
 * above the axis), -1 unusable. */
static inline int geom_roll2(const double t[3], const double qb[3], sdd_motion *mo)
{
    const double *qa = mo->a;
    double u[3] = {qb[0] - qa[0], qb[1] - qa[1], qb[2] - qa[2]};
    double un = geom_norm(u);
    if (!(un > 1e-9))
        return -1;
    for (int a = 0; a < 3; a++)
        u[a] /= un;
    double w[3] = {t[0] - qa[0], t[1] - qa[1], t[2] - qa[2]};
    double vc[3];
    geom_cross(u, w, vc);
    double vn = geom_norm(vc);
    if (!(vn > 1e-12))
        return -1;
    if (vc[2] > 0) {
        for (int a = 0; a < 3; a++) {
            u[a] = -u[a];
            vc[a] = -vc[a];
        }
    }
    memcpy(mo->u, u, sizeof u);
    mo->g = vc[2] / vn;
    if (fabs(vc[2]) <= 1e-11 * vn) {
        double wp = geom_dot(w, u);
        double wperp_z = w[2] - wp * u[2];
        return wperp_z > 1e-12 * vn ? 1 : -1;
    }
    return 0;
}

/* A centre of mass balanced exactly above a pivot (a random horizontal axis)
 * or an M2 axis (a random sense). */
static inline void geom_tilt(sdd_motion *mo, fs_rng *rng)
{
    if (mo->type == MO_ROLL1) {
        double ph = FS_SDD_TWO_PI * fs_rng_uniform(rng);
        double sp, cp;
        fs_sincos(ph, &sp, &cp);
        mo->u[0] = -sp;
        mo->u[1] = cp;
        mo->u[2] = 0;
    } else if (fs_rng_next(rng) >> 63) {
        for (int a = 0; a < 3; a++)
            mo->u[a] = -mo->u[a];
    }
}

/* The region a single sphere at p rolling on the pivot q can reach, or touch
 * at its end: within 1 (plus a margin mg) of its arc from p down to the level
 * of q, which lies in the vertical plane through q and p and ends at
 * horizontal distance 1 from q; the whole ball of radius R about q when it is
 * not above q or the direction is undecided (a tilt).  level: the roll ends at
 * the level event.  b: low and high end per axis. */
static inline void geom_single_box(const double p[3], const double q[3], double R, double mg,
                                   int level, double b[6])
{
    double dx = p[0] - q[0], dy = p[1] - q[1], rho = sqrt(dx * dx + dy * dy);
    if (level && p[2] >= q[2] && rho > 1e-9) {
        double e[2] = {q[0] + dx / rho, q[1] + dy / rho}; /* the end of the arc */
        for (int a = 0; a < 2; a++) {
            /* (min and max by branches: fmin and fmax are library calls; the
             * values are finite, and a zero's sign does not survive "- 1") */
            b[2 * a] = (p[a] < e[a] ? p[a] : e[a]) - 1 - mg;
            b[2 * a + 1] = (p[a] > e[a] ? p[a] : e[a]) + 1 + mg;
        }
        b[4] = q[2] - 1 - mg;
        b[5] = p[2] + 1 + mg;
    } else {
        for (int a = 0; a < 3; a++) {
            b[2 * a] = q[a] - R;
            b[2 * a + 1] = q[a] + R;
        }
    }
}

/* A re-drop: a new Haar-random rotation of the body, then a new position. */
static inline void geom_redraw(double *body, int m, fs_rng *rng, double L, double h[2])
{
    double R[9];
    fs_sdd_haar_rotation(rng, R);
    fs_sdd_rotate(R, body, m, body);
    h[0] = L * fs_rng_uniform(rng);
    h[1] = L * fs_rng_uniform(rng);
}

#endif
