# Test suites: unit (public API), abi, headers, cpp (GLM reference), fuzz
# (corpus replay, in fuzz/), python and rust (run by the Makefile).
data_dir = get_option('data_dir')
if data_dir == ''
  data_dir = meson.project_source_root() / '..' / 'shared' / 'data'
endif
test_env = environment()
test_env.set('VRC_DATA_DIR', data_dir)

# The C++/GLM reference renderer (its own camera maths, clipping and sampling).
if add_languages('cpp', required : get_option('glm_tests'), native : false)
  glm_dep = dependency('glm', required : get_option('glm_tests'))
  if glm_dep.found()
    subdir('cpp')
  endif
endif

unit_tests = ['test_contract', 'test_api', 'test_method', 'test_concurrent_save', 'test_composite_reads', 'test_threads', 'test_pages', 'test_thread_pool']
inc_root = include_directories('../include')
foreach t : unit_tests
  exe = executable(t, t + '.c', dependencies : [vrc_dep, m_dep, thread_dep], include_directories : inc)
  test(t, exe, suite : 'unit', env : test_env, timeout : 300)
  if t == 'test_method'
    # the part on ../shared/data, its own test so a missing folder skips (77)
    test(t + '_data', exe, args : ['--data'], suite : 'unit', env : test_env, timeout : 120)
  endif
endforeach

# abi: the exported symbols, INIT == init(), versions, abidiff to the baseline
python3 = find_program('python3')
test('abi_symbols', python3,
     args : [files('abi/check_symbols.py'), vrc_lib.get_shared_lib(), meson.project_source_root() / 'lib' / 'vrc.map'],
     suite : 'abi')
test('abi_init_and_version', executable('test_abi', 'test_abi.c', dependencies : vrc_dep), suite : 'abi')
test('abi_abidiff', find_program('abi/check_abidiff.sh'),
     args : [vrc_lib.get_shared_lib(), meson.project_source_root() / 'abi' / 'libvrc.abi',
             meson.project_source_root() / 'include' / 'vrc'],
     suite : 'abi')

# headers: vrc.h alone under -std=c99 -pedantic -Werror (and from C++ below)
test('headers_c99', executable('headers_c99', 'headers_c99.c',
       c_args : ['-std=c99', '-pedantic', '-Werror', '-Wall', '-Wextra'],
       include_directories : inc_root, dependencies : vrc_dep),
     suite : 'headers')
if add_languages('cpp', required : false, native : false)
  test('headers_cpp', executable('headers_cpp', 'headers_cpp.cpp',
         cpp_args : ['-pedantic', '-Werror', '-Wall', '-Wextra'],
         include_directories : inc_root, dependencies : vrc_dep),
       suite : 'headers')
endif

# the C example in README.md compiles and runs
readme_env = environment()
readme_env.set('VRC_SANITIZE', get_option('b_sanitize'))
test('readme_example', python3,
     args : [files('check_readme_example.py'), meson.project_source_root() / 'README.md',
             meson.project_build_root()],
     env : readme_env, suite : 'unit')

# every planted bug of tests/mutations/mutations.txt still applies (the
# mutation check, tests/mutations/run.sh, is too slow for CI); a suite of
# its own, which that check leaves out: any planted bug fails it
test('mutations_apply', python3,
     args : [files('mutations/check_apply.py'), files('mutations/mutations.txt'),
             meson.project_source_root()],
     suite : 'mutations')

# volume_file.h and tf_file.h readers ("files"): unit tests, the real
# volumes read as raw (skips without VRC_DATA_DIR), and the volume_dump
# helper that tests/python/test_readers_independent.py drives (env
# VRC_VOLUME_DUMP).
files_test_args = []
files_test_deps = [vrc_dep, m_dep]
foreach d : [[zlib_dep, 'VRC_TEST_HAVE_ZLIB'], [bzip2_dep, 'VRC_TEST_HAVE_BZIP2'], [cjson_dep, 'VRC_TEST_HAVE_CJSON'],
             [expat_dep, 'VRC_TEST_HAVE_EXPAT']]
  if d[0].found()
    files_test_args += '-D' + d[1] + '=1'
  endif
endforeach
if zlib_dep.found()
  files_test_deps += zlib_dep
endif
if bzip2_dep.found()
  files_test_deps += bzip2_dep
endif
test_volume_file_exe = executable('test_volume_file', 'test_volume_file.c',
  dependencies : files_test_deps, include_directories : inc, c_args : files_test_args)
test('test_volume_file', test_volume_file_exe, suite : 'unit', env : test_env, timeout : 120)
test('test_volume_file_data', test_volume_file_exe, args : ['--data'], suite : 'unit',
     env : test_env, timeout : 120)
test('test_orientation', executable('test_orientation', 'test_orientation.c',
  dependencies : [vrc_dep, m_dep], include_directories : inc),
  suite : 'unit', env : test_env, timeout : 120)
