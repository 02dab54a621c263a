# Mesh levels of detail (offline): meshoptimizer's error-bounded simplification per submesh,
# borders locked, the mesh compacted to the vertices used.
anima_add_module(mesh_lod SOURCES mesh_lod.cpp PUBLIC_DEPS anima::skin PRIVATE_DEPS meshoptimizer::meshoptimizer)
anima_add_test(mesh_lod_test SOURCES tests/mesh_lod_test.cpp DEPS anima::mesh_lod anima::procedural anima_test_support)
