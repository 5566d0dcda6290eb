# Warnings and sanitizers for every target of the project, set through one interface target so no
# directory-wide flags leak into third-party code.
add_library(aida_compile_options INTERFACE)
add_library(aida::compile_options ALIAS aida_compile_options)
target_compile_options(aida_compile_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
# GCC 12 reports -Warray-bounds false positives inside Eigen's AVX packet loads of small fixed-size vectors
# (GCC bug 106247 and relatives); the check is kept for other compilers.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12 AND
   CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(aida_compile_options INTERFACE -Wno-array-bounds)
endif()
if(AIDA_WERROR)
  target_compile_options(aida_compile_options INTERFACE -Werror)
endif()
if(AIDA_SANITIZE)
  target_compile_options(aida_compile_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(aida_compile_options INTERFACE -fsanitize=address,undefined)
endif()

# Baseline x86-64 only. Debian's libceres.a is compiled for baseline x86-64, and its Eigen template
# instantiations are COMDAT functions that the linker merges with ours: with -march=x86-64-v3 a GEMM could
# pack with one ISA's block sizes and multiply with the other's, or allocate with one alignment convention
# and free with the other. Measured here: heap corruption in BC-RNN and AIDA training, release builds only.
# AIDA_X86_64_V3 stays available for builds that link Ceres as a shared library with hidden Eigen symbols.
option(AIDA_X86_64_V3 "Compile for x86-64-v3 (unsafe with a static baseline Ceres, see above)" OFF)
if(AIDA_X86_64_V3 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_compile_options(aida_compile_options INTERFACE -march=x86-64-v3)
else()
  # For the same reason, allocate as libceres.a does: glibc's malloc is already 16-byte aligned, and under
  # AddressSanitizer Eigen would otherwise switch to its own aligned allocator in our code only.
  target_compile_definitions(aida_compile_options INTERFACE EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