test_tf_file_exe = executable('test_tf_file', 'test_tf_file.c',
  dependencies : files_test_deps, include_directories : inc, c_args : files_test_args)
test('test_tf_file', test_tf_file_exe, suite : 'unit', env : test_env, timeout : 120)
volume_dump = executable('volume_dump', 'tools/volume_dump.c', dependencies : [vrc_dep],
                         include_directories : inc)

# cache files and EXR output (cache_file.h, exr.h; "files")
test('test_cache_file', executable('test_cache_file', 'test_cache_file.c',
       dependencies : [vrc_dep, m_dep], include_directories : inc),
     args : [meson.current_source_dir() / 'data' / 'cache-v1.vrcc', meson.current_source_dir() / 'data' / 'cache-v2-12bit.vrcc',
            meson.current_source_dir() / 'data' / 'cache-v3-16bit.vrcc'],
     suite : 'unit', env : test_env, timeout : 180)
test_exr_exe = executable('test_exr', 'test_exr.c', dependencies : [vrc_dep, m_dep],
  include_directories : inc, c_args : exr_dep.found() ? ['-DVRC_TEST_HAVE_EXR=1'] : [])
test('test_exr', test_exr_exe, suite : 'unit', env : test_env, timeout : 120)
if exr_dep.found() and add_languages('cpp', required : false, native : false)
  test('test_deep_exr_read', executable('test_deep_exr_read', 'exr/test_deep_exr_read.cpp',
         dependencies : [vrc_dep, exr_dep], include_directories : inc),
       suite : 'exr', env : test_env, timeout : 120)
endif
exr_export = executable('exr_export', 'tools/exr_export.c', dependencies : [vrc_dep],
                        include_directories : inc)

# the vrc command line, end to end (suite 'cli'): tests/cli/test_cli.py
cli_test_args = [files('cli/test_cli.py'), vrc_cli]
foreach d : [[exr_dep, '--exr'], [cjson_dep, '--json'], [expat_dep, '--xml'], [zlib_dep, '--zlib'], [bzip2_dep, '--bzip2']]
  if d[0].found()
    cli_test_args += d[1]
  endif
endforeach
if not png_dep.found()
  cli_test_args += '--no-png'
endif
test('cli', python3, args : cli_test_args, env : test_env, suite : 'cli', timeout : 600)
test('cli_data', python3, args : cli_test_args + ['--data'], env : test_env, suite : 'cli', timeout : 600)

# issue 9 hardening, a suite per finding: saves over every kind of path
# (finding 2), reads that never block (finding 3), sizes and limits
# (findings 1, 5, 6)
save_paths_args = []
foreach d : [[png_dep, 'VRC_TEST_HAVE_PNG'], [exr_dep, 'VRC_TEST_HAVE_EXR']]
  if d[0].found()
    save_paths_args += '-D' + d[1] + '=1'
  endif
endforeach
test('test_save_paths', executable('test_save_paths', 'test_save_paths.c',
       dependencies : [vrc_dep, thread_dep], include_directories : inc, c_args : save_paths_args),
     suite : 'unit', timeout : 60)
test('test_read_paths', executable('test_read_paths', 'test_read_paths.c',
       dependencies : [vrc_dep], include_directories : inc),
     suite : 'unit', timeout : 60)
test('test_limits', executable('test_limits', 'test_limits.c',
       dependencies : [vrc_dep], include_directories : inc, c_args : files_test_args),
     suite : 'unit', timeout : 120)

# in-memory PNG (image.h): decoded back through libpng, rows inflated with zlib
png_test_args = []
png_test_deps = [vrc_dep]
foreach d : [[png_dep, 'VRC_TEST_HAVE_PNG'], [zlib_dep, 'VRC_TEST_HAVE_ZLIB']]
  if d[0].found()
    png_test_args += '-D' + d[1] + '=1'
    png_test_deps += d[0]
  endif
endforeach
test('test_png_encode', executable('test_png_encode', 'test_png_encode.c',
       dependencies : png_test_deps, include_directories : inc, c_args : png_test_args),
     suite : 'unit')

# build (issue 10 item 6): what a volume keeps to build faster changes no sample
# test_sampling_race: its concurrent part alone, a target of its own for the TSan stage of run.sh
foreach t : ['test_sampling_kept', 'test_sampling_race']
  test(t, executable(t, 'test_sampling_kept.c', dependencies : [vrc_dep, thread_dep, m_dep], include_directories : inc),
       args : t == 'test_sampling_race' ? ['race'] : [], suite : 'unit', timeout : 300)
endforeach

# issue 10 (perf): composite state, coarse passes and coarse views
test('test_progressive', executable('test_progressive', 'test_progressive.c',
       dependencies : [vrc_dep, m_dep, thread_dep], include_directories : inc),
     suite : 'unit', timeout : 300)

