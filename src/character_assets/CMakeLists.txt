# Character types from their description files: the mesh, the animation files bound by joint
# name, the graph file, the setup. Links the importers (offline-side).
anima_add_module(character_assets SOURCES character_asset.cpp
                 PUBLIC_DEPS anima::character anima::skin
                 PRIVATE_DEPS anima::character_json anima::graph_json anima::importers anima::offline)
if(TARGET anima::mesh_lod)
  target_link_libraries(anima_character_assets PRIVATE anima::mesh_lod)
  target_compile_definitions(anima_character_assets PRIVATE ANIMA_HAVE_MESH_LOD=1)
else()
  target_compile_definitions(anima_character_assets PRIVATE ANIMA_HAVE_MESH_LOD=0)
endif()
anima_add_test(character_assets_test SOURCES tests/character_asset_test.cpp
               DEPS anima::character_assets anima::character_json anima::format anima::procedural anima_test_support)
