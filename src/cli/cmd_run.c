/* moldseg run — scene → export → field cache → DEM → report [→ compare]. */
#include "cli/cli.h"
#include "common/clock.h"

#include "moldseg/moldseg.h"

#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

void ms_cli_help_run(FILE *out)
{
    fprintf(out, "usage: moldseg run SCENE.ini [options]\n"
           "\n"
           "  --set SECTION.KEY=VALUE  override a scene key (repeatable)\n"
           "  --dry-run                check scene and export, print the derived numbers\n"
           "                           (phi_v, mass, v_c, k, dt, steps, expected beads); no stepping\n"
           "  --json FILE              write the result (or the plan) as JSON\n"
           "  --csv FILE               write the per-quarter table as CSV\n"
           "  --plot FILE.png|FILE.svg plot the content along the flow path (quarters with\n"
           "                           +- standard error over seeds, finer bins, measured\n"
           "                           mean +- sd with --measured, nominal); the extension\n"
           "                           picks the format\n"
           "  --measured SHEET.csv     compare with a burnoff sheet (RMSE, Eq. 3); .csv or .xlsx\n"
           "  --sheet NAME             the sheet of an .xlsx --measured (default: the first)\n"
           "  --mixture LABEL          pick this mixture from the sheet (default: [case] mixture)\n"
           "  --rate CM3_S             pick this injection rate from the sheet\n"
           "                           (default: [process] injection_rate_cm3_s)\n"
           "  --skip-bad-rows          skip unusable sheet rows (listed) instead of failing\n"
           "  --checkpoint FILE        write the run's whole state (every seed) to FILE (HDF5,\n"
           "                           written whole or not at all) when SIGINT/SIGTERM stops\n"
           "                           it, and with --checkpoint-every also periodically\n"
           "  --checkpoint-every SECONDS  a checkpoint every SECONDS of simulated time (not\n"
           "                           wall time: the first step boundary at or after each\n"
           "                           multiple of SECONDS)\n"
           "  --resume FILE            continue the run from checkpoint FILE; the scene, its\n"
           "                           --set overrides and the export must be those it was\n"
           "                           written with; the report is the same bytes as the\n"
           "                           uninterrupted run's (FILE may also be --checkpoint)\n"
           "  --particles FILE.h5      write the beads over time for ParaView: FILE.h5 and its\n"
           "                           XDMF sidecar FILE.xmf (open that; the first seed only;\n"
           "                           written whole or not at all; the report is unchanged)\n"
           "  --content-map FILE.h5    write the filler content (wt%%) over (x, zeta) at the end\n"
           "                           on the export's stations and layers, the seeds pooled:\n"
           "                           FILE.h5 and its XDMF sidecar FILE.xmf (for ParaView, or\n"
           "                           a simulator's local filler content; the report is\n"
           "                           unchanged)\n"
           "  --map-plot FILE.png|FILE.svg  the same content map drawn: x against zeta,\n"
           "                           each cell coloured by its wt%%\n"
           "  --every SECONDS          simulated seconds between --particles frames (default:\n"
           "                           50 frames over the run; at most one a step)\n"
           "  --quiet                  no progress line (shown when stderr is a terminal) and\n"
           "                           no timing line on stderr\n"
           "  --verbose                time per stage and per bead-step in the output and the "
           "JSON\n"
           "  --help\n"
           "\n"
           "scene keys ([section] key: meaning (default); unit, values):\n");
    const struct ms_scene_key_info *k;
    size_t n = ms_scene_keys(&k);
    for (size_t i = 0; i < n; i++)
        fprintf(out, "  [%s] %s: %s%s%s%s%s\n", k[i].section, k[i].key, k[i].help,
                k[i].unit[0] || k[i].range[0] ? "; " : "", k[i].unit,
                k[i].unit[0] && k[i].range[0] ? ", " : "", k[i].range);
    const struct ms_scheme *const *sch;
    const struct ms_capture_rule *const *cap;
    size_t ns = ms_schemes(&sch), nc = ms_capture_rules(&cap);
    fprintf(out, "\ntime-step schemes ([numerics] scheme):\n");
    for (size_t i = 0; i < ns; i++)
        fprintf(out, "  %s: %s\n", sch[i]->name, sch[i]->help);
    fprintf(out, "capture rules ([numerics] capture):\n");
    for (size_t i = 0; i < nc; i++)
        fprintf(out, "  %s: %s\n", cap[i]->name, cap[i]->help);
}

