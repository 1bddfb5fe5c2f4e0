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
#include "ff/crosslink_bond_body.h"
#undef REAL
#undef SEG_FRAME
#undef FRAME
#undef NORMAL
#undef FN
#undef SQRT
#undef DOT3
#undef INV_NONZERO
#undef DEGENERATE

double tn_cl_bond_length(const tn_cl_params *p, double R1, double R2, const double r11[3], const double r12[3],
                         const double r21[3], const double r22[3], double t1, double t2, double grad[4][3])
{
    double r;
    return bond_length(p->gbm, p->gamma, R1, R2, r11, r12, r21, r22, t1, t2, grad, &r) ? -1.0 : r;
}

#if defined(__GNUC__)
/* Two CLs side by side (REAL = two lanes). */
typedef double lanes __attribute__((vector_size(16)));
static inline lanes lanes_sqrt(lanes x) { return (lanes){sqrt(x[0]), sqrt(x[1])}; }
static inline lanes lanes_dot3(const lanes a[3], const lanes b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
/* 1 / B; B = 0 (a lane the degenerate test sends to the one-CL path, or the C-C branch, which does not read
 * n_i) gives inf there */
#define REAL lanes
#define SEG_FRAME seg_frame2
#define FRAME frame2
#define NORMAL normal2
#define FN bond_length2
#define SQRT(x) lanes_sqrt(x)
#define DOT3(a, b) lanes_dot3(a, b)
#define INV_NONZERO(B) (1.0 / (B))
#define DEGENERATE(B1, B2) ((B1)[0] < 1e-9 || (B1)[1] < 1e-9 || (B2)[0] < 1e-9 || (B2)[1] < 1e-9)
#include "ff/crosslink_bond_body.h"
#undef REAL
#undef SEG_FRAME
#undef FRAME
#undef NORMAL
#undef FN
#undef SQRT
#undef DOT3
#undef INV_NONZERO
#undef DEGENERATE
#endif

void tn_cl_bond_length_pair(const tn_cl_params *const p[2], const double R1[2], const double R2[2],
                            const double *const x[2], const double t1[2], const double t2[2], double grad[2][4][3],
                            double r[2])
{
#if defined(__GNUC__)
    if (p[0]->gbm == p[1]->gbm) {
        lanes nodes[4][3], g2[4][3], r2;
        for (int n = 0; n < 4; n++)
            for (int k = 0; k < 3; k++) nodes[n][k] = (lanes){x[0][3 * n + k], x[1][3 * n + k]};
        const lanes g = {p[0]->gamma, p[1]->gamma}, Ra = {R1[0], R1[1]}, Rb = {R2[0], R2[1]};
        const lanes ta = {t1[0], t1[1]}, tb = {t2[0], t2[1]};
        if (!bond_length2(p[0]->gbm, g, Ra, Rb, nodes[0], nodes[1], nodes[2], nodes[3], ta, tb, g2, &r2)) {
            for (int c = 0; c < 2; c++) {
                r[c] = r2[c];
                for (int n = 0; n < 4; n++)
                    for (int k = 0; k < 3; k++) grad[c][n][k] = g2[n][k][c];
            }
            return;
        }
    }
#endif
    for (int c = 0; c < 2; c++) /* different models, a degenerate lane, or no vector extension: one by one */
        r[c] = tn_cl_bond_length(p[c], R1[c], R2[c], x[c], x[c] + 3, x[c] + 6, x[c] + 9, t1[c], t2[c], grad[c]);
}
