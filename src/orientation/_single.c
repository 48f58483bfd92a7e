/* The single-item paths of orientation.functional (and of orientation.euler) in C.
 *
 * A call on one rotation costs a microsecond in the interpreter before any arithmetic
 * (unpacking the array, building the result); here it costs about 0.1 us. Each function
 * below is the scalar kernel it names (orientation/_kernels), written out with the same
 * operations in the same order: IEEE double arithmetic with no contraction into fused
 * multiply-adds and no reassociation (build with -ffp-contract=off, never -ffast-math),
 * fma() where the kernel calls exact.fma (one rounding, as the compiled loops' fma
 * instruction), the kernels' own polynomial atan2 and sincos, and libm's sqrt, sin and
 * cos where the kernels call those (glibc's sincos for a sine and cosine of one argument:
 * the same bits, see sin_cos). So the results are bit for bit those of the compiled
 * loops and of the interpreted kernels; tests/test_single.py and
 * tests/test_single_batch.py check that on the edge-case bank and on random input.
 *
 * `Single(f)` wraps the Python function `f` of orientation.functional.
 * Called with exactly the arrays it accelerates (plain native-order float64 or float32
 * ndarrays of one item with finite components), it computes here; with anything else
 * (batches, other types, NaN or infinity, items on which the Python path raises or
 * warns, gimbal lock), it calls `f` with the same arguments, so behaviour never differs.
 * The module also exports `fma(a, b, c)`, libm's, for interpreted kernels.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stddef.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>
#include <numpy/arrayscalars.h>

/* orientation/_kernels/quaternion.py */
#define COMPOSE_TOL64 (8.0 * 2.220446049250313e-16) /* _kernels.quaternion.COMPOSE_TOL64 */
#define COMPOSE_TOL32 (8.0 * 1.1920928955078125e-07)
#define N2_MIN 1e-300
#define N2_MAX 1e300
#define FIRST_ORDER_MAX 67108864.0 /* _kernels.rotvec.FIRST_ORDER_MAX, 2^26 */

enum kind {
    MATRIX_FROM_QUAT, ROTVEC_FROM_QUAT, QUAT_ANGLE, QUAT_FROM_ROTVEC, QUAT_ROTATE, EULER_FROM_QUAT_ONE,
    QUAT_FROM_EULER_ONE, AXIS_ANGLE_FROM_QUAT, QUAT_COMPOSE, QUAT_SLERP, SLERP_KEYS, N_KINDS
};

static const char *const kind_names[N_KINDS] = {
    "matrix_from_quat", "rotvec_from_quat", "quat_angle", "quat_from_rotvec", "quat_rotate", "euler_from_quat_one",
    "quat_from_euler_one", "axis_angle_from_quat", "quat_compose", "quat_slerp", "slerp_keys",
};

/* Python's max(a, b) and min(a, b) of two floats: b only if b > a (b < a). */
static inline double py_max(double a, double b) { return b > a ? b : a; }
static inline double py_min(double a, double b) { return b < a ? b : a; }

/* _kernels.exact.two_sum: a + b = *s + *e exactly */
static inline void two_sum(double a, double b, double *s, double *e) {
    double ss = a + b;
    double bb = ss - a;
    *s = ss;
    *e = (a - (ss - bb)) + (b - bb);
}

/* _kernels.quaternion.norm3 */
static double norm3(double x, double y, double z) {
    double s = x * x + y * y + z * z;
    if (N2_MIN <= s && s <= N2_MAX) return sqrt(s);
    double ax = fabs(x), ay = fabs(y), az = fabs(z);
    double m = py_max(ax, py_max(ay, az));
    if (!(0.0 < m && m < INFINITY)) return ax + ay + az;
    x = x / m;
    y = y / m;
    z = z / m;
    return m * sqrt(x * x + y * y + z * z);
}

/* _kernels.quaternion.norm3_exact: |v| = t + t_lo for s in [N2_MIN, N2_MAX]; s, rel = t_lo / t */
static void norm3_exact(double x, double y, double z, double *t_out, double *t_lo_out, double *s_out,
                        double *rel_out) {
    double p1 = x * x, e1 = fma(x, x, -p1);
    double p2 = y * y, e2 = fma(y, y, -p2);
    double p3 = z * z, e3 = fma(z, z, -p3);
    double s, c1, c2;
    two_sum(p1, p2, &s, &c1);
    two_sum(s, p3, &s, &c2);
    double lo = ((e1 + e2) + e3) + (c1 + c2);
    double t = sqrt(s);
    double r = t > 0.0 ? 1.0 / t : 0.0;
    double t_lo = (fma(-t, t, s) + lo) * (0.5 * r);
    *t_out = t;
    *t_lo_out = t_lo;
    *s_out = s;
    *rel_out = t_lo * r;
}

/* _kernels.quaternion.norm3_split */
static void norm3_split(double x, double y, double z, double *t, double *t_lo, double *rel) {
    double s;
    norm3_exact(x, y, z, t, t_lo, &s, rel);
    if (!(N2_MIN <= s && s <= N2_MAX)) {
        *t = norm3(x, y, z);
        *t_lo = 0.0;
        *rel = 0.0;
    }
}

/* _kernels.trig.atan2 */
static const double R[9] = {-0.041034266985419496, 0.057529943904780285, -0.06658687414697743,
                            0.07692017877237385, -0.09090902874969416, 0.11111111035986847,
                            -0.1428571428525851, 0.19999999999998933, -0.3333333333333333};
#define ATAN_HALF 0.4636476090008061
#define ATAN_HALF_TAIL 2.2698777452961687e-17
#define PI_4 0.7853981633974483
#define PI_4_TAIL 3.061616997868383e-17
#define MOREBITS 6.123233995736765886130e-17
#define TWO_600 0x1p600
#define TWO_M900 0x1p-900
#define TWO_M1000 0x1p-1000
#define HALF_PI (0.5 * M_PI)

/* Dekker's Fast2Sum: a + b = *s + *e exactly when a = 0 or |a| >= |b| (_kernels.exact.fast_two_sum) */
static inline void fast_two_sum(double a, double b, double *s, double *e) {
    double ss = a + b;
    *s = ss;
    *e = b - (ss - a);
}

/* _kernels.trig._atan2_quadrant: atan2(ay, ax) for ay, ax >= 0 as *h + *lo */
static void atan2_quadrant(double ay, double ax, double *h_out, double *lo_out) {
    int swap = ay > ax;
    double n = swap ? ax : ay;
    double d = swap ? ay : ax;
    int big = d == INFINITY;
    double big_head = n == INFINITY ? PI_4 : 0.0;
    double big_tail = n == INFINITY ? PI_4_TAIL : 0.0;
    double scale = d < TWO_M900 ? TWO_600 : 1.0;
    n = n * scale;
    d = d * scale;
    d = d < TWO_M1000 ? TWO_M1000 : d;
    int low = n <= 0.25 * d, high = n > 0.75 * d;
    double c = low ? 0.0 : (high ? 1.0 : 0.5);
    double head = low ? 0.0 : (high ? PI_4 : ATAN_HALF);
    double tail = low ? 0.0 : (high ? PI_4_TAIL : ATAN_HALF_TAIL);
    double num = n - c * d;
    double den, den_e, h, lo, e;
    fast_two_sum(d, c * n, &den, &den_e);
    double rden = 1.0 / den;
    double u = num * rden;
    double u_lo = (fma(-u, den, num) - u * den_e) * rden;
    double z = u * u;
    double z2 = z * z;
    double r01 = fma(R[0], z, R[1]), r23 = fma(R[2], z, R[3]);
    double r45 = fma(R[4], z, R[5]), r67 = fma(R[6], z, R[7]);
    double rz = fma(fma(fma(r01, z2, r23), z2 * z2, fma(r45, z2, r67)), z, R[8]);
    fast_two_sum(head, u, &h, &lo);
    lo = lo + ((u * z * rz + u_lo * (1.0 - z)) + tail);
    h = big ? big_head : h;
    lo = big ? big_tail : lo;
    if (swap) {
        fast_two_sum(HALF_PI, -h, &h, &e);
        lo = e + (MOREBITS - lo);
    }
    *h_out = h;
    *lo_out = lo;
}

