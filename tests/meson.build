test_env = ['MOLDSEG_FIXTURES=' + meson.project_source_root() / 'fixtures']

# The transport test runs tracers through three whole plaque exports: a few
# minutes in a release build, several times that under the sanitizers.
foreach name : ['io', 'fields', 'scene', 'psd', 'dem', 'tearout', 'report', 'run', 'burnoff', 'transport']
  exe = executable('test_' + name, 'test_' + name + '.c',
    include_directories : [inc, config_inc, include_directories('../src')],
    dependencies : [moldseg_dep, cmocka_dep])
  test(name, exe, env : test_env, timeout : name == 'transport' ? 2400 : 600)
endforeach

test_formats = executable('test_formats', 'test_formats.c',
  include_directories : [inc, config_inc, include_directories('../src')],
  dependencies : [moldseg_dep, cmocka_dep, hdf5_dep])
test('formats', test_formats, timeout : 600)

test_fillmodel = executable('test_fillmodel', 'test_fillmodel.c',
  include_directories : [inc, src_inc, config_inc],
  dependencies : [moldseg_dep, cmocka_dep, fillmodel_dep])
test('fillmodel', test_fillmodel, timeout : 600)

test_cli = executable('test_cli', 'test_cli.c',
  include_directories : [inc, src_inc, config_inc],
  dependencies : [moldseg_dep, cmocka_dep])
test('cli', test_cli,
  args : [moldseg_exe.full_path(), meson.project_source_root() / 'fixtures',
          thermal_fill.full_path()],
  depends : [moldseg_exe, thermal_fill],
  timeout : 2400)

# .xlsx burnoff sheets through the program: burnoff --json/--csv, refusals,
# run --measured and compare against a workbook (short runs).
test_burnoff_cli = executable('test_burnoff_cli', 'test_burnoff_cli.c',
  include_directories : [inc, src_inc, config_inc],
  dependencies : [moldseg_dep, cmocka_dep])
test('burnoff-cli', test_burnoff_cli,
  args : [moldseg_exe.full_path(), meson.project_source_root() / 'fixtures'],
  depends : [moldseg_exe],
  timeout : 1200)

# Checkpoints end to end: resumed runs give the uninterrupted bytes (both
# schemes, two seeds, after SIGINT), refusals by name.
test_checkpoint = executable('test_checkpoint', 'test_checkpoint.c',
  include_directories : [inc, src_inc, config_inc],
  dependencies : [moldseg_dep, cmocka_dep, hdf5_dep])
test('checkpoint', test_checkpoint,
  args : [moldseg_exe.full_path(), meson.project_source_root() / 'fixtures'],
  depends : [moldseg_exe],
  timeout : 2400)

# Campaigns: shards merged give the bytes of one process; refusals by name.
# (merge --plot draws with PLplot: its and fontconfig's exit-time memory
# suppressed as in the plot test below.)
test_sweep = executable('test_sweep', 'test_sweep.c',
  include_directories : [inc, src_inc, config_inc],
  dependencies : [moldseg_dep, cmocka_dep])
test('sweep', test_sweep,
  args : [moldseg_exe.full_path(), meson.project_source_root() / 'fixtures'],
  env : ['LSAN_OPTIONS=suppressions=' + meson.current_source_dir() / 'lsan_plplot.supp'],
  depends : [moldseg_exe],
  timeout : 1200)

# Plots (PLplot, cairo): PNG and SVG files checked, refusals, run --plot and
# compare --plot end to end. Under LeakSanitizer, PLplot's own allocations
# that it keeps until exit (its driver table, fontconfig and pango caches)
# are suppressed by name (lsan_plplot.supp), nothing of ours.
test_plot = executable('test_plot', 'test_plot.c',
  include_directories : [inc, src_inc, config_inc],
  dependencies : [moldseg_dep, cmocka_dep, xml_dep])
