#pragma once
// The synthetic world is made of vision's own types: synth/ names them
// without the prefix, in one place.

#include "vision/geometry.h"
#include "vision/image.h"
#include "vision/rig.h"

namespace lippmann::synth {

using vision::BgrImage;
using vision::Rig;
using vision::Vec2;
using vision::Vec3;

}  // namespace lippmann::synth
