#pragma once
// The synthetic world is made of vision's types and common's images: synth/
// names them without the prefix, in one place.

#include "common/image.h"
#include "vision/geometry.h"
#include "vision/rig.h"

namespace lippmann::synth {

using common::BgrImage;
using vision::Rig;
using vision::Vec2;
using vision::Vec3;

}  // namespace lippmann::synth
