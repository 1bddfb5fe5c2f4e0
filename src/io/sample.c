#include "io/sample.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "io/text_reader.h"
#include <stdlib.h>
#include <string.h>

int tn_sample_detect(const char *path)
{
    tn_text_reader r;
    if (tn_text_open(&r, path) != TN_OK) return 0;
    int is_sample = tn_text_next(&r) && strcmp(r.tokens[0], "tubenet_sample") == 0;
    tn_text_close(&r);
    return is_sample;
}

static tn_status expect_tokens(const tn_text_reader *r, int n)
{
    if (r->n_tokens != n)
        return tn_text_error(r, "'%s' expects %d value(s), found %d", r->tokens[0], n - 1, r->n_tokens - 1);
    return TN_OK;
}

static tn_status read_tube(tn_text_reader *r, tn_system *sys, long expected_id)
{
    /* tube ID chirality N1 N2 nodes N [closed] */
    if ((r->n_tokens != 7 && r->n_tokens != 8) || strcmp(r->tokens[2], "chirality") != 0 ||
        strcmp(r->tokens[5], "nodes") != 0 || (r->n_tokens == 8 && strcmp(r->tokens[7], "closed") != 0))
        return tn_text_error(r, "expected 'tube ID chirality N1 N2 nodes N [closed]'");
    const int closed = r->n_tokens == 8;
    long id;
    int n1, n2, n_nodes;
    TN_TRY(tn_text_long(r, 1, "tube id", &id));
    if (id != expected_id) return tn_text_error(r, "tube id %ld out of order, expected %ld", id, expected_id);
    TN_TRY(tn_text_int(r, 3, "chiral index n1", &n1));
    TN_TRY(tn_text_int(r, 4, "chiral index n2", &n2));
    TN_TRY(tn_text_int(r, 6, "node count", &n_nodes));
    if (n_nodes < (closed ? 3 : 2))
        return tn_text_error(r, "tube %ld: node count %d must be >= %d", id, n_nodes, closed ? 3 : 2);
    TN_TRY(tn_text_check_count(r, n_nodes, 20, "nodes")); /* a node line has 10 numbers */
    int type;
    if (tn_tube_type_init(&(tn_tube_type){0}, n1, n2) != TN_OK)
        return tn_text_error(r, "tube %ld: invalid chirality (%d,%d)", id, n1, n2);
    TN_TRY(tn_system_add_type(sys, n1, n2, &type));
    double (*pos)[3] = malloc((size_t)n_nodes * sizeof *pos);
    double (*vel)[3] = malloc((size_t)n_nodes * sizeof *vel);
    int (*image)[3] = malloc((size_t)n_nodes * sizeof *image);
    double *length0 = malloc((size_t)n_nodes * sizeof *length0);
    tn_status st = TN_OK;
    if (!pos || !vel || !image || !length0) st = tn_error(TN_ERR_NOMEM, "cannot allocate tube %ld", id);
    for (int j = 0; st == TN_OK && j < n_nodes; j++) {
        if (!tn_text_next(r)) {
            st = tn_error(TN_ERR_INPUT, "%s:%d: end of file inside tube %ld (node %d of %d)", r->path, r->line_number,
                          id, j + 1, n_nodes);
            break;
        }
        if (r->n_tokens != 10) {
            st = tn_text_error(r, "tube %ld node %d: expected 10 values 'x y z ix iy iz vx vy vz l0', found %d", id, j,
                               r->n_tokens);
            break;
        }
        const char *names[3] = {"x", "y", "z"}, *image_names[3] = {"ix", "iy", "iz"};
        const char *vel_names[3] = {"vx", "vy", "vz"};
        for (int a = 0; a < 3 && st == TN_OK; a++) {
            st = tn_text_double(r, a, names[a], &pos[j][a]);
            if (st == TN_OK) st = tn_text_int(r, 3 + a, image_names[a], &image[j][a]);
            if (st == TN_OK) st = tn_text_double(r, 6 + a, vel_names[a], &vel[j][a]);
        }
        if (st == TN_OK) st = tn_text_double(r, 9, "rest length l0", &length0[j]);
        if (st != TN_OK) break;
        if ((j < n_nodes - 1 || closed) && !(length0[j] > 0.0))
            st = tn_text_error(r, "tube %ld node %d: rest length l0 = %s must be positive", id, j, r->tokens[9]);
        else if ((j < n_nodes - 1 || closed) && !(length0[j] >= 0.01 && length0[j] <= 1e6))
            st = tn_text_error(r, "tube %ld node %d: rest length l0 = %s A is outside 0.01 A .. 100 um", id, j,
                               r->tokens[9]);
        else if (j == n_nodes - 1 && !closed && length0[j] != 0.0)
            st = tn_text_error(r, "tube %ld: the last node has no segment, its l0 must be 0 (found %s)", id,
                               r->tokens[9]);
    }
    if (st == TN_OK) {
        st = tn_system_add_tube_ex(sys, type, n_nodes, (const double(*)[3])pos, (const int(*)[3])image,
                                   (const double(*)[3])vel, length0, closed);
        if (st != TN_OK) st = tn_error(st, "%s:%d: %s", r->path, r->line_number, tn_last_error());
    }
    free(pos);
    free(vel);
    free(image);
    free(length0);
    return st;
}

