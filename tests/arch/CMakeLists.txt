# Layering checks: core includes no Qt/VTK/ui/app; parallax-cli links no Qt, VTK or PCL.
add_test(NAME arch.layering COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.sh ${PROJECT_SOURCE_DIR} $<TARGET_FILE:parallax-cli>)
set_tests_properties(arch.layering PROPERTIES LABELS arch)
