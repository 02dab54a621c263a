# Own-code physics: shapes and their tests, particles with springs, rods and collisions (XPBD).
# No Bullet here: the Bullet parts (ragdolls, the character capsule) live in physics_bullet.
anima_add_module(physics SOURCES shapes.cpp particles.cpp PUBLIC_DEPS anima::core)
target_compile_options(anima_physics PRIVATE -fno-math-errno)
anima_add_test(physics_test SOURCES tests/shapes_test.cpp tests/particles_test.cpp DEPS anima::physics)