/* param NAME gbm cc|ss r0 X eps0 X a X gamma X r_star X r_cut X */
static tn_status read_cl_params(tn_text_reader *r, tn_system *sys)
{
    if (r->n_tokens != 16 || strcmp(r->tokens[0], "param") != 0 || strcmp(r->tokens[2], "gbm") != 0)
        return tn_text_error(r, "expected 'param NAME gbm cc|ss r0 X eps0 X a X gamma X r_star X r_cut X'");
    tn_cl_params p = {0};
    if (strcmp(r->tokens[3], "cc") == 0) p.gbm = TN_GBM_CENTER;
    else if (strcmp(r->tokens[3], "ss") == 0) p.gbm = TN_GBM_SURFACE;
    else return tn_text_error(r, "geometric bond model '%s' must be cc or ss", r->tokens[3]);
    const char *names[6] = {"r0", "eps0", "a", "gamma", "r_star", "r_cut"};
    double *fields[6] = {&p.r0, &p.eps0, &p.a, &p.gamma, &p.r_star, &p.r_cut};
    for (int f = 0; f < 6; f++) {
        if (strcmp(r->tokens[4 + 2 * f], names[f]) != 0)
            return tn_text_error(r, "expected '%s' at field %d, found '%s'", names[f], 5 + 2 * f, r->tokens[4 + 2 * f]);
        TN_TRY(tn_text_double(r, 5 + 2 * f, names[f], fields[f]));
    }
    int index;
    tn_status st = tn_crosslinks_add_params(&sys->crosslinks, r->tokens[1], &p, &index);
    return st == TN_OK ? TN_OK : tn_text_error(r, "%s", tn_last_error());
}

/* cl SEG1 T1 SEG2 T2 PARAM BROKEN BREAK_STEP BX BY BZ */
static tn_status read_crosslink(tn_text_reader *r, tn_system *sys)
{
    if (r->n_tokens != 11 || strcmp(r->tokens[0], "cl") != 0)
        return tn_text_error(r, "expected 'cl SEG1 T1 SEG2 T2 PARAM BROKEN BREAK_STEP BX BY BZ'");
    tn_crosslink cl = {0};
    TN_TRY(tn_text_long(r, 1, "segment id", &cl.seg1_gid));
    TN_TRY(tn_text_double(r, 2, "t1", &cl.t1));
    TN_TRY(tn_text_long(r, 3, "segment id", &cl.seg2_gid));
    TN_TRY(tn_text_double(r, 4, "t2", &cl.t2));
    TN_TRY(tn_text_int(r, 5, "parameter index", &cl.param));
    TN_TRY(tn_text_int(r, 6, "broken flag", &cl.broken));
    TN_TRY(tn_text_long(r, 7, "break step", &cl.break_step));
    for (int k = 0; k < 3; k++) TN_TRY(tn_text_double(r, 8 + k, "break position", &cl.break_pos[k]));
    long ids[2] = {cl.seg1_gid, cl.seg2_gid};
    for (int q = 0; q < 2; q++) {
        int i = tn_system_local_index(sys, ids[q]);
        if (i < 0 || sys->next[i] < 0)
            return tn_text_error(r, "cross-link segment %ld is not the first node of a segment", ids[q]);
    }
    if (cl.broken != 0 && cl.broken != 1) return tn_text_error(r, "broken flag '%s' must be 0 or 1", r->tokens[6]);
    tn_status st = tn_crosslinks_add(&sys->crosslinks, &cl);
    return st == TN_OK ? TN_OK : tn_text_error(r, "%s", tn_last_error());
}

