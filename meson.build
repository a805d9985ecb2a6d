project('vrc', 'c',
  version : '0.1.0',
  license : 'MIT',
  meson_version : '>= 0.63.0',
  default_options : ['c_std=c99', 'warning_level=3', 'buildtype=debugoptimized',
                     'default_library=both', 'b_ndebug=if-release'])

# The soname's number; bump on any incompatible ABI change, and add a node
# to lib/vrc.map for every release that adds symbols.
abi_version = '0'

cc = meson.get_compiler('c')
ver = meson.project_version().split('.')

# Identical float results in the cache composite and the direct raycaster
# depend on the compiler never fusing multiply-adds differently in the two.
add_project_arguments(cc.get_supported_arguments(['-ffp-contract=off', '-fno-math-errno']),
                      language : 'c')

# Fuzzing builds (clang): instrument everything for libFuzzer's coverage;
# only fuzz/ links the fuzzer itself.
if get_option('fuzzing')
  if cc.get_id() != 'clang'
    error('-Dfuzzing=true needs clang (CC=clang meson setup ...)')
  endif
  add_project_arguments('-fsanitize=fuzzer-no-link', language : 'c')
endif

m_dep = cc.find_library('m', required : false)
thread_dep = dependency('threads')
png_dep = dependency('libpng', required : get_option('png'))
exr_dep = dependency('OpenEXR', version : '>= 3.1', required : get_option('exr'))
zlib_dep = dependency('zlib', required : get_option('zlib'))
# libbz2 ships no pkg-config file on Debian
bzip2_dep = cc.find_library('bz2', has_headers : ['bzlib.h'], required : get_option('bzip2'))
cjson_dep = dependency('libcjson', required : get_option('json'))
expat_dep = dependency('expat', required : get_option('xml'))

# include/vrc too, so the generated version.h (in the build tree) is found
# beside the headers that include it as "version.h".
inc = include_directories('include', 'include/vrc')

subdir('include/vrc')
subdir('lib')
subdir('cli')
if get_option('tests')
  subdir('tests')
endif
if get_option('tests') or get_option('fuzzing')
  subdir('fuzz') # the corpus replay tests and the libFuzzer executables
endif

summary({
  'PNG (libpng)' : png_dep.found(),
  'EXR (OpenEXRCore)' : exr_dep.found(),
  'zlib (gzip volumes)' : zlib_dep.found(),
  'libbz2 (bzip2 NRRD)' : bzip2_dep.found(),
  'JSON TFs (cJSON)' : cjson_dep.found(),
  'XML TFs (expat)' : expat_dep.found(),
}, section : 'Optional formats')
