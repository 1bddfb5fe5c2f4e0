/* Files: sample and checkpoint round trips, corrupt checkpoints, bad sample input (errors name
 * file, line and value), LAMMPS data round trip and dump, log truncation for resumed runs, and a
 * run resumed from a checkpoint continuing bit-identically. */
#include "core/error.h"
#include "ff/standard.h"
#include "io/checkpoint.h"
#include "io/lammps.h"
#include "io/resume.h"
#include "io/sample.h"
#include "md/md.h"
#include "test_systems.h"
#include <math.h>
#include <string.h>
#include <unistd.h>

static char dir[256];

static const char *path_in_dir(const char *name)
{
    static char buffers[8][512];
    static int next = 0;
    char *p = buffers[next++ % 8];
    snprintf(p, 512, "%s/%s", dir, name);
    return p;
}

static void make_test_system(tn_system *sys)
{
    tn_box box = make_box(200.0, 1, 1, 0);
    make_random_chains(sys, &box, 5, 9, 20.0, 10, 10, 0.2, 0.03, 21);
    int type;
    REQUIRE_OK(tn_system_add_type(sys, 26, 0, &type));
    double pos[3][3] = {{190, 10, 5}, {205, 12, 5}, {221, 14, 6}};
    REQUIRE_OK(tn_system_add_tube(sys, type, 3, (const double(*)[3])pos, NULL, NULL, NULL));
    tn_velocities_init(sys, 300.0, 4);
    sys->step = 1234;
    sys->time = 12.34;
}

static int same_state(const tn_system *a, const tn_system *b)
{
    if (a->n_nodes != b->n_nodes || a->n_tubes != b->n_tubes) return 0;
    size_t n = (size_t)a->n_nodes;
    int same = memcmp(a->pos, b->pos, n * sizeof *a->pos) == 0 && memcmp(a->vel, b->vel, n * sizeof *a->vel) == 0 &&
               memcmp(a->image, b->image, n * sizeof *a->image) == 0 &&
               memcmp(a->length0, b->length0, n * sizeof *a->length0) == 0 &&
               memcmp(a->mass, b->mass, n * sizeof *a->mass) == 0 && a->step == b->step && a->time == b->time;
    for (int t = 0; t < a->n_tubes; t++)
        same = same && a->tubes[t].n_nodes == b->tubes[t].n_nodes &&
               a->types[a->tubes[t].type].n1 == b->types[b->tubes[t].type].n1 &&
               a->types[a->tubes[t].type].n2 == b->types[b->tubes[t].type].n2;
    for (int ax = 0; ax < 3; ax++)
        same = same && a->box.lo[ax] == b->box.lo[ax] && a->box.hi[ax] == b->box.hi[ax] &&
               a->box.periodic[ax] == b->box.periodic[ax];
    return same;
}

static void test_sample_round_trip(void)
{
    tn_system a, b;
    make_test_system(&a);
    REQUIRE_OK(tn_sample_write(path_in_dir("a.sample"), &a));
    CHECK(tn_sample_detect(path_in_dir("a.sample")), "sample not detected");
    REQUIRE_OK(tn_sample_read(path_in_dir("a.sample"), &b));
    CHECK(same_state(&a, &b), "sample round trip is not exact");
    CHECK(access(path_in_dir("a.sample.tmp"), F_OK) != 0, "temporary file left behind");
    tn_system_destroy(&b);
    tn_system_destroy(&a);
}

