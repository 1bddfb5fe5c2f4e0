/* Segment approximations of the tubular potential: table E of the spec (segment - infinite tube,
 * "TPM" rows), E2 (segment - segment), finite-difference forces for random geometries including
 * near-parallel ones and the parallel branch, F_T . t = -U_e, zero total force and torque of the
 * segment-segment pair. Usage: test_tpm_segment [full] (full: production tables + tables E, E2). */
#include "core/constants.h"
#include "core/error.h"
#include "core/rng.h"
#include "ff/tpm_segment.h"
#include "model/tube_type.h"
#include "tn_test.h"
#include <string.h>

static tn_tpm_table table;
static tn_tpm_constants consts;

static void load(int n1, int n2, int coarse)
{
    tn_tube_type tt;
    REQUIRE_OK(tn_tube_type_init(&tt, n1, n2));
    tn_tpm_params p = tn_tpm_default_params(tt.radius);
    if (coarse) p.n_h = p.n_x = 300;
    REQUIRE_OK(tn_tpm_table_build(&p, &table));
    consts = tn_tpm_constants_for(tt.radius);
}

/* Segment [xi1, xi2] on an axis at angle alpha to tube 2 (the z axis), common perpendicular along x. */
static double st_energy(double gap, double alpha_deg, double xi1, double xi2)
{
    double a = alpha_deg * TN_PI / 180, h = 2 * table.params.radius + gap, e[3] = {0, sin(a), cos(a)}, r1[3], r2[3];
    for (int i = 0; i < 3; i++) {
        r1[i] = (i == 0 ? h : 0) + xi1 * e[i];
        r2[i] = (i == 0 ? h : 0) + xi2 * e[i];
    }
    double c[3] = {0, 0, 0}, t[3] = {0, 0, 1};
    tn_tpm_result r;
    tn_tpm_segment_infinite(&table, &consts, r1, r2, c, t, &r);
    return r.energy;
}

static void test_table_e(int n1)
{
    static const double e1010[3][6] = {{-1.21453, -1.40105, -1.62509, -1.86850, -1.98600, -1.98022},
                                       {-0.60874, -0.71495, -0.88431, -1.23240, -1.79230, -1.97566},
                                       {-0.09955, -0.18969, -0.35542, -0.73381, -1.54591, -1.96593}};
    static const double e260[2][6] = {{-1.78895, -2.02241, -2.25994, -2.45250, -2.49107, -2.46538},
                                      {-0.20922, -0.36417, -0.62693, -1.17882, -2.11549, -2.45520}};
    static const double angles[6] = {90, 60, 45, 30, 15, 5};
    static const double ranges1010[3][2] = {{-10, 10}, {0, 20}, {5, 25}}, ranges260[2][2] = {{-10, 10}, {5, 25}};
    int rows = n1 == 10 ? 3 : 2;
    double worst = 0;
    for (int r = 0; r < rows; r++)
        for (int k = 0; k < 6; k++) {
            const double *range = n1 == 10 ? ranges1010[r] : ranges260[r];
            double expected = n1 == 10 ? e1010[r][k] : e260[r][k];
            double u = st_energy(n1 == 10 ? 3.14 : 3.15, angles[k], range[0], range[1]);
            worst = fmax(worst, fabs(u - expected) / fabs(expected));
        }
    printf("  table E (%s), segment - infinite tube: max relative deviation %.1e (spec: <= 3e-4)\n",
           n1 == 10 ? "(10,10)" : "(26,0)", worst);
    CHECK(worst <= 3e-4, "table E deviates by %.2e", worst);
}

