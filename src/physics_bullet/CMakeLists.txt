# The Bullet side of physics: a fixed-step rigid-body world, ragdolls (and, as issue 6 goes on,
# the character capsule). The only module that links Bullet; its headers do not include Bullet.
anima_add_module(physics_bullet SOURCES world.cpp ragdoll.cpp character_capsule.cpp PUBLIC_DEPS anima::physics PRIVATE_DEPS anima_bullet)
anima_add_test(physics_bullet_test SOURCES tests/world_test.cpp tests/ragdoll_test.cpp tests/character_capsule_test.cpp DEPS anima::physics_bullet anima::procedural)
