/* Tests of the contact benchmark kernel (contact.h): the peers' scene as
 * LAMMPS runs it, one and two threads the same bytes. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
/* cmocka needs the four headers above first */
#include <cmocka.h>

#include "contact.h"

#include "moldseg/error.h"

#include <math.h>

/* The contact benchmark runs the peers' scene: its velocities are the ones
 * LAMMPS draws (kinetic energy at step 0: sum m v^2 / 2 of 110,592 beads),
 * and at step 500 its kinetic energy is LAMMPS' 2.98065e-5 J (the value
 * the peer benchmark's notes give) with about 0.42 contacts per particle. */
static void bench_contact_matches_the_peers(void **state)
{
    (void)state;
    struct bench_contact_scene sc;
    bench_contact_default(&sc);
    sc.steps = 500;
    struct bench_contact_result r;
    assert_int_equal(bench_contact_run(&sc, &r), MS_OK);
    assert_int_equal(r.n, 110592);
    assert_int_equal(r.n_thermo, 2);
    assert_true(r.thermo_step[1] == 500);
    assert_true(fabs(r.thermo_ke_J[1] - 2.98065e-5) < 2e-10);
    assert_true(fabs(r.thermo_contacts[1] - 0.42) < 0.01);
    assert_true(r.thermo_contacts[0] == 0.0); /* lattice spacing above d */
    assert_true(r.rebuilds > 50 && r.rebuilds < 500);
    assert_true(r.bytes_per_bead < 200.0);
    /* two threads: the same bytes */
    struct bench_contact_result r2;
    sc.threads = 2;
    assert_int_equal(bench_contact_run(&sc, &r2), MS_OK);
    assert_int_equal(r2.rebuilds, r.rebuilds);
    assert_memory_equal(r2.thermo_ke_J, r.thermo_ke_J, r.n_thermo * sizeof(double));
    assert_memory_equal(r2.thermo_contacts, r.thermo_contacts, r.n_thermo * sizeof(double));
    /* the plain loop of the pair search: the same bytes as the vector scan
     * (where this processor has one; else both ran the plain loop) */
    struct bench_contact_result r3;
    sc.threads = 1;
    sc.simd = 0;
    assert_int_equal(bench_contact_run(&sc, &r3), MS_OK);
    assert_false(r3.simd);
    if (!r.simd)
        print_message("bench_contact: no AVX-512 here, the vector scan was not compared\n");
    assert_int_equal(r3.rebuilds, r.rebuilds);
    assert_memory_equal(r3.thermo_ke_J, r.thermo_ke_J, r.n_thermo * sizeof(double));
    assert_memory_equal(r3.thermo_contacts, r.thermo_contacts, r.n_thermo * sizeof(double));
}

/* A scene without beads is refused by name, not run. */
static void bench_contact_refuses_an_empty_box(void **state)
{
    (void)state;
    struct bench_contact_scene sc;
    bench_contact_default(&sc);
    sc.box_m = 0.5 * sc.lattice_m;
    struct bench_contact_result r;
    assert_int_equal(bench_contact_run(&sc, &r), MS_ERR_INPUT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(bench_contact_matches_the_peers),
        cmocka_unit_test(bench_contact_refuses_an_empty_box),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