static tn_status read_body(tn_text_reader *r, tn_system *sys)
{
    if (!tn_text_next(r) || strcmp(r->tokens[0], "tubenet_sample") != 0)
        return tn_text_error(r, "not a tubenet sample (first line must be 'tubenet_sample %d')", TN_SAMPLE_VERSION);
    long version;
    TN_TRY(expect_tokens(r, 2));
    TN_TRY(tn_text_long(r, 1, "format version", &version));
    if (version != TN_SAMPLE_VERSION)
        return tn_text_error(r, "sample format version %ld is not supported (this tubenet reads %d)", version,
                             TN_SAMPLE_VERSION);
    double lo[3], hi[3];
    int periodic[3];
    int have_lo = 0, have_hi = 0, have_periodic = 0, have_step = 0, have_time = 0;
    long step = 0, n_tubes = -1, tubes_read = 0;
    double time = 0.0;
    while (tn_text_next(r)) {
        const char *key = r->tokens[0];
        if (strcmp(key, "box_lo") == 0 || strcmp(key, "box_hi") == 0) {
            int is_lo = key[4] == 'l';
            if (is_lo ? have_lo : have_hi) return tn_text_error(r, "duplicate '%s'", key);
            TN_TRY(expect_tokens(r, 4));
            for (int a = 0; a < 3; a++) TN_TRY(tn_text_double(r, 1 + a, key, is_lo ? &lo[a] : &hi[a]));
            *(is_lo ? &have_lo : &have_hi) = 1;
        } else if (strcmp(key, "periodic") == 0) {
            if (have_periodic) return tn_text_error(r, "duplicate 'periodic'");
            TN_TRY(expect_tokens(r, 4));
            for (int a = 0; a < 3; a++) {
                TN_TRY(tn_text_int(r, 1 + a, "periodic flag", &periodic[a]));
                if (periodic[a] != 0 && periodic[a] != 1)
                    return tn_text_error(r, "periodic flag '%s' must be 0 or 1", r->tokens[1 + a]);
            }
            have_periodic = 1;
        } else if (strcmp(key, "step") == 0) {
            if (have_step) return tn_text_error(r, "duplicate 'step'");
            TN_TRY(expect_tokens(r, 2));
            TN_TRY(tn_text_long(r, 1, "step", &step));
            if (step < 0 || step > 1000000000000000L) return tn_text_error(r, "step %ld must lie in 0..1e15", step);
            have_step = 1;
        } else if (strcmp(key, "time") == 0) {
            if (have_time) return tn_text_error(r, "duplicate 'time'");
            TN_TRY(expect_tokens(r, 2));
            TN_TRY(tn_text_double(r, 1, "time", &time));
            have_time = 1;
        } else if (strcmp(key, "tubes") == 0) {
            if (n_tubes >= 0) return tn_text_error(r, "duplicate 'tubes'");
            if (!have_lo || !have_hi || !have_periodic)
                return tn_text_error(r, "'box_lo', 'box_hi' and 'periodic' must come before 'tubes'");
            for (int a = 0; a < 3; a++)
                if (!(hi[a] > lo[a]))
                    return tn_text_error(r, "box along %c: box_hi %g must exceed box_lo %g", "xyz"[a], hi[a], lo[a]);
            TN_TRY(expect_tokens(r, 2));
            TN_TRY(tn_text_long(r, 1, "tube count", &n_tubes));
            if (n_tubes < 0) return tn_text_error(r, "tube count %ld must be >= 0", n_tubes);
            tn_box box;
            tn_box_set(&box, lo, hi, periodic);
            if (tn_box_check(&box, "box_lo/box_hi") != TN_OK) return tn_text_error(r, "%s", tn_last_error());
            sys->box = box;
        } else if (strcmp(key, "tube") == 0) {
            if (n_tubes < 0) return tn_text_error(r, "'tube' before 'tubes N'");
            if (tubes_read == n_tubes) return tn_text_error(r, "more tubes than the %ld declared", n_tubes);
            TN_TRY(read_tube(r, sys, tubes_read));
            tubes_read++;
        } else if (strcmp(key, "crosslink_params") == 0 || strcmp(key, "crosslinks") == 0) {
            if (tubes_read != n_tubes || n_tubes < 0)
                return tn_text_error(r, "'%s' must follow all tubes", key);
            TN_TRY(expect_tokens(r, 2));
            long count;
            TN_TRY(tn_text_long(r, 1, "count", &count));
            if (count < 0) return tn_text_error(r, "count %ld must be >= 0", count);
            const int params_section = strcmp(key, "crosslink_params") == 0; /* key dies with the next line */
            for (long m = 0; m < count; m++) {
                if (!tn_text_next(r))
                    return tn_error(TN_ERR_INPUT, "%s:%d: end of file inside '%s' (%ld of %ld)", r->path, r->line_number,
                                    params_section ? "crosslink_params" : "crosslinks", m, count);
                TN_TRY(params_section ? read_cl_params(r, sys) : read_crosslink(r, sys));
            }
            long first, dup = params_section ? -1 : tn_crosslinks_find_duplicate(&sys->crosslinks, &first);
            if (dup >= 0)
                return tn_text_error(r, "cross-link %ld repeats cross-link %ld (same segments, positions and parameters)", dup + 1,
                                     first + 1);
        } else if (strcmp(key, "end") == 0) {
            if (n_tubes < 0) return tn_text_error(r, "'end' before 'tubes N'");
            if (tubes_read != n_tubes)
                return tn_text_error(r, "%ld tube(s) declared but %ld found", n_tubes, tubes_read);
            sys->step = step;
            sys->time = time;
            return TN_OK;
        } else {
            return tn_text_error(r, "unknown key '%s'", key);
        }
    }
    return tn_error(TN_ERR_INPUT, "%s:%d: missing 'end' (file truncated?)", r->path, r->line_number);
}

