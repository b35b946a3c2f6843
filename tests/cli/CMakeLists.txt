# End-to-end tests of the command line: a tiny scene simulated, inspected, and bad input refused.
set(tiny_out ${PROJECT_BINARY_DIR}/test-scratch/cli-tiny)
add_test(NAME cli_simulate_tiny
         COMMAND ${CMAKE_COMMAND} -E env OMP_NUM_THREADS=1
                 $<TARGET_FILE:granstiff> simulate ${CMAKE_CURRENT_SOURCE_DIR}/tiny.toml --out ${tiny_out} --force)
set_tests_properties(cli_simulate_tiny PROPERTIES FIXTURES_SETUP cli_tiny FIXTURES_REQUIRED cli_tiny_user_files
                     TIMEOUT 300)
# The run folder holds a user's file whose name contains ".tmp" and a temporary a killed granstiff
# left: simulate --out --force (the folder is not a run) sweeps only the latter.
add_test(NAME cli_simulate_user_files_setup
         COMMAND /bin/sh -c "rm -rf \"$0\" && mkdir -p \"$0\" && echo mine > \"$0/notes.tmp.txt\" && echo litter > \"$0/.restart.h5.granstiff-tmp-1-0\""
                 ${tiny_out})
set_tests_properties(cli_simulate_user_files_setup PROPERTIES FIXTURES_SETUP cli_tiny_user_files)
add_test(NAME cli_simulate_keeps_user_files
         COMMAND /bin/sh -c "grep -qx mine \"$0/notes.tmp.txt\" && test ! -e \"$0/.restart.h5.granstiff-tmp-1-0\" && test -s \"$0/isotropic.h5\""
                 ${tiny_out})
set_tests_properties(cli_simulate_keeps_user_files PROPERTIES FIXTURES_REQUIRED cli_tiny)

add_test(NAME cli_inspect_json
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_inspect_json.py
                 $<TARGET_FILE:granstiff> ${tiny_out}/isotropic.h5)
set_tests_properties(cli_inspect_json PROPERTIES FIXTURES_REQUIRED cli_tiny)

# The checkpoint's git_hash is the commit the binary was built from (read at build time).
add_test(NAME cli_provenance_is_the_source_commit
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_provenance.py
                 $<TARGET_FILE:granstiff> ${tiny_out}/isotropic.h5 ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_provenance_is_the_source_commit PROPERTIES FIXTURES_REQUIRED cli_tiny SKIP_RETURN_CODE 77)

# Bad input: a clear one-line error naming the file, and a non-zero exit, never a crash.
add_test(NAME cli_inspect_missing_file COMMAND $<TARGET_FILE:granstiff> inspect /nonexistent/x.h5)
set_tests_properties(cli_inspect_missing_file PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_inspect_not_hdf5 COMMAND $<TARGET_FILE:granstiff> inspect ${CMAKE_CURRENT_SOURCE_DIR}/tiny.toml)
set_tests_properties(cli_inspect_not_hdf5 PROPERTIES
  PASS_REGULAR_EXPRESSION "granstiff: error: checkpoint .*tiny.toml")
add_test(NAME cli_simulate_bad_scene COMMAND $<TARGET_FILE:granstiff> simulate ${CMAKE_CURRENT_SOURCE_DIR}/check_inspect_json.py --out ${PROJECT_BINARY_DIR}/test-scratch/cli-bad)
set_tests_properties(cli_simulate_bad_scene PROPERTIES
  PASS_REGULAR_EXPRESSION "granstiff: error: scene .*check_inspect_json.py:[0-9]+")
add_test(NAME cli_help COMMAND $<TARGET_FILE:granstiff> --help)
set_tests_properties(cli_help PROPERTIES PASS_REGULAR_EXPRESSION "simulate.*inspect")

