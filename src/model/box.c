#include "model/box.h"
#include "core/constants.h"
#include "core/error.h"

tn_status tn_box_check(const tn_box *box, const char *what)
{
    for (int a = 0; a < 3; a++) {
        const double lo = box->lo[a], hi = box->hi[a];
        if (!isfinite(lo) || !isfinite(hi) || fabs(lo) > TN_MAX_COORDINATE || fabs(hi) > TN_MAX_COORDINATE)
            return tn_error(TN_ERR_INPUT, "%s: box along %c from %g to %g A: bounds must be finite and within +-%g A",
                            what, "xyz"[a], lo, hi, TN_MAX_COORDINATE);
        if (!(hi > lo))
            return tn_error(TN_ERR_INPUT, "%s: box along %c: upper bound %g A must exceed the lower bound %g A", what,
                            "xyz"[a], hi, lo);
    }
    return TN_OK;
}

void tn_box_set(tn_box *box, const double lo[3], const double hi[3], const int periodic[3])
{
    for (int a = 0; a < 3; a++) {
        box->lo[a] = lo[a];
        box->hi[a] = hi[a];
        box->length[a] = hi[a] - lo[a];
        box->inv_length[a] = box->length[a] > 0.0 ? 1.0 / box->length[a] : 0.0;
        box->periodic[a] = periodic[a] ? 1 : 0;
    }
}
