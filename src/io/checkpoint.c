#include "io/checkpoint.h"
#include <math.h>
#include "core/constants.h"
#include "core/error.h"
#include "core/util.h"
#include "io/atomic_file.h"
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <stdint.h>
#include <sys/stat.h>

static const char CHECKPOINT_MAGIC[8] = {'T', 'N', 'C', 'K', 'P', 'T', '\n', '\0'};
enum { CHECKPOINT_VERSION = 4 }; /* 2: cross-links, 3: closed tubes, 4: extra state */

typedef struct {
    FILE *file;
    uint64_t hash;
    int failed;
    int64_t size;   /* file size [bytes] (reading): no declared count may need more than the file holds */
} binary_stream;

static void put(binary_stream *s, const void *data, size_t n)
{
    if (s->failed) return;
    if (n && fwrite(data, 1, n, s->file) != n) s->failed = 1;
    tn_fnv1a(&s->hash, data, n);
}

static int get(binary_stream *s, void *data, size_t n)
{
    if (s->failed) return 0;
    if (n && fread(data, 1, n, s->file) != n) {
        s->failed = 1;
        return 0;
    }
    tn_fnv1a(&s->hash, data, n);
    return 1;
}

tn_status tn_checkpoint_write(const char *path, const tn_system *sys, const tn_checkpoint_meta *meta)
{
    tn_atomic_file f;
    TN_TRY(tn_atomic_open(&f, path));
    binary_stream s = {f.file, TN_FNV1A_INIT, 0, 0};
    uint32_t version = CHECKPOINT_VERSION, endian = 0x01020304u;
    put(&s, CHECKPOINT_MAGIC, sizeof CHECKPOINT_MAGIC);
    put(&s, &version, sizeof version);
    put(&s, &endian, sizeof endian);
    int64_t step = sys->step, n_types = sys->n_types, n_tubes = sys->n_tubes, n_nodes = sys->n_nodes;
    int32_t forces_valid = meta->forces_valid;
    put(&s, &step, sizeof step);
    put(&s, &sys->time, sizeof sys->time);
    put(&s, &meta->seed, sizeof meta->seed);
    put(&s, &forces_valid, sizeof forces_valid);
    put(&s, sys->box.lo, sizeof sys->box.lo);
    put(&s, sys->box.hi, sizeof sys->box.hi);
    put(&s, sys->box.periodic, sizeof sys->box.periodic);
    put(&s, &n_types, sizeof n_types);
    for (int t = 0; t < sys->n_types; t++) {
        int32_t chirality[2] = {sys->types[t].n1, sys->types[t].n2};
        put(&s, chirality, sizeof chirality);
    }
    put(&s, &n_tubes, sizeof n_tubes);
    for (int t = 0; t < sys->n_tubes; t++) {
        int32_t tube[3] = {sys->tubes[t].type, sys->tubes[t].n_nodes, sys->tubes[t].closed};
        put(&s, tube, sizeof tube);
    }
    put(&s, &n_nodes, sizeof n_nodes);
    size_t n = (size_t)sys->n_nodes;
    put(&s, sys->pos, n * sizeof *sys->pos);
    put(&s, sys->vel, n * sizeof *sys->vel);
    put(&s, sys->force, n * sizeof *sys->force);
    put(&s, sys->image, n * sizeof *sys->image);
    put(&s, sys->mass, n * sizeof *sys->mass);
    put(&s, sys->length0, n * sizeof *sys->length0);
    put(&s, sys->buckled, n * sizeof *sys->buckled);
    const tn_crosslink_set *cls = &sys->crosslinks;
    int32_t cl_counts[2] = {cls->n_params, cls->n};
    put(&s, cl_counts, sizeof cl_counts);
    put(&s, cls->params, (size_t)cls->n_params * sizeof *cls->params);
    put(&s, cls->names, (size_t)cls->n_params * sizeof cls->names[0]);
    put(&s, cls->items, (size_t)cls->n * sizeof *cls->items);
    uint64_t extra_size = meta->extra ? meta->extra_size : 0;
    put(&s, &extra_size, sizeof extra_size);
    if (extra_size) put(&s, meta->extra, (size_t)extra_size);
    uint64_t checksum = s.hash;
    put(&s, &checksum, sizeof checksum);
    if (s.failed) {
        tn_atomic_abort(&f);
        return tn_error(TN_ERR_IO, "%s: write failed: %s", path, strerror(errno));
    }
    return tn_atomic_commit(&f);
}

