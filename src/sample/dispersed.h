/* Initial samples of straight, dispersed tubes by acceptance-rejection (Sections 3.1.1, 3.2): random
 * centres; directions uniform (in solid angle) in a cone of half-angle Theta_max about the fibre axis
 * (fibres, periodic in x, y, z) or uniform in the x-y plane (films, periodic in x and y, thickness H
 * along z). A tube is accepted only if its surface gap to every tube already placed exceeds the
 * minimum gap (3 A); overlap tests use a cell grid of the placed segments (cost ~ O(N)). Lengths are
 * constant or Weibull (Eq. 3.1) truncated to [L_min, L_max]. */
#ifndef TN_SAMPLE_DISPERSED_H
#define TN_SAMPLE_DISPERSED_H
#include "model/system.h"
#include <stdint.h>

typedef enum { TN_SAMPLE_FIBER = 0, TN_SAMPLE_FILM = 1 } tn_sample_kind;

typedef struct {
    tn_sample_kind kind;
    int n1, n2;                /* chirality */
    double box[3];             /* box lengths [A] (film: box[2] = thickness H) */
    double segment_length;     /* target Delta l_S [A] (each tube: L / round(L / Delta l_S)) */
    double density;            /* target material density [g/cm^3]; used when > 0 */
    long n_tubes;              /* target tube count; used when density <= 0 */
    double length;             /* constant tube length [A] (weibull = 0) */
    int weibull;               /* 1: Eq. 3.1 with shape b, scale a, truncated to [l_min, l_max] */
    double weibull_shape, weibull_scale, l_min, l_max;
    double theta_max;          /* fibre: cone half-angle [rad] */
    int axis;                  /* fibre axis 0, 1, 2 */
    double min_gap;            /* minimum surface gap [A] (3) */
    double wall_gap;           /* film: minimum gap between a tube surface and z = 0, H [A] */
    uint64_t seed;
    long max_attempts;         /* per tube before giving up (1,000,000) */
} tn_dispersed_options;

typedef struct {
    long tubes, attempts, rejected_last;
    double density;            /* achieved [g/cm^3] */
    double mean_length;        /* [A] */
    int reached;               /* 1: target met; 0: a tube could not be placed in max_attempts */
} tn_dispersed_report;

void tn_dispersed_default_options(tn_dispersed_options *o);

/* Mean of the truncated Weibull distribution (GSL quadrature) [A]. */
double tn_weibull_truncated_mean(double shape, double scale, double lo, double hi);

/* sys: freshly initialised; the box is set here. */
tn_status tn_build_dispersed(tn_system *sys, const tn_dispersed_options *o, tn_dispersed_report *r);
#endif
