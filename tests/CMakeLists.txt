# Unit and property tests. Property tests read RC_PARAMS (rapidcheck): the number of random cases
# per property and a fixed seed, so that every run is deterministic and a failure prints its seed.
set(KCONTACT_RC_CASES 10000 CACHE STRING "rapidcheck cases per property")
set(KCONTACT_RC_SEED 20261212 CACHE STRING "rapidcheck seed")
set(KCONTACT_TEST_LABEL "unit" CACHE STRING "CTest label of this configuration's tests")
# The test sources are compiled at a lower optimisation level than the libraries they exercise:
# the work of a test runs in the libraries (built with the configuration's flags), and at -O3 the
# test sources were half of the Release build's compile time. Empty keeps the configuration's level.
set(KCONTACT_TEST_OPT "-O1" CACHE STRING "optimisation flag for the test sources only")
include(GoogleTest)

# The compile settings every test source shares (kcontact_test_pch must have the same ones to lend
# its precompiled header).
function(kcontact_test_settings name)
  target_link_libraries(${name} PRIVATE kcontact::app GTest::gtest GTest::gtest_main rapidcheck rapidcheck_gtest)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  if(KCONTACT_TEST_OPT)
    target_compile_options(${name} PRIVATE ${KCONTACT_TEST_OPT})
  endif()
  if(KCONTACT_SANITIZE)
    target_compile_definitions(${name} PRIVATE KCONTACT_SANITIZED=1)
  endif()
  target_compile_definitions(${name} PRIVATE KCONTACT_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                             KCONTACT_SCENES="${PROJECT_SOURCE_DIR}/scenes")
endfunction()

# One precompiled header for all the test programs (GoogleTest, rapidcheck and the kcontact
# headers most tests include): built once here, reused by every kcontact_test target.
if(KCONTACT_PCH)
  add_library(kcontact_test_pch OBJECT pch_anchor.cpp)
  kcontact_test_settings(kcontact_test_pch)
  target_precompile_headers(kcontact_test_pch PRIVATE <algorithm> <array> <cmath> <numbers> <string> <vector>
    <gtest/gtest.h> <rapidcheck.h> <rapidcheck/gtest.h> <kcontact/app/scene.hpp> <kcontact/graph/rigid_graph.hpp>)
endif()

# kcontact_test(NAME [NO_PCH] SOURCE...): a GoogleTest program whose tests ctest discovers.
# NO_PCH: the program's sources are compiled with other definitions (the CGAL tests), so they
# cannot use the shared precompiled header.
function(kcontact_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "NO_PCH" "" "")
  add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
  kcontact_test_settings(${name})
  if(KCONTACT_PCH AND NOT arg_NO_PCH)
    target_precompile_headers(${name} REUSE_FROM kcontact_test_pch)
  endif()
  gtest_discover_tests(${name}
    PROPERTIES LABELS "${KCONTACT_TEST_LABEL}"
               ENVIRONMENT "RC_PARAMS=max_success=${KCONTACT_RC_CASES} seed=${KCONTACT_RC_SEED} verbose_progress=0"
    DISCOVERY_TIMEOUT 60)
endfunction()

kcontact_test(kernel_tests kernel_test.cpp)
kcontact_test(bernstein_tests bernstein_test.cpp)
kcontact_test(nurbs_tests nurbs_test.cpp rotation_test.cpp)
kcontact_test(scene_tests scene_test.cpp)
target_link_libraries(scene_tests PRIVATE nlohmann_json::nlohmann_json)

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
  # Exit codes (1 bad input with the one-line message on stderr, 2 usage) and --fix-orientation:
  # the fixed scene it writes must validate.
  set(bad ${CMAKE_CURRENT_SOURCE_DIR}/data/bad)
  add_test(NAME cli.bad_input_exit_code COMMAND sh -c
    "$<TARGET_FILE:kcontact> validate ${bad}/kink.json 2>err.txt; rc=$?; cat err.txt; test $rc -eq 1 && grep -q 'kink.json: obstacles\\[0\\].knots\\[3\\]: kink' err.txt")
  add_test(NAME cli.usage_exit_code COMMAND sh -c "$<TARGET_FILE:kcontact> validate >/dev/null 2>&1; test $? -eq 2")
  add_test(NAME cli.fix_orientation COMMAND sh -c
    "$<TARGET_FILE:kcontact> validate ${bad}/clockwise_robot.json --fix-orientation -o fixed_orientation.json && $<TARGET_FILE:kcontact> validate fixed_orientation.json")
  set_tests_properties(cli.bad_input_exit_code cli.usage_exit_code cli.fix_orientation PROPERTIES
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} LABELS "${KCONTACT_TEST_LABEL};cli")
endif()