static tn_status corrupt(const char *path, const char *what)
{
    return tn_error(TN_ERR_CORRUPT, "%s: not a valid tubenet checkpoint (%s)", path, what);
}

/* The contents of a checkpoint whose checksum matched, validated like a sample (a checksum only proves
 * that the file is what was written, not that what was written is a state to continue from). */
static tn_status validate_state(const char *path, const tn_system *sys, int64_t step, int32_t forces_valid)
{
    char what[1100];
    snprintf(what, sizeof what, "%s (checkpoint)", path);
    TN_TRY(tn_box_check(&sys->box, what));
    for (int a = 0; a < 3; a++)
        if (sys->box.periodic[a] != 0 && sys->box.periodic[a] != 1)
            return tn_error(TN_ERR_CORRUPT, "%s: periodic flag %d along %c", what, sys->box.periodic[a], "xyz"[a]);
    if (step < 0 || step > 1000000000000000L || !isfinite(sys->time) || (forces_valid != 0 && forces_valid != 1))
        return tn_error(TN_ERR_CORRUPT, "%s: step %lld, time %g ps or force flag %d out of range", what, (long long)step,
                        sys->time, forces_valid);
    for (int i = 0; i < sys->n_nodes; i++) {
        for (int a = 0; a < 3; a++) {
            const double x = sys->pos[i][a], v = sys->vel[i][a], f = sys->force[i][a];
            if (!isfinite(x) || fabs(x) > TN_MAX_COORDINATE || !isfinite(v) || fabs(v) > TN_MAX_VELOCITY || !isfinite(f) ||
                sys->image[i][a] > 1000000000 || sys->image[i][a] < -1000000000)
                return tn_error(TN_ERR_CORRUPT, "%s: node %ld (tube %d): position %g A, velocity %g A/ps, force %g eV/A or "
                                                "image %d along %c out of range",
                                what, sys->gid[i], sys->tube[i], x, v, f, sys->image[i][a], "xyz"[a]);
        }
        if (!(sys->mass[i] > 0.0 && isfinite(sys->mass[i])) || sys->buckled[i] > 1)
            return tn_error(TN_ERR_CORRUPT, "%s: node %ld: mass %g amu or buckling flag %d invalid", what, sys->gid[i],
                            sys->mass[i], sys->buckled[i]);
        const int has_segment = sys->next[i] >= 0;
        if (has_segment ? !(sys->length0[i] >= 0.01 && sys->length0[i] <= 1e6) : sys->length0[i] != 0.0)
            return tn_error(TN_ERR_CORRUPT, "%s: node %ld: rest length %g A invalid", what, sys->gid[i], sys->length0[i]);
    }
    const tn_crosslink_set *cls = &sys->crosslinks;
    tn_crosslink_set check;
    memset(&check, 0, sizeof check);
    for (int m = 0; m < cls->n_params; m++) {
        int index;
        if (!memchr(cls->names[m], '\0', sizeof cls->names[m]) ||
            (cls->params[m].gbm != TN_GBM_CENTER && cls->params[m].gbm != TN_GBM_SURFACE) ||
            tn_crosslinks_add_params(&check, cls->names[m], &cls->params[m], &index) != TN_OK)
            return tn_error(TN_ERR_CORRUPT, "%s: cross-link parameter set %d invalid (%s)", what, m,
                            memchr(cls->names[m], '\0', sizeof cls->names[m]) ? tn_last_error() : "unterminated name");
    }
    for (int m = 0; m < cls->n; m++) {
        const tn_crosslink *cl = &cls->items[m];
        if ((cl->broken != 0 && cl->broken != 1) || tn_system_local_index(sys, cl->seg1_gid) < 0 ||
            tn_system_local_index(sys, cl->seg2_gid) < 0)
            return tn_error(TN_ERR_CORRUPT, "%s: cross-link %d: broken flag %d or segments %ld, %ld invalid", what, m,
                            cl->broken, cl->seg1_gid, cl->seg2_gid);
    }
    return TN_OK;
}

