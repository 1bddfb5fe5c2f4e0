/* The network the cross-links make of the tubes: which tubes they join, into how large clusters, and
 * whether a cluster spans the periodic box. A cross-linked film carries load only through CL-joined
 * tubes that connect one side of the sample to the other (Sections 4.4, 4.6); in straight dispersed
 * samples the CLs can only sit at the few contacts within the CL range (gap < r_c), so this is the
 * first thing to check after an insertion. */
#ifndef TN_ANALYSIS_CL_NETWORK_H
#define TN_ANALYSIS_CL_NETWORK_H
#include "model/system.h"

typedef struct {
    long tubes;                      /* N_T */
    long crosslinks;                 /* intact CLs joining two different tubes */
    long tube_pairs;                 /* distinct tube pairs joined by at least one intact CL */
    long max_per_pair;               /* the most intact CLs on one tube pair */
    double partners_per_tube;        /* 2 tube_pairs / N_T: the mean degree of the tube graph */
    double linked_fraction;          /* fraction of tubes with at least one CL partner */
    long largest_cluster_tubes;      /* tubes in the largest CL-joined cluster (by mass) */
    double largest_cluster_fraction; /* its share of the tube mass */
    double spanning_fraction[3];     /* share of the tube mass in clusters that wrap around the periodic box
                                      * along each axis (a path of tubes and CLs from a tube to its own
                                      * periodic image: the cluster percolates along that axis); 0 on
                                      * non-periodic axes */
} tn_cl_network;

/* Serial (all tubes local). Broken CLs and CLs between two segments of one tube are not edges. A
 * closed tube (a ring through the box) spans its axis by itself. */
tn_status tn_cl_network_analyze(const tn_system *sys, tn_cl_network *net);
#endif