/* _kernels.trig.atan2 */
static double poly_atan2(double y, double x) {
    double h, lo, e;
    atan2_quadrant(fabs(y), fabs(x), &h, &lo);
    if (copysign(1.0, x) < 0.0) {
        fast_two_sum(M_PI, -h, &h, &e);
        lo = e + (2.0 * MOREBITS - lo);
    }
    return copysign(h + lo, y);
}

/* _kernels.trig.atan2_nonneg */
static double poly_atan2_nonneg(double y, double x) {
    double h, lo;
    atan2_quadrant(y, x, &h, &lo);
    return h + lo;
}

/* _kernels.trig.sincos: sin x, cos x and whether |x| <= SINCOS_MAX (else not sin and cos) */
#define P1 1.57079632673412561417e00
#define P2 6.07710050630396597660e-11
#define P3 2.02226624871116645580e-21
#define P4 8.47842766036889956997e-32
#define TWO_OVER_PI 6.36619772367581382433e-01
#define REDUCE_MAX (2097152.0 * P1)
#define ROUND_CONST 6755399441055744.0
static const double SP[6] = {1.58962301576546568060e-10, -2.50507477628578072866e-8, 2.75573136213857245213e-6,
                             -1.98412698295895385996e-4, 8.33333333332211858878e-3, -1.66666666666666307295e-1};
static const double CP[6] = {-1.13585365213876817300e-11, 2.08757008419747316778e-9, -2.75573141792967388112e-7,
                             2.48015872888517045348e-5, -1.38888888888730564116e-3, 4.16666666666665929218e-2};

static int poly_sincos(double x, double *sin_out, double *cos_out) {
    int exact = fabs(x) <= REDUCE_MAX;
    double a = exact ? fabs(x) : REDUCE_MAX;
    double n = (a * TWO_OVER_PI + ROUND_CONST) - ROUND_CONST;
    double t = fma(-n, P1, a);
    double w = n * P2;
    double r = t - w;
    double b = r - t;
    double e = (t - (r - b)) - (w + b);
    w = n * P3;
    double y0 = r - w;
    b = y0 - r;
    e = fma(-n, P4, e + ((r - (y0 - b)) - (w + b)));
    r = y0 + e;
    double y1 = e - (r - y0);
    y0 = r;
    double z = y0 * y0;
    double sp = fma(fma(fma(fma(fma(SP[0], z, SP[1]), z, SP[2]), z, SP[3]), z, SP[4]), z, SP[5]);
    double cp = fma(fma(fma(fma(fma(CP[0], z, CP[1]), z, CP[2]), z, CP[3]), z, CP[4]), z, CP[5]);
    double hz = 0.5 * z;
    double s = y0 + fma(y0 * z, sp, y1 * (1.0 - hz));
    w = 1.0 - hz;
    double c = w + (((1.0 - w) - hz) + fma(z * z, cp, -(y0 * y1)));
    long k = (long)n;
    int odd = (k & 1) == 1;
    double sa = odd ? c : s;
    double ca = odd ? s : c;
    sa = (k & 2) == 2 ? -sa : sa;
    ca = ((k + 1) & 2) == 2 ? -ca : ca;
    *sin_out = copysign(1.0, x) * sa;
    *cos_out = ca;
    return exact;
}

/* Each function below returns 0 where the Python path must answer: where it raises
 * (a non-finite vector, a norm beyond the float range, a division by zero that only a
 * quaternion that is no rotation reaches). */

/* _kernels.matrix.matrix_from_quat */
static int matrix_from_quat(const double *q, double *o) {
    double w = q[0], x = q[1], y = q[2], z = q[3];
    double xx = x * x, yy = y * y, zz = z * z;
    double xy = x * y, xz = x * z, yz = y * z;
    double wx = w * x, wy = w * y, wz = w * z;
    double n2 = w * w + xx + yy + zz;
    if (n2 == 0.0) return 0;
    double s = 2.0 / n2;
    o[0] = 1.0 - s * (yy + zz);
    o[1] = s * (xy - wz);
    o[2] = s * (xz + wy);
    o[3] = s * (xy + wz);
    o[4] = 1.0 - s * (xx + zz);
    o[5] = s * (yz - wx);
    o[6] = s * (xz - wy);
    o[7] = s * (yz + wx);
    o[8] = 1.0 - s * (xx + yy);
    return 1;
}

/* The quaternion q with w >= 0 (the exporters' shortest set, as `if w < 0.0: w, x, y, z = -w, ...`) */
static inline void positive_w(const double *q, double *w, double *x, double *y, double *z) {
    double f = q[0] < 0.0 ? -1.0 : 1.0;
    *w = f * q[0];
    *x = f * q[1];
    *y = f * q[2];
    *z = f * q[3];
}

/* _kernels.rotvec.rotvec_from_quat */
static int rotvec_from_quat(const double *q, double *o) {
    double w, x, y, z;
    positive_w(q, &w, &x, &y, &z);
    double s, s_lo, rel;
    norm3_split(x, y, z, &s, &s_lo, &rel);
    if (!(s > 0.0)) {
        o[0] = 2.0 * x;
        o[1] = 2.0 * y;
        o[2] = 2.0 * z;
        return 1;
    }
    double a = poly_atan2_nonneg(s, w);
    double n2 = s * s + w * w;
    if (n2 == 0.0) return 0;
    double k = 2.0 * (a + s_lo * (w / n2 - a / s)) / s;
    o[0] = k * x;
    o[1] = k * y;
    o[2] = k * z;
    return 1;
}

/* _kernels.rotvec.axis_angle_from_quat: o[0..2] the unit axis, o[3] the angle */
static void axis_angle_from_quat(const double *q, double *o) {
    double w, x, y, z;
    positive_w(q, &w, &x, &y, &z);
    double s = norm3(x, y, z);
    if (s == 0.0) {
        o[0] = 1.0;
        o[1] = o[2] = o[3] = 0.0;
        return;
    }
    o[0] = x / s;
    o[1] = y / s;
    o[2] = z / s;
    o[3] = 2.0 * poly_atan2_nonneg(s, w);
}

/* _kernels.quaternion.rotation_angle */
static double quat_angle(const double *q) { return 2.0 * poly_atan2_nonneg(norm3(q[1], q[2], q[3]), fabs(q[0])); }

