/* A single tube: straight or bent along a circular arc (the bending checks of spec 1.4). */
#ifndef TN_SAMPLE_TUBE_H
#define TN_SAMPLE_TUBE_H
#include "model/system.h"

typedef struct {
    int n1, n2;              /* chirality */
    double length;           /* contour length [A] */
    double segment_length;   /* [A]; the count is length / segment_length rounded */
    double bend_angle;       /* total turn of the tube [rad], |angle| <= 2 pi: the segments form a regular
                              * polygon inscribed in the arc, so each inner node bends by angle / segments */
    double box_edge;         /* edge of the cubic non-periodic box [A]; <= 0: the tube's extent + 100 A */
} tn_tube_options;

typedef struct {
    int nodes, segments;
    double bend_per_node;    /* [rad] */
    double radius;           /* R_T [A] */
} tn_tube_report;

/* Builds the tube, centred at the origin in the x-y plane, into *sys (uninitialised). */
tn_status tn_tube_build(const tn_tube_options *o, tn_system *sys, tn_tube_report *report);
#endif
