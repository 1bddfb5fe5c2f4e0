/* Scaling laws of Section 4.3 (Eqs. 4.1-4.4): the fits recover the dissertation's parameters from data
 * generated with them on the CN200-CN1000 grid (L_T 200, 400, 1000 nm x n_CL 0.05, 0.2, 0.5, 2.5 /nm),
 * the n_CL-resolved laws fit better than Eq. 4.1 when the data depend on n_CL (Table 4.1), and the CSV
 * reader takes named columns, skips pristine rows and names the file, line and value of bad input. */
#include "analysis/scaling.h"
#include "core/error.h"
#include "tn_test.h"
#include <string.h>
#include <unistd.h>

static const double lengths[3] = {200, 400, 1000}, densities[4] = {0.05, 0.2, 0.5, 2.5};

/* 12 points: E from law_e with pe, S from law_s with ps, times (1 + noise * (+-1 alternating)) */
static void grid(tn_scaling_point *p, tn_scaling_law law_e, const double *pe, tn_scaling_law law_s, const double *ps, double noise)
{
    int k = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 4; j++, k++) {
            double f = 1 + noise * ((k * 7 % 3) - 1.0);
            p[k] = (tn_scaling_point){lengths[i], densities[j], tn_scaling_eval(law_e, pe, lengths[i], densities[j]) * f,
                                      tn_scaling_eval(law_s, ps, lengths[i], densities[j]) * f};
        }
}

static void test_recovery(void)
{
    tn_scaling_point p[12];
    tn_scaling_result r[TN_LAW_COUNT];
    /* Eqs. 4.3 / 4.4 with C = -2.26 GPa, A = 0.6, gamma = 0.25, alpha = 0.4; D = 3.17 MPa, B = 0.2, delta = 0.07, beta = 0.94 */
    const double e43[4] = {-2.26, 0.6, 0.25, 0.4}, s44[4] = {3.17, 0.2, 0.07, 0.94};
    grid(p, TN_LAW_43, e43, TN_LAW_44, s44, 0.0);
    REQUIRE_OK(tn_scaling_fit(p, 12, r));
    CHECK(r[TN_LAW_43].fitted && r[TN_LAW_44].fitted, "Eqs. 4.3/4.4 fitted");
    for (int k = 0; k < 4; k++) {
        CHECK_CLOSE(r[TN_LAW_43].p[k], e43[k], 1e-3, 1e-4);
        CHECK_CLOSE(r[TN_LAW_44].p[k], s44[k], 1e-3, 1e-4);
    }
    CHECK(r[TN_LAW_43].rms < 1e-6 && r[TN_LAW_44].rms < 1e-5, "exact data: RMS %g GPa, %g MPa", r[TN_LAW_43].rms,
          r[TN_LAW_44].rms);
    CHECK(r[TN_LAW_43].determined && r[TN_LAW_44].determined, "the dissertation's laws are determined ('%s', '%s')",
          r[TN_LAW_43].why, r[TN_LAW_44].why);
    /* the n_CL-resolved laws fit such data better than the N-only ones (Table 4.1: 0.2 vs 0.46, 3.2 vs 5.2) */
    CHECK(r[TN_LAW_43].rms < r[TN_LAW_41].rms && r[TN_LAW_44].rms < r[TN_LAW_42].rms, "4.3 %g < 4.1 %g, 4.4 %g < 4.2 %g",
          r[TN_LAW_43].rms, r[TN_LAW_41].rms, r[TN_LAW_44].rms, r[TN_LAW_42].rms);
    /* Eqs. 4.1 / 4.2 with A = 0.23 GPa, N* = 8, alpha = 0.49; B = 0.34 MPa, beta = 0.86 */
    const double e41[3] = {0.23, 8.0, 0.49}, s42[2] = {0.34, 0.86};
    grid(p, TN_LAW_41, e41, TN_LAW_42, s42, 0.0);
    REQUIRE_OK(tn_scaling_fit(p, 12, r));
    for (int k = 0; k < 3; k++) CHECK_CLOSE(r[TN_LAW_41].p[k], e41[k], 1e-3, 1e-4);
    for (int k = 0; k < 2; k++) CHECK_CLOSE(r[TN_LAW_42].p[k], s42[k], 1e-4, 1e-6);
    CHECK(r[TN_LAW_41].rms < 1e-6 && r[TN_LAW_42].rms < 1e-6, "exact: RMS %g, %g", r[TN_LAW_41].rms, r[TN_LAW_42].rms);
    CHECK(r[TN_LAW_41].determined && r[TN_LAW_42].determined, "Eqs. 4.1/4.2 determined ('%s', '%s')", r[TN_LAW_41].why,
          r[TN_LAW_42].why);
    /* 4.3 contains 4.1-like data poorly but never worse than a constant: with 3 % noise the RMS is
     * at the noise level for the true law */
    grid(p, TN_LAW_41, e41, TN_LAW_42, s42, 0.03);
    REQUIRE_OK(tn_scaling_fit(p, 12, r));
    double e_rms = 0, s_rms = 0;
    for (int k = 0; k < 12; k++) {
        double de = p[k].modulus - tn_scaling_eval(TN_LAW_41, e41, p[k].length, p[k].density);
        double ds = p[k].strength - tn_scaling_eval(TN_LAW_42, s42, p[k].length, p[k].density);
        e_rms += de * de / 12, s_rms += ds * ds / 12;
    }
    CHECK(r[TN_LAW_41].rms <= sqrt(e_rms) * 1.0001 && r[TN_LAW_42].rms <= sqrt(s_rms) * 1.0001,
          "noisy: fitted RMS %g / %g no worse than the true law's %g / %g", r[TN_LAW_41].rms, r[TN_LAW_42].rms, sqrt(e_rms),
          sqrt(s_rms));
    CHECK_CLOSE(r[TN_LAW_42].p[1], 0.86, 0.03, 0);
    /* one n_CL only: gamma is not identifiable, Eqs. 4.3/4.4 are left out */
    for (int k = 0; k < 12; k++) p[k].density = 0.5;
    REQUIRE_OK(tn_scaling_fit(p, 12, r));
    CHECK(!r[TN_LAW_43].fitted && !r[TN_LAW_44].fitted && r[TN_LAW_41].fitted, "one n_CL: only Eqs. 4.1/4.2");
}

