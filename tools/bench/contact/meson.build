# The contact-kernel benchmark (tools/bench/contact-vs-peers runs it against
# LAMMPS and LIGGGHTS): a program of its own, not part of libmoldseg. It
# links the static library for the thread pool, the clock and the error
# state (private src/ headers), so nothing is compiled twice.
bench_contact_lib = static_library('bench_contact', 'contact.c',
  include_directories : [inc, src_inc, config_inc],
  dependencies : [moldseg_dep],
  install : false)
bench_contact_dep = declare_dependency(link_with : bench_contact_lib,
  include_directories : include_directories('.'),
  dependencies : [moldseg_dep])

bench_contact = executable('bench_contact', 'main.c',
  include_directories : [inc, config_inc],
  dependencies : [bench_contact_dep],
  install : false)

if get_option('tests')
  # The peers' scene, 500 steps at one and two threads (~110,000 beads).
  test_bench_contact = executable('test_bench_contact', 'test_contact.c',
    include_directories : [inc, config_inc],
    dependencies : [bench_contact_dep, cmocka_dep])
  test('bench-contact', test_bench_contact, timeout : 600)
  # The program refuses bad options by name (exit 2), before running.
  test('bench-contact-args', find_program('test_args.sh'),
    args : [bench_contact.full_path()], depends : [bench_contact], timeout : 30)
endif
