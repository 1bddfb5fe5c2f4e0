/* The CL bond length of crosslink_bond.c (Eqs. 2.45-2.64), written once for two number types: included
 * with REAL = double (one CL) and REAL = two-lane vectors (two CLs side by side, lane by lane the same
 * operations in the same order, so bitwise the same results). Before including, define
 *   REAL, SEG_FRAME, FRAME, NORMAL, FN    the type and the names to give,
 *   SQRT(x), DOT3(a, b)                   root and dot product of REALs,
 *   INV_NONZERO(B)                        1 / B, and 1 where B = 0,
 *   DEGENERATE(B1, B2)                    whether any B_i < 1e-9.
 * FN(gbm, g, R1, R2, r11, r12, r21, r22, t1, t2, grad, r): *r the length, grad[k] = dr/d(node k);
 * returns nonzero (and leaves *r) where the S-S geometry is degenerate. The macros are undefined at the end. */
/* Per segment: axis point r_i (Eq. 2.45), unit axis l_i, length L_i. */
typedef struct {
    REAL r[3], l[3], L;
} SEG_FRAME;

static inline void FRAME(const REAL a[3], const REAL b[3], REAL t, SEG_FRAME *f)
{
    REAL d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    f->L = SQRT(DOT3(d, d));
    const REAL inv_L = 1.0 / f->L;
    for (int k = 0; k < 3; k++) {
        f->l[k] = d[k] * inv_L;
        f->r[k] = a[k] + t * d[k];
    }
}

/* n_i = (p_i - (p_i.l_i) l_i) / B_i; returns B_i. */
static inline REAL NORMAL(const REAL p[3], const REAL l[3], REAL n[3])
{
    REAL pl = DOT3(p, l);
    for (int k = 0; k < 3; k++) n[k] = p[k] - pl * l[k];
    REAL B = SQRT(DOT3(n, n));
    const REAL inv_B = INV_NONZERO(B); /* 1 / B; n stays 0 where B = 0 */
    for (int k = 0; k < 3; k++) n[k] *= inv_B;
    return B;
}

