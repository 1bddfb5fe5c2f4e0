#include "io/lammps.h"
#include "core/constants.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "io/text_reader.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

static int node_atom_type(const tn_system *sys, int i) { return (sys->prev[i] < 0 || sys->next[i] < 0) ? 1 : 2; }

tn_status tn_lammps_dump_frame(FILE *out, const tn_system *sys)
{
    return tn_lammps_dump_frame_ex(out, sys, 0, NULL, NULL);
}

tn_status tn_lammps_dump_frame_ex(FILE *out, const tn_system *sys, int n_extra, const char *const *names,
                                  const double *const *values)
{
    const tn_box *b = &sys->box;
    fprintf(out, "ITEM: TIMESTEP\n%ld\nITEM: NUMBER OF ATOMS\n%d\n", sys->step, sys->n_nodes);
    fprintf(out, "ITEM: BOX BOUNDS %s %s %s\n", b->periodic[0] ? "pp" : "ff", b->periodic[1] ? "pp" : "ff",
            b->periodic[2] ? "pp" : "ff");
    for (int a = 0; a < 3; a++) fprintf(out, "%.10g %.10g\n", b->lo[a], b->hi[a]);
    fprintf(out, "ITEM: ATOMS id mol type x y z ix iy iz vx vy vz fx fy fz c_pe buckled radius");
    for (int e = 0; e < n_extra; e++) fprintf(out, " %s", names[e]);
    fputc('\n', out);
    for (int i = 0; i < sys->n_nodes; i++) {
        fprintf(out, "%ld %d %d %.9g %.9g %.9g %d %d %d %.7g %.7g %.7g %.7g %.7g %.7g %.7g %d %.6g", sys->gid[i] + 1,
                sys->tube[i] + 1, node_atom_type(sys, i), sys->pos[i][0], sys->pos[i][1], sys->pos[i][2],
                sys->image[i][0], sys->image[i][1], sys->image[i][2], sys->vel[i][0], sys->vel[i][1], sys->vel[i][2],
                sys->force[i][0], sys->force[i][1], sys->force[i][2], sys->node_energy[i], sys->buckled[i],
                sys->types[sys->type[i]].radius);
        for (int e = 0; e < n_extra; e++) fprintf(out, " %.7g", values[e][i]);
        fputc('\n', out);
    }
    return ferror(out) ? tn_error(TN_ERR_IO, "dump: write failed") : TN_OK;
}

tn_status tn_lammps_data_write(const char *path, const tn_system *sys)
{
    tn_atomic_file f;
    TN_TRY(tn_atomic_open(&f, path));
    FILE *out = f.file;
    int n_bonds = 0, n_angles = 0;
    double mass_end = 0.0, mass_inner = 0.0;
    for (int i = 0; i < sys->n_nodes; i++) {
        n_bonds += sys->next[i] >= 0;
        n_angles += sys->prev[i] >= 0 && sys->next[i] >= 0;
        if (node_atom_type(sys, i) == 1 && mass_end == 0.0) mass_end = sys->mass[i];
        if (node_atom_type(sys, i) == 2 && mass_inner == 0.0) mass_inner = sys->mass[i];
    }
    if (mass_inner == 0.0) mass_inner = mass_end;
    if (mass_end == 0.0) mass_end = mass_inner; /* rings have no end nodes */
    fprintf(out, "LAMMPS data file written by tubenet %s: %d tubes, %d nodes (atom type 1 = tube end, 2 = inner)\n\n",
            TUBENET_VERSION, sys->n_tubes, sys->n_nodes);
    fprintf(out, "%d atoms\n%d bonds\n%d angles\n2 atom types\n1 bond types\n1 angle types\n\n", sys->n_nodes, n_bonds,
            n_angles);
    const char *axes[3] = {"xlo xhi", "ylo yhi", "zlo zhi"};
    for (int a = 0; a < 3; a++) fprintf(out, "%.17g %.17g %s\n", sys->box.lo[a], sys->box.hi[a], axes[a]);
    fprintf(out, "\nMasses\n\n1 %.17g\n2 %.17g\n\nAtoms # full\n\n", mass_end, mass_inner);
    for (int i = 0; i < sys->n_nodes; i++)
        fprintf(out, "%ld %d %d 0 %.17g %.17g %.17g %d %d %d\n", sys->gid[i] + 1, sys->tube[i] + 1,
                node_atom_type(sys, i), sys->pos[i][0], sys->pos[i][1], sys->pos[i][2], sys->image[i][0],
                sys->image[i][1], sys->image[i][2]);
    fprintf(out, "\nVelocities\n\n");
    for (int i = 0; i < sys->n_nodes; i++)
        fprintf(out, "%ld %.17g %.17g %.17g\n", sys->gid[i] + 1, sys->vel[i][0], sys->vel[i][1], sys->vel[i][2]);
    fprintf(out, "\nBonds\n\n");
    int id = 0;
    for (int i = 0; i < sys->n_nodes; i++)
        if (sys->next[i] >= 0) fprintf(out, "%d 1 %ld %ld\n", ++id, sys->gid[i] + 1, sys->gid[sys->next[i]] + 1);
    fprintf(out, "\nAngles\n\n");
    id = 0;
    for (int i = 0; i < sys->n_nodes; i++)
        if (sys->prev[i] >= 0 && sys->next[i] >= 0)
            fprintf(out, "%d 1 %ld %ld %ld\n", ++id, sys->gid[sys->prev[i]] + 1, sys->gid[i] + 1,
                    sys->gid[sys->next[i]] + 1);
    return tn_atomic_commit(&f);
}

