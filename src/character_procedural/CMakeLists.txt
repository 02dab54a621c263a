# The procedural humanoid as a ready character type (clips packed, clip set, locomotion graph,
# setup): after offline, which packs the clips.
anima_add_module(character_procedural SOURCES procedural_character.cpp
                 PUBLIC_DEPS anima::character anima::procedural PRIVATE_DEPS anima::offline)
