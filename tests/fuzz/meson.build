# Fuzz targets: libFuzzer programs with -Dfuzz=true (clang), otherwise
# corpus-replay programs run as tests.
fuzz_targets = ['csv', 'csv_foreign', 'scene', 'burnoff', 'xml', 'patran']
foreach t : fuzz_targets
  src = ['fuzz_' + t + '.c']
  if get_option('fuzz')
    exe = executable('fuzz_' + t, src,
      include_directories : [inc, config_inc, include_directories('../../src')],
      dependencies : moldseg_dep,
      c_args : ['-fsanitize=fuzzer'],
      link_args : ['-fsanitize=fuzzer'])
  else
    exe = executable('replay_' + t, src + ['replay.c'],
      include_directories : [inc, config_inc, include_directories('../../src')],
      dependencies : moldseg_dep)
    test('fuzz-replay-' + t, exe,
      args : [meson.current_source_dir() / 'corpus' / t],
      suite : 'fuzz')
  endif
endforeach
