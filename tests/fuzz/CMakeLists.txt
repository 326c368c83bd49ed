# Fuzz targets. With PARALLAX_FUZZ (preset `fuzz`, clang) each is a libFuzzer binary fuzz_<name>; in the
# regular build each is replay_<name>, which ctest runs over the seed corpus and every regression input.
function(parallax_fuzz_target name)
  if(PARALLAX_FUZZ)
    set(target fuzz_${name})
    add_executable(${target} fuzz_${name}.cpp)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    set(target replay_${name})
    add_executable(${target} fuzz_${name}.cpp replay_main.cpp)
    add_test(NAME fuzz.${name}.replay
             COMMAND ${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    set_tests_properties(fuzz.${name}.replay PROPERTIES LABELS fuzz TIMEOUT 120)
  endif()
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${ARGN} parallax_options)
endfunction()

parallax_fuzz_target(config parallax::config)
parallax_fuzz_target(bundle parallax::deploy nlohmann_json::nlohmann_json)
parallax_fuzz_target(ground_truth parallax::eval)
parallax_fuzz_target(calibration parallax::calib)
parallax_fuzz_target(v4l2_decode parallax::capture)
parallax_fuzz_target(mavlink parallax::mavlink)