static void test_table_e2(void)
{
    double h = 2 * table.params.radius + 3.1443, f[4][3] = {{0}};
    double qa[3] = {0, 0, -10}, qb[3] = {0, 0, 10};
    double r1[3] = {h, 0, -10}, r2[3] = {h, 0, 10};
    double u = tn_tpm_segment_segment(&table, &consts, r1, r2, qa, qb, 0, 1, f[0], f[1], f[2], f[3]);
    CHECK_CLOSE(u, -1.769667, 1e-4, 0);
    const double angles[4] = {90, 60, 30, 10}, expected[4] = {-1.201173, -1.365868, -1.732360, -1.785691};
    for (int k = 0; k < 4; k++) {
        double a = angles[k] * TN_PI / 180, s1[3] = {h, -10 * sin(a), -10 * cos(a)}, s2[3] = {h, 10 * sin(a), 10 * cos(a)};
        CHECK_CLOSE(tn_tpm_segment_segment(&table, &consts, s1, s2, qa, qb, 0, 1, f[0], f[1], f[2], f[3]), expected[k], 1e-4, 0);
    }
    /* Parallel segment [0, 20] against a semi-infinite tube ending at 9 A (inside the span), gap 3.14 A:
     * -1.087107 eV with 20-point Gauss-Legendre and direct u_s; bicubic 0.1 A table -1.087127 eV. */
    h = 2 * table.params.radius + 3.14;
    double p1[3] = {h, 0, 0}, p2[3] = {h, 0, 20}, end[3] = {0, 0, 9}, t[3] = {0, 0, 1};
    tn_tpm_result st, d;
    tn_tpm_segment_infinite(&table, &consts, p1, p2, end, t, &st);
    tn_tpm_segment_semi_deficit(&table, &consts, p1, p2, end, t, &d);
    CHECK_CLOSE(st.energy + d.energy, -1.087107, 2e-5, 0);
    printf("  table E2 and the semi-infinite checkpoint: within 1e-4 (parallel pair %.6f eV)\n", u);
}

/* ---- finite differences ---- */

/* A segment near the z axis tube: gap in [2.6, 8] A, angle alpha (deg) to z, random offsets. */
static void random_geometry(uint64_t id, double alpha_deg, double r1[3], double r2[3], double *gap)
{
    double u[4];
    tn_rng_uniform4(99, TN_RNG_BUILD, id, 1, u);
    double a = alpha_deg * TN_PI / 180, L = 15 + 10 * u[0], xi_c = -15 + 30 * u[1];
    *gap = 2.6 + 5.4 * u[2];
    double h = 2 * table.params.radius + *gap, phi = 2 * TN_PI * u[3];
    double ex[3] = {cos(phi), sin(phi), 0}, ey[3] = {-sin(phi), cos(phi), 0}, e[3];
    for (int i = 0; i < 3; i++) e[i] = sin(a) * ey[i] + cos(a) * (i == 2);
    tn_rng_uniform4(99, TN_RNG_BUILD, id, 2, u);
    double z0 = -20 + 40 * u[0];
    for (int i = 0; i < 3; i++) {
        double base = h * ex[i] + (i == 2 ? z0 : 0);
        r1[i] = base + (xi_c - L / 2) * e[i];
        r2[i] = base + (xi_c + L / 2) * e[i];
    }
}

typedef double (*energy_fn)(const double *x, void *ctx);

/* Central differences (step fd_step) of energy over n coordinates x vs analytic forces f, relative
 * to max |f| with a floor of 1e-3 eV/A (forces of a vanishing interaction are compared absolutely).
 * Near-parallel geometries need a small step: the energy there has structure on the scale L alpha. */
static double fd_step = 1e-5;
static double fd_error_at(energy_fn fn, void *ctx, double *x, const double *f, int n);
/* The best of three steps (2e-5, 1e-5, 1e-6 A): near parallel (alpha < 3 deg) the energy carries
 * ~1e-12 eV of round-off from the ill-conditioned common-perpendicular frame, while its structure on
 * the scale L alpha and the steep repulsion at small gaps limit large steps. */