# A disk that fills up during simulate (a 300 kB tmpfs, mounted when run as root, else skipped):
# a one-line error, exit 1, nothing half-written, and --resume finishes once there is room.
add_test(NAME cli_simulate_full_disk
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_full_disk.py $<TARGET_FILE:granstiff>
                 ${CMAKE_CURRENT_SOURCE_DIR}/tiny.toml ${PROJECT_BINARY_DIR}/test-scratch/cli-full-disk)
set_tests_properties(cli_simulate_full_disk PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# kill -9 at random moments and --resume: star points bitwise as in an uninterrupted run.
granstiff_test(cli_kill_resume_test kill_resume_test.cpp)
target_link_libraries(cli_kill_resume_test PRIVATE dem)
target_include_directories(cli_kill_resume_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(cli_kill_resume_test granstiff)
# granstiff probe on the tiny checkpoint: the JSON report has the solve report's tensor keys.
add_test(NAME cli_probe_json
         COMMAND /usr/bin/python3 -c "import json,subprocess,sys; j=json.loads(subprocess.run(sys.argv[1:],check=True,capture_output=True,text=True).stdout); assert len(j['columns'])==6 and j['columns'][2]['increment']<0 and len(j['A_mandel'])==6 and 'ti_constants' in j and j['options']['mu']==1.0, j.keys()"
                 $<TARGET_FILE:granstiff> probe ${tiny_out}/isotropic.h5 --mu 1 --strain 1e-6 --tolerance 1e-5 --json --threads 1)
set_tests_properties(cli_probe_json PROPERTIES FIXTURES_REQUIRED cli_tiny TIMEOUT 300)
add_test(NAME cli_probe_missing_file COMMAND $<TARGET_FILE:granstiff> probe /nonexistent/x.h5)
set_tests_properties(cli_probe_missing_file PROPERTIES WILL_FAIL TRUE)

# The tiny triaxial scene: star-point checkpoints, inspected and plotted.
set(tiny_triaxial_out ${PROJECT_BINARY_DIR}/test-scratch/cli-tiny-triaxial)
add_test(NAME cli_simulate_tiny_triaxial
         COMMAND ${CMAKE_COMMAND} -E env OMP_NUM_THREADS=1
                 $<TARGET_FILE:granstiff> simulate ${CMAKE_CURRENT_SOURCE_DIR}/tiny_triaxial.toml --out ${tiny_triaxial_out})
set_tests_properties(cli_simulate_tiny_triaxial PROPERTIES FIXTURES_SETUP cli_tiny_triaxial TIMEOUT 300)
add_test(NAME cli_inspect_star_json
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_star_json.py
                 $<TARGET_FILE:granstiff> ${tiny_triaxial_out}/star-1.h5 1)
set_tests_properties(cli_inspect_star_json PROPERTIES FIXTURES_REQUIRED cli_tiny_triaxial)
add_test(NAME cli_plot_run
         COMMAND ${CMAKE_COMMAND} -E env PLOT_OUT=${tiny_triaxial_out}/plots /bin/sh -c
                 "rm -rf \"$PLOT_OUT\" && \"$0\" plot \"$1\" --out \"$PLOT_OUT\" && for f in path_q path_k path_p path_quasistatic; do test -s \"$PLOT_OUT/$f.png\" || exit 1; done"
                 $<TARGET_FILE:granstiff> ${tiny_triaxial_out})
set_tests_properties(cli_plot_run PROPERTIES FIXTURES_REQUIRED cli_tiny_triaxial)
# Exit statuses 0/1/2, the nearest subcommand, and how the figures' Python is found.
add_test(NAME cli_exit_status_and_python
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_exit_status.py $<TARGET_FILE:granstiff> ${tiny_triaxial_out})
set_tests_properties(cli_exit_status_and_python PROPERTIES FIXTURES_REQUIRED cli_tiny_triaxial)
add_test(NAME cli_plot_not_a_run COMMAND $<TARGET_FILE:granstiff> plot ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(cli_plot_not_a_run PROPERTIES PASS_REGULAR_EXPRESSION "granstiff plot: error: history .*history.h5")
# granstiff solve with an iterative backend on the tiny scene's packing: the JSON names it.
add_test(NAME cli_solve_iterative
         COMMAND $<TARGET_FILE:granstiff> solve ${tiny_out}/isotropic.h5 --geometric off --solver iterative
                 --tolerance 1e-6 --json)
set_tests_properties(cli_solve_iterative PROPERTIES FIXTURES_REQUIRED cli_tiny
  PASS_REGULAR_EXPRESSION "\"backend\": \"cg\".*\"converged\": true")
# granstiff import: arrays, LAMMPS data and dump files of the tiny packing give its A back.
add_test(NAME cli_import_round_trips
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_import.py $<TARGET_FILE:granstiff>
                 ${tiny_out}/isotropic.h5 ${CMAKE_CURRENT_SOURCE_DIR}/tiny.toml ${PROJECT_BINARY_DIR}/test-scratch/cli-import)
set_tests_properties(cli_import_round_trips PROPERTIES FIXTURES_REQUIRED cli_tiny TIMEOUT 300)
# granstiff export vtk: VTK's reader opens the files with the checkpoint's counts and values.
add_test(NAME cli_export_vtk_read_by_vtk
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_export_vtk.py $<TARGET_FILE:granstiff>
                 ${tiny_out}/isotropic.h5 ${PROJECT_BINARY_DIR}/test-scratch/cli-export-vtk)
set_tests_properties(cli_export_vtk_read_by_vtk PROPERTIES FIXTURES_REQUIRED cli_tiny SKIP_RETURN_CODE 77)
# LAMMPS as the distributed DEM (label peers; skipped without lmp and mpirun): export, 300 steps on
# 2 ranks, import: the checkpoint's A and LAMMPS's torques come back.
add_test(NAME peers_lammps_round_trip
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_lammps_peer.py $<TARGET_FILE:granstiff>
                 ${tiny_out}/isotropic.h5 ${CMAKE_CURRENT_SOURCE_DIR}/tiny.toml ${PROJECT_BINARY_DIR}/test-scratch/peers-lammps)
set_tests_properties(peers_lammps_round_trip PROPERTIES FIXTURES_REQUIRED cli_tiny SKIP_RETURN_CODE 77 LABELS peers TIMEOUT 300)
# LIGGGHTS's dumps come in (label peers; skipped without liggghts): tangential forces and torques.
add_test(NAME peers_liggghts_import
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_liggghts_peer.py $<TARGET_FILE:granstiff>
                 ${tiny_out}/isotropic.h5 ${CMAKE_CURRENT_SOURCE_DIR}/tiny.toml ${PROJECT_BINARY_DIR}/test-scratch/peers-liggghts)
set_tests_properties(peers_liggghts_import PROPERTIES FIXTURES_REQUIRED cli_tiny SKIP_RETURN_CODE 77 LABELS peers TIMEOUT 300)
# YADE's packings come in (label peers; skipped without yade): contacts, stress, torques as YADE's.
add_test(NAME peers_yade_import
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_yade_peer.py $<TARGET_FILE:granstiff>
                 ${PROJECT_SOURCE_DIR}/apps/python/yade_export.py ${CMAKE_CURRENT_SOURCE_DIR}/yade_packing.py
                 ${PROJECT_BINARY_DIR}/test-scratch/peers-yade)
set_tests_properties(peers_yade_import PROPERTIES SKIP_RETURN_CODE 77 LABELS peers TIMEOUT 300)
# granstiff export h5md: MDAnalysis (a second H5MD reader) reads positions, box and time.
add_test(NAME cli_export_h5md_read_by_mdanalysis
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_export_h5md.py $<TARGET_FILE:granstiff>
                 ${tiny_out}/isotropic.h5 ${PROJECT_BINARY_DIR}/test-scratch/cli-export.h5md)
set_tests_properties(cli_export_h5md_read_by_mdanalysis PROPERTIES FIXTURES_REQUIRED cli_tiny SKIP_RETURN_CODE 77)
add_test(NAME cli_solve_progress_on_a_terminal
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_progress.py $<TARGET_FILE:granstiff> ${tiny_out}/isotropic.h5)
set_tests_properties(cli_solve_progress_on_a_terminal PROPERTIES FIXTURES_REQUIRED cli_tiny)
add_test(NAME cli_solve_cg_refuses_nonsymmetric
         COMMAND $<TARGET_FILE:granstiff> solve ${tiny_out}/isotropic.h5 --solver cg)
set_tests_properties(cli_solve_cg_refuses_nonsymmetric PROPERTIES FIXTURES_REQUIRED cli_tiny
  PASS_REGULAR_EXPRESSION "granstiff: error: .*cg needs a symmetric K")

# granstiff pipeline on the tiny triaxial scene (two seeds): results.csv / results.h5 / report.md,
# reuse of current checkpoints, bad input refused.
add_test(NAME cli_pipeline_tiny
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_pipeline.py $<TARGET_FILE:granstiff>
                 ${CMAKE_CURRENT_SOURCE_DIR}/tiny_triaxial.toml ${CMAKE_CURRENT_SOURCE_DIR}/tiny.toml
                 ${PROJECT_BINARY_DIR}/test-scratch/cli-pipeline)
set_tests_properties(cli_pipeline_tiny PROPERTIES TIMEOUT 300)
add_test(NAME cli_pipeline_help COMMAND $<TARGET_FILE:granstiff> --help)
set_tests_properties(cli_pipeline_help PROPERTIES PASS_REGULAR_EXPRESSION "pipeline")
# granstiff probe --compare sliding on a tiny star point (mu = 0.4, loading): both comparisons with
# the static solve in the JSON and the text, with finite numbers and per-column contact counts.
add_test(NAME cli_probe_compare_sliding
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_probe_compare.py $<TARGET_FILE:granstiff>
                 ${tiny_triaxial_out}/star-1.h5)
set_tests_properties(cli_probe_compare_sliding PROPERTIES FIXTURES_REQUIRED cli_tiny_triaxial TIMEOUT 300)
# Bad input: --unload-first with loading probes is refused, naming the option and its value.
add_test(NAME cli_probe_unload_first_needs_unloading
         COMMAND $<TARGET_FILE:granstiff> probe ${tiny_triaxial_out}/star-1.h5 --direction loading --unload-first 3e-5)
set_tests_properties(cli_probe_unload_first_needs_unloading PROPERTIES FIXTURES_REQUIRED cli_tiny_triaxial
  PASS_REGULAR_EXPRESSION "granstiff: error: --unload-first 3e-05: .*needs --direction unloading")
# Unloading probes unload first by default (20 x --strain, then half-way back): the JSON has both runs,
# and the probes start from the state after them.
add_test(NAME cli_probe_unload_first_json
         COMMAND /usr/bin/python3 -c "import json,subprocess,sys; j=json.loads(subprocess.run(sys.argv[1:],check=True,capture_output=True,text=True).stdout); o=j['options']; u=j['unload_first']; c=lambda a,b: abs(a-b)<=1e-12*abs(b); assert c(o['unload_first'],2e-5) and o['reload_fraction']==0.5, o; assert c(u['unload']['strain'][2][2],2e-5) and c(u['unload']['strain'][0][0],-1e-5) and c(u['reload']['strain'][2][2],-1e-5), u; assert u['unload']['contacts']['at_cap_before']==j['prerelaxation']['contacts']['at_cap_after'] and u['reload']['contacts']['at_cap_after']==j['n_sliding'], (u, j['n_sliding']); assert all(c['contacts']['contacts_before']==j['n_contacts'] for c in j['columns'])"
                 $<TARGET_FILE:granstiff> probe ${tiny_triaxial_out}/star-1.h5 --direction unloading --strain 1e-6 --tolerance 1e-6 --json --threads 1)
set_tests_properties(cli_probe_unload_first_json PROPERTIES FIXTURES_REQUIRED cli_tiny_triaxial TIMEOUT 300)
# granstiff solve --estimates on a sheared star point (sliding loading): the theory's estimates
# beside the solve, their errors recomputed from the JSON's tensors.
add_test(NAME cli_solve_estimates
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_solve_estimates.py
                 $<TARGET_FILE:granstiff> ${tiny_triaxial_out}/star-2.h5)
set_tests_properties(cli_solve_estimates PROPERTIES FIXTURES_REQUIRED cli_tiny_triaxial)

# Implausible states (edited copies of the tiny isotropic checkpoint): solve and probe refuse each
# with a one-line error naming the file, the field and the value, never an answer of NaN or 1e180.
add_executable(edit_checkpoint edit_checkpoint.cpp)
target_link_libraries(edit_checkpoint PRIVATE dem)
target_include_directories(edit_checkpoint PRIVATE ${PROJECT_SOURCE_DIR})
set(edited ${PROJECT_BINARY_DIR}/test-scratch/cli-edited)
foreach(edit scale-cell absurd-history self-pair zero-time-step no-pair-forces frictionless)
  add_test(NAME cli_edit_${edit}
           COMMAND /bin/sh -c "mkdir -p \"$0\" && \"$1\" \"$2\" \"$0/$3.h5\" \"$3\""
                   ${edited} $<TARGET_FILE:edit_checkpoint> ${tiny_out}/isotropic.h5 ${edit})
  set_tests_properties(cli_edit_${edit} PROPERTIES FIXTURES_REQUIRED cli_tiny FIXTURES_SETUP cli_edited_${edit})
endforeach()
function(expect_refusal name edit regex)
  add_test(NAME ${name} COMMAND $<TARGET_FILE:granstiff> ${ARGN} ${edited}/${edit}.h5)
  set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED cli_edited_${edit} WILL_FAIL FALSE
                       PASS_REGULAR_EXPRESSION "granstiff: error: .*${edit}.h5: ${regex}")
endfunction()
expect_refusal(cli_solve_refuses_scaled_cell scale-cell "box/edges: the cell's face width along cell vector 1 is [0-9.e+-]+ m" solve)
expect_refusal(cli_solve_refuses_absurd_history absurd-history "history/tangential_force: pair [0-9]+ .* 1e\\+150 N, above the Coulomb cap" solve)
expect_refusal(cli_solve_refuses_self_contact self-pair "pairs: pair 0 joins particle [0-9]+ with its own periodic image" solve)
expect_refusal(cli_probe_refuses_scaled_cell scale-cell "box/edges: the cell's face width" probe --threads 1)
expect_refusal(cli_probe_refuses_zero_time_step zero-time-step "time_step: 0 s is not a positive time step" probe --threads 1)
expect_refusal(cli_probe_refuses_missing_pair_forces no-pair-forces "contacts/overlap: pair 0 .* the stored pair forces are not this state's" probe --threads 1)
# solve --contacts frozen on a frictionless state: every contact sticks with the Mindlin K_T of
# mu = 1 (rotational unknowns, a warning), so shear is stiffer than the central-force network
# that --contacts sliding (no contact at the cap: every K_T = 0) gives.
add_test(NAME cli_solve_frozen_frictionless
         COMMAND /usr/bin/python3 -c "import json,subprocess,sys
run=lambda *o: json.loads(subprocess.run([sys.argv[1],'solve',sys.argv[2],'--json',*o],check=True,capture_output=True,text=True).stdout)
f=run('--contacts','frozen'); c=run('--contacts','sliding')
assert f['rotations'] and not c['rotations'], (f['rotations'], c['rotations'])
assert 'frictionless' in f['warnings'][0] and 'mu = 1' in f['warnings'][0], f['warnings']
assert not any('frictionless' in w for w in c['warnings']), c['warnings']
G=lambda j: j['isotropic']['shear_modulus']
assert G(f) > 1.2*G(c), (G(f), G(c))"
                 $<TARGET_FILE:granstiff> ${edited}/frictionless.h5)
set_tests_properties(cli_solve_frozen_frictionless PROPERTIES FIXTURES_REQUIRED cli_edited_frictionless)