test('plot', test_plot,
  args : [moldseg_exe.full_path(), meson.project_source_root() / 'fixtures'],
  env : ['LSAN_OPTIONS=suppressions=' + meson.current_source_dir() / 'lsan_plplot.supp'],
  depends : [moldseg_exe],
  timeout : 600)

# ParaView outputs (run --particles, convert --xdmf): the XDMF parsed with
# libxml2, every dataset it names looked up in its HDF5 file.
test_vis = executable('test_vis', 'test_vis.c',
  include_directories : [inc, src_inc, config_inc],
  dependencies : [moldseg_dep, cmocka_dep, hdf5_dep, xml_dep, json_dep])
test('vis', test_vis,
  args : [moldseg_exe.full_path(), meson.project_source_root() / 'fixtures'],
  depends : [moldseg_exe],
  timeout : 600)

test('symbols', find_program('check_symbols.sh'),
  args : [libmoldseg.full_path(), meson.project_source_root() / 'include'],
  depends : [libmoldseg])

subdir('fuzz')

# Faults on files, disks and inputs (tests/faults_files.sh; docs/reliability.md
# "Files, disk and inputs"): a full disk (a file-size limit) under every
# writer, /dev/zero, FIFOs and huge inputs, outputs naming one file twice,
# refused and failed commands' outputs, double SIGINTs, crafted HDF5 files.
# (ASan's report in the vetting child of a crafted file, and its leak check
# of a process that ends after a failed HDF5 write, are expected there.)
test('faults-files', find_program('faults_files.sh'),
  args : [moldseg_exe.full_path(), meson.project_source_root() / 'fixtures',
          meson.current_source_dir() / 'fuzz' / 'findings'],
  env : ['ASAN_OPTIONS=detect_leaks=0'],
  depends : [moldseg_exe],
  timeout : 600)

# The fast part of the stress table (tools/stress --fast): absurd settings
# and damaged exports refused before stepping, each with its message.
test('stress', find_program('python3'),
  args : [meson.project_source_root() / 'tools' / 'stress', '--fast',
          '--build', meson.project_build_root()],
  depends : [moldseg_exe],
  timeout : 600)

# meson install into a DESTDIR, the library example (docs/library.md) built against
# it with pkg-config and run (tests/install/install_test.sh).
# (Not in sanitizer builds: a program built without the sanitizers cannot
# load a library built with them.)
if get_option('b_sanitize') == 'none'
  test('install', find_program('install/install_test.sh'),
    args : [meson.project_build_root(), meson.project_source_root()],
    depends : [moldseg_exe, libmoldseg_both, moldseg_man],
    timeout : 600)
endif

# No two source files call each other (the house's arrows point one way;
# docs/architecture.md): tools/diagnostics/call_loops.py over src/.
test('call-loops', find_program('python3'),
  args : [files('../tools/diagnostics/call_loops.py'), meson.project_source_root() / 'src'])

# Faults outside the input, numbers and messages (docs/reliability.md
# "Numbers, messages and interface"): exit codes, standard output that
# cannot be written, impossible numbers in edited files, located messages.
test('faults-numbers', find_program('faults_numbers.sh'),
  args : [moldseg_exe.full_path(), meson.project_source_root() / 'fixtures'],
  depends : [moldseg_exe],
  timeout : 300)

# moldseg fit: the identifiability test on the small campaign
# fixtures/campaigns/fit_small.ini (sheets generated at known values of one
# and of two keys, fitted back within their 95 % intervals), leave-one-out,
# Ctrl-C, and what a fit refuses before any run (tests/fit_identifiability.sh;
# about 2 minutes of CPU in a release build).
test('fit', find_program('fit_identifiability.sh'),
  args : [moldseg_exe.full_path(), gen_burnoff.full_path(), meson.project_source_root()],
  env : ['LSAN_OPTIONS=suppressions=' + meson.current_source_dir() / 'lsan_plplot.supp'],
  depends : [moldseg_exe, gen_burnoff],
  timeout : 600)