/* The one chirality and rest length a MESOCNT run takes; TN_ERR_INPUT naming what differs. */
static tn_status mesocnt_parameters(const tn_system *sys, int *type, double *length0)
{
    *type = -1;
    *length0 = 0.0;
    double lo = 0.0, hi = 0.0;
    for (int i = 0; i < sys->n_nodes; i++) {
        if (*type < 0) *type = sys->type[i];
        const tn_tube_type *a = &sys->types[*type], *b = &sys->types[sys->type[i]];
        if (a->n1 != b->n1 || a->n2 != b->n2)
            return tn_error(TN_ERR_INPUT, "LAMMPS input: the sample has (%d,%d) and (%d,%d) tubes; pair_style mesocnt "
                                          "reads one table (one chirality): convert one chirality at a time",
                            a->n1, a->n2, b->n1, b->n2);
        if (sys->next[i] < 0) continue;
        const double l = sys->length0[i];
        if (lo == 0.0 || l < lo) lo = l;
        if (l > hi) hi = l;
    }
    if (*type < 0) return tn_error(TN_ERR_INPUT, "LAMMPS input: the sample has no nodes");
    if (hi == 0.0) return tn_error(TN_ERR_INPUT, "LAMMPS input: the sample has no segments");
    if (hi - lo > 1e-6 * hi) /* lengths read from a file's geometry agree to its digits */
        return tn_error(TN_ERR_INPUT, "LAMMPS input: segment rest lengths range from %.6g to %.6g A; bond_coeff mesocnt "
                                      "takes one length per bond type and the data file has one",
                        lo, hi);
    *length0 = 0.5 * (lo + hi);
    return TN_OK;
}

tn_status tn_lammps_input_write(const char *path, const tn_system *sys, const char *data_name,
                                const char *crosslinks_name, int buckling)
{
    int type;
    double l0;
    TN_TRY(mesocnt_parameters(sys, &type, &l0));
    const tn_tube_type *tt = &sys->types[type];
    int rings = 0;
    for (int t = 0; t < sys->n_tubes; t++) rings |= sys->tubes[t].closed;
    /* pair_style mesocnt: a neighbour cutoff of at least 3 segment lengths (its documentation); 4 as in the
     * benchmark runs of ../shared/bench, never below 2 R + 3 sigma + a segment */
    double cut = 4.0 * l0;
    if (cut < 2.0 * tt->radius + 10.2 + l0) cut = 2.0 * tt->radius + 10.2 + l0;
    tn_atomic_file f;
    TN_TRY(tn_atomic_open(&f, path));
    FILE *out = f.file;
    fprintf(out, "# LAMMPS input written by tubenet %s for %s: %d (%d,%d) tubes, %d nodes, segments of %.6g A\n",
            TUBENET_VERSION, data_name, sys->n_tubes, tt->n1, tt->n2, sys->n_nodes, l0);
    fprintf(out, "# Needs LAMMPS with the MESONT package (15Sep2022 or later) and the table C_%d_%d.mesocnt: for (10,10)\n"
                 "# https://download.lammps.org/potentials/C_10_10.mesocnt, for other chiralities generate it with\n"
                 "# https://github.com/phankl/cntpot. Run in this directory: lmp -in %s\n",
            tt->n1, tt->n2, strrchr(path, '/') ? strrchr(path, '/') + 1 : path);
    fprintf(out, "#\n# What this run lacks against tubenet:\n");
    if (sys->crosslinks.n > 0) {
        fprintf(out, "#   WARNING: the sample has %d cross-links (%ld broken); LAMMPS has no CL term, they are left out", sys->crosslinks.n,
                sys->crosslinks.n_broken);
        if (crosslinks_name) fprintf(out, " (listed in %s)", crosslinks_name);
        fprintf(out, ".\n#   Energies and dynamics differ from tubenet's by the CL energy and forces.\n");
    } else {
        fprintf(out, "#   no cross-links in the sample.\n");
    }
    fprintf(out, "#   No pistons or walls (tubenet --pistons): add fix wall/lj93 or similar if the run needs them.\n"
                 "#   bond/angle mesocnt take their stiffness from LAMMPS's preset C for (%d,%d); the vdW is LAMMPS's\n"
                 "#   chain mode with its own tables (tubenet agrees to about 0.1 %% on the benchmark films).\n\n",
            tt->n1, tt->n2);
    fprintf(out, "units metal\natom_style full\nboundary %s %s %s\nnewton on\n", sys->box.periodic[0] ? "p" : "f",
            sys->box.periodic[1] ? "p" : "f", sys->box.periodic[2] ? "p" : "f");
    fprintf(out, "bond_style mesocnt\nangle_style mesocnt\npair_style mesocnt %.6g chain %s\n", cut,
            rings ? "topology" : "id");
    fprintf(out, "special_bonds lj 1 1 1\nread_data %s\n\n", data_name);
    fprintf(out, "bond_coeff * C %d %d %.9g\n", tt->n1, tt->n2, l0);
    fprintf(out, "angle_coeff * %s C %d %d %.9g\n", buckling ? "buckling" : "harmonic", tt->n1, tt->n2, l0);
    fprintf(out, "pair_coeff * * C_%d_%d.mesocnt 1   # atom type 1 = tube ends (tubenet's data layout)\n\n", tt->n1,
            tt->n2);
    fprintf(out, "neighbor 2.0 bin\nneigh_modify delay 0 every 1 check yes\n");
    fprintf(out, "thermo_style custom step temp ebond eangle evdwl pe ke etotal   # eV: stretch, bend, vdW, ...\n"
                 "thermo_modify format float %%.10g\nthermo 100\n\n");
    fprintf(out, "# the energy by term of the sample as read (compare: tubenet energy SAMPLE)\nrun 0\n\n");
    fprintf(out, "# NVE from the velocities in the data file (remove the comment marks to run)\n"
                 "# timestep 0.005\n# fix integrate all nve\n# dump frames all custom 1000 %s.dump id mol type x y z ix iy iz\n"
                 "# run 10000\n",
            data_name);
    return tn_atomic_commit(&f);
}

