/* Seeded mutation fuzzing of every file reader (issue 15): samples, LAMMPS data files, checkpoints
 * (also with the checksum restamped, so the content checks are reached) and scaling CSVs. Each
 * iteration mutates a valid seed file (byte flips, deleted or duplicated lines, a number replaced by an
 * extreme value, truncation, inserted garbage), writes it and reads it back. A reader must return
 * TN_OK or an error with a message, never crash or hang (run under ASan/UBSan: make test-asan,
 * make fuzz), and a file it accepts must give a system that passes the model's own checks.
 * Usage: fuzz_readers SEED_DIR ITERATIONS [SECONDS] [RNG_SEED]; FUZZ_VERBOSE=1 prints every outcome,
 * FUZZ_KEEP=DIR keeps every mutated file there (to replay a failure: same RNG_SEED and ITERATIONS). */
#include "analysis/scaling.h"
#include "core/constants.h"
#include "core/error.h"
#include "core/util.h"
#include "io/checkpoint.h"
#include "io/lammps.h"
#include "io/sample.h"
#include "tn_test.h"
#include <stdint.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static uint64_t rng_state = 0x9e3779b97f4a7c15ULL;
static uint64_t next_random(void) /* xorshift64* */
{
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return rng_state * 0x2545F4914F6CDD1DULL;
}
static size_t below(size_t n) { return n ? (size_t)(next_random() % n) : 0; }

typedef struct {
    unsigned char *data;
    size_t n, cap;
} buffer;

static void reserve(buffer *b, size_t n)
{
    if (n <= b->cap) return;
    b->cap = 2 * n + 64;
    b->data = realloc(b->data, b->cap);
    if (!b->data) exit(2);
}

static buffer load(const char *path)
{
    buffer b = {0};
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "fuzz_readers: cannot read %s\n", path);
        exit(2);
    }
    unsigned char chunk[4096];
    size_t got;
    while ((got = fread(chunk, 1, sizeof chunk, f)) > 0) {
        reserve(&b, b.n + got);
        memcpy(b.data + b.n, chunk, got);
        b.n += got;
    }
    fclose(f);
    return b;
}

/* Start and length of a random line. */
static void random_line(const buffer *b, size_t *start, size_t *len)
{
    size_t p = below(b->n);
    while (p > 0 && b->data[p - 1] != '\n') p--;
    size_t e = p;
    while (e < b->n && b->data[e] != '\n') e++;
    *start = p, *len = e < b->n ? e - p + 1 : e - p;
}

static void splice(buffer *b, size_t at, size_t remove, const void *insert, size_t n)
{
    if (at > b->n) at = b->n;
    if (remove > b->n - at) remove = b->n - at;
    reserve(b, b->n - remove + n);
    memmove(b->data + at + n, b->data + at + remove, b->n - at - remove);
    memcpy(b->data + at, insert, n);
    b->n = b->n - remove + n;
}

static const char *const extremes[] = {"1e308", "-1e308", "nan", "inf", "-inf", "0", "-1", "2147483648",
                                       "9223372036854775807", "-9223372036854775808", "1e-320", "3.5", "99999999999"};

static void mutate(buffer *b, int text)
{
    const int rounds = 1 + (int)below(3);
    for (int r = 0; r < rounds && b->n > 0; r++) {
        size_t start, len;
        switch (below(text ? 7 : 3)) {
        case 0: b->data[below(b->n)] = (unsigned char)below(256); break;            /* a byte */
        case 1: b->n = below(b->n); break;                                          /* truncated */
        case 2: {                                                                  /* garbage inserted */
            unsigned char junk[16];
            for (int k = 0; k < 16; k++) junk[k] = (unsigned char)below(256);
            splice(b, below(b->n), 0, junk, 1 + below(16));
            break;
        }
        case 3: random_line(b, &start, &len), splice(b, start, len, "", 0); break; /* a line deleted */
        case 4: {                                                                  /* a line duplicated */
            random_line(b, &start, &len);
            unsigned char *copy = malloc(len + 1);
            memcpy(copy, b->data + start, len);
            splice(b, start, 0, copy, len);
            free(copy);
            break;
        }
        default: { /* a number (a run of digits, signs, dots, e) replaced by an extreme value */
            size_t p = below(b->n), e;
            while (p < b->n && !(b->data[p] >= '0' && b->data[p] <= '9')) p++;
            while (p > 0 && strchr("0123456789.-+eE", b->data[p - 1])) p--;
            for (e = p; e < b->n && strchr("0123456789.-+eE", b->data[e]); e++) {}
            const char *v = extremes[below(sizeof extremes / sizeof *extremes)];
            splice(b, p, e - p, v, strlen(v));
            break;
        }
        }
    }
}

