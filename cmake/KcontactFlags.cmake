# Compiler flags every kcontact target gets through the `kcontact_flags` interface target.
# Interval arithmetic needs IEEE semantics: no fast-math, no FMA contraction, rounding-mode
# aware code generation (the FPU is switched to upward rounding inside interval operations).
add_library(kcontact_flags INTERFACE)
target_compile_features(kcontact_flags INTERFACE cxx_std_20)
target_compile_options(kcontact_flags INTERFACE
  $<$<CXX_COMPILER_ID:GNU>:-frounding-math>
  -ffp-contract=off
  $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-fast-math>)
if(KCONTACT_WERROR)
  target_compile_options(kcontact_flags INTERFACE -Wall -Wextra -Werror)
else()
  target_compile_options(kcontact_flags INTERFACE -Wall -Wextra)
endif()

# GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string operator+ at -O2
# (GCC bug 105329); they would break -Werror builds of ordinary string code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12 AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(kcontact_flags INTERFACE -Wno-restrict)
endif()

foreach(flag_var CMAKE_CXX_FLAGS CMAKE_CXX_FLAGS_RELEASE CMAKE_CXX_FLAGS_RELWITHDEBINFO)
  if("${${flag_var}}" MATCHES "-ffast-math|-Ofast")  # refuse: see the FATAL_ERROR below
    message(FATAL_ERROR "kcontact refuses ${flag_var}='${${flag_var}}': interval arithmetic needs IEEE rounding")
  endif()
endforeach()

if(KCONTACT_SANITIZE)
  # AddressSanitizer + UndefinedBehaviorSanitizer for the `sanitize` test configuration.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
