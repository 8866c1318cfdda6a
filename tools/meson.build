# Tools: fixture generators, not installed, not part of the library.
gen_burnoff = executable('gen_burnoff', 'gen_burnoff.c',
  include_directories : [inc, config_inc],
  dependencies : [moldseg_dep],
  install : false)

fillmodel_lib = static_library('fillmodel', 'fillmodel/fillmodel.c',
  dependencies : [m_dep],
  install : false)
fillmodel_dep = declare_dependency(link_with : fillmodel_lib,
  include_directories : include_directories('.'),
  dependencies : [m_dep])

thermal_fill = executable('thermal_fill', 'thermal_fill.c',
  include_directories : [config_inc],
  dependencies : [fillmodel_dep],
  install : false)

bench_import = executable('bench_import', 'bench_import.c',
  include_directories : [inc, src_inc, config_inc],
  dependencies : [moldseg_dep],
  install : false)
