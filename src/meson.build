libmoldseg_sources = files(
  'common/error.c',
  'common/atomic.c',
  'common/fileio.c',
  'common/table.c',
  'common/pool.c',
  'io/csv_import.c',
  'io/csv_foreign.c',
  'io/export.c',
  'io/h5_format.c',
  'io/h5_write.c',
  'io/patran.c',
  'io/xml_import.c',
  'io/xml_reader.c',
  'io/xml_dataset.c',
  'io/units.c',
  'io/reduce.c',
  'io/cp1252.c',
  'io/inspect.c',
  'fields/fields.c',
  'scene/scene.c',
  'dem/plan.c',
  'dem/fountain.c',
  'dem/sim.c',
  'dem/neighbours.c',
  'dem/checkpoint.c',
  'dem/parts.c',
  'dem/capture_rate.c',
  'dem/bench_contact.c',
  'report/report.c',
  'report/report_write.c',
  'report/seeds.c',
  'burnoff/burnoff.c',
  'compare/compare.c',
)

libmoldseg_deps = [dependency('threads'), m_dep, gsl_dep, json_dep, csv_dep, xml_dep, hdf5_dep]

# Hidden symbols by default: only what include/moldseg/ marks MS_API is
# exported (tests/check_symbols.sh checks it).
libmoldseg = library('moldseg', libmoldseg_sources,
  include_directories : [inc, src_inc, config_inc],
  dependencies : libmoldseg_deps,
  gnu_symbol_visibility : 'hidden',
  install : true)

moldseg_dep = declare_dependency(
  link_with : libmoldseg,
  include_directories : inc,
  dependencies : libmoldseg_deps)

moldseg_exe = executable('moldseg',
  files('cli/main.c', 'cli/cmd_run.c', 'cli/cmd_burnoff.c', 'cli/cmd_compare.c', 'cli/cmd_convert.c', 'cli/cmd_inspect.c', 'cli/cmd_bench.c'),
  include_directories : [inc, src_inc, config_inc],
  dependencies : moldseg_dep,
  install : true)
