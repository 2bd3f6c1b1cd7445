cmake_minimum_required(VERSION 3.22)
project(imhap VERSION 0.1.0 DESCRIPTION "Procedural human motion generation" LANGUAGES CXX)

option(IMHAP_BUILD_TESTS "Build the tests" ON)
option(IMHAP_BUILD_BENCH "Build the benchmarks" ON)
option(IMHAP_WERROR "Treat warnings as errors" OFF)
option(IMHAP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(IMHAP_FUZZ "Build the libFuzzer targets (Clang only; implies ASan + UBSan)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

add_library(imhap_warnings INTERFACE)
target_compile_options(imhap_warnings INTERFACE -Wall -Wextra -Wpedantic $<$<BOOL:${IMHAP_WERROR}>:-Werror>
  # GCC 12 reports a false -Wrestrict inside std::string's operator+ (GCC bug 105329)
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>)
if(IMHAP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(IMHAP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "IMHAP_FUZZ needs Clang (configure with -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(pugixml REQUIRED)
find_package(ZLIB REQUIRED)

include(GNUInstallDirs)

# imhap::core — skeleton, body, kinematics, curves, quality checks, generators (std + Eigen only)
add_library(imhap_core
  src/core/body.cc src/core/clip.cc src/core/curves.cc src/core/format.cc src/core/kinematics.cc
  src/core/leg_ik.cc src/core/quality.cc src/core/recycling_allocator.cc src/core/rom.cc src/core/skeleton.cc
  src/core/zmp.cc
  src/motion/motion.cc src/motion/params.cc src/motion/gait.cc src/motion/sagittal_rig.cc src/motion/sequence.cc src/motion/squat.cc
  src/motion/stand_up.cc src/motion/walk.cc src/motion/natural_walk.cc src/motion/crouch_walk.cc src/motion/turn.cc
  src/scene/scene.cc src/scene/collision.cc src/scene/random_scene.cc src/plan/footprint.cc src/plan/planner.cc)
add_library(imhap::core ALIAS imhap_core)
target_include_directories(imhap_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(imhap_core PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:imhap_warnings>)
set_target_properties(imhap_core PROPERTIES EXPORT_NAME core POSITION_INDEPENDENT_CODE ON)

# imhap::io — file formats (JSON clip, body files, BVH, glTF, FBX, Collada, X3D) and characters
add_library(imhap_io src/io/atomic_file.cc src/io/body_json.cc src/io/bvh.cc src/io/clip_json.cc
  src/io/sequence_json.cc src/io/scene_json.cc src/io/plan_json.cc src/io/rig.cc src/io/clip_file.cc src/io/character.cc src/io/gltf.cc src/io/fbx.cc
  src/io/collada.cc src/io/x3d.cc src/io/fbx_read.cc src/io/limits.cc)
add_library(imhap::io ALIAS imhap_io)
target_link_libraries(imhap_io PUBLIC imhap_core PRIVATE nlohmann_json::nlohmann_json fmt::fmt TinyGLTF::TinyGLTF
  pugixml::pugixml ZLIB::ZLIB $<BUILD_INTERFACE:imhap_warnings>)
set_target_properties(imhap_io PROPERTIES EXPORT_NAME io POSITION_INDEPENDENT_CODE ON)

# imhap::view — the playback controller, pictures (Cairo) and the web app's server (cpp-httplib)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
find_path(HTTPLIB_INCLUDE_DIR httplib.h REQUIRED)
# Debian's cpp-httplib 0.11 is a compiled library (its header holds the declarations only)
pkg_check_modules(IMHAP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # SHA-256 of the page's inline script (its CSP)
add_library(imhap_view src/view/norms.cc src/view/playback.cc src/view/render.cc src/view/server.cc)
add_library(imhap::view ALIAS imhap_view)
target_link_libraries(imhap_view PUBLIC imhap_io PRIVATE PkgConfig::CAIRO PkgConfig::IMHAP_HTTPLIB Threads::Threads nlohmann_json::nlohmann_json
  OpenSSL::Crypto ZLIB::ZLIB fmt::fmt $<BUILD_INTERFACE:imhap_warnings>)
target_include_directories(imhap_view PRIVATE ${HTTPLIB_INCLUDE_DIR})
target_compile_definitions(imhap_view PRIVATE IMHAP_WEB_DIR="${CMAKE_CURRENT_SOURCE_DIR}/web")
set_target_properties(imhap_view PROPERTIES EXPORT_NAME view POSITION_INDEPENDENT_CODE ON)

# the imhap command
add_executable(imhap apps/cli/main.cc)
target_link_libraries(imhap PRIVATE imhap_view imhap_io CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json imhap_warnings)

install(TARGETS imhap_core imhap_io imhap_view EXPORT imhapTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS imhap RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/imhap DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT imhapTargets NAMESPACE imhap:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/imhap)
include(CMakePackageConfigHelpers)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/imhapConfig.cmake
  "include(CMakeFindDependencyMacro)\nfind_dependency(Eigen3 3.3 NO_MODULE)\n"
  "include(\${CMAKE_CURRENT_LIST_DIR}/imhapTargets.cmake)\n")
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/imhapConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/imhapConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/imhapConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/imhap)

if(IMHAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(IMHAP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(IMHAP_FUZZ)
  add_subdirectory(fuzz)
endif()