/* _kernels.rotvec._rotvec_combine */
static void rotvec_combine(double x, double y, double z, double t, double t_lo, double rel, double sn, double c,
                           double *o) {
    double d = 0.5 * t_lo;
    double s = (sn + (d * c - sn * rel)) / t;
    o[0] = c - d * sn;
    o[1] = s * x;
    o[2] = s * y;
    o[3] = s * z;
}

/* _kernels.rotvec.quat_from_rotvec and quat_from_rotvec_common */
static int quat_from_rotvec(const double *v, double *o) {
    double x = v[0], y = v[1], z = v[2]; /* finite: read_item */
    double t, t_lo, s2, rel, sn, c;
    norm3_exact(x, y, z, &t, &t_lo, &s2, &rel);
    int common = (s2 >= N2_MIN) & (s2 <= N2_MAX);
    t = common ? t : 1.0;
    int exact = poly_sincos(0.5 * t, &sn, &c);
    rotvec_combine(x, y, z, t, t_lo, rel, sn, c, o);
    if (common & exact) return 1;
    norm3_split(x, y, z, &t, &t_lo, &rel);
    if (!(t > 0.0)) {
        o[0] = 1.0;
        o[1] = 0.5 * x;
        o[2] = 0.5 * y;
        o[3] = 0.5 * z;
        return 1;
    }
    if (t == INFINITY) return 0;
    double h = 0.5 * t;
    sn = sin(h);
    c = cos(h);
    if (t > FIRST_ORDER_MAX) {
        double d = 0.5 * t_lo, sd = sin(d), cd = cos(d);
        double sn2 = sn * cd + c * sd;
        c = c * cd - sn * sd;
        sn = sn2;
        t_lo = 0.0;
    }
    rotvec_combine(x, y, z, t, t_lo, rel, sn, c, o);
    return 1;
}

/* _kernels.quaternion.compose: the Hamilton product a b, renormalised (unit_fast) where
 * | |q|^2 - 1 | > tol (functional.quat_compose picks tol by the result's dtype) */
static void quat_compose(const double *a, const double *b, double tol, double *o) {
    double w = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    double x = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
    double y = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    double z = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
    if (fabs(w * w + x * x + y * y + z * z - 1.0) > tol) {
        double n2 = w * w + x * x + y * y + z * z;
        double r = n2 > 0.0 ? 1.0 / sqrt(n2) : INFINITY;
        w *= r, x *= r, y *= r, z *= r;
    }
    o[0] = w, o[1] = x, o[2] = y, o[3] = z;
}

/* _kernels.quaternion.rotate (ops.quat_rotate raises for a non-finite vector) */
static int quat_rotate(const double *q, const double *v, double *o) {
    double w = q[0], x = q[1], y = q[2], z = q[3];
    double vx = v[0], vy = v[1], vz = v[2]; /* finite: read_item */
    double cx = y * vz - z * vy;
    double cy = z * vx - x * vz;
    double cz = x * vy - y * vx;
    double d = x * vx + y * vy + z * vz;
    double uu = x * x + y * y + z * z;
    double n2 = w * w + uu;
    if (n2 == 0.0) return 0;
    double s = 2.0 / n2;
    o[0] = vx + s * (w * cx + x * d - vx * uu);
    o[1] = vy + s * (w * cy + y * d - vy * uu);
    o[2] = vz + s * (w * cz + z * d - vz * uu);
    return 1;
}

/* _kernels.euler.euler_from_quat for basis axes i, j, k (0, 1, 2 for x, y, z): euler_abcd,
 * middle_angle, first_angle, third_angle and in_caller_order. 0 at gimbal lock, whose
 * rule (and report) the Python path applies. */
static int euler_from_quat(const double *q, long i, long j, long k, int intrinsic, double scale, double lock_tol,
                           double *o) {
    double w = q[0], v[3] = {q[1], q[2], q[3]};
    if (intrinsic) {
        long t = i;
        i = k;
        k = t;
    }
    int proper = k == i;
    long m = proper ? 3 - i - j : k;
    double e = (((j - i) % 3 + 3) % 3) == 1 ? 1.0 : -1.0; /* Python's % is never negative */
    double vi = v[i], vj = v[j], vm = v[m];
    double a, b, c, d, lam, sign3;
    if (proper) {
        a = w;
        b = vi;
        c = vj;
        d = e * vm;
        lam = 0.0;
        sign3 = 1.0;
    } else {
        a = w - vj;
        b = vi + e * vm;
        c = w + vj;
        d = e * vm - vi;
        lam = 0.5 * M_PI;
        sign3 = e;
    }
    double hab = sqrt(a * a + b * b);
    double hcd = sqrt(c * c + d * d);
    /* squares beyond the float range (a quaternion far from unit): the Python path answers */
    if (isinf(hab) || isinf(hcd)) return 0;
    double middle = 2.0 * poly_atan2_nonneg(hcd, hab) - lam;
    if (py_min(hab, hcd) <= 0.5 * lock_tol * py_max(hab, hcd)) return 0;
    double t1 = poly_atan2(b * c - a * d, a * c + b * d);
    if (t1 == -M_PI) t1 = M_PI;
    double t3 = poly_atan2(b * c + a * d, a * c - b * d);
    if (t3 == -M_PI) t3 = M_PI;
    t3 = sign3 * t3;
    if (t3 == -M_PI) t3 = M_PI;
    if (intrinsic) {
        o[0] = t3 * scale;
        o[1] = middle * scale;
        o[2] = t1 * scale;
    } else {
        o[0] = t1 * scale;
        o[1] = middle * scale;
        o[2] = t3 * scale;
    }
    return 1;
}

/* _kernels.quaternion.multiply: the Hamilton product a b, of quaternions held as scalars */
#define MULTIPLY(a0, a1, a2, a3, b0, b1, b2, b3, o)                                                                   \
    do {                                                                                                           \
        (o)[0] = (a0) * (b0) - (a1) * (b1) - (a2) * (b2) - (a3) * (b3);                                            \
        (o)[1] = (a0) * (b1) + (a1) * (b0) + (a2) * (b3) - (a3) * (b2);                                            \
        (o)[2] = (a0) * (b2) - (a1) * (b3) + (a2) * (b0) + (a3) * (b1);                                            \
        (o)[3] = (a0) * (b3) + (a1) * (b2) - (a2) * (b1) + (a3) * (b0);                                            \
    } while (0)

/* the same, of quaternions held as arrays */
static void multiply(const double *a, const double *b, double *o) {
    MULTIPLY(a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3], o);
}

/* _kernels.interpolation.slerp (arc, fraction, advance): a (a^-1 b)^t; path 0 short,
 * 1 long, 2 as given (_kernels.interpolation.SHORT, LONG, GIVEN) */
static void quat_slerp(const double *a, const double *b, double t, int path, double *o) {
    double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    double e = d >= 0.0 ? 1.0 : -1.0;
    double g = ((path == 0 && d < 0.0) || (path == 1 && d > 0.0)) ? -1.0 : 1.0;
    double conj[4] = {a[0], -a[1], -a[2], -a[3]};
    double diff[4] = {e * b[0] - a[0], e * b[1] - a[1], e * b[2] - a[2], e * b[3] - a[3]};
    double v[4], p[4];
    multiply(conj, diff, v);
    double ge = g * e;
    double vx = ge * v[1], vy = ge * v[2], vz = ge * v[3];
    d = g * d;
    double s = norm3(vx, vy, vz), h, nx = 1.0, ny = 0.0, nz = 0.0;
    if (s == 0.0) {
        h = d >= 0.0 ? 0.0 : M_PI;
    } else {
        h = poly_atan2(s, d);
        nx = vx / s;
        ny = vy / s;
        nz = vz / s;
    }
    double th = t * h;
    double sh = sin(0.5 * th);
    double k = sin(th);
    p[0] = -2.0 * sh * sh;
    p[1] = k * nx;
    p[2] = k * ny;
    p[3] = k * nz;
    multiply(a, p, v);
    o[0] = a[0] + v[0];
    o[1] = a[1] + v[1];
    o[2] = a[2] + v[2];
    o[3] = a[3] + v[3];
}