tn_status tn_sample_read(const char *path, tn_system *sys)
{
    tn_box empty = {0};
    tn_system_init(sys, &empty);
    tn_text_reader r;
    TN_TRY(tn_text_open(&r, path));
    tn_status st = read_body(&r, sys);
    tn_text_close(&r);
    if (st != TN_OK) tn_system_destroy(sys);
    return st;
}

tn_status tn_sample_write(const char *path, const tn_system *sys)
{
    tn_atomic_file f;
    TN_TRY(tn_atomic_open(&f, path));
    FILE *out = f.file;
    const tn_box *b = &sys->box;
    fprintf(out, "tubenet_sample %d\n", TN_SAMPLE_VERSION);
    fprintf(out, "# units: A, ps, A/ps; node columns: x y z ix iy iz vx vy vz l0\n");
    fprintf(out, "box_lo %.17g %.17g %.17g\n", b->lo[0], b->lo[1], b->lo[2]);
    fprintf(out, "box_hi %.17g %.17g %.17g\n", b->hi[0], b->hi[1], b->hi[2]);
    fprintf(out, "periodic %d %d %d\n", b->periodic[0], b->periodic[1], b->periodic[2]);
    fprintf(out, "step %ld\ntime %.17g\n", sys->step, sys->time);
    fprintf(out, "tubes %d\n", sys->n_tubes);
    for (int t = 0; t < sys->n_tubes; t++) {
        const tn_tube *tube = &sys->tubes[t];
        const tn_tube_type *type = &sys->types[tube->type];
        fprintf(out, "tube %d chirality %d %d nodes %d%s\n", t, type->n1, type->n2, tube->n_nodes,
                tube->closed ? " closed" : "");
        for (int j = 0; j < tube->n_nodes; j++) {
            int i = tube->first_node + j;
            fprintf(out, "%.17g %.17g %.17g %d %d %d %.17g %.17g %.17g %.17g\n", sys->pos[i][0], sys->pos[i][1],
                    sys->pos[i][2], sys->image[i][0], sys->image[i][1], sys->image[i][2], sys->vel[i][0],
                    sys->vel[i][1], sys->vel[i][2], sys->length0[i]);
        }
    }
    const tn_crosslink_set *cls = &sys->crosslinks;
    if (cls->n_params > 0 || cls->n > 0) {
        fprintf(out, "# cross-links: segments by the global id of their first node (0-based, file order)\n");
        fprintf(out, "crosslink_params %d\n", cls->n_params);
        for (int i = 0; i < cls->n_params; i++) {
            const tn_cl_params *p = &cls->params[i];
            fprintf(out, "param %s gbm %s r0 %.17g eps0 %.17g a %.17g gamma %.17g r_star %.17g r_cut %.17g\n",
                    cls->names[i], p->gbm == TN_GBM_CENTER ? "cc" : "ss", p->r0, p->eps0, p->a, p->gamma, p->r_star,
                    p->r_cut);
        }
        fprintf(out, "crosslinks %d\n", cls->n);
        for (int m = 0; m < cls->n; m++) {
            const tn_crosslink *cl = &cls->items[m];
            fprintf(out, "cl %ld %.17g %ld %.17g %d %d %ld %.17g %.17g %.17g\n", cl->seg1_gid, cl->t1, cl->seg2_gid, cl->t2,
                    cl->param, cl->broken, cl->break_step, cl->break_pos[0], cl->break_pos[1], cl->break_pos[2]);
        }
    }
    fprintf(out, "end\n");
    return tn_atomic_commit(&f);
}

