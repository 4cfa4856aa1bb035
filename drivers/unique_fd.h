#pragma once
// UniqueFd is common's (common/unique_fd.h). This name stays only for the
// daemon's files under rewrite (event_loop.h, daemon.h, daemon.cpp), which
// still say drivers::UniqueFd; delete it once they say common::UniqueFd.

#include "common/unique_fd.h"

namespace lippmann::drivers {

using common::UniqueFd;

}  // namespace lippmann::drivers