/* _kernels.interpolation.slerp_keys_rows for one query x: locate (from the guess 0),
 * segment_fraction, fraction and advance; keys (n, 4), arcs (n - 1, 4), times (n,) */
static void slerp_keys_one(const double *keys, const double *arcs, const double *times, npy_intp n, double x,
                           double *o) {
    npy_intp k = 0, last = n - 2;
    if (!(times[0] <= x && x <= times[1])) {
        npy_intp lo = 0, hi = last;
        while (lo < hi) {
            npy_intp mid = (lo + hi + 1) / 2;
            if (times[mid] <= x) {
                lo = mid;
            } else {
                hi = mid - 1;
            }
        }
        k = lo;
    }
    double t0 = times[k], t1 = times[k + 1], d = t1 - t0;
    double u = d == INFINITY ? (0.5 * x - 0.5 * t0) / (0.5 * t1 - 0.5 * t0) : (x - t0) / d;
    const double *arc = arcs + 4 * k, *a = keys + 4 * k;
    double th = u * arc[0];
    double sh = sin(0.5 * th);
    double kk = sin(th);
    double p[4] = {-2.0 * sh * sh, kk * arc[1], kk * arc[2], kk * arc[3]}, v[4];
    multiply(a, p, v);
    o[0] = a[0] + v[0];
    o[1] = a[1] + v[1];
    o[2] = a[2] + v[2];
    o[3] = a[3] + v[3];
}

/* sin(x) and cos(x). glibc's sincos computes both from one argument reduction with the
 * code of its sin and cos, so it gives their bits (tests/test_single.py holds the twins
 * to CPython's math.sin and math.cos) in about three quarters of their time. */
static inline void sin_cos(double x, double *s, double *c) {
#if defined(__GLIBC__)
    sincos(x, s, c);
#else
    *s = sin(x);
    *c = cos(x);
#endif
}

/* _kernels.euler.half_sincos and reduce_degrees: (cos, sin) of half an angle; 0 for
 * degrees of 2^52 or more, which the Python path reduces in integer arithmetic. */
static int half_sincos(double angle, int degrees, double *c, double *s) {
    if (!degrees) {
        sin_cos(0.5 * angle, s, c);
        return 1;
    }
    if (!(fabs(angle) < 4503599627370496.0)) return 0;
    /* Python's round(): half to even in any rounding mode (as CPython computes it), and
     * an int, whose zero has no sign (+ 0.0 turns -0.0 into 0.0, leaves the rest alone) */
    double turns = angle / 360.0;
    double n = round(turns);
    if (fabs(turns - n) == 0.5) n = 2.0 * round(turns / 2.0);
    n = n + 0.0;
    double h = 0.5 * (angle - 360.0 * n);
    double a = fabs(h);
    if (a == 45.0) {
        *c = sqrt(0.5);
        *s = copysign(sqrt(0.5), h);
    } else if (a > 45.0) {
        double ct;
        sin_cos((90.0 - a) * (M_PI / 180.0), c, &ct);
        *s = copysign(ct, h);
    } else {
        sin_cos(h * (M_PI / 180.0), s, c);
    }
    return 1;
}

/* _kernels.euler.quat_from_euler (axis_quat, chain) for three basis axes i, j, k. The
 * elementary quaternions are scalars, so they stay in registers: as an array written
 * component by component and read two at a time, each row stalled on store forwarding. */
static int quat_from_euler(const double *angles, const long *axes, int intrinsic, int degrees, double *o) {
    double c0, s0, c1, s1, c2, s2, m[4];
    if (!half_sincos(angles[0], degrees, &c0, &s0) || !half_sincos(angles[1], degrees, &c1, &s1) ||
        !half_sincos(angles[2], degrees, &c2, &s2))
        return 0;
    double x0 = axes[0] == 0 ? s0 : 0.0, y0 = axes[0] == 1 ? s0 : 0.0, z0 = axes[0] == 2 ? s0 : 0.0;
    double x1 = axes[1] == 0 ? s1 : 0.0, y1 = axes[1] == 1 ? s1 : 0.0, z1 = axes[1] == 2 ? s1 : 0.0;
    double x2 = axes[2] == 0 ? s2 : 0.0, y2 = axes[2] == 1 ? s2 : 0.0, z2 = axes[2] == 2 ? s2 : 0.0;
    if (intrinsic) {
        MULTIPLY(c0, x0, y0, z0, c1, x1, y1, z1, m);
        MULTIPLY(m[0], m[1], m[2], m[3], c2, x2, y2, z2, o);
    } else {
        MULTIPLY(c2, x2, y2, z2, c1, x1, y1, z1, m);
        MULTIPLY(m[0], m[1], m[2], m[3], c0, x0, y0, z0, o);
    }
    return 1;
}

/* Three axis indices (exact ints 0, 1, 2, the middle one unlike its neighbours) from
 * args[0..2]; 0 for anything else (an OverflowError may be set, which the caller clears). */
static int read_axes(PyObject *const *args, long *axes) {
    for (int n = 0; n < 3; n++) {
        if (!PyLong_CheckExact(args[n])) return 0;
        axes[n] = PyLong_AsLong(args[n]);
        if (axes[n] < 0 || axes[n] > 2) return 0;
    }
    return axes[1] != axes[0] && axes[1] != axes[2];
}

/* -- arrays in and out ---------------------------------------------------------------- */

/* The k components of a plain one-dimensional float64 or float32 ndarray of length k,
 * as doubles; its type number in *type. 0 when `obj` is anything else, or when a
 * component is not finite: the Python path answers for those (it raises, or returns the
 * NaN that CPython's math functions make, whose sign and payload libm's may not share). */
static int read_item(PyObject *obj, npy_intp k, double *out, int *type) {
    if (!PyArray_CheckExact(obj)) return 0;
    PyArrayObject *a = (PyArrayObject *)obj;
    if (PyArray_NDIM(a) != 1 || PyArray_DIM(a, 0) != k || !PyArray_ISBEHAVED_RO(a)) return 0;
    const char *p = PyArray_BYTES(a);
    npy_intp step = PyArray_STRIDE(a, 0);
    int t = PyArray_TYPE(a);
    if (t == NPY_DOUBLE) {
        for (npy_intp i = 0; i < k; i++) out[i] = *(const double *)(p + i * step);
    } else if (t == NPY_FLOAT) {
        for (npy_intp i = 0; i < k; i++) out[i] = (double)*(const float *)(p + i * step);
    } else {
        return 0;
    }
    for (npy_intp i = 0; i < k; i++) {
        if (!isfinite(out[i])) return 0;
    }
    *type = t;
    return 1;
}

/* The value of a 0-d float64 or float32 ndarray, finite; its type number in *type. 0
 * for anything else. */
