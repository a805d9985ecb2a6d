vrc_cli = executable('vrc',
  'main.c', 'util.c', 'cmd_demo.c', 'cmd_info.c', 'cmd_build.c', 'cmd_composite.c', 'cmd_render.c',
  'cmd_export_deep.c', 'cmd_bench.c', 'bench_entropy.c', 'bench_paced.c', 'bench_progressive.c', 'gradient_args.c',
  dependencies : [vrc_dep, m_dep, thread_dep],
  c_args : ['-D_POSIX_C_SOURCE=200809L'],
  install : true)