tn_status tn_lammps_crosslinks_write(const char *path, const tn_system *sys)
{
    tn_atomic_file f;
    TN_TRY(tn_atomic_open(&f, path));
    FILE *out = f.file;
    const tn_crosslink_set *set = &sys->crosslinks;
    fprintf(out, "cl,atom_a1,atom_b1,t1,atom_a2,atom_b2,t2,preset,broken\n");
    for (int m = 0; m < set->n; m++) {
        const tn_crosslink *cl = &set->items[m];
        const int a = tn_system_local_index(sys, cl->seg1_gid), b = tn_system_local_index(sys, cl->seg2_gid);
        if (a < 0 || b < 0 || sys->next[a] < 0 || sys->next[b] < 0) {
            tn_atomic_abort(&f);
            return tn_error(TN_ERR_CORRUPT, "cross-link %d names segments that are not in the sample (nodes %ld, %ld)", m,
                            cl->seg1_gid, cl->seg2_gid);
        }
        fprintf(out, "%d,%ld,%ld,%.9g,%ld,%ld,%.9g,%s,%d\n", m + 1, sys->gid[a] + 1, sys->gid[sys->next[a]] + 1, cl->t1,
                sys->gid[b] + 1, sys->gid[sys->next[b]] + 1, cl->t2, set->names[cl->param], cl->broken);
    }
    return tn_atomic_commit(&f);
}

/* Whether the current line is "ITEM: <what>..." */
static int dump_item(const tn_text_reader *r, const char *what)
{
    return r->n_tokens >= 2 && strcmp(r->tokens[0], "ITEM:") == 0 && strcmp(r->tokens[1], what) == 0;
}

static int dump_column(const tn_text_reader *r, const char *name)
{
    for (int i = 2; i < r->n_tokens; i++)
        if (strcmp(r->tokens[i], name) == 0) return i - 2;
    return -1;
}