static int read_scalar(PyObject *obj, double *out, int *type) {
    if (!PyArray_CheckExact(obj)) return 0;
    PyArrayObject *a = (PyArrayObject *)obj;
    if (PyArray_NDIM(a) != 0 || !PyArray_ISBEHAVED_RO(a)) return 0;
    int t = PyArray_TYPE(a);
    if (t == NPY_DOUBLE) {
        *out = *(const double *)PyArray_DATA(a);
    } else if (t == NPY_FLOAT) {
        *out = (double)*(const float *)PyArray_DATA(a);
    } else {
        return 0;
    }
    *type = t;
    return isfinite(*out);
}

/* The data of a C-contiguous float64 ndarray of shape (n, width) (width 0: (n,)) with
 * n >= min_rows rows; *n set. NULL for anything else. */
static const double *read_table(PyObject *obj, npy_intp width, npy_intp min_rows, npy_intp *n) {
    if (!PyArray_CheckExact(obj)) return NULL;
    PyArrayObject *a = (PyArrayObject *)obj;
    if (PyArray_NDIM(a) != (width ? 2 : 1) || PyArray_TYPE(a) != NPY_DOUBLE || !PyArray_IS_C_CONTIGUOUS(a) ||
        !PyArray_ISALIGNED(a) || PyArray_ISBYTESWAPPED(a))
        return NULL;
    if ((width && PyArray_DIM(a, 1) != width) || PyArray_DIM(a, 0) < min_rows) return NULL;
    *n = PyArray_DIM(a, 0);
    return (const double *)PyArray_DATA(a);
}

/* The path code of the strings "short", "long" and "given"; -1 for anything else. */
static int read_path(PyObject *obj) {
    static const char *const paths[3] = {"short", "long", "given"};
    if (!PyUnicode_CheckExact(obj)) return -1;
    for (int n = 0; n < 3; n++) {
        if (PyUnicode_CompareWithASCIIString(obj, paths[n]) == 0) return n;
    }
    return -1;
}

/* A new array of shape dims (nd axes) and type number `type` holding the n values; NULL
 * with no exception set where a value overflows float32 (numpy warns about that, so the
 * Python path answers). */
static PyObject *new_array(int nd, npy_intp *dims, int type, const double *values, int n) {
    if (type == NPY_FLOAT) {
        for (int i = 0; i < n; i++) {
            if (isinf((float)values[i]) && !isinf(values[i])) return NULL;
        }
    }
    PyObject *out = PyArray_SimpleNew(nd, dims, type);
    if (out == NULL) return NULL;
    void *data = PyArray_DATA((PyArrayObject *)out);
    if (type == NPY_DOUBLE) {
        memcpy(data, values, (size_t)n * sizeof(double));
    } else {
        float *f = (float *)data;
        for (int i = 0; i < n; i++) f[i] = (float)values[i];
    }
    return out;
}

static PyObject *new_scalar(int type, double value) {
    if (type == NPY_DOUBLE) {
        PyObject *s = PyArrayScalar_New(Double);
        if (s != NULL) PyArrayScalar_ASSIGN(s, Double, value);
        return s;
    }
    PyObject *s = PyArrayScalar_New(Float);
    if (s != NULL) PyArrayScalar_ASSIGN(s, Float, (float)value);
    return s;
}

/* The result for one item, or NULL with no exception set when the Python path must
 * answer. */
static PyObject *compute(int kind, PyObject *const *args, Py_ssize_t nargs) {
    double in[4], in2[3], in3[4], out[9];
    int type, type2;
    npy_intp dims[2] = {3, 3};
    switch (kind) {
    case MATRIX_FROM_QUAT:
        if (nargs != 1 || !read_item(args[0], 4, in, &type) || !matrix_from_quat(in, out)) return NULL;
        return new_array(2, dims, type, out, 9);
    case ROTVEC_FROM_QUAT:
        if (nargs != 1 || !read_item(args[0], 4, in, &type) || !rotvec_from_quat(in, out)) return NULL;
        return new_array(1, dims, type, out, 3);
    case AXIS_ANGLE_FROM_QUAT: {
        if (nargs != 1 || !read_item(args[0], 4, in, &type)) return NULL;
        axis_angle_from_quat(in, out);
        dims[0] = 3;
        PyObject *axis = new_array(1, dims, type, out, 3);
        if (axis == NULL) return NULL;
        PyObject *angle = new_scalar(type, out[3]);
        if (angle == NULL) {
            Py_DECREF(axis);
            return NULL;
        }
        PyObject *pair = PyTuple_New(2);
        if (pair == NULL) {
            Py_DECREF(axis);
            Py_DECREF(angle);
            return NULL;
        }
        PyTuple_SET_ITEM(pair, 0, axis);
        PyTuple_SET_ITEM(pair, 1, angle);
        return pair;
    }
    case QUAT_ANGLE:
        if (nargs != 1 || !read_item(args[0], 4, in, &type)) return NULL;
        return new_scalar(type, quat_angle(in));
    case QUAT_FROM_ROTVEC:
        if (nargs != 1 || !read_item(args[0], 3, in, &type) || !quat_from_rotvec(in, out)) return NULL;
        dims[0] = 4;
        return new_array(1, dims, type, out, 4);
    case EULER_FROM_QUAT_ONE: {
        /* (q, i, j, k, intrinsic, scale, lock_tol) -> (angles, False) */
        long axes[3];
        if (nargs != 7 || !read_item(args[0], 4, in, &type) || !read_axes(args + 1, axes)) return NULL;
        if (!PyBool_Check(args[4]) || !PyFloat_CheckExact(args[5]) || !PyFloat_CheckExact(args[6])) return NULL;
        if (!euler_from_quat(in, axes[0], axes[1], axes[2], args[4] == Py_True, PyFloat_AS_DOUBLE(args[5]),
                             PyFloat_AS_DOUBLE(args[6]), out))
            return NULL;
        dims[0] = 3;
        PyObject *angles = new_array(1, dims, type, out, 3);
        if (angles == NULL) return NULL;
        PyObject *pair = PyTuple_New(2);
        if (pair == NULL) {
            Py_DECREF(angles);
            return NULL;
        }
        Py_INCREF(Py_False);
        PyTuple_SET_ITEM(pair, 0, angles);
        PyTuple_SET_ITEM(pair, 1, Py_False);
        return pair;
    }
    case QUAT_FROM_EULER_ONE: {
        /* (angles, i, j, k, intrinsic, degrees) -> quaternion */
        long axes[3];
        if (nargs != 6 || !read_item(args[0], 3, in, &type) || !read_axes(args + 1, axes)) return NULL;
        if (!PyBool_Check(args[4]) || !PyBool_Check(args[5])) return NULL;
        if (!quat_from_euler(in, axes, args[4] == Py_True, args[5] == Py_True, out)) return NULL;
        dims[0] = 4;
        return new_array(1, dims, type, out, 4);
    }
    case QUAT_COMPOSE: {
        if (nargs != 2 || !read_item(args[0], 4, in, &type) || !read_item(args[1], 4, in3, &type2)) return NULL;
        int f32 = type == NPY_FLOAT && type2 == NPY_FLOAT;
        quat_compose(in, in3, f32 ? COMPOSE_TOL32 : COMPOSE_TOL64, out);
        dims[0] = 4;
        return new_array(1, dims, f32 ? NPY_FLOAT : NPY_DOUBLE, out, 4);
    }
    case QUAT_SLERP: {
        /* (a, b, t[, path]) */
        double t;
        int type3, path = nargs == 4 ? read_path(args[3]) : 0;
        if (nargs < 3 || nargs > 4 || path < 0 || !read_item(args[0], 4, in, &type) ||
            !read_item(args[1], 4, in3, &type2) || !read_scalar(args[2], &t, &type3))
            return NULL;
        quat_slerp(in, in3, t, path, out);
        dims[0] = 4;
        int f32 = type == NPY_FLOAT && type2 == NPY_FLOAT && type3 == NPY_FLOAT;
        return new_array(1, dims, f32 ? NPY_FLOAT : NPY_DOUBLE, out, 4);
    }
    case SLERP_KEYS: {
        /* (keys, arcs, times, t): t a 0-d float64 array */
        npy_intp n, n_arcs, n_times;
        double x;
        const double *keys, *arcs, *times;
        if (nargs != 4 || (keys = read_table(args[0], 4, 2, &n)) == NULL ||
            (arcs = read_table(args[1], 4, 1, &n_arcs)) == NULL || (times = read_table(args[2], 0, 2, &n_times)) == NULL ||
            n_arcs != n - 1 || n_times != n || !read_scalar(args[3], &x, &type) || type != NPY_DOUBLE)
            return NULL;
        slerp_keys_one(keys, arcs, times, n, x, out);
        dims[0] = 4;
        return new_array(1, dims, NPY_DOUBLE, out, 4);
    }
    case QUAT_ROTATE:
        if (nargs != 2 || !read_item(args[0], 4, in, &type) || !read_item(args[1], 3, in2, &type2)) return NULL;
        if (!quat_rotate(in, in2, out)) return NULL;
        return new_array(1, dims, type == NPY_FLOAT && type2 == NPY_FLOAT ? NPY_FLOAT : NPY_DOUBLE, out, 3);
    }
    return NULL;
}

