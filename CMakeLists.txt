# fieldtune: a live response-surface optimisation service.
cmake_minimum_required(VERSION 3.25)
project(fieldtune VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# ccache where it is installed (scripts/install-deps.sh installs it): the release and sanitize trees and every
# rebuild after a small change reuse objects. Paths below the source folder are hashed relative to it, so two
# checkouts of the same commit share the cache.
find_program(FIELDTUNE_CCACHE ccache)
if(FIELDTUNE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} CCACHE_NOHASHDIR=1
      ${FIELDTUNE_CCACHE})
endif()

option(FIELDTUNE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FIELDTUNE_BENCH "Build the benchmarks in tests/bench" ON)
option(FIELDTUNE_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; adds ASan + UBSan)" OFF)
option(FIELDTUNE_TSAN "Build with ThreadSanitizer (clang; the tsan preset)" OFF)
if(FIELDTUNE_TSAN AND (FIELDTUNE_SANITIZE OR FIELDTUNE_FUZZ))
  message(FATAL_ERROR "FIELDTUNE_TSAN cannot be combined with AddressSanitizer (FIELDTUNE_SANITIZE, FIELDTUNE_FUZZ)")
endif()
if(FIELDTUNE_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FIELDTUNE_FUZZ needs clang (libFuzzer): configure with CXX=clang++-16 or the sanitize preset")
endif()

# The x86-64-v3 instruction set (AVX2, FMA, BMI2: x86 processors since about 2013) where the compiler can target it
# and the building machine can run it: Eigen's matrix products, the IRLS passes and the vectorised exp/log run on
# 4-wide registers with fused multiply-adds (binomial_bench at n = 100k, k = 8: the binomial analysis with its
# per-term LR tests 426 -> 238 ms, the OLS full analysis 135 -> 110 ms). `make run` and `make test` build and run on the
# same machine; -DFIELDTUNE_X86_64_V3=OFF builds for the x86-64 baseline, for a binary that must run on older hosts.
# Results differ from a baseline build's in the last bits only (fused multiply-adds round once): the same 420 tests
# pass, and field_sim's tables agree to the printed digit but one. The sanitizer trees stay on the baseline (they
# check memory and threads, not speed).
include(CheckCXXSourceRuns)
set(CMAKE_REQUIRED_FLAGS -march=x86-64-v3)
check_cxx_source_runs("int main() { __builtin_cpu_init(); return __builtin_cpu_supports(\"avx2\") && __builtin_cpu_supports(\"fma\") && __builtin_cpu_supports(\"bmi2\") ? 0 : 1; }" FIELDTUNE_HOST_RUNS_X86_64_V3)
unset(CMAKE_REQUIRED_FLAGS)
option(FIELDTUNE_X86_64_V3 "Build for x86-64-v3 (AVX2, FMA)" ${FIELDTUNE_HOST_RUNS_X86_64_V3})
if(FIELDTUNE_X86_64_V3 AND NOT (FIELDTUNE_SANITIZE OR FIELDTUNE_FUZZ OR FIELDTUNE_TSAN))
  add_compile_options(-march=x86-64-v3)
endif()

# Warnings as an INTERFACE target (cpp-best-practices cmake_template).
add_library(fieldtune_warnings INTERFACE)
target_compile_options(fieldtune_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow)
# clang checks the thread-safety annotations (server/base/thread_annotations.h): GUARDED_BY members touched without
# their mutex, EXCLUDES violated, ... are errors in every clang tree (build/sanitize and build/tsan).
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  target_compile_options(fieldtune_warnings INTERFACE -Wthread-safety -Werror=thread-safety)
endif()

# The clang trees link with lld where it is installed (scripts/install-deps.sh): a sanitized test executable links in
# 0.4 s instead of 2 s with GNU ld. (The release tree keeps GNU ld: its links are short, and g++ -flto needs its plugin.)
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  include(CheckLinkerFlag)
  check_linker_flag(CXX "-fuse-ld=lld" FIELDTUNE_HAS_LLD)
  if(FIELDTUNE_HAS_LLD)
    add_link_options(-fuse-ld=lld)
  endif()
endif()

add_library(fieldtune_sanitizers INTERFACE)
if(FIELDTUNE_SANITIZE OR FIELDTUNE_FUZZ)
  target_compile_options(fieldtune_sanitizers INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(fieldtune_sanitizers INTERFACE -fsanitize=address,undefined)
endif()
if(FIELDTUNE_FUZZ)
  target_compile_options(fieldtune_sanitizers INTERFACE -fsanitize=fuzzer-no-link)
endif()
if(FIELDTUNE_TSAN)
  target_compile_options(fieldtune_sanitizers INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(fieldtune_sanitizers INTERFACE -fsanitize=thread)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

enable_testing()
add_subdirectory(core)
add_subdirectory(schema)
add_subdirectory(server)
add_subdirectory(tests)
if(FIELDTUNE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
