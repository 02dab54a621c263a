# Character types from their description files: the mesh, the animation files bound by joint
# name, the graph file, the setup. Links the importers (offline-side).
anima_add_module(character_assets SOURCES character_asset.cpp
                 PUBLIC_DEPS anima::character anima::skin
                 PRIVATE_DEPS anima::character_json anima::graph_json anima::importers anima::offline)
anima_add_test(character_assets_test SOURCES tests/character_asset_test.cpp
               DEPS anima::character_assets anima::character_json anima::format anima::procedural anima_test_support)
