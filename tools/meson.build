# Tools: fixture generators, not installed, not part of the library.
gen_burnoff = executable('gen_burnoff', 'gen_burnoff.c', ms_commit_h,
  include_directories : [inc, config_inc],
  dependencies : [moldseg_dep],
  install : false)

fillmodel_lib = static_library('fillmodel', 'fillmodel/fillmodel.c',
  dependencies : [m_dep],
  install : false)
fillmodel_dep = declare_dependency(link_with : fillmodel_lib,
  include_directories : include_directories('.'),
  dependencies : [m_dep])

thermal_fill = executable('thermal_fill', 'thermal_fill.c', ms_commit_h,
  include_directories : [config_inc],
  dependencies : [fillmodel_dep],
  install : false)

# The machine's memory bandwidth (docs/performance.md, the pairs stage's floor).
bench_bandwidth = executable('bench_bandwidth', 'bench_bandwidth.c',
  include_directories : [src_inc], install : false)

# A cache line's round trip between two cores (docs/performance.md: what
# a second thread's hand-overs cost on the machine of the day).
bench_core_latency = executable('bench_core_latency', 'bench_core_latency.c',
  include_directories : [src_inc], dependencies : [dependency('threads')], install : false)

bench_import = executable('bench_import', 'bench_import.c',
  include_directories : [inc, src_inc, config_inc],
  dependencies : [moldseg_dep],
  install : false)

# The .xlsx burnoff fixtures (fixtures/burnoff/*.xlsx, see fixtures/README.md):
# a CSV burnoff sheet written as an Excel workbook. Skipped without
# libxlsxwriter (Debian libxlsxwriter-dev); the committed fixtures are read
# by libzip + libxml2 only.
xlsxwriter_dep = dependency('xlsxwriter', required : false)
if xlsxwriter_dep.found()
  xlsx_sheet = executable('xlsx_sheet', 'xlsx_sheet.c',
    include_directories : [inc, src_inc, config_inc],
    dependencies : [moldseg_dep, xlsxwriter_dep],
    install : false)
endif

# The tear-out balance at the fixture conditions: docs/tearout.md's table.
tearout_table = executable('tearout_table', 'diagnostics/tearout_table.c',
  include_directories : [inc, src_inc, config_inc],
  dependencies : [moldseg_dep],
  install : false)
subdir('bench/contact')
