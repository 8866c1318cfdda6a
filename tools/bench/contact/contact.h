/* bench_contact — the contact-throughput scene of the peer benchmark
 * (tools/bench/lammps-contact.in, liggghts-contact.in): the same scene as
 * the LAMMPS and LIGGGHTS inputs there, run by a periodic contact kernel
 * of its own. A tool, not part of libmoldseg: the simulator never runs
 * this kernel, so its throughput is the kernel's, not a flow run's. */
#ifndef BENCH_CONTACT_H
#define BENCH_CONTACT_H

#include <stddef.h>

/* Beads on a simple cubic lattice filling a periodic cube, velocities
 * uniform in [-1, 1] m/s per component drawn as the peers draw them,
 * linear springs without damping, velocity Verlet. Units SI. */
struct bench_contact_scene {
    double lattice_m, box_m, diameter_m, density_kg_m3, stiffness_N_m, time_step_s, skin_m;
    unsigned long steps, thermo_every;
    int seed;                          /* of the velocities (LAMMPS RanMars) */
    unsigned threads;                  /* 1 or 2; the same bytes either way */
    int simd;                          /* 1: the pair search's vector scan where the
                                        * processor has one (AVX-512); 0: the plain
                                        * loop; the same bytes either way */
};
/* The scene of tools/bench/lammps-contact.in. */
void bench_contact_default(struct bench_contact_scene *s);

#define BENCH_CONTACT_THERMO_MAX 64
struct bench_contact_result {
    size_t n;
    unsigned long steps, rebuilds;
    unsigned threads;
    int simd;                          /* 1: the vector scan ran */
    double seconds;                    /* wall time of the steps (setup not counted) */
    double particle_steps_per_s;
    double bytes_per_bead;             /* memory the kernel holds, per bead */
    size_t n_thermo;
    unsigned long thermo_step[BENCH_CONTACT_THERMO_MAX];
    double thermo_ke_J[BENCH_CONTACT_THERMO_MAX];       /* sum m v^2 / 2 */
    double thermo_contacts[BENCH_CONTACT_THERMO_MAX];   /* contacts per particle */
};
/* MS_OK, or an MS_ERR_* code (moldseg/error.h) with its message set:
 * MS_ERR_INPUT for a scene it cannot run, MS_ERR_NOMEM. */
int bench_contact_run(const struct bench_contact_scene *s, struct bench_contact_result *r);

#endif /* BENCH_CONTACT_H */
