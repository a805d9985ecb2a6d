# The Python package vrc, built by meson-python (pip install ./bindings/python).
#
# libvrc itself comes from the repository's own meson.build: subprojects/vrc
# holds symlinks to the repository root's meson.build, meson_options.txt,
# include/, lib/ and cli/ (the folders the root meson.build enters when
# tests=false), so the library is built exactly as a plain
# `meson setup build` would build it, with no second list of sources. (Not
# one symlink to the root: that would make a loop that pytest and copytree
# follow.) A new top-level folder entered by the root meson.build needs a
# symlink here too; tests/test_packaging.py checks that. The shared library is copied as libvrc.so.0
# into the wheel's bundled-library folder (.vrc.mesonpy.libs, see below); the subproject's own install
# (headers, pkg-config file, the vrc CLI, libdir) is skipped with
# --skip-subprojects (see pyproject.toml).
project('vrc-python', 'c',
  version : '0.1.0',
  license : 'MIT',
  meson_version : '>= 0.64.0')

py = import('python').find_installation(pure : true)

vrc_proj = subproject('vrc', default_options : ['tests=false'])
libvrc = vrc_proj.get_variable('vrc_lib').get_shared_lib()

install_dir = py.get_install_dir(pure : true) / 'vrc'

# The library goes to libdir, which meson-python bundles as
# .vrc.mesonpy.libs/ in site-packages (vrc/_lib.py looks there). Nothing is
# installed in platlib and no Python extension module is built, so the
# wheel is tagged py3-none-<platform>: the cffi ABI-mode binding works with
# any Python 3 of the platform.
custom_target('libvrc-bundled',
  input : libvrc,
  output : 'libvrc.so.0',
  command : [py, '-c', 'import shutil, sys; shutil.copyfile(sys.argv[1], sys.argv[2])',
             '@INPUT@', '@OUTPUT@'],
  install : true,
  install_dir : get_option('libdir'),
  install_tag : 'runtime')

py.install_sources(
  'vrc/__init__.py',
  'vrc/_cdef.py',
  'vrc/_lib.py',
  'vrc/_core.py',
  'vrc/errors.py',
  'vrc/tf_io.py',
  'vrc/distributed.py',
  subdir : 'vrc',
  pure : true)

# vrc.view: the TF editor (server, Jupyter widget) and its page, which is
# served from the installed package (works offline).
py.install_sources(
  'vrc/view/__init__.py',
  'vrc/view/__main__.py',
  'vrc/view/browser.py',
  'vrc/view/cli.py',
  'vrc/view/controller.py',
  'vrc/view/server.py',
  'vrc/view/session.py',
  'vrc/view/widget.py',
  subdir : 'vrc/view',
  pure : true)
py.install_sources(
  'vrc/view/static/index.html',
  'vrc/view/static/view.css',
  'vrc/view/static/view.js',
  subdir : 'vrc/view/static',
  pure : true)
