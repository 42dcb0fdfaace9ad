# Contact constraint builders (DESIGN.md section 3, paper section 4).
add_library(kcontact_contact src/rigid_two_contact.cpp src/implicit_contact.cpp src/placement.cpp src/curvature_contact.cpp
            src/deformable_contact.cpp src/swept_placement.cpp src/swept_implicit_placement.cpp src/convex_prune.cpp
            src/band_system.cpp src/robot_arcs.cpp src/pair_signature.cpp)
add_library(kcontact::contact ALIAS kcontact_contact)
target_include_directories(kcontact_contact PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(kcontact_contact PUBLIC kcontact::solver kcontact::bezier)
kcontact_precompile(kcontact_contact <algorithm> <cmath> <string> <utility> <vector> <kcontact/bezier/nurbs_curve.hpp> <kcontact/solver/curve_solver.hpp>
                    <kcontact/contact/rigid_two_contact.hpp> <kcontact/contact/placement.hpp>)