/* The in-memory hand-over of a recipe's stages equals a write and a read of the sample file. */
static void test_sample_copy(void)
{
    tn_system a, b, c;
    make_test_system(&a);
    tn_cl_params p;
    REQUIRE_OK(tn_cl_preset("PL_2", &p));
    int param;
    REQUIRE_OK(tn_crosslinks_add_params(&a.crosslinks, "PL_2", &p, &param));
    tn_crosslink cl1 = {.seg1_gid = a.gid[0], .t1 = 0.25, .seg2_gid = a.gid[a.tubes[1].first_node + 2], .t2 = 0.5,
                        .param = param, .broken = 0, .break_step = -1};
    tn_crosslink cl2 = {.seg1_gid = a.gid[a.tubes[2].first_node], .t1 = 0.75, .seg2_gid = a.gid[a.tubes[3].first_node + 1],
                        .t2 = 0.125, .param = param, .broken = 1, .break_step = 77, .break_pos = {1.5, 2.5, 3.5}};
    REQUIRE_OK(tn_crosslinks_add(&a.crosslinks, &cl1));
    REQUIRE_OK(tn_crosslinks_add(&a.crosslinks, &cl2));
    for (int i = 0; i < a.n_nodes; i++) a.buckled[i] = (unsigned char)(i % 2), a.force[i][0] = 1.0 + i; /* not in a file */
    REQUIRE_OK(tn_sample_write(path_in_dir("copy.sample"), &a));
    REQUIRE_OK(tn_sample_read(path_in_dir("copy.sample"), &b));
    REQUIRE_OK(tn_sample_copy(&a, &c));
    const size_t n = (size_t)b.n_nodes;
    CHECK(same_state(&b, &c), "copy differs from the file round trip (positions, velocities, images, rest lengths, masses)");
    CHECK(c.n_nodes == b.n_nodes && memcmp(b.gid, c.gid, n * sizeof *b.gid) == 0 &&
              memcmp(b.prev, c.prev, n * sizeof *b.prev) == 0 && memcmp(b.next, c.next, n * sizeof *b.next) == 0 &&
              memcmp(b.buckled, c.buckled, n * sizeof *b.buckled) == 0 && memcmp(b.force, c.force, n * sizeof *b.force) == 0,
          "copy differs from the file round trip (ids, bonds, buckling flags, forces)");
    CHECK(b.crosslinks.n == 2 && c.crosslinks.n == 2 && b.crosslinks.n_params == c.crosslinks.n_params &&
              memcmp(b.crosslinks.items, c.crosslinks.items, 2 * sizeof *b.crosslinks.items) == 0 &&
              memcmp(b.crosslinks.params, c.crosslinks.params, sizeof b.crosslinks.params[0]) == 0 &&
              strcmp(b.crosslinks.names[0], c.crosslinks.names[0]) == 0 && b.crosslinks.n_broken == c.crosslinks.n_broken,
          "copy differs from the file round trip (cross-links)");
    tn_system_destroy(&a), tn_system_destroy(&b), tn_system_destroy(&c);
}