/* The atoms of the wanted frame (the reader on its ITEM: ATOMS line). */
static tn_status dump_atoms(tn_text_reader *r, long n_atoms, tn_system *sys)
{
    const int id = dump_column(r, "id");
    int x[3], img[3], vel[3], kind = 0; /* kind 0: x y z, 1: xu yu zu, 2: xs ys zs */
    static const char *const names[3][3] = {{"x", "y", "z"}, {"xu", "yu", "zu"}, {"xs", "ys", "zs"}};
    for (kind = 0; kind < 3; kind++) {
        for (int a = 0; a < 3; a++) x[a] = dump_column(r, names[kind][a]);
        if (x[0] >= 0 && x[1] >= 0 && x[2] >= 0) break;
    }
    static const char *const inames[3] = {"ix", "iy", "iz"}, *const vnames[3] = {"vx", "vy", "vz"};
    int have_img = 1, have_vel = 1;
    for (int a = 0; a < 3; a++) {
        img[a] = dump_column(r, inames[a]);
        vel[a] = dump_column(r, vnames[a]);
        have_img &= img[a] >= 0;
        have_vel &= vel[a] >= 0;
    }
    if (id < 0 || kind == 3)
        return tn_text_error(r, "the frame needs the columns id and x y z (or xu yu zu, or xs ys zs)");
    if (n_atoms != sys->n_nodes)
        return tn_text_error(r, "the frame has %ld atoms, the topology (data file or sample) %d", n_atoms, sys->n_nodes);
    unsigned char *seen = calloc((size_t)sys->n_nodes + 1, 1);
    if (!seen) return tn_error(TN_ERR_NOMEM, "dump: %d atoms", sys->n_nodes);
    const int needed = r->n_tokens - 2;
    tn_status st = TN_OK;
    for (long k = 0; k < n_atoms && st == TN_OK; k++) {
        if (!tn_text_next(r)) {
            st = tn_text_error(r, "the frame ends after %ld of its %ld atoms", k, n_atoms);
            break;
        }
        if (r->n_tokens < needed) {
            st = tn_text_error(r, "%d columns, the ITEM: ATOMS line names %d", r->n_tokens, needed);
            break;
        }
        long gid;
        double p[3], v[3] = {0, 0, 0};
        int im[3] = {0, 0, 0};
        st = tn_text_long(r, id, "atom id", &gid);
        for (int a = 0; a < 3 && st == TN_OK; a++) st = tn_text_double(r, x[a], "coordinate", &p[a]);
        for (int a = 0; a < 3 && st == TN_OK && have_img; a++) st = tn_text_int(r, img[a], "image flag", &im[a]);
        for (int a = 0; a < 3 && st == TN_OK && have_vel; a++) st = tn_text_double(r, vel[a], "velocity", &v[a]);
        if (st != TN_OK) break;
        const int i = gid >= 1 ? tn_system_local_index(sys, gid - 1) : -1;
        if (i < 0 || i >= sys->n_nodes) {
            st = tn_text_error(r, "atom id %ld is not in the topology (ids 1..%d)", gid, sys->n_nodes);
            break;
        }
        if (seen[i]) {
            st = tn_text_error(r, "atom id %ld appears twice in the frame", gid);
            break;
        }
        seen[i] = 1;
        double xa[3];
        for (int a = 0; a < 3 && st == TN_OK; a++) {
            xa[a] = kind == 2 ? sys->box.lo[a] + p[a] * sys->box.length[a] : p[a];
            if (!(fabs(xa[a]) <= TN_MAX_COORDINATE) || !(fabs(v[a]) < 1e6) || abs(im[a]) > 1000000000)
                st = tn_text_error(r, "atom %ld: coordinate %g A, velocity %g A/ps or image %d out of range", gid, xa[a],
                                   v[a], im[a]);
        }
        if (st != TN_OK) break;
        for (int a = 0; a < 3; a++) {
            sys->pos[i][a] = xa[a];
            sys->image[i][a] = kind == 0 ? im[a] : 0;
            if (have_vel) sys->vel[i][a] = v[a];
        }
        tn_box_wrap(&sys->box, sys->pos[i], sys->image[i]); /* unwrapped, scaled or outside: into the box */
    }
    free(seen);
    return st;
}

tn_status tn_lammps_dump_read(const char *path, long frame, tn_system *sys, long *step)
{
    tn_text_reader r;
    TN_TRY(tn_text_open(&r, path));
    r.strip_comments = 0;
    long index = -1, n_frames = 0;
    if (frame < 0) { /* the last frame: count them first */
        while (tn_text_next(&r))
            if (dump_item(&r, "TIMESTEP")) n_frames++;
        tn_text_close(&r);
        if (n_frames == 0) return tn_error(TN_ERR_INPUT, "%s: no frame (no ITEM: TIMESTEP line)", path);
        frame = n_frames - 1;
        TN_TRY(tn_text_open(&r, path));
        r.strip_comments = 0;
    }
    tn_status st = TN_OK;
    long timestep = 0, n_atoms = -1;
    int done = 0;
    while (st == TN_OK && !done && tn_text_next(&r)) {
        if (dump_item(&r, "TIMESTEP")) {
            index++;
            if (!tn_text_next(&r)) st = tn_text_error(&r, "the file ends after ITEM: TIMESTEP");
            else st = tn_text_long(&r, 0, "timestep", &timestep);
        } else if (dump_item(&r, "NUMBER")) {
            if (!tn_text_next(&r)) st = tn_text_error(&r, "the file ends after ITEM: NUMBER OF ATOMS");
            else st = tn_text_long(&r, 0, "number of atoms", &n_atoms);
        } else if (dump_item(&r, "BOX")) {
            if (index != frame) { /* another frame's bounds */
                for (int a = 0; a < 3 && st == TN_OK; a++)
                    if (!tn_text_next(&r)) st = tn_text_error(&r, "the file ends in the box bounds");
                continue;
            }
            if (r.n_tokens > 3 && strcmp(r.tokens[3], "xy") == 0) {
                st = tn_text_error(&r, "a triclinic box: tubenet boxes are orthorhombic");
                break;
            }
            int periodic[3];
            double lo[3], hi[3];
            for (int a = 0; a < 3; a++) periodic[a] = r.n_tokens > 3 + a && strncmp(r.tokens[3 + a], "pp", 2) == 0;
            for (int a = 0; a < 3 && st == TN_OK; a++) {
                if (!tn_text_next(&r)) st = tn_text_error(&r, "the file ends in the box bounds");
                else if ((st = tn_text_double(&r, 0, "box lower bound", &lo[a])) == TN_OK)
                    st = tn_text_double(&r, 1, "box upper bound", &hi[a]);
            }
            if (st == TN_OK) {
                tn_box_set(&sys->box, lo, hi, periodic);
                st = tn_box_check(&sys->box, path);
            }
        } else if (dump_item(&r, "ATOMS")) {
            if (n_atoms < 0) {
                st = tn_text_error(&r, "ITEM: ATOMS before ITEM: NUMBER OF ATOMS");
                break;
            }
            if (index == frame) {
                st = dump_atoms(&r, n_atoms, sys);
                done = 1;
            } else {
                for (long k = 0; k < n_atoms && st == TN_OK; k++)
                    if (!tn_text_next(&r)) st = tn_text_error(&r, "the frame ends after %ld of its %ld atoms", k, n_atoms);
            }
        } else {
            st = tn_text_error(&r, "expected an ITEM: line, found '%s'", r.tokens[0]);
        }
    }
    tn_text_close(&r);
    if (st != TN_OK) return st;
    if (!done) return tn_error(TN_ERR_INPUT, "%s: frame %ld not found (the file has %ld)", path, frame, index + 1);
    sys->step = timestep;
    if (step) *step = timestep;
    return TN_OK;
}

