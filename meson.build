# Build of coathanger: the compiled engine `coathanger._core` (Fortran engine +
# generated problem modules + f90wrap/f2py wrappers) and the pure-Python package.
#
# Chain (see /work/shared/notes/build-notes.md):
#   tools/generate_problems.py -> problem_*.f90       (custom_target)
#   f90wrap api.f90            -> f90wrap_api.f90, core.py (shadow module)
#   f90wrap's f2py             -> _coremodule.c, _core-f2pywrappers.f
#   one extension_module('_core') compiles all of it; meson orders the modules.
project('coathanger', 'c', 'fortran',
  version: '0.1.0',
  meson_version: '>=1.1.0',
  # pip/meson-python builds use buildtype=release (-O3); a plain
  # `meson setup` gets -O2 -g. Never -ffast-math.
  default_options: ['warning_level=1', 'optimization=2'],
)

py = import('python').find_installation(pure: false)
py_dep = py.dependency()
# The engine relies on IEEE arithmetic (NaN checks, exact comparisons).
add_project_arguments('-fno-fast-math', language: 'fortran')

lapack_dep = dependency('lapack')
blas_dep = dependency('blas')

# numpy headers and f2py's fortranobject.{c,h}.
numpy_inc = run_command(py, ['-c', 'import numpy; print(numpy.get_include())'],
  check: true).stdout().strip()
f2py_inc = run_command(py, ['-c', 'import numpy.f2py; print(numpy.f2py.get_include())'],
  check: true).stdout().strip()
inc_np = include_directories(numpy_inc, f2py_inc)
fortranobject_c = files(f2py_inc / 'fortranobject.c')

# ---------------------------------------------------------------------------
# Fortran engine (hand-written). Only api.f90, spectrum_api.f90 and (for the type
# of a run's record, which crosses to Python whole) branch_record.f90 are wrapped by f90wrap.
engine_dir = 'fortran/engine'
engine_srcs = files(
  engine_dir / 'kinds.f90',
  engine_dir / 'problem.f90',
  engine_dir / 'periodic.f90',
  engine_dir / 'collocation.f90',
  engine_dir / 'time_stepping.f90',
  engine_dir / 'floquet.f90',
  engine_dir / 'abd_solver.f90',
  engine_dir / 'mesh.f90',
  engine_dir / 'settings.f90',
  engine_dir / 'branch_record.f90',
  engine_dir / 'events.f90',
  engine_dir / 'continuation.f90',
  engine_dir / 'api.f90',
  engine_dir / 'spectrum.f90',
  engine_dir / 'spectrum_api.f90',
)
# The modules wrapped by f90wrap (each gives f90wrap_FILE.f90).
api_f90 = files(engine_dir / 'api.f90', engine_dir / 'spectrum_api.f90', engine_dir / 'branch_record.f90')

# ---------------------------------------------------------------------------
# Generated problem modules (bind(c) routines the engine calls by address).
# The generator imports coathanger.symbolic / coathanger.problems from the
# source tree (pure Python + sympy, a build requirement).
python_src = meson.current_source_dir() / 'python'
# Rebuild the problems when any Python source changes (list taken at configure time).
generator_deps = run_command(py, ['-c',
  'import pathlib, sys; print("\\n".join(sorted(str(p) for p in pathlib.Path(sys.argv[1]).rglob("*.py"))))',
  python_src / 'coathanger'], check: true).stdout().strip()
generator_deps = generator_deps == '' ? [] : generator_deps.split('\n')
problem_names = ['exp', 'bvp', 'lin', 'rod', 'rod_int', 'gyrostring', 'ab', 'lor', 'tor']
problem_outputs = []
foreach n : problem_names
  problem_outputs += 'problem_' + n + '.f90'
endforeach
problem_srcs = custom_target('problem-modules',
  input: 'tools/generate_problems.py',
  output: problem_outputs,
  command: [py, '@INPUT@', '@OUTDIR@'] + problem_names,
  # No PYTHONPATH here: pip's isolated build environment reaches its packages
  # (sympy) through PYTHONPATH; the script finds ../python by itself.
  env: {'PYTHONDONTWRITEBYTECODE': '1'},
  depend_files: generator_deps,
)
# The rod's eigenvalue systems (issue 7, paper Section 5.3) take minutes to
# generate: their own target, rebuilt only when the sources they come from change.
eigen_problem_names = ['rod_eig30', 'rod_eig30q', 'rod_eig42']
eigen_problem_outputs = []
foreach n : eigen_problem_names
  eigen_problem_outputs += 'problem_' + n + '.f90'
endforeach
eigen_problem_srcs = custom_target('eigen-problem-modules',
  input: 'tools/generate_problems.py',
  output: eigen_problem_outputs,
  command: [py, '@INPUT@', '@OUTDIR@'] + eigen_problem_names,
  env: {'PYTHONDONTWRITEBYTECODE': '1'},
  depend_files: files('python/coathanger/symbolic/model.py', 'python/coathanger/symbolic/linear.py',
    'python/coathanger/symbolic/fortran.py', 'python/coathanger/symbolic/eigensystem.py',
    'python/coathanger/problems/rod.py', 'python/coathanger/problems/rod_eigen.py',
    'python/coathanger/rod/linearisation.py'),
)

