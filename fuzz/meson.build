# Fuzz targets: one fuzz_<target>.c each, defining LLVMFuzzerTestOneInput.
# Every build replays fuzz/corpus/<target>/ (seeds and crash reproducers)
# as tests of the 'fuzz' suite; `make fuzz` runs them under libFuzzer.
fuzz_targets = ['composite']
fuzz_targets += ['volume_nrrd', 'volume_metaimage', 'tf_file']
fuzz_targets += ['cache_load']
