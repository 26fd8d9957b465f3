/* fmath.h: the transcendental functions of the off-lattice engine, computed by
 * code the project controls.
 *
 * glibc chooses among several implementations of sin, cos, atan2 and acos at
 * run time (with or without FMA, by CPU), and they may differ in the last bit;
 * an event angle that differs in the last bit changes a packing.  These
 * versions use only IEEE double additions, multiplications, divisions and
 * sqrt, compiled without contraction (-ffp-contract=off), so they give the
 * same bits on every x86-64 machine.  Accuracy: within 4 ulp of glibc over a
 * million arguments each (tests/unit/test_fmath.c; worst seen 2, 2 and 3 ulp
 * for sin/cos, atan2 and acos), far below the engine's tolerances (1e-8).
 *
 *   sin, cos    Cody-Waite reduction by pi/2 (three-part constant), then the
 *               Taylor polynomials of degree 19 / 20 on [-pi/4, pi/4];
 *               |x| > 2^20 is reduced with fmod (exact, but the reduction is
 *               then by the double nearest 2 pi; the engine never gets there)
 *   atan2       atan of the smaller ratio in [0, 1]: table point k/8 and the
 *               Taylor series of atan of the remainder (|u| <= 1/16), then the
 *               octant and quadrant
 *   acos        atan2(sqrt((1 - x)(1 + x)), x)
 */
#ifndef FS_FMATH_H
#define FS_FMATH_H

double fs_sin(double x);
double fs_cos(double x);
void fs_sincos(double x, double *s, double *c);
double fs_atan2(double y, double x);
double fs_acos(double x);

#endif