struct run_opts {
    const char *json, *csv, *measured, *mixture;
    const char *sheet; /* --sheet: of an .xlsx --measured */
    const char *checkpoint, *resume;
    const char *plot; /* --plot FILE.png|FILE.svg */
    double rate, checkpoint_every_s; /* every: simulated seconds, 0: at a stop only */
    int dry, skip_bad, quiet, verbose;
    const char *particles;           /* --particles FILE.h5 (NULL: none) */
    double every_s;                  /* --every: simulated seconds, 0: the default */
    const char *content_map;         /* --content-map FILE.h5 (NULL: none) */
    const char *map_plot;            /* --map-plot FILE.png|.svg (NULL: none) */
};

/* The run's identity for checkpoints: the effective scene and the export. */
/* Where the human report goes: standard output, unless --json - or --csv -
 * put machine output there (then stderr, so that the output parses). */
static FILE *human_out(const struct run_opts *o)
{
    int machine = (o->json && strcmp(o->json, "-") == 0) || (o->csv && strcmp(o->csv, "-") == 0);
    return machine ? stderr : stdout;
}

struct run_identity {
    char scene[32768];
    char export_files[16384];
};

static int make_identity(const struct ms_scene *scene, struct run_identity *id)
{
    const char *paths[MS_SCENE_MAX_FILES];
    for (size_t i = 0; i < scene->n_files; i++)
        paths[i] = scene->files[i];
    int rc = ms_scene_describe(scene, id->scene, sizeof id->scene);
    return rc ? rc
              : ms_export_files_identity(paths, scene->n_files, id->export_files,
                                         sizeof id->export_files);
}

/* The progress line on a terminal: simulated time, beads, bead-steps per
 * second and the time left, rewritten in place (stderr only). */
struct progress_line {
    double wall0, t0;          /* wall clock and simulated time at the start */
    int shown;
};

static void show_progress(void *arg, double t, double end, size_t beads,
                          unsigned long long bead_steps)
{
    struct progress_line *pl = arg;
    double wall = ms_now_s() - pl->wall0;
    if (isnan(pl->t0))
        pl->t0 = t;
    if (!(wall > 0.0))
        return;
    char eta[32] = "-";
    if (t > pl->t0 && end > t) {
        double left = wall * (end - t) / (t - pl->t0);
        snprintf(eta, sizeof eta, "%d:%02d", (int)(left / 60), (int)fmod(left, 60.0));
    }
    fprintf(stderr, "\rmoldseg: t = %.4g / %.4g s (%.1f %%), %zu beads, %.3g M bead-steps/s, "
                    "%s left\033[K",
            t, end, end > 0 ? 100.0 * t / end : 0.0, beads, 1e-6 * (double)bead_steps / wall,
            eta);
    fflush(stderr);
    pl->shown = 1;
}

/* --particles FILE.h5 [--every SECONDS]: the beads over time for ParaView
 * (src/vis); the option's parts, wired into the run below. */
static int particles_every(const char *arg, double *every_s)
{
    char *end;
    errno = 0;
    *every_s = strtod(arg, &end);
    if (end == arg || *end || errno || !(*every_s > 0) || !isfinite(*every_s))
        return ms_cli_usage("run", "--every needs a positive number of simulated seconds");
    return 0;
}

static int particles_begin(const struct run_opts *o, const struct ms_scene *scene,
                           struct ms_run_options *ro, ms_vis_particles **vp)
{
    int rc = ms_vis_particles_open(o->particles, scene->seed, scene->seeds ? scene->seeds : 1, vp);
    ro->snapshot = rc ? NULL : ms_vis_particles_snapshot;
    ro->snapshot_arg = *vp;
    ro->snapshot_every_s = o->every_s;
    return rc;
}

/* The particles file closed (written only when rc is MS_OK); its frame
 * count and write time for the line said once every output is in place. */
static int particles_end(ms_vis_particles *vp, int rc, size_t *frames, double *write_s)
{
    if (!vp)
        return rc;
    double t0 = ms_now_s();
    ms_vis_particles_stats(vp, frames, write_s);
    rc = ms_vis_particles_close(vp, rc);
    *write_s += ms_now_s() - t0;
    return rc;
}

