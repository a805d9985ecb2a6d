# One file per concern; see DESIGN.md. Formats that need a third-party
# library are compiled either way: without it their functions return
# VRC_EUNSUPPORTED, so the ABI is the same whatever the build.
lib_sources = files(
  'errors.c',
  'util.c',
  'version.c',
  'options.c',
  'volume.c',
  'volume_derived.c',
  'camera.c',
  'tf.c',
  'tf_preint.c',
  'jitter.c',
  'shading.c',
  'image.c',
  'thread_pool.c',
  'threads.c',
  'raycast.c',
  'store_preshade.c',
  'store_none.c',
  'store_cube.c',
  'encoding_packed.c',
  'packed_legacy.c',
  'ray_offsets.c',
  'lazy_shading.c',
  'cache_read.c',
  'cache_build.c',
  'cache_estimate.c',
  'composite.c',
  'render_direct.c',
  'phantom.c',
  'atomic_file.c',
  'file_open.c',
  'png_encode.c',
  'png_writer.c',
)
# host.h: embedding in a host renderer
lib_sources += files('depth.c', 'composite_depth.c', 'host_buffer.c', 'volume_model.c')
lib_sources += files('cache_file.c', 'cache_samples.c', 'exr_writer.c')
lib_sources += files('composite_select.c', 'composite_state.c', 'composite_progressive.c')
# distributed.h: tiles, bricks, partial images (issue 13)
lib_sources += files('camera_crop.c', 'brick.c', 'partial_image.c')
lib_sources += files('volume_file.c', 'volume_read.c', 'decompress.c', 'volume_nrrd.c', 'volume_metaimage.c', 'volume_raw.c',
                      'volume_data_file.c', 'tf_file.c', 'tf_points.c', 'tf_text.c', 'tf_json.c', 'tf_json_limits.c',
                      'tf_xml.c', 'tf_slicer.c', 'tf_presets.c')
# gradient.h: gradient magnitude, gradient opacity, 2D TFs (issue 11)
lib_sources += files('gradient_magnitude.c', 'gradient_opacity.c', 'tf2d.c', 'tf2d_json.c', 'composite_gm.c')

lib_c_args = ['-DVRC_BUILDING_LIBRARY', '-D_POSIX_C_SOURCE=200809L']
lib_deps = [m_dep, thread_dep]
foreach d : [[png_dep, 'VRC_HAVE_PNG'], [exr_dep, 'VRC_HAVE_EXR'], [zlib_dep, 'VRC_HAVE_ZLIB'], [bzip2_dep, 'VRC_HAVE_BZIP2'],
             [cjson_dep, 'VRC_HAVE_CJSON'], [expat_dep, 'VRC_HAVE_EXPAT']]
  if d[0].found()
    lib_c_args += '-D' + d[1] + '=1'
    lib_deps += d[0]
  endif
endforeach

map_file = meson.current_source_dir() / 'vrc.map'
lib_link_args = ['-Wl,--version-script=' + map_file]
# clang leaves the sanitizer runtimes out of shared libraries (the
# executable brings them), so --no-undefined holds only without them.
if cc.get_id() != 'clang' or get_option('b_sanitize') == 'none'
  lib_link_args += '-Wl,--no-undefined'
endif
vrc_lib = both_libraries('vrc', lib_sources,
  include_directories : inc,
  c_args : lib_c_args,
  dependencies : lib_deps,
  gnu_symbol_visibility : 'hidden',
  link_args : cc.get_supported_link_arguments(lib_link_args),
  link_depends : map_file,
  version : abi_version + '.' + ver[1] + '.' + ver[2],
  soversion : abi_version,
  install : true)

vrc_dep = declare_dependency(link_with : vrc_lib.get_shared_lib(),
                             include_directories : inc)
vrc_static_dep = declare_dependency(link_with : vrc_lib.get_static_lib(),
                                    include_directories : inc,
                                    dependencies : lib_deps,
                                    compile_args : '-DVRC_STATIC')

pkg = import('pkgconfig')
pkg.generate(vrc_lib.get_shared_lib(),
  name : 'vrc',
  description : 'Volume ray-sample cache: interactive transfer-function editing on the CPU')

meson.override_dependency('vrc', vrc_dep)