static void write_file(const char *path, const buffer *b)
{
    FILE *f = fopen(path, "wb");
    if (!f || (b->n && fwrite(b->data, 1, b->n, f) != b->n) || fclose(f) != 0) {
        fprintf(stderr, "fuzz_readers: cannot write %s\n", path);
        exit(2);
    }
}

/* What the model requires of any system a reader returns. */
static void check_accepted(const tn_system *sys, const char *what)
{
    CHECK(tn_box_check(&sys->box, what) == TN_OK, "%s: accepted a bad box: %s", what, tn_last_error());
    for (int i = 0; i < sys->n_nodes; i++)
        for (int a = 0; a < 3; a++)
            if (!(isfinite(sys->pos[i][a]) && fabs(sys->pos[i][a]) <= TN_MAX_COORDINATE && isfinite(sys->vel[i][a]) &&
                  sys->mass[i] > 0 && isfinite(sys->mass[i]))) {
                CHECK(0, "%s: accepted node %d with position %g, velocity %g, mass %g", what, i, sys->pos[i][a],
                      sys->vel[i][a], sys->mass[i]);
                return;
            }
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: fuzz_readers SEED_DIR ITERATIONS [SECONDS] [RNG_SEED]\n");
        return 2;
    }
    const char *dir = argv[1];
    const long iterations = atol(argv[2]);
    const double seconds = argc > 3 ? atof(argv[3]) : 1e9;
    if (argc > 4) { /* splitmix64 of the seed: never the all-zero state of xorshift */
        uint64_t z = strtoull(argv[4], NULL, 10) + 0x9E3779B97F4A7C15ULL;
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
        rng_state = (z ^ (z >> 31)) | 1;
    }
    char work[] = "/tmp/tubenet_fuzz_XXXXXX", path[1200], seed_path[1200];
    if (!mkdtemp(work)) return 2;
    /* seed corpus: a sample with CLs-free tubes, its data file and checkpoint, a scaling CSV */
    snprintf(seed_path, sizeof seed_path, "%s/small.sample", dir);
    tn_system sys;
    REQUIRE_OK(tn_sample_read(seed_path, &sys));
    char data_path[1200], ckpt_path[1200], csv_path[1200], dump_path[1200];
    snprintf(data_path, sizeof data_path, "%s/seed.data", work);
    snprintf(dump_path, sizeof dump_path, "%s/seed.dump", work);
    snprintf(ckpt_path, sizeof ckpt_path, "%s/seed.ckpt", work);
    snprintf(csv_path, sizeof csv_path, "%s/all_same.csv", dir);
    REQUIRE_OK(tn_lammps_data_write(data_path, &sys));
    tn_checkpoint_meta meta = {.seed = 3, .forces_valid = 0};
    REQUIRE_OK(tn_checkpoint_write(ckpt_path, &sys, &meta));
    FILE *dump = fopen(dump_path, "w");
    REQUIRE_OK(tn_lammps_dump_frame(dump, &sys)); /* two frames */
    REQUIRE_OK(tn_lammps_dump_frame(dump, &sys));
    fclose(dump);
    tn_system_destroy(&sys);
    buffer seeds[5] = {load(seed_path), load(data_path), load(ckpt_path), load(csv_path), load(dump_path)};
    const char *names[5] = {"sample", "data file", "checkpoint", "scaling CSV", "dump frame"};
    long accepted[5] = {0}, refused[5] = {0};
    const clock_t t0 = clock();
    long it = 0;
    buffer b = {0};
    for (; it < iterations && (double)(clock() - t0) / CLOCKS_PER_SEC < seconds; it++) {
        const int kind = (int)(it % 6 == 5 ? 2 : it % 6); /* checkpoints twice: raw and restamped */
        const int restamp = kind == 2 && it % 6 == 5;
        reserve(&b, seeds[kind].n);
        memcpy(b.data, seeds[kind].data, seeds[kind].n);
        b.n = seeds[kind].n;
        mutate(&b, kind != 2);
        if (restamp && b.n > 8) { /* a valid checksum over mutated content: the content checks must hold */
            uint64_t h = TN_FNV1A_INIT;
            tn_fnv1a(&h, b.data, b.n - 8);
            memcpy(b.data + b.n - 8, &h, 8);
        }
        snprintf(path, sizeof path, "%s/case", work);
        write_file(path, &b);
        if (getenv("FUZZ_KEEP")) {
            char keep[1300];
            snprintf(keep, sizeof keep, "%s/case%ld", getenv("FUZZ_KEEP"), it);
            write_file(keep, &b);
        }
        tn_status st;
        tn_error_clear();
        if (kind == 3) {
            tn_scaling_point *pts = NULL;
            int n = 0, skipped = 0;
            st = tn_scaling_read_csv(path, &pts, &n, &skipped);
            if (st == TN_OK) {
                for (int i = 0; i < n; i++)
                    CHECK(isfinite(pts[i].modulus) && isfinite(pts[i].strength) && pts[i].length > 0 && pts[i].density > 0,
                          "scaling CSV: accepted row %d (L %g, n %g, E %g, S %g)", i, pts[i].length, pts[i].density,
                          pts[i].modulus, pts[i].strength);
                tn_scaling_point *fit_pts = pts;
                tn_scaling_result res[TN_LAW_COUNT];
                if (n > 0) tn_scaling_fit(fit_pts, n, res); /* the fit of whatever was accepted must not crash */
            }
            free(pts);
        } else {
            tn_system s;
            if (kind == 0) st = tn_sample_read(path, &s);
            else if (kind == 4) { /* the last frame onto the seed sample */
                REQUIRE_OK(tn_sample_read(seed_path, &s));
                st = tn_lammps_dump_read(path, (long)(it % 3) - 1, &s, NULL);
            } else if (kind == 1) {
                tn_lammps_read_options o = {.n1 = 10, .n2 = 10, .periodic = {1, 1, 0}};
                st = tn_lammps_data_read(path, &o, &s);
            } else {
                tn_checkpoint_meta m;
                st = tn_checkpoint_read(path, &s, &m);
                if (st == TN_OK) free(m.extra_out);
            }
            if (st == TN_OK) check_accepted(&s, names[kind]);
            tn_system_destroy(&s);
        }
        if (getenv("FUZZ_VERBOSE")) fprintf(stderr, "%ld %s: %s\n", it, names[kind], st == TN_OK ? "ok" : tn_last_error());
        if (st == TN_OK) accepted[kind]++;
        else {
            refused[kind]++;
            CHECK(tn_last_error()[0] != '\0', "%s: refused without a message (status %d)", names[kind], st);
        }
    }
    printf("  %ld mutated files in %.1f s:", it, (double)(clock() - t0) / CLOCKS_PER_SEC);
    for (int k = 0; k < 5; k++) printf(" %s %ld accepted / %ld refused;", names[k], accepted[k], refused[k]);
    printf("\n");
    CHECK(it > 0, "no iteration ran");
    for (int k = 0; k < 5; k++) free(seeds[k].data);
    free(b.data);
    snprintf(path, sizeof path, "rm -rf %s", work);
    if (system(path) != 0) fprintf(stderr, "fuzz_readers: could not remove %s\n", work);
    return tn_test_report("fuzz_readers");
}
