libmoldseg_sources = files(
  'common/error.c',
  'common/atomic.c',
  'common/fileio.c',
  'common/table.c',
  'common/h5attr.c',
  'common/pool.c',
  'common/ini.c',
  'common/jsonout.c',
  'common/stats.c',
  'io/csv_import.c',
  'io/csv_foreign.c',
  'io/csv_common.c',
  'io/export.c',
  'io/import.c',
  'io/h5_format.c',
  'io/h5_write.c',
  'io/patran.c',
  'io/xml_import.c',
  'io/xml_reader.c',
  'io/xml_target.c',
  'io/xml_dataset.c',
  'io/xml_inspect.c',
  'io/units.c',
  'io/reduce.c',
  'io/cp1252.c',
  'io/problems.c',
  'io/inspect.c',
  'fields/cache.c',
  'fields/continuity.c',
  'fields/sample.c',
  'fields/slice.c',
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
  'report/report_read.c',
  'report/seeds.c',
  'burnoff/burnoff.c',
  'burnoff/burnoff_write.c',
  'burnoff/grid.c',
  'burnoff/xlsx_book.c',
  'burnoff/xlsx.c',
  'compare/compare.c',
  'sweep/sweep.c',
  'sweep/sweep_io.c',
  'plot/plot.c',
  'vis/xdmf.c',
  'vis/particles.c',
  'vis/cache_xdmf.c',
)

libmoldseg_deps = [dependency('threads'), m_dep, gsl_dep, json_dep, csv_dep, xml_dep, zip_dep, hdf5_dep,
                   plplot_dep]

# Hidden symbols by default: only what include/moldseg/ marks MS_API is
# exported (tests/check_symbols.sh checks it).
# Shared and static, both installed; the program and the tests link the
# static one (one binary that runs from the build tree as installed).
libmoldseg_both = both_libraries('moldseg', libmoldseg_sources,
  include_directories : [inc, src_inc, config_inc],
  dependencies : libmoldseg_deps,
  gnu_symbol_visibility : 'hidden',
  version : meson.project_version(),
  soversion : '0',
  install : true)
libmoldseg = libmoldseg_both.get_static_lib()

moldseg_dep = declare_dependency(
  link_with : libmoldseg,
  include_directories : inc,
  dependencies : libmoldseg_deps)

moldseg_exe = executable('moldseg',
  files('cli/main.c', 'cli/commands.c', 'cli/util.c', 'cli/cmd_run.c', 'cli/cmd_burnoff.c', 'cli/cmd_compare.c', 'cli/cmd_convert.c', 'cli/cmd_inspect.c', 'cli/cmd_bench.c', 'cli/cmd_man.c', 'cli/cmd_sweep.c'),
  include_directories : [inc, src_inc, config_inc],
  dependencies : moldseg_dep,
  install : true)

# The manual page, from the program's own help texts (moldseg man).
moldseg_man = custom_target('moldseg.1',
  output : 'moldseg.1',
  command : [moldseg_exe, 'man'],
  capture : true,
  build_by_default : true,
  install : true,
  install_dir : get_option('mandir') / 'man1')