/* Four rate-dominated results (this project's 200 nm films at 1 /ns: E barely grows with N) drive Eq.
 * 4.1 out of its domain (alpha ~ 73, N* ~ -9000, A ~ 1e-287): flagged as not determined, with the
 * reasons; Eq. 4.2 on the same rows is an ordinary fit. */
static void test_degenerate(void)
{
    tn_scaling_point p[4] = {{60, 0.5, 3.29, 38.0}, {100, 0.5, 5.28, 73.3}, {150, 0.5, 6.48, 119}, {100, 0.2, 5.06, 44.6}};
    tn_scaling_result r[TN_LAW_COUNT];
    REQUIRE_OK(tn_scaling_fit(p, 4, r));
    printf("  degenerate: Eq. 4.1 A %g, N* %g, alpha %g: %s\n", r[TN_LAW_41].p[0], r[TN_LAW_41].p[1], r[TN_LAW_41].p[2],
           r[TN_LAW_41].why);
    CHECK(r[TN_LAW_41].fitted && !r[TN_LAW_41].determined, "Eq. 4.1 on these rows is not determined");
    CHECK(strstr(r[TN_LAW_41].why, "alpha") && strstr(r[TN_LAW_41].why, "N*"), "the reasons name alpha and N* ('%s')",
          r[TN_LAW_41].why);
    CHECK(r[TN_LAW_42].fitted && r[TN_LAW_42].determined, "Eq. 4.2 determined ('%s')", r[TN_LAW_42].why);
    CHECK_CLOSE(r[TN_LAW_42].p[1], 0.979, 0.01, 0);
}

static void test_csv(void)
{
    char path[] = "/tmp/tn_scaling_XXXXXX";
    int fd = mkstemp(path);
    FILE *f = fdopen(fd, "w");
    fprintf(f, "label,E_GPa,S_max_MPa,n_CL_per_nm,L_T_nm,extra\ncn200,1.5,20,0.5,200,x\npristine,0.01,0.5,0,200,y\n"
               "cn400, 2.5 , 30 , 0.2 , 400 ,z\n");
    fclose(f);
    tn_scaling_point *p;
    int n, skipped;
    REQUIRE_OK(tn_scaling_read_csv(path, &p, &n, &skipped));
    CHECK(n == 2 && skipped == 1, "%d points, %d skipped", n, skipped);
    if (n == 2) {
        CHECK(p[0].length == 200 && p[0].density == 0.5 && p[0].modulus == 1.5 && p[0].strength == 20, "row 1");
        CHECK(p[1].length == 400 && p[1].density == 0.2 && p[1].modulus == 2.5 && p[1].strength == 30, "row 3 (spaces)");
    }
    free(p);
    f = fopen(path, "w");
    fprintf(f, "L_T_nm,n_CL_per_nm,E_GPa,S_max_MPa\n200,0.5,1.5,20\n400,0.5,abc,30\n");
    fclose(f);
    CHECK(tn_scaling_read_csv(path, &p, &n, &skipped) == TN_ERR_INPUT, "bad value refused");
    CHECK(strstr(tn_last_error(), ":3:") && strstr(tn_last_error(), "'abc'"), "message names line and value: %s",
          tn_last_error());
    f = fopen(path, "w");
    fprintf(f, "L_T_nm,E_GPa,S_max_MPa\n200,1.5,20\n");
    fclose(f);
    CHECK(tn_scaling_read_csv(path, &p, &n, &skipped) == TN_ERR_INPUT && strstr(tn_last_error(), "n_CL_per_nm"),
          "missing column named: %s", tn_last_error());
    remove(path);
}

int main(void)
{
    test_recovery();
    test_degenerate();
    test_csv();
    return tn_test_report("test_scaling");
}