static void particles_said(const struct run_opts *o, size_t frames, double write_s)
{
    char xmf[4096];
    struct stat st;
    if (!o->quiet && ms_vis_sidecar_path(o->particles, xmf, sizeof xmf) == 0 &&
        stat(o->particles, &st) == 0)
        fprintf(stderr, "moldseg: %zu particle frame(s) written to %s (%.2f MB, %.3f s) and %s; "
                        "open %s in ParaView\n", frames, o->particles, (double)st.st_size / 1e6,
                write_s, xmf, xmf);
}

/* The run's snapshots: the particles file's frames and, at the end, the
 * content map of every seed (both optional). */
struct snapshots {
    ms_vis_particles *vp;
    const ms_fields *fields;
    int want_map, have_map;
    struct ms_content_map map;
};

static int take_snapshot(void *arg, const ms_sim *const *sims, size_t n)
{
    struct snapshots *sn = arg;
    int rc = sn->vp ? ms_vis_particles_snapshot(sn->vp, sims, n) : MS_OK;
    int done = n > 0;
    for (size_t k = 0; k < n; k++)
        done &= ms_sim_done(sims[k]);
    if (!rc && sn->want_map && done) {
        ms_report_content_map_clear(&sn->map);
        sn->have_map = 0;
        if (!(rc = ms_report_content_map(sims, n, sn->fields, &sn->map)))
            sn->have_map = 1;
    }
    return rc;
}

static int simulate(const struct ms_scene *scene, const ms_fields *fields,
                    const struct run_opts *o, const struct ms_burnoff *sheet,
                    const struct run_identity *id)
{
    const struct ms_burnoff_group *group = NULL;
    int rc = MS_OK;
    if (sheet)
        rc = ms_burnoff_select(sheet, o->measured, o->mixture ? o->mixture : scene->mixture,
                               o->rate > 0 ? o->rate : scene->injection_rate_m3_s * 1e6, &group);
    if (rc)
        return rc;
    struct ms_report rep;
    clock_t c0 = clock();
    struct ms_run_options ro = {.checkpoint = o->checkpoint,
                                .checkpoint_every_s = o->checkpoint_every_s,
                                .resume = o->resume,
                                .id = {.scene = id->scene, .export_files = id->export_files}};
    /* a progress line only for a person watching a terminal */
    struct progress_line pl = {.wall0 = ms_now_s(), .t0 = NAN};
    if (!o->quiet && isatty(STDERR_FILENO)) {
        ro.progress = show_progress;
        ro.progress_arg = &pl;
    }
    ms_vis_particles *vp = NULL;
    if (o->particles && (rc = particles_begin(o, scene, &ro, &vp)))
        return rc;
    /* the content map from the end's snapshot (alone: no other snapshot
     * than the start's and the end's) */
    int want_map = o->content_map || o->map_plot;
    struct snapshots sn = {.vp = vp, .fields = fields, .want_map = want_map};
    if (want_map) {
        ro.snapshot = take_snapshot;
        ro.snapshot_arg = &sn;
        if (!vp)
            ro.snapshot_every_s = INFINITY;
    }
    rc = ms_run_seeds(scene, fields, scene->threads, &ro, &rep);
    if (pl.shown)
        fprintf(stderr, "\r\033[K"); /* the line goes; the summary follows */
    double cpu_s = (double)(clock() - c0) / CLOCKS_PER_SEC;
    rep.timings = o->verbose;
    if (!rc && group)
        rc = ms_report_compare(&rep, group);
    if (!rc) {
        FILE *human = human_out(o);
        fprintf(human, "moldseg run: %s\n", scene->name[0] ? scene->name : scene->path);
        ms_report_print(&rep, human);
        /* CPU time of this process, per bead-step of this process */
        unsigned long long work = rep.counts.bead_steps - rep.resumed_bead_steps;
        if (!o->quiet && rep.resumed_at_s >= 0)
            fprintf(stderr, "moldseg: resumed from %s at t = %.6g s\n", o->resume,
                    rep.resumed_at_s);
        struct stat ck_st;
        if (!o->quiet && o->checkpoint && rep.checkpoints && stat(o->checkpoint, &ck_st) == 0)
            fprintf(stderr, "moldseg: %zu checkpoint(s) written to %s (%.2f MB, %.3f s each)\n",
                    rep.checkpoints, o->checkpoint, (double)ck_st.st_size / 1e6,
                    rep.checkpoint_write_s / (double)rep.checkpoints);
        else if (!o->quiet && o->checkpoint)
            fprintf(stderr, "moldseg: no checkpoint written to %s (%s)\n", o->checkpoint,
                    o->checkpoint_every_s > 0 ? "no checkpoint time before the end"
                                              : "one is written when a signal stops the run; "
                                                "--checkpoint-every adds periodic ones");
        if (!o->quiet)
            fprintf(stderr,
                    "moldseg: %zu seed(s), %lu steps each, %zu beads, %lu pair-list rebuilds, "
                    "%.2f s CPU, %.1f ns CPU per bead-step%s\n",
                    rep.seeds, rep.counts.steps, rep.counts.inserted, rep.counts.pair_rebuilds,
                    cpu_s, work ? 1e9 * cpu_s / (double)work : 0.0,
                    rep.resumed_at_s >= 0 ? " (since the resume)" : "");
    }
    /* every output of the run together: when one fails, none is left
     * (output.h, a set of outputs) */
    ms_output_set_begin();
    if (!rc && o->json)
        rc = ms_report_write_json(&rep, o->json);
    if (!rc && o->csv)
        rc = ms_report_write_csv(&rep, o->csv);
    if (!rc && o->plot)
        rc = ms_plot_report(&rep, o->plot, NULL);
    if (!rc && o->content_map)
        rc = sn.have_map ? ms_vis_content_map_write(&sn.map, o->content_map)
                         : ms_error(MS_ERR_RUN, "--content-map: the run did not reach its end");
    if (!rc && o->map_plot)
        rc = sn.have_map ? ms_plot_content_map(&sn.map, o->map_plot, scene->name)
                         : ms_error(MS_ERR_RUN, "--map-plot: the run did not reach its end");
    size_t frames = 0;
    double write_s = 0;
    rc = particles_end(vp, rc, &frames, &write_s);
    rc = ms_output_set_end(rc);
    if (!rc && vp)
        particles_said(o, frames, write_s);
    char xmf[4096];
    if (!rc && o->content_map && !o->quiet &&
        ms_vis_sidecar_path(o->content_map, xmf, sizeof xmf) == 0)
        fprintf(stderr, "moldseg: content map (%zu x %zu cells) written to %s and %s\n",
                sn.map.nx, sn.map.nl, o->content_map, xmf);
    ms_report_content_map_clear(&sn.map);
    ms_report_clear(&rep);
    return rc;
}

