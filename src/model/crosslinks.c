#include "model/crosslinks.h"
#include "core/error.h"
#include "core/util.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void tn_crosslinks_init(tn_crosslink_set *set) { memset(set, 0, sizeof *set); }

void tn_crosslinks_destroy(tn_crosslink_set *set)
{
    free(set->items);
    memset(set, 0, sizeof *set);
}

tn_status tn_crosslinks_add_params(tn_crosslink_set *set, const char *name, const tn_cl_params *params, int *index)
{
    for (int i = 0; i < set->n_params; i++)
        if (strcmp(set->names[i], name) == 0) {
            if (memcmp(&set->params[i], params, sizeof *params) != 0)
                return tn_error(TN_ERR_INPUT, "cross-link parameter set '%s' defined twice with different values", name);
            *index = i;
            return TN_OK;
        }
    if (set->n_params == TN_CL_MAX_PARAMS)
        return tn_error(TN_ERR_INPUT, "more than %d cross-link parameter sets", TN_CL_MAX_PARAMS);
    if (strlen(name) >= sizeof set->names[0] || !*name)
        return tn_error(TN_ERR_INPUT, "cross-link parameter set name '%s' must have 1 to 31 characters", name);
    if (!(params->r0 > 0 && params->eps0 > 0 && params->a > 0 && params->gamma > 0 && params->r_cut > params->r_star &&
          params->r_star > 0))
        return tn_error(TN_ERR_INPUT,
                        "cross-link parameters '%s': r0 %g, eps0 %g, a %g, gamma %g must be positive and r_* %g < r_c %g",
                        name, params->r0, params->eps0, params->a, params->gamma, params->r_star, params->r_cut);
    /* beyond any covalent bond (Table 2.2: eps0 5-20 eV, r0 1.5-3.4 A, a 1-7 /A, gamma 0.5-20, r_c 4.4 A) */
    if (!(params->eps0 <= 1e3 && params->r0 <= 100 && params->a <= 1e3 && params->gamma <= 1e4 && params->r_cut <= 100))
        return tn_error(TN_ERR_INPUT,
                        "cross-link parameters '%s': eps0 %g eV, r0 %g A, a %g /A, gamma %g, r_c %g A beyond any bond (at "
                        "most 1e3 eV, 100 A, 1e3 /A, 1e4, 100 A)",
                        name, params->eps0, params->r0, params->a, params->gamma, params->r_cut);
    memset(&set->params[set->n_params], 0, sizeof set->params[0]);
    set->params[set->n_params] = *params;
    snprintf(set->names[set->n_params], sizeof set->names[0], "%s", name);
    *index = set->n_params++;
    return TN_OK;
}

typedef struct {
    long a, b;
    double ta, tb;
    int param;
    long index;
} cl_key;

static int compare_keys(const void *x, const void *y)
{
    const cl_key *p = x, *q = y;
    if (p->a != q->a) return p->a < q->a ? -1 : 1;
    if (p->b != q->b) return p->b < q->b ? -1 : 1;
    if (p->ta != q->ta) return p->ta < q->ta ? -1 : 1;
    if (p->tb != q->tb) return p->tb < q->tb ? -1 : 1;
    if (p->param != q->param) return p->param < q->param ? -1 : 1;
    return (p->index > q->index) - (p->index < q->index);
}

long tn_crosslinks_find_duplicate(const tn_crosslink_set *set, long *first)
{
    if (set->n < 2) return -1;
    cl_key *k = malloc((size_t)set->n * sizeof *k);
    if (!k) return -1; /* a check, not a requirement: without memory nothing is reported */
    for (long m = 0; m < set->n; m++) { /* the pair in a canonical order */
        const tn_crosslink *c = &set->items[m];
        int swap = c->seg2_gid < c->seg1_gid || (c->seg2_gid == c->seg1_gid && c->t2 < c->t1);
        k[m] = (cl_key){swap ? c->seg2_gid : c->seg1_gid, swap ? c->seg1_gid : c->seg2_gid, swap ? c->t2 : c->t1,
                        swap ? c->t1 : c->t2, c->param, m};
    }
    qsort(k, (size_t)set->n, sizeof *k, compare_keys);
    long dup = -1;
    for (long m = 1; m < set->n && dup < 0; m++)
        if (k[m].a == k[m - 1].a && k[m].b == k[m - 1].b && k[m].ta == k[m - 1].ta && k[m].tb == k[m - 1].tb &&
            k[m].param == k[m - 1].param)
            dup = k[m].index, *first = k[m - 1].index;
    free(k);
    return dup;
}

tn_status tn_crosslinks_add(tn_crosslink_set *set, const tn_crosslink *cl)
{
    if (cl->param < 0 || cl->param >= set->n_params) return tn_error(TN_ERR_INPUT, "cross-link parameter index %d", cl->param);
    if (!(cl->t1 >= 0.0 && cl->t1 <= 1.0 && cl->t2 >= 0.0 && cl->t2 <= 1.0))
        return tn_error(TN_ERR_INPUT, "cross-link t1 = %g, t2 = %g must lie in [0, 1]", cl->t1, cl->t2);
    size_t cap = (size_t)set->cap;
    TN_TRY(tn_reserve((void **)&set->items, &cap, (size_t)set->n + 1, sizeof *set->items, "cross-links"));
    set->cap = (int)cap;
    set->items[set->n++] = *cl;
    if (cl->broken) set->n_broken++;
    return TN_OK;
}

tn_status tn_cl_preset(const char *name, tn_cl_params *p)
{
    static const struct {
        const char *name;
        tn_gbm gbm;
        double r0, eps0, a, gamma;
    } presets[] = {
        {"PL_1", TN_GBM_CENTER, 2.79, 5.63, 5.0, 19.7}, {"PL_2", TN_GBM_SURFACE, 2.79, 5.8, 5.0, 2.42},
        {"PH_1", TN_GBM_CENTER, 0.81, 52.8, 1.3, 4.9},  {"PH_2", TN_GBM_SURFACE, 1.71, 19.2, 1.3, 0.64},
        {"SS_10_10", TN_GBM_SURFACE, 2.904, 10.73, 5.0, 1.72},
    };
    for (size_t i = 0; i < sizeof presets / sizeof presets[0]; i++)
        if (strcmp(name, presets[i].name) == 0) {
            memset(p, 0, sizeof *p);
            p->gbm = presets[i].gbm;
            p->r0 = presets[i].r0;
            p->eps0 = presets[i].eps0;
            p->a = presets[i].a;
            p->gamma = presets[i].gamma;
            p->r_star = 3.2;
            p->r_cut = 4.4;
            return TN_OK;
        }
    return tn_error(TN_ERR_INPUT, "unknown cross-link preset '%s' (known: PL_1, PL_2, PH_1, PH_2 for (26,0); SS_10_10)", name);
}
