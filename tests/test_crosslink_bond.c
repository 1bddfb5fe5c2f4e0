/* The effective CL bond (Section 2.2.4): Morse with quintic cutoff (Eq. 2.34); C-C and S-S bond
 * lengths reduce to Eqs. 2.36 and 2.38 for parallel segments; gradients (Eqs. 2.51-2.64, errata
 * forms) against central differences; zero total force and torque (Eq. 2.65). */
#include "ff/crosslink_bond.h"
#include "core/rng.h"
#include "tn_test.h"
#include <string.h>

static void test_potential(void)
{
    /* PL_2 of Table 2.2 as read in the errata: r0 2.79 A, eps0 5.8 eV, a 5 1/A; cutoff 3.2 .. 4.4 A */
    tn_cl_params p = {.gbm = TN_GBM_SURFACE, .r0 = 2.79, .eps0 = 5.8, .a = 5.0, .gamma = 2.42, .r_star = 3.2, .r_cut = 4.4};
    double d;
    CHECK_CLOSE(tn_cl_potential(&p, p.r0, &d), -p.eps0, 1e-14, 0);
    CHECK(fabs(d) < 1e-12, "dphi/dr at r0 = %g", d);
    double e = 1e-4, k = (tn_cl_potential(&p, p.r0 + e, NULL) - 2 * tn_cl_potential(&p, p.r0, NULL) +
                          tn_cl_potential(&p, p.r0 - e, NULL)) / (e * e);
    CHECK_CLOSE(k, 2 * p.a * p.a * p.eps0, 1e-6, 0); /* bond stiffness 2 a^2 eps0 */
    CHECK(tn_cl_potential(&p, 4.4, &d) == 0.0 && d == 0.0, "phi and phi' vanish at r_c");
    CHECK(tn_cl_potential(&p, 5.0, &d) == 0.0 && d == 0.0, "phi vanishes beyond r_c");
    double below = tn_cl_potential(&p, 3.2 - 1e-9, NULL), above = tn_cl_potential(&p, 3.2 + 1e-9, NULL);
    CHECK(fabs(below - above) < 2e-9 * 10.0, "continuity at r_* (slope ~6.5 eV/A)");
    double worst = 0;
    for (double r = 1.5; r < 4.5; r += 0.0137) {
        double dd, fd = (tn_cl_potential(&p, r + 1e-6, NULL) - tn_cl_potential(&p, r - 1e-6, NULL)) / 2e-6;
        tn_cl_potential(&p, r, &dd);
        worst = fmax(worst, fabs(fd - dd) / (fabs(dd) + 1.0));
    }
    CHECK(worst < 1e-7, "dphi/dr vs differences: %g (relative)", worst);
    /* second derivative (bundle model): phi, phi' identical to tn_cl_potential, phi'' vs differences of phi' */
    double worst2 = 0;
    int same = 1;
    for (double r = 1.5; r < 4.5; r += 0.0137) {
        double d1, d2, dref, dp, dm;
        double phi = tn_cl_potential2(&p, r, &d1, &d2);
        same &= phi == tn_cl_potential(&p, r, &dref) && d1 == dref;
        tn_cl_potential(&p, r + 1e-6, &dp);
        tn_cl_potential(&p, r - 1e-6, &dm);
        worst2 = fmax(worst2, fabs((dp - dm) / 2e-6 - d2) / (fabs(d2) + 1.0));
    }
    CHECK(same, "tn_cl_potential2 agrees with tn_cl_potential");
    CHECK(worst2 < 1e-6, "d2phi/dr2 vs differences: %g (relative)", worst2);
}