typedef struct {
    long id, mol;
    int type;
    double x[3], v[3];
    int image[3];
} data_atom;

static int compare_atoms(const void *a, const void *b)
{
    const data_atom *x = a, *y = b;
    if (x->mol != y->mol) return x->mol < y->mol ? -1 : 1;
    return (x->id > y->id) - (x->id < y->id);
}

static int compare_long(const void *a, const void *b)
{
    long x = *(const long *)a, y = *(const long *)b;
    return (x > y) - (x < y);
}

/* Index of atom id in the sorted-by-id table, -1 if absent. */
static long find_id(const long *sorted_ids, const long *order, long n, long id)
{
    long lo = 0, hi = n - 1;
    while (lo <= hi) {
        long mid = (lo + hi) / 2;
        if (sorted_ids[mid] == id) return order[mid];
        if (sorted_ids[mid] < id) lo = mid + 1;
        else hi = mid - 1;
    }
    return -1;
}

typedef struct {
    data_atom *atoms;
    long n_atoms, atoms_read;
    long (*bonds)[2];
    long n_bonds, bonds_read;
    double masses[64];
    int n_atom_types;
    long *ids_sorted, *ids_order;
    long (*closing)[3];   /* candidate closing bonds of rings: molecule, lower id, higher id */
    long n_closing;
    long *chain_bonds;    /* lower atom id of every bond between consecutive ids (sorted) */
    long n_chain_bonds;
    unsigned char *vel_seen; /* (n_atoms, by index): the atom has a Velocities line */
} data_file;

/* First words of the sections of a LAMMPS data file (read or skipped); any other capitalised line is
 * an error, so a misspelled section does not silently lose its data. */
static int known_section(const char *word)
{
    static const char *const known[] = {"Atoms", "Velocities", "Masses", "Bonds", "Angles", "Dihedrals", "Impropers",
                                        "Pair", "PairIJ", "Bond", "Angle", "Dihedral", "Improper", "BondBond",
                                        "BondAngle", "MiddleBondTorsion", "EndBondTorsion", "AngleTorsion",
                                        "AngleAngleTorsion", "BondBond13", "AngleAngle", "Ellipsoids", "Lines",
                                        "Triangles", "Bodies", NULL};
    for (const char *const *k = known; *k; k++)
        if (strcmp(word, *k) == 0) return 1;
    return 0;
}

static tn_status build_id_index(data_file *d)
{
    d->ids_sorted = malloc((size_t)d->n_atoms * sizeof(long) + 1);
    d->ids_order = malloc((size_t)d->n_atoms * sizeof(long) + 1);
    long (*pairs)[2] = malloc((size_t)d->n_atoms * sizeof *pairs + 1);
    if (!d->ids_sorted || !d->ids_order || !pairs) {
        free(pairs);
        return tn_error(TN_ERR_NOMEM, "data file: id index");
    }
    for (long i = 0; i < d->n_atoms; i++) {
        pairs[i][0] = d->atoms[i].id;
        pairs[i][1] = i;
    }
    qsort(pairs, (size_t)d->n_atoms, sizeof *pairs, compare_long); /* sorts by first long */
    for (long i = 0; i < d->n_atoms; i++) {
        d->ids_sorted[i] = pairs[i][0];
        d->ids_order[i] = pairs[i][1];
    }
    free(pairs);
    return TN_OK;
}