/* -- the Single type -------------------------------------------------------------------- */

typedef struct {
    PyObject_HEAD
    vectorcallfunc vectorcall;
    PyObject *python; /* the Python function: every other input, and its metadata */
    PyObject *weakrefs;
    int kind;
} Single;

static PyObject *Single_vectorcall(PyObject *op, PyObject *const *args, size_t nargsf, PyObject *kwnames) {
    Single *self = (Single *)op;
    if (kwnames == NULL) {
        PyObject *result = compute(self->kind, args, PyVectorcall_NARGS(nargsf));
        if (result != NULL) return result;
        if (PyErr_Occurred()) {
            if (!PyErr_ExceptionMatches(PyExc_OverflowError)) return NULL;
            PyErr_Clear(); /* an axis index beyond a C long: the Python path says what it is */
        }
    }
    return PyObject_Vectorcall(self->python, args, nargsf, kwnames);
}

static PyObject *Single_new(PyTypeObject *type, PyObject *args, PyObject *kwds) {
    PyObject *python;
    if (kwds != NULL && PyDict_GET_SIZE(kwds) != 0) {
        PyErr_SetString(PyExc_TypeError, "Single() takes no keyword arguments");
        return NULL;
    }
    if (!PyArg_ParseTuple(args, "O:Single", &python)) return NULL;
    PyObject *name = PyObject_GetAttrString(python, "__name__");
    if (name == NULL) return NULL;
    int kind = -1;
    for (int i = 0; i < N_KINDS; i++) {
        if (PyUnicode_Check(name) && PyUnicode_CompareWithASCIIString(name, kind_names[i]) == 0) kind = i;
    }
    if (kind < 0) {
        PyErr_Format(PyExc_ValueError, "no C twin for a function named %R", name);
        Py_DECREF(name);
        return NULL;
    }
    Py_DECREF(name);
    Single *self = (Single *)type->tp_alloc(type, 0);
    if (self == NULL) return NULL;
    self->vectorcall = Single_vectorcall;
    Py_INCREF(python);
    self->python = python;
    self->kind = kind;
    return (PyObject *)self;
}

static int Single_traverse(PyObject *op, visitproc visit, void *arg) {
    Py_VISIT(((Single *)op)->python);
    return 0;
}

static int Single_clear(PyObject *op) {
    Py_CLEAR(((Single *)op)->python);
    return 0;
}

static void Single_dealloc(PyObject *op) {
    PyObject_GC_UnTrack(op);
    if (((Single *)op)->weakrefs != NULL) PyObject_ClearWeakRefs(op);
    Single_clear(op);
    Py_TYPE(op)->tp_free(op);
}

/* The Python function's attributes (__name__, __qualname__, __module__, __doc__,
 * __annotations__, ...), so help(), inspect and typing read as before; __wrapped__ is
 * the function itself. */
static PyObject *Single_getattro(PyObject *op, PyObject *name) {
    Single *self = (Single *)op;
    if (PyUnicode_Check(name)) {
        if (PyUnicode_CompareWithASCIIString(name, "__wrapped__") == 0) {
            Py_INCREF(self->python);
            return self->python;
        }
        if (PyUnicode_CompareWithASCIIString(name, "__doc__") == 0 ||
            PyUnicode_CompareWithASCIIString(name, "__module__") == 0)
            return PyObject_GetAttr(self->python, name);
    }
    PyObject *value = PyObject_GenericGetAttr(op, name);
    if (value != NULL || !PyErr_ExceptionMatches(PyExc_AttributeError)) return value;
    PyErr_Clear();
    return PyObject_GetAttr(self->python, name);
}

/* Pickled (and copied) by reference, as functions are: module and qualified name. */
static PyObject *Single_reduce(PyObject *op, PyObject *unused) {
    return PyObject_GetAttrString(((Single *)op)->python, "__qualname__");
}

/* Looked up on a class, it stays itself (as a builtin function does): no binding. */
static PyObject *Single_get(PyObject *op, PyObject *obj, PyObject *type) {
    Py_INCREF(op);
    return op;
}

static PyMethodDef Single_methods[] = {
    {"__reduce__", Single_reduce, METH_NOARGS, NULL},
    {NULL, NULL, 0, NULL},
};

static PyObject *Single_repr(PyObject *op) {
    return PyUnicode_FromFormat("<C twin of %R>", ((Single *)op)->python);
}

static PyTypeObject SingleType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "orientation._single.Single",
    .tp_doc = "Single(f): f of orientation.functional, computed in C for single float items.",
    .tp_basicsize = sizeof(Single),
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_GC | Py_TPFLAGS_HAVE_VECTORCALL,
    .tp_vectorcall_offset = offsetof(Single, vectorcall),
    .tp_call = PyVectorcall_Call,
    .tp_new = Single_new,
    .tp_dealloc = Single_dealloc,
    .tp_traverse = Single_traverse,
    .tp_clear = Single_clear,
    .tp_getattro = Single_getattro,
    .tp_repr = Single_repr,
    .tp_methods = Single_methods,
    .tp_descr_get = Single_get,
    .tp_weaklistoffset = offsetof(Single, weakrefs),
};

/* fma(a, b, c): libm's a * b + c with one rounding, for the interpreted kernels (the
 * compiled ones emit the instruction); quiet, as the instruction is, about inf and NaN. */
