#include "ff/crosslink_bond.h"
#include "core/vec3.h"
#include <math.h>


double tn_cl_potential2(const tn_cl_params *p, double r, double *dphi_dr, double *d2phi_dr2)
{
    const double a = p->a, w = p->r_cut - p->r_star;
    double e = exp(-a * (r - p->r0));
    double m = p->eps0 * e * (e - 2.0), m1 = 2.0 * a * p->eps0 * e * (1.0 - e), m2 = 2.0 * a * a * p->eps0 * e * (2.0 * e - 1.0);
    double tau = (r - p->r_star) / w, s = 1.0, s1 = 0.0, s2 = 0.0;
    if (tau >= 1.0) {
        s = 0.0;
    } else if (tau > 0.0) {
        s = 1.0 - tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
        s1 = -30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / w;
        s2 = -60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (w * w);
    }
    *dphi_dr = m1 * s + m * s1;
    *d2phi_dr2 = m2 * s + 2.0 * m1 * s1 + m * s2;
    return m * s;
}

double tn_cl_potential(const tn_cl_params *p, double r, double *dphi_dr)
{
    double d1, d2;
    double phi = tn_cl_potential2(p, r, &d1, &d2);
    if (dphi_dr) *dphi_dr = d1;
    return phi;
}

/* One CL (REAL = double). */
#define REAL double
#define SEG_FRAME seg_frame
#define FRAME frame
#define NORMAL normal
#define FN bond_length
#define SQRT(x) sqrt(x)
#define DOT3(a, b) dot3(a, b)
#define INV_NONZERO(B) ((B) > 0.0 ? 1.0 / (B) : 1.0)
#define DEGENERATE(B1, B2) ((B1) < 1e-9 || (B2) < 1e-9)
#include "ff/crosslink_bond_body.h" /* undefines them */

double tn_cl_bond_length(const tn_cl_params *p, double R1, double R2, const double r11[3], const double r12[3],
                         const double r21[3], const double r22[3], double t1, double t2, double grad[4][3])
{
    double r;
    return bond_length(p->gbm, p->gamma, R1, R2, r11, r12, r21, r22, t1, t2, grad, &r) ? -1.0 : r;
}

#if defined(__GNUC__)
#pragma GCC diagnostic ignored "-Wpsabi" /* vectors wider than SSE by value: static inline functions only */
/* TN_CL_LANES CLs side by side (REAL = a vector of lanes). */
typedef double lanes __attribute__((vector_size(8 * TN_CL_LANES)));
static inline lanes lanes_sqrt(lanes x)
{
    for (int c = 0; c < TN_CL_LANES; c++) x[c] = sqrt(x[c]);
    return x;
}
static inline lanes lanes_dot3(const lanes a[3], const lanes b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static inline int lanes_below(lanes x, double limit)
{
    int any = 0;
    for (int c = 0; c < TN_CL_LANES; c++) any |= x[c] < limit;
    return any;
}
#define REAL lanes
#define SEG_FRAME seg_frame_lanes
#define FRAME frame_lanes
#define NORMAL normal_lanes
#define FN bond_length_lanes
#define SQRT(x) lanes_sqrt(x)
#define DOT3(a, b) lanes_dot3(a, b)
/* 1 / B; B = 0 (a lane the degenerate test sends to the one-CL path, or the C-C branch, which does not read
 * n_i) gives inf there */
#define INV_NONZERO(B) (1.0 / (B))
#define DEGENERATE(B1, B2) (lanes_below(B1, 1e-9) || lanes_below(B2, 1e-9))
#include "ff/crosslink_bond_body.h" /* undefines them */
#endif

void tn_cl_bond_lengths(int n, const tn_cl_params *const p[], const double R1[], const double R2[],
                        const double *const x[], const double t1[], const double t2[], double grad[][4][3], double r[])
{
#if defined(__GNUC__)
    int same = n > 1;
    for (int c = 1; c < n; c++) same &= p[c]->gbm == p[0]->gbm;
    if (same) { /* the unused lanes repeat the first CL */
        lanes nodes[4][3], gl[4][3], rl, g, Ra, Rb, ta, tb;
        for (int c = 0; c < TN_CL_LANES; c++) {
            const int from = c < n ? c : 0;
            for (int m = 0; m < 4; m++)
                for (int k = 0; k < 3; k++) nodes[m][k][c] = x[from][3 * m + k];
            g[c] = p[from]->gamma, Ra[c] = R1[from], Rb[c] = R2[from], ta[c] = t1[from], tb[c] = t2[from];
        }
        if (!bond_length_lanes(p[0]->gbm, g, Ra, Rb, nodes[0], nodes[1], nodes[2], nodes[3], ta, tb, gl, &rl)) {
            for (int c = 0; c < n; c++) {
                r[c] = rl[c];
                for (int m = 0; m < 4; m++)
                    for (int k = 0; k < 3; k++) grad[c][m][k] = gl[m][k][c];
            }
            return;
        }
    }
#endif
    for (int c = 0; c < n; c++) /* different models, a degenerate lane, or no vector extension: one by one */
        r[c] = tn_cl_bond_length(p[c], R1[c], R2[c], x[c], x[c] + 3, x[c] + 6, x[c] + 9, t1[c], t2[c], grad[c]);
}
