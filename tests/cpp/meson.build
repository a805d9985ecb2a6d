# The C++/GLM reference tests (suite 'cpp'). Included from tests/meson.build
# only when a C++ compiler and GLM are found; vrc_dep, glm_dep and test_env
# (VRC_DATA_DIR) come from there.
cpp_opts = ['cpp_std=c++17']

reference_lib = static_library('vrc_reference', 'reference_raycaster.cpp',
  dependencies : glm_dep,
  override_options : cpp_opts)

test_camera_glm = executable('test_camera_glm', 'test_camera_glm.cpp',
  link_with : reference_lib,
  dependencies : [vrc_dep, glm_dep],
  override_options : cpp_opts)
test('camera-glm', test_camera_glm, suite : 'cpp', env : test_env, timeout : 60)

test_reference = executable('test_reference', 'test_reference.cpp',
  link_with : reference_lib,
  dependencies : [vrc_dep, glm_dep],
  override_options : cpp_opts)
foreach group : ['ml', 'shell', 'aniso', 'options', 'cube', 'neghip']
  test('reference-' + group, test_reference, args : [group],
       suite : 'cpp', env : test_env, timeout : 120)
endforeach