kcontact_test(solver_tests solver_test.cpp)
kcontact_test(curve_solver_tests curve_solver_test.cpp)
if(KCONTACT_CGAL_TESTS)
  kcontact_test(solver_cgal_tests NO_PCH solver_cgal_test.cpp)
  target_compile_definitions(solver_cgal_tests PRIVATE CGAL_USE_GMP CGAL_USE_MPFR CGAL_USE_MPFI)
  target_link_libraries(solver_cgal_tests PRIVATE MPFI::MPFI)
  # CGAL's algebraic kernel trips GCC 12's middle-end warnings inside its own headers.
  target_compile_options(solver_cgal_tests PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-use-after-free -Wno-maybe-uninitialized>)
  # Curve topology against CGAL's curve analysis (Curve_analysis_2): the same CGAL setup.
  kcontact_test(curve_cgal_tests NO_PCH curve_cgal_test.cpp)
  target_compile_definitions(curve_cgal_tests PRIVATE CGAL_USE_GMP CGAL_USE_MPFR CGAL_USE_MPFI)
  target_link_libraries(curve_cgal_tests PRIVATE MPFI::MPFI)
  target_compile_options(curve_cgal_tests PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-use-after-free -Wno-maybe-uninitialized>)
endif()
kcontact_test(rigid_graph_tests rigid_graph_test.cpp)
target_link_libraries(rigid_graph_tests PRIVATE kcontact::graph)
kcontact_test(placement_tests placement_test.cpp swept_placement_test.cpp)
target_link_libraries(placement_tests PRIVATE kcontact::contact)
kcontact_test(implicit_graph_tests implicit_graph_test.cpp pair_signature_test.cpp)
target_link_libraries(implicit_graph_tests PRIVATE kcontact::graph)
kcontact_test(shipped_graph_tests shipped_graph_test.cpp)
target_link_libraries(shipped_graph_tests PRIVATE kcontact::graph)
kcontact_test(system_io_tests system_io_test.cpp)
target_link_libraries(system_io_tests PRIVATE nlohmann_json::nlohmann_json)