static void test_checkpoint(void)
{
    tn_system a, b;
    make_test_system(&a);
    for (int i = 0; i < a.n_nodes; i++) a.force[i][0] = 0.1 * i;
    tn_checkpoint_meta meta = {.seed = 77, .forces_valid = 1}, read_meta;
    const char *path = path_in_dir("a.ckpt");
    REQUIRE_OK(tn_checkpoint_write(path, &a, &meta));
    REQUIRE_OK(tn_checkpoint_read(path, &b, &read_meta));
    CHECK(same_state(&a, &b), "checkpoint round trip is not exact");
    CHECK(memcmp(a.force, b.force, (size_t)a.n_nodes * sizeof *a.force) == 0, "forces not restored");
    CHECK(read_meta.seed == 77 && read_meta.forces_valid == 1, "meta not restored");
    tn_system_destroy(&b);

    /* Flip one byte in the middle: the checksum catches it. Truncate: caught too. */
    FILE *f = fopen(path, "r+b");
    fseek(f, 0, SEEK_END);
    long size = ftell(f);
    fseek(f, size / 2, SEEK_SET);
    int c = fgetc(f);
    fseek(f, size / 2, SEEK_SET);
    fputc(c ^ 0x10, f);
    fclose(f);
    CHECK(tn_checkpoint_read(path, &b, &read_meta) == TN_ERR_CORRUPT, "corrupt checkpoint accepted");
    CHECK(strstr(tn_last_error(), path) != NULL, "message names the file: %s", tn_last_error());
    REQUIRE_OK(tn_checkpoint_write(path, &a, &meta));
    CHECK(truncate(path, size - 9) == 0, "truncate");
    CHECK(tn_checkpoint_read(path, &b, &read_meta) == TN_ERR_CORRUPT, "truncated checkpoint accepted");
    REQUIRE_OK(tn_sample_write(path_in_dir("not_a.ckpt"), &a));
    CHECK(tn_checkpoint_read(path_in_dir("not_a.ckpt"), &b, &read_meta) == TN_ERR_CORRUPT, "text file accepted");
    /* an experiment's extra state travels with the system, under the checksum */
    const double extra[3] = {1.5, -2.25, 1e300};
    tn_checkpoint_meta with = {.seed = 5, .extra = extra, .extra_size = sizeof extra};
    REQUIRE_OK(tn_checkpoint_write(path, &a, &with));
    REQUIRE_OK(tn_checkpoint_read(path, &b, &read_meta));
    CHECK(read_meta.extra_out && read_meta.extra_size == sizeof extra && memcmp(read_meta.extra_out, extra, sizeof extra) == 0,
          "extra state restored (%zu bytes)", read_meta.extra_size);
    CHECK(same_state(&a, &b), "system with extra state");
    free(read_meta.extra_out);
    tn_system_destroy(&b);
    f = fopen(path, "r+b");
    fseek(f, -12, SEEK_END); /* inside the extra state, before the checksum */
    c = fgetc(f);
    fseek(f, -12, SEEK_END);
    fputc(c ^ 0x01, f);
    fclose(f);
    CHECK(tn_checkpoint_read(path, &b, &read_meta) == TN_ERR_CORRUPT && strstr(tn_last_error(), "checksum"),
          "corrupt extra state accepted: %s", tn_last_error());
    REQUIRE_OK(tn_checkpoint_write(path, &a, &meta));
    REQUIRE_OK(tn_checkpoint_read(path, &b, &read_meta));
    CHECK(read_meta.extra_out == NULL && read_meta.extra_size == 0, "no extra state");
    tn_system_destroy(&b);
    /* A valid checksum over invalid contents (written so by a defect or by hand) is refused like a bad
     * sample: NaN or far positions, zero mass, a buckling flag of 7, a bad step (issue 15, D14). */
    struct {
        const char *what, *expect;
    } bad[5] = {{"NaN position", "position"}, {"position 1e300", "position"}, {"zero mass", "mass"},
                {"buckled = 7", "buckling flag"}, {"step -5", "step"}};
    for (int k = 0; k < 5; k++) {
        tn_system bad_sys;
        make_test_system(&bad_sys);
        switch (k) {
        case 0: bad_sys.pos[1][0] = NAN; break;
        case 1: bad_sys.pos[1][2] = 1e300; break;
        case 2: bad_sys.mass[2] = 0.0; break;
        case 3: bad_sys.buckled[2] = 7; break;
        default: bad_sys.step = -5; break;
        }
        REQUIRE_OK(tn_checkpoint_write(path, &bad_sys, &meta));
        CHECK(tn_checkpoint_read(path, &b, &read_meta) == TN_ERR_CORRUPT && strstr(tn_last_error(), bad[k].expect) &&
                  strstr(tn_last_error(), path),
              "checkpoint with %s accepted or unclear: %s", bad[k].what, tn_last_error());
        tn_system_destroy(&bad_sys);
    }
    tn_system_destroy(&a);
}

/* Writes `text` to a file and expects tn_sample_read to fail with a message containing every
 * string of `expect` (file name, line number, offending value). */
