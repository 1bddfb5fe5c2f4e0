#include "io/tpm_cache.h"
#include "core/error.h"
#include "core/util.h"
#include "io/atomic_file.h"
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* Version 2 adds the A(h) knot values after u_s; a version-1 file is rebuilt. */
static const char TPM_MAGIC[8] = {'T', 'N', 'T', 'P', 'M', '\n', '\0', '2'};

/* Parameters as a padding-free record: what the cache key and the file header hold. */
typedef struct {
    double d[6];
    int32_t n[4];
} packed_params;

static packed_params pack_params(const tn_tpm_params *p)
{
    packed_params k = {{p->radius, p->eps_lj, p->sigma, p->r_cut0, p->r_cut, p->n_sigma},
                       {p->n_angles, p->n_h, p->n_x, 3 /* quadrature scheme: GL3 per x interval */}};
    return k;
}

static uint64_t params_hash(const tn_tpm_params *p)
{
    uint64_t h = TN_FNV1A_INIT;
    packed_params k = pack_params(p);
    tn_fnv1a(&h, &k, sizeof k);
    return h;
}

static void cache_file_name(const tn_tpm_params *p, const char *dir, char *out, size_t n)
{
    snprintf(out, n, "%s/tpm_R%.5f_%016llx_v%c.table", dir, p->radius, (unsigned long long)params_hash(p), TPM_MAGIC[7]);
}

const char *tn_tpm_cache_default_dir(char *buffer, size_t size)
{
    const char *env = getenv("TUBENET_CACHE_DIR");
    if (env && *env) {
        snprintf(buffer, size, "%s", env);
        return buffer;
    }
    const char *home = getenv("HOME");
    if (!home || !*home) return NULL;
    snprintf(buffer, size, "%s/.cache/tubenet", home);
    return buffer;
}

static void make_dirs(const char *dir)
{
    char path[1024];
    snprintf(path, sizeof path, "%s", dir);
    for (char *c = path + 1; *c; c++)
        if (*c == '/') {
            *c = '\0';
            mkdir(path, 0755);
            *c = '/';
        }
    mkdir(path, 0755);
}

/* Returns TN_OK only for a file with exactly these parameters and a valid checksum. */
static tn_status cache_read(const char *path, const tn_tpm_params *p, tn_tpm_table *t)
{
    FILE *f = fopen(path, "rb");
    if (!f) return TN_ERR_IO;
    char magic[8];
    packed_params stored, wanted = pack_params(p);
    enum { MAX_A_KNOTS = sizeof t->a_knot_value / sizeof t->a_knot_value[0] };
    double numbers[4], a_values[MAX_A_KNOTS];
    int32_t n_a = 0;
    uint64_t hash = TN_FNV1A_INIT, checksum;
    size_t n_inf = (size_t)p->n_h + 1, n_semi = n_inf * ((size_t)p->n_x + 1);
    double *u_inf = malloc(n_inf * sizeof *u_inf), *u_semi = malloc(n_semi * sizeof *u_semi);
    tn_status st = TN_ERR_CORRUPT;
    if (u_inf && u_semi && fread(magic, 1, 8, f) == 8 && memcmp(magic, TPM_MAGIC, 8) == 0 &&
        fread(&stored, sizeof stored, 1, f) == 1 && memcmp(&stored, &wanted, sizeof stored) == 0 &&
        fread(numbers, sizeof numbers, 1, f) == 1 && fread(u_inf, sizeof *u_inf, n_inf, f) == n_inf &&
        fread(u_semi, sizeof *u_semi, n_semi, f) == n_semi && fread(&n_a, sizeof n_a, 1, f) == 1 && n_a > 0 &&
        n_a <= MAX_A_KNOTS && fread(a_values, sizeof *a_values, (size_t)n_a, f) == (size_t)n_a &&
        fread(&checksum, sizeof checksum, 1, f) == 1) {
        tn_fnv1a(&hash, magic, 8);
        tn_fnv1a(&hash, &stored, sizeof stored);
        tn_fnv1a(&hash, numbers, sizeof numbers);
        tn_fnv1a(&hash, u_inf, n_inf * sizeof *u_inf);
        tn_fnv1a(&hash, u_semi, n_semi * sizeof *u_semi);
        tn_fnv1a(&hash, &n_a, sizeof n_a);
        tn_fnv1a(&hash, a_values, (size_t)n_a * sizeof *a_values);
        char extra;
        if (hash == checksum && fread(&extra, 1, 1, f) == 0) st = TN_OK;
    }
    fclose(f);
    if (st == TN_OK) st = tn_tpm_table_assemble(p, u_inf, u_semi, numbers, a_values, n_a, t);
    free(u_inf);
    free(u_semi);
    return st;
}

static tn_status cache_write(const char *path, const tn_tpm_table *t)
{
    size_t n_semi = (size_t)t->u_semi.nx * t->u_semi.ny;
    double *u_semi = malloc(n_semi * sizeof *u_semi);
    if (!u_semi) return tn_error(TN_ERR_NOMEM, "table cache: %zu values", n_semi);
    tn_bicubic_values(&t->u_semi, u_semi);
    tn_atomic_file f;
    tn_status st = tn_atomic_open(&f, path);
    if (st != TN_OK) {
        free(u_semi);
        return st;
    }
    packed_params key = pack_params(&t->params);
    double numbers[4] = {t->h_eq, t->well_depth, t->zero_gap, t->stiffness};
    uint64_t hash = TN_FNV1A_INIT;
    tn_fnv1a(&hash, TPM_MAGIC, 8);
    tn_fnv1a(&hash, &key, sizeof key);
    tn_fnv1a(&hash, numbers, sizeof numbers);
    tn_fnv1a(&hash, t->u_inf.f, (size_t)t->u_inf.n * sizeof(double));
    tn_fnv1a(&hash, u_semi, n_semi * sizeof(double));
    int32_t n_a = t->n_a_knots;
    tn_fnv1a(&hash, &n_a, sizeof n_a);
    tn_fnv1a(&hash, t->a_knot_value, (size_t)n_a * sizeof(double));
    fwrite(TPM_MAGIC, 1, 8, f.file);
    fwrite(&key, sizeof key, 1, f.file);
    fwrite(numbers, sizeof numbers, 1, f.file);
    fwrite(t->u_inf.f, sizeof(double), (size_t)t->u_inf.n, f.file);
    fwrite(u_semi, sizeof(double), n_semi, f.file);
    fwrite(&n_a, sizeof n_a, 1, f.file);
    fwrite(t->a_knot_value, sizeof(double), (size_t)n_a, f.file);
    fwrite(&hash, sizeof hash, 1, f.file);
    free(u_semi);
    return tn_atomic_commit(&f);
}

tn_status tn_tpm_cache_load_or_build(const tn_tpm_params *p, const char *cache_dir, tn_tpm_table *t,
                                     int *from_cache, char *cache_path, size_t cache_path_size)
{
    char path[1024] = "";
    if (from_cache) *from_cache = 0;
    if (cache_dir && *cache_dir) {
        cache_file_name(p, cache_dir, path, sizeof path);
        if (cache_read(path, p, t) == TN_OK) {
            if (from_cache) *from_cache = 1;
            if (cache_path) snprintf(cache_path, cache_path_size, "%s", path);
            return TN_OK;
        }
    }
    TN_TRY(tn_tpm_table_build(p, t));
    if (path[0]) {
        make_dirs(cache_dir);
        if (cache_write(path, t) != TN_OK) path[0] = '\0'; /* the tables are in memory */
    }
    if (cache_path) snprintf(cache_path, cache_path_size, "%s", path);
    return TN_OK;
}
