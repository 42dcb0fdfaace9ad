add_library(kcontact_kernel
  src/rational.cpp
  src/interval.cpp
  src/mpfr_interval.cpp
  src/self_check.cpp)
add_library(kcontact::kernel ALIAS kcontact_kernel)
target_include_directories(kcontact_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(kcontact_kernel PUBLIC kcontact_flags CGAL::CGAL MPFI::MPFI PkgConfig::GMPXX PkgConfig::MPFR PkgConfig::GMP)
