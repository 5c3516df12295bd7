# Native build of the meeso firmware: the portable core, the native board
# (simulated clock, emulated I2C bus, MLX90393 emulator), the C ABI shared
# library that Python steps tick by tick, and the GoogleTest suite.
cmake_minimum_required(VERSION 3.16)
project(meeso_firmware C CXX)

option(MEESO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

# Determinism: the same float operations, in the same order, on x86-64 (SSE)
# and on the Cortex-M3 (soft float) give the same bits, so the DAC code
# sequences match exactly. Never let the compiler contract a*b+c into an FMA.
set(MEESO_COMMON_FLAGS -Wall -Wextra -Wshadow -Wdouble-promotion -ffp-contract=off -fno-fast-math)
if(MEESO_SANITIZE)
  # vptr checks need RTTI, which the core and the native board are built without.
  list(APPEND MEESO_COMMON_FLAGS -fsanitize=address,undefined -fno-sanitize=vptr -fno-sanitize-recover=all
       -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# --- portable core: C++11, no exceptions, no RTTI, no Arduino ---------------
file(GLOB MEESO_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/core/*.cpp)
add_library(meeso_core STATIC ${MEESO_CORE_SOURCES})
target_include_directories(meeso_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/core)
target_compile_options(meeso_core PRIVATE ${MEESO_COMMON_FLAGS} -fno-exceptions -fno-rtti)
set_target_properties(meeso_core PROPERTIES CXX_STANDARD 11 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS ON
                                            POSITION_INDEPENDENT_CODE ON)
# The build id reported by `id` (git hash of the source tree).
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                OUTPUT_VARIABLE MEESO_GIT_HASH OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT MEESO_GIT_HASH)
  set(MEESO_GIT_HASH "unknown")
endif()
target_compile_definitions(meeso_core PUBLIC MEESO_BUILD_ID="${MEESO_GIT_HASH}")

# --- native board + emulators (C++11 too: they also run under QEMU) ---------
file(GLOB MEESO_NATIVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/native/*.cpp)
list(FILTER MEESO_NATIVE_SOURCES EXCLUDE REGEX ".*/meeso_native_abi\\.cpp$")
add_library(meeso_native_board STATIC ${MEESO_NATIVE_SOURCES})
target_include_directories(meeso_native_board PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/native)
target_link_libraries(meeso_native_board PUBLIC meeso_core)
target_compile_options(meeso_native_board PRIVATE ${MEESO_COMMON_FLAGS} -fno-exceptions -fno-rtti)
set_target_properties(meeso_native_board PROPERTIES CXX_STANDARD 11 CXX_STANDARD_REQUIRED ON
                                                    POSITION_INDEPENDENT_CODE ON)

# --- C ABI shared library for Python -----------------------------------------
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/native/meeso_native_abi.cpp)
  add_library(meeso_native SHARED ${CMAKE_CURRENT_SOURCE_DIR}/native/meeso_native_abi.cpp)
  target_link_libraries(meeso_native PRIVATE meeso_native_board)
  target_compile_options(meeso_native PRIVATE ${MEESO_COMMON_FLAGS} -fno-exceptions -fno-rtti)
  set_target_properties(meeso_native PROPERTIES CXX_STANDARD 11 CXX_VISIBILITY_PRESET hidden)
endif()

# --- tests --------------------------------------------------------------------
enable_testing()
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB MEESO_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*.cpp)
if(MEESO_TEST_SOURCES)
  add_executable(meeso_tests ${MEESO_TEST_SOURCES})
  target_link_libraries(meeso_tests PRIVATE meeso_native_board GTest::gtest GTest::gtest_main)
  target_compile_options(meeso_tests PRIVATE ${MEESO_COMMON_FLAGS})
  # GoogleTest 1.12 itself needs C++14; only the tests use it.
  set_target_properties(meeso_tests PROPERTIES CXX_STANDARD 14 CXX_STANDARD_REQUIRED ON)
  gtest_discover_tests(meeso_tests DISCOVERY_TIMEOUT 60)
endif()
