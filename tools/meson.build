# Fixture generator: not installed, not part of the library.
gen_plaque = executable('gen_plaque', 'gen_plaque.c',
  include_directories : [inc, config_inc],
  dependencies : [m_dep, gsl_dep],
  install : false)
