# The sample characters (examples/characters): each one works with `imhap inspect` and
# `imhap generate walk --character`, and stays small
add_test(NAME Characters.Samples
         COMMAND bash -c "set -e; for f in \"$1\"/mychar.bvh \"$1\"/mychar.glb \"$1\"/mychar.fbx \"$1\"/mychar.dae \"$1\"/mychar.x3d; do
                            test $(stat -c %s \"$f\") -lt 300000 || { echo \"$f is over 300 KB\"; exit 1; }
                            \"$0\" inspect \"$f\" > /dev/null
                            \"$0\" generate walk --character \"$f\" -o \"$2/sample.glb\" -o \"$2/sample.fbx\" -o \"$2/sample.dae\"
                          done; echo samples-ok"
                 $<TARGET_FILE:imhap> ${PROJECT_SOURCE_DIR}/examples/characters ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(Characters.Samples PROPERTIES PASS_REGULAR_EXPRESSION "samples-ok")

# Blender's own exporters make the rigs (examples/characters/make_characters.py: a Z-up Collada,
# an FBX with its Armature object and Body mesh, a Mixamo-named glTF with an animation of its own),
# imhap walks each one, and Blender's importers check every output: upright, imhap's action
# playing (first, for glTF), the character's mesh skinned to the armature, no stray bones
if(IMHAP_BLENDER)
  set(rigs ${CMAKE_CURRENT_BINARY_DIR}/blender-characters/rigs)
  add_test(NAME Blender.Characters.make
           COMMAND ${PROJECT_SOURCE_DIR}/examples/characters/make_characters.sh ${IMHAP_BLENDER} ${rigs})
  set_tests_properties(Blender.Characters.make PROPERTIES FIXTURES_SETUP blender_rigs
                       PASS_REGULAR_EXPRESSION "imhap-characters: wrote")
  # the mesh as Blender imports it: 176 vertices (22 boxes), 528 from the glTF (its split normals)
  foreach(case "dae;glb:176;fbx:176;dae:176" "fbx;glb:176;fbx:176;dae:176" "glb;glb:528;fbx:528;dae:528")
    list(GET case 0 format)
    list(SUBLIST case 1 -1 outputs)
    add_test(NAME Blender.Characters.${format}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/blender/run_character.sh $<TARGET_FILE:imhap> ${IMHAP_BLENDER}
                     ${CMAKE_CURRENT_BINARY_DIR}/blender-characters/${format} ${rigs}/mychar.${format} ${outputs})
    set_tests_properties(Blender.Characters.${format} PROPERTIES FIXTURES_REQUIRED blender_rigs
                         PASS_REGULAR_EXPRESSION "imhap-blender: all 3 files upright"
                         FAIL_REGULAR_EXPRESSION "FAILED|Traceback")
  endforeach()
endif()

# the Khronos validator on --with-scene exports: a plan's boxes and chairs, an FBX character's
# own skinned mesh written as glTF with a chair
set(gltf_validator_modules "${PROJECT_SOURCE_DIR}/web/node_modules")
if(IMHAP_NODE AND EXISTS "${gltf_validator_modules}/gltf-validator")
  set(work ${CMAKE_CURRENT_BINARY_DIR}/gltf-validator-with-scene)
  add_test(NAME Gltf.Validator.with-scene
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gltf/run_validator.sh ${IMHAP_NODE} ${gltf_validator_modules} ${work}
                   bash -c "\"$0\" plan \"$1\"/examples/scenes/office.json --with-scene -o \"$2\"/office.glb &&
                            \"$0\" generate stand-up --character \"$1\"/examples/characters/mychar.fbx --with-scene -o \"$2\"/fbxchar.glb -o \"$2\"/fbxchar.gltf"
                   $<TARGET_FILE:imhap> ${PROJECT_SOURCE_DIR} ${work})
  set_tests_properties(Gltf.Validator.with-scene PROPERTIES
                       PASS_REGULAR_EXPRESSION "fbxchar\\.glb: validator [^:]*: 0 errors, 0 warnings.*office\\.glb: validator [^:]*: 0 errors, 0 warnings.*fbxchar\\.gltf: validator [^:]*: 0 errors, 0 warnings")
endif()
