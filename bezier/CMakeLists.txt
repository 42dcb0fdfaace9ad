add_library(kcontact_bezier
  src/bernstein_poly.cpp
  src/bernstein_poly_interval.cpp
  src/bernstein_poly_mpfr.cpp
  src/bernstein_poly_rational.cpp
  src/nurbs_curve.cpp
  src/nurbs_surface.cpp
  src/rotation.cpp)
add_library(kcontact::bezier ALIAS kcontact_bezier)
target_include_directories(kcontact_bezier PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(kcontact_bezier PUBLIC kcontact::kernel)
kcontact_precompile(kcontact_bezier <algorithm> <cmath> <string> <utility> <vector> <kcontact/kernel/scalar.hpp> <kcontact/bezier/bernstein_poly.hpp>)