static void expect_bad_sample(const char *name, const char *text, const char *expect1, const char *expect2)
{
    const char *path = path_in_dir(name);
    FILE *f = fopen(path, "w");
    fputs(text, f);
    fclose(f);
    tn_system sys;
    tn_status st = tn_sample_read(path, &sys);
    CHECK(st == TN_ERR_INPUT, "%s: accepted (status %d)", name, st);
    const char *msg = tn_last_error();
    CHECK(strstr(msg, path) != NULL, "%s: message lacks the file: %s", name, msg);
    CHECK(strstr(msg, expect1) != NULL, "%s: message lacks '%s': %s", name, expect1, msg);
    CHECK(expect2 == NULL || strstr(msg, expect2) != NULL, "%s: message lacks '%s': %s", name, expect2, msg);
}

#define HEADER "tubenet_sample 1\nbox_lo 0 0 0\nbox_hi 100 100 100\nperiodic 1 1 0\n"
static void test_bad_samples(void)
{
    expect_bad_sample("missing_field.sample", HEADER "tubes 1\ntube 0 chirality 10 10 nodes 2\n1 2 3 0 0 0 0 0 0 20\n4 5 6 0 0 0 0 0 0\nend\n",
                      ":8:", "found 9");
    expect_bad_sample("unknown_key.sample", HEADER "temperature 300\ntubes 0\nend\n", ":5:", "'temperature'");
    expect_bad_sample("negative_length.sample",
                      HEADER "tubes 1\ntube 0 chirality 10 10 nodes 2\n1 2 3 0 0 0 0 0 0 -20\n4 5 6 0 0 0 0 0 0 0\nend\n", ":7:",
                      "-20");
    expect_bad_sample("nan.sample", HEADER "tubes 1\ntube 0 chirality 10 10 nodes 2\n1 nan 3 0 0 0 0 0 0 20\n4 5 6 0 0 0 0 0 0 0\nend\n",
                      ":7:", "'nan'");
    expect_bad_sample("bad_number.sample", HEADER "tubes 1\ntube 0 chirality 10 10 nodes 2\n1 2 3 0 0 0 0 0 0 20\n4 5 6x 0 0 0 0 0 0 0\nend\n",
                      ":8:", "'6x'");
    expect_bad_sample("truncated.sample", HEADER "tubes 1\ntube 0 chirality 10 10 nodes 3\n1 2 3 0 0 0 0 0 0 20\n", "end of file", NULL);
    expect_bad_sample("no_end.sample", HEADER "tubes 0\n", "missing 'end'", NULL);
    expect_bad_sample("bad_chirality.sample", HEADER "tubes 1\ntube 0 chirality 0 0 nodes 2\n", ":6:", "(0,0)");
    expect_bad_sample("bad_box.sample", "tubenet_sample 1\nbox_lo 0 0 0\nbox_hi 100 -5 100\nperiodic 1 1 0\ntubes 0\nend\n",
                      ":5:", "along y");
    expect_bad_sample("version.sample", "tubenet_sample 7\n", ":1:", "version 7");
    expect_bad_sample("count.sample", HEADER "tubes 2\ntube 0 chirality 10 10 nodes 2\n1 2 3 0 0 0 0 0 0 20\n4 5 6 0 0 0 0 0 0 0\nend\n",
                      ":9:", "2 tube(s) declared but 1");
    expect_bad_sample("last_l0.sample", HEADER "tubes 1\ntube 0 chirality 10 10 nodes 2\n1 2 3 0 0 0 0 0 0 20\n4 5 6 0 0 0 0 0 0 5\nend\n",
                      ":8:", "must be 0");
}

