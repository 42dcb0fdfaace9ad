# Unit and property tests. Property tests read RC_PARAMS (rapidcheck): the number of random cases
# per property and a fixed seed, so that every run is deterministic and a failure prints its seed.
set(KCONTACT_RC_CASES 10000 CACHE STRING "rapidcheck cases per property")
set(KCONTACT_RC_SEED 20261212 CACHE STRING "rapidcheck seed")
set(KCONTACT_TEST_LABEL "unit" CACHE STRING "CTest label of this configuration's tests")
include(GoogleTest)

function(kcontact_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE kcontact::app GTest::gtest GTest::gtest_main rapidcheck rapidcheck_gtest)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE KCONTACT_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                             KCONTACT_SCENES="${PROJECT_SOURCE_DIR}/scenes")
  gtest_discover_tests(${name}
    PROPERTIES LABELS "${KCONTACT_TEST_LABEL}"
               ENVIRONMENT "RC_PARAMS=max_success=${KCONTACT_RC_CASES} seed=${KCONTACT_RC_SEED} verbose_progress=0"
    DISCOVERY_TIMEOUT 60)
endfunction()

kcontact_test(kernel_tests kernel_test.cpp)
kcontact_test(bernstein_tests bernstein_test.cpp)
kcontact_test(nurbs_tests nurbs_test.cpp rotation_test.cpp)
kcontact_test(scene_tests scene_test.cpp)

if(TARGET kcontact)
  # End-to-end: the executable on every shipped scene, and on bad input.
  file(GLOB KCONTACT_SHIPPED_SCENES ${PROJECT_SOURCE_DIR}/scenes/*.json)
  foreach(scene ${KCONTACT_SHIPPED_SCENES})
    get_filename_component(stem ${scene} NAME_WE)
    add_test(NAME cli.validate.${stem} COMMAND kcontact validate ${scene})
    add_test(NAME cli.render.${stem} COMMAND kcontact render ${scene} -o ${CMAKE_CURRENT_BINARY_DIR}/render_${stem}.svg)
    set_tests_properties(cli.validate.${stem} cli.render.${stem} PROPERTIES LABELS "${KCONTACT_TEST_LABEL};cli")
  endforeach()
  add_test(NAME cli.bad_input_fails COMMAND kcontact validate ${CMAKE_CURRENT_SOURCE_DIR}/data/bad/nonmonotone_knots.json)
  set_tests_properties(cli.bad_input_fails PROPERTIES WILL_FAIL TRUE LABELS "${KCONTACT_TEST_LABEL};cli")
endif()