/* The outputs, before any work: writable, not an input, not each other. */
static int check_outputs(const struct run_opts *o, const struct ms_scene *scene, const char *path)
{
    const char *inputs[MS_SCENE_MAX_FILES + 3];
    size_t n = 0;
    inputs[n++] = path;
    inputs[n++] = o->measured;
    for (size_t i = 0; i < scene->n_files; i++)
        inputs[n++] = scene->files[i];
    static struct ms_cli_output out[9];
    out[0] = (struct ms_cli_output){.opt = "--checkpoint", .path = o->checkpoint};
    /* the checkpoint may be the file resumed from (read whole before any
     * checkpoint is written), the report may not */
    int rc = ms_cli_output_check(&out[0], inputs, n);
    if (rc)
        return rc;
    if (o->checkpoint && strcmp(out[0].resolved, "-") == 0)
        return ms_error(MS_ERR_INPUT, "--checkpoint -: a checkpoint cannot go to standard "
                        "output; give a file");
    inputs[n++] = o->resume;
    /* the particles file and its XDMF sidecar */
    if (o->particles && (rc = ms_vis_particles_check(o->particles, inputs, n)))
        return rc;
    if (o->content_map && (rc = ms_vis_content_map_check(o->content_map, inputs, n)))
        return rc;
    out[1] = (struct ms_cli_output){.opt = "--particles", .path = o->particles};
    out[2] = (struct ms_cli_output){.opt = "--json", .path = o->json};
    out[3] = (struct ms_cli_output){.opt = "--csv", .path = o->csv};
    out[4] = (struct ms_cli_output){.opt = "--plot", .path = o->plot};
    out[5] = (struct ms_cli_output){.opt = "--content-map", .path = o->content_map};
    /* the two sidecars, not each other's or another output's file */
    static char side[2][4096];
    const char *h5[2] = {o->content_map, o->particles};
    for (int k = 0; k < 2; k++)
        if (h5[k] && (rc = ms_vis_sidecar_path(h5[k], side[k], sizeof side[k])))
            return rc;
    out[6] = (struct ms_cli_output){.opt = "--content-map (its XDMF sidecar)",
                                    .path = o->content_map ? side[0] : NULL};
    out[7] = (struct ms_cli_output){.opt = "--particles (its XDMF sidecar)",
                                    .path = o->particles ? side[1] : NULL};
    out[8] = (struct ms_cli_output){.opt = "--map-plot", .path = o->map_plot};
    for (size_t k = 1; k < 9; k++)
        if ((rc = ms_cli_output_check(&out[k], inputs, n)))
            return rc;
    return ms_cli_outputs_distinct(out, 9);
}