static tn_status read_body(binary_stream *s, const char *path, tn_system *sys, tn_checkpoint_meta *meta)
{
    char magic[8];
    uint32_t version, endian;
    if (!get(s, magic, sizeof magic) || memcmp(magic, CHECKPOINT_MAGIC, sizeof magic) != 0)
        return corrupt(path, "bad magic");
    if (!get(s, &version, sizeof version) || !get(s, &endian, sizeof endian)) return corrupt(path, "truncated header");
    if (endian != 0x01020304u) return corrupt(path, "written on a machine of other byte order");
    if (version != CHECKPOINT_VERSION && version != 3)
        return tn_error(TN_ERR_CORRUPT, "%s: checkpoint version %u is not supported (expected 3 or %d)", path, version,
                        CHECKPOINT_VERSION);
    int64_t step, n_types, n_tubes, n_nodes;
    int32_t forces_valid;
    tn_box box;
    if (!get(s, &step, sizeof step) || !get(s, &sys->time, sizeof sys->time) || !get(s, &meta->seed, sizeof meta->seed) ||
        !get(s, &forces_valid, sizeof forces_valid) || !get(s, box.lo, sizeof box.lo) || !get(s, box.hi, sizeof box.hi) ||
        !get(s, box.periodic, sizeof box.periodic) || !get(s, &n_types, sizeof n_types))
        return corrupt(path, "truncated header");
    tn_box_set(&sys->box, box.lo, box.hi, box.periodic);
    if (n_types < 0 || n_types > 1024) return corrupt(path, "bad type count");
    int *type_map = malloc((size_t)(n_types ? n_types : 1) * sizeof *type_map);
    if (!type_map) return tn_error(TN_ERR_NOMEM, "checkpoint type map");
    for (int t = 0; t < n_types; t++) {
        int32_t chirality[2];
        if (!get(s, chirality, sizeof chirality) || tn_system_add_type(sys, chirality[0], chirality[1], &type_map[t]) != TN_OK) {
            free(type_map);
            return corrupt(path, "bad tube type");
        }
    }
    if (!get(s, &n_tubes, sizeof n_tubes) || n_tubes < 0 || n_tubes > (1L << 30) || n_tubes * 12 > s->size) {
        free(type_map);
        return corrupt(path, "bad tube count");
    }
    int32_t (*tubes)[3] = malloc((size_t)(n_tubes ? n_tubes : 1) * sizeof *tubes);
    if (!tubes) {
        free(type_map);
        return tn_error(TN_ERR_NOMEM, "checkpoint tube table");
    }
    int64_t total = 0;
    int ok = get(s, tubes, (size_t)n_tubes * sizeof *tubes);
    for (int t = 0; ok && t < n_tubes; t++) {
        ok = tubes[t][0] >= 0 && tubes[t][0] < n_types && tubes[t][1] >= 2 && (tubes[t][2] == 0 || tubes[t][2] == 1);
        total += tubes[t][1];
    }
    ok = ok && get(s, &n_nodes, sizeof n_nodes) && n_nodes == total && n_nodes < (1L << 31) && n_nodes * 100 <= s->size;
    tn_status st = ok ? TN_OK : corrupt(path, "inconsistent tube table");
    /* Build the topology with temporary zero geometry, then overwrite the per-node state. */
    double (*zeros)[3] = NULL;
    double *unit = NULL;
    int max_nodes = 2;
    for (int t = 0; st == TN_OK && t < n_tubes; t++)
        if (tubes[t][1] > max_nodes) max_nodes = tubes[t][1];
    if (st == TN_OK) {
        zeros = calloc((size_t)max_nodes, sizeof *zeros);
        unit = malloc((size_t)max_nodes * sizeof *unit);
        if (!zeros || !unit) st = tn_error(TN_ERR_NOMEM, "checkpoint scratch");
        for (int j = 0; unit && j < max_nodes; j++) unit[j] = 1.0;
    }
    for (int t = 0; st == TN_OK && t < n_tubes; t++)
        st = tn_system_add_tube_ex(sys, type_map[tubes[t][0]], tubes[t][1], (const double(*)[3])zeros, NULL, NULL, unit,
                                   tubes[t][2]);
    free(zeros);
    free(unit);
    free(tubes);
    free(type_map);
    TN_TRY(st);
    size_t n = (size_t)n_nodes;
    if (!get(s, sys->pos, n * sizeof *sys->pos) || !get(s, sys->vel, n * sizeof *sys->vel) ||
        !get(s, sys->force, n * sizeof *sys->force) || !get(s, sys->image, n * sizeof *sys->image) ||
        !get(s, sys->mass, n * sizeof *sys->mass) || !get(s, sys->length0, n * sizeof *sys->length0) ||
        !get(s, sys->buckled, n * sizeof *sys->buckled))
        return corrupt(path, "truncated node data");
    int32_t cl_counts[2];
    if (!get(s, cl_counts, sizeof cl_counts) || cl_counts[0] < 0 || cl_counts[0] > TN_CL_MAX_PARAMS || cl_counts[1] < 0 ||
        (int64_t)cl_counts[1] * (int64_t)sizeof(tn_crosslink) > s->size)
        return corrupt(path, "bad cross-link table");
    tn_crosslink_set *cls = &sys->crosslinks;
    cls->n_params = cl_counts[0];
    if (!get(s, cls->params, (size_t)cls->n_params * sizeof *cls->params) ||
        !get(s, cls->names, (size_t)cls->n_params * sizeof cls->names[0]))
        return corrupt(path, "truncated cross-link parameters");
    for (int m = 0; m < cl_counts[1]; m++) {
        tn_crosslink cl;
        if (!get(s, &cl, sizeof cl)) return corrupt(path, "truncated cross-links");
        if (tn_crosslinks_add(cls, &cl) != TN_OK) return corrupt(path, "invalid cross-link");
    }
    meta->extra_out = NULL, meta->extra_size = 0;
    if (version >= 4) {
        uint64_t extra_size;
        if (!get(s, &extra_size, sizeof extra_size) || extra_size > (uint64_t)s->size) return corrupt(path, "bad extra state");
        if (extra_size) {
            if (!(meta->extra_out = malloc((size_t)extra_size))) return tn_error(TN_ERR_NOMEM, "checkpoint extra state");
            meta->extra_size = (size_t)extra_size;
            if (!get(s, meta->extra_out, (size_t)extra_size)) {
                free(meta->extra_out), meta->extra_out = NULL;
                return corrupt(path, "truncated extra state");
            }
        }
    }
    uint64_t expected = s->hash, stored = 0;
    int have = get(s, &stored, sizeof stored);
    char trailing;
    if (!have || stored != expected || fread(&trailing, 1, 1, s->file) == 1) {
        free(meta->extra_out), meta->extra_out = NULL, meta->extra_size = 0;
        return corrupt(path, !have ? "missing checksum" : stored != expected ? "checksum mismatch" : "trailing data");
    }
    tn_status valid = validate_state(path, sys, step, forces_valid);
    if (valid != TN_OK) {
        free(meta->extra_out), meta->extra_out = NULL, meta->extra_size = 0;
        return valid;
    }
    sys->step = step;
    meta->forces_valid = forces_valid;
    return TN_OK;
}

tn_status tn_checkpoint_read(const char *path, tn_system *sys, tn_checkpoint_meta *meta)
{
    tn_box empty = {0};
    tn_system_init(sys, &empty);
    FILE *file = fopen(path, "rb");
    if (!file) return tn_error(TN_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    struct stat sb;
    binary_stream s = {file, TN_FNV1A_INIT, 0, fstat(fileno(file), &sb) == 0 ? (int64_t)sb.st_size : INT64_MAX};
    tn_status st = read_body(&s, path, sys, meta);
    fclose(file);
    if (st != TN_OK) tn_system_destroy(sys);
    return st;
}
