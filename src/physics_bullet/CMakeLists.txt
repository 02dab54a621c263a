# The Bullet side of physics: a fixed-step rigid-body world (and, as issue 6 goes on, ragdolls and
# the character capsule). The only module that links Bullet; its headers do not include Bullet.
anima_add_module(physics_bullet SOURCES world.cpp PUBLIC_DEPS anima::physics PRIVATE_DEPS anima_bullet)
anima_add_test(physics_bullet_test SOURCES tests/world_test.cpp DEPS anima::physics_bullet)
