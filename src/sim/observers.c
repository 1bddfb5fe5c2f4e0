#include "sim/observers.h"
#include "core/error.h"
#include "core/util.h"
#include "io/lammps.h"
#include "io/thermo.h"
#include "parallel/comm.h"
#include <errno.h>
#include <string.h>

tn_status tn_log_file_open(tn_log_file *log, const char *path, int append, const char *what)
{
    log->path = path;
    if (tn_comm_world_rank() != 0) { /* a distributed run's files are rank 0's */
        log->file = NULL;
        return TN_OK;
    }
    log->file = fopen(path, append ? "a" : "w");
    if (!log->file) return tn_error(TN_ERR_IO, "%s: cannot open %s for writing: %s", path, what, strerror(errno));
    return TN_OK;
}

tn_status tn_log_file_check(tn_log_file *log, int flush)
{
    if (!log->file) return TN_OK;
    if ((flush && fflush(log->file) != 0) || ferror(log->file)) /* errno: of the failed flush or write */
        return tn_error(TN_ERR_IO, "%s: write failed: %s (the run stops; resume from the last checkpoint)", log->path,
                        errno ? strerror(errno) : "I/O error");
    return TN_OK;
}

tn_status tn_log_file_close(tn_log_file *log, tn_status status)
{
    if (!log->file) return status;
    tn_status st = tn_log_file_check(log, 1);
    if (fclose(log->file) != 0 && st == TN_OK) st = tn_error(TN_ERR_IO, "%s: write failed: %s", log->path, strerror(errno));
    log->file = NULL;
    return status != TN_OK ? status : st;
}

/* ---- thermo ---- */

static tn_status thermo_row(tn_observer *self, const tn_run *run)
{
    tn_thermo_log *t = (tn_thermo_log *)self;
    tn_status st = TN_OK;
    if (t->log.file) {
        tn_thermo_csv_row(t->log.file, &run->row);
        st = tn_log_file_check(&t->log, 0);
    }
    return tn_run_agree(run, st);
}

static tn_status thermo_begin(tn_observer *self, const tn_run *run)
{
    tn_thermo_log *t = (tn_thermo_log *)self;
    if (!t->write_start) return TN_OK;
    if (run->row_step != run->sys->step)
        return tn_error(TN_ERR_INPUT, "thermo log: the run did not evaluate the starting energies");
    if (t->log.file) tn_thermo_csv_header(t->log.file);
    return thermo_row(self, run);
}

tn_status tn_thermo_log_open(tn_thermo_log *t, const char *path, long every, int resumed)
{
    memset(t, 0, sizeof *t);
    t->base = (tn_observer){.every = every, .needs = {.energy = 1, .virial = 1}, .begin = thermo_begin,
                            .observe = thermo_row};
    t->write_start = !resumed;
    return tn_log_file_open(&t->log, path, resumed, "the thermo log");
}

/* ---- dump ---- */

static tn_status dump_frame(tn_observer *self, const tn_run *run)
{
    tn_dump_log *d = (tn_dump_log *)self;
    const tn_system *whole;
    TN_TRY(tn_run_whole(run, &whole));
    tn_status st = TN_OK;
    if (d->log.file) {
        st = tn_lammps_dump_frame(d->log.file, whole);
        if (st == TN_OK) st = tn_log_file_check(&d->log, 0);
        if (st != TN_OK && tn_log_file_check(&d->log, 1) == TN_OK) /* not a write error: name the file */
            st = tn_error(st, "%s: %s", d->log.path, tn_last_error());
    }
    return tn_run_agree(run, st);
}

static tn_status dump_begin(tn_observer *self, const tn_run *run)
{
    return ((tn_dump_log *)self)->write_start ? dump_frame(self, run) : TN_OK;
}

tn_status tn_dump_log_open(tn_dump_log *d, const char *path, long every, int resumed)
{
    memset(d, 0, sizeof *d);
    d->base = (tn_observer){.every = every, .needs = {.energy = 1, .node_energy = 1}, .begin = dump_begin,
                            .observe = dump_frame};
    d->write_start = !resumed;
    return tn_log_file_open(&d->log, path, resumed, "the dump");
}

/* ---- checkpoint ---- */

static tn_status checkpoint_write(tn_observer *self, const tn_run *run)
{
    tn_checkpointer *c = (tn_checkpointer *)self;
    const tn_system *whole;
    TN_TRY(tn_run_whole(run, &whole));
    tn_status st = TN_OK;
    for (int k = 0; k < c->n_flush && st == TN_OK; k++) st = tn_log_file_check(c->flush[k], 1);
    c->meta->forces_valid = 1; /* a step leaves the forces of its positions in sys->force */
    if (st == TN_OK && tn_run_writes(run)) st = tn_checkpoint_write(c->path, whole, c->meta);
    /* a run resumed from here decomposes the sample anew at its first step: so does this one */
    run->md->exchange_pending = 1;
    return tn_run_agree(run, st);
}

void tn_checkpointer_init(tn_checkpointer *c, const char *path, long every, tn_checkpoint_meta *meta)
{
    memset(c, 0, sizeof *c);
    c->base = (tn_observer){.every = every, .at_end = 1, .observe = checkpoint_write};
    c->path = path;
    c->meta = meta;
}

tn_status tn_checkpointer_add_log(tn_checkpointer *c, tn_log_file *log)
{
    if (c->n_flush >= TN_CHECKPOINT_MAX_LOGS)
        return tn_error(TN_ERR_INPUT, "checkpoint: more than %d logs to flush", TN_CHECKPOINT_MAX_LOGS);
    c->flush[c->n_flush++] = log;
    return TN_OK;
}

/* ---- progress ---- */

static tn_status progress_report(tn_observer *self, const tn_run *run)
{
    tn_progress *p = (tn_progress *)self;
    const tn_system *sys = run->sys;
    if (!tn_run_writes(run)) return TN_OK;
    double elapsed = tn_wall_time() - run->wall_start;
    double steps = (double)(sys->step - run->first_step);
    double rate = steps / (elapsed > 0 ? elapsed : 1e-9);
    tn_progress_info info = {.step = sys->step, .first_step = run->first_step, .last_step = run->last_step,
                             .time = sys->time, .steps_per_s = rate, .node_steps_per_s = rate * (double)run->total_nodes,
                             .ns_per_day = rate * run->md->params.dt * 1e-3 * 86400.0,
                             .eta_s = (run->last_step - sys->step) / (rate > 0 ? rate : 1e-9),
                             .total_energy = run->row_step == sys->step ? run->row.total : 0.0,
                             .final = sys->step == run->last_step};
    p->report(p->ctx, &info);
    return TN_OK;
}

void tn_progress_init(tn_progress *p, double seconds, tn_progress_fn report, void *ctx)
{
    memset(p, 0, sizeof *p);
    p->base = (tn_observer){.every_seconds = seconds, .at_end = 1, .needs = {.energy = 1}, .observe = progress_report};
    p->report = report;
    p->ctx = ctx;
}
