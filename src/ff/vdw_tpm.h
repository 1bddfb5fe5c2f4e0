/* The tubular van der Waals term (spec 3.8): every segment s against the segments of other tubes
 * and against its own tube beyond N_ex = 5 positions, each pair visited from both sides and
 * halved. Assembly modes: segment-chain (spec 3.7, the default: weighted equivalent straight tube
 * per chain with tube ends, blended smoothly into the segment-segment form for kinked chains; the
 * energy and forces are continuous in every geometry) and segment-segment (spec 3.6). */
#ifndef TN_FF_VDW_TPM_H
#define TN_FF_VDW_TPM_H
#include "ff/forcefield.h"
#include "ff/tpm_table.h"

struct tn_neigh;

enum { TN_TPM_OWN_TUBE_EXCLUSION = 5 }; /* N_ex: own-tube segments within 5 positions do not interact */

typedef enum { TN_VDW_SEGMENT_CHAIN = 0, TN_VDW_SEGMENT_SEGMENT = 1 } tn_vdw_mode;

/* Chain visits of the last force call (segment-chain mode): all that interact, those blended between
 * the chain and the segment-segment form (a kinked node), those in the segment-segment form alone,
 * and those where the folded-chain guard fired (counted in the fallback too; 0 with the default
 * kink window, see docs/model.md); of the chain form's visits, those whose equivalent line lies beyond
 * reach (no energy, no force: the cost of the visit bought nothing) and those that evaluate a tube end
 * (one to three semi-infinite quadratures of 20 points besides or instead of the G lookups). */
typedef struct {
    long chain_visits, chain_blended, chain_fallback, chain_folded, chain_out_of_reach, chain_ends;
} tn_vdw_chain_stats;

/* table: borrowed, must outlive the term; all tubes must have the table's radius. */
tn_status tn_vdw_tpm_create(const tn_tpm_table *table, tn_vdw_mode mode, tn_term **term);

/* R_skin of the weights (spec 3.7.2, 1 A). Only for tests of the end blend (spec 6 F: -6 A moves
 * the blend zone inside the physical reach). The list range must then still cover D_mem. */
void tn_vdw_tpm_set_weight_skin(tn_term *term, double r_skin);

/* R_cr of the kink blend [A] (default 275 A, the bending term's critical radius of spec 1.4): a
 * chain node bent beyond the buckling curvature 1/R_cr starts the blend to the segment-segment form,
 * complete at twice that curvature. */
void tn_vdw_tpm_set_kink_radius(tn_term *term, double critical_radius);

tn_vdw_chain_stats tn_vdw_tpm_chain_stats(const tn_term *term);        /* of the last force call */
tn_vdw_chain_stats tn_vdw_tpm_chain_stats_total(const tn_term *term);  /* since the term was created */

/* Neighbour-list range for the system (spec 3.7.3): 2 l_max + r_c + R_skin + C3 with l_max of the
 * longest segment allowed (1.25 x the longest rest length), plus the skin. */
double tn_vdw_tpm_list_cutoff(const tn_tpm_table *table, const tn_system *sys);
#endif