static void test_parallel_reduction(void)
{
    const double R = 10.1847, gaps[3] = {2.8, 3.15, 3.6}, shifts[3] = {-1.3, 0.0, 2.2}, gammas[3] = {1.0, 2.42, 19.7};
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++)
            for (int c = 0; c < 3; c++) {
                /* segment 1 along z at the origin, segment 2 parallel at axis distance 2R + gap; CL points at
                 * z1 = 3 (t1 = 0.65 of [-10, 10]) and z2 = 3 + dz */
                double dz = shifts[b], g = gammas[c], h = 2 * R + gaps[a];
                double r11[3] = {0, 0, -10}, r12[3] = {0, 0, 10}, r21[3] = {h, 0, -10}, r22[3] = {h, 0, 10};
                double t1 = 0.65, t2 = (3 + dz + 10) / 20, grad[4][3];
                tn_cl_params p = {.gbm = TN_GBM_CENTER, .gamma = g};
                double r_cc = tn_cl_bond_length(&p, R, R, r11, r12, r21, r22, t1, t2, grad);
                CHECK_CLOSE(r_cc, sqrt(h * h + g * dz * dz) - 2 * R, 1e-12, 1e-12); /* Eq. 2.36 */
                p.gbm = TN_GBM_SURFACE;
                double r_ss = tn_cl_bond_length(&p, R, R, r11, r12, r21, r22, t1, t2, grad);
                CHECK_CLOSE(r_ss, sqrt(gaps[a] * gaps[a] + g * dz * dz), 1e-12, 1e-12); /* Eq. 2.38 */
            }
}

static void test_gradients(void)
{
    const double R1 = 10.1847, R2 = 6.78478; /* unequal radii: R_1 + R_2 in place of 2 R_T (errata) */
    double worst[2] = {0, 0}, balance = 0;
    for (int gbm = 0; gbm < 2; gbm++)
        for (int c = 0; c < 40; c++) {
            double u[4], x[12];
            for (int q = 0; q < 3; q++) {
                tn_rng_uniform4(5, TN_RNG_CROSSLINK, (uint64_t)(100 * gbm + c), (uint64_t)q, u);
                for (int k = 0; k < 4; k++) x[4 * q + k] = 8.0 * (u[k] - 0.5);
            }
            x[2] -= 10, x[5] += 10, x[6] += R1 + R2 + 3, x[8] -= 10, x[9] += R1 + R2 + 3, x[11] += 10;
            tn_rng_uniform4(5, TN_RNG_CROSSLINK, (uint64_t)(100 * gbm + c), 9, u);
            tn_cl_params p = {.gbm = (tn_gbm)gbm, .gamma = c % 4 == 0 ? 1.0 : 0.5 + 20 * u[2]};
            double t1 = u[0], t2 = u[1], grad[4][3], scratch[4][3];
            double r = tn_cl_bond_length(&p, R1, R2, x, x + 3, x + 6, x + 9, t1, t2, grad);
            CHECK(isfinite(r) && (gbm == 0 || r > 0), "bond length %g", r);
            double sum[3] = {0, 0, 0}, torque[3] = {0, 0, 0}, scale = 0;
            for (int n = 0; n < 4; n++) {
                for (int k = 0; k < 3; k++) {
                    double x0 = x[3 * n + k], e = 1e-6;
                    x[3 * n + k] = x0 + e;
                    double up = tn_cl_bond_length(&p, R1, R2, x, x + 3, x + 6, x + 9, t1, t2, scratch);
                    x[3 * n + k] = x0 - e;
                    double dn = tn_cl_bond_length(&p, R1, R2, x, x + 3, x + 6, x + 9, t1, t2, scratch);
                    x[3 * n + k] = x0;
                    worst[gbm] = fmax(worst[gbm], fabs((up - dn) / (2 * e) - grad[n][k]));
                    sum[k] += grad[n][k];
                    scale = fmax(scale, fabs(grad[n][k]));
                }
                const double *q = x + 3 * n;
                torque[0] += q[1] * grad[n][2] - q[2] * grad[n][1];
                torque[1] += q[2] * grad[n][0] - q[0] * grad[n][2];
                torque[2] += q[0] * grad[n][1] - q[1] * grad[n][0];
            }
            for (int k = 0; k < 3; k++) balance = fmax(balance, fmax(fabs(sum[k]), fabs(torque[k]) / 30.0) / scale);
        }
    printf("  dr/dr_ij vs central differences (80 random geometries, gamma 0.5..20.5): C-C %.1e, S-S %.1e; "
           "|sum|, |sum r x grad| / 30 A <= %.1e (Eq. 2.65)\n",
           worst[0], worst[1], balance);
    CHECK(worst[0] < 1e-7 && worst[1] < 1e-7, "gradients: C-C %.2e, S-S %.2e", worst[0], worst[1]);
    CHECK(balance < 1e-13, "zero total force and torque violated: %.2e", balance);
}

