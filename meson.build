project('moldseg', 'c',
  version : '0.1.0',
  license : 'MIT',
  meson_version : '>= 0.63',
  default_options : [
    'c_std=c11',
    'warning_level=2',
    'buildtype=release',
    'b_ndebug=if-release',
  ])

cc = meson.get_compiler('c')
# Results must be reproducible bit for bit across builds: no fused multiply-add.
add_project_arguments(cc.get_supported_arguments(['-ffp-contract=off']), language : 'c')
add_project_arguments('-D_DEFAULT_SOURCE', '-D_POSIX_C_SOURCE=200809L', language : 'c')

if get_option('fuzz')
  # coverage for libFuzzer in the library too (clang only)
  add_project_arguments('-fsanitize=fuzzer-no-link', language : 'c')
endif

m_dep = cc.find_library('m', required : false)
gsl_dep = dependency('gsl')
json_dep = dependency('json-c')
csv_dep = cc.find_library('csv', has_headers : ['csv.h'])
# Wired now, used by the XML and HDF5 importers.
xml_dep = dependency('libxml-2.0')
hdf5_dep = dependency('hdf5', language : 'c')
# Plots (src/plot): PLplot's C API with its cairo driver (pngcairo, svgcairo).
plplot_dep = dependency('plplot')
# The ZIP container of .xlsx burnoff sheets (their XML parts go through libxml2).
zip_dep = dependency('libzip')
cmocka_dep = dependency('cmocka', required : get_option('tests'))

# Users see include/ only; src/ is for the library, the CLI, tests and tools.
inc = include_directories('include')
src_inc = include_directories('src')

# ms_config.h: the version; ms_commit.h (which it includes): the commit,
# rewritten at every build by vcs_tag ("unknown" outside a git checkout).
# A target whose sources include ms_config.h lists ms_commit_h among its
# sources, so that the header is there before it compiles.
conf = configuration_data()
conf.set('MS_PROJECT_VERSION', meson.project_version())
configure_file(input : 'src/ms_config.h.in', output : 'ms_config.h', configuration : conf)
git = find_program('git', required : false, native : true)
if git.found()
  ms_commit_h = vcs_tag(input : 'src/ms_commit.h.in', output : 'ms_commit.h',
    command : [git, '-C', meson.project_source_root(), 'describe', '--always', '--dirty'],
    fallback : 'unknown')
else
  ms_commit_h = vcs_tag(input : 'src/ms_commit.h.in', output : 'ms_commit.h', fallback : 'unknown')
endif
config_inc = include_directories('.')

subdir('src')
subdir('tools')

# What `meson install` adds to the program and the libraries: the public
# headers (#include <moldseg/moldseg.h>) and moldseg.pc for pkg-config.
install_headers(
  'include/moldseg/api.h', 'include/moldseg/burnoff.h', 'include/moldseg/compare.h',
  'include/moldseg/constants.h', 'include/moldseg/dem.h', 'include/moldseg/error.h',
  'include/moldseg/fields.h', 'include/moldseg/fit.h', 'include/moldseg/import.h',
  'include/moldseg/moldseg.h',
  'include/moldseg/output.h', 'include/moldseg/plot.h', 'include/moldseg/report.h',
  'include/moldseg/run.h', 'include/moldseg/scene.h', 'include/moldseg/sweep.h',
  'include/moldseg/vis.h',
  subdir : 'moldseg')
pkg = import('pkgconfig')
pkg.generate(libmoldseg_both.get_shared_lib(),
  name : 'moldseg',
  description : 'Filler segregation in injection-molded parts: a DEM pass through exported filling results',
  filebase : 'moldseg')
if get_option('tests')
  subdir('tests')
endif
