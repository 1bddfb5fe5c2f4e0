#include "ff/standard.h"
#include "ff/crosslink.h"
#include "ff/stretch.h"
#include "ff/vdw_tpm.h"
#include "core/error.h"

tn_ff_options tn_ff_default_options(void)
{
    tn_ff_options o = {.stretch = 1, .bend = 1, .bend_params = tn_bend_default_params()};
    return o;
}

tn_status tn_forcefield_standard(tn_forcefield *ff, const tn_ff_options *options)
{
    tn_forcefield_init(ff);
    tn_term *term;
    if (options->stretch) {
        TN_TRY(tn_stretch_create(&term));
        TN_TRY(tn_forcefield_add(ff, term));
    }
    if (options->bend) {
        TN_TRY(tn_bend_create(&options->bend_params, &term));
        TN_TRY(tn_forcefield_add(ff, term));
    }
    { /* cross-links (no cost without CLs) */
        TN_TRY(tn_crosslink_term_create(&term));
        TN_TRY(tn_forcefield_add(ff, term));
    }
    if (options->tpm_table) {
        TN_TRY(tn_vdw_tpm_create(options->tpm_table,
                                 options->vdw_segment_segment ? TN_VDW_SEGMENT_SEGMENT : TN_VDW_SEGMENT_CHAIN, &term));
        tn_vdw_tpm_set_kink_radius(term, options->bend_params.critical_radius);
        TN_TRY(tn_forcefield_add(ff, term));
    }
    if (options->pistons) {
        TN_TRY(tn_wall_create(&options->walls, &term));
        TN_TRY(tn_forcefield_add(ff, term));
    }
    return TN_OK;
}
