find_package(GTest REQUIRED)
include(GoogleTest)

function(imhap_test name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${name} PRIVATE imhap_io GTest::gtest_main imhap_warnings)
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST)
endfunction()

imhap_test(core_tests
  core/body_test.cc core/clip_test.cc core/curves_test.cc core/fast_math_test.cc core/kinematics_test.cc core/leg_ik_test.cc
  core/quality_test.cc core/rom_test.cc core/skeleton_test.cc core/zmp_test.cc)
imhap_test(motion_tests motion/motion_test.cc motion/params_test.cc motion/sequence_test.cc motion/squat_test.cc
  motion/stand_up_test.cc motion/walk_test.cc motion/crouch_walk_test.cc motion/turn_test.cc)
imhap_test(io_tests io/atomic_file_test.cc io/body_json_test.cc io/bvh_test.cc io/clip_json_test.cc
  io/sequence_json_test.cc io/scene_json_test.cc)
imhap_test(scene_tests scene/collision_test.cc plan/planner_test.cc plan/footprint_test.cc)
target_compile_definitions(scene_tests PRIVATE IMHAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# an independent BVH reader for the round-trip test, when Assimp is installed
find_package(assimp QUIET)
# Blender, for its importers' tests, when it is installed (scripts/setup.sh --with-blender)
find_program(IMHAP_BLENDER blender)
# Node.js and the front-end packages (web/, `npm ci --prefix web`), for the glTF validator
find_program(IMHAP_NODE node)
target_compile_definitions(io_tests PRIVATE IMHAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(assimp_FOUND)
  target_compile_definitions(io_tests PRIVATE IMHAP_HAVE_ASSIMP=1)
  target_link_libraries(io_tests PRIVATE assimp::assimp)
endif()

# the interchange formats: each writer's output read back by an independent reader (Assimp),
# one test program per format (tests/<format>.cmake)
imhap_test(rig_tests io/rig_test.cc io/clip_file_test.cc)
foreach(format gltf fbx fbx_read collada x3d)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${format}.cmake)
endforeach()
include(${CMAKE_CURRENT_SOURCE_DIR}/limits.cmake)

include(${CMAKE_CURRENT_SOURCE_DIR}/gait.cmake)
imhap_test(cli_tests cli/cli_test.cc)
target_compile_definitions(cli_tests PRIVATE IMHAP_CLI="$<TARGET_FILE:imhap>"
                                             IMHAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_tests imhap)
include(${CMAKE_CURRENT_SOURCE_DIR}/cli.cmake)

# every public header compiles on its own
file(GLOB_RECURSE public_headers RELATIVE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/include/imhap/*.h)
set(header_sources)
foreach(header ${public_headers})
  string(REPLACE "/" "_" stem ${header})
  set(source ${CMAKE_CURRENT_BINARY_DIR}/headers/${stem}.cc)
  file(WRITE ${source}.in "#include \"${header}\"\n")
  configure_file(${source}.in ${source} COPYONLY)
  list(APPEND header_sources ${source})
endforeach()
add_library(imhap_header_check OBJECT ${header_sources})
target_link_libraries(imhap_header_check PRIVATE imhap_core imhap_warnings)

# Blender's own BVH importer, when Blender is installed (scripts/setup.sh installs it)
if(IMHAP_BLENDER)
  # the paper's Fig. 15 sequence (the demo) too: feet planted, upright, to scale
  set(fig15 "${PROJECT_SOURCE_DIR}/examples/fig15.json")
  foreach(case "stand-up;adult-male;cm" "sit-down;adult-female;cm" "squat;child;m" "rise;tall-adult;m"
               "walk;adult-female;cm" "crouch-walk;tall-adult;m" "turn;child;cm" "${fig15};adult-male;cm")
    list(GET case 0 motion)
    list(GET case 1 body)
    list(GET case 2 units)
    get_filename_component(name "${motion}" NAME_WE)
    if(units STREQUAL "cm")
      set(scale 0.01)
    else()
      set(scale 1)
    endif()
    add_test(NAME Blender.BvhImport.${name}.${body}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/blender/run_bvh_import.sh $<TARGET_FILE:imhap> ${IMHAP_BLENDER}
                     ${CMAKE_CURRENT_BINARY_DIR}/blender-${name}-${body} ${motion} ${scale}
                     --body ${body} --fps 30 --bvh-units ${units})
    set_tests_properties(Blender.BvhImport.${name}.${body} PROPERTIES
                         PASS_REGULAR_EXPRESSION "imhap-blender: frames [0-9]+, worst joint error 0\\.000"
                         FAIL_REGULAR_EXPRESSION "Error|Traceback|differ|not upright|slide [0-9.]+ m")
  endforeach()
endif()

# the views: playback, pictures, the web app (tests/view.cmake, tests/web.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/view.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/zmp.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/web.cmake)

# characters from files: mapping, measuring, retargeting
imhap_test(character_tests io/character_test.cc io/character_gltf_test.cc io/character_files_test.cc)
target_compile_definitions(character_tests PRIVATE IMHAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(character_tests PRIVATE TinyGLTF::TinyGLTF)
if(assimp_FOUND)
  target_compile_definitions(character_tests PRIVATE IMHAP_HAVE_ASSIMP=1)
  target_link_libraries(character_tests PRIVATE assimp::assimp)
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/characters.cmake)
