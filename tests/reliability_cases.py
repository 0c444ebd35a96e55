"""Every bad input, fault and stress case tried, with the outcome a test asserts.

The single source of docs/reliability.md: ``python tools/reliability_table.py``
runs the test each case names and writes the table with the outcome observed;
``python tools/reliability_table.py --check`` (run by
tests/test_reliability_table.py) fails when the document was not rendered from
this list. To add a case: append a :class:`Case` whose ``test`` is the pytest
node id asserting it (a function name without ``[...]`` stands for all its
parameters), then re-render.
"""

from dataclasses import dataclass


@dataclass(frozen=True)
class Case:
    area: str        #: what is exercised: CLI, files, expressions, scenes, results, settings, engine
    case: str        #: what is wrong with the input or what fault happens
    command: str     #: how to reproduce it (shell, or Python after ``import coathanger as ch``)
    expected: str    #: the outcome the test asserts
    test: str        #: pytest node id, from the repository root


H = "tests/test_hardening.py::"
C = "tests/test_engine_contract.py::"
T = "tests/test_rod_twist.py::"
B = "tests/test_branch_points.py::"

CASES = [
    # ---------------------------------------------------------------- CLI
    Case("CLI", "DS = 0: no point can be computed",
         "coathanger run exp -c demos/c.exp --out x DS=0",
         "one line naming DS, exit 1, no b./s./d. written (was KeyError: 'NEWTON')",
         H + "test_run_with_no_point_reports_the_reason[DS=0]"),
    Case("CLI", "EPSL = -1: the start cannot converge",
         "coathanger run exp -c demos/c.exp --out x EPSL=-1",
         "one line with the reason (EPSL, or 'did not converge'), exit != 0, no files (was KeyError: 'NEWTON')",
         H + "test_run_with_no_point_reports_the_reason[EPSL=-1]"),
    Case("CLI", "ITNW = 0: no Newton iteration allowed",
         "coathanger run exp -c demos/c.exp --out x ITNW=0",
         "one line with the reason (ITNW, or 'did not converge'), exit != 0, no files (was KeyError: 'NEWTON')",
         H + "test_run_with_no_point_reports_the_reason[ITNW=0]"),
    Case("CLI", "NaN in the s-file a run restarts from",
         "coathanger run exp -c demos/c.exp -s s.nan IRS=1 --out x",
         "AutoFileError naming file and line ('s.nan, line 3: ... not a finite number'), exit 2",
         H + "test_restart_from_an_s_file_with_nan_names_file_and_line"),
    Case("CLI", "each error class the package raises (ConstantsError, EngineError, AutoFileError, "
         "NoConvergence, RunError, FileNotFoundError, ValueError, RuntimeError, an unexpected TypeError)",
         "coathanger run exp ... (the run raising each one)",
         "one line 'coathanger: ...' on stderr, no traceback; exit 2 bad input, 1 failed computation, "
         "3 internal error", H + "test_every_error_class_is_one_line_and_nonzero"),
    Case("CLI", "--debug", "coathanger run exp --debug ...",
         "the exception propagates (traceback shown)", H + "test_debug_shows_the_traceback"),
    Case("CLI", "missing constants file, real process",
         "coathanger run exp -c no-such-file --out x",
         "stderr is exactly \"coathanger: No such file or directory: 'no-such-file'\", exit 2",
         H + "test_the_real_process_prints_no_traceback"),
    Case("CLI", "--out below a regular file (cannot be created)",
         "coathanger run exp -c demos/c.exp --out a-file/out",
         "'output directory ... is not writable', exit 2, before anything is computed",
         H + "test_run_refuses_an_unwritable_out_before_computing"),
    Case("CLI", "read-only --out (as a non-root user)",
         "chmod 555 ro; coathanger run exp -c demos/c.exp --out ro",
         "'is not writable', exit 2, before computing (skipped as root: root writes anyway)",
         H + "test_run_refuses_a_read_only_out"),
    # ------------------------------------------------------------- scenes
    Case("scenes", "scene --out that cannot be created",
         "coathanger scene fig04 --out a-file/out",
         "'is not writable', exit 2, compute() never called",
         H + "test_scene_refuses_an_unwritable_out_before_computing"),
    Case("scenes", "R = 0 (NaN in the rod's equations)", "coathanger scene fig04 --set R=0",
         "one line 'R = 0 must be > 0', exit 2, refused before computing (was a traceback)",
         H + "test_scene_that_cannot_start_is_one_line[R=0]"),
    Case("scenes", "Gamma = 0", "coathanger scene fig04 --set Gamma=0",
         "one line 'Gamma = 0 must be > 0', exit 2, refused before computing (was max() of an empty sequence)",
         H + "test_scene_that_cannot_start_is_one_line[Gamma=0]"),
    Case("scenes", "a parameter the scene refuses", "coathanger scene fig10 --set omega=1",
         "one line 'do not --set omega', exit 2 (was a traceback)",
         H + "test_scene_refusing_its_parameters_is_one_line"),
    Case("scenes", "constants listed in the help: NMX, DS, THL, THU",
         "coathanger scene fig04 --set NMX=40 (DS=0.5, THL={'B': 1e-3}, THU={'F1': 1e-3})",
         "the scene runs with them (was 'got multiple values for keyword argument')",
         H + "test_scene_accepts_every_constant_its_help_lists"),
    Case("scenes", "NMX and DS given to the straight branch",
         "driver.straight_branch(params, {'NMX': 60, 'DS': 2.0}, nbp=1)",
         "the run's constants are NMX = 60, DS = 2, at most 60 points",
         H + "test_scene_constants_reach_the_straight_branch"),
    Case("scenes", "NMX, DS, THL, THU given to a helical branch",
         "driver.helical_branch(bp, 1, B_stop=60, constants={'NMX': 7, 'DS': 0.01, 'THL': ..., 'THU': ...})",
         "7 points, DS 0.01; the caller's THL/THU entries win, the driver's other weights kept",
         H + "test_scene_constants_reach_the_helical_branch"),
    Case("scenes", "a kill while the figure is drawn",
         "run_scene(...) with draw() interrupted",
         "the old JSON and PNG are left byte for byte; no temporary file remains",
         H + "test_scene_json_and_png_are_replaced_whole"),
    Case("scenes", "run_scene with an unwritable out", "run_scene(scene, 'a-file/out', {})",
         "OSError 'is not writable', compute() never called",
         H + "test_scene_refuses_unwritable_out_without_computing"),
    # -------------------------------------------------------------- files
    Case("files", "a kill between the renames of b., s., d.",
         "save(r, 'exp') interrupted after the first rename",
         "load() raises AutoFileError 'are not from the same run'; no temporary file remains",
         H + "test_a_kill_between_the_renames_is_detected_by_load"),
    Case("files", "disk full while writing b./s./d.",
         "save(r, 'exp') with ENOSPC on the third file",
         "OSError; the three old files byte for byte and still loadable",
         H + "test_a_full_disk_leaves_the_old_files_whole"),
    Case("files", "b. and s. of two different runs side by side",
         "mv b.new b.mix; mv s.old s.mix; ch.load('mix')",
         "AutoFileError naming both files (label / type / point / parameter mismatch)",
         H + "test_load_refuses_b_and_s_of_different_runs"),
    Case("files", "a consistent b./s. pair", "ch.save(r, 'exp'); ch.load('exp')",
         "reads back, same labels and profiles (control)", H + "test_load_still_reads_a_consistent_pair"),
    Case("files", "s-file with NTST/NCOL changed, node count kept (non-uniform mesh)",
         "edit the header of an s-file: NTST 10 NCOL 4 -> 8 5 (5 8, 4 10, 2 20)",
         "AutoFileError naming file, line and NTST/NCOL (was accepted, restart shifted)",
         H + "test_corrupted_ntst_ncol_with_the_same_node_count_is_rejected"),
    Case("files", "s-file with NTST/NCOL changed to a refinement (NCOL' divides NCOL, or uniform mesh)",
         "edit the header: NTST 10 NCOL 4 -> 20 2 (40 1)",
         "accepted: every node is where the new header puts it (same nodes; the limit of the check)",
         H + "test_a_refinement_of_the_mesh_is_the_same_nodes"),
    Case("files", "s-file whose NTST*NCOL+1 differs from NTPL",
         "edit the header: NTST 10 -> 12", "AutoFileError naming file and line 1 (was a ValueError without the file)",
         H + "test_a_node_count_that_does_not_fit_ntst_ncol_names_file_and_line"),
    Case("files", "s-file with a non-increasing mesh", "swap two node lines of an s-file",
         "AutoFileError naming file and line, 'not increasing'",
         H + "test_a_non_increasing_mesh_is_rejected_naming_the_line"),
    Case("files", "a good non-uniform mesh", "write_s / read_s", "reads back to 1e-10 (control)",
         H + "test_a_good_nonuniform_mesh_reads_back"),
    # -------------------------------------------------------- expressions
    Case("expressions", "string expression running code",
         "Model(..., f=['y', '__import__(\"os\").system(\"touch pwned\")'])",
         "ValueError naming f[1]; the command is not run (was run by sympify)",
         H + "test_string_expressions_run_no_code"),
    Case("expressions", "plain string expressions", "Model(..., f=['v', '-lam*exp(u)'], bc=['u(0)', 'u1.u - 1'])",
         "the same sympy expressions as written with symbols (control)",
         H + "test_string_expressions_are_the_sympy_ones"),
    Case("expressions", "complex values (sympy.I, 2j, sqrt(-2)) in f, bc, ic, start",
         "Model(..., f=[sympy.I * x])", "ValueError naming the expression (was cmplx(0,1) with the "
         "imaginary part dropped)", H + "test_complex_values_are_an_error_naming_the_expression"),
    Case("expressions", "complex parameter defaults / starting values",
         "Model(..., parnames=['k'], defaults={'k': 1j})",
         "ValueError naming the parameter (was a bare TypeError from float())",
         H + "test_complex_parameter_values_are_an_error_naming_them"),
    # ------------------------------------------------------------ results
    Case("results", "provenance of a computed solution / branch / diagram",
         "r = ch.run('exp', ...); r.solutions[-1].problem, r[0].stats, r.start_solution",
         "declared fields, filled by run (None/0/'' when read from files)",
         H + "test_provenance_fields_are_declared"),
    Case("results", "a restart's labels and start", "ch.run(r1.solutions[-1], NMX=5)",
         "labels go on after the run's largest; start_solution is the restart point",
         H + "test_a_run_fills_the_provenance_fields"),
    Case("results", "getattr defaults for provenance", "grep runner.py rod/driver.py",
         "none left", H + "test_no_late_attributes_or_getattr_defaults_on_results"),
    # ----------------------------------------------------------- settings
    Case("settings", "DS = nan, DSMAX = nan, DS = 0, NTST = 1e8 on the command line",
         "coathanger run exp -c demos/c.exp --out x DS=nan",
         "one line naming the key, exit != 0, no traceback, no hang (DS=nan hung forever; "
         "NTST=1e8 killed the interpreter)", C + "test_cli_gives_one_clear_line_and_never_hangs"),
    Case("settings", "non-finite or out-of-range values in a constants file (EPSL=-1, EPSS=nan, "
         "ISW=3, NTST=3e9, ...)", "a c. file with the bad line appended",
         "ConstantsError naming key, file and line", C + "test_bad_values_name_key_file_and_line"),
    Case("settings", "non-finite PAR / UZR values, negative THL", "ch.run('exp', c=..., PAR={1: inf})",
         "ConstantsError naming the key", C + "test_uzr_and_par_values_must_be_finite"),
    Case("settings", "bad settings given to the engine directly (bypassing Python)",
         "coathanger_api.run_continuation with ITNW=0, NCOL=8, RL0 > RL1, ...",
         "refused before running, with the setting named", C + "test_the_engine_refuses_bad_settings_before_running"),
    Case("settings", "a workspace larger than 2 GiB", "ch.run('exp', NTST=100000000)",
         "refused before allocating (was a Fortran allocation failure killing Python)",
         C + "test_too_much_memory_is_refused_before_allocating"),
    Case("settings", "two definitions of the defaults", "constants.DEFAULTS vs settings_t",
         "AUTO-07p's defaults in constants.py only; settings cross by name",
         C + "test_defaults_are_autos_and_only_in_constants"),
    # ------------------------------------------------------------- engine
    Case("engine", "a fold whose location fails (NaN next to it)", "a model whose f is NaN in a window",
         "reported as not located (RG point, EventNotLocatedWarning), never typed LP",
         C + "test_a_fold_that_cannot_be_located_is_reported_not_typed_lp"),
    Case("engine", "a user value whose location fails", "UZR inside the NaN window",
         "reported as not located", C + "test_a_user_value_that_cannot_be_located_is_reported"),
    Case("engine", "a branch point whose location fails", "a BP inside the NaN window",
         "reported as not located (the old fallback typed a BP 0.05 off)",
         C + "test_a_branch_point_that_cannot_be_located_is_reported"),
    Case("engine", "a Jacobian that cannot be factored at the start", "NaN in one Jacobian entry",
         "the run is refused with the reason", C + "test_a_jacobian_that_cannot_be_factored_at_the_start_is_reported"),
    Case("engine", "a Jacobian that cannot be factored while confirming an event", "NaN at the event",
         "the run ends in MX, keeping the branch",
         C + "test_a_jacobian_that_cannot_be_factored_to_confirm_an_event_ends_in_mx"),
    Case("engine", "a Jacobian that cannot be factored after mesh adaption", "NaN on the new mesh",
         "the old mesh is kept", C + "test_a_jacobian_that_cannot_be_factored_after_mesh_adaption_keeps_the_mesh"),
    Case("engine", "another Python thread during a long run", "threading.Thread(...) beside ch.run(...)",
         "it keeps running (the engine releases the GIL)", C + "test_another_thread_runs_during_a_run"),
    Case("engine", "Ctrl-C during a run", "SIGINT to a process running a long continuation",
         "KeyboardInterrupt carrying the partial branch, which restarts (was RuntimeError: Interrupt occured, "
         "branch lost)", C + "test_ctrl_c_keeps_the_branch_and_raises_keyboard_interrupt"),
    Case("CLI", "Ctrl-C during coathanger run", "SIGINT to coathanger run ... NMX=100000",
         "the points computed so far are written as b./s./d., one line 'interrupted', exit 130",
         C + "test_ctrl_c_in_the_cli_writes_the_points_computed"),
    Case("engine", "ISW = 2 at a point typed BP that is no branch point (moved, or a PAR override)",
         "ch.run(bp, ISW=2, ICP=['lam', 'L'], PAR={'L': 1.1})",
         "RunError 'no adjoint null vector' before running", B + "test_a_point_that_is_not_a_bp_is_refused"),
    Case("engine", "ISW = 2 at a BP that no structure keeps in two parameters",
         "a transcritical BP whose trivial branch a load mu breaks, ICP = ['lam', 'mu']",
         "RunError 'the slack b of the BP system reached 1e-06' where it does, carrying the points",
         B + "test_a_bp_no_structure_keeps_ends_in_a_run_error"),
    Case("engine", "ISW = 2 at a BP with one or three parameters in ICP", "ch.run(bp, ISW=2, ICP=['lam'])",
         "RunError 'needs 2 in the locus run'", B + "test_isw2_at_a_bp_needs_one_more_parameter"),
    # --------------------------------------------------------- rod scenes
    Case("scenes", "twisted supports", "coathanger scene fig04 --set chi=0.3",
         "b0..b6 computed, every point within the tolerance of Appendix B's twisted helices (was "
         "'centring the helix next to BP1: starting solution did not converge')",
         T + "test_fig04_twisted"),
    Case("scenes", "compression past the first buckling load", "coathanger scene fig04 --set T=-40",
         "branch points matched to n = -2, -1, 3, 4, 5, 6 by their exact values, every stop reached, "
         "no warning (were matched to the wrong n, branches stopped at NMX)",
         T + "test_fig04_compression_matches_n_by_value"),
    Case("scenes", "a mesh too coarse for the scene", "coathanger scene fig04 --set NTST=1",
         "SceneWarning and JSON warnings: missing branch points, points off the exact helices "
         "(were dropped silently)", T + "test_fig04_coarse_mesh_warns"),
    Case("scenes", "parameters a scene cannot compute (R <= 0, Gamma <= 0, P < 0, chi with fig05...)",
         "coathanger scene fig05 --set chi=0.3", "refused with one line before computing",
         T + "test_validate_refuses"),
    Case("scenes", "a branch stopped by NMX before its stop", "helical_branch(..., nmx=5)",
         "reported (warning, 'stop_reached': false in the JSON)", T + "test_branch_stopped_by_nmx_is_reported"),
    # ------------------------------------------------- files read strictly
    Case("files", "an s-file cut inside its last number (the exponent lost, one exponent digit lost, or no "
         "final newline mid-number)", "head -c -9 s.exp > s.cut; coathanger run exp -s s.cut IRS=3",
         "AutoFileError naming file and line, 'truncated or damaged', exit 2 (was read as PAR = 8.77 for 0.877)",
         H + "test_a_truncated_s_file_is_refused_naming_file_and_line"),
    Case("files", "an s-file whose last number is whole but has no final newline", "ch.autofiles.read_s('s.nonl')",
         "read as the whole file", H + "test_an_s_file_without_its_final_newline_still_reads"),
    Case("files", "a damaged b-file beside a good s-file: NaN, a cut field, a short or 3-field row, empty, "
         "header only, a bad NDIM, no ICP line, a bad ICP entry, no or a damaged column line",
         "ch.load('x')", "AutoFileError or ConstantsError naming file and line (were IndexError/numpy errors, "
         "or loaded with NaN or empty)", H + "test_a_damaged_b_file_beside_a_good_s_file_is_refused"),
    Case("results", "label count 0", "r('UZ0')",
         "ValueError 'counts start at 1 as in AUTO (UZ1 is the first)' (was the last UZ point)",
         H + "test_label_counts_start_at_1_as_in_auto"),
    Case("results", "a label that is neither a number nor a string", "r(2.5); r.solution(None)",
         "TypeError 'a label is a number such as 3 or a string such as 'BP1'' (was AttributeError)",
         H + "test_a_label_that_is_neither_a_number_nor_a_string_is_a_type_error"),
    # --------------------------------------- errors that name the user's thing
    Case("CLI", "restart from another problem's s-file", "coathanger run rod -s s.exp IRS=1",
         "one line naming the s-file, NDIM = 2 and rod's NDIM = 18, exit 2 (was exit 1, a shape message)",
         H + "test_a_restart_from_another_problems_s_file_names_the_file_and_ndim"),
    Case("files", "save names that are empty or leave directory=", "ch.save(r, '../x', directory='d')",
         "ValueError naming the name, no file made anywhere (a temporary file was made outside d)",
         H + "test_save_refuses_names_that_are_empty_or_leave_the_directory"),
    Case("files", "a missing directory=, or an output path that is a directory",
         "ch.save(r, 'exp', directory='no/such'); mkdir out/b.exp; coathanger run exp --out out",
         "OSError naming the user's path (b.exp), not the temporary file; exit 2; no temporary left",
         H + "test_save_errors_name_the_users_path_not_a_temporary_file"),
    Case("settings", "a read-only HOME (no compile cache)", "HOME=/read-only python -c 'ch.run(model, ...)'",
         "CacheWarning and a private cache under the temporary directory (one another user can write is "
         "refused); was a raw OSError", H + "test_a_read_only_home_falls_back_to_a_private_temporary_cache"),
    Case("settings", "an unwritable COATHANGER_CACHE", "COATHANGER_CACHE=/file/x python ...",
         "OSError naming COATHANGER_CACHE and its value", H + "test_an_unwritable_coathanger_cache_is_named"),
    Case("expressions", "the longest model name validation accepts", "Model('m' * 53, ...)",
         "compiles and runs; 54 characters refused naming the limit (55 were accepted and failed in gfortran: "
         "a line past 132 columns)", H + "test_the_longest_model_name_validation_accepts_compiles_and_runs"),
    Case("files", "a UTF-8 byte-order mark at the start of a c., s. or b. file", "coathanger run exp -c c.bom",
         "one line naming the file, line 1 and 'BOM', exit 2", H + "test_a_byte_order_mark_is_named"),
    Case("CLI", "a problem file with a syntax error", "coathanger run prob.py",
         "one line naming the file and line, exit 2 (was 'internal error', exit 3)",
         H + "test_a_problem_file_with_a_syntax_error_is_bad_input"),
    Case("CLI", "spectrum settings out of range: gamma=1e400, B=1e400, LINBC=12, 2.5; LINBC = 1 or 3 on the "
         "straight rod", "coathanger spectrum --branch straight --set gamma=1e400",
         "one line naming the key as typed and its value, exit 2, nothing computed (were 'damping', and "
         "'boundary row 12 ... identically zero', exit 1)",
         H + "test_spectrum_settings_are_refused_naming_the_key_as_typed"),
    Case("CLI", "a spectrum count larger than the problem", "coathanger spectrum --branch straight --count 100000",
         "one line naming --count 100000 and the problem's order, exit 2 (was 'count = 200004', exit 1)",
         H + "test_a_spectrum_count_too_large_is_reported_as_given"),
    # ------------------------------------------------------------ conventions
    Case("conventions", "completion of the package's names", "dir(coathanger)",
         "lists the public API (was empty: the names are imported lazily)", H + "test_dir_lists_the_public_api"),
    Case("conventions", "the version", "coathanger --version", "'coathanger 0.1.0', exit 0 (was refused)",
         H + "test_version"),
    Case("conventions", "the CLI's help", "coathanger [run|scene|spectrum|problems] --help",
         "plain text (the top-level help showed RST backticks)", H + "test_help_is_plain_text"),
    # ------------------------------------------------ kills (SIGTERM, SIGKILL)
    Case("CLI", "SIGTERM during coathanger run (timeout, batch schedulers)",
         "timeout 30 coathanger run exp -c demos/c.exp --out x NMX=100000",
         "the points computed so far are written as b./s./d., one line 'terminated', exit 143, no "
         "temporary file (was killed: nothing written)",
         "tests/test_kills.py::test_sigterm_in_the_cli_writes_the_points_computed"),
    Case("CLI", "SIGTERM while b./s./d. of a finished run are written",
         "kill -TERM during coathanger run's save",
         "the write completes (the whole run is there), then exit 143; no temporary file",
         "tests/test_kills.py::test_sigterm_during_the_save_of_a_finished_run_completes_it"),
    Case("CLI", "Ctrl-C while b./s./d. are written", "SIGINT during coathanger run's save",
         "exit 130, no b./s./d. and no temporary file left",
         "tests/test_kills.py::test_ctrl_c_during_a_save_leaves_no_temporary"),
    Case("scenes", "SIGTERM or SIGINT while a scene's figure is drawn",
         "kill -TERM during coathanger scene fig04",
         "exit 143 / 130, neither the figure, nor its JSON, nor a temporary left (TERM left a "
         "half-written .fig04.*.png)",
         "tests/test_kills.py::test_a_kill_during_a_scene_write_leaves_no_temporary"),
    Case("files", "an interrupt between a temporary's creation and the return of its name",
         "KeyboardInterrupt inside os.open of save's temporary",
         "no file left (mkstemp left one: the name was not known yet)",
         "tests/test_kills.py::test_temporaries_are_removed_whatever_stops_the_write"),
    Case("files", "temporaries a SIGKILL left in --out", "kill -9 during a save, then coathanger run ... --out x",
         "the next run removes them: only regular files of its name pattern, of this user, whose "
         "process (this host) has ended; a running process's, a user's look-alike names and a "
         "directory stay", "tests/test_kills.py::test_a_run_removes_the_temporaries_a_sigkill_left"),
    Case("files", "a stale temporary of another host (shared file system) beside b./s./d.",
         ".b.exp.coathanger-ffffff-1-....tmp in the directory of ch.save / ch.load",
         "ignored by load and save; removed once a day old",
         "tests/test_kills.py::test_a_stale_temporary_is_ignored_by_load_and_by_save"),
    Case("engine", "SIGTERM handler in the library", "import coathanger; ch.run(...); cli.main([...])",
         "the library installs none; the CLI's is restored when the command returns",
         "tests/test_kills.py::test_the_library_installs_no_sigterm_handler"),
    # ------------------------------------------------ figures: special points on their paths
    Case("scenes", "fig18: collisions of pairs 6-7 while pairs 1-2 are off the axis (23.302, 23.648)",
         "coathanger scene fig18",
         "each HH names the pairs that collide and is marked on their panels, on their drawn "
         "curves (were given pairs 1-2's eigenvalue and drawn on the pairs 1-2 panels)",
         "tests/test_stability_scenes2.py::test_fig18_marks_each_collision_on_the_pairs_that_collide"),
    Case("scenes", "fig13, sliding end, omega = 0: a pair's Arnoldi conjugate off by more than the "
         "pairing tolerance (lambda = 0 next to the shift; another CPU's rounding)",
         "coathanger scene fig13 (the unrefined spectrum perturbed by 3 tolerances)",
         "the point is recomputed refined and pair 3 kept (was dropped: its path joined the zero "
         "eigenvalue, a spike from 26 to 0)",
         "tests/test_stability_scenes2.py::test_fig13_keeps_a_pair_whose_arnoldi_conjugate_is_inaccurate"),
    # ------------------------------------------------- stability verdicts
    Case("spectrum", "unstable eigenvalues farther out than those reported",
         "coathanger spectrum --branch straight --set B=1e6",
         "verdict 'unstable', max Re > 796 from the rightmost search (was max Re ~ 0 from the 10 nearest, "
         "all torsional)", "tests/test_spectrum_verdict.py::test_cli_far_beyond_bp1_reports_unstable"),
    Case("spectrum", "huge Kelvin-Voigt damping: spurious Ritz values of a badly conditioned pencil",
         "coathanger spectrum --branch straight --set gamma=1e6 B=10",
         "no eigenvalue right of the axis reported, verdict 'stable' or 'undecided' with the reason, or the "
         "non-convergence said (was, on an AMD EPYC, max Re = 5.07e3 without a warning)",
         "tests/test_spectrum_verdict.py::test_cli_huge_damping_reports_no_unstable_value"),
    Case("spectrum", "huge damping in Python: Ritz values on a circle of radius ~3000",
         "ch.spectrum(straight rod at B=10, gamma=1e6, count=14)",
         "they are left out (Spectrum.rejected: backward error above the rounding bound), verdict not "
         "'unstable' (were returned as eigenvalues, Re up to 3668)", "tests/test_spectrum_verdict.py::test_huge_kelvin_voigt_damping_is_never_unstable"),
    Case("spectrum", "an exact unstable real eigenvalue far from the shift",
         "string +-i n pi beside (lam^2 - K) w(0) = 0, K = 800^2, count=20",
         "verdict 'unstable', rightmost = 800 to 1e-10",
         "tests/test_spectrum_verdict.py::test_far_unstable_real_eigenvalue_is_found"),
    Case("spectrum", "the same far mode on the axis (K = -800^2)", "count=20 nearest 0",
         "verdict 'stable'", "tests/test_spectrum_verdict.py::test_far_imaginary_pair_is_stable"),
    Case("spectrum", "the exact spectrum of the unperturbed straight rod (Section 5.2)",
         "ch.spectrum(straight rod at B=0, count=14)",
         "closed forms matched, verdict 'stable'", "tests/test_spectrum_verdict.py::test_straight_rod_section_52_is_stable"),
    Case("spectrum", "B = 1e6 in Python, and on a finer mesh", "ch.spectrum(straight rod at B=1e6, count=24)",
         "the 24 reported are on the axis, the verdict 'unstable' from a real eigenvalue > 796, on NTST = 16 and 24",
         "tests/test_spectrum_verdict.py::test_straight_rod_far_beyond_bp1_is_unstable"),
    Case("engine", "NEIG nearest 0 all on the axis at an unstable point",
         "ch.run('rod', PAR={'B': 1e6, 'ENDBC': 0}, NEIG=6, NMX=2)",
         "PT > 0 and nunstable >= 1 (was PT < 0: 'stable')",
         "tests/test_spectrum_verdict.py::test_engine_point_beyond_bp1_is_not_called_stable"),
    # ------------------------------------------------ roundoff: exact singularity
    Case("engine", "a BP located where its Jacobian is singular in floating point (an exact zero "
         "pivot; on another CPU's rounding, the toy beam's BP)",
         "u' = 0, int (lam u - u^3) = 0 from lam = -1; ISW = -1 at the BP put at lam = 0 exactly",
         "located, and switched onto u^2 = lam in both directions: the null vector from the LU's "
         "zero pivot, Newton fixing the free unknown (was: 'not located: singular Jacobian', and "
         "'branch switching failed: the Jacobian at the branch point is exactly singular')",
         "tests/test_engine.py::test_a_branch_point_is_located_and_switched_at_when_it_is_exactly_singular"),
]
