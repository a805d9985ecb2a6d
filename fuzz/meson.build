# Fuzz targets: one fuzz_<target>.c each, defining LLVMFuzzerTestOneInput.
# - Every test build replays fuzz/corpus/<target>/ (seeds and crash
#   reproducers) as tests of the 'fuzz' suite (fuzz_<target>_replay).
# - -Dfuzzing=true (clang) also builds fuzz_<target>_libfuzzer, the same
#   target linked with libFuzzer; `./run.sh fuzz` runs them.
fuzz_targets = ['composite']
fuzz_targets += ['volume_nrrd', 'volume_metaimage', 'volume_raw', 'tf_file']
fuzz_targets += ['cache_load']
fuzz_targets += ['tf2d'] # gradient.h: the 2D TF JSON

fuzz_c_args = ['-D_POSIX_C_SOURCE=200809L']
foreach t : fuzz_targets
  if get_option('tests')
    test('fuzz_' + t,
         executable('fuzz_' + t + '_replay', 'fuzz_' + t + '.c', 'replay_driver.c',
                    dependencies : [vrc_static_dep], c_args : fuzz_c_args),
         args : [meson.current_source_dir() / 'corpus' / t],
         suite : 'fuzz', timeout : 300)
  endif
  if get_option('fuzzing')
    executable('fuzz_' + t + '_libfuzzer', 'fuzz_' + t + '.c',
               dependencies : [vrc_static_dep], c_args : fuzz_c_args + ['-fsanitize=fuzzer'],
               link_args : ['-fsanitize=fuzzer'])
  endif
endforeach