if(TARGET kcontact)
  # kcontact solve: the contract output, and a bad system's exit status.
  add_test(NAME cli.solve_json COMMAND sh -c
    "$<TARGET_FILE:kcontact> solve --json ${CMAKE_CURRENT_SOURCE_DIR}/data/systems/circle_line.json > solve.json && grep -q '\"format\": \"kcontact-roots/1\"' solve.json && grep -q '\"status\": \"certified-unique\"' solve.json")
  add_test(NAME cli.solve_float_makes_no_claims COMMAND sh -c
    "$<TARGET_FILE:kcontact> solve --json --kernel float ${CMAKE_CURRENT_SOURCE_DIR}/data/systems/circle_line.json > solve_float.json && grep -q '\"status\": \"unique\"' solve_float.json && ! grep -q certified-unique solve_float.json")
  add_test(NAME cli.solve_bad_system COMMAND sh -c
    "echo '{\"format\": \"kcontact-system/1\", \"unknowns\": []}' > bad_system.json; $<TARGET_FILE:kcontact> solve bad_system.json 2>err_solve.txt; rc=$?; cat err_solve.txt; test $rc -eq 1 && grep -q 'bad_system.json: unknowns: expected a non-empty array' err_solve.txt")
  set_tests_properties(cli.solve_json cli.solve_float_makes_no_claims cli.solve_bad_system PROPERTIES
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} LABELS "${KCONTACT_TEST_LABEL};cli")
  # Curve systems (one unknown more than equations): kcontact-curves/1, no claims with the float
  # kernel, the certificate file, and the expected topology of the shipped examples.
  set(sys ${CMAKE_CURRENT_SOURCE_DIR}/data/systems)
  add_test(NAME cli.solve_curve_json COMMAND sh -c
    "$<TARGET_FILE:kcontact> solve --json ${sys}/circle.json > curve.json && grep -q '\"format\": \"kcontact-curves/1\"' curve.json && grep -q '\"status\": \"complete\"' curve.json && grep -q '\"closed\": true' curve.json && grep -q '\"certified\": true' curve.json")
  add_test(NAME cli.solve_curve_float_no_claims COMMAND sh -c
    "$<TARGET_FILE:kcontact> solve --json --kernel float ${sys}/circle.json > curve_float.json && grep -q '\"format\": \"kcontact-curves/1\"' curve_float.json && grep -q '\"certified_kernel\": false' curve_float.json && grep -q '\"samples\"' curve_float.json && ! grep -q '\"certified\": true' curve_float.json")
  add_test(NAME cli.solve_curve_certificate COMMAND sh -c
    "rm -f curve_cert.json; $<TARGET_FILE:kcontact> solve --json --certificate curve_cert.json ${sys}/circle.json > curve_cert_out.json && grep -q '\"format\": \"kcontact-curve-certificate/0\"' curve_cert.json && grep -q '\"nodes\"' curve_cert.json && grep -q '\"leaf\"' curve_cert.json")
  add_test(NAME cli.solve_curve_certificate_unwritable COMMAND sh -c
    "$<TARGET_FILE:kcontact> solve --certificate ${CMAKE_CURRENT_BINARY_DIR}/no-such-dir/cert.json ${sys}/circle.json 2>err_cert.txt; rc=$?; cat err_cert.txt; test $rc -eq 1 && grep -q 'cannot write the certificate' err_cert.txt")
  # One open arc: two vertices, both certified domain-boundary points, no loop.
  add_test(NAME cli.solve_curve_parabola COMMAND sh -c
    "$<TARGET_FILE:kcontact> solve --json ${sys}/parabola.json > parabola.json && grep -q '\"status\": \"complete\"' parabola.json && test $(grep -c '\"kind\": \"domain-boundary\"' parabola.json) -eq 2 && grep -q '\"closed\": false' parabola.json && ! grep -q '\"closed\": true' parabola.json")
  # Three unknowns: one loop; the text report says so.
  add_test(NAME cli.solve_curve_sphere_plane COMMAND sh -c
    "$<TARGET_FILE:kcontact> solve ${sys}/sphere_plane.json > sphere_plane.txt && cat sphere_plane.txt && grep -q 'status: complete' sphere_plane.txt && grep -q '1 certified, 0 uncertified; 1 closed loop' sphere_plane.txt")
  # --zero-hull: the same certified loop, some boxes proved on their zero hull, which the
  # certificate keeps as the node's no_loop_box.
  add_test(NAME cli.solve_curve_zero_hull COMMAND sh -c
    "rm -f zero_hull_cert.json; $<TARGET_FILE:kcontact> solve --json --zero-hull --certificate zero_hull_cert.json ${sys}/sphere_plane.json > zero_hull.json && grep -q '\"status\": \"complete\"' zero_hull.json && grep -q '\"closed\": true' zero_hull.json && grep -q '\"certified\": true' zero_hull.json && grep -q '\"no_loop_hulls_proved\": [1-9]' zero_hull.json && grep -q '\"no_loop_box\"' zero_hull_cert.json && $<TARGET_FILE:kcontact> solve --json ${sys}/sphere_plane.json > no_zero_hull.json && grep -q '\"no_loop_hulls_tried\": 0,' no_zero_hull.json")
  # A singular curve (a sphere touching a cylinder along a circle): reported degenerate, with a
  # singular-curve region and a singular vertex, none certified; without the probe, no region.
  add_test(NAME cli.solve_curve_singular_curve COMMAND sh -c
    "$<TARGET_FILE:kcontact> solve --json ${sys}/sphere_in_cylinder.json > sphere_in_cylinder.json && grep -q '\"status\": \"degenerate\"' sphere_in_cylinder.json && grep -q '\"singular_curve_leaves\": [1-9]' sphere_in_cylinder.json && grep -q '\"kind\": \"singular\"' sphere_in_cylinder.json && ! grep -q '\"certified\": true' sphere_in_cylinder.json && ! grep -qF '\"singular_curve_regions\": []' sphere_in_cylinder.json && $<TARGET_FILE:kcontact> solve --json --no-singular-curve-probe ${sys}/sphere_in_cylinder.json > sphere_in_cylinder_off.json && grep -qF '\"singular_curve_regions\": []' sphere_in_cylinder_off.json && grep -q '\"singular_curve_probes\": 0,' sphere_in_cylinder_off.json")
  set_tests_properties(cli.solve_curve_json cli.solve_curve_float_no_claims cli.solve_curve_certificate
    cli.solve_curve_certificate_unwritable cli.solve_curve_parabola cli.solve_curve_sphere_plane cli.solve_curve_zero_hull
    cli.solve_curve_singular_curve PROPERTIES
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} LABELS "${KCONTACT_TEST_LABEL};cli")
endif()

kcontact_test(graph_io_tests graph_io_test.cpp)
target_link_libraries(graph_io_tests PRIVATE nlohmann_json::nlohmann_json)