static PyObject *module_fma(PyObject *unused, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 3) {
        PyErr_Format(PyExc_TypeError, "fma expected 3 arguments, got %zd", nargs);
        return NULL;
    }
    double v[3];
    for (int i = 0; i < 3; i++) {
        v[i] = PyFloat_CheckExact(args[i]) ? PyFloat_AS_DOUBLE(args[i]) : PyFloat_AsDouble(args[i]);
        if (v[i] == -1.0 && PyErr_Occurred()) return NULL;
    }
    return PyFloat_FromDouble(fma(v[0], v[1], v[2]));
}

/* -- row loops over the twins: batches of the loop kernels -------------------------------
 *
 * `rows(index, a, out, *params)` runs the twin of the loop kernel LOOPS names by `index`
 * (orientation/_kernels, the same name and arguments) over every row of the C-contiguous
 * float64 arrays `a` (n, width in) and `out` (n, width out), without the GIL, and returns
 * the indices of the rows it leaves to the Python path (a non-finite component, or where
 * the twin above returns 0), usually none; None when the arguments are not the ones it
 * serves (another dtype or layout, other parameters), which the kernel itself then takes.
 * orientation._kernels.kernel calls it and runs each row it leaves through the kernel's
 * own Python: so every row gets the kernel's bits, and the result (the first bad row, the
 * number at gimbal lock) is the kernel's own. */

enum loop {
    LOOP_MATRIX_FROM_QUAT, LOOP_ROTVEC_FROM_QUAT, LOOP_QUAT_FROM_ROTVEC, LOOP_EULER_FROM_QUAT, LOOP_QUAT_FROM_EULER,
    LOOP_NORMALIZE_FAST, LOOP_NORMALIZE_FAST_XYZW, LOOP_NORMALIZE, N_LOOPS
};

/* each loop: the kernel's name, its rows' widths in and out, its parameters after the two
 * arrays, what the kernel returns ("none"; "first": the first bad row or -1; "count": how
 * many rows it flags; "all": whether it flags none), and whether it serves every batch
 * (as fast as the compiled kernel) or only a process's first batches, in place of the
 * interpreted kernel: the compiled loops vectorise and these do not (measured in
 * benchmarks/row_loops_bench.py) */
static const struct {
    const char *name;
    int width_in, width_out, n_params;
    const char *result;
    int always;
} loops[N_LOOPS] = {
    {"matrix_from_quat_rows", 4, 9, 0, "none", 0},
    {"rotvec_from_quat_rows", 4, 3, 0, "none", 0},
    {"quat_from_rotvec_rows", 3, 4, 0, "first", 0},
    {"euler_from_quat_rows", 4, 3, 6, "count", 0},
    {"quat_from_euler_rows", 3, 4, 5, "first", 1},
    {"normalize_fast_rows", 4, 4, 0, "all", 0},
    {"normalize_fast_xyzw_rows", 4, 4, 0, "all", 0},
    {"normalize_rows", 4, 4, 0, "first", 0},
};

static inline int finite_row(const double *v, int k) {
    int ok = 1;
    for (int i = 0; i < k; i++) ok &= isfinite(v[i]) != 0;
    return ok;
}

/* _kernels.quaternion.unit_fast: q / |q| assuming a safe |q|^2; whether it was safe */
static inline int unit_fast(double w, double x, double y, double z, double *o) {
    double n2 = w * w + x * x + y * y + z * z;
    double r = n2 > 0.0 ? 1.0 / sqrt(n2) : INFINITY;
    o[0] = w * r;
    o[1] = x * r;
    o[2] = y * r;
    o[3] = z * r;
    return N2_MIN <= n2 && n2 <= N2_MAX;
}

typedef struct {
    long axes[3];
    int intrinsic, degrees;
    double scale, lock_tol;
} loop_params;

/* The twins inlined into each loop (GCC's inliner leaves the larger ones as calls). */
#if defined(__GNUC__) && !defined(__clang__)
#define LOOP_ATTRIBUTES __attribute__((flatten))
#else
#define LOOP_ATTRIBUTES
#endif

/* Each loop computes every row and sets left[r] where the Python path must answer row r
 * (what it wrote there is then overwritten); it returns how many such rows there are.
 * `out` holds C-contiguous rows. NAME reads C-contiguous rows of `a`; NAME_strided reads
 * rows `ar` and components `ac` doubles apart (a column-major array, a slice), each row
 * copied first. */
#define ROW_LOOP(name, width_in, body)                                                                              \
    LOOP_ATTRIBUTES                                                                                                 \
    static Py_ssize_t name(const double *restrict a, npy_intp ar, npy_intp ac, double *restrict out,               \
                           unsigned char *restrict left, Py_ssize_t n, const loop_params *p) {                      \
        (void)ar, (void)ac;                                                                                         \
        Py_ssize_t count = 0;                                                                                       \
        for (Py_ssize_t r = 0; r < n; r++) {                                                                        \
            const double *q = a + width_in * r;                                                                     \
            int ok = body;                                                                                          \
            left[r] = !ok;                                                                                          \
            count += !ok;                                                                                           \
        }                                                                                                           \
        return count;                                                                                               \
    }                                                                                                               \
    LOOP_ATTRIBUTES                                                                                                 \
    static Py_ssize_t name##_strided(const double *restrict a, npy_intp ar, npy_intp ac, double *restrict out,     \
                                     unsigned char *restrict left, Py_ssize_t n, const loop_params *p) {            \
        Py_ssize_t count = 0;                                                                                       \
        for (Py_ssize_t r = 0; r < n; r++) {                                                                        \
            double q[width_in];                                                                                     \
            for (int c = 0; c < width_in; c++) q[c] = a[r * ar + c * ac];                                           \
            int ok = body;                                                                                          \
            left[r] = !ok;                                                                                          \
            count += !ok;                                                                                           \
        }                                                                                                           \
        return count;                                                                                               \
    }

ROW_LOOP(loop_matrix_from_quat, 4, finite_row(q, 4) & matrix_from_quat(q, out + 9 * r))
ROW_LOOP(loop_rotvec_from_quat, 4, finite_row(q, 4) && rotvec_from_quat(q, out + 3 * r))
ROW_LOOP(loop_quat_from_rotvec, 3, finite_row(q, 3) && quat_from_rotvec(q, out + 4 * r))
ROW_LOOP(loop_euler_from_quat, 4,
         finite_row(q, 4) & euler_from_quat(q, p->axes[0], p->axes[1], p->axes[2], p->intrinsic, p->scale,
                                            p->lock_tol, out + 3 * r))
ROW_LOOP(loop_quat_from_euler, 3, finite_row(q, 3) && quat_from_euler(q, p->axes, p->intrinsic, p->degrees, out + 4 * r))
/* normalize_fast_rows and its (x, y, z, w) reader: left, the unsafe rows (written all the same) */
ROW_LOOP(loop_normalize_fast, 4, unit_fast(q[0], q[1], q[2], q[3], out + 4 * r))
ROW_LOOP(loop_normalize_fast_xyzw, 4, unit_fast(q[3], q[0], q[1], q[2], out + 4 * r))
/* normalize_rows: _kernels.quaternion.normalize where |q|^2 is safe (so q finite) is unit_fast */
ROW_LOOP(loop_normalize, 4, unit_fast(q[0], q[1], q[2], q[3], out + 4 * r))

