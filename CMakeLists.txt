# gonio — goniophotometer control and BSDF processing. Top-level build.
cmake_minimum_required(VERSION 3.20)
project(gonio VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

add_compile_definitions(_POSIX_C_SOURCE=200809L _DEFAULT_SOURCE)
add_compile_options(-Wall -Wextra -Werror)

option(GN_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
if(GN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

option(GN_TSAN "Build with ThreadSanitizer (the threaded daemon's tests)" OFF)
if(GN_TSAN)
  if(GN_SANITIZE)
    message(FATAL_ERROR "GN_TSAN and GN_SANITIZE exclude each other")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# libFuzzer targets (tests/fuzz/, scripts/run fuzz): clang only; everything is built with
# the fuzzer's coverage instrumentation plus ASan+UBSan.
option(GN_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(GN_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GN_FUZZ=ON needs clang (CC=clang)")
  endif()
  add_compile_options("$<$<COMPILE_LANGUAGE:C>:-fsanitize=fuzzer-no-link,address,undefined>"
                      -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# The data tests read synthetic Mountain sets that tests/data/gen_mountain.c writes here at
# build time ($GN_DATA_DIR at test time points them at another copy, e.g. ../shared/data).
set(GN_TESTDATA_DIR "${CMAKE_BINARY_DIR}/testdata")

find_package(PkgConfig REQUIRED)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
pkg_check_modules(JANSSON REQUIRED IMPORTED_TARGET jansson)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
pkg_check_modules(LIBXML2 REQUIRED IMPORTED_TARGET libxml-2.0)
# Hardware drivers (drivers/modbus, drivers/serial, drivers/usb) and their wire-level test
# fixtures (umockdev fakes a USB device or a /dev/ttyUSB under LD_PRELOAD).
pkg_check_modules(LIBMODBUS REQUIRED IMPORTED_TARGET libmodbus)
pkg_check_modules(LIBSERIALPORT REQUIRED IMPORTED_TARGET libserialport)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
pkg_check_modules(UMOCKDEV REQUIRED IMPORTED_TARGET umockdev-1.0)
# The report's plots and preview renders (report/).
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
find_program(UMOCKDEV_RUN umockdev-run REQUIRED)
find_program(UMOCKDEV_WRAPPER umockdev-wrapper REQUIRED)

enable_testing()

add_subdirectory(base)
add_subdirectory(bsdf)
add_subdirectory(pabopto)
add_subdirectory(store)
add_subdirectory(drivers)
add_subdirectory(instrument)
add_subdirectory(sim)
add_subdirectory(proto)
add_subdirectory(daemon)
add_subdirectory(fit)
add_subdirectory(export)
add_subdirectory(interp)
add_subdirectory(post)
add_subdirectory(report)
add_subdirectory(cli)
add_subdirectory(tests)
add_subdirectory(bench)
