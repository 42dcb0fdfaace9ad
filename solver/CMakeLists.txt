# One translation unit per scalar type for each solver (the implementations are the private
# *_impl.hpp headers): the heaviest code of the build compiles in parallel.
add_library(kcontact_solver
  src/zero_dim_solver.cpp
  src/zero_dim_solver_double.cpp
  src/zero_dim_solver_interval.cpp
  src/zero_dim_solver_mpfr.cpp
  src/zero_dim_solver_rational.cpp
  src/curve_solver.cpp
  src/curve_solver_double.cpp
  src/curve_solver_interval.cpp
  src/curve_solver_mpfr.cpp
  src/curve_solver_rational.cpp
  src/dense.cpp)
add_library(kcontact::solver ALIAS kcontact_solver)
target_include_directories(kcontact_solver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(kcontact_solver PUBLIC kcontact::bezier PRIVATE Eigen3::Eigen)
kcontact_precompile(kcontact_solver <algorithm> <cmath> <string> <utility> <vector> <kcontact/solver/curve_solver.hpp> <kcontact/solver/zero_dim_solver.hpp>)
