/* Cross-link records (Section 2.2.4): each CL joins a point of one segment to a point of another,
 * fixed by the segments (global id of their first node) and the parameters t1, t2 of Eq. 2.45. Broken
 * CLs stay recorded (step, position) for the broken fraction f_b. Parameter sets are named
 * (presets of Table 2.2 or user-defined). */
#ifndef TN_MODEL_CROSSLINKS_H
#define TN_MODEL_CROSSLINKS_H
#include "model/cl_params.h"
#include "tubenet/tubenet.h"

enum { TN_CL_MAX_PARAMS = 16 };

typedef struct {
    long seg1_gid, seg2_gid;  /* global id of the first node of each segment */
    double t1, t2;            /* CL end positions along the segments, Eq. 2.45 */
    int param;                /* index into the parameter table */
    int broken;               /* 1 once the CL length passed r_c (permanent) */
    long break_step;          /* MD step of the break, -1 while intact */
    double break_pos[3];      /* midpoint of the CL when it broke [A] */
} tn_crosslink;

typedef struct {
    int n, cap;
    tn_crosslink *items;
    int n_params;
    tn_cl_params params[TN_CL_MAX_PARAMS];
    char names[TN_CL_MAX_PARAMS][32];
    long n_broken;
} tn_crosslink_set;

void tn_crosslinks_init(tn_crosslink_set *set);
void tn_crosslinks_destroy(tn_crosslink_set *set);
/* Index of a named parameter set, adding it (or checking it is identical) */
tn_status tn_crosslinks_add_params(tn_crosslink_set *set, const char *name, const tn_cl_params *params, int *index);
tn_status tn_crosslinks_add(tn_crosslink_set *set, const tn_crosslink *cl);
/* Index of a CL that repeats an earlier one (same segments, end positions and parameter set, either
 * order), -1 if none;
 * *first gets the earlier one. O(n log n). */
long tn_crosslinks_find_duplicate(const tn_crosslink_set *set, long *first);

/* Presets of Table 2.2 as read in the errata ((26,0): PL_1, PL_2, PH_1, PH_2; (10,10): SS_10_10),
 * with r_* = 3.2 A and r_c = 4.4 A. Returns TN_ERR_INPUT for an unknown name (listing the known). */
tn_status tn_cl_preset(const char *name, tn_cl_params *params);
#endif
