// being written
#include "anima/procedural/humanoid.h"
namespace anima::procedural {
Skeleton make_humanoid_skeleton(const HumanoidOptions&) { return Skeleton::create({"root"}, {-1}, {Transform{}}).value(); }
Result<Asset> make_humanoid(const HumanoidOptions&) { return make_error("procedural humanoid is being written"); }
}