static inline int FN(int gbm, REAL g, REAL R1, REAL R2, const REAL r11[3], const REAL r12[3], const REAL r21[3],
                     const REAL r22[3], REAL t1, REAL t2, REAL grad[4][3], REAL *r)
{
    SEG_FRAME s1, s2;
    FRAME(r11, r12, t1, &s1);
    FRAME(r21, r22, t2, &s2);
    const REAL half_gm1 = 0.5 * (g - 1.0);
    REAL p1[3], p2[3], n1[3], n2[3];
    for (int k = 0; k < 3; k++) {
        p1[k] = s2.r[k] - s1.r[k];  /* Eq. 2.45: p_1 = -p_2 = r_2 - r_1 (errata) */
        p2[k] = -p1[k];
    }
    REAL B1 = NORMAL(p1, s1.l, n1), B2 = NORMAL(p2, s2.l, n2);
    if (gbm == TN_GBM_CENTER) {
        /* Eq. 2.48: (r + R1 + R2)^2 = 1/2 sum_i [d_i^2 + gamma (p_i - d_i)^2], d_i = (p_i.n_i) n_i */
        REAL d1[3], d2[3], pl1 = DOT3(p1, s1.l), pl2 = DOT3(p2, s2.l);
        for (int k = 0; k < 3; k++) {
            d1[k] = p1[k] - pl1 * s1.l[k];
            d2[k] = p2[k] - pl2 * s2.l[k];
        }
        REAL rho2 = 0.5 * (DOT3(d1, d1) + g * pl1 * pl1 + DOT3(d2, d2) + g * pl2 * pl2);
        REAL rho = SQRT(rho2), inv_rho = 1.0 / rho;
        const REAL e1 = half_gm1 * pl1 * inv_rho / s1.L, e2 = half_gm1 * pl2 * inv_rho / s2.L;
        /* Eqs. 2.51-2.54 with every 1/r read as 1/(r + R1 + R2) (errata) */
        for (int k = 0; k < 3; k++) {
            REAL common1 = (-g * p1[k] + half_gm1 * (d1[k] - d2[k])) * inv_rho;
            REAL common2 = (-g * p2[k] + half_gm1 * (d2[k] - d1[k])) * inv_rho;
            REAL end1 = e1 * d1[k], end2 = e2 * d2[k];
            grad[0][k] = (1.0 - t1) * common1 - end1;
            grad[1][k] = t1 * common1 + end1;
            grad[2][k] = (1.0 - t2) * common2 - end2;
            grad[3][k] = t2 * common2 + end2;
        }
        *r = rho - R1 - R2;
        return 0;
    }
    if (DEGENERATE(B1, B2)) return 1; /* n_i undefined: the partner's CL point lies on this axis */
    /* S-S: CL ends on the facing surfaces, Eq. 2.47 */
    REAL s1v[3], s2v[3], ph1[3], ph2[3];
    for (int k = 0; k < 3; k++) {
        s1v[k] = R1 * n1[k];
        s2v[k] = R2 * n2[k];
        ph1[k] = (s2.r[k] + s2v[k]) - (s1.r[k] + s1v[k]);
        ph2[k] = -ph1[k];
    }
    REAL pn1 = DOT3(ph1, n1), pn2 = DOT3(ph2, n2);
    /* Eq. 2.49 (errata form): r^2 = gamma p^2 + ((1 - gamma)/2)(d1^2 + d2^2) */
    REAL rh2 = g * DOT3(ph1, ph1) - half_gm1 * (pn1 * pn1 + pn2 * pn2), rh = SQRT(rh2), inv_rh = 1.0 / rh;
    REAL dh1[3], dh2[3];
    for (int k = 0; k < 3; k++) {
        dh1[k] = pn1 * n1[k];
        dh2[k] = pn2 * n2[k];
    }
    const REAL inv_R1 = 1.0 / R1, inv_R2 = 1.0 / R2, inv_L1 = 1.0 / s1.L, inv_L2 = 1.0 / s2.L;
    const REAL h = g + half_gm1 * (pn1 * inv_R1 + pn2 * inv_R2); /* Eq. 2.64 */
    REAL G1[3], G2[3], A1[3], Bv1[3], Bv2[3];
    REAL phl1 = DOT3(ph1, s1.l), phl2 = DOT3(ph2, s2.l);
    REAL pl1 = DOT3(p1, s1.l), pl2 = DOT3(p2, s2.l);
    const REAL c1 = h * R1 / (B1 * rh), c2 = h * R2 / (B2 * rh);
    for (int k = 0; k < 3; k++) { /* Eq. 2.63 with R_i multiplying the whole bracket (errata) */
        G1[k] = c1 * (ph1[k] - phl1 * s1.l[k] - pn1 * n1[k]);
        G2[k] = c2 * (ph2[k] - phl2 * s2.l[k] - pn2 * n2[k]);
    }
    REAL pn21 = DOT3(ph1, n2), pn12 = DOT3(ph2, n1);
    /* the coefficients of s_i in Eqs. 2.60 and 2.62 */
    const REAL b1 = (phl1 * h + half_gm1 * pn21 * inv_R2 * pl1) * inv_rh * inv_L1;
    const REAL b2 = (phl2 * h + half_gm1 * pn12 * inv_R1 * pl2) * inv_rh * inv_L2;
    for (int k = 0; k < 3; k++) {
        A1[k] = (-g * ph1[k] + half_gm1 * (dh1[k] - dh2[k])) * inv_rh + G1[k] - G2[k];  /* Eq. 2.59 */
        Bv1[k] = pl1 * inv_L1 * G1[k] + b1 * s1v[k];                                   /* Eq. 2.60 */
        Bv2[k] = pl2 * inv_L2 * G2[k] + b2 * s2v[k];                                   /* Eq. 2.62 */
        grad[0][k] = (1.0 - t1) * A1[k] - Bv1[k];  /* Eqs. 2.55-2.58, A2 = -A1 (Eq. 2.61) */
        grad[1][k] = t1 * A1[k] + Bv1[k];
        grad[2][k] = -(1.0 - t2) * A1[k] - Bv2[k];
        grad[3][k] = -t2 * A1[k] + Bv2[k];
    }
    *r = rh;
    return 0;
}
#undef REAL
#undef SEG_FRAME
#undef FRAME
#undef NORMAL
#undef FN
#undef SQRT
#undef DOT3
#undef INV_NONZERO
#undef DEGENERATE
