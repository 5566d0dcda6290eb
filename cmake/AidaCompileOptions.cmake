# Compile options of the project's targets, through interface targets so no directory-wide flags leak
# into third-party code:
#   aida::warnings         warnings (as errors) and sanitizers; every target
#   aida::compile_options  aida::warnings plus the instruction set of the numerical code (the highest
#                          x86-64 level the build machine runs); every target except aida::ceres_fits
add_library(aida_warnings INTERFACE)
add_library(aida::warnings ALIAS aida_warnings)
target_compile_options(aida_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow $<$<COMPILE_LANGUAGE:CXX>:-Wnon-virtual-dtor>)
# GCC 12 reports -Warray-bounds false positives inside Eigen's AVX packet loads of small fixed-size vectors
# (GCC bug 106247 and relatives); the check is kept for other compilers.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12 AND
   CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(aida_warnings INTERFACE -Wno-array-bounds)
endif()
if(AIDA_WERROR)
  target_compile_options(aida_warnings INTERFACE -Werror)
endif()
if(AIDA_SANITIZE)
  target_compile_options(aida_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(aida_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(AIDA_TSAN)
  if(AIDA_SANITIZE)
    message(FATAL_ERROR "AIDA_TSAN and AIDA_SANITIZE cannot be combined (ThreadSanitizer excludes AddressSanitizer)")
  endif()
  target_compile_options(aida_warnings INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(aida_warnings INTERFACE -fsanitize=thread)
endif()
# AIDA_FUZZ (clang only): every target gets libFuzzer's coverage instrumentation; the fuzz targets in
# tests/fuzz link libFuzzer's main (-fsanitize=fuzzer).
if(AIDA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "AIDA_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
  endif()
  target_compile_options(aida_warnings INTERFACE -fsanitize=fuzzer-no-link)
endif()

add_library(aida_compile_options INTERFACE)
add_library(aida::compile_options ALIAS aida_compile_options)
target_link_libraries(aida_compile_options INTERFACE aida_warnings)

# The numerical code is compiled for the highest x86-64 level the build machine runs, which is where it runs
# (every build is from source): x86-64-v4 (AVX-512) or x86-64-v3 (AVX2 + FMA). Measured on this project's
# machines (bench_training, one core): v3 is 1.5-2x faster than baseline; v4 is another 20 % on BC-RNN
# training and 7 % on AIDA's. AIDA_X86_64_LEVEL caps it (v3, or baseline for a portable binary).
# Debian's libceres.a is compiled for baseline x86-64, and its Eigen template instantiations are COMDAT
# functions a linker would merge with ours: a GEMM could then pack with one instruction set's block sizes and
# multiply with the other's (seen here: heap corruption in BC-RNN and AIDA training, release builds only).
# So everything that calls Ceres lives in aida::ceres_fits, a shared library built for baseline x86-64
# that exports only our API (estimation/ceres_fits.map); the types crossing it are plain structs or
# unaligned (Eigen::DontAlign) fixed-size vectors, and no Eigen heap block crosses it.
set(AIDA_X86_64_LEVEL "best" CACHE STRING "x86-64 level of the numerical code: best (of v4 and v3 the build machine runs), v3 or baseline")
set_property(CACHE AIDA_X86_64_LEVEL PROPERTY STRINGS best v3 baseline)
if(NOT AIDA_X86_64_LEVEL MATCHES "^(best|v3|baseline)$")
  message(FATAL_ERROR "AIDA_X86_64_LEVEL must be best, v3 or baseline (got '${AIDA_X86_64_LEVEL}')")
endif()
set(AIDA_X86_64_MARCH "")
if(NOT AIDA_X86_64_LEVEL STREQUAL "baseline" AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  include(CheckCXXSourceRuns)
  set(CMAKE_REQUIRED_FLAGS "-march=x86-64-v3")
  check_cxx_source_runs("int main() { __builtin_cpu_init(); return (__builtin_cpu_supports(\"avx2\") && __builtin_cpu_supports(\"fma\")) ? 0 : 1; }"
                        AIDA_HOST_HAS_X86_64_V3)
  if(AIDA_X86_64_LEVEL STREQUAL "best")
    set(CMAKE_REQUIRED_FLAGS "-march=x86-64-v4")
    check_cxx_source_runs("int main() { __builtin_cpu_init(); return (__builtin_cpu_supports(\"avx512f\") && __builtin_cpu_supports(\"avx512bw\") && __builtin_cpu_supports(\"avx512cd\") && __builtin_cpu_supports(\"avx512dq\") && __builtin_cpu_supports(\"avx512vl\")) ? 0 : 1; }"
                          AIDA_HOST_HAS_X86_64_V4)
  endif()
  unset(CMAKE_REQUIRED_FLAGS)
  if(AIDA_HOST_HAS_X86_64_V4)
    set(AIDA_X86_64_MARCH "x86-64-v4")
  elseif(AIDA_HOST_HAS_X86_64_V3)
    set(AIDA_X86_64_MARCH "x86-64-v3")
  endif()
endif()
if(AIDA_X86_64_MARCH)
  target_compile_options(aida_compile_options INTERFACE -march=${AIDA_X86_64_MARCH})
  message(STATUS "Numerical code compiled for ${AIDA_X86_64_MARCH}")
endif()
# GCC 12's own AVX-512 intrinsics read an undefined register as a pass-through operand, which its
# (maybe-)uninitialized warnings report inside Eigen's packet reductions (GCC bug 105593; Debian 12's GCC 12.2 has it).
if(AIDA_X86_64_MARCH STREQUAL "x86-64-v4" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(aida_compile_options INTERFACE -Wno-uninitialized -Wno-maybe-uninitialized)
endif()
# Eigen code built for baseline x86-64 allocates as libceres.a does, with plain malloc (16-byte aligned on
# glibc); without this, AddressSanitizer builds would switch our code alone to Eigen's own allocator.
add_library(aida_baseline_eigen INTERFACE)
add_library(aida::baseline_eigen ALIAS aida_baseline_eigen)
target_compile_definitions(aida_baseline_eigen INTERFACE EIGEN_MALLOC_ALREADY_ALIGNED=1)
if(NOT AIDA_X86_64_MARCH)
  target_link_libraries(aida_compile_options INTERFACE aida_baseline_eigen)
endif()
