#pragma once
// A presenter on headless output (memory only), for the in-process tests.

#include "service/daemon/presenter.h"

namespace lippmann::daemon::test {

inline void configure_headless(Presenter& p, RenderConfig::Backend backend) {
  OutputConfig headless;
  headless.kind = OutputConfig::Kind::headless;
  RenderConfig r;
  r.backend = backend;
  p.configure(headless, r, 0.5, 10, true, false);
}

}  // namespace lippmann::daemon::test
