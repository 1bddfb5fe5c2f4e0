#include "model/box.h"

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