int ms_cli_run(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"set", required_argument, NULL, 's'},      {"dry-run", no_argument, NULL, 'n'},
        {"json", required_argument, NULL, 'j'},     {"csv", required_argument, NULL, 'c'},
        {"measured", required_argument, NULL, 'm'}, {"mixture", required_argument, NULL, 'x'},
        {"rate", required_argument, NULL, 'r'},     {"skip-bad-rows", no_argument, NULL, 'k'},
        {"quiet", no_argument, NULL, 'q'},          {"verbose", no_argument, NULL, 'v'},
        {"checkpoint", required_argument, NULL, 'C'},
        {"checkpoint-every", required_argument, NULL, 'E'},
        {"resume", required_argument, NULL, 'R'},   {"help", no_argument, NULL, 'h'},
        {"plot", required_argument, NULL, 'P'},
        {"sheet", required_argument, NULL, 'S'},
        {"particles", required_argument, NULL, 'X'}, {"every", required_argument, NULL, 'V'},
        {"content-map", required_argument, NULL, 'M'},
        {"map-plot", required_argument, NULL, 'Z'},
        {NULL, 0, NULL, 0}};
    struct run_opts o = {0};
    const char *sets[256];
    size_t nsets = 0;
    int c;
    optind = 1;
    while ((c = ms_cli_getopt(argc, argv, "", longopts)) != -1) {
        switch (c) {
        case 's':
            if (nsets == sizeof sets / sizeof sets[0])
                return ms_cli_usage("run", "too many --set");
            sets[nsets++] = optarg;
            break;
        case 'n': o.dry = 1; break;
        case 'j': o.json = optarg; break;
        case 'c': o.csv = optarg; break;
        case 'm': o.measured = optarg; break;
        case 'S': o.sheet = optarg; break;
        case 'x': o.mixture = optarg; break;
        case 'r': {
            int usage = ms_cli_parse_rate("run", optarg, &o.rate);
            if (usage)
                return usage;
            break;
        }
        case 'k': o.skip_bad = 1; break;
        case 'q': o.quiet = 1; break;
        case 'v': o.verbose = 1; break;
        case 'C': o.checkpoint = optarg; break;
        case 'R': o.resume = optarg; break;
        case 'P': o.plot = optarg; break;
        case 'E': {
            char *end;
            errno = 0;
            o.checkpoint_every_s = strtod(optarg, &end);
            if (end == optarg || *end || errno || !(o.checkpoint_every_s > 0) ||
                !isfinite(o.checkpoint_every_s))
                return ms_cli_usage("run", "--checkpoint-every needs a positive number of "
                                           "simulated seconds");
            break;
        }
        case 'X': o.particles = optarg; break;
        case 'M': o.content_map = optarg; break;
        case 'Z': o.map_plot = optarg; break;
        case 'V': {
            int usage = particles_every(optarg, &o.every_s);
            if (usage)
                return usage;
            break;
        }
        case 'h': ms_cli_help_run(stdout); return 0;
        default: return ms_cli_bad_option("run", c, argv, longopts);
        }
    }
    if (optind + 1 != argc)
        return ms_cli_usage("run", optind >= argc ? "missing SCENE.ini" : "one scene at a time");
    if (o.checkpoint_every_s > 0 && !o.checkpoint)
        return ms_cli_usage("run", "--checkpoint-every needs --checkpoint FILE");
    if (o.dry && (o.checkpoint || o.resume))
        return ms_cli_usage("run", "--dry-run does not step: no --checkpoint or --resume");
    if (o.dry && o.plot)
        return ms_cli_usage("run", "--dry-run does not step: nothing to --plot");
    if (o.sheet && !o.measured)
        return ms_cli_usage("run", "--sheet names a sheet of --measured: give --measured");
    if (o.every_s > 0 && !o.particles)
        return ms_cli_usage("run", "--every needs --particles FILE.h5");
    if (o.dry && (o.content_map || o.map_plot))
        return ms_cli_usage("run", "--dry-run does not step: no --content-map or --map-plot");
    if (o.dry && o.particles)
        return ms_cli_usage("run", "--dry-run does not step: no --particles");

    struct ms_scene scene;
    ms_scene_init(&scene);
    int rc = ms_scene_load(&scene, argv[optind]);
    for (size_t i = 0; !rc && i < nsets; i++)
        rc = ms_scene_set(&scene, sets[i]);
    if (!rc)
        rc = ms_scene_validate(&scene);
    if (rc)
        return ms_cli_fail(rc);

    if ((rc = check_outputs(&o, &scene, argv[optind])))
        return ms_cli_fail(rc);
    /* the identity of the run (scene, export) for checkpoints; a resumed
     * checkpoint is checked against it before the export is read */
    static struct run_identity id;
    if ((o.checkpoint || o.resume) && (rc = make_identity(&scene, &id)))
        return ms_cli_fail(rc);
    if (o.resume && (rc = ms_sim_checkpoint_check(o.resume, scene.seeds ? scene.seeds : 1,
                                                  &(struct ms_run_identity){
                                                      .scene = id.scene,
                                                      .export_files = id.export_files})))
        return ms_cli_fail(rc);
    struct ms_burnoff *sheet = NULL;
    if (o.measured && (rc = ms_burnoff_read_sheet(o.measured, o.sheet, o.skip_bad, &sheet)))
        return ms_cli_fail(rc);
    for (size_t i = 0; sheet && i < sheet->nskipped; i++)
        fprintf(stderr, "moldseg: skipped %s\n", sheet->skipped[i]);

    ms_fields *fields = NULL;
    char summary[1024];
    rc = ms_run_load_fields(&scene, summary, sizeof summary, &fields);
    if (!rc && !o.quiet && summary[0])
        fprintf(stderr, "moldseg: import: %s\n", summary);
    if (!rc && o.dry) {
        struct ms_plan plan;
        rc = ms_dem_plan(&scene, fields, &plan);
        double ns = NAN;
        unsigned long long calib = 0;
        unsigned long csteps = 0;
        /* the run time from the planned bead-steps and their cost here */
        if (!rc)
            rc = ms_sim_measure_cost(&scene, fields, 0.3, &ns, &calib, &csteps);
        if (!rc) {
            FILE *human = human_out(&o);
            fprintf(human, "moldseg run --dry-run: %s\n", scene.name[0] ? scene.name : scene.path);
            ms_plan_print(&plan, &scene, human);
            size_t seeds = scene.seeds ? scene.seeds : 1;
            /* the cost measured on the first steps, which carry fewer
             * beads: each step's fixed work weighs more there, so the
             * figure is rather high than low */
            double cpu_seed = 1e-9 * ns * plan.planned_bead_steps;
            fprintf(human, "estimate       %.0f s CPU a seed", cpu_seed);
            if (seeds > 1)
                fprintf(human, ", %.0f s for the %zu seeds", cpu_seed * (double)seeds, seeds);
            fprintf(human, " (%.3g bead-steps planned a seed x %.0f ns CPU a bead-step, as the "
                    "first %lu steps took: %llu bead-steps); likely high, as those steps "
                    "carry fewer beads\n", plan.planned_bead_steps, ns, csteps, calib);
        }
        if (!rc && o.json)
            rc = ms_plan_write_json(&plan, &scene, o.json);
    } else if (!rc) {
        rc = simulate(&scene, fields, &o, sheet, &id);
    }
    ms_fields_free(fields);
    ms_burnoff_free(sheet);
    return rc ? ms_cli_fail(rc) : 0;
}