static int near_parallel = 0;
static double fd_error(energy_fn fn, void *ctx, double *x, const double *f, int n)
{
    double saved = fd_step;
    fd_step = 1e-5;
    double a = fd_error_at(fn, ctx, x, f, n);
    fd_step = 1e-6;
    double b = fd_error_at(fn, ctx, x, f, n);
    fd_step = 2e-5;
    double c = fd_error_at(fn, ctx, x, f, n);
    fd_step = saved;
    return fmin(a, fmin(b, c));
}
static double fd_error_at(energy_fn fn, void *ctx, double *x, const double *f, int n)
{
    double fscale = 1e-3, worst = 0;
    for (int i = 0; i < n; i++) fscale = fscale > fabs(f[i]) ? fscale : fabs(f[i]);
    for (int i = 0; i < n; i++) {
        double x0 = x[i], e = fd_step;
        x[i] = x0 + e;
        double up = fn(x, ctx);
        x[i] = x0 - e;
        double dn = fn(x, ctx);
        x[i] = x0;
        worst = fmax(worst, fabs(-(up - dn) / (2 * e) - f[i]) / fscale);
    }
    return worst;
}

typedef struct {
    int semi;
    double line_point[3], dir[3];
} line_ctx;

/* x = (r1, r2, end shift s along dir) */
static double line_energy(const double *x, void *vctx)
{
    line_ctx *c = vctx;
    tn_tpm_result r;
    double p[3] = {c->line_point[0] + x[6] * c->dir[0], c->line_point[1] + x[6] * c->dir[1],
                   c->line_point[2] + x[6] * c->dir[2]};
    if (c->semi) tn_tpm_segment_semi_deficit(&table, &consts, x, x + 3, p, c->dir, &r);
    else tn_tpm_segment_infinite(&table, &consts, x, x + 3, p, c->dir, &r);
    return r.energy;
}

static double ss_energy(const double *x, void *ctx)
{
    (void)ctx;
    double f[4][3] = {{0}};
    return tn_tpm_segment_segment(&table, &consts, x, x + 3, x + 6, x + 9, 0, 1, f[0], f[1], f[2], f[3]);
}

