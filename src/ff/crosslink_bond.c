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

/* Per segment: axis point r_i (Eq. 2.45), unit axis l_i, length L_i. */
typedef struct {
    double r[3], l[3], L;
} seg_frame;

static void frame(const double a[3], const double b[3], double t, seg_frame *f)
{
    double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    f->L = sqrt(dot3(d, d));
    const double inv_L = 1.0 / f->L;
    for (int k = 0; k < 3; k++) {
        f->l[k] = d[k] * inv_L;
        f->r[k] = a[k] + t * d[k];
    }
}

/* n_i = (p_i - (p_i.l_i) l_i) / B_i; returns B_i. */
static double normal(const double p[3], const double l[3], double n[3])
{
    double pl = dot3(p, l);
    for (int k = 0; k < 3; k++) n[k] = p[k] - pl * l[k];
    double B = sqrt(dot3(n, n));
    if (B > 0.0) {
        const double inv_B = 1.0 / B;
        for (int k = 0; k < 3; k++) n[k] *= inv_B;
    }
    return B;
}

double tn_cl_bond_length(const tn_cl_params *p, double R1, double R2, const double r11[3], const double r12[3],
                         const double r21[3], const double r22[3], double t1, double t2, double grad[4][3])
{
    seg_frame s1, s2;
    frame(r11, r12, t1, &s1);
    frame(r21, r22, t2, &s2);
    const double g = p->gamma, half_gm1 = 0.5 * (g - 1.0);
    double p1[3], p2[3], n1[3], n2[3];
    for (int k = 0; k < 3; k++) {
        p1[k] = s2.r[k] - s1.r[k];  /* Eq. 2.45: p_1 = -p_2 = r_2 - r_1 (errata) */
        p2[k] = -p1[k];
    }
    double B1 = normal(p1, s1.l, n1), B2 = normal(p2, s2.l, n2);
    if (p->gbm == TN_GBM_CENTER) {
        /* Eq. 2.48: (r + R1 + R2)^2 = 1/2 sum_i [d_i^2 + gamma (p_i - d_i)^2], d_i = (p_i.n_i) n_i */
        double d1[3], d2[3], pl1 = dot3(p1, s1.l), pl2 = dot3(p2, s2.l);
        for (int k = 0; k < 3; k++) {
            d1[k] = p1[k] - pl1 * s1.l[k];
            d2[k] = p2[k] - pl2 * s2.l[k];
        }
        double rho2 = 0.5 * (dot3(d1, d1) + g * pl1 * pl1 + dot3(d2, d2) + g * pl2 * pl2);
        double rho = sqrt(rho2), inv_rho = 1.0 / rho;
        const double e1 = half_gm1 * pl1 * inv_rho / s1.L, e2 = half_gm1 * pl2 * inv_rho / s2.L;
        /* Eqs. 2.51-2.54 with every 1/r read as 1/(r + R1 + R2) (errata) */
        for (int k = 0; k < 3; k++) {
            double common1 = (-g * p1[k] + half_gm1 * (d1[k] - d2[k])) * inv_rho;
            double common2 = (-g * p2[k] + half_gm1 * (d2[k] - d1[k])) * inv_rho;
            double end1 = e1 * d1[k], end2 = e2 * d2[k];
            grad[0][k] = (1.0 - t1) * common1 - end1;
            grad[1][k] = t1 * common1 + end1;
            grad[2][k] = (1.0 - t2) * common2 - end2;
            grad[3][k] = t2 * common2 + end2;
        }
        return rho - R1 - R2;
    }
    if (B1 < 1e-9 || B2 < 1e-9) return -1.0; /* n_i undefined: the partner's CL point lies on this axis */
    /* S-S: CL ends on the facing surfaces, Eq. 2.47 */
    double s1v[3], s2v[3], ph1[3], ph2[3];
    for (int k = 0; k < 3; k++) {
        s1v[k] = R1 * n1[k];
        s2v[k] = R2 * n2[k];
        ph1[k] = (s2.r[k] + s2v[k]) - (s1.r[k] + s1v[k]);
        ph2[k] = -ph1[k];
    }
    double pn1 = dot3(ph1, n1), pn2 = dot3(ph2, n2);
    /* Eq. 2.49 (errata form): r^2 = gamma p^2 + ((1 - gamma)/2)(d1^2 + d2^2) */
    double rh2 = g * dot3(ph1, ph1) - half_gm1 * (pn1 * pn1 + pn2 * pn2), rh = sqrt(rh2), inv_rh = 1.0 / rh;
    double dh1[3], dh2[3];
    for (int k = 0; k < 3; k++) {
        dh1[k] = pn1 * n1[k];
        dh2[k] = pn2 * n2[k];
    }
    const double inv_R1 = 1.0 / R1, inv_R2 = 1.0 / R2, inv_L1 = 1.0 / s1.L, inv_L2 = 1.0 / s2.L;
    const double h = g + half_gm1 * (pn1 * inv_R1 + pn2 * inv_R2); /* Eq. 2.64 */
    double G1[3], G2[3], A1[3], Bv1[3], Bv2[3];
    double phl1 = dot3(ph1, s1.l), phl2 = dot3(ph2, s2.l);
    double pl1 = dot3(p1, s1.l), pl2 = dot3(p2, s2.l);
    const double c1 = h * R1 / (B1 * rh), c2 = h * R2 / (B2 * rh);
    for (int k = 0; k < 3; k++) { /* Eq. 2.63 with R_i multiplying the whole bracket (errata) */
        G1[k] = c1 * (ph1[k] - phl1 * s1.l[k] - pn1 * n1[k]);
        G2[k] = c2 * (ph2[k] - phl2 * s2.l[k] - pn2 * n2[k]);
    }
    double pn21 = dot3(ph1, n2), pn12 = dot3(ph2, n1);
    /* the coefficients of s_i in Eqs. 2.60 and 2.62 */
    const double b1 = (phl1 * h + half_gm1 * pn21 * inv_R2 * pl1) * inv_rh * inv_L1;
    const double b2 = (phl2 * h + half_gm1 * pn12 * inv_R1 * pl2) * inv_rh * inv_L2;
    for (int k = 0; k < 3; k++) {
        A1[k] = (-g * ph1[k] + half_gm1 * (dh1[k] - dh2[k])) * inv_rh + G1[k] - G2[k];  /* Eq. 2.59 */
        Bv1[k] = pl1 * inv_L1 * G1[k] + b1 * s1v[k];                                   /* Eq. 2.60 */
        Bv2[k] = pl2 * inv_L2 * G2[k] + b2 * s2v[k];                                   /* Eq. 2.62 */
        grad[0][k] = (1.0 - t1) * A1[k] - Bv1[k];  /* Eqs. 2.55-2.58, A2 = -A1 (Eq. 2.61) */
        grad[1][k] = t1 * A1[k] + Bv1[k];
        grad[2][k] = -(1.0 - t2) * A1[k] - Bv2[k];
        grad[3][k] = -t2 * A1[k] + Bv2[k];
    }
    return rh;
}