static void test_lammps(void)
{
    tn_system a, b;
    make_test_system(&a);
    /* data files carry one chirality: rebuild the test system with (10,10) only */
    tn_system_destroy(&a);
    tn_box box = make_box(200.0, 1, 1, 0);
    make_random_chains(&a, &box, 6, 11, 20.0, 10, 10, 0.2, 0.0, 5);
    tn_velocities_init(&a, 100.0, 2);
    const char *path = path_in_dir("a.data");
    REQUIRE_OK(tn_lammps_data_write(path, &a));
    tn_lammps_read_options opt = {.n1 = 10, .n2 = 10, .segment_length0 = 0.0, .periodic = {1, 1, 0}};
    REQUIRE_OK(tn_lammps_data_read(path, &opt, &b));
    CHECK(b.n_tubes == 6 && b.n_nodes == 66, "read %d tubes %d nodes", b.n_tubes, b.n_nodes);
    double worst_pos = 0, worst_l0 = 0, worst_mass = 0;
    for (int i = 0; i < a.n_nodes; i++) {
        double ua[3], ub[3];
        tn_system_unwrapped(&a, i, ua);
        tn_system_unwrapped(&b, i, ub);
        for (int ax = 0; ax < 3; ax++) worst_pos = fmax(worst_pos, fabs(ua[ax] - ub[ax]));
        worst_mass = fmax(worst_mass, fabs(a.mass[i] - b.mass[i]) / a.mass[i]);
        CHECK(a.vel[i][0] == b.vel[i][0], "velocity of node %d not restored", i);
    }
    for (int i = 0; i < a.n_nodes; i++)
        if (a.next[i] >= 0) worst_l0 = fmax(worst_l0, fabs(b.length0[i] - 20.0));
    CHECK(worst_pos < 1e-12, "positions differ by %g A", worst_pos);
    CHECK(worst_l0 < 1e-10, "rest lengths from geometry differ by %g A", worst_l0);
    CHECK(worst_mass < 1e-12, "masses differ by %g", worst_mass);
    tn_system_destroy(&b);
    opt.segment_length0 = 25.0;
    REQUIRE_OK(tn_lammps_data_read(path, &opt, &b));
    CHECK(b.length0[0] == 25.0, "--segment-length not applied (%g)", b.length0[0]);
    tn_system_destroy(&b);

    /* Dump: frame header and one line per node. */
    FILE *f = fopen(path_in_dir("a.dump"), "w");
    REQUIRE_OK(tn_lammps_dump_frame(f, &a));
    a.step = 10;
    REQUIRE_OK(tn_lammps_dump_frame(f, &a));
    a.step = 20;
    REQUIRE_OK(tn_lammps_dump_frame(f, &a));
    fclose(f);
    f = fopen(path_in_dir("a.dump"), "r");
    char line[512];
    int frames = 0, lines = 0;
    while (fgets(line, sizeof line, f)) {
        frames += strcmp(line, "ITEM: TIMESTEP\n") == 0;
        lines++;
    }
    fclose(f);
    CHECK(frames == 3 && lines == 3 * (9 + a.n_nodes), "dump has %d frames, %d lines", frames, lines);
    REQUIRE_OK(tn_log_truncate_after(path_in_dir("a.dump"), TN_LOG_LAMMPS_DUMP, 10));
    f = fopen(path_in_dir("a.dump"), "r");
    frames = lines = 0;
    while (fgets(line, sizeof line, f)) {
        frames += strcmp(line, "ITEM: TIMESTEP\n") == 0;
        lines++;
    }
    fclose(f);
    CHECK(frames == 2 && lines == 2 * (9 + a.n_nodes), "truncated dump has %d frames, %d lines", frames, lines);

    /* Bonds that neither join consecutive ids nor close a ring (first to last) are rejected. */
    f = fopen(path_in_dir("bad.data"), "w");
    fputs("title\n\n4 atoms\n1 bonds\n1 atom types\n1 bond types\n\n0 100 xlo xhi\n0 100 ylo yhi\n0 100 zlo zhi\n\n"
          "Masses\n\n1 100\n\nAtoms # full\n\n1 1 1 0 1 1 1\n2 1 1 0 21 1 1\n3 1 1 0 41 1 1\n4 1 1 0 61 1 1\n\n"
          "Bonds\n\n1 1 1 3\n",
          f);
    fclose(f);
    CHECK(tn_lammps_data_read(path_in_dir("bad.data"), &opt, &b) == TN_ERR_INPUT, "non-consecutive bond accepted");
    CHECK(strstr(tn_last_error(), "consecutive") != NULL, "message: %s", tn_last_error());
    tn_system_destroy(&a);
}