static tn_status read_sections(tn_text_reader *r, data_file *d, double lo[3], double hi[3])
{
    int have_box[3] = {0, 0, 0};
    if (!tn_text_next_raw(r)) return tn_error(TN_ERR_INPUT, "%s: empty file", r->path); /* title line */
    /* Header: "N atoms", "N bonds", "N atom types", "lo hi xlo xhi", ... until a section keyword. */
    const char *section = NULL;
    while (tn_text_next(r)) {
        const char *last = r->tokens[r->n_tokens - 1];
        if (r->n_tokens == 2 && strcmp(last, "atoms") == 0) {
            TN_TRY(tn_text_long(r, 0, "atom count", &d->n_atoms));
        } else if (r->n_tokens == 2 && strcmp(last, "bonds") == 0) {
            TN_TRY(tn_text_long(r, 0, "bond count", &d->n_bonds));
        } else if (r->n_tokens == 3 && strcmp(last, "types") == 0 && strcmp(r->tokens[1], "atom") == 0) {
            TN_TRY(tn_text_int(r, 0, "atom type count", &d->n_atom_types));
            if (d->n_atom_types < 1 || d->n_atom_types > 63)
                return tn_text_error(r, "atom type count %d must be in 1..63", d->n_atom_types);
        } else if (r->n_tokens == 4 && (strcmp(last, "xhi") == 0 || strcmp(last, "yhi") == 0 || strcmp(last, "zhi") == 0)) {
            int a = last[0] - 'x';
            TN_TRY(tn_text_double(r, 0, "box low bound", &lo[a]));
            TN_TRY(tn_text_double(r, 1, "box high bound", &hi[a]));
            if (!(hi[a] > lo[a])) return tn_text_error(r, "box %s: high bound must exceed low bound", last);
            have_box[a] = 1;
        } else if (r->n_tokens >= 2 && (strcmp(last, "xy") == 0 || strcmp(last, "yz") == 0 || strcmp(last, "xz") == 0)) {
            return tn_text_error(r, "triclinic boxes are not supported");
        } else if (r->n_tokens >= 2 && strcmp(r->tokens[r->n_tokens - 1], "types") == 0) {
            /* bond/angle/dihedral/improper types: irrelevant */
        } else if (r->n_tokens == 2 && (strcmp(last, "angles") == 0 || strcmp(last, "dihedrals") == 0 ||
                                        strcmp(last, "impropers") == 0)) {
        } else {
            section = r->tokens[0];
            break;
        }
    }
    for (int a = 0; a < 3; a++)
        if (!have_box[a]) return tn_error(TN_ERR_INPUT, "%s: missing box bounds '%clo %chi'", r->path, "xyz"[a], "xyz"[a]);
    if (d->n_atoms <= 0) return tn_error(TN_ERR_INPUT, "%s: the header declares no atoms", r->path);
    if (r->file_size >= 0 && (d->n_atoms > r->file_size / 14 || d->n_bonds > r->file_size / 8))
        return tn_error(TN_ERR_INPUT, "%s: the header declares %ld atoms and %ld bonds, but the file has only %ld bytes",
                        r->path, d->n_atoms, d->n_bonds, r->file_size);
    if (d->n_bonds > d->n_atoms)
        return tn_error(TN_ERR_INPUT, "%s: %ld bonds for %ld atoms: chains and rings of atoms have at most one bond per "
                                      "atom", r->path, d->n_bonds, d->n_atoms);
    d->atoms = calloc((size_t)d->n_atoms, sizeof *d->atoms);
    d->bonds = calloc((size_t)(d->n_bonds > 0 ? d->n_bonds : 1), sizeof *d->bonds);
    if (!d->atoms || !d->bonds) return tn_error(TN_ERR_NOMEM, "%s: cannot allocate %ld atoms", r->path, d->n_atoms);
    int have_velocities = 0;
    while (section) {
        char name[32];
        snprintf(name, sizeof name, "%s", section);
        section = NULL;
        if (!known_section(name))
            return tn_text_error(r, "unknown section '%s' (sections: Atoms, Velocities, Masses, Bonds, Angles, ...)", name);
        int is_atoms = strcmp(name, "Atoms") == 0, is_masses = strcmp(name, "Masses") == 0;
        int is_bonds = strcmp(name, "Bonds") == 0, is_vel = strcmp(name, "Velocities") == 0;
        long count = 0;
        while (tn_text_next(r)) {
            if (r->tokens[0][0] >= 'A' && r->tokens[0][0] <= 'Z') {
                section = r->tokens[0];
                break;
            }
            if (is_masses) {
                int t;
                double m;
                TN_TRY(tn_text_int(r, 0, "atom type", &t));
                TN_TRY(tn_text_double(r, 1, "mass", &m));
                if (t < 1 || t > d->n_atom_types) return tn_text_error(r, "atom type %d out of range", t);
                if (!(m > 0.0)) return tn_text_error(r, "mass %s must be positive", r->tokens[1]);
                d->masses[t] = m;
            } else if (is_atoms) {
                if (count >= d->n_atoms) return tn_text_error(r, "more atoms than the %ld declared", d->n_atoms);
                if (r->n_tokens != 7 && r->n_tokens != 10)
                    return tn_text_error(r, "atom_style full line needs 'id mol type q x y z [ix iy iz]', found %d values",
                                         r->n_tokens);
                data_atom *at = &d->atoms[count++];
                TN_TRY(tn_text_long(r, 0, "atom id", &at->id));
                if (at->id < 1 || at->id > 1000000000000000L)
                    return tn_text_error(r, "atom id %ld must lie in 1..1e15", at->id);
                TN_TRY(tn_text_long(r, 1, "molecule id", &at->mol));
                TN_TRY(tn_text_int(r, 2, "atom type", &at->type));
                if (at->type < 1 || at->type > d->n_atom_types) return tn_text_error(r, "atom type %d out of range", at->type);
                for (int a = 0; a < 3; a++) TN_TRY(tn_text_double(r, 4 + a, "coordinate", &at->x[a]));
                if (r->n_tokens == 10)
                    for (int a = 0; a < 3; a++) TN_TRY(tn_text_int(r, 7 + a, "image flag", &at->image[a]));
            } else if (is_bonds) {
                if (count >= d->n_bonds) return tn_text_error(r, "more bonds than the %ld declared", d->n_bonds);
                if (r->n_tokens != 4) return tn_text_error(r, "bond line needs 'id type atom1 atom2'");
                TN_TRY(tn_text_long(r, 2, "bond atom", &d->bonds[count][0]));
                TN_TRY(tn_text_long(r, 3, "bond atom", &d->bonds[count][1]));
                count++;
            } else if (is_vel) {
                if (!have_velocities) {
                    if (count == 0 && d->atoms_read != d->n_atoms)
                        return tn_text_error(r, "'Velocities' before 'Atoms'");
                    TN_TRY(build_id_index(d));
                    if (!(d->vel_seen = calloc((size_t)d->n_atoms, 1)))
                        return tn_error(TN_ERR_NOMEM, "%s: velocity flags", r->path);
                    have_velocities = 1;
                }
                count++;
                long id, idx;
                if (r->n_tokens != 4) return tn_text_error(r, "velocity line needs 'id vx vy vz', found %d values", r->n_tokens);
                TN_TRY(tn_text_long(r, 0, "atom id", &id));
                idx = find_id(d->ids_sorted, d->ids_order, d->n_atoms, id);
                if (idx < 0) return tn_text_error(r, "velocity of unknown atom id %ld", id);
                if (d->vel_seen[idx]) return tn_text_error(r, "a second velocity line for atom %ld", id);
                d->vel_seen[idx] = 1;
                for (int a = 0; a < 3; a++) TN_TRY(tn_text_double(r, 1 + a, "velocity", &d->atoms[idx].v[a]));
            }
            /* Angles, Dihedrals, ... and coefficient sections are skipped: angles follow from bonds. */
        }
        if (is_atoms) d->atoms_read = count;
        if (is_bonds) d->bonds_read = count;
    }
    if (d->atoms_read != d->n_atoms)
        return tn_error(TN_ERR_INPUT, "%s: %ld atoms declared but %ld found in 'Atoms'", r->path, d->n_atoms, d->atoms_read);
    if (d->bonds_read != d->n_bonds)
        return tn_error(TN_ERR_INPUT, "%s: %ld bonds declared but %ld found in 'Bonds'", r->path, d->n_bonds, d->bonds_read);
    if (have_velocities)
        for (long i = 0; i < d->n_atoms; i++)
            if (!d->vel_seen[i])
                return tn_error(TN_ERR_INPUT, "%s: 'Velocities' has no line for atom %ld (every atom needs one)", r->path,
                                d->atoms[i].id);
    return TN_OK;
}

