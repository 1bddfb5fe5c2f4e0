/* The tubular potential against a slow brute-force surface integration of Eq. 2.14 (two finite
 * cylindrical segments of atom density n_sigma, carbon LJ with the cubic cutoff): first the exact
 * column of the spec's table E2, then random segment pairs, with the intrinsic-error bound of the
 * method (spec 6 E2: segment-segment crossings within ~3 %, plus an absolute allowance for tails). */
#include "core/constants.h"
#include "core/error.h"
#include "core/rng.h"
#include "ff/tpm_segment.h"
#include "model/tube_type.h"
#include "tn_test.h"

static tn_tpm_table table;
static tn_tpm_constants consts;

static inline double lj_cut(double r2)
{
    const double sigma = 3.4, eps = 0.00284, rc0 = 2.16 * 3.4, rc = 3 * 3.4;
    if (r2 >= rc * rc) return 0.0;
    double s2 = sigma * sigma / r2, s6 = s2 * s2 * s2, v = 4 * eps * (s6 * s6 - s6);
    if (r2 > rc0 * rc0) {
        double t = (sqrt(r2) - rc0) / (rc - rc0);
        v *= 1 - t * t * (3 - 2 * t);
    }
    return v;
}

/* Gauss-Legendre nodes on [-1, 1], 16 points, used in panels along each axis. */
static const double gx[16] = {-0.9894009349916499, -0.9445750230732326, -0.8656312023878318, -0.7554044083550030,
                              -0.6178762444026438, -0.4580167776572274, -0.2816035507792589, -0.0950125098376374,
                              0.0950125098376374,  0.2816035507792589,  0.4580167776572274,  0.6178762444026438,
                              0.7554044083550030,  0.8656312023878318,  0.9445750230732326,  0.9894009349916499};
static const double gw[16] = {0.0271524594117541, 0.0622535239386479, 0.0951585116824928, 0.1246289712555339,
                              0.1495959888165767, 0.1691565193950025, 0.1826034150449236, 0.1894506104550685,
                              0.1894506104550685, 0.1826034150449236, 0.1691565193950025, 0.1495959888165767,
                              0.1246289712555339, 0.0951585116824928, 0.0622535239386479, 0.0271524594117541};

/* Brute-force U of segments (a1, a2) and (b1, b2), radius R: periodic rule with na points per circle,
 * 16-point Gauss-Legendre on `panels` panels along each axis. */
static double brute_force(const double a1[3], const double a2[3], const double b1[3], const double b2[3], int na, int panels)
{
    const double R = table.params.radius, ns = table.params.n_sigma;
    double ea[3], eb[3], ua[3], va[3], ub[3], vb[3], La = 0, Lb = 0;
    for (int k = 0; k < 3; k++) {
        ea[k] = a2[k] - a1[k];
        eb[k] = b2[k] - b1[k];
    }
    La = sqrt(ea[0] * ea[0] + ea[1] * ea[1] + ea[2] * ea[2]);
    Lb = sqrt(eb[0] * eb[0] + eb[1] * eb[1] + eb[2] * eb[2]);
    for (int k = 0; k < 3; k++) ea[k] /= La, eb[k] /= Lb;
    /* orthonormal frames around each axis */
    const double *es[2] = {ea, eb};
    double *us[2] = {ua, ub}, *vs[2] = {va, vb};
    for (int s = 0; s < 2; s++) {
        const double *e = es[s];
        double ref[3] = {fabs(e[0]) < 0.9 ? 1.0 : 0.0, fabs(e[0]) < 0.9 ? 0.0 : 1.0, 0.0};
        double *u = us[s], *v = vs[s];
        u[0] = e[1] * ref[2] - e[2] * ref[1], u[1] = e[2] * ref[0] - e[0] * ref[2], u[2] = e[0] * ref[1] - e[1] * ref[0];
        double n = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        for (int k = 0; k < 3; k++) u[k] /= n;
        v[0] = e[1] * u[2] - e[2] * u[1], v[1] = e[2] * u[0] - e[0] * u[2], v[2] = e[0] * u[1] - e[1] * u[0];
    }
    int nz = 16 * panels;
    double *zb = malloc(nz * sizeof *zb), *wb = malloc(nz * sizeof *wb), (*pb)[3] = malloc((size_t)nz * na * sizeof *pb);
    for (int p = 0; p < panels; p++)
        for (int q = 0; q < 16; q++) {
            zb[16 * p + q] = Lb * (p + 0.5 * (1 + gx[q])) / panels;
            wb[16 * p + q] = Lb * 0.5 * gw[q] / panels;
        }
    const double dphi = 2 * TN_PI / na;
    for (int iz = 0; iz < nz; iz++)
        for (int j = 0; j < na; j++)
            for (int k = 0; k < 3; k++)
                pb[iz * na + j][k] = b1[k] + zb[iz] * eb[k] + R * (cos(j * dphi) * ub[k] + sin(j * dphi) * vb[k]);
    double total = 0;
#pragma omp parallel for reduction(+ : total) schedule(dynamic)
    for (int iz = 0; iz < nz; iz++) {
        int p = iz / 16, q = iz % 16;
        double za = La * (p + 0.5 * (1 + gx[q])) / panels, wa = La * 0.5 * gw[q] / panels;
        for (int i = 0; i < na; i++) {
            double pa[3];
            for (int k = 0; k < 3; k++) pa[k] = a1[k] + za * ea[k] + R * (cos(i * dphi) * ua[k] + sin(i * dphi) * va[k]);
            double inner = 0;
            for (int m = 0; m < nz * na; m++) {
                double d0 = pa[0] - pb[m][0], d1 = pa[1] - pb[m][1], d2 = pa[2] - pb[m][2];
                inner += wb[m / na] * lj_cut(d0 * d0 + d1 * d1 + d2 * d2);
            }
            total += wa * inner;
        }
    }
    free(zb);
    free(wb);
    free(pb);
    return ns * ns * R * R * dphi * dphi * total;
}