static void test_csv_truncate(void)
{
    const char *path = path_in_dir("log.csv");
    FILE *f = fopen(path, "w");
    fputs("step,x\n0,1\n100,2\n200,3\n300,4\n30", f); /* torn last row */
    fclose(f);
    REQUIRE_OK(tn_log_truncate_after(path, TN_LOG_CSV, 200));
    f = fopen(path, "r");
    char text[256] = {0};
    size_t got = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    CHECK(got > 0 && strcmp(text, "step,x\n0,1\n100,2\n200,3\n") == 0, "truncated log: '%s'", text);
}

/* 300 steps in one go == 150 steps, checkpoint, read, 150 steps: bitwise. */
static void test_resume_bit_identical(void)
{
    tn_system a, b;
    tn_box box = make_box(400.0, 1, 1, 1);
    make_random_chains(&a, &box, 8, 12, 20.0, 10, 10, 0.15, 0.02, 8);
    tn_velocities_init(&a, 300.0, 3);
    const char *start = path_in_dir("start.ckpt"), *mid = path_in_dir("mid.ckpt");
    tn_checkpoint_meta meta = {.seed = 3, .forces_valid = 0};
    REQUIRE_OK(tn_checkpoint_write(start, &a, &meta));
    tn_system_destroy(&a);

    tn_ff_options opt = tn_ff_default_options();
    tn_md_params mp = tn_md_default_params();
    mp.thermostat = 1;
    mp.target_temperature = 500.0;
    mp.tau = 0.5;
    tn_forcefield ff;
    tn_md md;
    /* straight */
    REQUIRE_OK(tn_checkpoint_read(start, &a, &meta));
    REQUIRE_OK(tn_forcefield_standard(&ff, &opt));
    REQUIRE_OK(tn_md_init(&md, &mp, &ff, NULL));
    for (int s = 0; s < 300; s++) REQUIRE_OK(tn_md_step(&md, &a));
    tn_forcefield_destroy(&ff);
    /* split */
    REQUIRE_OK(tn_checkpoint_read(start, &b, &meta));
    REQUIRE_OK(tn_forcefield_standard(&ff, &opt));
    REQUIRE_OK(tn_md_init(&md, &mp, &ff, NULL));
    for (int s = 0; s < 150; s++) REQUIRE_OK(tn_md_step(&md, &b));
    meta.forces_valid = 1;
    REQUIRE_OK(tn_checkpoint_write(mid, &b, &meta));
    tn_system_destroy(&b);
    tn_forcefield_destroy(&ff);
    REQUIRE_OK(tn_checkpoint_read(mid, &b, &meta));
    CHECK(meta.forces_valid == 1, "forces flag");
    REQUIRE_OK(tn_forcefield_standard(&ff, &opt));
    REQUIRE_OK(tn_md_init(&md, &mp, &ff, NULL));
    md.forces_valid = meta.forces_valid;
    for (int s = 0; s < 150; s++) REQUIRE_OK(tn_md_step(&md, &b));
    tn_forcefield_destroy(&ff);
    CHECK(a.step == 300 && b.step == 300, "steps %ld %ld", a.step, b.step);
    CHECK(same_state(&a, &b), "resumed run is not bit-identical");
    tn_system_destroy(&a);
    tn_system_destroy(&b);
}

/* The LAMMPS input script: written for one chirality and one rest length, refused for two chiralities and
 * for mixed rest lengths, with the reason. */