if(TARGET kcontact)
  # kcontact graph: the exits that come before any graph is built (usage 2, bad input 1 with the
  # one-line message, an output directory that cannot be written 1).
  set(bad ${CMAKE_CURRENT_SOURCE_DIR}/data/bad)
  set(good ${CMAKE_CURRENT_SOURCE_DIR}/data/good)
  add_test(NAME cli.graph_needs_rigid COMMAND sh -c
    "$<TARGET_FILE:kcontact> graph ${good}/small.json -o graph_norigid 2>err_graph_rigid.txt; rc=$?; cat err_graph_rigid.txt; test $rc -eq 2 && grep -q 'only the rigid 2-contact graph exists yet' err_graph_rigid.txt")
  add_test(NAME cli.graph_needs_output COMMAND sh -c "$<TARGET_FILE:kcontact> graph ${good}/small.json --rigid >/dev/null 2>&1; test $? -eq 2")
  add_test(NAME cli.graph_missing_scene COMMAND sh -c
    "$<TARGET_FILE:kcontact> graph no-such-scene.json --rigid -o graph_missing 2>err_graph_missing.txt; rc=$?; cat err_graph_missing.txt; test $rc -eq 1 && grep -q 'no-such-scene.json' err_graph_missing.txt")
  add_test(NAME cli.graph_bad_scene COMMAND sh -c
    "$<TARGET_FILE:kcontact> graph ${bad}/kink.json --rigid -o graph_bad 2>err_graph_bad.txt; rc=$?; cat err_graph_bad.txt; test $rc -eq 1 && grep -q 'kink.json: obstacles\\[0\\].knots\\[3\\]: kink' err_graph_bad.txt")
  add_test(NAME cli.graph_implicit COMMAND sh -c
    "rm -rf graph_implicit && $<TARGET_FILE:kcontact> graph ${good}/small_implicit.json --rigid --time-limit 4 -o graph_implicit && grep -qE '\"status\": \"(complete|budget|degenerate)\"' graph_implicit/graph.json && grep -q '<svg' graph_implicit/graph.svg")
  add_test(NAME cli.graph_unwritable_dir COMMAND sh -c
    "rm -rf graph_file && echo x > graph_file; $<TARGET_FILE:kcontact> graph ${good}/small.json --rigid -o graph_file/out 2>err_graph_unwritable.txt; rc=$?; cat err_graph_unwritable.txt; test $rc -eq 1 && grep -q 'kcontact: cannot write graph_file/out/graph.json' err_graph_unwritable.txt")
  set_tests_properties(cli.graph_needs_rigid cli.graph_needs_output cli.graph_missing_scene cli.graph_bad_scene
    cli.graph_implicit cli.graph_unwritable_dir PROPERTIES
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} LABELS "${KCONTACT_TEST_LABEL};cli")
  # The golden ellipse-between-lines scene end to end: complete, the four closed-form lines.
  add_test(NAME cli.graph_ellipse_lines COMMAND sh -c
    "rm -rf graph_ellipse && $<TARGET_FILE:kcontact> graph ${CMAKE_CURRENT_SOURCE_DIR}/data/scenes/ellipse-between-lines.json --rigid -o graph_ellipse && grep -q '\"format\": \"kcontact-graph/1\"' graph_ellipse/graph.json && grep -q '\"status\": \"complete\"' graph_ellipse/graph.json && test $(grep -c '\"kind\": \"2-contact\"' graph_ellipse/graph.json) -eq 4 && grep -q 'kcontact-stats/1' graph_ellipse/stats.json && grep -q '<svg' graph_ellipse/graph.svg")
  # A per-tuple cap of one box, or of 100000 work units, stops the solution tuples: the graph is
  # written, marked budget (and the note names the work cap).
  add_test(NAME cli.graph_tuple_budget COMMAND sh -c
    "rm -rf graph_tuple_budget && $<TARGET_FILE:kcontact> graph ${CMAKE_CURRENT_SOURCE_DIR}/data/scenes/ellipse-between-lines.json --rigid --tuple-max-boxes 1 --tuple-time-limit 0 -o graph_tuple_budget && grep -q '\"status\": \"budget\"' graph_tuple_budget/graph.json && $<TARGET_FILE:kcontact> graph ${CMAKE_CURRENT_SOURCE_DIR}/data/scenes/ellipse-between-lines.json --rigid --tuple-max-work 100000 -o graph_tuple_budget && grep -q '\"status\": \"budget\"' graph_tuple_budget/graph.json && grep -q 'stopped by its work cap (100000 units' graph_tuple_budget/graph.json && $<TARGET_FILE:kcontact> graph ${CMAKE_CURRENT_SOURCE_DIR}/data/scenes/ellipse-between-lines.json --rigid --tuple-max-boxes 0 -o graph_tuple_budget >/dev/null 2>&1; test $? -eq 2 && { $<TARGET_FILE:kcontact> graph ${CMAKE_CURRENT_SOURCE_DIR}/data/scenes/ellipse-between-lines.json --rigid --band-max-boxes 0 -o graph_tuple_budget >/dev/null 2>&1; test $? -eq 2; } && { $<TARGET_FILE:kcontact> graph ${CMAKE_CURRENT_SOURCE_DIR}/data/scenes/ellipse-between-lines.json --rigid --band-max-work -1 -o graph_tuple_budget >/dev/null 2>&1; test $? -eq 2; }")
  # A number option out of its bounds is a usage error (exit 2) whose message states the bound.
  add_test(NAME cli.graph_number_bounds COMMAND sh -c
    "$<TARGET_FILE:kcontact> graph ${CMAKE_CURRENT_SOURCE_DIR}/data/scenes/ellipse-between-lines.json --rigid --max-boxes 0 -o graph_number_bounds 2>&1 | grep -q -e \"--max-boxes: '0' is not a number > 0\" && $<TARGET_FILE:kcontact> graph ${CMAKE_CURRENT_SOURCE_DIR}/data/scenes/ellipse-between-lines.json --rigid --time-limit inf -o graph_number_bounds 2>&1 | grep -q \"'inf' is not a finite number\" && { $<TARGET_FILE:kcontact> graph ${CMAKE_CURRENT_SOURCE_DIR}/data/scenes/ellipse-between-lines.json --rigid --theta-weight -1 -o graph_number_bounds >/dev/null 2>&1; test $? -eq 2; }")
  # The free status proved along all four edges; --no-edge-proofs leaves it sampled.
  add_test(NAME cli.graph_edge_proofs COMMAND sh -c
    "rm -rf graph_edge_proofs && $<TARGET_FILE:kcontact> graph ${CMAKE_CURRENT_SOURCE_DIR}/data/scenes/ellipse-between-lines.json --rigid -o graph_edge_proofs && test $(grep -c '\"free_status\": \"certified\"' graph_edge_proofs/graph.json) -eq 4 && grep -q '\"edges_certified\": 4' graph_edge_proofs/stats.json && $<TARGET_FILE:kcontact> graph ${CMAKE_CURRENT_SOURCE_DIR}/data/scenes/ellipse-between-lines.json --rigid --no-edge-proofs -o graph_edge_proofs && test $(grep -c '\"free_status\": \"sampled\"' graph_edge_proofs/graph.json) -eq 4")
  set_tests_properties(cli.graph_ellipse_lines cli.graph_tuple_budget cli.graph_edge_proofs PROPERTIES WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    LABELS "${KCONTACT_TEST_LABEL};cli")
  # Every shipped scene: the command runs within a short budget and writes its three files (a
  # partial graph is marked "budget").
  foreach(scene ${KCONTACT_SHIPPED_SCENES})
    get_filename_component(stem ${scene} NAME_WE)
    add_test(NAME cli.graph.${stem} COMMAND sh -c
      "rm -rf graph_${stem} && $<TARGET_FILE:kcontact> graph ${scene} --rigid --time-limit 4 -o graph_${stem} && ls graph_${stem}/*.json graph_${stem}/*.svg && grep -qE '\"status\": \"(complete|budget|degenerate)\"' graph_${stem}/*graph*.json")
    set_tests_properties(cli.graph.${stem} PROPERTIES WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
      LABELS "${KCONTACT_TEST_LABEL};cli")
  endforeach()
endif()
kcontact_test(curvature_contact_tests curvature_contact_test.cpp)
target_link_libraries(curvature_contact_tests PRIVATE kcontact::contact)
kcontact_test(band_system_tests band_system_test.cpp)
target_link_libraries(band_system_tests PRIVATE kcontact::contact kcontact::app)
kcontact_test(diagonal_band_tests diagonal_band_test.cpp)
target_link_libraries(diagonal_band_tests PRIVATE kcontact::graph)
kcontact_test(band_sweep_tests band_sweep_test.cpp)
target_link_libraries(band_sweep_tests PRIVATE kcontact::graph kcontact::app)
kcontact_test(deformable_contact_tests deformable_contact_test.cpp)
target_link_libraries(deformable_contact_tests PRIVATE kcontact::contact)