tn_status tn_sample_copy(const tn_system *in, tn_system *out)
{
    tn_box empty = {0};
    tn_system_init(out, &empty);
    out->box = in->box;
    int max_nodes = 1;
    for (int t = 0; t < in->n_tubes; t++) max_nodes = in->tubes[t].n_nodes > max_nodes ? in->tubes[t].n_nodes : max_nodes;
    double(*pos)[3] = malloc((size_t)max_nodes * sizeof *pos), (*vel)[3] = malloc((size_t)max_nodes * sizeof *vel);
    int(*image)[3] = malloc((size_t)max_nodes * sizeof *image);
    double *length0 = malloc((size_t)max_nodes * sizeof *length0);
    tn_status st = pos && vel && image && length0 ? TN_OK : tn_error(TN_ERR_NOMEM, "sample copy");
    for (int t = 0; st == TN_OK && t < in->n_tubes; t++) { /* tube by tube, nodes in order k, as the file holds them */
        const tn_tube *tube = &in->tubes[t];
        const tn_tube_type *tt = &in->types[tube->type];
        int type;
        st = tn_system_add_type(out, tt->n1, tt->n2, &type);
        for (int j = 0; st == TN_OK && j < tube->n_nodes; j++) {
            const int i = tube->first_node + j;
            memcpy(pos[j], in->pos[i], sizeof pos[j]), memcpy(vel[j], in->vel[i], sizeof vel[j]);
            memcpy(image[j], in->image[i], sizeof image[j]);
            length0[j] = in->length0[i];
        }
        if (st == TN_OK)
            st = tn_system_add_tube_ex(out, type, tube->n_nodes, (const double(*)[3])pos, (const int(*)[3])image,
                                       (const double(*)[3])vel, length0, tube->closed);
    }
    free(pos), free(vel), free(image), free(length0);
    const tn_crosslink_set *cls = &in->crosslinks;
    for (int p = 0; st == TN_OK && p < cls->n_params; p++) {
        int index;
        st = tn_crosslinks_add_params(&out->crosslinks, cls->names[p], &cls->params[p], &index);
    }
    for (int m = 0; st == TN_OK && m < cls->n; m++) { /* segments named by the global id of the same local node */
        tn_crosslink cl = cls->items[m];
        int a = tn_system_local_index(in, cl.seg1_gid), b = tn_system_local_index(in, cl.seg2_gid);
        if (a < 0 || b < 0) st = tn_error(TN_ERR_STATE, "sample copy: cross-link %d names a node not in the system", m);
        else cl.seg1_gid = out->gid[a], cl.seg2_gid = out->gid[b], st = tn_crosslinks_add(&out->crosslinks, &cl);
    }
    out->step = in->step, out->time = in->time;
    if (st != TN_OK) tn_system_destroy(out);
    return st;
}