# ---------------------------------------------------------------------------
# f90wrap: Fortran-side wrappers + the Python shadow module `core.py`
# (it imports `coathanger._core`; installed as coathanger/core.py).
# run_f90wrap.py also writes the kind map (real(dp) -> double,
# integer(8) -> long long) that f90wrap and f2py are given.
run_f90wrap = files('tools/run_f90wrap.py')
f90wrap_outputs = custom_target('f90wrap',
  input: api_f90,
  output: ['f90wrap_api.f90', 'f90wrap_spectrum_api.f90', 'f90wrap_branch_record.f90', 'core.py'],
  command: [py, run_f90wrap, '--outdir', '@OUTDIR@', '--log', 'f90wrap.log',
    '--kind-map', 'kind_map_f90wrap', '--threadsafe', 'run_continuation', '--threadsafe', 'compute_spectrum',
    '--expect', 'f90wrap_api.f90', '--expect', 'f90wrap_spectrum_api.f90', '--expect', 'f90wrap_branch_record.f90',
    '--expect', 'core.py', '--',
    '--f90wrap', '-m', 'core', '--f90-mod-name', 'coathanger._core',
    # of branch_record.f90 only the type: the engine's own routines stay unwrapped
    '--skip', 'record_point', 'retype_last', 'record_fail', 'record_unlocated', 'l2norm',
    '-k', 'kind_map_f90wrap', '@INPUT@'],
  depend_files: run_f90wrap,
  install: true,
  install_dir: [false, false, false, py.get_install_dir() / 'coathanger'],
  install_tag: 'python-runtime',
)

# f90wrap's patched f2py, as a source generator only (no -c).
f2py_outputs = custom_target('f2py-core',
  input: [f90wrap_outputs[0], f90wrap_outputs[1], f90wrap_outputs[2]],
  output: ['_coremodule.c', '_core-f2pywrappers.f'],
  command: [py, run_f90wrap, '--outdir', '@OUTDIR@', '--log', 'f2py.log',
    '--kind-map', 'kind_map_f2py', '--python-sigint', '--threadsafe', 'run_continuation', '--threadsafe', 'compute_spectrum',
    '--expect', '_coremodule.c', '--expect', '_core-f2pywrappers.f', '--',
    '--f2py-f90wrap', '@INPUT@', '-m', '_core', '--lower', '--f2cmap', 'kind_map_f2py'],
  depend_files: run_f90wrap,
)

# ---------------------------------------------------------------------------
# The options table (python/coathanger/options.py) against the engine's
# settings_t and check_settings, and the status table (status.py) against the
# engine's codes: the build fails naming the field or code where they differ.
options_check = custom_target('options-check',
  input: ['tools/check_options.py', 'python/coathanger/options.py', engine_dir / 'settings.f90',
    'python/coathanger/status.py'],
  output: 'options-check.stamp',
  command: [py, '@INPUT0@', '--options', '@INPUT1@', '--settings', '@INPUT2@', '--status', '@INPUT3@',
    '--root', meson.current_source_dir(), '--stamp', '@OUTPUT@'],
  depend_files: files(engine_dir / 'branch_record.f90', engine_dir / 'spectrum.f90',
    engine_dir / 'time_stepping.f90'),
  env: {'PYTHONDONTWRITEBYTECODE': '1'},
  build_by_default: true,
)

# ---------------------------------------------------------------------------
# The extension. Symbols keep default visibility so that the problem modules'
# bind(c) routines are exported (Python looks them up with ctypes).
core_ext = py.extension_module('_core',
  engine_srcs, problem_srcs, eigen_problem_srcs, f90wrap_outputs[0], f90wrap_outputs[1], f90wrap_outputs[2], f2py_outputs,
  fortranobject_c,
  include_directories: inc_np,
  dependencies: [py_dep, lapack_dep, blas_dep],
  c_args: ['-DNPY_NO_DEPRECATED_API=NPY_1_9_API_VERSION', '-Wno-unused-function',
    '-Wno-missing-field-initializers', '-Wno-unused-parameter'],
  fortran_args: ['-Wno-unused-dummy-argument', '-Wno-unused-variable',
    '-Wno-conversion', '-Wno-maybe-uninitialized'],
  gnu_symbol_visibility: 'default',
  link_language: 'fortran',
  install: true,
  subdir: 'coathanger',
)

# ---------------------------------------------------------------------------
# Pure Python: the whole source package (new .py files are picked up without
# editing this file), minus byte-code caches.
pycache_dirs = run_command(py, ['-c',
  'import pathlib, sys; r = pathlib.Path(sys.argv[1]); print("\\n".join(sorted(str(p.relative_to(r)) for p in r.rglob("__pycache__"))))',
  python_src / 'coathanger'], check: true).stdout().strip()
install_subdir('python/coathanger',
  install_dir: py.get_install_dir(),
  exclude_directories: pycache_dirs == '' ? [] : pycache_dirs.split('\n'),
  install_tag: 'python-runtime',
)

# AUTO constants files of demos/ (the auto_demos, ab_cycles and lorenz_pd scenes read them), installed
# beside the scenes (the package coathanger.scenes, in python/).
install_data(files('demos/c.exp', 'demos/c.bvp', 'demos/c.lin', 'demos/c.ab.1', 'demos/c.ab.2', 'demos/c.ab.3',
  'demos/c.lor.1', 'demos/c.lor.2', 'demos/c.lor.3'),
  install_dir: py.get_install_dir() / 'coathanger' / 'scenes',
  install_tag: 'python-runtime',
)