/* tn_cl_bond_lengths gives bitwise the lengths and gradients of tn_cl_bond_length one by one: batches of 1 to
 * TN_CL_LANES CLs of the same and of different models, unequal radii and gammas, and batches with a
 * degenerate S-S geometry (the partner's CL point on this segment's axis: -1) in any lane. */
static void test_batches(void)
{
    const double radii[2] = {10.1847, 6.78478};
    int same = 1, degenerate = 0, checked = 0;
    for (int c = 0; c < 400; c++) {
        enum { L = TN_CL_LANES };
        const int n = 1 + c % L;
        double x[L][12], t1[L], t2[L], R1[L], R2[L];
        tn_cl_params params[L];
        for (int l = 0; l < n; l++) {
            double u[4];
            const uint64_t id = (uint64_t)(L * c + l);
            for (int q = 0; q < 3; q++) {
                tn_rng_uniform4(7, TN_RNG_CROSSLINK, id, (uint64_t)q, u);
                for (int k = 0; k < 4; k++) x[l][4 * q + k] = 8.0 * (u[k] - 0.5);
            }
            R1[l] = radii[(c + l) & 1], R2[l] = radii[((c + l) >> 1) & 1];
            x[l][2] -= 10, x[l][5] += 10, x[l][8] -= 10, x[l][11] += 10;
            x[l][6] += R1[l] + R2[l] + 3, x[l][9] += R1[l] + R2[l] + 3;
            tn_rng_uniform4(7, TN_RNG_CROSSLINK, id, 9, u);
            /* the same model in a batch except in every fifth batch */
            params[l] = (tn_cl_params){.gbm = (tn_gbm)(((c >> 2) + (c % 5 == 0 ? l : 0)) & 1), .gamma = 0.5 + 20 * u[2]};
            t1[l] = u[0], t2[l] = u[1];
            if ((c + 3 * l) % 11 == 5) { /* segment 2 through the CL point of segment 1: degenerate for S-S */
                for (int k = 0; k < 3; k++) {
                    double at = x[l][k] + t1[l] * (x[l][3 + k] - x[l][k]);
                    x[l][6 + k] = at - t2[l] * 20.0 * (k == 2);
                    x[l][9 + k] = at + (1.0 - t2[l]) * 20.0 * (k == 2);
                }
            }
        }
        const tn_cl_params *p[L];
        const double *xs[L];
        for (int l = 0; l < n; l++) p[l] = &params[l], xs[l] = x[l];
        double grad_n[L][4][3], r_n[L], grad1[4][3];
        tn_cl_bond_lengths(n, p, R1, R2, xs, t1, t2, grad_n, r_n);
        for (int l = 0; l < n; l++) {
            double r1 = tn_cl_bond_length(p[l], R1[l], R2[l], x[l], x[l] + 3, x[l] + 6, x[l] + 9, t1[l], t2[l], grad1);
            degenerate += r1 == -1.0;
            same &= memcmp(&r1, &r_n[l], sizeof r1) == 0 && (r1 == -1.0 || memcmp(grad1, grad_n[l], sizeof grad1) == 0);
            checked++;
        }
    }
    printf("  batches of 1 to %d CLs: %d lengths and gradients (%d degenerate) bitwise those of one by one: %s\n",
           TN_CL_LANES, checked, degenerate, same ? "yes" : "NO");
    CHECK(same, "tn_cl_bond_lengths differs from tn_cl_bond_length");
    CHECK(degenerate >= 20, "only %d degenerate geometries: the test does not reach the one-by-one path", degenerate);
}

int main(void)
{
    test_potential();
    test_parallel_reduction();
    test_gradients();
    test_batches();
    return tn_test_report("test_crosslink_bond");
}