# host.h: embedding in a host renderer (depth in and out, picking, model matrix, host buffers)
test('test_host', executable('test_host', 'test_host.c', dependencies : [vrc_dep, m_dep], include_directories : inc),
     suite : 'unit', env : test_env, timeout : 120)
# host.h through vrc/vrc.hpp against GLM, warnings as errors
if is_variable('glm_dep') and glm_dep.found()
  test('host-glm', executable('test_host_glm', 'cpp/test_host_glm.cpp',
                              dependencies : [vrc_dep, glm_dep],
                              cpp_args : ['-Wall', '-Wextra', '-Werror'],
                              override_options : ['cpp_std=c++17']),
       suite : 'cpp', env : test_env, timeout : 120)
endif
# examples/host: a host with its own rasterizer and depth buffer embeds vrc; writes a PNG
if is_variable('glm_dep') and glm_dep.found()
  host_example = executable('host_example', '../examples/host/host_example.cpp',
                            dependencies : [vrc_dep, glm_dep],
                            cpp_args : ['-Wall', '-Wextra', '-Werror'],
                            override_options : ['cpp_std=c++17'])
  test('host-example', host_example, args : [meson.current_build_dir() / 'host-example.png', data_dir],
       suite : 'cpp', env : test_env, timeout : 600) # the CT head, under ASan too
endif
# host.h: the cost of a host buffer against a vrc image (run by hand on a quiet machine:
# build/tests/bench_host_buffer ../shared/data 512 15)
executable('bench_host_buffer', 'host/bench_host_buffer.c', dependencies : vrc_dep, include_directories : inc)
# vrc/vrc.hpp alone, without GLM
if add_languages('cpp', required : false, native : false)
  test('headers_hpp', executable('hpp_without_glm', 'host/hpp_without_glm.cpp',
         cpp_args : ['-DVRC_HPP_GLM=0', '-pedantic', '-Werror', '-Wall', '-Wextra'],
         override_options : ['cpp_std=c++17'],
         include_directories : inc_root, dependencies : vrc_dep),
       suite : 'headers')
endif
# gradient.h (issue 11 items 1-3): gradient magnitude, gradient opacity, 2D TFs; the contract at every
# storage x encoding x lazy x depth x threads, cache files, the Slicer .vp must-show
test('test_gradient', executable('test_gradient', 'test_gradient.c', dependencies : [vrc_dep, m_dep],
                                 include_directories : inc),
     suite : 'unit', env : test_env, timeout : 300)
# gradient.h: composite time of gradient opacity and 2D TFs against plain 1D, one run (by hand, on a quiet
# machine: build/tests/bench_gradient ../shared/data 512 15 1)
executable('bench_gradient', 'bench/bench_gradient.c', dependencies : vrc_dep, include_directories : inc)
# issue 11 (preint): pre-integrated classification and jittered sampling
test('test_preint', executable('test_preint', 'test_preint.c', dependencies : [vrc_dep, m_dep], include_directories : inc),
     suite : 'unit', env : test_env, timeout : 300)
# the rings of a hard sphere at one sample per voxel: plain, jitter, pre-integrated, both
# (build/tests/bench_rings --png doc/rings.png prints the four figures); the test asserts >= 4x
bench_rings = executable('bench_rings', 'bench/rings.c', dependencies : [vrc_dep, m_dep], include_directories : inc)
test('rings', bench_rings, args : ['--check'], suite : 'unit', env : test_env, timeout : 300)
# Marschner-Lobb at step 1, plain against pre-integrated (by hand: build/tests/bench_marschner_lobb)
executable('bench_marschner_lobb', 'bench/marschner_lobb.c', dependencies : [vrc_dep, m_dep], include_directories : inc)
# pre-integration's cost on the CT head, against plain (by hand, quiet machine:
# build/tests/bench_preint_cost ../shared/data 7)
executable('bench_preint_cost', 'bench/preint_cost.c', dependencies : vrc_dep, include_directories : inc)
# format: the PACKED forms at their edges and the narrow per-ray offsets (cache format 3)
test('test_packed_forms', executable('test_packed_forms', 'test_packed_forms.c', dependencies : [vrc_dep, m_dep],
                                     include_directories : inc),
     suite : 'unit', env : test_env, timeout : 300)
# distributed.h (issue 13): tiles, bricks, partial images; again with the
# gradients computed on the fly (no kept differences)
test('test_distributed', executable('test_distributed', 'test_distributed.c',
       dependencies : [vrc_dep, m_dep], include_directories : inc),
     suite : 'unit', timeout : 300)
test('test_distributed_no_kept', executable('test_distributed_no_kept', 'test_distributed.c',
       dependencies : [vrc_dep, m_dep], include_directories : inc),
     env : ['VRC_GRADIENT_CACHE_MB=0'], suite : 'unit', timeout : 300)