static tn_status check_bonds(const char *path, data_file *d)
{
    if (!d->ids_sorted) TN_TRY(build_id_index(d));
    for (long b = 0; b < d->n_bonds; b++) {
        long i = find_id(d->ids_sorted, d->ids_order, d->n_atoms, d->bonds[b][0]);
        long j = find_id(d->ids_sorted, d->ids_order, d->n_atoms, d->bonds[b][1]);
        if (i < 0 || j < 0)
            return tn_error(TN_ERR_INPUT, "%s: bond %ld joins unknown atom id %ld", path, b + 1,
                            i < 0 ? d->bonds[b][0] : d->bonds[b][1]);
        const data_atom *x = &d->atoms[i], *y = &d->atoms[j];
        if (x->mol == y->mol && labs(x->id - y->id) > 1) {
            /* the closing bond of a ring (first to last node); checked against the molecule's ends later */
            if (!d->closing && !(d->closing = malloc((size_t)d->n_bonds * sizeof *d->closing)))
                return tn_error(TN_ERR_NOMEM, "%s: closing bonds", path);
            long lo_id = x->id < y->id ? x->id : y->id, hi_id = x->id < y->id ? y->id : x->id;
            d->closing[d->n_closing][0] = x->mol, d->closing[d->n_closing][1] = lo_id, d->closing[d->n_closing][2] = hi_id;
            d->n_closing++;
            continue;
        }
        if (x->mol != y->mol || labs(x->id - y->id) != 1)
            return tn_error(TN_ERR_INPUT,
                            "%s: bond %ld joins atoms %ld (molecule %ld) and %ld (molecule %ld); the MESOCNT layout "
                            "needs bonds between consecutive ids of one molecule (or first to last: a ring)",
                            path, b + 1, x->id, x->mol, y->id, y->mol);
        if (!d->chain_bonds && !(d->chain_bonds = malloc((size_t)d->n_bonds * sizeof *d->chain_bonds)))
            return tn_error(TN_ERR_NOMEM, "%s: bonds", path);
        d->chain_bonds[d->n_chain_bonds++] = x->id < y->id ? x->id : y->id;
    }
    if (d->n_chain_bonds) qsort(d->chain_bonds, (size_t)d->n_chain_bonds, sizeof *d->chain_bonds, compare_long);
    for (long b = 1; b < d->n_chain_bonds; b++)
        if (d->chain_bonds[b] == d->chain_bonds[b - 1])
            return tn_error(TN_ERR_INPUT, "%s: the bond between atoms %ld and %ld is listed twice", path, d->chain_bonds[b],
                            d->chain_bonds[b] + 1);
    return TN_OK;
}

