# Smoke tests of each parallax-cli subcommand, good and bad input, through a real process.
set(CLI_SMOKE ${CMAKE_CURRENT_SOURCE_DIR}/cli_smoke.sh)
foreach(case version params params_markdown_current sample_and_run run_bad_config run_bad_set run_bad_source
             info devices calibrate calibrate_bad eval_pair eval_dataset eval_sim_classes bench run_obstacles run_regions export_and_fly fly_pacing mavlink_listen fly_two_cameras score tune sweep run_broken_source run_ground_truth
             record_and_replay exit_codes export_safety fly_broken_gst run_output_folder hostile_inputs self_mask)
  add_test(NAME cli.${case}
           COMMAND bash ${CLI_SMOKE} ${case} $<TARGET_FILE:parallax-cli> ${CMAKE_CURRENT_BINARY_DIR}/tmp/${case}
                   ${PROJECT_SOURCE_DIR} ${PARALLAX_SHARED_DATA})
  set_tests_properties(cli.${case} PROPERTIES TIMEOUT 300 LABELS cli SKIP_RETURN_CODE 77)
endforeach()

# Soak: 2000 frames on a looped clip; memory, threads and file descriptors stay flat (tests/cli/soak.sh).
add_test(NAME soak.run_2000 COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/soak.sh $<TARGET_FILE:parallax-cli> ${CMAKE_CURRENT_BINARY_DIR}/tmp/soak 2000)
set_tests_properties(soak.run_2000 PROPERTIES TIMEOUT 600 LABELS soak)

# A sweep on a real single-node Slurm cluster started by the test (munged, slurmctld, slurmd) against the same plan
# run locally with GNU parallel (tests/cli/sweep_slurm.sh).
add_test(NAME slurm.sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_slurm.sh $<TARGET_FILE:parallax-cli> ${CMAKE_CURRENT_BINARY_DIR}/tmp/slurm_sweep
                                  ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm.sweep PROPERTIES TIMEOUT 420 LABELS slurm)

# Parity: the desk app's path (Runner), run and fly give byte-identical obstacles and OBSTACLE_DISTANCE payloads
# (tests/cli/test_parity.cpp). Under a cross build the CLI runs through the same emulator as the test.
add_executable(test_parity test_parity.cpp)
target_link_libraries(test_parity PRIVATE parallax::core parallax::flight parallax_test_support GTest::gtest nlohmann_json::nlohmann_json parallax_options)
add_test(NAME parity.desk_run_fly
         COMMAND test_parity $<TARGET_FILE:parallax-cli> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/tmp/parity ${CMAKE_CROSSCOMPILING_EMULATOR})
set_tests_properties(parity.desk_run_fly PROPERTIES TIMEOUT 300 LABELS parity RUN_SERIAL TRUE)
