version_conf = configuration_data()
version_conf.set('VRC_VERSION_MAJOR', ver[0])
version_conf.set('VRC_VERSION_MINOR', ver[1])
version_conf.set('VRC_VERSION_PATCH', ver[2])
version_conf.set('VRC_VERSION', meson.project_version())
version_conf.set('VRC_ABI_VERSION', abi_version)
version_h = configure_file(input : 'version.h.in', output : 'version.h',
                           configuration : version_conf)

public_headers = files('vrc.h', 'common.h', 'errors.h', 'volume.h', 'camera.h',
                       'tf.h', 'shading.h', 'image.h', 'cache.h', 'composite.h',
                       'phantom.h',
                       'cache_file.h', 'exr.h',
                       'volume_file.h', 'tf_file.h', 'progressive.h',
                       'host.h', 'distributed.h', 'gradient.h', 'thread_pool.h')
install_headers(public_headers, version_h, 'vrc.hpp', subdir : 'vrc')
