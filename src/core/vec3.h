/* Small 3-vector helpers shared by the kernels (positions and forces are double[3]). */
#ifndef TN_CORE_VEC3_H
#define TN_CORE_VEC3_H

static inline double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* c = a x b (c must not alias a or b) */
static inline void cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}
#endif
