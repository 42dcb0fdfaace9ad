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
  # With precompiled headers GCC 12 no longer treats the libstdc++ code it inlines from them as
  # system headers, and its -O3 false positives of the same family inside std::string (GCC bugs
  # 105329, 105651) reach our files as -Warray-bounds, -Wstringop-overflow and
  # -Wstringop-overread. The sanitizer build (clang, AddressSanitizer) checks bounds at run time.
  if(KCONTACT_PCH)
    target_compile_options(kcontact_flags INTERFACE -Wno-array-bounds -Wno-stringop-overflow -Wno-stringop-overread)
  endif()
endif()

# kcontact_precompile(TARGET HEADER...): TARGET's sources start from a precompiled header made
# of HEADERs (written <name>, found on the include path). Every file includes kernel/scalar.hpp,
# which parses CGAL's Interval_nt and Boost's configuration: about 2 s of every compile, paid
# once per target instead. KCONTACT_PCH=OFF compiles each file on its own includes only (the way
# to check that a file includes what it uses).
function(kcontact_precompile target)
  if(KCONTACT_PCH)
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()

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
