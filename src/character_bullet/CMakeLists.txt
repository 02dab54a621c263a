# The Character on Bullet: root motion driving physics_bullet's character capsule.
anima_add_module(character_bullet SOURCES capsule_mover.cpp PUBLIC_DEPS anima::character anima::physics_bullet)
anima_add_test(character_bullet_test SOURCES tests/capsule_mover_test.cpp DEPS anima::character_bullet anima::character_procedural)