static void test_lammps_input(void)
{
    const char *path = "test_io_in.lammps";
    tn_system mixed, one;
    make_test_system(&mixed); /* (10,10) chains and a (26,0) tube */
    tn_status st = tn_lammps_input_write(path, &mixed, "x.data", NULL, 1);
    CHECK(st == TN_ERR_INPUT && strstr(tn_last_error(), "one chirality"), "two chiralities: %s", tn_last_error());
    tn_box box = make_box(200.0, 1, 1, 0);
    make_random_chains(&one, &box, 5, 9, 20.0, 10, 10, 0.2, 0.03, 21);
    st = tn_lammps_input_write(path, &one, "x.data", NULL, 1);
    CHECK(st == TN_OK, "LAMMPS input of one chirality: %s", st == TN_OK ? "" : tn_last_error());
    FILE *f = fopen(path, "r");
    char line[512];
    int bond = 0, boundary = 0;
    while (f && fgets(line, sizeof line, f)) {
        bond |= strncmp(line, "bond_coeff * C 10 10 20", 23) == 0;
        boundary |= strncmp(line, "boundary p p f", 14) == 0;
    }
    if (f) fclose(f);
    CHECK(bond && boundary, "LAMMPS input: bond_coeff of (10,10) at 20 A %d, boundary p p f %d", bond, boundary);
    one.length0[0] *= 1.1;
    st = tn_lammps_input_write(path, &one, "x.data", NULL, 1);
    CHECK(st == TN_ERR_INPUT && strstr(tn_last_error(), "rest lengths"), "mixed rest lengths: %s", tn_last_error());
    remove(path);
    tn_system_destroy(&mixed);
    tn_system_destroy(&one);
}

/* A dump frame back into the system it was written from; bad frames refused with file and line. */
static void test_lammps_dump(void)
{
    tn_system sys;
    make_test_system(&sys);
    const char *path = "test_io.dump";
    FILE *f = fopen(path, "w");
    REQUIRE_OK(tn_lammps_dump_frame(f, &sys));
    for (int i = 0; i < sys.n_nodes; i++) sys.pos[i][0] += 0.5;
    REQUIRE_OK(tn_lammps_dump_frame(f, &sys));
    fclose(f);
    double x1 = sys.pos[3][0];
    for (int i = 0; i < sys.n_nodes; i++) sys.pos[i][0] = 0.0;
    REQUIRE_OK(tn_lammps_dump_read(path, -1, &sys, NULL));
    CHECK(fabs(sys.pos[3][0] - x1) < 1e-6, "last frame: x %.9g vs %.9g", sys.pos[3][0], x1);
    REQUIRE_OK(tn_lammps_dump_read(path, 0, &sys, NULL));
    CHECK(fabs(sys.pos[3][0] - (x1 - 0.5)) < 1e-6, "first frame: x %.9g vs %.9g", sys.pos[3][0], x1 - 0.5);
    const struct { const char *text, *expect; } bad[] = {
        {"ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp pp pp\n0 10\n0 10\n0 10\nITEM: ATOMS id y z\n1 0 0\n",
         "needs the columns"},
        {"ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp pp\n0 10\n0 10\n0 10\nITEM: ATOMS id x y z\n1 0 0 0\n",
         "atoms, the topology"},
        {"ITEM: TIMESTEP\n0\nITEM: BOX BOUNDS xy xz yz pp pp pp\n0 10 0\n0 10 0\n0 10 0\n", "triclinic"},
        {"hello\n", "expected an ITEM: line"},
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        f = fopen(path, "w");
        fputs(bad[k].text, f);
        fclose(f);
        tn_status st = tn_lammps_dump_read(path, 0, &sys, NULL);
        CHECK(st != TN_OK && strstr(tn_last_error(), bad[k].expect) && strstr(tn_last_error(), path),
              "bad dump %zu: %s", k, st == TN_OK ? "accepted" : tn_last_error());
    }
    remove(path);
    tn_system_destroy(&sys);
}

int main(void)
{
    test_lammps_dump();
    test_lammps_input();
    snprintf(dir, sizeof dir, "/tmp/tubenet_test_io_%d", (int)getpid());
    char cmd[300];
    snprintf(cmd, sizeof cmd, "mkdir -p %s", dir);
    if (system(cmd) != 0) return 1;
    test_sample_round_trip();
    test_sample_copy();
    test_checkpoint();
    test_bad_samples();
    test_lammps();
    test_csv_truncate();
    test_resume_bit_identical();
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    if (system(cmd) != 0) fprintf(stderr, "could not remove %s\n", dir);
    return tn_test_report("test_io");
}