static double tpm_pair(const double a1[3], const double a2[3], const double b1[3], const double b2[3])
{
    double f[4][3] = {{0}};
    /* both visits, halved (spec 3.8) */
    double u1 = tn_tpm_segment_segment(&table, &consts, a1, a2, b1, b2, 0, 1, f[0], f[1], f[2], f[3]);
    double u2 = tn_tpm_segment_segment(&table, &consts, b1, b2, a1, a2, 2, 3, f[0], f[1], f[2], f[3]);
    return 0.5 * (u1 + u2);
}

int main(void)
{
    tn_tube_type tt;
    REQUIRE_OK(tn_tube_type_init(&tt, 10, 10));
    tn_tpm_params p = tn_tpm_default_params(tt.radius);
    REQUIRE_OK(tn_tpm_table_build(&p, &table));
    consts = tn_tpm_constants_for(tt.radius);
    const double h = 2 * tt.radius + 3.1443;
    /* Spec E2 "exact" column: the brute force must reproduce it (validates the integrator). */
    const double angles[5] = {0, 90, 60, 30, 10}, exact[5] = {-1.769668, -1.236303, -1.375475, -1.711289, -1.781394};
    for (int k = 0; k < 5; k++) {
        double a = angles[k] * TN_PI / 180;
        double a1[3] = {h, -10 * sin(a), -10 * cos(a)}, a2[3] = {h, 10 * sin(a), 10 * cos(a)};
        double b1[3] = {0, 0, -10}, b2[3] = {0, 0, 10};
        double u = brute_force(a1, a2, b1, b2, 64, 6), tpm = tpm_pair(a1, a2, b1, b2);
        printf("  E2 %4.0f deg: brute force %.6f eV (spec exact %.6f), TPM %.6f eV (%+.2f %%)\n", angles[k], u, exact[k],
               tpm, 100 * (tpm - u) / fabs(u));
        CHECK_CLOSE(u, exact[k], 2e-4, 0);
        CHECK(fabs(tpm - u) <= 0.03 * fabs(u), "TPM error %.2f %% exceeds the 3 %% bound", 100 * (tpm - u) / fabs(u));
    }
    /* Random pairs of 20 A segments at gaps 3-6 A: |TPM - exact| <= 3 % |exact| + 0.01 eV. */
    double worst_rel = 0;
    for (int c = 0; c < 8; c++) {
        double u4[4], v4[4];
        tn_rng_uniform4(17, TN_RNG_BUILD, (uint64_t)c, 0, u4);
        tn_rng_uniform4(17, TN_RNG_BUILD, (uint64_t)c, 1, v4);
        double alpha = TN_PI / 2 * u4[0], gap = 3.0 + 3.0 * u4[1], off_a = -8 + 16 * u4[2], off_b = -8 + 16 * u4[3];
        double hh = 2 * tt.radius + gap;
        double a1[3] = {hh, (off_a - 10) * sin(alpha), (off_a - 10) * cos(alpha)};
        double a2[3] = {hh, (off_a + 10) * sin(alpha), (off_a + 10) * cos(alpha)};
        double b1[3] = {0.3 * (v4[0] - 0.5), 0, off_b - 10}, b2[3] = {0.3 * (v4[1] - 0.5), 0, off_b + 10};
        double u = brute_force(a1, a2, b1, b2, 64, 4), tpm = tpm_pair(a1, a2, b1, b2);
        double err = fabs(tpm - u), bound = 0.03 * fabs(u) + 0.01;
        worst_rel = fmax(worst_rel, err / bound);
        printf("  random pair %d: alpha %5.1f deg, gap %.2f A: exact %.5f eV, TPM %.5f eV (error %.1f %% of the bound)\n", c,
               alpha * 180 / TN_PI, gap, u, tpm, 100 * err / bound);
        CHECK(err <= bound, "pair %d: TPM %.5f vs exact %.5f exceeds the intrinsic-error bound", c, tpm, u);
    }
    tn_tpm_table_free(&table);
    return tn_test_report("test_tpm_exact");
}
