# Retargeting: clips for one humanoid skeleton onto another (names, hierarchy, rest poses, leg
# lengths, planted feet held by IK). Offline work; needs only the IK solvers.
anima_add_module(retarget SOURCES bone_map.cpp retarget.cpp PUBLIC_DEPS anima::clip anima::skeleton PRIVATE_DEPS anima::ik)
# The tests retarget the CMU capture and pab clips onto the procedural humanoid and CesiumMan.
anima_add_test(retarget_test SOURCES tests/retarget_test.cpp DEPS anima::retarget anima::procedural anima_test_support)
