/* The tubular van der Waals term (spec 3.8): every segment s against the segments of other tubes
 * and against its own tube beyond N_ex = 5 positions, each pair visited from both sides and
 * halved. Assembly mode in this version: segment-segment (spec 3.6, `mesont` TPMType 0). */
#ifndef TN_FF_VDW_TPM_H
#define TN_FF_VDW_TPM_H
#include "ff/forcefield.h"
#include "ff/tpm_table.h"

struct tn_neigh;

enum { TN_TPM_OWN_TUBE_EXCLUSION = 5 }; /* N_ex: own-tube segments within 5 positions do not interact */

/* table: borrowed, must outlive the term; all tubes must have the table's radius. */
tn_status tn_vdw_tpm_create(const tn_tpm_table *table, tn_term **term);

/* Neighbour-list range for the system (spec 3.7.3): 2 l_max + r_c + R_skin + C3 with l_max of the
 * longest segment allowed (1.25 x the longest rest length), plus the skin. */
double tn_vdw_tpm_list_cutoff(const tn_tpm_table *table, const tn_system *sys);
#endif