tn_status tn_lammps_data_read(const char *path, const tn_lammps_read_options *opt, tn_system *sys)
{
    tn_box empty = {0};
    tn_system_init(sys, &empty);
    tn_text_reader r;
    TN_TRY(tn_text_open(&r, path));
    data_file d;
    memset(&d, 0, sizeof d);
    double lo[3], hi[3];
    tn_status st = read_sections(&r, &d, lo, hi);
    tn_text_close(&r);
    if (st == TN_OK && d.n_bonds <= 0)
        st = tn_error(TN_ERR_INPUT, "%s: no bonds: in the MESOCNT layout the tubes are the chains of bonds (bonds = "
                                    "segments between consecutive atom ids of a molecule)",
                      path);
    if (st == TN_OK) st = check_bonds(path, &d);
    int type = 0;
    if (st == TN_OK) {
        tn_box box;
        tn_box_set(&box, lo, hi, opt->periodic);
        sys->box = box;
        char what[1100];
        snprintf(what, sizeof what, "%s (xlo xhi / ylo yhi / zlo zhi)", path);
        st = tn_box_check(&box, what);
        if (st == TN_OK) st = tn_system_add_type(sys, opt->n1, opt->n2, &type);
    }
    if (st == TN_OK) {
        qsort(d.atoms, (size_t)d.n_atoms, sizeof *d.atoms, compare_atoms);
        double (*pos)[3] = malloc((size_t)d.n_atoms * sizeof *pos);
        double (*vel)[3] = malloc((size_t)d.n_atoms * sizeof *vel);
        int (*image)[3] = malloc((size_t)d.n_atoms * sizeof *image);
        double *length0 = malloc((size_t)d.n_atoms * sizeof *length0);
        if (!pos || !vel || !image || !length0) st = tn_error(TN_ERR_NOMEM, "%s: tube buffers", path);
        for (long first = 0; st == TN_OK && first < d.n_atoms;) {
            long last = first;
            while (last + 1 < d.n_atoms && d.atoms[last + 1].mol == d.atoms[first].mol) last++;
            int n = (int)(last - first + 1);
            for (int j = 0; j < n; j++) {
                const data_atom *at = &d.atoms[first + j];
                if (j > 0 && at->id != d.atoms[first + j - 1].id + 1)
                    st = tn_error(TN_ERR_INPUT, "%s: molecule %ld: atom ids %ld and %ld are not consecutive", path,
                                  at->mol, d.atoms[first + j - 1].id, at->id);

                for (int a = 0; a < 3; a++) {
                    pos[j][a] = at->x[a];
                    vel[j][a] = at->v[a];
                    image[j][a] = at->image[a];
                }
                length0[j] = opt->segment_length0;
            }
            if (st == TN_OK && n < 2)
                st = tn_error(TN_ERR_INPUT, "%s: molecule %ld has %d atom; a tube needs at least 2 nodes", path,
                              d.atoms[first].mol, n);
            int closed = 0;
            for (long c = 0; c < d.n_closing && st == TN_OK; c++) {
                if (d.closing[c][0] != d.atoms[first].mol) continue;
                if (closed || d.closing[c][1] != d.atoms[first].id || d.closing[c][2] != d.atoms[last].id || n < 3)
                    st = tn_error(TN_ERR_INPUT,
                                  "%s: molecule %ld: bond %ld-%ld neither joins consecutive atoms nor closes a ring "
                                  "of at least 3 atoms (ids %ld..%ld)",
                                  path, d.closing[c][0], d.closing[c][1], d.closing[c][2], d.atoms[first].id,
                                  d.atoms[last].id);
                closed = 1;
            }
            for (int j = 1; j < n && st == TN_OK; j++) { /* every consecutive pair bonded: one chain per molecule */
                long lower = d.atoms[first + j - 1].id;
                if (!bsearch(&lower, d.chain_bonds, (size_t)d.n_chain_bonds, sizeof lower, compare_long))
                    st = tn_error(TN_ERR_INPUT,
                                  "%s: molecule %ld: atoms %ld and %ld have no bond in 'Bonds' (a tube is one chain of "
                                  "bonds; split the molecule or add the bond)",
                                  path, d.atoms[first].mol, lower, lower + 1);
            }
            if (st == TN_OK) {
                st = tn_system_add_tube_ex(sys, type, n, (const double(*)[3])pos, (const int(*)[3])image,
                                           (const double(*)[3])vel, opt->segment_length0 > 0.0 ? length0 : NULL, closed);
                if (st != TN_OK)
                    st = tn_error(st, "%s: molecule %ld (atom ids %ld..%ld): %s", path, d.atoms[first].mol,
                                  d.atoms[first].id, d.atoms[last].id, tn_last_error());
            }
            if (st == TN_OK && opt->use_file_masses) {
                int base = sys->n_nodes - n;
                for (int j = 0; j < n; j++) {
                    double m = d.masses[d.atoms[first + j].type];
                    if (!(m > 0.0)) {
                        st = tn_error(TN_ERR_INPUT, "%s: no mass for atom type %d", path, d.atoms[first + j].type);
                        break;
                    }
                    sys->mass[base + j] = m;
                }
            }
            first = last + 1;
        }
        free(pos);
        free(vel);
        free(image);
        free(length0);
    }
    free(d.atoms);
    free(d.bonds);
    free(d.closing);
    free(d.chain_bonds);
    free(d.vel_seen);
    free(d.ids_sorted);
    free(d.ids_order);
    if (st != TN_OK) tn_system_destroy(sys);
    return st;
}
