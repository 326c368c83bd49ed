# MAVLink against an independent implementation: parallax-cli fly decoded by node-mavlink (npm).
add_test(NAME mavlink.fly_roundtrip
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_roundtrip.sh $<TARGET_FILE:parallax-cli> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/tmp/fly_roundtrip)
set_tests_properties(mavlink.fly_roundtrip PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77 LABELS cli RUN_SERIAL TRUE)