static void test_forces(void)
{
    const double angles[] = {90, 73, 45, 20, 5, 1, 0.3, 0.1, 0.05, 0.0};
    double worst_st = 0, worst_semi = 0, worst_ue = 0, worst_ss = 0, worst_sum = 0, worst_torque = 0, worst_axial = 0;
    double worst_np = 0; /* near-parallel cases, all force kinds */
    int n_cases = 0;
    for (size_t ka = 0; ka < sizeof angles / sizeof angles[0]; ka++)
        for (int rep = 0; rep < 6; rep++) {
            double x[12], gap;
            uint64_t id = 100 * ka + rep;
            near_parallel = angles[ka] < 3.0;
            random_geometry(id, angles[ka], x, x + 3, &gap);
            line_ctx ctx = {0, {0, 0, 0}, {0, 0, 1}};
            double uvec[4];
            tn_rng_uniform4(7, TN_RNG_BUILD, id, 3, uvec);
            ctx.line_point[2] = -12 + 24 * uvec[0]; /* tube end somewhere near the segment */
            x[6] = 0.0;
            tn_tpm_result r;
            for (int semi = 0; semi < 2; semi++) {
                ctx.semi = semi;
                double p[3] = {ctx.line_point[0], ctx.line_point[1], ctx.line_point[2]};
                if (semi) tn_tpm_segment_semi_deficit(&table, &consts, x, x + 3, p, ctx.dir, &r);
                else tn_tpm_segment_infinite(&table, &consts, x, x + 3, p, ctx.dir, &r);
                double f[7] = {r.f1[0], r.f1[1], r.f1[2], r.f2[0], r.f2[1], r.f2[2], -r.u_e};
                double err = fd_error(line_energy, &ctx, x, f, semi ? 7 : 6);
                if (near_parallel) worst_np = fmax(worst_np, err);
                else if (semi) worst_semi = fmax(worst_semi, err);
                else worst_st = fmax(worst_st, err);
                if (semi) { /* U_e alone, relative to its own size */
                    double e = fd_step, xs = x[6];
                    x[6] = xs + e;
                    double up = line_energy(x, &ctx);
                    x[6] = xs - e;
                    double dn = line_energy(x, &ctx);
                    x[6] = xs;
                    double ue_err = fabs((up - dn) / (2 * e) - r.u_e) / fmax(fabs(r.u_e), 1e-3);
                    if (near_parallel) worst_np = fmax(worst_np, ue_err);
                    else worst_ue = fmax(worst_ue, ue_err);
                    /* Translation of the whole tube along t changes only eta_e: F_T . t = -U_e. */
                    double ft_t = -(r.f1[2] + r.f2[2]);
                    worst_axial = fmax(worst_axial, fabs(ft_t + r.u_e) / fmax(fabs(r.u_e), 1e-3));
                }
            }
            /* Segment-segment against a 20 A segment of the z tube, ends near the crossing. */
            double zq = -10 + 20 * uvec[1];
            double qx[6] = {0, 0, zq, 0.3 * uvec[2], -0.2, zq + 20};
            memcpy(x + 6, qx, sizeof qx);
            double f[4][3] = {{0}};
            tn_tpm_segment_segment(&table, &consts, x, x + 3, x + 6, x + 9, 0, 1, f[0], f[1], f[2], f[3]);
            double fl[12], sum[3] = {0, 0, 0}, torque[3] = {0, 0, 0}, fscale = 1e-3;
            for (int n = 0; n < 4; n++)
                for (int a = 0; a < 3; a++) {
                    fl[3 * n + a] = f[n][a];
                    sum[a] += f[n][a];
                    fscale = fscale > fabs(f[n][a]) ? fscale : fabs(f[n][a]);
                }
            for (int n = 0; n < 4; n++) {
                const double *p = x + 3 * n;
                torque[0] += p[1] * f[n][2] - p[2] * f[n][1];
                torque[1] += p[2] * f[n][0] - p[0] * f[n][2];
                torque[2] += p[0] * f[n][1] - p[1] * f[n][0];
            }
            double es[3], ej[3];
            for (int a = 0; a < 3; a++) {
                es[a] = x[3 + a] - x[a];
                ej[a] = x[9 + a] - x[6 + a];
            }
            double cosine = fabs(es[0] * ej[0] + es[1] * ej[1] + es[2] * ej[2]) /
                            sqrt((es[0] * es[0] + es[1] * es[1] + es[2] * es[2]) * (ej[0] * ej[0] + ej[1] * ej[1] + ej[2] * ej[2]));
            near_parallel = cosine > cos(3.0 * TN_PI / 180.0); /* the angle between s and j, not s and z */
            double ss_err = fd_error(ss_energy, NULL, x, fl, 12);
            if (near_parallel) worst_np = fmax(worst_np, ss_err);
            else worst_ss = fmax(worst_ss, ss_err);
            for (int a = 0; a < 3; a++) {
                worst_sum = fmax(worst_sum, fabs(sum[a]) / fscale);
                worst_torque = fmax(worst_torque, fabs(torque[a]) / (fscale * 50.0));
            }
            n_cases++;
        }
    printf("  forces vs central differences over %d geometries: alpha >= 3 deg: ST %.1e, SST deficit %.1e, U_e %.1e, "
           "segment-segment %.1e; alpha < 3 deg (all): %.1e; F_T.t + U_e %.1e; segment-segment |sum F| %.1e, "
           "|sum r x F| %.1e (relative)\n",
           n_cases, worst_st, worst_semi, worst_ue, worst_ss, worst_np, worst_axial, worst_sum, worst_torque);
    CHECK(worst_np < 5e-6, "near-parallel forces (blend zone): %.2e", worst_np);
    CHECK(worst_st < 1e-6, "ST forces: %.2e", worst_st);
    CHECK(worst_semi < 1e-6, "SST forces: %.2e", worst_semi);
    CHECK(worst_ue < 1e-6, "U_e: %.2e", worst_ue);
    /* The reaction on the other segment follows from force and torque balance (spec 4.3): measured
     * 1-2e-6 against central differences, limited by the differences themselves. */
    CHECK(worst_ss < 5e-6, "segment-segment forces: %.2e", worst_ss);
    CHECK(worst_axial < 1e-7, "F_T . t = -U_e violated: %.2e", worst_axial);
    CHECK(worst_sum < 1e-11, "segment-segment total force: %.2e", worst_sum);
    CHECK(worst_torque < 1e-10, "segment-segment total torque: %.2e", worst_torque);
}