typedef Py_ssize_t (*loop_fn)(const double *restrict, npy_intp, npy_intp, double *restrict, unsigned char *restrict,
                              Py_ssize_t, const loop_params *);

/* [loop][whether a's rows are strided] */
static const loop_fn loop_fns[N_LOOPS][2] = {
    {loop_matrix_from_quat, loop_matrix_from_quat_strided},
    {loop_rotvec_from_quat, loop_rotvec_from_quat_strided},
    {loop_quat_from_rotvec, loop_quat_from_rotvec_strided},
    {loop_euler_from_quat, loop_euler_from_quat_strided},
    {loop_quat_from_euler, loop_quat_from_euler_strided},
    {loop_normalize_fast, loop_normalize_fast_strided},
    {loop_normalize_fast_xyzw, loop_normalize_fast_xyzw_strided},
    {loop_normalize, loop_normalize_strided},
};

/* an aligned, native float64 array of shape (n, width): C-contiguous and writeable if
 * it is written, of any strides in whole doubles if it is read */
static int plain_rows(PyObject *obj, npy_intp n, int width, int writeable) {
    if (!PyArray_Check(obj)) return 0;
    PyArrayObject *x = (PyArrayObject *)obj;
    if (PyArray_TYPE(x) != NPY_DOUBLE || PyArray_NDIM(x) != 2 || PyArray_DIM(x, 1) != width) return 0;
    if (n >= 0 && PyArray_DIM(x, 0) != n) return 0;
    if (writeable) return PyArray_ISCARRAY(x);
    npy_intp d = (npy_intp)sizeof(double);
    return PyArray_ISALIGNED(x) && PyArray_ISNOTSWAPPED(x) && PyArray_STRIDE(x, 0) % d == 0 &&
           PyArray_STRIDE(x, 1) % d == 0;
}

static PyObject *module_rows(PyObject *unused, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs < 3 || !PyLong_CheckExact(args[0])) {
        PyErr_SetString(PyExc_TypeError, "rows(index, a, out, *params) expects an int, then two arrays");
        return NULL;
    }
    long kind = PyLong_AsLong(args[0]);
    if (kind == -1 && PyErr_Occurred()) return NULL;
    if (kind < 0 || kind >= N_LOOPS) {
        PyErr_Format(PyExc_ValueError, "no row loop %ld: expected 0 to %d", kind, N_LOOPS - 1);
        return NULL;
    }
    PyObject *const *params = args + 3;
    loop_params p = {{0, 0, 0}, 0, 0, 1.0, 0.0};
    int served = nargs - 3 == loops[kind].n_params && plain_rows(args[1], -1, loops[kind].width_in, 0);
    npy_intp n = served ? PyArray_DIM((PyArrayObject *)args[1], 0) : 0;
    served = served && plain_rows(args[2], n, loops[kind].width_out, 1);
    if (served && kind == LOOP_EULER_FROM_QUAT) {
        /* (i, j, k, intrinsic, scale, lock_tol) */
        served = read_axes(params, p.axes) && PyBool_Check(params[3]) && PyFloat_CheckExact(params[4]) &&
                 PyFloat_CheckExact(params[5]);
        if (served) {
            p.intrinsic = params[3] == Py_True;
            p.scale = PyFloat_AS_DOUBLE(params[4]);
            p.lock_tol = PyFloat_AS_DOUBLE(params[5]);
        }
    } else if (served && kind == LOOP_QUAT_FROM_EULER) {
        /* (i, j, k, intrinsic, degrees) */
        served = read_axes(params, p.axes) && PyBool_Check(params[3]) && PyBool_Check(params[4]);
        p.intrinsic = params[3] == Py_True;
        p.degrees = params[4] == Py_True;
    }
    if (!served) {
        PyErr_Clear(); /* an axis beyond a C long: the kernel says what it is */
        Py_RETURN_NONE;
    }
    unsigned char *left = PyMem_RawMalloc(n > 0 ? (size_t)n : 1);
    if (left == NULL) return PyErr_NoMemory();
    const double *a = (const double *)PyArray_DATA((PyArrayObject *)args[1]);
    double *out = (double *)PyArray_DATA((PyArrayObject *)args[2]);
    npy_intp ar = PyArray_STRIDE((PyArrayObject *)args[1], 0) / (npy_intp)sizeof(double);
    npy_intp ac = PyArray_STRIDE((PyArrayObject *)args[1], 1) / (npy_intp)sizeof(double);
    int strided = !PyArray_IS_C_CONTIGUOUS((PyArrayObject *)args[1]);
    Py_ssize_t count;
    Py_BEGIN_ALLOW_THREADS
    count = loop_fns[kind][strided](a, ar, ac, out, left, (Py_ssize_t)n, &p);
    Py_END_ALLOW_THREADS
    npy_intp dims[1] = {count};
    PyObject *rows = PyArray_SimpleNew(1, dims, NPY_INTP);
    if (rows != NULL) {
        npy_intp *at = (npy_intp *)PyArray_DATA((PyArrayObject *)rows);
        for (Py_ssize_t r = 0, m = 0; m < count; r++) {
            if (left[r]) at[m++] = r;
        }
    }
    PyMem_RawFree(left);
    return rows;
}

/* LOOPS: {kernel name: (index for rows(), what the kernel returns, whether for every batch)} */
static int add_loops(PyObject *m) {
    PyObject *table = PyDict_New();
    if (table == NULL) return -1;
    for (int i = 0; i < N_LOOPS; i++) {
        PyObject *entry = Py_BuildValue("(isO)", i, loops[i].result, loops[i].always ? Py_True : Py_False);
        if (entry == NULL || PyDict_SetItemString(table, loops[i].name, entry) < 0) {
            Py_XDECREF(entry);
            Py_DECREF(table);
            return -1;
        }
        Py_DECREF(entry);
    }
    if (PyModule_AddObject(m, "LOOPS", table) < 0) {
        Py_DECREF(table);
        return -1;
    }
    return 0;
}

static PyMethodDef module_methods[] = {
    {"fma", (PyCFunction)(void (*)(void))module_fma, METH_FASTCALL, "fma(a, b, c): a * b + c rounded once."},
    {"rows", (PyCFunction)(void (*)(void))module_rows, METH_FASTCALL,
     "rows(index, a, out, *params): the loop kernel LOOPS names, in C; the rows it leaves, or None."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "orientation._single",
    "C twins of the single-item paths of orientation.functional (bit for bit the same results).", -1, module_methods,
};

PyMODINIT_FUNC PyInit__single(void) {
    import_array();
    if (PyType_Ready(&SingleType) < 0) return NULL;
    PyObject *m = PyModule_Create(&module);
    if (m == NULL) return NULL;
    Py_INCREF(&SingleType);
    if (PyModule_AddObject(m, "Single", (PyObject *)&SingleType) < 0) {
        Py_DECREF(&SingleType);
        Py_DECREF(m);
        return NULL;
    }
    PyObject *names = PyTuple_New(N_KINDS);
    if (names == NULL) {
        Py_DECREF(m);
        return NULL;
    }
    for (int i = 0; i < N_KINDS; i++) PyTuple_SET_ITEM(names, i, PyUnicode_FromString(kind_names[i]));
    if (PyModule_AddObject(m, "NAMES", names) < 0) {
        Py_DECREF(names);
        Py_DECREF(m);
        return NULL;
    }
    if (add_loops(m) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
