/* Orthorhombic simulation box, periodic or not per axis. */
#ifndef TN_MODEL_BOX_H
#define TN_MODEL_BOX_H
#include "tubenet/tubenet.h"
#include <float.h>
#include <math.h>

typedef struct {
    double lo[3], hi[3];   /* bounds [A] */
    double length[3];      /* hi - lo [A] */
    double inv_length[3];  /* 1 / length [1/A] */
    int periodic[3];       /* 1: periodic along the axis */
} tn_box;

void tn_box_set(tn_box *box, const double lo[3], const double hi[3], const int periodic[3]);

/* TN_OK if every bound is finite and within +-TN_MAX_COORDINATE and every length is positive; else an
 * error naming the axis and the values (`what` says where the box came from, e.g. a file name). */
tn_status tn_box_check(const tn_box *box, const char *what);

/* rint(x) in the default rounding mode, bit for bit, without the library call or its emulation on
 * x86-64 before SSE4.1: adding and subtracting 1.5 * 2^52 rounds to an integer for |x| < 2^51 (larger
 * doubles are integers already; NaN stays NaN). */
static inline double tn_round_nearest(double x)
{
#if FLT_EVAL_METHOD == 0 /* no excess precision (x87 would round at 64 bits) */
    const double magic = 6755399441055744.0; /* 1.5 * 2^52 */
    return fabs(x) < 2251799813685248.0 ? (x + magic) - magic : x;
#else
    return rint(x);
#endif
}

/* Minimum-image difference along periodic axes: d <- d - L rint(d / L); nothing to do (the common case:
 * bonds, CLs, neighbours) where |d| is at most L / 2. */
static inline void tn_box_min_image(const tn_box *box, double d[3])
{
    for (int a = 0; a < 3; a++)
        if (box->periodic[a] && fabs(d[a]) > 0.5 * box->length[a])
            d[a] -= box->length[a] * tn_round_nearest(d[a] * box->inv_length[a]);
}

/* Wraps x into [lo, hi) along periodic axes, updating the image counter. */
static inline void tn_box_wrap(const tn_box *box, double x[3], int image[3])
{
    for (int a = 0; a < 3; a++) {
        if (!box->periodic[a] || (x[a] >= box->lo[a] && x[a] < box->hi[a])) continue; /* inside: most nodes */
        double shift = floor((x[a] - box->lo[a]) / box->length[a]);
        /* a position that is not finite or absurdly far (a blow-up) stays as it is, for the neighbour list
         * to report it, instead of overflowing the int image counter */
        if (shift != 0.0 && fabs(shift) < 1e9) {
            x[a] -= shift * box->length[a];
            if (x[a] >= box->hi[a]) x[a] = box->lo[a]; /* round-off at the upper face */
            image[a] += (int)shift;
        }
    }
}

/* Box volume [A^3]. */
static inline double tn_box_volume(const tn_box *box) { return box->length[0] * box->length[1] * box->length[2]; }
#endif