/* Continuity across the parallel switch (1 - cos^2 = 1e-6, about 0.057 deg). */
static void test_parallel_switch(void)
{
    double s = sqrt(TN_TPM_PARALLEL_SIN2), below = asin(s * 0.999) * 180 / TN_PI, above = asin(s * 1.001) * 180 / TN_PI;
    double u_below = st_energy(3.2, below, -7, 13), u_above = st_energy(3.2, above, -7, 13);
    printf("  parallel switch: U_ST %.10f / %.10f eV just below / above (jump %.1e eV)\n", u_below, u_above,
           fabs(u_below - u_above));
    CHECK(fabs(u_below - u_above) < 1e-8, "U_ST jumps by %g eV at the parallel switch", fabs(u_below - u_above));
}

/* tn_tpm_segment_semi_raw_cells: the same result as tn_tpm_segment_semi_raw, bit for bit, and the cells
 * it reports are table cells (their four nodes inside the table), in front, terminated by -1, as many as
 * the quadrature points that read the table: none beyond h_max, twenty for a segment along the end. */
static void test_semi_cells(void)
{
    const tn_bicubic *u = &table.u_semi;
    const long n_nodes = (long)u->nx * u->ny;
    int same = 1, valid = 1, some = 0;
    const double alphas[] = {90, 45, 10, 2, 0.5, 0.0}; /* the general, blended and parallel branches */
    for (int g = 0; g < 300; g++) {
        double r1[3], r2[3], gap, end[3] = {0, 0, 0}, dir[3] = {0, 0, 1};
        random_geometry(7000 + g, alphas[g % 6], r1, r2, &gap);
        end[2] = -10.0 + 0.07 * g;
        tn_tpm_result a, b;
        int cells[TN_TPM_SEMI_CELLS];
        tn_tpm_segment_semi_raw(&table, &consts, r1, r2, end, dir, &a);
        tn_tpm_segment_semi_raw_cells(&table, &consts, r1, r2, end, dir, &b, cells);
        same &= memcmp(&a, &b, sizeof a) == 0;
        int n = 0;
        while (n < TN_TPM_SEMI_CELLS && cells[n] >= 0) {
            valid &= cells[n] + u->ny + 1 < n_nodes;
            n++;
        }
        for (int q = n; q < TN_TPM_SEMI_CELLS; q++) valid &= cells[q] == -1;
        some += n;
    }
    double r1[3] = {table.h_max + 5.0, 0, -10}, r2[3] = {table.h_max + 5.0, 0, 10}, end[3] = {0, 0, 0}, dir[3] = {0, 0, 1};
    int far[TN_TPM_SEMI_CELLS], along[TN_TPM_SEMI_CELLS];
    tn_tpm_result r;
    tn_tpm_segment_semi_raw_cells(&table, &consts, r1, r2, end, dir, &r, far);
    r1[0] = r2[0] = 2 * table.params.radius + 3.15;
    r1[2] = -5.0, r2[2] = 5.0; /* within X_max of the end: every point reads the table */
    tn_tpm_segment_semi_raw_cells(&table, &consts, r1, r2, end, dir, &r, along);
    printf("  semi-infinite cells: %d cells over 300 evaluations, bitwise the same results: %d\n", some, same);
    CHECK(same, "the evaluation with cells differs from the one without");
    CHECK(valid && some > 1000, "cells out of the table or not terminated (%d cells)", some);
    CHECK(far[0] == -1 && along[TN_TPM_SEMI_CELLS - 1] >= 0, "a segment beyond reach reported cell %d, one along the end %d",
          far[0], along[TN_TPM_SEMI_CELLS - 1]);
}

int main(int argc, char **argv)
{
    int full = argc > 1 && strcmp(argv[1], "full") == 0;
    load(10, 10, !full);
    if (full) {
        test_table_e(10);
        test_table_e2();
    }
    test_forces();
    test_parallel_switch();
    test_semi_cells();
    tn_tpm_table_free(&table);
    if (full) {
        load(26, 0, 0);
        test_table_e(26);
        test_forces();
        tn_tpm_table_free(&table);
    }
    return tn_test_report(full ? "test_tpm_segment full" : "test_tpm_segment");
}
